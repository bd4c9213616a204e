"""Each node's rows on disk as it runs: raw float64 rows appended (unbuffered) to ``NAME.f64``,
the column names in ``NAME.json``. A node killed mid-run leaves every row it finished."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

__all__ = ["RowWriter", "read_rows", "six_joints"]


def six_joints(v) -> np.ndarray:
    """A joint vector (n,) (rad, rad/s) in the log's six columns (q1..q6, u1..u6): an arm of
    fewer joints logs the others as 0, as :func:`uvms.kernels.loop.log_row`."""
    v = np.asarray(v, dtype=float)
    out = np.zeros(max(6, v.size))
    out[: v.size] = v
    return out


class RowWriter:
    """Append rows of ``len(names)`` floats to ``directory/stem.f64``."""

    def __init__(self, directory: Path, stem: str, names: tuple[str, ...]) -> None:
        directory.mkdir(parents=True, exist_ok=True)
        (directory / f"{stem}.json").write_text(json.dumps({"names": list(names)}))
        self.names = names
        self.index = {n: i for i, n in enumerate(names)}
        self.row = np.full(len(names), np.nan)
        self.file = open(directory / f"{stem}.f64", "wb", buffering=0)  # noqa: SIM115

    def set(self, name: str, value) -> None:
        """Fill the current row from column ``name`` on (vectors fill consecutive columns)."""
        v = np.atleast_1d(np.asarray(value, dtype=float))
        i = self.index[name]
        self.row[i : i + v.size] = v

    def commit(self) -> None:
        if self.file is not None:
            self.file.write(self.row.tobytes())
        self.row[:] = np.nan

    def close(self) -> None:
        if self.file is not None:
            self.file.close()
            self.file = None


def read_rows(directory: Path, stem: str) -> tuple[tuple[str, ...], np.ndarray] | None:
    """(names, (n, len(names)) array), a trailing partial row ignored; None if absent."""
    head, body = directory / f"{stem}.json", directory / f"{stem}.f64"
    if not head.exists() or not body.exists():
        return None
    names = tuple(json.loads(head.read_text())["names"])
    raw = body.read_bytes()
    n = len(raw) // (8 * len(names))
    data = np.frombuffer(raw[: n * 8 * len(names)], dtype=np.float64).reshape(n, len(names))
    return names, data.copy()
