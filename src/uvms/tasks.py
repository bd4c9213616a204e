"""Reference trajectories of the tool: timing profiles, hold, straight line, circle, force.

A task gives, at time t, the desired tool pose and twist in the world frame w and the desired
pressing force: ``x_e^d``, ``x_dot_e^d`` (4.32), ``R_we^d`` and ``omega_e^d`` (4.43, 4.49),
and ``f^d`` with its derivative (5.6). Paths start at the tool's initial pose; a timing
profile s(t) in [0, 1] with continuous velocity moves along them.

The profiles and paths are written once, in the kernels of :mod:`uvms.kernels.tasks`
(:func:`~uvms.kernels.tasks.timing`, :func:`~uvms.kernels.tasks.task_reference`,
:func:`~uvms.kernels.tasks.force_reference`) and :func:`uvms.kernels.rotation.axis_rotation`
(Rodrigues); the classes here hold a task's numbers and call them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np

from uvms import _validate
from uvms.kernels import records, rotation
from uvms.kernels import tasks as task_kernels
from uvms.kernels.records import floats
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
    """Path parameter s(t) in [0, 1] and its rate (1/s), see :class:`TimingSpec`
    (:func:`uvms.kernels.tasks.timing`)."""

    spec: TimingSpec

    def __post_init__(self) -> None:
        object.__setattr__(self, "_record", records.record(self.spec))

    def __call__(self, t: float) -> tuple[float, float]:
        """(s, s_dot) at time t (s)."""
        s, s_dot = task_kernels.timing(self._record, float(t))
        return float(s), float(s_dot)


def axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation by ``angle`` (rad) about the unit ``axis`` (3,), Rodrigues (2.3)
    (:func:`uvms.kernels.rotation.axis_rotation`); returns (3, 3)."""
    R = rotation.axis_rotation(floats(axis), math.cos(angle), math.sin(angle))
    return np.array(R).reshape(3, 3)


def _reference(task_rec, x0, R0, c, a, angle: float, t: float) -> Reference:
    x, x_dot, R, omega = task_kernels.task_reference(task_rec, x0, R0, c, a, angle, float(t))
    return Reference(np.array(x), np.array(x_dot), np.array(R).reshape(3, 3), np.array(omega))


_Z3 = (0.0, 0.0, 0.0)


class Task(Protocol):
    def __call__(self, t: float) -> Reference: ...


@dataclass(frozen=True, eq=False)
class HoldTask:
    """Stay at ``x0_w`` (3,) m with orientation ``R0_we`` (3, 3) (8.1.1)."""

    x0_w: np.ndarray
    R0_we: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "_record", records.record(TaskSpec(kind="hold")))

    def __call__(self, t: float) -> Reference:
        return _reference(self._record, floats(self.x0_w), floats(self.R0_we), _Z3, _Z3, 0.0, t)


@dataclass(frozen=True, eq=False)
class LineTask:
    """Straight line from ``x0_w`` by ``displacement_w`` (3,) m, orientation held (7.1, 8.1.2)."""

    x0_w: np.ndarray
    R0_we: np.ndarray
    displacement_w: np.ndarray
    timing: Timing

    def __post_init__(self) -> None:
        spec = TaskSpec(kind="line", displacement_m=floats(self.displacement_w),
                        timing=self.timing.spec)  # fmt: skip
        object.__setattr__(self, "_record", records.record(spec))

    def __call__(self, t: float) -> Reference:
        return _reference(self._record, floats(self.x0_w), floats(self.R0_we), _Z3, _Z3, 0.0, t)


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

    def __post_init__(self) -> None:
        spec = TaskSpec(kind="circle", timing=self.timing.spec)
        object.__setattr__(self, "_record", records.record(spec))

    def __call__(self, t: float) -> Reference:
        return _reference(self._record, floats(self.x0_w), floats(self.R0_we),
                          floats(self.axis_point_w), floats(self.axis_w), float(self.angle_rad),
                          t)  # fmt: skip


def force_reference(force_n: float, ramp_s: float, t: float) -> tuple[float, float]:
    """Desired pressing force magnitude (N, >= 0) and its rate (N/s) at time t (s).

    Rises from 0 to ``force_n`` as a raised cosine over ``ramp_s`` (a step when ramp_s = 0).
    In the wrist frame the desired force is ``(0, 0, -f)``: compression is negative.
    """
    f_d, f_d_dot = task_kernels.force_reference(float(force_n), float(ramp_s), float(t))
    return float(f_d), float(f_d_dot)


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
