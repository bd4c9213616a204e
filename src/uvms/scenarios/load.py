"""Scenario files (TOML) to :class:`~uvms.scenarios.schema.Scenario` and back, strictly.

The file's tables and keys are exactly the fields of the schema's dataclasses: a nested dataclass
is a table (``[arm.position]``), ``pushes`` an array of tables (``[[pushes]]``), a tuple field an
array. Missing keys take the dataclass defaults; an unknown key, a value of the wrong TOML type
or a value the dataclass rejects raises ``ValueError`` as ``"FILE: dotted.key: what is wrong"``.
Integers are accepted where floats are expected; booleans must be TOML booleans.

Overrides (``uvms run --set``) are ``dotted.key=VALUE`` with VALUE a TOML literal (or JSON, or a
bare string); an integer segment indexes an array of tables: ``pushes.0.t_start_s=3``.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import functools
import json
import os
import re
import tomllib
import types
import typing
from collections.abc import Iterable, Mapping
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any

import tomli_w

from uvms.scenarios.schema import Scenario

__all__ = [
    "BUILTIN_SECTIONS",
    "CONTACT_BUILTINS",
    "BLUEROV_BUILTINS",
    "builtin_names",
    "builtin_path",
    "scenario_from_dict",
    "load_scenario",
    "load_scenario_dict",
    "apply_overrides",
    "load_scenario_with_overrides",
    "scenario_to_dict",
    "scenario_to_toml",
]

# built-in name -> the thesis section it reproduces; the order is that of ``uvms list``
BUILTIN_SECTIONS: Mapping[str, str] = types.MappingProxyType(
    {
        "line-contact": "7.1.1",
        "line-approach": "7.1.2",
        "circle": "7.2",
        "regulation": "8.1.1",
        "tracking": "8.1.2",
    }
)

# built-ins of the contact coordination (issue 12, docs/contact.md): not the thesis's runs, so
# not in ``uvms list`` / ``uvms reproduce``; loaded by name like the others
CONTACT_BUILTINS: tuple[str, ...] = ("unknown-plane", "unknown-offset", "unknown-cylinder")

# built-ins of the BlueROV2 Heavy with the Reach Alpha 5 (6-DOF vehicle, thrusters, a 4-joint
# arm): ordinary scenarios of the one schema, run by every command; their claims are the
# suite ``uvms reproduce --suite bluerov``
BLUEROV_BUILTINS: tuple[str, ...] = ("hull-cleaning", "pipe-inspection")
_ALL_BUILTINS = (*BUILTIN_SECTIONS, *CONTACT_BUILTINS, *BLUEROV_BUILTINS)


def builtin_names() -> tuple[str, ...]:
    """Names of the built-in scenarios, in the order of the thesis's chapters 7 and 8."""
    return tuple(BUILTIN_SECTIONS)


def builtin_path(name: str) -> Traversable:
    """The packaged file ``NAME.toml`` of a built-in scenario (``ValueError`` if unknown)."""
    if name not in _ALL_BUILTINS:
        names = ", ".join(_ALL_BUILTINS)
        raise ValueError(f"{name!r}: not a built-in scenario (built-ins: {names})")
    return resources.files("uvms.scenarios").joinpath(f"{name}.toml")


# --- dict -> Scenario ----------------------------------------------------------------------


_KINDS = (
    (bool, "a boolean"),
    (int, "an integer"),
    (float, "a float"),
    (str, "a string"),
    (Mapping, "a table"),
    (list | tuple, "an array"),
)
# field type -> (what a message asks for, the Python types of TOML values that fit)
_SCALARS = (
    (float, "a number", int | float),
    (int, "an integer", int),
    (bool, "true or false", bool),
    (str, "a string", str),
)


def _kind(value: object) -> str:
    """The TOML name of a value's type, for messages."""
    return next((name for t, name in _KINDS if isinstance(value, t)), type(value).__name__)


def _show(value: object) -> str:
    """``value`` as TOML would spell it (near enough: JSON), for messages."""
    try:
        return json.dumps(value)
    except (TypeError, ValueError):
        return repr(value)


def _scalar(hint: object, value: object, path: str) -> object:
    for field_type, want, fits in _SCALARS:
        if hint is field_type:
            # a TOML boolean is a Python int: it fits only a bool field
            if isinstance(value, fits) and (hint is bool or not isinstance(value, bool)):
                if hint is not float:
                    return value
                try:
                    return float(value)  # type: ignore[arg-type]
                except OverflowError:  # a TOML integer past the float range
                    raise ValueError(f"{path}: {_show(value)[:20]}... is too large") from None
            raise ValueError(f"{path}: expected {want}, got {_kind(value)} {_show(value)}")
    raise TypeError(f"{path}: unsupported field type {hint!r}")  # a schema change to follow


def _convert(hint: Any, value: object, path: str) -> object:
    """``value`` from TOML as the field type ``hint``; ``path`` is the dotted key."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (types.UnionType, typing.Union):
        inner = [a for a in args if a is not type(None)]
        if value is None and len(inner) < len(args):
            return None
        return _convert(inner[0], value, path)
    if dataclasses.is_dataclass(hint):
        return _build(hint, value, path)
    if origin is tuple:
        if not isinstance(value, list | tuple):
            raise ValueError(f"{path}: expected an array, got {_kind(value)} {_show(value)}")
        if len(args) == 2 and args[1] is Ellipsis:
            elem = [args[0]] * len(value)
        else:
            if len(value) != len(args):
                raise ValueError(f"{path}: expected {len(args)} values, got {len(value)}")
            elem = list(args)
        return tuple(
            _convert(h, v, f"{path}.{i}") for i, (h, v) in enumerate(zip(elem, value, strict=True))
        )
    return _scalar(hint, value, path)


@functools.cache
def _fields_of(cls: type) -> tuple[dict[str, Any], tuple[str, ...]]:
    """(type hints, names of the init fields) of a schema dataclass: resolved once per class
    (``typing.get_type_hints`` is most of the time it takes to build a scenario)."""
    return typing.get_type_hints(cls), tuple(f.name for f in dataclasses.fields(cls) if f.init)


def _build(cls: type, data: object, path: str) -> object:
    """An instance of the dataclass ``cls`` from the table ``data`` at dotted ``path``."""
    if not isinstance(data, Mapping):
        raise ValueError(
            f"{path or '<top level>'}: expected a table, got {_kind(data)} {_show(data)}"
        )
    prefix = f"{path}." if path else ""
    hints, known = _fields_of(cls)
    kwargs: dict[str, object] = {}
    for key, value in data.items():
        if key not in known:
            close = difflib.get_close_matches(str(key), known, n=1)
            hint = f", did you mean {close[0]!r}?" if close else ""
            shown = key if re.fullmatch(r"[A-Za-z0-9_-]+", str(key)) else _show(key)  # quoted
            raise ValueError(f"{prefix}{shown}: unknown key{hint} (known: {', '.join(known)})")
        kwargs[key] = _convert(hints[key], value, prefix + key)
    try:
        return cls(**kwargs)
    except ValueError as exc:  # the dataclass names its own field; add the table's path
        raise ValueError(f"{prefix}{exc}") from None


def scenario_from_dict(d: Mapping[str, Any], source: str = "<dict>") -> Scenario:
    """The :class:`Scenario` of a parsed scenario file ``d`` (as ``tomllib`` returns it).

    Raises ``ValueError("SOURCE: dotted.key: ...")`` for an unknown key, a wrong type or a
    value the schema rejects.
    """
    try:
        return _build(Scenario, d, "")  # type: ignore[return-value]
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from None


# --- files ---------------------------------------------------------------------------------


def _read(name_or_path: str | os.PathLike[str]) -> tuple[str, str, str, Path | None]:
    """(text, source for messages, default name, folder or None) of a built-in or a file."""
    if isinstance(name_or_path, str) and name_or_path in _ALL_BUILTINS:
        src = builtin_path(name_or_path)
        # a built-in's relative arm.urdf is the package's (uvms/data/...): from its folder
        return src.read_text("utf-8"), f"{name_or_path}.toml", name_or_path, Path(str(src)).parent
    path = Path(name_or_path)
    try:
        if path.is_dir() and (path / "scenario.toml").is_file():  # the DIR of an earlier run
            path = path / "scenario.toml"
        is_file = path.is_file()
    except (OSError, ValueError) as exc:  # a NUL byte, a name too long, ...
        raise ValueError(f"{os.fspath(name_or_path)!r}: not a usable path: {exc}") from None
    if not is_file:
        raise ValueError(
            f"{os.fspath(name_or_path)}: no such scenario file or built-in name "
            f"(built-ins: {', '.join(_ALL_BUILTINS)}; uvms list)"
        )
    try:
        # "utf-8-sig": a byte-order mark (some Windows editors write one) is not TOML; drop it
        return path.read_text("utf-8-sig"), str(path), path.stem, path.resolve().parent
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: cannot read: {exc}") from None


def load_scenario_dict(name_or_path: str | os.PathLike[str]) -> tuple[dict[str, Any], str]:
    """The parsed (unvalidated) table of a built-in or a file, and its source for messages.

    A file without a ``name`` key gets the file's stem as its name. An empty file (nothing
    but blanks and comments) is an error, not the default scenario. A relative ``arm.urdf``
    is made absolute against the file's folder.
    """
    text, source, default_name, folder = _read(name_or_path)
    try:
        d = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:  # the message gives "(at line L, column C)"
        raise ValueError(f"{source}: invalid TOML: {exc}") from None
    if not d:
        raise ValueError(f"{source}: empty scenario file (no keys)")
    d.setdefault("name", default_name)
    if folder is not None:
        _absolute_urdf(d, folder)
    return d, source


def _absolute_urdf(d: dict[str, Any], folder: Path) -> None:
    """Make a relative string ``arm.urdf`` of ``d`` absolute against ``folder``, in place."""
    arm = d.get("arm")
    if isinstance(arm, dict) and isinstance(arm.get("urdf"), str) and arm["urdf"]:
        arm["urdf"] = str(folder / Path(arm["urdf"]).expanduser())


def load_scenario(name_or_path: str | os.PathLike[str]) -> Scenario:
    """A built-in scenario by name (see :func:`builtin_names`) or a ``.toml`` file by path.

    A directory holding ``scenario.toml`` (the output of ``uvms run``) is accepted too.
    Raises ``ValueError`` naming the file (and line, for TOML syntax) or the field.
    """
    d, source = load_scenario_dict(name_or_path)
    return scenario_from_dict(d, source)


# --- overrides -----------------------------------------------------------------------------


def _parse_value(text: str) -> object:
    """A TOML literal, else JSON, else the bare string."""
    try:
        parsed = tomllib.loads("v = " + text)
        if list(parsed) == ["v"]:
            return parsed["v"]
    except tomllib.TOMLDecodeError:
        pass
    try:
        return json.loads(text)
    except ValueError:
        return text


def _assign(root: dict[str, Any], keys: list[str], value: object, where: str) -> None:
    node: Any = root
    for i, key in enumerate(keys):
        last = i == len(keys) - 1
        if isinstance(node, list):
            if not key.isdigit():
                raise ValueError(f"{where}: {'.'.join(keys[:i])} is an array, index it 0, 1, ...")
            k = int(key)
            if k > len(node):
                raise ValueError(
                    f"{where}: index {k} of {'.'.join(keys[:i])} is out of range "
                    f"(it has {len(node)} entries; {len(node)} appends one)"
                )
            if k == len(node):
                node.append(value if last else {})
            elif last:
                node[k] = value
            if not last:
                node = node[k]
            continue
        if not isinstance(node, dict):
            raise ValueError(
                f"{where}: {'.'.join(keys[:i])} is {_kind(node)}, not a table or an array"
            )
        if last:
            if value is None:
                node.pop(key, None)  # JSON null: back to the default
            else:
                node[key] = value
        else:
            if key not in node:
                node[key] = [] if keys[i + 1].isdigit() else {}
            node = node[key]


def apply_overrides(d: Mapping[str, Any], assignments: Iterable[str]) -> dict[str, Any]:
    """A copy of the scenario table ``d`` with each ``"dotted.key=VALUE"`` applied in order.

    VALUE is parsed as a TOML literal (``12``, ``[-1, 0, 0]``, ``true``, ``{kp = [1, 2, 3]}``),
    else as JSON (``null`` removes the key, so it takes its default), else kept as a bare
    string (``arm.orientation=quaternion``). An integer segment indexes an array (of tables,
    ``pushes.0.t_start_s=3``, or of numbers, ``surface.point.0=0.7``); the index one past the
    end appends. ``d`` is not changed. Raises
    ``ValueError`` naming a malformed assignment. The keys are checked later, by
    :func:`scenario_from_dict`.
    """
    out = copy.deepcopy(dict(d))
    for assignment in assignments:
        where = f"override {assignment!r}"
        key, sep, text = assignment.partition("=")
        keys = [k.strip() for k in key.split(".")]
        if not sep or not all(keys):
            raise ValueError(f"{where}: expected KEY=VALUE with a dotted KEY like task.force_n=12")
        _assign(out, keys, _parse_value(text.strip()), where)
    return out


def load_scenario_with_overrides(
    name_or_path: str | os.PathLike[str], assignments: Iterable[str] = ()
) -> Scenario:
    """:func:`load_scenario`, then :func:`apply_overrides`, validated again.

    The file alone is validated first, so that an error in it is reported against the file.
    """
    d, source = load_scenario_dict(name_or_path)
    assignments = list(assignments)
    scenario = scenario_from_dict(d, source)
    if not assignments:
        return scenario
    d = apply_overrides(d, assignments)
    _absolute_urdf(d, Path.cwd())  # a path given on the command line: from the working folder
    return scenario_from_dict(d, f"{source} with overrides")


# --- Scenario -> dict / TOML ---------------------------------------------------------------


def _plain(value: object) -> object:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return scenario_to_dict(value)  # type: ignore[arg-type]
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value


def scenario_to_dict(s: Scenario) -> dict[str, Any]:
    """The scenario (or any of its nested specs) as a TOML-ready dict; ``None`` values omitted."""
    return {
        f.name: _plain(getattr(s, f.name))
        for f in dataclasses.fields(s)
        if getattr(s, f.name) is not None
    }


# tomli_w writes each array one element a line; the arrays of a scenario are short vectors
_MULTILINE_ARRAY = re.compile(r"\[\n((?: {4}[^\n\[\]{}]+,\n)+)\]")


def _one_line(match: re.Match[str]) -> str:
    return "[" + ", ".join(v.strip().rstrip(",") for v in match[1].splitlines()) + "]"


def scenario_to_toml(s: Scenario) -> str:
    """The scenario as TOML text; :func:`scenario_from_dict` of its parse gives ``s`` back."""
    d = scenario_to_dict(s)
    text = _MULTILINE_ARRAY.sub(_one_line, tomli_w.dumps(d))
    if tomllib.loads(text) != tomllib.loads(tomli_w.dumps(d)):  # never expected; be safe
        text = tomli_w.dumps(d)
    return text
