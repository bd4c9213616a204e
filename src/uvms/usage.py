"""Bad input from the command line: the error every command reports in one line, exit status 2.

Each command module (``uvms.cli``, ``uvms.runtime.cli``, ``uvms.sweep.cli``, ``uvms.bench.cli``)
raises :class:`UsageError` with a message that names the field or file; ``uvms.cli.main`` prints
it as ``uvms: error: ...`` and returns 2 (docs/safety.md).
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["UsageError", "load_scenario_arg", "one_line"]


class UsageError(Exception):
    """Bad input from the command line; reported in one line with exit status 2."""


def one_line(exc: BaseException) -> str:
    """The message of ``exc`` on a single line (newlines become spaces)."""
    return " ".join(str(exc).split("\n"))


def load_scenario_arg(name_or_path: str, assignments: Sequence[str] = ()):
    """The scenario named on the command line (a built-in or a .toml file), with ``--set``.

    ``assignments`` are the ``KEY=VALUE`` strings of ``--set``. A bad file, name or value
    raises :class:`UsageError` whose message names it (the loader's own message).
    """
    from uvms.scenarios import load_scenario_with_overrides

    try:
        return load_scenario_with_overrides(name_or_path, assignments)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
