"""What a sleep costs the computation that follows it, on this machine.

A node computes once a period and sleeps in between; on a shared or virtual machine its
caches, branch predictors and TLB are cold again after the sleep, and the same computation
takes longer than back to back. :func:`measure` times a fixed workload that is not the
project's code (small NumPy solves and Python arithmetic, about as long as the arm's tick)
back to back and after each of ``n`` sleeps, in wall and thread CPU time. A ratio well above
1 in CPU time says that the machine, not the node's code, sets the compute time after a
sleep. ``uvms bench --runtime`` reports it beside the cases.
"""

from __future__ import annotations

import time

import numpy as np

__all__ = ["measure"]


def _work(a: np.ndarray, b: np.ndarray) -> float:
    s = 0.0
    for _ in range(6):
        s += float(np.linalg.solve(a, b)[0])
    for i in range(200):
        s += i * 1e-9
    return s


def _times(n: int, a: np.ndarray, b: np.ndarray, sleep_s: float) -> tuple[np.ndarray, ...]:
    wall, cpu = np.empty(n), np.empty(n)
    for i in range(n):
        if sleep_s > 0:
            time.sleep(sleep_s)
        c0 = time.thread_time_ns()
        t0 = time.perf_counter_ns()
        _work(a, b)
        wall[i] = time.perf_counter_ns() - t0
        cpu[i] = time.thread_time_ns() - c0
    return wall * 1e-9, cpu * 1e-9


def measure(sleep_s: float = 0.007, n: int = 300) -> dict[str, float]:
    """``hot_p50_s``, ``hot_p99_s`` (back to back), ``slept_p50_s``, ``slept_p99_s`` (after
    a sleep of ``sleep_s`` each), the same in CPU time (``*_cpu_*``), and ``ratio_p50`` /
    ``ratio_p99`` (slept over hot, wall time)."""
    if not (sleep_s >= 0 and n >= 10):
        raise ValueError("sleep_penalty: sleep_s >= 0 and n >= 10 expected")
    rng = np.random.default_rng(0)
    a = rng.normal(size=(6, 6)) + 6 * np.eye(6)
    b = rng.normal(size=6)
    _times(50, a, b, 0.0)  # load and warm
    hot, hot_cpu = _times(5 * n, a, b, 0.0)
    slept, slept_cpu = _times(n, a, b, sleep_s)
    r = {"sleep_s": sleep_s}
    for name, x in (("hot", hot), ("slept", slept), ("hot_cpu", hot_cpu),
                    ("slept_cpu", slept_cpu)):  # fmt: skip
        r[f"{name}_p50_s"] = float(np.percentile(x, 50))
        r[f"{name}_p99_s"] = float(np.percentile(x, 99))
    r["ratio_p50"] = r["slept_p50_s"] / r["hot_p50_s"]
    r["ratio_p99"] = r["slept_p99_s"] / r["hot_p99_s"]
    return r
