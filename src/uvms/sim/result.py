"""The log of a run: preallocated named signals, one row per arm-controller tick.

The first columns are the contract of design.md (``signals.csv``), in this order; the rest are
diagnostics. Units are SI and radians; forces use the thesis's sign (compression negative).
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from uvms.atomic import atomic_path
from uvms.scenarios.schema import Scenario

__all__ = ["SIGNALS", "CONTRACT_COLUMNS", "Log", "Result"]

# name -> (unit, description). Order: the contract's columns first, as in design.md.
SIGNALS: dict[str, tuple[str, str]] = {
    "t": ("s", "time"),
    "ee_x": ("m", "tool tip in w, deformed (on the surface when in contact)"),
    "ee_y": ("m", ""),
    "ee_z": ("m", ""),
    "ee_ref_x": ("m", "desired tool tip in w"),
    "ee_ref_y": ("m", ""),
    "ee_ref_z": ("m", ""),
    "force_x": ("N", "measured force on the tool, wrist frame p"),
    "force_y": ("N", ""),
    "force_z": ("N", ""),
    "veh_x": ("m", "vehicle pose in w (D.1)"),
    "veh_y": ("m", ""),
    "veh_yaw": ("rad", "heading phi of D.1"),
    "veh_ref_x": ("m", "vehicle reference (4.48), (4.58)"),
    "veh_ref_y": ("m", ""),
    "veh_ref_yaw": ("rad", "heading reference with force alignment (4.57)"),
    "q1": ("rad", "joints"),
    "q2": ("rad", ""),
    "q3": ("rad", ""),
    "q4": ("rad", ""),
    "q5": ("rad", ""),
    "q6": ("rad", ""),
    "veh_force_x": ("N", "measured force carried to the vehicle frame v (4.51)"),
    "veh_force_y": ("N", ""),
    # diagnostics
    "torque_x": ("N m", "measured moment, wrist frame p, about the wrist centre"),
    "torque_y": ("N m", ""),
    "torque_z": ("N m", ""),
    "force_ref_z": ("N", "desired force along p_z (thesis sign)"),
    "ep_x": ("m", "position error x_e^d - x_e in the control frame (rigid tip)"),
    "ep_y": ("m", ""),
    "ep_z": ("m", ""),
    "ef_z": ("N", "force error f^d - f along the force axis of the control frame"),
    "ori_err": ("rad", "angle of R_we^T R_we^d"),
    "ee_rigid_x": ("m", "undeformed tool point in w"),
    "ee_rigid_y": ("m", ""),
    "ee_rigid_z": ("m", ""),
    "penetration": ("m", "depth of the rigid tool point in the surface"),
    "u1": ("rad/s", "joint velocity commands"),
    "u2": ("rad/s", ""),
    "u3": ("rad/s", ""),
    "u4": ("rad/s", ""),
    "u5": ("rad/s", ""),
    "u6": ("rad/s", ""),
    "veh_u": ("m/s", "emulated ROV body velocity nu (v frame)"),
    "veh_v": ("m/s", ""),
    "veh_r": ("rad/s", ""),
    "veh_tau_x": ("N", "vehicle PID output tau (6.7), v frame"),
    "veh_tau_y": ("N", ""),
    "veh_tau_yaw": ("N m", ""),
    "veh_moment_z": ("N m", "contact moment about the vehicle's z axis (4.51)"),
    "push_x": ("N", "external push on the tool, w"),
    "push_y": ("N", ""),
    "push_z": ("N", ""),
    "manipulability": ("m^3", "|det J_p| of the arm joints (6.3)"),
    "heading_offset": ("rad", "filtered force-alignment offset mu of (4.52)"),
    "vehicle_moving": ("1", "hysteresis switch Gamma of (6.5)"),
    "dls_active": ("1", "1 when damped least squares replaced the inverse"),
    "joint_limited": ("1", "1 when a joint command was cut by a position or speed limit"),
    "sensor_saturated": ("1", "1 when a sensor axis was at its limit"),
    "arm_cond": ("1", "condition number of the Jacobians the arm controller inverted"),
    "speed_scale": ("1", "factor the arm command was slowed by near a singularity (0..1)"),
    "wrench_held": ("1", "1 when the sensor frame was not finite and the last good one held"),
}

CONTRACT_COLUMNS: tuple[str, ...] = tuple(SIGNALS)[: list(SIGNALS).index("veh_force_y") + 1]


class Log:
    """Preallocated (n_rows, n_signals) float array; ``row(i)`` gives a writable view."""

    def __init__(self, n_rows: int) -> None:
        self.names = tuple(SIGNALS)
        self.index = {name: i for i, name in enumerate(self.names)}
        self.data = np.full((n_rows, len(self.names)), np.nan)
        self.n = 0

    def append(self, values: Mapping[str, float | np.ndarray]) -> None:
        """Write one row; vector values fill consecutive columns starting at the key."""
        row = self.data[self.n]
        for key, value in values.items():
            i = self.index[key]
            v = np.atleast_1d(value)
            row[i : i + v.size] = v
        self.n += 1


@dataclass(frozen=True, eq=False)
class Result:
    """A finished (or stopped) run.

    scenario: the resolved scenario. data: (n, len(names)) array. names: signal names.
    meta: summary numbers (q_star_deg, x_e0_w, counts of limit and DLS events, wall time).
    complete: False when the run stopped early (``stop_reason`` says why).
    """

    scenario: Scenario
    data: np.ndarray
    names: tuple[str, ...]
    meta: dict[str, Any] = field(default_factory=dict)
    complete: bool = True
    stop_reason: str = ""

    def __getitem__(self, name: str) -> np.ndarray:
        """One signal (n,) by name, see :data:`SIGNALS` for units."""
        try:
            return self.data[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"no signal {name!r}; signals: {', '.join(self.names)}") from None

    def columns(self, *names: str) -> np.ndarray:
        """Several signals stacked as (n, len(names))."""
        return np.column_stack([self[n] for n in names])

    @property
    def t(self) -> np.ndarray:
        return self["t"]

    def at(self, t: float) -> int:
        """Index of the row nearest to time ``t`` (s)."""
        return int(np.argmin(np.abs(self.t - t)))

    def to_csv(self, path: str | os.PathLike[str]) -> Path:
        """Write every signal, header row first, to ``path``.

        Written whole to ``PATH.part``, flushed to disk, then renamed onto ``path``: a reader
        never sees half a file, and a failure (or Ctrl-C) leaves no ``path`` and no ``.part``.
        The rows of a stopped run are written as they are: whether the run is complete is
        ``self.complete`` (and, for ``uvms run``, the folder's ``INCOMPLETE`` / manifest).
        """
        with atomic_path(path) as tmp, tmp.open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(self.names)
            for row in self.data:
                w.writerow([_fmt(v) for v in row])
            f.flush()
            os.fsync(f.fileno())
        return Path(path)


def _fmt(v: float) -> str:
    if not math.isfinite(v):  # a diverged run's last rows: nan, inf, -inf
        return str(float(v))
    return repr(float(v)) if v != int(v) or abs(v) > 1e15 else str(int(v))
