"""Closed-loop error dynamics of the arm laws against their theory (4.26, 4.33, 4.45, 5.10).

Fixed base (vehicle at rest at the origin), ideal joints (q_dot = u, 4.22), the controller
stepped at its period with the command held: the discrete loop e_{k+1} = (1 - K T) e_k has
the exponent -ln(1 - K T) / T, which tends to K as T -> 0.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from uvms.arms import from_urdf, zebra_zero, zebra_zero_urdf_path
from uvms.contact import CompliantTip, Plane, contact, contact_wrench_in_wrist
from uvms.control import ArmController, ArmInputs
from uvms.frames import pose_in_world, zenom_mounting
from uvms.scenarios.schema import ArmSpec, Gains
from uvms.tasks import Reference

Q_STAR = np.radians([0.0, 45.0, -180.0, 180.0, -45.0, 90.0])
ETA0 = np.zeros(3)


def _pose(arm, q):
    return pose_in_world(arm.fk(q), ETA0, zenom_mounting())


def _run(arm, spec, ref, q0, n, wrench_fn=None, f_d=0.0):
    """Closed loop at the controller's period; returns (errors (n, 3), orientation errors, q)."""
    ctl = ArmController(arm, zenom_mounting(), spec, tip_stiffness=800.0)
    st = ctl.init_state()
    q = np.array(q0, dtype=float)
    e_x, e_f, ori = [], [], []
    for _ in range(n):
        wrench = np.zeros(6) if wrench_fn is None else wrench_fn(q)
        st, out = ctl.step(st, ArmInputs(q, ETA0, np.zeros(3), wrench, ref, f_d, 0.0))
        e_x.append(out.e_x_r)
        e_f.append(out.e_f_r)
        ori.append(out.ori_err)
        q = q + out.u * spec.period_s
    return np.array(e_x), np.array(e_f), np.array(ori), q


def _rate(e: np.ndarray, period: float) -> float:
    """Fitted exponent (1/s) of a decaying sequence |e_k|: least squares on log|e|."""
    k = np.arange(e.size)
    slope = np.polyfit(k, np.log(np.abs(e)), 1)[0]
    return -slope / period


def _spec(**kw) -> ArmSpec:
    base = dict(
        frame="world",
        selection=(0.0, 0.0, 0.0),
        position=Gains((15.0, 15.0, 15.0)),
        force=Gains(),
        orientation="quaternion",
        orientation_gains=Gains((15.0, 15.0, 15.0)),
    )
    base.update(kw)
    return ArmSpec(**base)


@pytest.mark.parametrize("orientation", ["open_loop", "rpy", "quaternion"])
def test_position_error_decays_at_K_pm(orientation):
    """(4.33): e_x decays at K_pm; at T = 1 ms the fitted exponent is within 5 % of K_pm."""
    arm = zebra_zero()
    T0 = _pose(arm, Q_STAR)
    x_d = T0[:3, 3] + np.array([0.01, -0.02, 0.015])
    ref = Reference(x_d, np.zeros(3), T0[:3, :3], np.zeros(3))
    spec = _spec(period_s=0.001, orientation=orientation)
    e, _, ori, _ = _run(arm, spec, ref, Q_STAR, 300)
    for axis in range(3):
        assert _rate(e[:, axis], 0.001) == pytest.approx(15.0, rel=0.05)
    assert ori.max() < 1e-3  # orientation held while the position moves


def test_position_rate_at_7_ms_is_the_discrete_one():
    """At the thesis's 7 ms the loop is discrete: exponent -ln(1 - K T)/T = 15.85 1/s."""
    arm = zebra_zero()
    T0 = _pose(arm, Q_STAR)
    ref = Reference(T0[:3, 3] + np.array([0.0, -0.02, 0.0]), np.zeros(3), T0[:3, :3], np.zeros(3))
    e, _, _, _ = _run(arm, _spec(orientation="open_loop"), ref, Q_STAR, 60)
    expected = -math.log(1 - 15.0 * 0.007) / 0.007
    assert _rate(e[:, 1], 0.007) == pytest.approx(expected, rel=0.01)


def _rotated(R: np.ndarray, rotvec) -> np.ndarray:
    return Rotation.from_rotvec(rotvec).as_matrix() @ R


@pytest.mark.parametrize("orientation", ["rpy", "quaternion"])
def test_orientation_converges_from_30_deg(orientation):
    """(4.45): the closed-loop orientation law brings a 30 deg error to zero, position held."""
    arm = zebra_zero()
    T0 = _pose(arm, Q_STAR)
    axis = np.array([1.0, -2.0, 0.5]) / np.linalg.norm([1.0, -2.0, 0.5])
    R_d = _rotated(T0[:3, :3], math.radians(30.0) * axis)
    ref = Reference(T0[:3, 3], np.zeros(3), R_d, np.zeros(3))
    e, _, ori, q = _run(arm, _spec(orientation=orientation), ref, Q_STAR, 400)
    assert ori[0] == pytest.approx(math.radians(30.0), rel=1e-6)
    assert ori[-1] < 1e-5
    assert np.abs(e[-1]).max() < 1e-6
    assert arm.within_limits(q)


def test_quaternion_error_decays_at_K_om():
    """Small errors: the quaternion loop's angle decays at K_om (T = 1 ms, within 5 %)."""
    arm = zebra_zero()
    T0 = _pose(arm, Q_STAR)
    R_d = _rotated(T0[:3, :3], [0.0, 0.02, 0.01])
    ref = Reference(T0[:3, 3], np.zeros(3), R_d, np.zeros(3))
    _, _, ori, _ = _run(arm, _spec(period_s=0.001), ref, Q_STAR, 200)
    assert _rate(ori, 0.001) == pytest.approx(15.0, rel=0.05)


def test_quaternion_goes_through_pitch_90_deg():
    """A desired tool orientation at RPY pitch 90 deg (the singularity of B.3) is reached by the
    quaternion law from 30 deg away; the RPY angles of the goal are not even defined uniquely."""
    arm = zebra_zero()
    # the tool's z axis points along world +x at q*; a pitch of 90 deg in RPY (B.1) means
    # R[2, 0] = -1: the tool's x axis pointing down
    R_d = Rotation.from_euler("ZYX", [0.0, 89.999, 0.0], degrees=True).as_matrix()
    R_d = R_d @ np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])  # keep the tool roughly along +x
    R0 = _rotated(R_d, math.radians(30.0) * np.array([0.0, 1.0, 0.0]))  # pitch 60 deg
    # start the arm at R0: solve the wrist for it with the open-loop inverse kinematics
    q0 = Q_STAR.copy()
    R_wb = pose_in_world(np.eye(4), ETA0, zenom_mounting())[:3, :3]
    q0[3:] = arm.wrist_ik(R_wb.T @ R0, q0[:3], q0[3:])
    assert abs(np.degrees(np.arcsin(-_pose(arm, q0)[2, 0]))) < 61.0
    ref = Reference(_pose(arm, q0)[:3, 3], np.zeros(3), R_d, np.zeros(3))
    _, _, ori, q = _run(arm, _spec(), ref, q0, 400)
    assert ori[0] == pytest.approx(math.radians(30.0), abs=1e-3)
    assert ori[-1] < 1e-5
    assert arm.within_limits(q)


def test_coupled_law_on_the_urdf_arm():
    """(4.23) with the tool Jacobian of the URDF arm: position and orientation both converge
    at K (T = 1 ms), the law of (4.26) with e = eta^d - eta (sign of 4.25 corrected)."""
    arm = from_urdf(zebra_zero_urdf_path(), "base_link", "tool_link", wrist_link="wrist_link")
    T0 = _pose(arm, Q_STAR)
    R_d = _rotated(T0[:3, :3], [0.0, 0.1, 0.05])
    ref = Reference(T0[:3, 3] + np.array([0.01, 0.01, -0.01]), np.zeros(3), R_d, np.zeros(3))
    spec = _spec(period_s=0.001, law="coupled")
    e, _, ori, _ = _run(arm, spec, ref, Q_STAR, 300)
    assert _rate(e[:, 0], 0.001) == pytest.approx(15.0, rel=0.05)
    assert _rate(ori, 0.001) == pytest.approx(15.0, rel=0.05)


def _plane_wrench(arm, plane, tip):
    mounting = zenom_mounting()

    def wrench(q):
        T_we = pose_in_world(arm.fk(q), ETA0, mounting)
        T_wp = pose_in_world(arm.fk_wrist(q), ETA0, mounting)
        c = contact(tip, plane, T_we[:3, 3])
        return contact_wrench_in_wrist(T_wp[:3, :3], T_wp[:3, 3], c.force_w, c.x_tip_w)

    return wrench


def test_force_error_decays_at_K_times_K_fm():
    """(5.10c) with Hooke's law: e_f decays at K |Kp_f| = 800 * 0.05 = 40 1/s (T = 1 ms, 5 %).

    The printed (5.10c) gives the rate as K_fm alone; the tip's stiffness K multiplies it."""
    arm = zebra_zero()
    x0 = _pose(arm, Q_STAR)[:3, 3]
    plane = Plane(x0 - np.array([0.01, 0.0, 0.0]), [-1.0, 0.0, 0.0])  # 8 N at the start
    tip = CompliantTip(800.0)
    T0 = _pose(arm, Q_STAR)
    ref = Reference(x0, np.zeros(3), T0[:3, :3], np.zeros(3))
    spec = _spec(
        period_s=0.001,
        frame="wrist",
        selection=(0.0, 0.0, 1.0),
        position=Gains((15.0, 15.0, 0.0)),
        force=Gains((0.0, 0.0, -0.05)),
        orientation="open_loop",
    )
    _, e_f, _, q = _run(arm, spec, ref, Q_STAR, 300, _plane_wrench(arm, plane, tip), f_d=10.0)
    assert e_f[0, 2] == pytest.approx(-2.0, rel=1e-3)  # f^d - f = -10 - (-8)
    assert _rate(e_f[:, 2], 0.001) == pytest.approx(800.0 * 0.05, rel=0.05)
    assert abs(e_f[-1, 2]) < 1e-3


def test_force_integral_removes_steady_error_with_wrong_stiffness():
    """With the tip twice as stiff as the feed-forward assumes, the integral (Ki of table 7.1)
    still brings the force to 10 N."""
    arm = zebra_zero()
    x0 = _pose(arm, Q_STAR)[:3, 3]
    plane = Plane(x0 - np.array([0.005, 0.0, 0.0]), [-1.0, 0.0, 0.0])
    tip = CompliantTip(1600.0)
    T0 = _pose(arm, Q_STAR)
    ref = Reference(x0, np.zeros(3), T0[:3, :3], np.zeros(3))
    spec = _spec(
        frame="wrist",
        selection=(0.0, 0.0, 1.0),
        position=Gains((15.0, 15.0, 0.0)),
        force=Gains((0.0, 0.0, -0.05), (0.0, 0.0, 0.1)),
        orientation="open_loop",
    )
    _, e_f, _, _ = _run(arm, spec, ref, Q_STAR, 600, _plane_wrench(arm, plane, tip), f_d=10.0)
    assert abs(e_f[-1, 2]) < 0.05


def test_unreachable_reference_uses_damped_least_squares_and_stays_finite():
    """A goal 0.5 m beyond reach: the arm stretches to its boundary without NaN, the DLS flag
    is raised near the singularity and the joints stay within their limits."""
    arm = zebra_zero()
    T0 = _pose(arm, Q_STAR)
    ref = Reference(T0[:3, 3] + np.array([0.5, 0.0, 0.0]), np.zeros(3), T0[:3, :3], np.zeros(3))
    ctl = ArmController(arm, zenom_mounting(), _spec(orientation="open_loop"), 800.0)
    st = ctl.init_state()
    q = Q_STAR.copy()
    flags = []
    for _ in range(600):
        st, out = ctl.step(st, ArmInputs(q, ETA0, np.zeros(3), np.zeros(6), ref))
        assert np.all(np.isfinite(out.u))
        flags.append((out.dls, out.limited))
        q = q + out.u * 0.007
    assert arm.within_limits(q)
    assert any(d for d, _ in flags)
    reach = np.linalg.norm(_pose(arm, q)[:3, 3] - T0[:3, 3])
    assert reach > 0.1  # it did go out towards the goal


def test_vehicle_motion_feed_forward_cancels_base_motion():
    """(4.31): with the base moving and turning, the feed-forward of x_dot_ffv keeps the tool on
    a held reference: error after 1 s of motion is below what the PID alone would leave."""
    arm = zebra_zero()
    mounting = zenom_mounting()
    T0 = _pose(arm, Q_STAR)
    ref = Reference(T0[:3, 3], np.zeros(3), T0[:3, :3], np.zeros(3))
    ctl = ArmController(arm, mounting, _spec(orientation="open_loop"), 800.0)
    st = ctl.init_state()
    q, eta = Q_STAR.copy(), np.zeros(3)
    eta_dot = np.array([0.02, -0.03, 0.05])
    T = 0.007
    for _ in range(150):
        st, out = ctl.step(st, ArmInputs(q, eta, eta_dot, np.zeros(6), ref))
        q, eta = q + out.u * T, eta + eta_dot * T
    x = pose_in_world(arm.fk(q), eta, mounting)[:3, 3]
    # without feed-forward the lag would be |v| / K = 0.036 / 15 = 2.4 mm; with it, the
    # residual is the one-period hold error only
    assert np.linalg.norm(x - ref.x_w) < 2e-4


def test_a_new_state_forgets_the_surface_frame_of_the_previous_run():
    """frame = "surface": without a normal the law keeps the last surface frame, and before
    any, the wrist's. A new state (init_state) has none: it must start from the wrist frame,
    not from the frame the controller's previous run ended with."""
    arm, M = zebra_zero(), zenom_mounting()
    spec = _spec(frame="surface")
    ctl = ArmController(arm, M, spec, tip_stiffness=800.0)
    T = _pose(arm, Q_STAR)
    ref = Reference(T[:3, 3], np.zeros(3), T[:3, :3], np.zeros(3))
    R_wp = pose_in_world(arm.fk_wrist(Q_STAR), ETA0, M)[:3, :3]

    st = ctl.init_state()

    def step(normal):
        nonlocal st
        st, out = ctl.step(st, ArmInputs(Q_STAR, ETA0, np.zeros(3), np.zeros(6), ref, 0.0,
                                         0.0, normal))  # fmt: skip
        return out

    n_w = np.array([0.0, -1.0, 0.0])
    R_s = step(n_w).R_wr
    assert np.allclose(R_s[:, 2], -n_w)  # z of r presses into the surface
    assert np.allclose(step(None).R_wr, R_s)  # no surface now: the last frame is kept
    st = ctl.init_state()
    assert np.allclose(step(None).R_wr, R_wp)  # a new run: the wrist's frame, not R_s
    assert not np.allclose(R_wp, R_s)  # (the test would not tell them apart otherwise)


def test_the_state_is_explicit_and_never_changed_in_place():
    """step returns a new state and leaves the one given as it was: the same state stepped
    twice gives the same command twice, and the integrators move only in the new state."""
    arm, M = zebra_zero(), zenom_mounting()
    ctl = ArmController(arm, M, _spec(orientation="open_loop",
                                      position=Gains((15.0,) * 3, (1.0,) * 3)), 800.0)  # fmt: skip
    T = _pose(arm, Q_STAR)
    ref = Reference(T[:3, 3] + [0.0, 0.01, 0.0], np.zeros(3), T[:3, :3], np.zeros(3))
    inp = ArmInputs(Q_STAR, ETA0, np.zeros(3), np.zeros(6), ref)
    st0 = ctl.init_state()
    before = st0.copy()
    st1, out1 = ctl.step(st0, inp)
    st1b, out1b = ctl.step(st0, inp)
    assert np.array_equal(st0, before)  # untouched
    assert np.array_equal(out1.u, out1b.u) and np.any(out1.u != 0.0)
    integral = st1[0]["pid_x"]["integral"]
    np.testing.assert_allclose(integral, out1.e_x_r * 0.007, rtol=1e-12)  # forward Euler (6.6)
    assert np.all(st0[0]["pid_x"]["integral"] == 0.0)


@pytest.mark.parametrize("law", ["decoupled", "coupled"])
def test_the_urdf_chain_commands_what_the_closed_form_does(law):
    """The package's zebra_zero.urdf as a serial chain (Pinocchio-built joint axes and
    placements) against the Zebra-Zero in closed form (appendix D): the same commands to
    1e-6 rad/s over a run of a hundred ticks, and the vehicle controller's manipulability."""
    from uvms.control import VehicleController
    from uvms.scenarios.schema import VehicleSpec

    urdf = from_urdf(zebra_zero_urdf_path(), "base_link", "tool_link", wrist_link="wrist_link")
    closed = zebra_zero()
    T0 = _pose(closed, Q_STAR)
    ref = Reference(T0[:3, 3] + np.array([0.01, 0.01, -0.01]), np.zeros(3),
                    _rotated(T0[:3, :3], [0.0, 0.1, 0.05]), np.zeros(3))  # fmt: skip
    spec = _spec(law=law, orientation="quaternion")
    a = ArmController(closed, zenom_mounting(), spec, 800.0)
    b = ArmController(urdf, zenom_mounting(), spec, 800.0)
    sa, sb, q = a.init_state(), b.init_state(), Q_STAR.copy()
    for _ in range(100):
        inp = ArmInputs(q, ETA0, np.zeros(3), np.zeros(6), ref)
        sa, oa = a.step(sa, inp)
        sb, ob = b.step(sb, inp)
        np.testing.assert_allclose(ob.u, oa.u, atol=1e-6, rtol=0)
        q = q + oa.u * spec.period_s
    assert np.linalg.norm(oa.e_x_r) < 0.5 * np.linalg.norm(ref.x_w - T0[:3, 3])  # it moved
    va = VehicleController(closed, zenom_mounting(), VehicleSpec(), Q_STAR)
    vb = VehicleController(urdf, zenom_mounting(), VehicleSpec(), Q_STAR)
    assert vb.w_star == pytest.approx(va.w_star, rel=1e-9)
    assert vb.manipulability(q) == pytest.approx(va.manipulability(q), rel=1e-9)
