"""Clocks and loop timing: absolute deadlines on ``time.monotonic_ns()``, jitter and overruns.

A loop's k-th deadline is ``epoch + k * period`` (integers, no drift). Lateness is the start
of the work minus its deadline; :class:`LoopStats` keeps every lateness (preallocated in
chunks) and summarises mean period, jitter percentiles and overruns.
"""

from __future__ import annotations

import time
from array import array

import numpy as np

__all__ = ["MonotonicClock", "FakeClock", "LoopStats"]


class MonotonicClock:
    """The system's monotonic clock (ns); ``sleep_until`` an absolute time."""

    def now_ns(self) -> int:
        return time.monotonic_ns()

    def sleep_until(self, t_ns: int) -> None:
        d = t_ns - time.monotonic_ns()
        if d > 0:
            time.sleep(d * 1e-9)


class FakeClock:
    """A clock for tests: time moves only by ``sleep_until`` / ``advance``."""

    def __init__(self, t_ns: int = 0) -> None:
        self.t_ns = int(t_ns)

    def now_ns(self) -> int:
        return self.t_ns

    def sleep_until(self, t_ns: int) -> None:
        self.t_ns = max(self.t_ns, int(t_ns))

    def advance(self, dt_s: float) -> None:
        self.t_ns += round(dt_s * 1e9)


class LoopStats:
    """Start times and lateness (ns) of a periodic loop's iterations, and its overruns."""

    def __init__(self, period_s: float) -> None:
        self.period_s = float(period_s)
        self.starts = array("q")
        self.lateness = array("q")
        self.overruns = 0
        self.rephases = 0

    def record(self, deadline_ns: int, start_ns: int) -> None:
        self.starts.append(start_ns)
        self.lateness.append(start_ns - deadline_ns)

    def summary(self) -> dict[str, float | int]:
        """period_mean_s, jitter_p50_s, jitter_p99_s (of |lateness|), overruns, rephases."""
        s = np.frombuffer(self.starts, dtype=np.int64)
        lat = np.abs(np.frombuffer(self.lateness, dtype=np.int64)) * 1e-9
        n = s.size
        return {
            "period_s": self.period_s,
            "iterations": int(n),
            "period_mean_s": float((s[-1] - s[0]) * 1e-9 / (n - 1)) if n > 1 else float("nan"),
            "jitter_p50_s": float(np.percentile(lat, 50)) if n else float("nan"),
            "jitter_p99_s": float(np.percentile(lat, 99)) if n else float("nan"),
            "jitter_max_s": float(lat.max()) if n else float("nan"),
            "overruns": int(self.overruns),
            "rephases": int(self.rephases),
        }
