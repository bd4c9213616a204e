"""The ``--out`` folder of a command: refused unless empty, marked, listed in a manifest.

Every file is written under a temporary name and renamed (:mod:`uvms.atomic`). The marker file
``INCOMPLETE`` is written first and removed only once the command finished whole, when
``manifest.json`` (``"complete": true``, each file's size and SHA-256) is written last. A run
stopped early, failed or interrupted leaves ``INCOMPLETE`` saying why and a manifest with
``"complete": false`` (or none at all). See docs/safety.md.

Used by ``uvms run``, ``uvms reproduce`` (:mod:`uvms.cli`) and ``uvms up``
(:mod:`uvms.runtime.cli`, :mod:`uvms.runtime.supervisor`).
"""

from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path
from typing import Any

from uvms import __version__
from uvms.atomic import write_text_atomic
from uvms.usage import UsageError, one_line

__all__ = ["MANIFEST", "MARKER", "OutputDir", "write_scenario"]

MARKER = "INCOMPLETE"
MANIFEST = "manifest.json"


def _write_synced(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` whole, flushed to the disk."""
    return write_text_atomic(path, text, sync=True)


def _files(out: Path) -> dict[str, tuple[int, int]]:
    """Relative path -> (size in bytes, mtime in ns) of every file under ``out``."""
    return {
        p.relative_to(out).as_posix(): (p.stat().st_size, p.stat().st_mtime_ns)
        for p in sorted(out.rglob("*"))
        if p.is_file()
    }


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def write_scenario(scenario: Any, path: Path, how: str) -> Path:
    """Write the resolved ``scenario`` (every value, defaults included) as TOML to ``path``.

    ``how`` is the command that produced it; it goes into the header comment, on one line,
    beside the command that re-runs the file. Returns ``path``.
    """
    from uvms.scenarios import scenario_to_toml

    how = " ".join(how.split())  # a comment line, whatever the --set values hold
    header = (
        f"# The resolved scenario of `{how}` (uvms {__version__}),\n"
        f"# every value written out, defaults included. Re-run it with\n"
        f"# uvms run {path}\n\n"
    )
    return _write_synced(Path(path), header + scenario_to_toml(scenario))


class OutputDir:
    """The ``--out`` folder of one command: refused when not empty (unless ``force``), marked
    ``INCOMPLETE`` from the start, and given ``manifest.json`` at :meth:`finish`.

    Used as a context manager: an exception (Ctrl-C included) leaves ``INCOMPLETE`` saying
    so, and no manifest. ``how`` is the command line, recorded in the marker and manifest.
    """

    def __init__(self, out: str | Path, force: bool, how: str) -> None:
        self.out, self.how = Path(out), how
        if self.out.exists() and not self.out.is_dir():
            raise UsageError(f"--out: {self.out} exists and is not a directory")
        if self.out.is_dir() and any(self.out.iterdir()) and not force:
            raise UsageError(f"--out: {self.out} is not empty (add --force to write over it)")
        try:
            self.out.mkdir(parents=True, exist_ok=True)
            if force:
                self._remove_previous()
            self._mark("running: started " + time.strftime("%Y-%m-%dT%H:%M:%S%z"))
        except OSError as exc:
            raise UsageError(f"--out: cannot write to {self.out}: {exc.strerror or exc}") from None
        self.before = _files(self.out)

    def _remove_previous(self) -> None:
        """With --force: the files an earlier uvms run listed in its manifest, and the manifest."""
        manifest = self.out / MANIFEST
        try:
            listed = json.loads(manifest.read_text("utf-8")).get("files", {})
        except (OSError, ValueError, AttributeError):
            listed = {}
        root = self.out.resolve()
        for name in listed if isinstance(listed, dict) else ():
            path = (self.out / str(name)).resolve()
            if path.is_relative_to(root) and path != root and path.is_file():
                path.unlink()
        manifest.unlink(missing_ok=True)

    def _mark(self, status: str) -> None:
        _write_synced(
            self.out / MARKER,
            f"This output is not complete: {status}\nCommand: {self.how}\n"
            "A finished run removes this file and writes manifest.json.\n",
        )

    def __enter__(self) -> OutputDir:
        return self

    def __exit__(self, kind: type | None, exc: BaseException | None, tb: object) -> None:
        if exc is None:
            return
        what = "interrupted" if isinstance(exc, KeyboardInterrupt) else "failed"
        try:
            self._mark(f"{what}: {type(exc).__name__}: {one_line(exc)}")
        except OSError:
            pass

    def finish(self, complete: bool, reason: str, runs: dict[str, Any] | None = None) -> None:
        """Write the manifest (the files this command wrote) and, if complete, drop the marker."""
        now = _files(self.out)
        written = sorted(
            name
            for name, stat in now.items()
            if name not in (MARKER, MANIFEST) and self.before.get(name) != stat
        )
        manifest = {
            "complete": complete,
            "stop_reason": reason,
            "command": self.how,
            "uvms": __version__,
            "runs": runs or {},
            "files": {
                name: {"bytes": now[name][0], "sha256": _sha256(self.out / name)}
                for name in written
            },
        }
        if not complete:
            self._mark(f"stopped early: {reason}")
        _write_synced(self.out / MANIFEST, json.dumps(manifest, indent=2) + "\n")
        if complete:
            (self.out / MARKER).unlink(missing_ok=True)
