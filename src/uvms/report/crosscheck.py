"""``uvms crosscheck``: the thesis's five built-ins on the internal plant and on MuJoCo.

For each built-in it runs the same scenario on both plants (:func:`uvms.sim.simulate` with
``plant="internal"`` and ``plant="mujoco"``) and reports, per signal group, the RMS and the
largest absolute difference of the two logs row by row (the rows are the same arm ticks):

- force: ``force_x``, ``force_y``, ``force_z`` (the sensor's reading, N, frame p);
- tool position: ``ee_x``, ``ee_y``, ``ee_z`` (the deformed tip, m, w);
- vehicle pose: ``veh_x``, ``veh_y`` (m) and ``veh_yaw`` (rad).

A group's difference is within tolerance when its RMS is below :data:`TOLERANCES`. A group
whose RMS or largest difference is above it is explained by a measurement: one plant is run
again with one part of its physics made like the other's (:data:`VARIANTS`: the internal
plant without the Nomad's velocity loop, fig. 3.4, which MuJoCo's vehicle does not have; the
internal plant with first-order joints, fig. 4.2, at the servos' time constant; MuJoCo with
servos four times faster, closer to the internal plant's ideal joints; MuJoCo with the tool
after the sensor five times lighter, whose inertial force the sensor reads; MuJoCo
with a tenth of the tip's damping, the internal plant's tip having none), and the
difference to the other plant is measured again. The report gives the variant that brings
the group closest and how much of the difference it accounts for. A claim that holds on the
internal plant and fails on MuJoCo is measured again on MuJoCo with the faster servos.

Each claim of the thesis (:func:`uvms.report.claims.evaluate_claims`) is measured on both
plants. Written under ``--out``: ``crosscheck.md`` (the tables), ``crosscheck.json``,
``figures/NAME.png`` (both plants overlaid), ``NAME/internal/signals.csv`` and
``NAME/mujoco/signals.csv``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

__all__ = [
    "GROUPS",
    "TOLERANCES",
    "VARIANTS",
    "differences",
    "run_crosscheck",
    "add_commands",
]

GROUPS: dict[str, tuple[tuple[str, ...], str]] = {
    "force": (("force_x", "force_y", "force_z"), "N"),
    "tool position": (("ee_x", "ee_y", "ee_z"), "m"),
    "vehicle position": (("veh_x", "veh_y"), "m"),
    "vehicle heading": (("veh_yaw",), "rad"),
}
# RMS tolerances: the sensor's noise figure (0.5 N, the built-ins' SensorSpec); the thesis's
# tool errors of about 1 mm (8.2) doubled; a vehicle within 1 cm and 1 degree
TOLERANCES = {"force": 0.5, "tool position": 0.002, "vehicle position": 0.01,
              "vehicle heading": math.radians(1.0)}  # fmt: skip
# the variants that measure where a difference comes from: (the plant run again, its --set,
# the MuJoCo plant's what-if arguments)
VARIANTS: dict[str, tuple[str, tuple[str, ...], dict]] = {
    "internal without the Nomad's lag": ("internal", ("nomad.tau_s=0.001",), {}),
    "internal with first-order joints": ("internal", ("arm.joint_model=first_order",), {}),
    "MuJoCo with 4x faster servos": ("mujoco", ("arm.joint_time_constant_s=0.0025",), {}),
    "MuJoCo with a 5x lighter tool": ("mujoco", (), {"tool_mass_scale": 0.2}),
    "MuJoCo with the tip's damping / 10": ("mujoco", (), {"tip_damping_scale": 0.1}),
}
STIFF_SERVOS = "MuJoCo with 4x faster servos"


def _variant(name: str, label: str, overrides: Sequence[str]):  # noqa: ANN202
    from uvms.sim import simulate
    from uvms.sim.mujoco_run import simulate_mujoco
    from uvms.usage import load_scenario_arg

    plant, sets, what_if = VARIANTS[label]
    scenario = load_scenario_arg(name, tuple(overrides) + sets)
    if plant == "internal":
        return simulate(scenario)
    return simulate_mujoco(scenario, **what_if)


def differences(a, b) -> dict[str, dict[str, float]]:  # noqa: ANN001
    """Per group of :data:`GROUPS`: ``rms`` and ``max`` of the row-by-row differences of the
    Results a and b over their common rows (every signal of the group pooled), in the group's
    unit; ``rows`` the rows compared."""
    n = min(len(a.data), len(b.data))
    out = {}
    for group, (names, _) in GROUPS.items():
        d = np.concatenate([a[name][:n] - b[name][:n] for name in names])
        d = d[np.isfinite(d)]
        out[group] = {
            "rms": float(np.sqrt(np.mean(d * d))) if d.size else math.nan,
            "max": float(np.max(np.abs(d))) if d.size else math.nan,
            "rows": n,
        }
    return out


def _figure(name: str, a, b, path: Path) -> Path:  # noqa: ANN001
    """The two plants overlaid: force_z, the tool's position, the vehicle's pose."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [
        ("force_z", "N", ("force_z",)), ("tool x, y, z", "m", ("ee_x", "ee_y", "ee_z")),
        ("vehicle x, y", "m", ("veh_x", "veh_y")), ("vehicle heading", "rad", ("veh_yaw",)),
    ]  # fmt: skip
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 9), sharex=True)
    for ax, (title, unit, names) in zip(axes, panels, strict=True):
        for i, col in enumerate(names):
            c = f"C{i}"
            ax.plot(a.t, a[col], color=c, lw=1.2, label=f"{col} internal")
            ax.plot(b.t, b[col], color=c, lw=1.0, ls="--", label=f"{col} MuJoCo")
        ax.set_ylabel(f"{title} ({unit})")
        ax.legend(fontsize=7, ncol=2, loc="best")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(f"{name}: internal plant (solid) and MuJoCo (dashed)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _fmt(v: float, unit: str) -> str:
    if unit == "m":
        return f"{v * 1000:.3g} mm"
    if unit == "rad":
        return f"{math.degrees(v):.3g} deg"
    return f"{v:.3g} {unit}"


def run_crosscheck(
    names: Sequence[str], out: Path, overrides: Sequence[str] = (), stream=sys.stderr  # noqa: ANN001
) -> dict:
    """Run ``names`` on both plants and the variants, write the files (module docstring)
    under ``out``, return the summary written to ``crosscheck.json``."""
    from uvms.report.claims import evaluate_claims
    from uvms.sim import simulate
    from uvms.usage import load_scenario_arg

    runs: dict[str, dict] = {}
    internal, mujoco = {}, {}
    for name in names:
        s = load_scenario_arg(name, overrides)
        print(f"crosscheck {name}: internal, MuJoCo ...", file=stream, flush=True)
        a = simulate(s)
        b = simulate(s, plant="mujoco")
        internal[name], mujoco[name] = a, b
        for label, r in (("internal", a), ("mujoco", b)):
            (out / name / label).mkdir(parents=True, exist_ok=True)
            r.to_csv(out / name / label / "signals.csv")
        diff = differences(a, b)
        explained = {}
        variants: dict = {}  # each variant run once per built-in, when a group needs it
        for group, dg in diff.items():
            tol = TOLERANCES[group]
            stat = "rms" if dg["rms"] > tol else ("max" if dg["max"] > tol else None)
            if stat is None:
                continue
            trials = {}
            for label, (plant, _, _) in VARIANTS.items():
                if label not in variants:
                    variants[label] = _variant(name, label, overrides)
                other = b if plant == "internal" else a
                trials[label] = differences(variants[label], other)[group][stat]
            best = min(trials, key=trials.get)
            explained[group] = {"stat": stat, "variants": trials, "best": best,
                                "share": 1.0 - trials[best] / dg[stat]}  # fmt: skip
        runs[name] = {
            "complete": {"internal": a.complete, "mujoco": b.complete},
            "wall_s": {"internal": a.meta["wall_time_s"], "mujoco": b.meta["wall_time_s"]},
            "duration_s": s.duration_s, "differences": diff, "explained": explained,
            "figure": str(_figure(name, a, b, out / "figures" / f"{name}.png").relative_to(out)),
        }  # fmt: skip
    claims = []
    ci, cm = evaluate_claims(internal), evaluate_claims(mujoco)
    stiff: dict = {}  # the cases of a claim that fails on MuJoCo alone, with stiffer servos
    for (claim, mi), (_, mm) in zip(ci, cm, strict=True):
        if mi.passed is None and mm.passed is None:
            continue
        entry = {"id": claim.id, "case": claim.case, "text": claim.text,
                 "tolerance": claim.tolerance, "internal": mi.value_text,
                 "internal_pass": mi.passed, "mujoco": mm.value_text,
                 "mujoco_pass": mm.passed}  # fmt: skip
        if mi.passed and mm.passed is False:
            for case in claim.needs:
                if case not in stiff:
                    stiff[case] = _variant(case, STIFF_SERVOS, overrides)
            (_, ms), = evaluate_claims({**mujoco, **stiff}, [claim])
            entry["explained"] = {"variant": STIFF_SERVOS, "passed": ms.passed,
                                  "value": ms.value_text}  # fmt: skip
        claims.append(entry)
    summary = {"runs": runs, "claims": claims, "tolerances": TOLERANCES,
               "variants": {k: [p, list(v), w] for k, (p, v, w) in VARIANTS.items()}}
    (out / "crosscheck.json").write_text(json.dumps(summary, indent=2) + "\n")
    (out / "crosscheck.md").write_text(_markdown(summary))
    return summary


def _verdict(p: bool | None) -> str:
    return "n/a" if p is None else ("PASS" if p else "FAIL")


def _markdown(summary: Mapping) -> str:
    lines = [
        "# Cross-check: the internal plant and MuJoCo",
        "",
        "The same controllers, scenario and sensor noise draws on both plants; differences "
        "row by row (the same arm ticks), every signal of a group pooled. Tolerances on the "
        "RMS: " + ", ".join(f"{g} {_fmt(t, GROUPS[g][1])}" for g, t in TOLERANCES.items())
        + ".",
        "",
        "| run | group | RMS | max | RMS within tolerance | above it (RMS or max): the variant "
        "that brings it closest, the difference left |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for name, r in summary["runs"].items():
        for group, d in r["differences"].items():
            unit = GROUPS[group][1]
            ok = d["rms"] <= TOLERANCES[group]
            ex = r["explained"].get(group)
            why = ""
            if ex is not None:
                why = f"{ex['stat']}: {ex['best']}: {_fmt(ex['variants'][ex['best']], unit)} " \
                      f"({100 * ex['share']:.0f} % of it)"  # fmt: skip
            lines.append(f"| {name} | {group} | {_fmt(d['rms'], unit)} | {_fmt(d['max'], unit)} "
                         f"| {'yes' if ok else 'no'} | {why} |")  # fmt: skip
    lines += ["", "| run | wall time internal (s) | wall time MuJoCo (s) | complete |",
              "| --- | --- | --- | --- |"]  # fmt: skip
    for name, r in summary["runs"].items():
        w, c = r["wall_s"], r["complete"]
        lines.append(f"| {name} | {w['internal']:.3g} | {w['mujoco']:.3g} | "
                     f"{c['internal']} / {c['mujoco']} |")  # fmt: skip
    lines += ["", "## The thesis's claims on both plants", "",
              "| claim | case | internal | MuJoCo | tolerance |", "| --- | --- | --- | --- | --- |"]
    for c in summary["claims"]:
        lines.append(f"| {c['id']} | {c['case']} | {_verdict(c['internal_pass'])}: "
                     f"{c['internal']} | {_verdict(c['mujoco_pass'])}: {c['mujoco']} | "
                     f"{c['tolerance']} |")  # fmt: skip
    failed = [c for c in summary["claims"] if "explained" in c]
    if failed:
        lines += ["", "Claims that hold on the internal plant and not on MuJoCo, measured again "
                  "on MuJoCo with stiffer joint servos (the servos of the MuJoCo arm give way "
                  "under a load by kp^-1 of it; the internal plant's joints do not):", "",
                  "| claim | variant | verdict | value |", "| --- | --- | --- | --- |"]
        for c in failed:
            e = c["explained"]
            lines.append(f"| {c['id']} | {e['variant']} | {_verdict(e['passed'])} | "
                         f"{e['value']} |")  # fmt: skip
    lines += ["", "Figures: " + ", ".join(f"[{n}]({r['figure']})"
                                          for n, r in summary["runs"].items()), ""]  # fmt: skip
    return "\n".join(lines)


def _crosscheck(args: argparse.Namespace) -> int:
    from uvms.mujoco import available
    from uvms.outputs import OutputDir
    from uvms.scenarios import builtin_names
    from uvms.usage import UsageError

    if not available():
        raise UsageError("crosscheck: needs the mujoco package (pip install 'uvms[mujoco]')")
    for where, given in (("crosscheck", args.names), ("--only", args.only or ())):
        for name in given:
            if name not in builtin_names():
                raise UsageError(f"{where}: {name!r} is not a built-in scenario "
                                 f"(built-ins: {', '.join(builtin_names())})")  # fmt: skip
    chosen = [*args.names, *(args.only or ())]  # the positional names and --only together
    names = list(dict.fromkeys(chosen)) if chosen else list(builtin_names())
    how = " ".join(["uvms crosscheck", *names] if chosen else ["uvms crosscheck"])
    how = " ".join([how] + [f"--set {a}" for a in args.set])
    with OutputDir(args.out, args.force, how) as output:
        summary = run_crosscheck(names, output.out, args.set)
        done = all(all(r["complete"].values()) for r in summary["runs"].values())
        output.finish(done, "" if done else "a run stopped early (see crosscheck.json)")
    print((output.out / "crosscheck.md").read_text())
    print(f"wrote {output.out / 'crosscheck.md'}")
    return 0 if done else 1


def add_commands(sub: argparse._SubParsersAction, set_help: str) -> None:
    """Add ``crosscheck`` to the ``uvms`` parser."""
    p = sub.add_parser("crosscheck", help="the five built-ins on the internal plant and MuJoCo")
    p.add_argument("names", nargs="*", metavar="NAME",
                   help="the built-ins to run (default: all five)")  # fmt: skip
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--only", action="extend", nargs="+", metavar="NAME",
                   help="run only these built-ins (as NAME ...)")  # fmt: skip
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help=set_help)
    p.add_argument("--force", action="store_true", help="write into a non-empty --out")
    p.set_defaults(func=_crosscheck)


