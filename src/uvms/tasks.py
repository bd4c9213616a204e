"""Reference trajectories of the tool: timing profiles, hold, straight line, circle, force.

A task gives, at time t, the desired tool pose and twist in the world frame w and the desired
pressing force: ``x_e^d``, ``x_dot_e^d`` (4.32), ``R_we^d`` and ``omega_e^d`` (4.43, 4.49),
and ``f^d`` with its derivative (5.6). Paths start at the tool's initial pose; a timing
profile s(t) in [0, 1] with continuous velocity moves along them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np

from uvms import _validate
from uvms.scenarios.schema import TaskSpec, TimingSpec

__all__ = [
    "Reference",
    "Timing",
    "Task",
    "HoldTask",
    "LineTask",
    "CircleTask",
    "force_reference",
    "task_from_spec",
    "axis_rotation",
]


class Reference(NamedTuple):
    """Desired tool state at one instant, world frame w.

    x_w: (3,) position (m). x_dot_w: (3,) velocity (m/s). R_we: (3, 3) orientation.
    omega_w: (3,) angular velocity of e in w (rad/s).
    """

    x_w: np.ndarray
    x_dot_w: np.ndarray
    R_we: np.ndarray
    omega_w: np.ndarray


@dataclass(frozen=True)
class Timing:
    """Path parameter s(t) in [0, 1] and its rate (1/s), see :class:`TimingSpec`."""

    spec: TimingSpec

    def __call__(self, t: float) -> tuple[float, float]:
        """(s, s_dot) at time t (s)."""
        sp = self.spec
        T = sp.t_end_s - sp.t_start_s
        tau = (t - sp.t_start_s) / T
        if tau <= 0.0:
            return 0.0, 0.0
        if tau >= 1.0:
            return 1.0, 0.0
        if sp.profile == "cycloidal":
            return tau - math.sin(2 * math.pi * tau) / (2 * math.pi), (
                1 - math.cos(2 * math.pi * tau)
            ) / T
        if sp.profile == "quintic":
            return tau**3 * (10 - 15 * tau + 6 * tau**2), 30 * tau**2 * (1 - tau) ** 2 / T
        return _trapezoid(t - sp.t_start_s, T, sp.ramp_s)


def _trapezoid(t: float, T: float, r: float) -> tuple[float, float]:
    """Constant speed v between two raised-cosine speed ramps of length r; s(T) = 1."""
    v = 1.0 / (T - r)  # each ramp covers v r / 2
    if r == 0.0:
        return t * v, v
    if t < r:
        return v * (t / 2 - r / (2 * math.pi) * math.sin(math.pi * t / r)), v * (
            1 - math.cos(math.pi * t / r)
        ) / 2
    if t <= T - r:
        return v * (t - r / 2), v
    s_end, s_dot = _trapezoid(T - t, T, r)
    return 1.0 - s_end, s_dot


def axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation by ``angle`` (rad) about the unit ``axis`` (3,), Rodrigues; returns (3, 3)."""
    a = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


class Task(Protocol):
    def __call__(self, t: float) -> Reference: ...


@dataclass(frozen=True, eq=False)
class HoldTask:
    """Stay at ``x0_w`` (3,) m with orientation ``R0_we`` (3, 3) (8.1.1)."""

    x0_w: np.ndarray
    R0_we: np.ndarray

    def __call__(self, t: float) -> Reference:
        return Reference(self.x0_w, np.zeros(3), self.R0_we, np.zeros(3))


@dataclass(frozen=True, eq=False)
class LineTask:
    """Straight line from ``x0_w`` by ``displacement_w`` (3,) m, orientation held (7.1, 8.1.2)."""

    x0_w: np.ndarray
    R0_we: np.ndarray
    displacement_w: np.ndarray
    timing: Timing

    def __call__(self, t: float) -> Reference:
        s, s_dot = self.timing(t)
        d = self.displacement_w
        return Reference(self.x0_w + s * d, s_dot * d, self.R0_we, np.zeros(3))


@dataclass(frozen=True, eq=False)
class CircleTask:
    """Circle about the axis (``axis_point_w``, unit ``axis_w``) through ``x0_w`` (7.2).

    The position and the orientation turn together by ``alpha(t) = sign 2 pi turns s(t)``
    about the axis (sign +1 counter-clockwise about ``axis_w``): ``x = c + Rot(alpha)(x0 - c)``,
    ``R_we = Rot(alpha) R0_we``, so a tool that starts along the surface normal stays along it.
    """

    x0_w: np.ndarray
    R0_we: np.ndarray
    axis_point_w: np.ndarray
    axis_w: np.ndarray
    angle_rad: float
    timing: Timing

    def __call__(self, t: float) -> Reference:
        s, s_dot = self.timing(t)
        alpha, alpha_dot = self.angle_rad * s, self.angle_rad * s_dot
        R = axis_rotation(self.axis_w, alpha)
        x = self.axis_point_w + R @ (self.x0_w - self.axis_point_w)
        omega = alpha_dot * self.axis_w
        return Reference(x, np.cross(omega, x - self.axis_point_w), R @ self.R0_we, omega)


def force_reference(force_n: float, ramp_s: float, t: float) -> tuple[float, float]:
    """Desired pressing force magnitude (N, >= 0) and its rate (N/s) at time t (s).

    Rises from 0 to ``force_n`` as a raised cosine over ``ramp_s`` (a step when ramp_s = 0).
    In the wrist frame the desired force is ``(0, 0, -f)``: compression is negative.
    """
    if ramp_s <= 0.0 or t >= ramp_s:
        return force_n, 0.0
    if t <= 0.0:
        return 0.0, 0.0
    x = math.pi * t / ramp_s
    return force_n * (1 - math.cos(x)) / 2, force_n * math.pi * math.sin(x) / (2 * ramp_s)


def task_from_spec(
    spec: TaskSpec,
    x0_w: np.ndarray,
    R0_we: np.ndarray,
    axis_point_w: np.ndarray | None = None,
    axis_w: np.ndarray | None = None,
) -> Task:
    """The task of ``spec`` starting at the tool's initial pose ``x0_w`` (3,), ``R0_we`` (3, 3).

    A circle needs the cylinder's axis (``axis_point_w``, ``axis_w``, world frame).
    """
    x0 = _validate.vector("x0_w", x0_w, 3)
    R0 = _validate.matrix("R0_we", R0_we, (3, 3))
    timing = Timing(spec.timing)
    if spec.kind == "hold":
        return HoldTask(x0, R0)
    if spec.kind == "line":
        return LineTask(x0, R0, np.array(spec.displacement_m), timing)
    if axis_point_w is None or axis_w is None:
        raise ValueError("task.kind: a circle needs the cylinder's axis")
    sign = 1.0 if spec.direction == "ccw" else -1.0
    c = _validate.vector("axis_point_w", axis_point_w, 3)
    a = _validate.unit_vector("axis_w", axis_w)
    return CircleTask(x0, R0, c, a, sign * 2 * math.pi * spec.turns, timing)
