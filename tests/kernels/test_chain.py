"""The serial-chain kernels (uvms.kernels.chain) against Pinocchio, finite differences and the
Zebra-Zero's closed form (appendix D); the numeric wrist IK against the closed-form one (6.4.1)."""

import re
from contextlib import nullcontext

import numpy as np
import pinocchio as pin
import pytest
from numba import njit

from uvms.arms import from_urdf, zebra_zero, zebra_zero_urdf_path
from uvms.arms.chain_params import ChainParams, chain_params
from uvms.kernels import chain, zebra
from uvms.kernels.jit import jit_disabled

L1, L2, L3 = 0.2794, 0.2286, 0.1763

# Six joints with skew unit axes, one prismatic (j3), a negative coordinate axis (j4), a fixed
# joint inside the chain, the base link below a fixed mount (not the model's root), a side
# branch (locked), and the wrist link after joint 4: no spherical wrist.
ODD_ARM = """<?xml version="1.0"?>
<robot name="odd_arm">
  <link name="world"/><link name="base"/><link name="a1"/><link name="a2"/><link name="a3"/>
  <link name="a3b"/><link name="a4"/><link name="a5"/><link name="a6"/><link name="wrist"/>
  <link name="tip"/><link name="side"/>
  <joint name="mount" type="fixed"><parent link="world"/><child link="base"/>
    <origin xyz="0.3 -0.2 0.5" rpy="0.4 -0.3 1.1"/></joint>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a1"/>
    <origin xyz="0.05 0.02 0.1" rpy="0.1 0.2 -0.3"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-2.5" upper="2.5" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a1"/><child link="a2"/>
    <origin xyz="0.0 0.07 0.2" rpy="1.2 0 0.5"/><axis xyz="0 0.28 0.96"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="a2"/><child link="a3"/>
    <origin xyz="0.25 0 -0.03" rpy="0 0.7 0"/><axis xyz="0 0.8 -0.6"/>
    <limit lower="-0.1" upper="0.15" effort="1" velocity="1"/></joint>
  <joint name="inner" type="fixed"><parent link="a3"/><child link="a3b"/>
    <origin xyz="0.04 0.01 0.02" rpy="-0.5 0.2 0.9"/></joint>
  <joint name="j4" type="revolute"><parent link="a3b"/><child link="a4"/>
    <origin xyz="0.1 0.0 0.05" rpy="0 0 0"/><axis xyz="-1 0 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="wrist_mount" type="fixed"><parent link="a4"/><child link="wrist"/>
    <origin xyz="0.02 0.03 0.04" rpy="0.3 0.2 0.1"/></joint>
  <joint name="j5" type="revolute"><parent link="a4"/><child link="a5"/>
    <origin xyz="0.08 0.01 0" rpy="0.2 -1.0 0"/><axis xyz="0.48 0.6 0.64"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j6" type="revolute"><parent link="a5"/><child link="a6"/>
    <origin xyz="0 0.06 0.03" rpy="0 0 0.6"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="tool" type="fixed"><parent link="a6"/><child link="tip"/>
    <origin xyz="0.01 0.02 0.12" rpy="0.1 0.1 0.1"/></joint>
  <joint name="branch" type="revolute"><parent link="a2"/><child link="side"/>
    <origin xyz="0.1 0.1 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""

# A 6R arm with a spherical wrist that is not the Zebra-Zero's: skew arm axes, wrist axes
# z, then (0.6, 0.8, 0) and x of rotated frames, all through one point; p rotated off frame 6.
SPHERICAL_ARM = """<?xml version="1.0"?>
<robot name="spherical_arm">
  <link name="base"/><link name="s1"/><link name="s2"/><link name="s3"/><link name="s4"/>
  <link name="s5"/><link name="s6"/><link name="wrist"/><link name="tip"/>
  <joint name="k1" type="revolute"><parent link="base"/><child link="s1"/>
    <origin xyz="0 0 0.15" rpy="0 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="k2" type="revolute"><parent link="s1"/><child link="s2"/>
    <origin xyz="0.03 0 0.05" rpy="1.5 0 0"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="k3" type="revolute"><parent link="s2"/><child link="s3"/>
    <origin xyz="0.3 0.02 0" rpy="0 0 0.4"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="1" velocity="1"/></joint>
  <joint name="k4" type="revolute"><parent link="s3"/><child link="s4"/>
    <origin xyz="0.25 -0.01 0.02" rpy="0.3 1.2 -0.4"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>
  <joint name="k5" type="revolute"><parent link="s4"/><child link="s5"/>
    <origin xyz="0 0 0" rpy="0.5 0 0.2"/><axis xyz="0.6 0.8 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="k6" type="revolute"><parent link="s5"/><child link="s6"/>
    <origin xyz="0 0 0" rpy="0 -0.7 0"/><axis xyz="1 0 0"/>
    <limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>
  <joint name="wrist_mount" type="fixed"><parent link="s6"/><child link="wrist"/>
    <origin xyz="0 0 0" rpy="0.2 0.3 -0.1"/></joint>
  <joint name="tool" type="fixed"><parent link="wrist"/><child link="tip"/>
    <origin xyz="0.02 0 0.1" rpy="0 0 0"/></joint>
</robot>
"""

ARMS = ("zebra", "odd", "spherical")


@pytest.fixture(scope="module")
def arms(tmp_path_factory):
    """name -> (UrdfArm, ChainParams)."""
    folder = tmp_path_factory.mktemp("urdf")
    (folder / "odd.urdf").write_text(ODD_ARM)
    (folder / "spherical.urdf").write_text(SPHERICAL_ARM)
    built = {
        "zebra": from_urdf(zebra_zero_urdf_path(), "base_link", "tool_link", "wrist_link"),
        "odd": from_urdf(folder / "odd.urdf", "base", "tip", "wrist"),
        "spherical": from_urdf(folder / "spherical.urdf", "base", "tip", "wrist"),
    }
    return {name: (arm, chain_params(arm)) for name, arm in built.items()}


@pytest.fixture(params=["jit", "python"])
def engine(request):
    """The kernels compiled, then the same kernels as Python (``jit_disabled``)."""
    with jit_disabled() if request.param == "python" else nullcontext():
        yield request.param


def _configs(params, count, seed):
    return np.random.default_rng(seed).uniform(params.q_min, params.q_max, (count, params.n))


def _pin_reference(arm, q):
    """(T_bp, T_be, J_p, J_e) from Pinocchio directly: poses relative to the base link, frame
    Jacobians in LOCAL_WORLD_ALIGNED turned into b."""
    model, data = arm.model, arm.model.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    bMo = data.oMf[arm.base_frame].inverse()
    R_bw = bMo.rotation
    out = []
    for fid in (arm.wrist_frame, arm.tip_frame):
        out.append((bMo * data.oMf[fid]).homogeneous)
    for fid in (arm.wrist_frame, arm.tip_frame):
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
        out.append(np.vstack((R_bw @ J[:3], R_bw @ J[3:])))
    return out


def _pose(R, x):
    T = np.eye(4)
    T[:3, :3] = np.reshape(R, (3, 3))
    T[:3, 3] = x
    return T


def _vee(S):
    return np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]]) / 2.0


# --- the chain arrays ----------------------------------------------------------------------


def test_chain_arrays_read_the_joint_kinds_the_wrist_joint_and_the_spherical_wrist(arms):
    zebra_p, odd_p, sph_p = (arms[name][1] for name in ARMS)
    assert odd_p.kinds.tolist() == [0, 0, 1, 0, 0, 0]  # j3 prismatic
    assert odd_p.wrist_joint == 3  # the wrist link rides on joint 4
    np.testing.assert_allclose(odd_p.axes[3], (-1.0, 0.0, 0.0))
    assert (zebra_p.wrist_joint, sph_p.wrist_joint) == (5, 5)
    assert zebra_p.spherical_wrist and sph_p.spherical_wrist and not odd_p.spherical_wrist
    assert odd_p.n == 6 and odd_p.placements.shape == (8, 4, 4)
    assert not odd_p.placements.flags.writeable


def test_chain_params_refuses_bad_arrays(arms):
    p = arms["zebra"][1]
    fields = dict(placements=p.placements, axes=p.axes, kinds=p.kinds, wrist_joint=5,
                  q_min=p.q_min, q_max=p.q_max)  # fmt: skip
    with pytest.raises(ValueError, match="axes: each joint axis must be a unit vector"):
        ChainParams(**{**fields, "axes": 2.0 * p.axes})
    with pytest.raises(ValueError, match="placements"):
        ChainParams(**{**fields, "placements": p.placements[:-1]})
    with pytest.raises(ValueError, match="kinds"):
        ChainParams(**{**fields, "kinds": np.full(6, 7)})
    with pytest.raises(ValueError, match="wrist_joint"):
        ChainParams(**{**fields, "wrist_joint": 6})
    with pytest.raises(ValueError, match="q_min"):
        ChainParams(**{**fields, "q_min": p.q_max})
    with pytest.raises(ValueError, match="arm: expected a UrdfArm"):
        chain_params(zebra_zero())


def test_a_chain_record_runs_in_compiled_code(arms):
    p = arms["odd"][1]
    rec = p.record()

    @njit(cache=False)
    def fk_of_record(q, r):
        return chain.chain_fk(q, r.links, r.offsets, r.ends, r.kinds, r.wrist_joint)

    q = _configs(p, 1, seed=4)[0]
    got = fk_of_record(q, rec)
    want = chain.chain_fk(q, *p.kernel_args())
    for a, b in zip(got, want, strict=True):
        np.testing.assert_array_equal(a, b)


# --- forward kinematics and Jacobians ------------------------------------------------------


@pytest.mark.parametrize("name", ARMS)
def test_fk_and_jacobians_match_pinocchio(arms, name, engine):
    arm, p = arms[name]
    J_p, J_e = np.full((6, 6), np.nan), np.full((6, 6), np.nan)
    for q in _configs(p, 40 if engine == "jit" else 5, seed=11):
        T_bp, T_be, Jp_ref, Je_ref = _pin_reference(arm, q)
        R_bp, x_p, R_be, x_e = chain.chain_fk(q, *p.kernel_args())
        np.testing.assert_allclose(_pose(R_bp, x_p), T_bp, atol=1e-12)
        np.testing.assert_allclose(_pose(R_be, x_e), T_be, atol=1e-12)
        poses = chain.chain_jacobian(q, *p.kernel_args(), J_p, J_e)
        np.testing.assert_allclose(J_p, Jp_ref, atol=1e-12)
        np.testing.assert_allclose(J_e, Je_ref, atol=1e-12)
        for a, b in zip(poses, (R_bp, x_p, R_be, x_e), strict=True):
            np.testing.assert_allclose(a, b, atol=1e-15)


@pytest.mark.parametrize("name", ARMS)
def test_jacobians_match_finite_differences_of_fk(arms, name):
    _, p = arms[name]
    h = 1e-6
    J_p, J_e = np.zeros((6, 6)), np.zeros((6, 6))
    for q in _configs(p, 20, seed=12):
        chain.chain_jacobian(q, *p.kernel_args(), J_p, J_e)
        fk = chain.chain_fk(q, *p.kernel_args())
        R_bp, R_be = np.reshape(fk[0], (3, 3)), np.reshape(fk[2], (3, 3))
        for i in range(p.n):
            dq = np.zeros(p.n)
            dq[i] = h
            plus = chain.chain_fk(q + dq, *p.kernel_args())
            minus = chain.chain_fk(q - dq, *p.kernel_args())
            for (k_R, k_x), J, R in (((0, 1), J_p, R_bp), ((2, 3), J_e, R_be)):
                v = np.subtract(plus[k_x], minus[k_x]) / (2 * h)
                dR = (np.reshape(plus[k_R], (3, 3)) - np.reshape(minus[k_R], (3, 3))) / (2 * h)
                np.testing.assert_allclose(J[:3, i], v, atol=1e-8)
                np.testing.assert_allclose(J[3:, i], _vee(dR @ R.T), atol=1e-8)


def test_zebra_zero_urdf_chain_gives_the_closed_form(arms, engine):
    _, p = arms["zebra"]
    J_p, J_e = np.zeros((6, 6)), np.zeros((6, 6))
    for q in _configs(p, 100 if engine == "jit" else 5, seed=13):
        R_bp, x_p, R_be, x_e = chain.chain_jacobian(q, *p.kernel_args(), J_p, J_e)
        R_ref, x_ref = zebra.fk_wrist(q, L1, L2)
        np.testing.assert_allclose(R_bp, R_ref, atol=1e-9)
        np.testing.assert_allclose(x_p, x_ref, atol=1e-9)
        R = np.reshape(R_ref, (3, 3))
        np.testing.assert_allclose(R_be, R_ref, atol=1e-9)  # R_pe = I (D.8)
        np.testing.assert_allclose(x_e, x_ref + L3 * R[:, 2], atol=1e-9)
        for got, want in zip(chain.wrist_blocks(J_p), zebra.jacobian_wrist(q, L1, L2), strict=True):
            np.testing.assert_allclose(got, want, atol=1e-9)
        np.testing.assert_allclose(J_p[:3, 3:], 0.0, atol=1e-12)  # J12 = 0 (2.17)
        # the tool's Jacobian: the wrist's moved by r = x_e - x_p (2.18)
        r = L3 * R[:, 2]
        lin = J_p[:3] - np.cross(r, J_p[3:].T).T
        np.testing.assert_allclose(J_e, np.vstack((lin, J_p[3:])), atol=1e-9)


def test_kernels_allocate_nothing(arms):
    """No NRT allocation in the compiled code of the three kernels (LLVM IR of a caller)."""

    @njit(cache=False)
    def tick(q, links, offsets, ends, kinds, wj, J_p, J_e, R_d, q_min, q_max):
        poses = chain.chain_fk(q, links, offsets, ends, kinds, wj)
        more = chain.chain_jacobian(q, links, offsets, ends, kinds, wj, J_p, J_e)
        blocks = chain.wrist_blocks(J_p)
        ik = chain.chain_wrist_ik(R_d, q, q[3:], q_min, q_max, links, offsets, ends, kinds, wj)
        return poses[0][0] + more[1][0] + blocks[2][0] + ik[1]

    p = arms["zebra"][1]
    q = _configs(p, 1, seed=1)[0]
    R_d = chain.chain_fk(q, *p.kernel_args())[0]
    tick(q, *p.kernel_args(), np.zeros((6, 6)), np.zeros((6, 6)), R_d, p.q_min, p.q_max)
    (ir,) = tick.inspect_llvm().values()
    assert "chain_wrist_ik" in ir  # the callees' code is part of what is inspected
    assert not re.findall(r"NRT_(MemInfo_alloc\w*|Allocate\w*|MemInfo_new\w*)", ir)


# --- the spherical wrist's inverse kinematics (6.4.1) --------------------------------------


def _away_from_limits(p, count, seed, margin=0.35):
    lo, hi = p.q_min + margin, p.q_max - margin
    qs = np.random.default_rng(seed).uniform(lo, hi, (count, p.n))
    return qs[np.abs(qs[:, 4]) > 0.1]  # away from the wrist singularity q5 = 0


@pytest.mark.parametrize("step", [1e-4, 1e-2, 0.2])
def test_wrist_ik_picks_the_closed_forms_solution_for_the_zebra_zero(arms, step, engine):
    _, p = arms["zebra"]
    rng = np.random.default_rng(14)
    lo, hi = p.q_min, p.q_max
    count = 0
    for q in _configs(p, 300 if engine == "jit" else 10, seed=15):
        target = q.copy()
        target[3:] += rng.normal(0.0, step, 3)
        R_d, _ = zebra.fk_wrist(target, L1, L2)
        ok, *w = chain.chain_wrist_ik(R_d, q, q[3:], lo, hi, *p.kernel_args())
        ok_ref, *w_ref = zebra.wrist_ik(R_d, *q, *lo[3:], *hi[3:])
        assert ok == ok_ref
        if ok and abs(w_ref[1]) > 1e-3:  # at q5 = 0 only q4 + q6 is defined
            count += 1
            np.testing.assert_allclose(w, w_ref, atol=1e-9)
            R, _ = zebra.fk_wrist(np.r_[q[:3], w], L1, L2)
            np.testing.assert_allclose(R, R_d, atol=1e-12)
    assert count > 0


def test_wrist_ik_converges_on_another_spherical_wrist(arms, engine):
    arm, p = arms["spherical"]
    rng = np.random.default_rng(16)
    for q in _away_from_limits(p, 60 if engine == "jit" else 5, seed=17):
        target = q.copy()
        target[3:] += rng.normal(0.0, 0.05, 3)
        R_d = _pin_reference(arm, target)[0][:3, :3]
        ok, *w = chain.chain_wrist_ik(
            tuple(R_d.ravel()), q, q[3:], p.q_min, p.q_max, *p.kernel_args()
        )
        assert ok
        np.testing.assert_allclose(w, target[3:], atol=1e-9)  # the nearest solution
        R = _pin_reference(arm, np.r_[q[:3], w])[0][:3, :3]
        np.testing.assert_allclose(R, R_d, atol=1e-12)


def test_wrist_ik_solves_at_the_wrist_singularity(arms):
    _, p = arms["zebra"]
    for q in _away_from_limits(p, 40, seed=18):
        target = q.copy()
        target[4] = 0.0
        R_d, _ = zebra.fk_wrist(target, L1, L2)
        ok, *w = chain.chain_wrist_ik(R_d, q, q[3:], p.q_min, p.q_max, *p.kernel_args())
        assert ok
        R, _ = zebra.fk_wrist(np.r_[q[:3], w], L1, L2)
        np.testing.assert_allclose(R, R_d, atol=1e-12)


def test_wrist_ik_reports_what_it_cannot_solve(arms):
    _, p = arms["zebra"]
    q = np.deg2rad([0.0, 45.0, -180.0, 180.0, -45.0, 90.0])
    args = (q, q[3:], p.q_min, p.q_max, *p.kernel_args())
    beyond = q.copy()
    beyond[4] = np.deg2rad(120.0)  # q5 beyond its 100 deg, and no other branch fits
    R_far, _ = zebra.fk_wrist(beyond, L1, L2)
    ok_ref, *_ = zebra.wrist_ik(R_far, *q, *p.q_min[3:], *p.q_max[3:])
    assert not ok_ref
    assert chain.chain_wrist_ik(R_far, *args) == (False, *q[3:])
    assert not chain.chain_wrist_ik(tuple(2.0 * np.eye(3).ravel()), *args)[0]
    assert not chain.chain_wrist_ik((np.nan,) * 9, *args)[0]
    _, odd = arms["odd"]  # its wrist link is not on the last three joints
    R_d = chain.chain_fk(q, *odd.kernel_args())[0]
    assert not chain.chain_wrist_ik(R_d, q, q[3:], odd.q_min, odd.q_max, *odd.kernel_args())[0]
