"""``uvms reproduce --suite bluerov``: the BlueROV2 Heavy + Reach Alpha 5 cases and their claims.

The cases are the built-in scenarios ``hull-cleaning`` and ``pipe-inspection``
(:data:`uvms.scenarios.BLUEROV_BUILTINS`, docs/bluerov2-alpha5.md), run by the one loop as
any scenario; their claims are :func:`uvms.report.platform_claims.platform_claims` (force
band, tool path error, vehicle attitude, time with thrusters saturated), measured and
reported by the same code as the thesis's (:func:`uvms.runs.reproduce_cases`): per case
``NAME/scenario.toml`` (re-runnable by ``uvms run``), ``NAME/signals.csv``,
``NAME/replay.html``, the figures, then ``report.md`` and ``report.html``. Exit status 1 when
a claim fails or a run stops.

Options: ``--only NAME``, ``--set KEY=VALUE`` (scenario keys, e.g. ``rov.parameters=wu2018``,
``rov.current_w=[0,0,0]``), ``--case-file FILE.toml`` (scenario tables merged over each
case's, e.g. ``[[faults]]`` of kind ``thruster_fail``; an unknown key or a bad value: exit 2
naming it), ``--thruster-fail N`` (thruster N fails at ``--thruster-fail-at`` s, default 15,
until the end: one more ``[[faults]]`` table ``kind = "thruster_fail"``), ``--sweep`` (also
hull-cleaning with both parameter sets against four currents: :data:`SWEEP_CURRENTS`),
``--mcap`` (each case's ``run.mcap``), ``--engine``.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import tomllib
from collections.abc import Sequence
from pathlib import Path

from uvms.scenarios import BLUEROV_BUILTINS, FaultSpec, Scenario
from uvms.usage import UsageError, load_scenario_arg

__all__ = ["CASES", "SWEEP_CURRENTS", "add_arguments", "used_options", "case_scenarios", "run"]

CASES = BLUEROV_BUILTINS

#: The sweep preset: both parameter sets against the current (m/s in w): none, 0.2 along
#: the wall, 0.2 towards it, 0.2 away from it.
SWEEP_CURRENTS = {
    "still": (0.0, 0.0, 0.0), "along": (0.2, 0.0, 0.0), "towards": (0.0, 0.2, 0.0),
    "away": (0.0, -0.2, 0.0),
}  # fmt: skip
SWEEP_SETS = ("vonbenzon2022", "wu2018")

#: ``--thruster-fail``'s duration_s (s): past any run's end, the thruster stays failed
UNTIL_END_S = 1e9

#: One line for ``uvms list``.
SUMMARY = (
    f"BlueROV2 Heavy + Reach Alpha 5 in 6 DOF, cases {', '.join(CASES)} (--sweep, "
    "--case-file FILE, --thruster-fail N)"
)

_TITLE = "BlueROV2 Heavy + Reach Alpha 5: the bluerov suite"
_INTRO = (
    "Each case's claims measured on this run (docs/bluerov2-alpha5.md: the models, the "
    "parameters and their sources). Rows are one per 10 ms arm tick; forces use the thesis's "
    "sign (compression negative)."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The suite's options on the ``reproduce`` parser (used with ``--suite bluerov``)."""
    parser.add_argument(
        "--sweep", action="store_true",
        help="--suite bluerov: also hull-cleaning with both parameter sets x 4 currents",
    )  # fmt: skip
    parser.add_argument(
        "--case-file", default=None, metavar="FILE",
        help="--suite bluerov: a TOML of scenario tables (e.g. [[faults]] kind = "
        '"thruster_fail") merged over every case',
    )  # fmt: skip
    parser.add_argument(
        "--thruster-fail", type=int, default=None, metavar="N",
        help="--suite bluerov: thruster N (1..8) fails at --thruster-fail-at s",
    )  # fmt: skip
    parser.add_argument(
        "--thruster-fail-at", type=float, default=None, metavar="S",
        help="--suite bluerov: when the thruster fails (s, default 15)",
    )  # fmt: skip


def used_options(args: argparse.Namespace) -> list[str]:
    """The suite's options given on the command line (for a refusal without ``--suite``)."""
    given = []
    for flag, attr in (("--sweep", "sweep"), ("--case-file", "case_file"),
                       ("--thruster-fail", "thruster_fail"),
                       ("--thruster-fail-at", "thruster_fail_at")):  # fmt: skip
        v = getattr(args, attr, None)
        if v not in (None, False):
            given.append(flag)
    return given


def _merge(base: dict, over: dict) -> dict:
    """``base`` with ``over``'s tables merged in (nested tables merged, other values
    replaced; an array of tables such as ``[[faults]]`` appended)."""
    out = dict(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            out[k] = [*out.get(k, []), *v]
        else:
            out[k] = v
    return out


def _with_file(scenario: Scenario, path: str) -> Scenario:
    """``scenario`` with the tables of the TOML file ``path`` merged over it."""
    from uvms.scenarios import scenario_from_dict, scenario_to_dict

    try:
        table = tomllib.loads(Path(path).read_text("utf-8-sig"))
    except (OSError, UnicodeDecodeError) as exc:
        raise UsageError(f"--case-file {path}: cannot read: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise UsageError(f"--case-file {path}: not TOML: {exc}") from None
    try:
        return scenario_from_dict(_merge(scenario_to_dict(scenario), table), f"--case-file {path}")
    except ValueError as exc:
        raise UsageError(f"{scenario.name}: {exc}") from None


def case_scenarios(
    names: Sequence[str] | None = None,
    assignments: Sequence[str] = (),
    thruster_fail: int | None = None,
    thruster_fail_at: float | None = None,
    case_file: str | None = None,
    sweep: bool = False,
) -> dict[str, Scenario]:
    """name -> Scenario of each case (all by default), with ``--set``, ``--case-file`` and the
    fault, and with ``sweep`` the preset's hull-cleaning variants (``hull-cleaning-SET-CURRENT``).
    Bad input raises :class:`UsageError` naming the option."""
    names = list(dict.fromkeys(names)) if names else list(CASES)
    for n in names:
        if n not in CASES:
            raise UsageError(f"--only: {n!r} is not a bluerov case ({', '.join(CASES)})")
    extra: tuple[FaultSpec, ...] = ()
    if thruster_fail is not None:
        if thruster_fail not in range(1, 9):
            raise UsageError(f"--thruster-fail: expected 1..8, got {thruster_fail}")
        at = 15.0 if thruster_fail_at is None else thruster_fail_at
        if not math.isfinite(at) or at < 0.0:
            raise UsageError(f"--thruster-fail-at: expected a time >= 0 s, got {at}")
        extra = (FaultSpec("thruster_fail", float(at), UNTIL_END_S, thruster=thruster_fail),)
    elif thruster_fail_at is not None:
        raise UsageError("--thruster-fail-at: only with --thruster-fail N")

    def build(name: str, more: Sequence[str] = ()) -> Scenario:
        s = load_scenario_arg(name, [*assignments, *more])
        if case_file is not None:
            s = _with_file(s, case_file)
        try:
            return dataclasses.replace(s, faults=(*s.faults, *extra))
        except ValueError as exc:
            raise UsageError(f"--thruster-fail: {exc}") from None

    out = {n: build(n) for n in names}
    if sweep:
        for par in SWEEP_SETS:
            for label, c in SWEEP_CURRENTS.items():
                s = build("hull-cleaning", [f"rov.parameters={par}", f"rov.current_w={list(c)}"])
                name = f"hull-cleaning-{par}-{label}"
                out[name] = dataclasses.replace(s, name=name)
    return out


def run(args: argparse.Namespace) -> int:
    """``uvms reproduce --suite bluerov``: see the module. Exit 0 when every claim holds."""
    from uvms.report.platform_claims import platform_claims
    from uvms.runs import plant_arg, reproduce_cases

    fault = (args.thruster_fail, args.thruster_fail_at)
    case_file = getattr(args, "case_file", None)
    scenarios = case_scenarios(args.only, args.set, *fault, case_file=case_file,
                               sweep=args.sweep)  # fmt: skip
    words = ["uvms reproduce --suite bluerov"]
    words += [f"--only {n}" for n in args.only or ()]
    words += [] if case_file is None else [f"--case-file {case_file}"]
    words += [f"--set {a}" for a in args.set]
    if args.thruster_fail is not None:
        words.append(f"--thruster-fail {args.thruster_fail}")
    if args.thruster_fail_at is not None:
        words.append(f"--thruster-fail-at {args.thruster_fail_at:g}")
    words += ["--sweep"] if args.sweep else []
    words += plant_arg(args)
    return reproduce_cases(
        args, scenarios, " ".join(words), "uvms reproduce --suite bluerov",
        claims=platform_claims(list(scenarios)), title=_TITLE, intro=_INTRO,
    )  # fmt: skip
