"""The ``live`` marker, kept honest: a test that starts a process or a browser must carry it.

``pytest -m "not live"`` is the quick local run; CI runs everything. So that the quick run
really starts nothing, every test (its setup, call and teardown) is watched: if it starts a
Python interpreter, ``uvms``, a Node.js program (Playwright's driver) or a browser through
:mod:`subprocess`, or any :mod:`multiprocessing` process (process pools, dask workers), and is
not marked ``@pytest.mark.live``, that phase fails with the command it started. The process
itself still runs as it would: the watch changes no behaviour, it only reports.

Other programs (``fc-list`` for matplotlib's font cache, ``ldconfig`` for ``ctypes``) are
library internals, not the test's own processes, and are not counted.
"""

from __future__ import annotations

import multiprocessing.process
import os
import subprocess
import sys
import threading

import pytest

# programs whose start makes a test live (basename, before any version suffix)
_LIVE_PROGRAMS = ("python", "uvms", "node", "chromium", "chromium-browser", "chrome", "headless")

_lock = threading.Lock()
_current: list[pytest.Item] = []  # the item whose phase runs now (at most one)
_started: dict[str, list[str]] = {}  # nodeid -> what it started, unmarked tests only


def _program(args) -> str:
    """The program a Popen call starts, as one short string (its argv, abridged)."""
    if isinstance(args, (str, bytes, os.PathLike)):
        argv = [os.fsdecode(args)]
    else:
        argv = [os.fsdecode(a) for a in args]
    return " ".join(argv)[:200]


def _is_live_program(args, executable) -> bool:
    if executable is not None:
        first = os.fsdecode(executable)
    elif isinstance(args, (str, bytes, os.PathLike)):
        first = os.fsdecode(args).split()[0] if os.fsdecode(args).split() else ""
    else:
        first = os.fsdecode(args[0]) if len(args) else ""
    if first and os.path.realpath(first) == os.path.realpath(sys.executable):
        return True
    name = os.path.basename(first).lower()
    return any(name.startswith(p) for p in _LIVE_PROGRAMS)


def _record(what: str) -> None:
    with _lock:
        if not _current:
            return  # collection or a session fixture outside any test's phase
        item = _current[0]
        if item.get_closest_marker("live") is None:
            _started.setdefault(item.nodeid, []).append(what)


_popen_init = subprocess.Popen.__init__
_process_start = multiprocessing.process.BaseProcess.start


def _watched_popen_init(self, args, *a, **kw):
    if _is_live_program(args, kw.get("executable")):
        _record(f"subprocess: {_program(args)}")
    return _popen_init(self, args, *a, **kw)


def _watched_process_start(self):
    _record(f"multiprocessing: {type(self).__name__} {self.name}")
    return _process_start(self)


def pytest_configure(config: pytest.Config) -> None:
    subprocess.Popen.__init__ = _watched_popen_init
    multiprocessing.process.BaseProcess.start = _watched_process_start


def pytest_unconfigure(config: pytest.Config) -> None:
    subprocess.Popen.__init__ = _popen_init
    multiprocessing.process.BaseProcess.start = _process_start


def _unmarked(item: pytest.Item) -> str:
    """The complaint for ``item`` ("" if it started nothing or is marked live); clears it."""
    with _lock:
        _current.clear()
        found = _started.pop(item.nodeid, [])
    if not found:
        return ""
    started = "; ".join(dict.fromkeys(found))
    return f"this test starts processes but is not marked @pytest.mark.live: {started}"


def _watch(item: pytest.Item):
    with _lock:
        _current[:] = [item]
    try:
        yield
    except BaseException as exc:
        if message := _unmarked(item):
            exc.add_note(message)  # the test failed anyway; say it also needs the mark
        raise
    if message := _unmarked(item):
        pytest.fail(message, pytrace=False)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_setup(item: pytest.Item):
    return (yield from _watch(item))


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item: pytest.Item):
    return (yield from _watch(item))


@pytest.hookimpl(wrapper=True)
def pytest_runtest_teardown(item: pytest.Item):
    return (yield from _watch(item))
