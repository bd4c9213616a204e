"""The log of a run: preallocated named signals, one row per arm-controller tick.

The signals' names and units are :data:`uvms.signals.SIGNALS` (re-exported here): the first
columns are the contract of design.md (``signals.csv``), the rest diagnostics.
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
from uvms.faults import Fault
from uvms.scenarios.schema import Scenario
from uvms.signals import CONTRACT_COLUMNS, SIGNALS

__all__ = ["SIGNALS", "CONTRACT_COLUMNS", "Log", "Result"]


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
    fault: why it stopped, a :class:`uvms.faults.Fault` (``Fault.NONE`` when complete);
    ``stop_reason`` is that fault's message (:func:`uvms.faults.message`).
    """

    scenario: Scenario
    data: np.ndarray
    names: tuple[str, ...]
    meta: dict[str, Any] = field(default_factory=dict)
    complete: bool = True
    stop_reason: str = ""
    fault: Fault = Fault.NONE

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
