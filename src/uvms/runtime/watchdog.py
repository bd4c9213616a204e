"""Watchdogs on the plant's command inputs, and the check of force samples in the arm node.

:class:`CommandWatchdog` counts, in plant ticks, the silence since the last command was
applied. Commands are expected every ``period`` ticks; with ``m`` whole periods missing:

- ``m <= hold``: the last command is held (a late packet is no fault);
- ``m > hold``: timed out: the output ramps linearly to zero over ``ramp`` ticks (0: at once)
  and the caller raises the timeout fault; a new command clears it;
- ``m >= latch`` (when given): latched: the output stays zero and commands are refused until
  :meth:`reset`.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["CommandWatchdog", "check_force"]


class CommandWatchdog:
    """Hold / ramp / latch of a command vector (see the module's doc). Ticks are integers."""

    def __init__(self, n: int, period: int, hold: int, latch: int | None, ramp: int,
                 start_tick: int = 0) -> None:  # fmt: skip
        self.period, self.hold, self.latch, self.ramp = period, hold, latch, ramp
        self.u_last = np.zeros(n)
        self.j_last = start_tick
        self.timed_out = False
        self.latched = False
        self.j_timeout = 0
        self.refused = 0

    def command(self, j: int, u: np.ndarray) -> list[tuple[str, bool]]:
        """A command applied at tick j. Returns the changes: [("timeout"|"latch", active)]."""
        if self.latched:
            self.refused += 1
            return []
        self.u_last, self.j_last = np.asarray(u, dtype=float), j
        if self.timed_out:
            self.timed_out = False
            return [("timeout", False)]
        return []

    def output(self, j: int) -> tuple[np.ndarray, list[tuple[str, bool]]]:
        """The command to use at tick j, and the state changes this tick brings."""
        changes: list[tuple[str, bool]] = []
        missing = (j - self.j_last) // self.period
        if self.latched:
            return np.zeros_like(self.u_last), changes
        if self.latch is not None and missing >= self.latch:
            self.latched = True
            return np.zeros_like(self.u_last), [("latch", True)]
        if missing > self.hold:
            if not self.timed_out:
                self.timed_out, self.j_timeout = True, j
                changes.append(("timeout", True))
            if self.ramp <= 0:
                return np.zeros_like(self.u_last), changes
            a = max(0.0, 1.0 - (j - self.j_timeout + 1) / self.ramp)
            return self.u_last * a, changes
        return self.u_last, changes

    def reset(self, j: int) -> list[tuple[str, bool]]:
        """Clear a latch (an explicit reset): zero command, silence counted from tick j."""
        changes = [("latch", False)] if self.latched else []
        if self.timed_out:
            changes.append(("timeout", False))
        self.latched = self.timed_out = False
        self.u_last, self.j_last = np.zeros_like(self.u_last), j
        return changes


def check_force(wrench: np.ndarray, saturated_bits: int, limits: np.ndarray, age_ticks: int,
                stale_ticks: int) -> str | None:  # fmt: skip
    """Why a force sample cannot be used, or None: "FORCE_NAN", "FORCE_SATURATED", "FORCE_STALE".

    wrench: (6,) [f; m] (N, N m). saturated_bits: the driver's flags (bit i: axis i).
    limits: (6,) saturation of each axis (inf: none); an axis at or beyond it counts.
    age_ticks: ticks between the sample and the joint state used with it.
    """
    w = np.asarray(wrench, dtype=float).tolist()  # six floats: plain Python is the quickest
    for v in w:
        if not math.isfinite(v):
            return "FORCE_NAN"
    if saturated_bits:
        return "FORCE_SATURATED"
    for v, lim in zip(w, np.asarray(limits, dtype=float).tolist(), strict=True):
        if abs(v) >= lim:
            return "FORCE_SATURATED"
    if age_ticks > stale_ticks:
        return "FORCE_STALE"
    return None
