"""NumPy structured records derived from frozen dataclass declarations (no hand-written offsets).

A kernel takes its parameters and its state as records: ``p.arm.position.kp[i]``,
``st.q[j]``; numba compiles attribute access on them, and plain Python (``engine="python"``)
runs the same code on ``numpy.record``. The dtype of a record is derived from a dataclass
*instance* (so variable-length tuples take the length they have):

- ``float`` -> ``f8``; ``int`` and ``bool`` -> ``i8``;
- a tuple or array of numbers -> an ``f8`` sub-array of its shape;
- a string with declared choices (``field(metadata={"choices": ...})``) -> the ``i8`` index
  of the value in them (:func:`choices`);
  other strings (file paths) and tuples of dataclasses are not numbers: left out;
- ``None`` for an optional vector ``tuple[float, float, float] | None`` -> that many NaNs,
  for an optional number -> NaN;
- a nested dataclass -> a nested record.

Public API: :func:`dtype_of`, :func:`record`, :func:`zeros`, :func:`array_of`,
:func:`choices`, :func:`choice_index`, :func:`compose`, :func:`one`.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = [
    "dtype_of", "record", "zeros", "array_of", "choices", "choice_index", "codes", "compose",
    "floats", "one",
]  # fmt: skip



def choices(cls: type, name: str) -> tuple[str, ...] | None:
    """The allowed values of string field ``name`` of dataclass ``cls`` (None: free text)."""
    for f in dataclasses.fields(cls):
        if f.name == name and "choices" in f.metadata:
            return tuple(f.metadata["choices"])
    return None


def choice_index(cls: type, name: str, value: str) -> int:
    """Index of ``value`` in the choices of ``cls.name`` (what its record field holds)."""
    options = choices(cls, name)
    if options is None or value not in options:
        raise ValueError(f"{name}: expected one of {options}, got {value!r}")
    return options.index(value)


def floats(a: object, size: int | None = None) -> tuple[float, ...]:
    """``a`` flattened (row-major) to the tuple of Python floats the kernels take: a 3-vector
    as a 3-tuple, a (3, 3) matrix as a row-major 9-tuple. ``size``: the number of entries
    expected (ValueError otherwise)."""
    v = np.asarray(a, dtype=float).ravel()
    if size is not None and v.size != size:
        raise ValueError(f"expected {size} values, got {v.size}")
    return tuple(v.tolist())


def codes(cls: type, name: str, *values: str) -> tuple[int, ...]:
    """The integer codes of ``values`` of the string field ``cls.name`` (their indices in the
    declared choices), for a kernel's module constants: ``A, B = codes(Spec, "kind", "a", "b")``.
    ``values`` must name every choice, so that a choice added to the schema is not forgotten."""
    options = choices(cls, name)
    if options is None or sorted(values) != sorted(options):
        raise ValueError(f"{cls.__name__}.{name}: the choices are {options}, got {values}")
    return tuple(options.index(v) for v in values)


def _optional_size(annotation: object) -> int | None:
    """Entries of an optional field from its annotation: n for a tuple of n floats, 0 scalar."""
    text = str(annotation)
    if "str" in text and "float" not in text:
        return None
    if text.startswith("tuple"):
        return text.split("|")[0].count("float") or None
    return 0


def _field_dtype(cls: type, f: dataclasses.Field, value: Any) -> Any:
    """The dtype entry (without name) of one field, or None when it is not numeric."""
    if dataclasses.is_dataclass(value):
        return dtype_of(value)
    if value is None:
        size = _optional_size(f.type)
        if size is None:
            return None
        return ("f8", (size,)) if size else "f8"
    if isinstance(value, str):
        return "i8" if choices(cls, f.name) is not None else None
    if isinstance(value, bool | int | np.integer):
        return "i8"
    if isinstance(value, float | np.floating):
        return "f8"
    if isinstance(value, tuple) and any(dataclasses.is_dataclass(v) for v in value):
        return None
    a = np.asarray(value, dtype=float)
    return ("f8", a.shape) if a.shape else "f8"


def dtype_of(obj: Any) -> np.dtype:
    """The record dtype of dataclass instance ``obj`` (rules in the module docstring)."""
    try:
        return _dtype_cached(obj)
    except TypeError:  # not hashable (a field holds an array): derive it each time
        return _dtype_of(obj)


@functools.lru_cache(maxsize=256)
def _dtype_cached(obj: Any) -> np.dtype:
    return _dtype_of(obj)


def _dtype_of(obj: Any) -> np.dtype:
    entries = []
    for f in dataclasses.fields(obj):
        d = _field_dtype(type(obj), f, getattr(obj, f.name))
        if d is not None:
            entries.append((f.name, *d) if isinstance(d, tuple) else (f.name, d))
    return np.dtype(entries, align=False)


def zeros(dtype: np.dtype) -> np.record:
    """A record of ``dtype`` with every field zero (attribute access, writable)."""
    return np.zeros(1, dtype).view(np.recarray)[0]


def _fill(rec: Any, obj: Any) -> None:
    cls = type(obj)
    names = rec.dtype.names or ()
    for f in dataclasses.fields(obj):
        if f.name not in names:
            continue
        value = getattr(obj, f.name)
        if dataclasses.is_dataclass(value):
            _fill(rec[f.name], value)
        elif value is None:
            rec[f.name] = np.nan
        elif isinstance(value, str):
            rec[f.name] = choice_index(cls, f.name, value)
        else:
            rec[f.name] = value


def record(obj: Any) -> np.record:
    """The record of dataclass instance ``obj``, filled with its values."""
    rec = zeros(dtype_of(obj))
    _fill(rec, obj)
    return rec


def one(rec: Any) -> np.ndarray:
    """The structured array of one element holding the record ``rec`` (a copy); a plain
    structured ndarray (elements ``np.void``, not ``np.record``: fast to index). A compiled
    call that passes it spends about 0.5 us typing it, one that passes the record about 17 us
    (:mod:`uvms.control.ticks`)."""
    a = np.zeros(1, np.dtype((np.void, rec.dtype)))
    a[0] = rec
    return a


def array_of(objs: tuple, template: Any) -> np.ndarray:
    """A 1-D record array of the dataclass instances ``objs`` (dtype of ``template``)."""
    dt = dtype_of(template)
    out = np.rec.array(np.zeros(len(objs), dt))
    for i, obj in enumerate(objs):
        _fill(out[i], obj)
    return out


def compose(parts: Mapping[str, Any]) -> np.record:
    """One record whose fields are the records of ``parts`` (name -> dataclass instance or
    already-built record); e.g. the parameters of a run."""
    recs = {k: (v if isinstance(v, np.record | np.void) else record(v)) for k, v in parts.items()}
    rec = zeros(np.dtype([(k, r.dtype) for k, r in recs.items()]))
    for k, r in recs.items():
        rec[k] = r
    return rec
