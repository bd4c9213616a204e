"""uvms.kernels.pid (6.6): a hand-computed sequence, and the clamping anti-windup."""

import math

import pytest

from uvms.kernels.pid import init_pid_state, pid_step

INF = (math.inf,) * 3


def test_hand_computed_sequence():
    st = init_pid_state()
    kp, ki, kd, dt = (2.0, 1.0, 0.0), (0.5, 0.0, 0.0), (0.1, 0.0, 0.0), 0.1
    u = pid_step(st, kp, ki, kd, INF, (1.0, 2.0, 3.0), dt)
    # first step: no derivative; integral 0.1 -> 2 (1 + 0.5 * 0.1) = 2.1
    assert u[0] == pytest.approx(2.1) and u[1] == pytest.approx(2.0) and u[2] == 0.0
    u = pid_step(st, kp, ki, kd, INF, (0.5, 2.0, 3.0), dt)
    # e_dot = (0.5 - 1) / 0.1 = -5; integral 0.15 -> 2 (0.5 + 0.1 (-5) + 0.5 0.15) = 0.15
    assert u[0] == pytest.approx(0.15)
    assert st.integral[0] == pytest.approx(0.15) and st.e_prev[0] == 0.5


def test_clamping_holds_the_integral_while_saturated():
    st = init_pid_state()
    kp, ki, kd, lim = (1.0,) * 3, (10.0,) * 3, (0.0,) * 3, (1.0, 1.0, 1.0)
    for _ in range(20):  # e = 2 drives u to the limit at once: the integral stays at 0
        u = pid_step(st, kp, ki, kd, lim, (2.0, 0.0, 0.0), 0.01)
    assert u[0] == 1.0 and st.saturated[0] == 1.0 and st.integral[0] == 0.0
    # the error reverses: u leaves the limit at once (no wound-up integral to unwind)
    u = pid_step(st, kp, ki, kd, lim, (-0.5, 0.0, 0.0), 0.01)
    assert u[0] == pytest.approx(-0.5 + 10.0 * (-0.005))
    # without the limit the integral would have grown: 20 * 2 * 0.01 = 0.4
    free = init_pid_state()
    for _ in range(20):
        pid_step(free, kp, ki, kd, INF, (2.0, 0.0, 0.0), 0.01)
    assert free.integral[0] == pytest.approx(0.4)
