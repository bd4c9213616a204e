"""Whole-or-nothing files: write under ``NAME.part`` in the same folder, then rename.

A reader never sees half a file, and a failure (or Ctrl-C) leaves neither ``path`` nor the
``.part`` file behind. Used by every writer of the project (signals, figures, reports, replays,
manifests, timing, sweeps, benchmarks).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield the temporary path to write; on success it is renamed onto ``path``."""
    path = Path(path)
    tmp = path.with_name(path.name + ".part")
    try:
        yield tmp
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def write_text_atomic(path: str | os.PathLike[str], text: str, sync: bool = False) -> Path:
    """Write ``text`` (UTF-8) to ``path`` whole; ``sync`` also flushes it to the disk first."""
    with atomic_path(path) as tmp:
        with tmp.open("w", encoding="utf-8", newline="") as f:
            f.write(text)
            if sync:
                f.flush()
                os.fsync(f.fileno())
    return Path(path)
