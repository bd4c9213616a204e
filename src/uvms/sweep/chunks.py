"""How many runs go in one task of a sweep: chunks sized from the runs' measured times.

A task costs a fixed overhead (it is sent to a worker, the worker wakes, its answers come back
and their rows are written) whatever the number of runs in it; a chunk of runs shares that cost.
Chunks too long would make a crash lose more work, the progress line move in jumps and the
last chunks finish unevenly across the workers. So a chunk aims at ``target_s`` of work,
estimated from the median ``wall_s`` of the runs finished so far, and holds at most the
remaining runs divided by twice the tasks in flight, so that the sweep ends with small chunks.
Until a run has finished, chunks hold one run.
"""

from __future__ import annotations

import math
import statistics
from collections import deque
from dataclasses import dataclass, field

__all__ = ["ChunkSizer"]


@dataclass
class ChunkSizer:
    """Sizes of the next chunk of runs.

    slots: tasks in flight at a time (twice the workers); target_s: the wall time a chunk
    aims at (s); max_runs: a cap on the runs of one chunk; window: how many of the latest
    run times the median is taken over.
    """

    slots: int
    target_s: float = 0.2
    max_runs: int = 256
    window: int = 64
    _walls: deque[float] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.slots < 1 or self.target_s <= 0 or self.max_runs < 1 or self.window < 1:
            raise ValueError(f"ChunkSizer: bad settings {self!r}")
        self._walls = deque(maxlen=self.window)

    def observe(self, wall_s: float | None) -> None:
        """Record the wall time (s) of one finished run (None or non-finite: ignored)."""
        if wall_s is not None and math.isfinite(wall_s) and wall_s >= 0:
            self._walls.append(float(wall_s))

    def per_run_s(self) -> float | None:
        """The median time of the latest runs (s), or None before any has finished."""
        return statistics.median(self._walls) if self._walls else None

    def size(self, remaining: int) -> int:
        """Runs in the next chunk when ``remaining`` runs are left to hand out (>= 1)."""
        per_run = self.per_run_s()
        if per_run is None:
            return 1
        by_time = int(self.target_s / per_run) if per_run > 0 else self.max_runs
        by_tail = math.ceil(remaining / (2 * self.slots))
        return max(1, min(by_time, by_tail, self.max_runs))
