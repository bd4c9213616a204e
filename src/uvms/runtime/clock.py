"""Clocks and loop timing: absolute deadlines on ``time.monotonic_ns()``, jitter and overruns.

A loop's k-th deadline is ``epoch + k * period`` (integers, no drift). Lateness is the start
of the work minus its deadline; :class:`LoopStats` keeps every lateness (preallocated in
chunks) and summarises mean period, jitter percentiles and overruns. :class:`ComputeStats`
keeps how long each tick's own computation took (the law or the plant step alone, timed with
``time.perf_counter_ns``), apart from the waiting and the messaging around it.

Summaries are strict JSON: a figure with no sample behind it is None (``null``), never NaN.
"""

from __future__ import annotations

import math
import time
from array import array

import numpy as np

__all__ = ["MonotonicClock", "FakeClock", "LoopStats", "ComputeStats", "finite_or_none"]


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


def finite_or_none(x: float) -> float | None:
    """``x`` as a float, or None where it is not finite (strict JSON has no NaN)."""
    x = float(x)
    return x if math.isfinite(x) else None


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

    def arrays(self, prefix: str = "") -> dict[str, np.ndarray]:
        """Per iteration (int64, ns): ``start_ns`` (the loop's monotonic clock) and
        ``lateness_ns`` (start less deadline), keys prefixed with ``prefix``."""
        return {f"{prefix}start_ns": np.frombuffer(self.starts, dtype=np.int64),
                f"{prefix}lateness_ns": np.frombuffer(self.lateness, dtype=np.int64)}  # fmt: skip

    def summary(self) -> dict[str, float | int | None]:
        """period_mean_s, jitter_p50_s, jitter_p99_s, jitter_max_s (of |lateness|; None
        without samples, period_mean_s None under two), iterations, overruns, rephases."""
        a = self.arrays()
        s, lat = a["start_ns"], np.abs(a["lateness_ns"]) * 1e-9
        n = s.size
        return {
            "period_s": self.period_s,
            "iterations": int(n),
            "period_mean_s": float((s[-1] - s[0]) * 1e-9 / (n - 1)) if n > 1 else None,
            "jitter_p50_s": float(np.percentile(lat, 50)) if n else None,
            "jitter_p99_s": float(np.percentile(lat, 99)) if n else None,
            "jitter_max_s": float(lat.max()) if n else None,
            "overruns": int(self.overruns),
            "rephases": int(self.rephases),
        }


class ComputeStats:
    """Durations (ns) of one computation per tick: the law or the plant step alone.

    ``start()`` before the computation and ``stop(t0)`` after it. Two clocks: the wall time
    (``time.perf_counter_ns``: the finest, not the loop's monotonic one, which sets the
    deadlines) and the thread's CPU time (``time.thread_time_ns``). Where the wall p99 is far
    above the CPU p99 the thread was waiting in the middle of its computation (preempted by
    another process, or for the GIL): the fix is in the scheduling, not in the code.
    """

    def __init__(self) -> None:
        self.ns = array("q")
        self.cpu_ns = array("q")

    @staticmethod
    def start() -> tuple[int, int]:
        cpu = time.thread_time_ns()  # first: its cost (a system call, ~2 us) is not timed
        return time.perf_counter_ns(), cpu

    def stop(self, t0: tuple[int, int]) -> None:
        wall = time.perf_counter_ns()
        self.cpu_ns.append(time.thread_time_ns() - t0[1])
        self.ns.append(wall - t0[0])

    def add(self, duration_ns: int) -> None:
        self.ns.append(int(duration_ns))

    def arrays(self, prefix: str = "") -> dict[str, np.ndarray]:
        """Per computation (int64, ns): ``compute_ns`` (wall) and ``compute_cpu_ns`` (the
        thread's CPU time; empty where only :meth:`add` was used)."""
        return {f"{prefix}compute_ns": np.frombuffer(self.ns, dtype=np.int64),
                f"{prefix}compute_cpu_ns": np.frombuffer(self.cpu_ns, dtype=np.int64)}  # fmt: skip

    def summary(self) -> dict[str, float | int | None]:
        """compute_p50_s, compute_p99_s, compute_max_s (s; None without samples),
        compute_samples, and compute_cpu_p50_s, compute_cpu_p99_s (the thread's CPU time)."""
        d = np.frombuffer(self.ns, dtype=np.int64) * 1e-9
        c = np.frombuffer(self.cpu_ns, dtype=np.int64) * 1e-9
        n = d.size
        return {
            "compute_samples": int(n),
            "compute_p50_s": float(np.percentile(d, 50)) if n else None,
            "compute_p99_s": float(np.percentile(d, 99)) if n else None,
            "compute_max_s": float(d.max()) if n else None,
            "compute_cpu_p50_s": float(np.percentile(c, 50)) if c.size else None,
            "compute_cpu_p99_s": float(np.percentile(c, 99)) if c.size else None,
        }
