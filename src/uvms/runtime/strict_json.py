"""Strict JSON for the runtime's files (timing.json): no bare NaN or Infinity.

Python's ``json`` writes ``NaN`` and ``Infinity`` by default, which no strict JSON reader
accepts. Here a non-finite float becomes ``null`` (no value), and anything else that JSON cannot
hold is an error (``allow_nan=False`` checks what the conversion missed).
"""

from __future__ import annotations

import json
import math

__all__ = ["strict", "dumps"]


def strict(obj):
    """``obj`` with every non-finite float (at any depth of dicts, lists, tuples) None."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: strict(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [strict(v) for v in obj]
    return obj


def dumps(obj, indent: int | None = 1) -> str:
    """``obj`` as strict JSON text (non-finite floats as null), ending in a newline."""
    return json.dumps(strict(obj), indent=indent, allow_nan=False) + "\n"
