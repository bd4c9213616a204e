"""What the operating system offers a real-time loop, each asked for and each optional.

- SCHED_FIFO at ``sched_fifo`` (1..99) for every thread of the process (the transport's
  threads carry the loop's messages, they must not wait behind batch jobs); Linux's real-time
  throttling (``sched_rt_runtime_us``) still leaves 5 % of each CPU to the rest;
- CPU affinity (``cpus``: the node's CPU list);
- locked memory (``mlockall(MCL_CURRENT | MCL_FUTURE)``: no page fault stalls the loop);
- a busy-wait for the last ``busy_wait_s`` before each deadline (:class:`SpinClock`), the
  sleep's wake-up latency taken out of the jitter;
- (in :func:`uvms.runtime.runner.run_node`) the objects loaded before the loop frozen out of
  the garbage collector's sight (``gc.freeze``): no full collection of them mid-run.

:func:`apply_realtime` returns what the process got (timing.json's ``realtime``): where the
system refuses one (no permission, no such call), the node runs without it and says why.
"""

from __future__ import annotations

import ctypes
import os
import time

from uvms.runtime.clock import MonotonicClock

__all__ = ["apply_realtime", "set_fifo", "SpinClock", "thread_ids"]

_MCL_CURRENT, _MCL_FUTURE = 1, 2


def thread_ids() -> list[int]:
    """This process's thread ids (Linux), or [0] (the calling thread) elsewhere."""
    try:
        return [int(t) for t in os.listdir("/proc/self/task")]
    except OSError:
        return [0]


def set_fifo(prio: int) -> tuple[int | None, str]:
    """SCHED_FIFO ``prio`` (1..99; <= 0: not asked) for every thread of this process; returns
    the priority obtained (None: none) and why not, "" when every thread got it."""
    if prio <= 0:
        return None, "not asked for"
    if not hasattr(os, "sched_setscheduler"):
        return None, "not offered by this system"
    got, why = 0, ""
    for tid in thread_ids():
        try:
            os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(prio))
            got += 1
        except OSError as exc:  # PermissionError: no CAP_SYS_NICE / RLIMIT_RTPRIO
            why = exc.strerror or str(exc)
    if got == 0:
        return None, f"refused ({why})"
    return prio, "" if not why else f"some threads refused ({why})"


def _affinity(cpus: set[int] | None) -> tuple[list[int] | None, str]:
    if not cpus:
        return None, "not asked for"
    if not hasattr(os, "sched_setaffinity"):
        return None, "not offered by this system"
    try:
        for tid in thread_ids():
            os.sched_setaffinity(tid, cpus)
    except OSError as exc:  # a CPU this machine (or cgroup) does not have
        return None, f"refused ({exc.strerror or exc})"
    return sorted(os.sched_getaffinity(0)), ""


def _mlock(asked: bool) -> tuple[bool, str]:
    if not asked:
        return False, "not asked for"
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.mlockall(_MCL_CURRENT | _MCL_FUTURE) == 0:
            return True, ""
        return False, f"refused ({os.strerror(ctypes.get_errno())})"
    except (OSError, AttributeError) as exc:
        return False, f"not offered by this system ({exc})"


def apply_realtime(cfg, node: str, lock: bool = True) -> dict:
    """Ask for what ``cfg`` (a RuntimeConfig) names for ``node``; returns what was obtained:
    ``sched_fifo`` (priority or None), ``cpus`` (list or None), ``mlock`` (bool),
    ``busy_wait_s``, and ``why_not``: for each one asked for and not obtained, the reason.
    lock False: the threads' scheduling only (``mlockall`` once is enough, and it takes tens
    of milliseconds over a process this size: never in the loop)."""
    fifo, why_fifo = set_fifo(cfg.sched_fifo)
    cpus, why_cpus = _affinity(cfg.cpu_set(node))
    locked, why_lock = _mlock(cfg.mlock) if lock else (False, "not asked for")
    why = {k: v for k, v in (("sched_fifo", why_fifo), ("cpus", why_cpus), ("mlock", why_lock))
           if v and v != "not asked for"}  # fmt: skip
    return {"sched_fifo": fifo, "cpus": cpus, "mlock": locked,
            "busy_wait_s": float(cfg.busy_wait_s), "why_not": why}  # fmt: skip


class SpinClock(MonotonicClock):
    """The monotonic clock whose ``sleep_until`` sleeps to ``spin_s`` before the time, then
    spins (``time.monotonic_ns`` in a loop): the kernel's wake-up latency is paid early."""

    def __init__(self, spin_s: float) -> None:
        self.spin_ns = round(spin_s * 1e9)

    def sleep_until(self, t_ns: int) -> None:
        d = t_ns - self.spin_ns - time.monotonic_ns()
        if d > 0:
            time.sleep(d * 1e-9)
        while time.monotonic_ns() < t_ns:
            time.sleep(0)  # releases the GIL: the transport's threads may deliver meanwhile
