"""The compiled engine: the whole closed loop (plant, both controllers, log) in numba.

``uvms.simulate(scenario, engine="compiled")`` runs here; ``engine="auto"`` (the default)
comes here whenever :func:`unsupported_option` finds nothing, else runs the Python engine,
which stays the readable reference. Kernels are compiled on first use and cached on disk
(``cache=True``), so later processes load them instead of compiling.

Numba checks only the timestamp of a kernel's own file, while ``loop.run_ticks`` inlines the
kernels of every module here: :func:`_drop_stale_cache` therefore keys the whole cache on a
hash of this package's sources, and removes it when any of them changed (an edit, an upgrade).
"""

import hashlib
from pathlib import Path


def _drop_stale_cache(package_dir: Path) -> None:
    """Delete numba's cached kernels in ``package_dir/__pycache__`` if any source changed."""
    digest = hashlib.sha256()
    for source in sorted(package_dir.glob("*.py")):
        digest.update(source.name.encode() + b"\0" + source.read_bytes())
    cache = package_dir / "__pycache__"
    stamp = cache / "uvms-sources.sha256"
    try:
        if stamp.is_file() and stamp.read_text() == digest.hexdigest():
            return
        for cached in [*cache.glob("*.nbi"), *cache.glob("*.nbc")]:
            cached.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest.hexdigest())
    except OSError:  # a read-only install: numba then caches in its user directory
        pass


def kernels_cached() -> bool:
    """Whether the closed-loop kernel is in the on-disk cache (else the next run compiles)."""
    return any((Path(__file__).parent / "__pycache__").glob("loop.run_ticks-*.nbi"))


_drop_stale_cache(Path(__file__).parent)

from uvms.sim.compiled.engine import (  # noqa: E402  (after the cache check, on purpose)
    ENGINES,
    resolve_engine,
    simulate_compiled,
    unsupported_option,
)

__all__ = ["ENGINES", "kernels_cached", "resolve_engine", "simulate_compiled", "unsupported_option"]
