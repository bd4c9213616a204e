"""Every law of uvms, once: small numba kernels shared by the simulator, the runtime and the API.

See ``docs/architecture.md`` for where each thesis equation lives. Kernels are compiled on
first use and cached on disk. Numba checks only the timestamp of a kernel's own file, while a
kernel inlines the kernels it calls from other modules: :func:`drop_stale_cache` therefore
keys the whole cache on a hash of this package's sources and removes it when any changed.
"""

import hashlib
from pathlib import Path

__all__ = ["drop_stale_cache", "kernels_cached"]


# modules outside this package whose constants the kernels freeze when they compile: the log's
# column order, the fault codes, the schema's declared choices (the kernels' option codes)
_FROZEN = ("signals.py", "faults.py", "scenarios/schema.py")
# modules outside this package with compiled entry points (they compile the kernels into
# themselves, so their caches go stale with the kernels')
_ENTRIES = (
    "control/ticks.py", "sim/plant.py", "sim/mujoco_run.py", "mujoco/plant.py",
    "bench/kernels.py",
)


def drop_stale_cache(package_dir: Path, also: tuple[Path, ...] = ()) -> None:
    """Delete numba's cached kernels if any source changed: the package's own ``*.py`` or
    the files ``also`` (whose constants the kernels freeze, or which compile kernels into
    entry points of their own). The caches are ``package_dir/__pycache__`` and the
    ``__pycache__`` beside each file of ``also``; the stamp is in the first."""
    digest = hashlib.sha256()
    for source in [*sorted(package_dir.glob("*.py")), *also]:
        digest.update(source.name.encode() + b"\0" + source.read_bytes())
    cache = package_dir / "__pycache__"
    stamp = cache / "uvms-sources.sha256"
    caches = {cache, *(source.parent / "__pycache__" for source in also)}
    try:
        if stamp.is_file() and stamp.read_text() == digest.hexdigest():
            return
        for folder in caches:
            for cached in [*folder.glob("*.nbi"), *folder.glob("*.nbc")]:
                cached.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest.hexdigest())
    except OSError:  # a read-only install: numba then caches in its user directory
        pass


def kernels_cached() -> bool:
    """Whether the closed-loop kernel is in the on-disk cache (else the next run compiles)."""
    return any((Path(__file__).parent / "__pycache__").glob("loop.run_ticks-*.nbi"))


drop_stale_cache(
    Path(__file__).parent, tuple(Path(__file__).parent.parent / f for f in _FROZEN + _ENTRIES)
)
