"""uvms.kernels.tasks: s_dot against finite differences of s(t) for every profile, the line
and the circle's velocity against finite differences, the force reference's derivative."""

import math

import numpy as np
import pytest

from uvms.kernels import records
from uvms.kernels.tasks import force_reference, task_reference, timing
from uvms.scenarios.schema import TaskSpec, TimingSpec

H = 1e-6


@pytest.mark.parametrize("profile", ["cycloidal", "quintic", "trapezoid"])
def test_s_dot_is_the_derivative_of_s(profile):
    tm = records.record(TimingSpec(t_start_s=1.0, t_end_s=9.0, profile=profile, ramp_s=2.0))
    assert timing(tm, 0.5) == (0.0, 0.0) and timing(tm, 9.5) == (1.0, 0.0)
    for t in np.linspace(1.01, 8.99, 37):
        s, s_dot = timing(tm, t)
        fd = (timing(tm, t + H)[0] - timing(tm, t - H)[0]) / (2 * H)
        assert abs(s_dot - fd) < 1e-7, t
        assert 0.0 <= s <= 1.0
    assert abs(timing(tm, 5.0)[0] - 0.5) < 1e-12  # every profile is symmetric


def test_trapezoid_cruises_at_constant_speed():
    tm = records.record(TimingSpec(t_start_s=0.0, t_end_s=10.0, profile="trapezoid", ramp_s=2.0))
    assert timing(tm, 4.0)[1] == pytest.approx(1.0 / 8.0)  # v = 1 / (T - r)


def _ref(task, t, x0, R0, c=(0.0,) * 3, a=(0.0, 0.0, 1.0), angle=0.0):
    return task_reference(task, x0, R0, c, a, angle, t)


def test_line_and_circle_velocities_match_finite_differences():
    x0 = (0.3, -0.1, 0.2)
    R0 = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    line = records.record(TaskSpec(kind="line", displacement_m=(0.0, -0.5, 0.1)))
    circle = records.record(TaskSpec(kind="circle"))
    c, a, ang = (0.5, 0.0, 0.0), (0.0, 0.0, 1.0), 2 * math.pi
    for t in (3.5, 10.0, 18.2):
        x, xd, _, _ = _ref(line, t, x0, R0)
        fd = (np.array(_ref(line, t + H, x0, R0)[0]) - _ref(line, t - H, x0, R0)[0]) / (2 * H)
        np.testing.assert_allclose(xd, fd, atol=1e-7)
        x, xd, R, omega = _ref(circle, t, x0, R0, c, a, ang)
        xp = np.array(_ref(circle, t + H, x0, R0, c, a, ang)[0])
        xm = np.array(_ref(circle, t - H, x0, R0, c, a, ang)[0])
        np.testing.assert_allclose(xd, (xp - xm) / (2 * H), atol=1e-7)
        # on the circle about the axis through c: the distance to the axis is kept
        r0 = np.hypot(x0[0] - c[0], x0[1] - c[1])
        assert abs(np.hypot(x[0] - c[0], x[1] - c[1]) - r0) < 1e-12
        Rm = np.array(R).reshape(3, 3)
        np.testing.assert_allclose(Rm.T @ Rm, np.eye(3), atol=1e-12)
    assert np.allclose(_ref(circle, 25.0, x0, R0, c, a, ang)[0], x0)  # a full turn


def test_force_reference_rises_with_its_derivative():
    assert force_reference(5.0, 0.0, 0.3) == (5.0, 0.0)
    assert force_reference(5.0, 2.0, -1.0) == (0.0, 0.0)
    assert force_reference(5.0, 2.0, 1.0)[0] == pytest.approx(2.5)
    for t in (0.1, 0.9, 1.7):
        fd = (force_reference(5.0, 2.0, t + H)[0] - force_reference(5.0, 2.0, t - H)[0]) / (2 * H)
        assert abs(force_reference(5.0, 2.0, t)[1] - fd) < 1e-6
