"""The one decorator of every kernel, and the switch that runs the same kernels without numba.

Every law of uvms is a small function in :mod:`uvms.kernels`, decorated with :func:`kernel`
(``numba.njit`` with an on-disk cache, releasing the GIL). The simulator, the runtime nodes and
the public classes all call these functions; nothing restates them in NumPy.

:func:`jit_disabled` runs them as the plain Python they are written in (``engine="python"``:
step through a law in a debugger, read a stack trace). Inside it, every kernel name that a
module of uvms holds is rebound to the function's Python source
(``Dispatcher.py_func``), so a kernel called from Python calls the others as Python too. It
is not re-entrant across threads: one Python-mode run at a time per process (a lock says so).
"""

from __future__ import annotations

import importlib
import pkgutil
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from numba import njit
from numba.core.registry import CPUDispatcher

__all__ = ["kernel", "entry", "jit_disabled"]

_PACKAGE = "uvms.kernels"
_LOCK = threading.Lock()


def kernel(
    fn: Callable | None = None, *, inline: bool = False, release_gil: bool = True
) -> Callable:
    """Compile ``fn`` with numba (nopython, cached on disk, no GIL): one law, one place.

    Division by zero follows IEEE 754 (inf, NaN) as in NumPy, not Python's exception; the
    kernels guard the divisions that matter, so that they also run as Python.
    ``@kernel(inline=True)`` inlines the function into its compiled callers (numba does not
    inline a call that returns nested tuples by itself; each such call costs about 100 ns).
    ``release_gil=False`` for an entry point called from a Python thread that shares the
    process with busy threads (a runtime node's transport): releasing the GIL there hands it
    to them for every call.
    """
    options = {"cache": True, "nogil": release_gil, "error_model": "numpy"}
    if inline:
        options["inline"] = "always"
    if fn is None:
        return njit(**options)
    return njit(**options)(fn)


def entry(fn: Callable) -> Callable:
    """Compile an entry point: a :func:`kernel` holding the GIL (``release_gil=False``), for
    the compiled calls that Python callers (runtime nodes, the public classes, the plants'
    Python loops) make once per tick (:mod:`uvms.control.ticks`)."""
    return kernel(fn, release_gil=False)


def _kernel_modules() -> list:
    """Every module of :mod:`uvms.kernels` (imported here) and every other module of uvms
    already imported (the compiled entry points of ``uvms.control.ticks``, ``uvms.sim.plant``)."""
    pkg = importlib.import_module(_PACKAGE)
    for info in pkgutil.iter_modules(pkg.__path__):
        importlib.import_module(f"{_PACKAGE}.{info.name}")
    return [m for name, m in list(sys.modules.items()) if name.startswith("uvms.") and m]


@contextmanager
def jit_disabled() -> Iterator[None]:
    """Within the block, kernels run as Python (their ``py_func``), calling each other so."""
    with _LOCK:
        swapped = []
        for module in _kernel_modules():
            for name, obj in list(vars(module).items()):
                if isinstance(obj, CPUDispatcher):
                    swapped.append((module, name, obj))
                    setattr(module, name, obj.py_func)
        try:
            yield
        finally:
            for module, name, obj in swapped:
                setattr(module, name, obj)
