"""uvms.kernels.kinematics: the poses against the arm's NumPy model and the mounting, the
Jacobians against finite differences of the tool point, w against det J_p; the serial-chain
branch against the closed form (zebra_zero.urdf) and against Pinocchio (a second arm)."""

from pathlib import Path

import numpy as np

from uvms.arms.chain_params import chain_params, chain_record_dtype
from uvms.arms.urdf import from_urdf, zebra_zero_urdf_path
from uvms.arms.zebra_zero import ZebraZero, ZebraZeroParams
from uvms.frames import pose_in_world, zenom_mounting
from uvms.kernels import records
from uvms.kernels.kinematics import (
    ARM_CHAIN,
    ARM_CLOSED_FORM,
    arm_jacobians,
    arm_pose,
    init_kinematics,
    kin_jacobians,
    kin_pose,
)
from uvms.kernels.rotation import R_wv
from uvms.kernels.zebra import fk_wrist

Q = np.radians([10.0, 50.0, -170.0, 170.0, -40.0, 80.0])
ETA = np.array([0.2, -0.3, 0.4])


def _kin(q, eta):
    arm, m = ZebraZero(), zenom_mounting()
    P = arm.params
    kin = init_kinematics()
    kin_pose(kin, q, (eta[0], eta[1], 0.0), R_wv(eta[2]), P.L1, P.L2, P.L3,
             tuple(m.R_vb.ravel()), tuple(m.x_b_v))  # fmt: skip
    kin_jacobians(kin, q, P.L1, P.L2)
    return kin, arm, m


def test_poses_match_the_arm_model_and_the_mounting():
    kin, arm, m = _kin(Q, ETA)
    T_we = pose_in_world(arm.fk(Q), ETA, m)
    np.testing.assert_allclose(kin.x_e_w, T_we[:3, 3], atol=1e-14)
    np.testing.assert_allclose(np.reshape(kin.R_wp, (3, 3)), T_we[:3, :3], atol=1e-14)
    np.testing.assert_allclose(kin.x_be, arm.fk(Q)[:3, 3], atol=1e-14)
    R_vp = np.reshape(kin.R_vp, (3, 3))
    np.testing.assert_allclose(R_vp, m.R_vb @ np.reshape(kin.R_bp, (3, 3)), atol=1e-15)


def test_tool_jacobian_is_the_derivative_of_the_tool_point():
    kin, arm, _ = _kin(Q, ETA)
    P = arm.params
    h = 1e-7
    Je = np.reshape(kin.Je_b, (3, 3))
    Jp = np.reshape(kin.Jp_b, (3, 3))
    for j in range(3):
        dq = np.zeros(6)
        dq[j] = h
        xe = (arm.fk(Q + dq)[:3, 3] - arm.fk(Q - dq)[:3, 3]) / (2 * h)
        xp = (np.array(fk_wrist(Q + dq, P.L1, P.L2)[1]) - fk_wrist(Q - dq, P.L1, P.L2)[1]) / (2 * h)
        np.testing.assert_allclose(Je[:, j], xe, atol=1e-7)
        np.testing.assert_allclose(Jp[:, j], xp, atol=1e-7)
    assert abs(kin.w - abs(np.linalg.det(Jp))) < 1e-14
    s = np.linalg.svd(Je, compute_uv=False)
    assert abs(kin.sigma_max - s[0]) < 1e-12 and abs(kin.sigma_min - s[-1]) < 1e-12
    Jw = np.reshape(kin.Jw_b, (3, 3))
    sw = np.linalg.svd(Jw, compute_uv=False)
    assert abs(kin.cond - max(s[0] / s[-1], sw[0] / sw[-1])) < 1e-9


ELBOW = Path(__file__).parent.parent / "data" / "elbow6.urdf"
LINKS = {"base_link": "base_link", "tip_link": "tool_link", "wrist_link": "wrist_link"}


def _params(arm):
    """A parameter record with the fields arm_pose / arm_jacobians read (p.d.arm_kind,
    p.geom, p.chain, p.mount), built as build_params builds them."""
    m = zenom_mounting()
    if isinstance(arm, ZebraZero):
        geom, chain, kind = arm.params, records.zeros(chain_record_dtype(6)), ARM_CLOSED_FORM
    else:
        geom = ZebraZeroParams(q_min=arm.q_min, q_max=arm.q_max)
        chain, kind = chain_params(arm).record(), ARM_CHAIN
    d = records.zeros(np.dtype([("arm_kind", "i8")]))
    d.arm_kind = kind
    return records.compose({"geom": geom, "chain": chain, "mount": m, "d": d}), m


def _arm_kin(arm, q, eta):
    p, m = _params(arm)
    kin = init_kinematics()
    arm_pose(kin, p, q, (eta[0], eta[1], 0.0), R_wv(eta[2]))  # a planar pose (D.1)
    arm_jacobians(kin, p, q)
    return kin, m


def test_the_chain_of_zebra_zero_urdf_gives_the_closed_forms_record():
    """arm_pose / arm_jacobians on the chain kernel (the URDF through Pinocchio's placements)
    against the closed form (appendix D), every field, at a few joint vectors."""
    urdf = from_urdf(zebra_zero_urdf_path(), **LINKS)
    rng = np.random.default_rng(3)
    for q in [Q, *rng.uniform(urdf.q_min + 0.1, urdf.q_max - 0.1, (3, 6))]:
        a, _ = _arm_kin(ZebraZero(), q, ETA)
        b, _ = _arm_kin(urdf, q, ETA)
        for name in a.dtype.names:
            if name in ("J_p", "J_e"):  # the chain's own scratch (the closed form has none)
                continue
            scale = max(1.0, float(np.max(np.abs(a[name]))))
            np.testing.assert_allclose(b[name], a[name], rtol=0, atol=1e-12 * scale, err_msg=name)


def test_a_chain_whose_tool_axes_are_not_the_wrists():
    """The elbow arm (tool z along the wrist's x): R_we, x_e_w against Pinocchio's tool pose
    carried to w, R_wp against its wrist pose; J_e, J_p against Pinocchio's Jacobians."""
    arm = from_urdf(ELBOW, **LINKS)
    q = np.array([0.3, -0.5, 1.2, 0.4, 0.9, -0.7])
    kin, m = _arm_kin(arm, q, ETA)
    T_we = pose_in_world(arm.fk(q), ETA, m)
    T_wp = pose_in_world(arm.fk_wrist(q), ETA, m)
    np.testing.assert_allclose(np.reshape(kin.R_we, (3, 3)), T_we[:3, :3], atol=1e-14)
    np.testing.assert_allclose(kin.x_e_w, T_we[:3, 3], atol=1e-14)
    np.testing.assert_allclose(np.reshape(kin.R_wp, (3, 3)), T_wp[:3, :3], atol=1e-14)
    assert np.max(np.abs(np.reshape(kin.R_we, (3, 3)) - T_wp[:3, :3])) > 0.5  # not R_wp
    np.testing.assert_allclose(kin.J_e, arm.jacobian(q, "tool"), atol=1e-13)
    np.testing.assert_allclose(kin.J_p, arm.jacobian(q, "wrist"), atol=1e-13)
    np.testing.assert_allclose(np.reshape(kin.Jp_b, (3, 3)), kin.J_p[:3, :3], atol=0)
    assert abs(kin.w - abs(np.linalg.det(kin.J_p[:3, :3]))) < 1e-14
