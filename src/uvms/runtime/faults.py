"""Faults: codes, and the per-node log ``faults.jsonl`` (one JSON object a line, flushed).

A line: ``{"wall_ns", "t_s", "node", "code", "active", "text"}``; ``t_s`` is the plant time of
the last state the node had (s), ``wall_ns`` its monotonic clock. ``active`` false clears.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from uvms.faults import Fault

__all__ = ["FAULT_CODES", "FaultLog"]

FAULT_CODES = {
    "ARM_CMD_TIMEOUT": "no arm command for more than 3 arm periods: joint velocities ramp to 0",
    "ARM_CMD_LATCHED": "no arm command for 20 periods: arm stopped until an explicit reset",
    "VEH_CMD_TIMEOUT": "no vehicle command for more than 3 periods: the Nomad is stopped",
    # the health kernel's hold (uvms.kernels.health, docs/safety.md), by its reason: the force
    # axes stand still (the force integrator frozen) until arm.sensor_recover_samples good ones
    "FORCE_STALE": "force sample older than arm.sensor_stale_periods arm periods: force axes "
    "hold",
    "FORCE_NAN": "force sample not finite: the last good frame held, force axes hold",
    "FORCE_FROZEN": "force samples frozen (counter stopped, or the noise repeats): force axes "
    "hold",
    "FORCE_SATURATED": "a force channel at the sensor's range for more than "
    "arm.sensor_saturated_samples ticks: force axes hold",
    "ARM_NONFINITE": "the arm law gave a non-finite command: not sent (the plant's watchdog acts)",
    "PEER_LOST_PLANT": "nothing from the plant for 3 periods",
    "PEER_LOST_ARM": "nothing from the arm for 3 periods",
    "PEER_LOST_VEHICLE": "nothing from the vehicle for 3 periods",
    "DEADLINE_OVERRUN": "the loop fell behind by more than its lag limit and re-phased",
    "STOPPED": "stopped by a signal before the end of the run",
    "ROLE_CONFLICT": "a second sender for a role (or an older instance of it): refused",
    "ARM_IO_FAULT": "the arm's driver failed to read or write: the arm stopped, the vehicle holds",
    "RESET_REFUSED": "a reset came while the fault's cause was still there: the fault stays",
    # the arm law's own latched stops (zero command), one per uvms.faults.Fault of the law;
    # the text of each event is uvms.faults.message's
    **{
        f"ARM_{f.name}": f"the arm law stopped itself ({f.name.lower().replace('_', ' ')}): "
        "zero command, latched"
        for f in Fault
        if f not in (Fault.NONE, Fault.DIVERGED)
    },
}


class FaultLog:
    """Raise and clear faults of one node; each change is written and passed to ``on_change``.
    The file is started afresh for each run (a node's log is its run's only)."""

    def __init__(
        self, path: Path | None, node: str, on_change: Callable[[str, bool, str], None] | None
    ) -> None:
        self.node, self.on_change = node, on_change
        self.active: dict[str, str] = {}
        self.events: list[dict] = []
        self.file = None if path is None else open(path, "w", encoding="utf-8")  # noqa: SIM115

    def _write(self, code: str, active: bool, text: str, t_s: float, wall_ns: int) -> None:
        e = {"wall_ns": wall_ns, "t_s": round(t_s, 6), "node": self.node, "code": code,
             "active": active, "text": text}  # fmt: skip
        self.events.append(e)
        if self.file is not None:
            self.file.write(json.dumps(e) + "\n")
            self.file.flush()
        if self.on_change is not None:
            self.on_change(code, active, text)

    def raise_(self, code: str, text: str, t_s: float, wall_ns: int) -> None:
        """Make ``code`` active (written once until cleared)."""
        if code not in self.active:
            self.active[code] = text
            self._write(code, True, text, t_s, wall_ns)

    def note(self, code: str, text: str, t_s: float, wall_ns: int) -> None:
        """A one-off event (e.g. a re-phase): written, never active."""
        self._write(code, False, text, t_s, wall_ns)

    def clear(self, code: str, text: str, t_s: float, wall_ns: int) -> None:
        if code in self.active:
            del self.active[code]
            self._write(code, False, text, t_s, wall_ns)

    def close(self) -> None:
        if self.file is not None:
            self.file.close()
            self.file = None
