"""The progress bar of a sweep: one line on stderr.

On a terminal the line is rewritten in place (``\\r``) after every run; otherwise (a log) a line
is printed at each further 10 % of the runs or after ``every_s`` seconds, whichever comes first,
and at the end.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TextIO

__all__ = ["SweepProgress"]


def _clock(seconds: float) -> str:
    s = int(round(seconds))
    h, rem = divmod(s, 3600)
    return f"{h}:{rem // 60:02d}:{rem % 60:02d}" if h else f"{rem // 60}:{rem % 60:02d}"


class SweepProgress:
    """Counts finished runs by status and shows them with the elapsed time and an estimate.

    total: runs of the sweep; skipped: those finished before (a resumed sweep), counted done.
    """

    def __init__(
        self,
        total: int,
        skipped: int,
        stream: TextIO,
        every_s: float = 30.0,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.total, self.skipped, self.stream = total, skipped, stream
        self.every_s, self.clock = every_s, clock
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.counts = {"ok": 0, "failed": 0, "unstable": 0}
        self.t0 = clock()
        self.last_line_t = self.t0
        self.last_decile = -1
        self.width = 0

    @property
    def done(self) -> int:
        return self.skipped + sum(self.counts.values())

    def line(self) -> str:
        elapsed = self.clock() - self.t0
        ran = sum(self.counts.values())
        left = self.total - self.done
        eta = f", ~{_clock(elapsed / ran * left)} left" if ran and left else ""
        pct = 100.0 * self.done / self.total if self.total else 100.0
        c = self.counts
        return (
            f"sweep {self.done}/{self.total} ({pct:.0f}%)  ok {c['ok']}  failed {c['failed']}"
            f"  unstable {c['unstable']}  {_clock(elapsed)} elapsed{eta}"
        )

    def start(self) -> None:
        if self.skipped:
            self.stream.write(f"sweep: {self.skipped} runs finished earlier, skipped\n")
        self._show(force=True)

    def update(self, status: str) -> None:
        self.counts[status] = self.counts.get(status, 0) + 1
        self._show(force=self.done == self.total)

    def _show(self, force: bool = False) -> None:
        now = self.clock()
        decile = 10 * self.done // self.total if self.total else 10
        if self.tty:
            text = self.line()
            self.stream.write("\r" + text.ljust(self.width))
            self.width = len(text)
        elif force or decile > self.last_decile or now - self.last_line_t >= self.every_s:
            self.stream.write(self.line() + "\n")
            self.last_line_t = now
        self.last_decile = max(self.last_decile, decile)
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()
