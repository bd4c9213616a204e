"""Tests of uvms.control.pid: the PID of (6.6), u = Kp [e + Kd e_dot + Ki int(e) dt].

Reference values are computed by hand from (6.6) with a forward-Euler integral (the current
error included) and a backward-difference derivative that is zero on the first step.

The PID's state is explicit (``state, u = pid.step(state, e)``); :class:`_Run` below carries
it from step to step for these tests.
"""

import numpy as np
import pytest

from uvms.control.pid import Pid, PidGains


class _Run:
    """A PID and its state carried between steps (the tests' convenience, not the API's)."""

    def __init__(self, gains: PidGains, dt: float) -> None:
        self.pid = Pid(gains, dt)
        self.state = self.pid.init_state()

    def step(self, e):
        self.state, u = self.pid.step(self.state, e)
        return u

    def reset(self, integral=None) -> None:
        self.state = self.pid.init_state(integral)

    @property
    def integral(self):
        return self.pid.integral(self.state)

    @property
    def saturated(self):
        return self.pid.saturated(self.state)


def _hand_pid(kp, ki, kd, dt, errors):
    """(6.6) for one axis, unclipped, written out as a plain loop over scalar errors."""
    out, integral, e_prev = [], 0.0, None
    for e in errors:
        integral += e * dt
        e_dot = 0.0 if e_prev is None else (e - e_prev) / dt
        out.append(kp * (e + kd * e_dot + ki * integral))
        e_prev = e
    return np.array(out)


def test_three_steps_match_hand_computation():
    # kp = 2, ki = 0.5 1/s, kd = 0.1 s, dt = 0.1 s, e = 1, 3, -2:
    # 1: I = 0.1, e_dot = 0         -> u = 2 (1 + 0 + 0.05)    = 2.1
    # 2: I = 0.4, e_dot = 20        -> u = 2 (3 + 2 + 0.2)     = 10.4
    # 3: I = 0.2, e_dot = -50       -> u = 2 (-2 - 5 + 0.1)    = -13.8
    pid = _Run(PidGains.of(2.0, 0.5, 0.1), dt=0.1)
    u = [float(pid.step(np.array([e]))[0]) for e in (1.0, 3.0, -2.0)]
    np.testing.assert_allclose(u, [2.1, 10.4, -13.8], rtol=1e-12)
    np.testing.assert_allclose(pid.integral, [0.2], rtol=1e-12)


def test_random_error_sequence_matches_formula_per_axis():
    rng = np.random.default_rng(66)
    kp = np.array([2.0, -0.05, 15.0])
    ki = np.array([0.3, 0.1, 0.14142])
    kd = np.array([0.1, 0.0, 0.02])
    dt = 0.007
    errors = rng.normal(size=(50, 3))
    pid = _Run(PidGains.of(kp, ki, kd), dt)
    got = np.array([pid.step(e) for e in errors])
    for i in range(3):
        want = _hand_pid(kp[i], ki[i], kd[i], dt, errors[:, i])
        np.testing.assert_allclose(got[:, i], want, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(pid.integral, errors.sum(axis=0) * dt, rtol=1e-12)
    assert not pid.saturated.any()


def test_first_step_has_no_derivative_kick():
    # A pure-D controller (ki = 0) on a step of the error: zero on the first step.
    pid = _Run(PidGains.of(1.0, 0.0, 5.0), dt=0.01)
    assert pid.step(np.array([3.0]))[0] == pytest.approx(3.0)
    # Second step: e_dot = (4 - 3) / 0.01 = 100 -> u = 4 + 5 * 100.
    assert pid.step(np.array([4.0]))[0] == pytest.approx(504.0)


def test_zero_kp_switches_the_axis_off():
    pid = _Run(PidGains.of([0.0, 1.0], ki=[2.0, 2.0], kd=[0.5, 0.5]), dt=0.1)
    for e in ([1.0, 1.0], [5.0, -3.0], [-2.0, 0.5]):
        u = pid.step(np.array(e))
        assert u[0] == 0.0
        assert u[1] != 0.0


def test_zero_ki_and_kd_leave_a_proportional_controller():
    pid = _Run(PidGains.of([3.0, -2.0]), dt=0.05)
    for e in ([1.0, 2.0], [-4.0, 0.25], [0.0, 7.0]):
        np.testing.assert_allclose(pid.step(np.array(e)), [3.0 * e[0], -2.0 * e[1]])


def test_reset_zeroes_the_integral_and_forgets_the_previous_error():
    gains = PidGains.of([1.0, 2.0], ki=[1.0, 0.5], kd=[0.2, 0.3])
    pid = _Run(gains, dt=0.1)
    for e in ([1.0, -1.0], [2.0, 3.0], [0.5, 0.5]):
        pid.step(np.array(e))
    assert np.any(pid.integral != 0.0)
    pid.reset()
    np.testing.assert_array_equal(pid.integral, [0.0, 0.0])
    assert not pid.saturated.any()
    fresh = _Run(gains, dt=0.1)
    for e in ([4.0, -2.0], [1.0, 1.0]):
        np.testing.assert_array_equal(pid.step(np.array(e)), fresh.step(np.array(e)))


def test_reset_to_a_given_integral():
    pid = _Run(PidGains.of(2.0, ki=0.5), dt=0.1)
    pid.reset(integral=np.array([4.0]))
    # I = 4 + 1 * 0.1 -> u = 2 (1 + 0.5 * 4.1) = 6.1
    assert pid.step(np.array([1.0]))[0] == pytest.approx(6.1)
    with pytest.raises(ValueError, match="integral"):
        pid.reset(integral=np.zeros(2))


def test_step_keeps_its_own_copy_of_the_error():
    pid = _Run(PidGains.of(1.0, kd=1.0), dt=1.0)
    e = np.array([1.0])
    pid.step(e)
    e[0] = 100.0  # mutate the caller's array after the step
    # derivative uses the stored 1.0: u = 2 + (2 - 1) / 1 = 3
    assert pid.step(np.array([2.0]))[0] == pytest.approx(3.0)


def test_output_is_clipped_to_the_limits():
    pid = _Run(PidGains.of([10.0, 10.0, 10.0], u_max=[1.0, 2.0, 3.0]), dt=0.1)
    u = pid.step(np.array([1.0, -1.0, 0.1]))
    np.testing.assert_allclose(u, [1.0, -2.0, 1.0])
    np.testing.assert_array_equal(pid.saturated, [True, True, False])


def test_integral_freezes_while_clipped_in_the_same_direction():
    # kp = 1, ki = 1, u_max = 1, e = 2: u_raw = 2 + I > 1 every step, so I must stay 0.
    pid = _Run(PidGains.of(1.0, ki=1.0, u_max=1.0), dt=0.1)
    for _ in range(20):
        u = pid.step(np.array([2.0]))
        assert u[0] == 1.0
        assert pid.saturated[0]
        assert pid.integral[0] == 0.0
    # error reverses and the output leaves the limit: integration resumes from 0.
    u = pid.step(np.array([-0.5]))
    assert pid.integral[0] == pytest.approx(-0.05)
    assert u[0] == pytest.approx(-0.5 - 0.05)


def test_integral_freezes_on_the_negative_limit_too():
    pid = _Run(PidGains.of(1.0, ki=1.0, u_max=1.0), dt=0.1)
    for _ in range(10):
        assert pid.step(np.array([-3.0]))[0] == -1.0
    assert pid.integral[0] == 0.0


def test_integral_resumes_when_the_error_reverses_while_still_clipped():
    # A wound-up integral I = 5 keeps the output at +u_max; an opposite error must unwind it.
    pid = _Run(PidGains.of(1.0, ki=1.0, u_max=1.0), dt=0.1)
    pid.reset(integral=np.array([5.0]))
    u = pid.step(np.array([0.5]))  # pushes further out: frozen
    assert u[0] == 1.0
    assert pid.integral[0] == 5.0
    for k in range(1, 4):
        u = pid.step(np.array([-0.5]))  # u_raw = -0.5 + I still > 1, yet I decreases
        assert u[0] == 1.0
        assert pid.saturated[0]
        assert pid.integral[0] == pytest.approx(5.0 - 0.05 * k)


def test_integral_builds_up_until_the_limit_then_holds():
    # e = 0.4, dt = 0.1, kp = ki = 1: u_k = 0.4 + 0.04 k, at most 1.0 for k <= 15, 1.04 at 16.
    pid = _Run(PidGains.of(1.0, ki=1.0, u_max=1.02), dt=0.1)
    for k in range(1, 16):
        u = pid.step(np.array([0.4]))
        assert u[0] == pytest.approx(0.4 + 0.04 * k)
        assert not pid.saturated[0]
    for _ in range(5):
        u = pid.step(np.array([0.4]))
        # the integral stops at its last unclipped value 15 * 0.04 = 0.6; the output stays
        # between that step's 1.0 and the limit 1.02
        assert pid.integral[0] == pytest.approx(0.6)
        assert 1.0 - 1e-12 <= u[0] <= 1.02


def test_negative_kp_force_loop_also_freezes():
    # Force gains are negative (compression negative): kp = -1, ki = 1, e = 2 -> u_raw = -2.2.
    pid = _Run(PidGains.of(-1.0, ki=1.0, u_max=1.0), dt=0.1)
    for _ in range(5):
        assert pid.step(np.array([2.0]))[0] == -1.0
    assert pid.integral[0] == 0.0
    # reversed error drives the output away from the limit and integrates
    pid.step(np.array([-0.5]))
    assert pid.integral[0] == pytest.approx(-0.05)


def test_clamping_is_per_axis():
    pid = _Run(PidGains.of([1.0, 1.0], ki=[1.0, 1.0], u_max=[1.0, np.inf]), dt=0.1)
    for _ in range(10):
        pid.step(np.array([2.0, 2.0]))
    assert pid.integral[0] == 0.0
    assert pid.integral[1] == pytest.approx(2.0)
    np.testing.assert_array_equal(pid.saturated, [True, False])


def test_gains_of_broadcasts_scalars():
    g = PidGains.of([1.0, 2.0, 3.0], ki=0.5, kd=0.25, u_max=4.0)
    assert g.n == 3
    np.testing.assert_array_equal(g.kp, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(g.ki, [0.5, 0.5, 0.5])
    np.testing.assert_array_equal(g.kd, [0.25, 0.25, 0.25])
    np.testing.assert_array_equal(g.u_max, [4.0, 4.0, 4.0])
    g1 = PidGains.of(7.0)
    assert g1.n == 1
    np.testing.assert_array_equal(g1.ki, [0.0])
    np.testing.assert_array_equal(g1.kd, [0.0])
    np.testing.assert_array_equal(g1.u_max, [np.inf])


def test_gains_are_read_only():
    g = PidGains.of([1.0, 2.0], ki=[0.1, 0.2], kd=[0.0, 0.3], u_max=[1.0, 2.0])
    for name in ("kp", "ki", "kd", "u_max"):
        with pytest.raises(ValueError):
            getattr(g, name)[0] = 99.0


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"kp": [1.0, np.nan]}, "kp"),
        ({"kp": [[1.0, 2.0]]}, "kp"),
        ({"kp": [1.0, 2.0], "ki": [1.0, 2.0, 3.0]}, "ki"),
        ({"kp": [1.0, 2.0], "ki": np.inf}, "ki"),
        ({"kp": [1.0, 2.0], "kd": [1.0, 2.0, 3.0]}, "kd"),
        ({"kp": [1.0, 2.0], "kd": [np.nan, 0.0]}, "kd"),
        ({"kp": [1.0, 2.0], "u_max": [1.0, 2.0, 3.0]}, "u_max"),
        ({"kp": [1.0, 2.0], "u_max": 0.0}, "u_max"),
        ({"kp": [1.0, 2.0], "u_max": [1.0, -1.0]}, "u_max"),
        ({"kp": [1.0, 2.0], "u_max": [np.nan, 1.0]}, "u_max"),
    ],
)
def test_gains_validation_names_the_field(kwargs, field):
    with pytest.raises(ValueError, match=rf"^{field}:"):
        PidGains.of(**kwargs)


@pytest.mark.parametrize("field", ["kp", "ki", "kd", "u_max"])
def test_gains_non_numeric_input_names_the_field(field):
    kwargs = {"kp": [1.0, 2.0], field: "fast"}
    with pytest.raises(ValueError, match=rf"^{field}:"):
        PidGains.of(**kwargs)


def test_pid_rejects_bad_dt_and_wrong_error_shape():
    g = PidGains.of([1.0, 2.0])
    for dt in (0.0, -0.1, np.nan):
        with pytest.raises(ValueError, match="dt"):
            Pid(g, dt)
    pid = _Run(g, 0.1)
    for e in (np.zeros(3), np.zeros(1), np.zeros((2, 1)), 1.0):
        with pytest.raises(ValueError, match="^e:"):
            pid.step(e)


def test_the_state_is_explicit_and_never_changed_in_place():
    """step returns a new state and leaves the one given as it was; init_state is the reset,
    so the same state stepped twice gives the same output twice."""
    pid = Pid(PidGains.of([1.0, 2.0, 3.0, 4.0], ki=1.0, kd=0.5), dt=0.1)
    st0 = pid.init_state()
    e = np.array([1.0, -2.0, 0.5, 3.0])
    st1, u1 = pid.step(st0, e)
    assert np.all(pid.integral(st0) == 0.0)  # untouched
    np.testing.assert_allclose(pid.integral(st1), e * 0.1)
    st1b, u1b = pid.step(st0, e)
    np.testing.assert_array_equal(u1, u1b)
    np.testing.assert_array_equal(u1, [1.0, 2.0, 3.0, 4.0] * (e + 0.1 * e))  # no kick at k = 0
    _, u2 = pid.step(st1, e)  # the second step: e_dot = 0, the integral doubled
    np.testing.assert_allclose(u2, [1.0, 2.0, 3.0, 4.0] * (e + 0.2 * e))
    st_i = pid.init_state(integral=[1.0, 0.0, 0.0, 2.0])
    np.testing.assert_array_equal(pid.integral(st_i), [1.0, 0.0, 0.0, 2.0])
