"""The watchdog on the plant's command inputs (the force samples' health is the kernels',
:func:`uvms.kernels.health.arm_health`, in the arm node's tick).

:class:`CommandWatchdog` counts, in plant ticks, the silence since the last command was
applied. Commands are expected every ``period`` ticks; with ``m`` whole periods missing:

- ``m <= hold``: the last command is held (a late packet is no fault);
- ``m > hold``: timed out: the output ramps linearly to zero over ``ramp`` ticks (0: at once;
  the runtime's default is one period, so the 4th period without a command ends at zero)
  and the caller raises the timeout fault; a new command clears it;
- ``m >= latch`` (when given): latched: the output stays zero and commands are refused until
  :meth:`reset`.

After a reset (:meth:`reset`), a command is accepted only near the hold state (no component
above ``accept_tol``; the others are refused and counted), and the first one accepted is
ramped in linearly over ``ramp`` ticks: a controller that kept integrating while stopped
cannot jump the arm.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["CommandWatchdog"]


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
        self.after_reset = False
        self.accept_tol = math.inf
        self.refused_after_reset = 0
        self.j_ramp_in: int | None = None

    def command(self, j: int, u: np.ndarray) -> list[tuple[str, bool]]:
        """A command applied at tick j. Returns the changes: [("timeout"|"latch", active)]."""
        if self.latched:
            self.refused += 1
            return []
        u = np.asarray(u, dtype=float)
        if self.after_reset:
            if float(np.max(np.abs(u), initial=0.0)) > self.accept_tol:
                self.refused_after_reset += 1
                return []
            self.after_reset, self.j_ramp_in = False, j
        self.u_last, self.j_last = u, j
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
        if self.j_ramp_in is not None:  # the first commands after a reset, ramped in
            a = (j - self.j_ramp_in + 1) / self.ramp if self.ramp > 0 else 1.0
            if a >= 1.0:
                self.j_ramp_in = None
            else:
                return self.u_last * max(a, 0.0), changes
        return self.u_last, changes

    def reset(self, j: int, accept_tol: float = math.inf) -> list[tuple[str, bool]]:
        """Clear a latch (an explicit reset): zero command, silence counted from tick j; the
        next command is accepted only with no component above accept_tol, and ramped in."""
        changes = [("latch", False)] if self.latched else []
        if self.timed_out:
            changes.append(("timeout", False))
        self.latched = self.timed_out = False
        self.u_last, self.j_last = np.zeros_like(self.u_last), j
        self.after_reset, self.accept_tol, self.j_ramp_in = True, accept_tol, None
        return changes
