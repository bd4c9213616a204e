"""Joint limits under any command, damped least squares near singularities, and the slow-down
and stop above the condition-number thresholds (arm.cond_slow, arm.cond_stop)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uvms.arms import zebra_zero
from uvms.control import ArmController, ArmInputs
from uvms.control.kinematic import dls_solve
from uvms.faults import Fault
from uvms.frames import pose_in_world, zenom_mounting
from uvms.kernels.arm import MIN_SCALE, condition_scale, limit_rates
from uvms.scenarios.schema import ArmSpec
from uvms.tasks import Reference

ARM = zebra_zero()
Q_MIN, Q_MAX = ARM.q_min, ARM.q_max  # table D.1
QD_MAX = np.radians(np.full(6, 90.0))
T = 0.007
ROUNDING = 1e-12  # rad: q + u T evaluated in floating point, the only slack allowed
Q_STAR = np.radians([0.0, 45.0, -180.0, 180.0, -45.0, 90.0])
SETTINGS = settings(derandomize=True, max_examples=100, deadline=None)


def _random_commands(n, seed):
    """n joint states within D.1 (a tenth at a limit exactly) and wild finite commands (the
    law faults on a non-finite one before it is limited)."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(Q_MIN, Q_MAX, (n, 6))
    at = rng.random((n, 6)) < 0.1
    q = np.where(at, np.where(rng.random((n, 6)) < 0.5, Q_MIN, Q_MAX), q)
    scale = 10.0 ** rng.uniform(-6, 8, (n, 1))  # 1e-6 to 1e8 rad/s
    u = rng.standard_normal((n, 6)) * scale
    u = np.where(rng.random((n, 6)) < 0.02, 0.0, u)
    return q, u


def limit_joint_rates(q, u, qd_max, q_min, q_max, T, scale=1.0):
    """The kernel :func:`uvms.kernels.arm.limit_rates` row by row: (u_out, limited)."""
    out, limited = np.zeros_like(u), np.zeros(len(u), dtype=bool)
    for i in range(len(u)):
        limited[i] = limit_rates(out[i], q[i], u[i], scale, qd_max, q_min, q_max, T)
    return out, limited


def test_a_hundred_thousand_random_commands_never_leave_the_limits():
    q, u = _random_commands(100_000, seed=6)
    u_out, limited = limit_joint_rates(q, u, QD_MAX, Q_MIN, Q_MAX, T)
    assert np.all(np.isfinite(u_out))
    assert np.all(np.abs(u_out) <= QD_MAX)  # exactly: never over the speed limit
    q_next = q + u_out * T
    assert np.all(q_next <= Q_MAX + ROUNDING) and np.all(q_next >= Q_MIN - ROUNDING)
    # within the limits and not cut, a command passes unchanged
    free = ~limited
    assert np.array_equal(u_out[free], u[free]) and free.sum() > 1000
    assert limited.sum() > 1000  # (and many were cut)


def test_speed_scaling_keeps_the_direction():
    q, u = _random_commands(100_000, seed=7)
    q = np.full_like(q, 0.5) * (Q_MIN + Q_MAX)  # mid-range, and a short T below:
    u_out, _ = limit_joint_rates(q, u, QD_MAX, Q_MIN, Q_MAX, 1e-6)  # only the speed limit acts
    norm = np.linalg.norm(u, axis=1)
    moving = norm > 0
    cos = np.sum(u_out * u, axis=1)[moving] / (np.linalg.norm(u_out, axis=1)[moving] * norm[moving])
    assert np.all(cos > 1.0 - 1e-12)
    assert np.allclose(np.max(np.abs(u_out) / QD_MAX, axis=1)[norm > QD_MAX[0] * 2], 1.0)


def test_a_slowed_command_keeps_the_slowed_limits():
    """With the speed factor s of a near-singular Jacobian, u s is limited to qd_max s."""
    q, u = _random_commands(2000, seed=8)
    q = np.full_like(q, 0.5) * (Q_MIN + Q_MAX)
    u_out, _ = limit_joint_rates(q, u, QD_MAX, Q_MIN, Q_MAX, 1e-6, scale=0.25)
    assert np.all(np.abs(u_out) <= 0.25 * QD_MAX)
    small = np.all(np.abs(u) * 0.25 < 0.25 * QD_MAX, axis=1)
    assert np.allclose(u_out[small], 0.25 * u[small], rtol=1e-15, atol=0)


class _Run:
    """An arm controller and its state carried between steps (the tests' convenience)."""

    def __init__(self, ctl: ArmController) -> None:
        self.ctl, self.state = ctl, ctl.init_state()
        self.qd_max = np.radians(np.resize(np.array(ctl.spec.qd_max_deg_s), 6))

    def step(self, inp: ArmInputs):
        self.state, out = self.ctl.step(self.state, inp)
        return out


def _controller(**kw):
    spec = ArmSpec(frame="world", selection=(0.0, 0.0, 0.0), orientation="open_loop", **kw)
    return _Run(ArmController(ARM, zenom_mounting(), spec, tip_stiffness=800.0))


finite = st.floats(-1e6, 1e6, allow_nan=False)
vectors = st.lists(st.one_of(finite, st.sampled_from([1e300, -1e300])), min_size=3, max_size=3)


@SETTINGS
@given(
    st.lists(st.floats(0.0, 1.0), min_size=6, max_size=6),
    vectors,
    vectors,
    st.lists(st.floats(-500, 500, allow_nan=False), min_size=6, max_size=6),
)
def test_the_controller_commands_stay_within_the_limits(frac, x_ref, v_ref, wrench):
    """Any posture within D.1, any reference (up to 1e300 m), any wrench below the force
    limit: a finite command within the speed limits that keeps q + u T within D.1."""
    q = Q_MIN + np.array(frac) * (Q_MAX - Q_MIN)
    ctl = _controller(velocity_feedforward=True, force_limit_n=1e9)
    T0 = pose_in_world(ARM.fk(Q_STAR), np.zeros(3), zenom_mounting())
    ref = Reference(np.array(x_ref), np.array(v_ref), T0[:3, :3], np.zeros(3))
    for _ in range(3):
        out = ctl.step(ArmInputs(q, np.zeros(3), np.zeros(3), np.array(wrench), ref))
        assert np.all(np.isfinite(out.u)) and np.all(np.abs(out.u) <= ctl.qd_max)
        q_next = q + out.u * T
        assert np.all(q_next <= Q_MAX + ROUNDING) and np.all(q_next >= Q_MIN - ROUNDING)
        q = np.clip(q_next, Q_MIN, Q_MAX)


def test_an_infinite_reference_velocity_stops_the_arm():
    """A non-finite task velocity never reaches the joints: zero command, a latched fault."""
    ctl = _controller(velocity_feedforward=True)
    T0 = pose_in_world(ARM.fk(Q_STAR), np.zeros(3), zenom_mounting())
    ref = Reference(T0[:3, 3], np.array([np.inf, 0, 0]), T0[:3, :3], np.zeros(3))
    out = ctl.step(ArmInputs(Q_STAR, np.zeros(3), np.zeros(3), np.zeros(6), ref))
    assert np.all(out.u == 0.0) and out.fault is Fault.TASK_VELOCITY
    good = ref._replace(x_dot_w=np.zeros(3))
    out = ctl.step(ArmInputs(Q_STAR, np.zeros(3), np.zeros(3), np.zeros(6), good))
    assert np.all(out.u == 0.0) and out.fault is Fault.TASK_VELOCITY  # latched


@SETTINGS
@given(
    st.floats(0.0, 0.05),
    st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3),
    st.integers(0, 2**32 - 1),
)
def test_dls_is_bounded_by_the_damping_near_a_singularity(s_min, b, seed):
    """A = U diag(1, 0.5, s_min) V^T: damped least squares gives |x| <= |b| / (2 lambda)
    whenever lambda > 0, where a plain solve would give |b| / s_min (infinite at s_min = 0)."""
    rng = np.random.default_rng(seed)
    U, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    V, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    A = U @ np.diag([1.0, 0.5, s_min]) @ V.T
    b = np.array(b)
    x, damped = dls_solve(A, b, 0.02, 0.02)
    assert np.all(np.isfinite(x))
    s = np.linalg.svd(A, compute_uv=False)[-1]
    if s < 0.02 * (1 - 1e-9):
        lam = 0.02 * math.sqrt(1.0 - (s / 0.02) ** 2)
        assert damped and np.linalg.norm(x) <= np.linalg.norm(b) / (2 * lam) * (1 + 1e-9)
    else:
        assert np.linalg.norm(x) <= np.linalg.norm(b) / s * (1 + 1e-9)


def test_condition_scale_is_one_then_linear_then_zero():
    assert MIN_SCALE == 0.1
    assert condition_scale(1.0, 100.0, 1000.0, MIN_SCALE) == 1.0
    assert condition_scale(100.0, 100.0, 1000.0, MIN_SCALE) == 1.0
    assert condition_scale(550.0, 100.0, 1000.0, MIN_SCALE) == pytest.approx(0.55)
    assert condition_scale(999.999, 100.0, 1000.0, MIN_SCALE) == pytest.approx(0.1, abs=1e-5)
    for cond in (1000.0, 1e17, math.inf, math.nan):
        assert condition_scale(cond, 100.0, 1000.0, MIN_SCALE) == 0.0


def _stretch(ctl, n=2000):
    """Pull the tool 0.5 m out, beyond reach: the elbow goes to q3 = -90 deg (the
    singularity of J11, also the limit of D.1). Returns the outputs, step by step."""
    T0 = pose_in_world(ARM.fk(Q_STAR), np.zeros(3), zenom_mounting())
    ref = Reference(T0[:3, 3] + [0.5, 0.0, 0.0], np.zeros(3), T0[:3, :3], np.zeros(3))
    q, outs = Q_STAR.copy(), []
    for _ in range(n):
        out = ctl.step(ArmInputs(q, np.zeros(3), np.zeros(3), np.zeros(6), ref))
        outs.append(out)
        q = np.clip(q + out.u * T, Q_MIN, Q_MAX)
        if out.fault:
            break
    return outs, q


def test_near_the_elbow_singularity_the_arm_slows_then_stops():
    outs, q = _stretch(_controller())
    cond = np.array([o.cond for o in outs])
    scale = np.array([o.speed_scale for o in outs])
    speed = np.array([np.max(np.abs(o.u) / QD_MAX) for o in outs])
    assert outs[-1].fault is Fault.COND_STOP and outs[-1].fault_value == outs[-1].cond
    assert cond[-1] >= 1000.0 and np.all(cond[:-1] < 1000.0)
    assert np.all(scale[cond <= 100.0] == 1.0)
    slow = (cond > 100.0) & (cond < 1000.0)
    assert slow.sum() >= 3
    assert np.allclose(scale[slow], 1.0 - 0.9 * (cond[slow] - 100.0) / 900.0)
    assert np.all(speed[slow] <= scale[slow] + 1e-12)  # never faster than allowed
    assert np.all(outs[-1].u == 0.0)
    assert np.degrees(q[2]) < -90.0 + 1.0  # it got close to the stretched elbow ...
    assert ARM.within_limits(q)  # ... within the limits


def test_without_the_thresholds_it_runs_into_the_singularity():
    """The same pull with the thresholds out of the way: the condition number passes 1e4,
    which the default cond_stop = 1000 prevents (the test above)."""
    outs, _ = _stretch(_controller(cond_slow=1e15, cond_stop=1e16), n=600)
    assert max(o.cond for o in outs) > 1e4 and not any(o.fault for o in outs[:-1])
