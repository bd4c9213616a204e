"""The machine's own wake-up latency, measured beside a run: is a late tick the node's doing?

``python -I -m uvms.bench.latency_probe OUT.npz [PERIOD_S]`` runs until SIGTERM or SIGINT:
it sleeps to absolute deadlines every ``PERIOD_S`` (5 ms by default, light enough not to
change what it measures much) and records how late each wake-up came, then writes ``OUT.npz``
whole: ``start_ns`` (monotonic clock, as the nodes' ``ticks.npz``), ``lateness_ns``, and
``sched_fifo`` (the priority it got, 0 where refused).

It asks for SCHED_FIFO 50, above the nodes' default of 10, so that the nodes cannot delay it.
A gap it records then came from below the process scheduler: another real-time task, the
kernel, or on a virtual machine the host not running the guest. ``uvms bench --runtime``
runs one beside each case and reports its gaps next to the nodes' (:func:`summarise`).
"""

from __future__ import annotations

import os
import signal
import sys
import time
from array import array

import numpy as np

from uvms.atomic import atomic_path
from uvms.runtime.realtime import set_fifo

__all__ = ["PRIORITY", "summarise", "coincidences", "main"]

PRIORITY = 50
GAP_S = 0.005  # a wake-up this late counts as a gap


def summarise(path: str | os.PathLike[str]) -> dict:
    """The probe's file as figures: ``sched_fifo``, ``wakeups``, ``lateness_p99_s``,
    ``lateness_max_s``, ``gaps`` (wake-ups at least :data:`GAP_S` late) and ``gap_times_s``
    (when the first 20 began, s from the probe's start)."""
    z = np.load(path)
    start, late = z["start_ns"], z["lateness_ns"]
    if start.size == 0:
        return {"sched_fifo": int(z["sched_fifo"]), "wakeups": 0, "lateness_p99_s": None,
                "lateness_max_s": None, "gaps": 0, "gap_times_s": []}  # fmt: skip
    gap = late >= GAP_S * 1e9
    began = (start[gap] - late[gap] - start[0]) * 1e-9
    return {
        "sched_fifo": int(z["sched_fifo"]),
        "wakeups": int(start.size),
        "lateness_p99_s": float(np.percentile(late, 99) * 1e-9),
        "lateness_max_s": float(late.max() * 1e-9),
        "gaps": int(gap.sum()),
        "gap_times_s": [round(float(t), 3) for t in began[:20]],
    }


def _windows(start: np.ndarray, late: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """[deadline, start] (ns) of each wake-up at least :data:`GAP_S` late, overlapping ones
    merged (a stall makes several ticks late in a row), in time order."""
    m = late >= GAP_S * 1e9
    a, b = start[m] - late[m], start[m]
    if a.size == 0:
        return a, b
    o = np.argsort(a, kind="stable")
    a, b = a[o], b[o]
    reach = np.maximum.accumulate(b)
    new = np.r_[True, a[1:] > reach[:-1]]
    first = np.flatnonzero(new)
    return a[first], np.maximum.reduceat(b, first)


def coincidences(probe: str | os.PathLike[str], ticks: str | os.PathLike[str]) -> dict:
    """How a node's stalls (its ``ticks.npz``) and the probe's gaps fall together:
    ``stalls`` (runs of ticks at least :data:`GAP_S` late), ``stalls_in_a_gap`` (those that
    overlap a probe gap), ``gaps_in_run`` (probe gaps between the node's first and last
    tick) and ``gaps_in_a_stall``. Stalls that come with the probe's gaps come from the
    machine: the probe shares nothing with the node but the machine."""
    p, t = np.load(probe), np.load(ticks)
    ga, gb = _windows(p["start_ns"], p["lateness_ns"])
    sa, sb = _windows(t["start_ns"], t["lateness_ns"])

    def overlapping(a, b, ca, cb) -> int:  # intervals [a, b] meeting any of [ca, cb] (sorted)
        if ca.size == 0:
            return 0
        i = np.searchsorted(ca, b, side="left")
        return int(np.sum((i > 0) & (cb[np.maximum(i - 1, 0)] > a)))

    run = t["start_ns"]
    inside = (gb >= run[0]) & (ga <= run[-1]) if run.size else np.zeros(ga.size, bool)
    return {"stalls": int(sa.size), "stalls_in_a_gap": overlapping(sa, sb, ga, gb),
            "gaps_in_run": int(inside.sum()),
            "gaps_in_a_stall": overlapping(ga[inside], gb[inside], sa, sb)}  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not 1 <= len(argv) <= 2:
        print("usage: python -m uvms.bench.latency_probe OUT.npz [PERIOD_S]", file=sys.stderr)
        return 2
    period_ns = round(float(argv[1]) * 1e9) if len(argv) == 2 else 5_000_000
    stop = []
    for s in (signal.SIGTERM, signal.SIGINT):
        signal.signal(s, lambda *_: stop.append(1))
    prio = set_fifo(PRIORITY)[0] or 0  # where refused, it measures at its inherited priority
    starts, lateness = array("q"), array("q")
    deadline = time.monotonic_ns()
    while not stop:
        deadline += period_ns
        d = deadline - time.monotonic_ns()
        if d > 0:
            time.sleep(d * 1e-9)
        now = time.monotonic_ns()
        starts.append(now)
        lateness.append(now - deadline)
        if now - deadline > period_ns:  # came back late: keep the grid from here
            deadline = now
    with atomic_path(argv[0]) as tmp, tmp.open("wb") as f:
        np.savez(f, start_ns=np.frombuffer(starts, dtype=np.int64),
                 lateness_ns=np.frombuffer(lateness, dtype=np.int64),
                 sched_fifo=np.int64(prio))  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
