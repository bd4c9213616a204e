"""Tests of uvms.tasks: timing profiles, hold / line / circle references, force reference.

Independent references: central finite differences for every rate, hand values of the peak
speeds, and scipy.spatial.transform.Rotation for the rotations about the circle's axis.
"""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from uvms.scenarios.schema import TaskSpec, TimingSpec
from uvms.spatial import rot_to_quat, rot_x, rot_z, unskew
from uvms.tasks import (
    CircleTask,
    HoldTask,
    LineTask,
    Timing,
    axis_rotation,
    force_reference,
    task_from_spec,
)

H = 1e-5  # finite-difference step (s)

TIMINGS = [
    TimingSpec(1.0, 5.0, "cycloidal"),
    TimingSpec(1.0, 5.0, "quintic"),
    TimingSpec(1.0, 5.0, "trapezoid", 1.0),
    TimingSpec(0.0, 20.0, "trapezoid", 3.0),
    TimingSpec(2.0, 6.0, "trapezoid", 2.0),  # two ramps, no constant part
    TimingSpec(0.5, 3.5, "trapezoid", 0.3),
]
IDS = ["cycloidal", "quintic", "trap-1-4", "trap-3-20", "trap-2-4", "trap-0.3-3"]


def _joints(sp: TimingSpec) -> list[float]:
    """Times where the profile changes its formula: start, end, and the ramp ends."""
    out = [sp.t_start_s, sp.t_end_s]
    if sp.profile == "trapezoid":
        out += [sp.t_start_s + sp.ramp_s, sp.t_end_s - sp.ramp_s]
    return out


def _grid(sp: TimingSpec, n: int = 4001) -> np.ndarray:
    return np.linspace(sp.t_start_s - 0.5, sp.t_end_s + 0.5, n)


def _fd(f, t: float, h: float = H):
    return (np.asarray(f(t + h)) - np.asarray(f(t - h))) / (2 * h)


# --- timing profiles -------------------------------------------------------------------------


@pytest.mark.parametrize("sp", TIMINGS, ids=IDS)
def test_timing_end_values(sp):
    timing = Timing(sp)
    assert timing(sp.t_start_s) == (0.0, 0.0)
    assert timing(sp.t_end_s) == (1.0, 0.0)
    assert timing(sp.t_start_s - 3.0) == (0.0, 0.0)
    assert timing(sp.t_end_s + 3.0) == (1.0, 0.0)
    # s itself is continuous at both ends
    assert timing(sp.t_start_s + 1e-9)[0] == pytest.approx(0.0, abs=1e-8)
    assert timing(sp.t_end_s - 1e-9)[0] == pytest.approx(1.0, abs=1e-8)
    # half way in time is half way along the path (every profile is point-symmetric)
    s_mid, _ = timing(0.5 * (sp.t_start_s + sp.t_end_s))
    assert s_mid == pytest.approx(0.5, abs=1e-12)


@pytest.mark.parametrize("sp", TIMINGS, ids=IDS)
def test_timing_is_monotone(sp):
    timing = Timing(sp)
    s = np.array([timing(t)[0] for t in _grid(sp)])
    assert np.all(np.diff(s) >= 0.0)
    inside = np.linspace(sp.t_start_s, sp.t_end_s, 2001)[1:-1]
    s_in = np.array([timing(t)[0] for t in inside])
    assert np.all(np.diff(s_in) > 0.0)
    assert np.all((s_in > 0.0) & (s_in < 1.0))
    s_dot = np.array([timing(t)[1] for t in _grid(sp)])
    assert np.all(s_dot >= 0.0)


@pytest.mark.parametrize("sp", TIMINGS, ids=IDS)
def test_timing_rate_is_the_derivative_of_s(sp):
    timing = Timing(sp)
    times = list(_grid(sp, 1201))
    # around every joint, on both sides, including the joint itself
    for tj in _joints(sp):
        times += [tj + d for d in (-1e-3, -2 * H, 0.0, 2 * H, 1e-3)]
    for t in times:
        fd = _fd(lambda x: timing(x)[0], t)
        assert timing(t)[1] == pytest.approx(fd, abs=1e-6), t


@pytest.mark.parametrize("sp", TIMINGS, ids=IDS)
def test_timing_rate_is_continuous_at_the_joints(sp):
    timing = Timing(sp)
    d = 1e-7
    for tj in _joints(sp):
        before, after = timing(tj - d)[1], timing(tj + d)[1]
        assert abs(after - before) < 1e-5, tj
        assert abs(timing(tj)[1] - before) < 1e-5, tj


@pytest.mark.parametrize(
    ("sp", "ratio"),
    [
        (TimingSpec(1.0, 5.0, "cycloidal"), 2.0),
        (TimingSpec(1.0, 5.0, "quintic"), 1.875),
        (TimingSpec(1.0, 5.0, "trapezoid", 1.0), 1.0 / (1.0 - 1.0 / 4.0)),
        (TimingSpec(0.0, 20.0, "trapezoid", 3.0), 1.0 / (1.0 - 3.0 / 20.0)),
        (TimingSpec(2.0, 6.0, "trapezoid", 2.0), 2.0),
    ],
    ids=["cycloidal", "quintic", "trap-1-4", "trap-3-20", "trap-2-4"],
)
def test_timing_peak_speed_ratio(sp, ratio):
    timing = Timing(sp)
    T = sp.t_end_s - sp.t_start_s
    inside = np.linspace(sp.t_start_s, sp.t_end_s, 4001)[1:-1]  # midpoint included
    peak = max(timing(t)[1] for t in inside)
    assert peak * T == pytest.approx(ratio, rel=1e-9)


def test_trapezoid_hand_values():
    # T = 4, r = 1: v = 1/3; end of first ramp s = v r / 2 = 1/6, cruising s(t) = v (t - r/2)
    timing = Timing(TimingSpec(0.0, 4.0, "trapezoid", 1.0))
    assert timing(1.0)[0] == pytest.approx(1.0 / 6.0)
    assert timing(2.5)[0] == pytest.approx((2.5 - 0.5) / 3.0)
    assert timing(3.0)[0] == pytest.approx(1.0 - 1.0 / 6.0)
    # mid-ramp speed: v (1 - cos(pi/2)) / 2 = v / 2
    assert timing(0.5)[1] == pytest.approx(1.0 / 6.0)
    assert timing(3.5)[1] == pytest.approx(1.0 / 6.0)


# --- hold and line -------------------------------------------------------------------------


def _pose():
    R0 = Rotation.from_euler("xyz", [0.3, -0.5, 1.2]).as_matrix()
    return np.array([0.4, -0.2, 0.7]), R0


def test_hold_task_is_constant():
    x0, R0 = _pose()
    task = HoldTask(x0, R0)
    for t in (0.0, 1.0, 100.0):
        ref = task(t)
        np.testing.assert_array_equal(ref.x_w, x0)
        np.testing.assert_array_equal(ref.R_we, R0)
        np.testing.assert_array_equal(ref.x_dot_w, np.zeros(3))
        np.testing.assert_array_equal(ref.omega_w, np.zeros(3))


@pytest.mark.parametrize("sp", TIMINGS, ids=IDS)
def test_line_task_positions_and_velocity(sp):
    x0, R0 = _pose()
    d = np.array([0.1, -0.5, 0.25])
    task = LineTask(x0, R0, d, Timing(sp))
    np.testing.assert_allclose(task(sp.t_start_s - 1.0).x_w, x0)
    np.testing.assert_allclose(task(sp.t_start_s).x_w, x0)
    np.testing.assert_allclose(task(sp.t_end_s).x_w, x0 + d, atol=1e-15)
    np.testing.assert_allclose(task(sp.t_end_s + 5.0).x_w, x0 + d, atol=1e-15)
    for t in np.linspace(sp.t_start_s - 0.2, sp.t_end_s + 0.2, 97):
        ref = task(t)
        # on the segment from x0 to x0 + d
        s = (ref.x_w - x0) @ d / (d @ d)
        np.testing.assert_allclose(ref.x_w, x0 + s * d, atol=1e-14)
        np.testing.assert_allclose(ref.x_dot_w, _fd(lambda x: task(x).x_w, t), atol=1e-6)
        np.testing.assert_array_equal(ref.R_we, R0)
        np.testing.assert_array_equal(ref.omega_w, np.zeros(3))


# --- circle --------------------------------------------------------------------------------

AXIS_POINT = np.array([1.0, 2.0, 0.5])
AXIS = np.array([0.2, -0.3, 1.0]) / np.linalg.norm([0.2, -0.3, 1.0])
RADIUS = 0.3
CIRCLE_TIMING = TimingSpec(1.0, 9.0, "trapezoid", 2.0)


def _circle_start():
    """A start point at RADIUS from the axis (0.1 m along it) and a tool frame whose z is the
    inward normal there, x along the axis."""
    u = np.cross(AXIS, [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    x0 = AXIS_POINT + 0.1 * AXIS + RADIUS * u
    z = -u
    x = AXIS
    R0 = np.column_stack((x, np.cross(z, x), z))
    return x0, R0, u


def _circle(direction="ccw", turns=1.0, timing=CIRCLE_TIMING):
    x0, R0, _ = _circle_start()
    spec = TaskSpec(kind="circle", turns=turns, direction=direction, timing=timing)
    # a non-unit axis: task_from_spec normalises it
    return task_from_spec(spec, x0, R0, AXIS_POINT, 3.0 * AXIS)


def _radial(x):
    r = x - AXIS_POINT
    return r - (r @ AXIS) * AXIS


def _circle_times(timing=CIRCLE_TIMING):
    return np.concatenate(
        (
            np.linspace(timing.t_start_s - 0.5, timing.t_end_s + 0.5, 81),
            [timing.t_start_s + timing.ramp_s, timing.t_end_s - timing.ramp_s],
        )
    )


def test_task_from_spec_builds_a_circle():
    task = _circle()
    assert isinstance(task, CircleTask)
    np.testing.assert_allclose(task.axis_w, AXIS, atol=1e-15)
    assert task.angle_rad == pytest.approx(2 * math.pi)
    assert _circle("cw", 2.5).angle_rad == pytest.approx(-5 * math.pi)


@pytest.mark.parametrize("direction", ["ccw", "cw"])
def test_circle_stays_on_the_cylinder(direction):
    task = _circle(direction)
    x0, _, _ = _circle_start()
    h0 = (x0 - AXIS_POINT) @ AXIS
    for t in _circle_times():
        x = task(t).x_w
        assert np.linalg.norm(_radial(x)) == pytest.approx(RADIUS, abs=1e-14)
        assert (x - AXIS_POINT) @ AXIS == pytest.approx(h0, abs=1e-14)


@pytest.mark.parametrize("direction", ["ccw", "cw"])
def test_circle_velocities_are_finite_differences(direction):
    task = _circle(direction)
    for t in _circle_times():
        ref = task(t)
        np.testing.assert_allclose(ref.x_dot_w, _fd(lambda x: task(x).x_w, t), atol=1e-6)
        R_dot = _fd(lambda x: task(x).R_we, t)
        W = R_dot @ ref.R_we.T
        np.testing.assert_allclose(W, -W.T, atol=1e-6)  # skew-symmetric
        np.testing.assert_allclose(ref.omega_w, unskew(W), atol=1e-6)


@pytest.mark.parametrize("direction", ["ccw", "cw"])
def test_circle_orientation_is_a_rotation_and_follows_the_normal(direction):
    task = _circle(direction)
    _, R0, u = _circle_start()
    local0 = R0.T @ u  # the radial direction seen from the tool: (0, 0, -1)
    np.testing.assert_allclose(local0, [0.0, 0.0, -1.0], atol=1e-15)
    for t in _circle_times():
        ref = task(t)
        R = ref.R_we
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-13)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-13)
        radial = _radial(ref.x_w) / RADIUS
        np.testing.assert_allclose(R.T @ radial, local0, atol=1e-13)
        np.testing.assert_allclose(R[:, 2], -radial, atol=1e-13)  # tool z = inward normal


def test_circle_matches_scipy_rotation_about_the_axis():
    task = _circle("ccw", turns=1.25)
    x0, R0, _ = _circle_start()
    timing = Timing(CIRCLE_TIMING)
    for t in _circle_times():
        alpha = 2 * math.pi * 1.25 * timing(t)[0]
        rot = Rotation.from_rotvec(alpha * AXIS)
        ref = task(t)
        np.testing.assert_allclose(ref.x_w, AXIS_POINT + rot.apply(x0 - AXIS_POINT), atol=1e-14)
        np.testing.assert_allclose(ref.R_we, rot.as_matrix() @ R0, atol=1e-14)


@pytest.mark.parametrize("direction", ["ccw", "cw"])
def test_full_turn_returns_to_the_start(direction):
    task = _circle(direction, turns=1.0)
    x0, R0, _ = _circle_start()
    end = task(CIRCLE_TIMING.t_end_s)
    np.testing.assert_allclose(end.x_w, x0, atol=1e-14)
    np.testing.assert_allclose(end.R_we, R0, atol=1e-14)
    np.testing.assert_allclose(end.x_dot_w, np.zeros(3), atol=1e-15)
    np.testing.assert_allclose(end.omega_w, np.zeros(3), atol=1e-15)
    # half way round (in time, the profile is symmetric) it is on the opposite side
    mid = task(0.5 * (CIRCLE_TIMING.t_start_s + CIRCLE_TIMING.t_end_s))
    np.testing.assert_allclose(_radial(mid.x_w), -_radial(x0), atol=1e-14)


def test_half_turn_ends_on_the_opposite_side():
    task = _circle("ccw", turns=0.5)
    x0, R0, _ = _circle_start()
    end = task(CIRCLE_TIMING.t_end_s)
    np.testing.assert_allclose(_radial(end.x_w), -_radial(x0), atol=1e-14)
    np.testing.assert_allclose(end.R_we[:, 2], -R0[:, 2], atol=1e-14)


@pytest.mark.parametrize(("direction", "sign"), [("ccw", 1.0), ("cw", -1.0)])
def test_circle_direction_about_plus_z(direction, sign):
    # Axis +z through the origin, start on +x: ccw means the polar angle grows (towards +y).
    x0 = np.array([0.5, 0.0, 0.2])
    R0 = np.eye(3)
    timing = TimingSpec(0.0, 4.0, "cycloidal")
    spec = TaskSpec(kind="circle", turns=1.0, direction=direction, timing=timing)
    task = task_from_spec(spec, x0, R0, np.zeros(3), np.array([0.0, 0.0, 1.0]))
    angles = []
    for t in np.linspace(0.0, 1.9, 40):  # up to just under half a turn
        ref = task(t)
        angles.append(math.atan2(ref.x_w[1], ref.x_w[0]))
        if t > 0:
            assert sign * ref.omega_w[2] > 0.0
    assert np.all(sign * np.diff(angles) > 0.0)
    # t = 2 is half the cycloidal duration, s = 1/2: half a turn, on the -x side
    np.testing.assert_allclose(task(2.0).x_w, [-0.5, 0.0, 0.2], atol=1e-14)
    np.testing.assert_allclose(task(2.0).R_we, rot_z(math.pi), atol=1e-14)


def test_axis_rotation_matches_scipy():
    rng = np.random.default_rng(72)
    for _ in range(50):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        a = rng.uniform(-2 * np.pi, 2 * np.pi)
        want = Rotation.from_rotvec(a * n).as_matrix()
        np.testing.assert_allclose(axis_rotation(n, a), want, atol=1e-14)
    np.testing.assert_allclose(axis_rotation(np.array([1.0, 0, 0]), 0.7), rot_x(0.7), atol=1e-15)
    # the quaternion of a rotation by a about n is (cos a/2, sin a/2 n)
    n = np.array([0.0, 0.6, 0.8])
    np.testing.assert_allclose(
        rot_to_quat(axis_rotation(n, 1.0)), [math.cos(0.5), *(math.sin(0.5) * n)], atol=1e-15
    )


# --- force reference -----------------------------------------------------------------------


def test_force_reference_ramp():
    F, r = 10.0, 2.0
    assert force_reference(F, r, -1.0) == (0.0, 0.0)
    assert force_reference(F, r, 0.0) == (0.0, 0.0)
    assert force_reference(F, r, r) == (F, 0.0)
    assert force_reference(F, r, 50.0) == (F, 0.0)
    # hand values at half the ramp: F/2 and F pi / (2 r)
    f, f_dot = force_reference(F, r, 1.0)
    assert f == pytest.approx(5.0)
    assert f_dot == pytest.approx(F * math.pi / (2 * r))
    times = np.concatenate((np.linspace(-0.5, 2.5, 301), [0.0, 2 * H, r - 2 * H, r]))
    values = [force_reference(F, r, t)[0] for t in times]
    assert all(0.0 <= v <= F for v in values)
    for t in times:
        # the raised cosine's second derivative jumps at 0 and r: a small step keeps the
        # central difference there within the tolerance
        fd = _fd(lambda x: force_reference(F, r, x)[0], t, h=1e-8)
        assert force_reference(F, r, t)[1] == pytest.approx(fd, abs=1e-6), t
    # f and its rate are continuous at both ends of the ramp
    for tj in (0.0, r):
        for k in (0, 1):
            lo, hi = force_reference(F, r, tj - 1e-9)[k], force_reference(F, r, tj + 1e-9)[k]
            assert abs(hi - lo) < 1e-6


def test_force_reference_step_without_ramp():
    for t in (0.0, 1e-6, 3.0):
        assert force_reference(7.5, 0.0, t) == (7.5, 0.0)


# --- task_from_spec ------------------------------------------------------------------------


def test_task_from_spec_hold_and_line():
    x0, R0 = _pose()
    hold = task_from_spec(TaskSpec(kind="hold"), x0, R0)
    assert isinstance(hold, HoldTask)
    np.testing.assert_array_equal(hold(3.0).x_w, x0)
    np.testing.assert_array_equal(hold(3.0).R_we, R0)
    timing = TimingSpec(0.5, 4.5, "quintic")
    line = task_from_spec(
        TaskSpec(kind="line", displacement_m=(0.0, -0.5, 0.1), timing=timing), x0, R0
    )
    assert isinstance(line, LineTask)
    np.testing.assert_allclose(line(4.5).x_w, x0 + [0.0, -0.5, 0.1], atol=1e-15)
    np.testing.assert_allclose(line(2.5).x_w, x0 + 0.5 * np.array([0.0, -0.5, 0.1]), atol=1e-15)
    np.testing.assert_array_equal(line(2.5).R_we, R0)
    # the task keeps its own copy of the start pose
    x0_copy = x0.copy()
    x0[0] = 99.0
    np.testing.assert_array_equal(line(0.0).x_w, x0_copy)


def test_task_from_spec_circle_needs_the_axis():
    x0, R0 = _pose()
    spec = TaskSpec(kind="circle")
    with pytest.raises(ValueError, match="circle"):
        task_from_spec(spec, x0, R0)
    with pytest.raises(ValueError, match="circle"):
        task_from_spec(spec, x0, R0, axis_point_w=np.zeros(3))
    with pytest.raises(ValueError, match="circle"):
        task_from_spec(spec, x0, R0, axis_w=np.array([0.0, 0.0, 1.0]))
    with pytest.raises(ValueError, match="^axis_w:"):
        task_from_spec(spec, x0, R0, np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match="^axis_point_w:"):
        task_from_spec(spec, x0, R0, np.zeros(2), np.array([0.0, 0.0, 1.0]))


def test_task_from_spec_validates_the_start_pose():
    x0, R0 = _pose()
    with pytest.raises(ValueError, match="^x0_w:"):
        task_from_spec(TaskSpec(kind="hold"), x0[:2], R0)
    with pytest.raises(ValueError, match="^R0_we:"):
        task_from_spec(TaskSpec(kind="hold"), x0, R0[:2])
    with pytest.raises(ValueError, match="^x0_w:"):
        task_from_spec(TaskSpec(kind="line"), np.array([0.0, np.nan, 0.0]), R0)
