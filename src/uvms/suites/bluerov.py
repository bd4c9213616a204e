"""``uvms reproduce --suite bluerov``: the BlueROV2 Heavy + Reach Alpha 5 cases and their claims.

Two cases of :class:`uvms.sim.hull_cleaning.HullCleaning` (issue 15, docs/bluerov2-alpha5.md):

- ``hull-cleaning``: press 20 N on a vertical wall and sweep 1 m across it (32 s), the
  vehicle starting 0.5 m back, in a 0.2 m/s current towards the wall;
- ``pipe-inspection``: press 20 N on the side of a horizontal cylinder (r = 0.15 m) and
  follow it 1 m along its axis, from 0.5 m back, in a 0.2 m/s current along the pipe.

Into ``--out`` (:class:`uvms.outputs.OutputDir`: refused when not empty unless ``--force``,
``INCOMPLETE`` until ``manifest.json`` lists every file): per case ``NAME/signals.csv``
(:data:`uvms.sim.signals6.COLUMNS6`), ``NAME/case.toml`` (every value of the case),
``NAME/figures/force_attitude.png``, ``NAME/figures/thrusters.png`` and ``NAME/replay.html``
(the 3-D replay: the Alpha 5 on the BlueROV2 Heavy in 6 DOF, the wall or the pipe drawn,
:mod:`uvms.viz.hull_replay`); with ``--sweep`` the
sweep preset (both parameter sets against :data:`uvms.sim.hull_cleaning.SWEEP_CURRENTS`, on
the hull-cleaning case) as ``sweep/sweep.csv`` and ``sweep/sweep.png``; then ``report.md``
and ``report.html`` with each claim (force band, tool path error, vehicle attitude, time with
thrusters saturated) measured. Exit status 1 when a claim fails.

Options: ``--mcap`` (each case's ``run.mcap`` and ``robot.urdf`` too, :func:`write_case_mcap`),
``--only NAME`` (these cases), ``--set KEY=VALUE`` (a field of ``HullCleaning`` for
every case, e.g. ``source="wu2018"``, ``current_w=[0,0,0]``, ``duration_s=12``),
``--case-file FILE.toml`` (keys of ``HullCleaning`` for every case, its ``[gains]`` and
``[arm]`` tables too, and ``[[faults]]`` tables of kind ``thruster_fail``: ``thruster = N``
(1..8, the column ``thr_N``), ``start_s``, ``duration_s``; a case's ``case.toml`` is such a
file; an unknown key or a bad value: exit 2 naming it), ``--thruster-fail N`` (thruster N
fails at ``--thruster-fail-at`` s, default 15, until the end: the same
:class:`~uvms.scenarios.schema.FaultSpec` as the table ``kind = "thruster_fail"``,
``thruster = N``, ``start_s = S``, ``duration_s = 1e9``, added to the file's). A failed
thruster gives no thrust and the allocation is recomputed over the others; after its
``duration_s`` it is commanded again (:func:`uvms.sim.hull_cleaning.thrusters_alive`).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import html
import math
import os
import shlex
import sys
import tomllib
from collections.abc import Sequence
from pathlib import Path
from urllib.parse import quote

import numpy as np

from uvms import __version__
from uvms.atomic import atomic_path, write_text_atomic
from uvms.usage import UsageError

__all__ = ["CASES", "CLAIM_TEXT", "add_arguments", "run", "case_specs", "write_suite"]

#: The suite's cases: name -> (description, the HullCleaning fields that make it).
CASES: dict[str, tuple[str, dict]] = {
    "hull-cleaning": (
        "press 20 N on a vertical wall, sweep 1 m across it; approach from 0.5 m in a 0.2 m/s "
        "current towards the wall",
        {"surface": "wall", "current_w": (0.0, 0.2, 0.0)},
    ),
    "pipe-inspection": (
        "press 20 N on a horizontal cylinder (r 0.15 m), follow it 1 m along its axis; "
        "approach from 0.5 m in a 0.2 m/s current along the pipe",
        {"surface": "pipe", "current_w": (0.2, 0.0, 0.0)},
    ),
}

#: claim name of :func:`uvms.sim.hull_cleaning.claims` -> (what it says, unit of its value).
CLAIM_TEXT: dict[str, tuple[str, str]] = {
    "force_band": ("force within 10 % of f_d during the sweep (max |f - f_d|)", "N"),
    "path_error": ("tool path error along the surface during the sweep (max)", "m"),
    "attitude": ("vehicle roll and pitch over the whole run (max |angle|)", "deg"),
    "saturation": ("time with thrusters saturated (fraction of the run)", "1"),
}

#: One line for ``uvms list``.
SUMMARY = (
    f"BlueROV2 Heavy + Reach Alpha 5 in 6 DOF, cases {', '.join(CASES)} (--sweep, "
    "--case-file FILE, --thruster-fail N)"
)

_FIELDS_NOT_SET = ("gains", "arm", "faults")  # nested, or an option of its own

#: ``--thruster-fail``'s duration_s (s): past any run's end, the thruster stays failed
UNTIL_END_S = 1e9


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The suite's options on the ``reproduce`` parser (used with ``--suite bluerov``)."""
    parser.add_argument(
        "--sweep",
        action="store_true",
        help="--suite bluerov: also run the sweep preset (both parameter sets x 4 currents)",
    )
    parser.add_argument(
        "--case-file",
        default=None,
        metavar="FILE",
        help="--suite bluerov: a TOML of HullCleaning keys and [[faults]] (kind = "
        '"thruster_fail", thruster = N) for every case',
    )
    parser.add_argument(
        "--thruster-fail",
        type=int,
        default=None,
        metavar="N",
        help="--suite bluerov: thruster N (1..8) fails at --thruster-fail-at s",
    )
    parser.add_argument(
        "--thruster-fail-at",
        type=float,
        default=None,
        metavar="S",
        help="--suite bluerov: when the thruster fails (s, default 15)",
    )


def used_options(args: argparse.Namespace) -> list[str]:
    """The suite's options given on the command line (for a refusal without ``--suite``)."""
    given = []
    if getattr(args, "sweep", False):
        given.append("--sweep")
    if getattr(args, "case_file", None) is not None:
        given.append("--case-file")
    if getattr(args, "thruster_fail", None) is not None:
        given.append("--thruster-fail")
    if getattr(args, "thruster_fail_at", None) is not None:
        given.append("--thruster-fail-at")
    return given


def _parse_value(text: str) -> object:
    try:
        return tomllib.loads("v = " + text)["v"]
    except tomllib.TOMLDecodeError:
        return text  # a bare word: a string


def _assignments(assignments: Sequence[str]) -> dict[str, object]:
    """``--set KEY=VALUE`` as fields of HullCleaning, checked by name and kind."""
    from uvms.sim.hull_cleaning import HullCleaning

    fields = {f.name: f for f in dataclasses.fields(HullCleaning)}
    out: dict[str, object] = {}
    for a in assignments:
        key, eq, text = a.partition("=")
        key = key.strip()
        if not eq:
            raise UsageError(f"--set {a!r}: expected KEY=VALUE")
        if key in ("faults", "thruster_fail"):
            raise UsageError(
                f"--set {key}: use --thruster-fail N (1..8) or [[faults]] in --case-file"
            )
        if key not in fields or key in _FIELDS_NOT_SET:
            allowed = ", ".join(n for n in fields if n not in _FIELDS_NOT_SET)
            raise UsageError(f"--set {key}: not a field of the bluerov cases ({allowed})")
        value = _parse_value(text.strip())
        default = getattr(HullCleaning(), key)
        if isinstance(default, tuple):
            ok = isinstance(value, list) and all(
                isinstance(v, int | float) and not isinstance(v, bool) for v in value
            )
            value = tuple(float(v) for v in value) if ok else value
        elif isinstance(default, float):
            ok = isinstance(value, int | float) and not isinstance(value, bool)
            value = float(value) if ok else value
        else:
            ok = isinstance(value, type(default))
        if not ok:
            raise UsageError(
                f"--set {key}: expected {type(default).__name__} like {default!r}, got {text!r}"
            )
        out[key] = value
    return out


def read_case_file(path: str | os.PathLike[str]) -> dict:
    """The table of a ``--case-file`` (TOML), checked against ``HullCleaning``'s keys (and
    those of its nested tables and ``[[faults]]``); raises :class:`UsageError` naming the file
    and the key."""
    from uvms.scenarios.load import _build  # the scenario files' strict reader, reused
    from uvms.sim.hull_cleaning import HullCleaning

    try:
        data = tomllib.loads(Path(path).read_text("utf-8-sig"))
    except (OSError, UnicodeDecodeError) as exc:
        raise UsageError(f"--case-file {path}: cannot read: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise UsageError(f"--case-file {path}: not TOML: {exc}") from None
    try:
        _build(HullCleaning, data, "")  # every key and value, before any case runs
    except ValueError as exc:
        raise UsageError(f"--case-file {path}: {exc}") from None
    return data


def case_specs(
    names: Sequence[str] | None = None,
    assignments: Sequence[str] = (),
    thruster_fail: int | None = None,
    thruster_fail_at: float | None = None,
    case_file: str | os.PathLike[str] | None = None,
) -> dict:
    """name -> HullCleaning of each case (all by default), with ``--case-file``, ``--set``
    and the fault.

    case_file: a TOML of HullCleaning keys and ``[[faults]]`` (:func:`read_case_file`), over
    each case's own fields; ``--set`` goes over both. thruster_fail: 1..8 (the column thr_N)
    or None; thruster_fail_at: s (default 15): one more FaultSpec of kind thruster_fail, until
    the end. Bad input raises :class:`UsageError` naming the option."""
    from uvms.scenarios.load import _build
    from uvms.scenarios.schema import N_THRUSTERS, FaultSpec
    from uvms.sim.hull_cleaning import HullCleaning

    names = list(dict.fromkeys(names)) if names else list(CASES)
    for n in names:
        if n not in CASES:
            raise UsageError(f"--only: {n!r} is not a bluerov case ({', '.join(CASES)})")
    table = read_case_file(case_file) if case_file is not None else {}
    over = _assignments(assignments)
    extra: tuple = ()
    if thruster_fail is not None:
        if thruster_fail not in range(1, N_THRUSTERS + 1):
            raise UsageError(f"--thruster-fail: expected 1..{N_THRUSTERS}, got {thruster_fail}")
        at = 15.0 if thruster_fail_at is None else thruster_fail_at
        if not math.isfinite(at) or at < 0.0:
            raise UsageError(f"--thruster-fail-at: expected a time >= 0 s, got {at}")
        extra = (FaultSpec("thruster_fail", float(at), UNTIL_END_S, thruster=thruster_fail),)
    elif thruster_fail_at is not None:
        raise UsageError("--thruster-fail-at: only with --thruster-fail N")
    specs = {}
    for n in names:
        try:
            from_file = _build(HullCleaning, {**CASES[n][1], **table}, "")
        except ValueError as exc:
            raise UsageError(f"--case-file {case_file}: {n}: {exc}") from None
        try:
            faults = (*from_file.faults, *extra)
            specs[n] = dataclasses.replace(from_file, **over, faults=faults)
        except ValueError as exc:
            opt = "--thruster-fail" if extra and str(exc).startswith("faults") else "--set"
            raise UsageError(f"{opt}: {exc}") from None
        sp = specs[n]
        first = sp.t_press_s + sp.force_ramp_s + 1.0  # the claims' window opens here
        if sp.duration_s <= first + sp.period_s:
            raise UsageError(
                f"--set duration_s: {sp.duration_s:g} s ends before the claims' window "
                f"(from {first:g} s); give more than {first + sp.period_s:g} s"
            )
    return specs


# --- files ------------------------------------------------------------------------------------


def _fmt(v: float) -> str:
    v = float(v)
    if not math.isfinite(v):
        return str(v)
    return repr(v) if v != int(v) or abs(v) > 1e15 else str(int(v))


def _write_csv(path: Path, head: Sequence[str], rows) -> Path:
    with atomic_path(path) as tmp, tmp.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(head)
        for row in rows:
            w.writerow([_fmt(v) if isinstance(v, float | np.floating) else v for v in row])
        f.flush()
        os.fsync(f.fileno())
    return path


def _spec_toml(name: str, spec, how: str) -> str:
    import tomli_w

    def _set(d: dict) -> dict:  # TOML has no null: an unset field is left out
        def one(v: object) -> object:
            if isinstance(v, dict):
                return _set(v)
            if isinstance(v, list | tuple) and v and all(isinstance(x, dict) for x in v):
                return [_set(x) for x in v]  # [[faults]]
            return v

        return {k: one(v) for k, v in d.items() if v is not None}

    d = _set(dataclasses.asdict(spec))
    head = (
        f"# The bluerov case {name} of `{' '.join(how.split())}` (uvms {__version__}):\n"
        "# every field of uvms.sim.hull_cleaning.HullCleaning, defaults included\n"
        "# (the arm's unset URDF fields left out).\n\n"
    )
    return head + tomli_w.dumps(d)


def force_attitude_figure(run):
    """The press against its band, the tool path error, the vehicle's roll, pitch and depth."""
    from matplotlib.figure import Figure

    sp, c = run.spec, run.columns
    fig = Figure(figsize=(8.0, 7.5), layout="constrained")
    ax = fig.subplots(4, 1, sharex=True)
    ax[0].plot(run.t, run.force_n, label="press on the surface (N)")
    ax[0].axhspan(0.9 * sp.force_n, 1.1 * sp.force_n, alpha=0.15, label="band: f_d +- 10 %")
    ax[0].set_ylabel("force (N)")
    ax[0].legend(loc="lower right", fontsize=8)
    ax[1].plot(run.t, 1e3 * np.hypot(run.path_err_m[:, 0], run.path_err_m[:, 1]))
    ax[1].set_ylabel("path error (mm)")
    ax[2].plot(run.t, np.rad2deg(c["veh_roll"]), label="roll")
    ax[2].plot(run.t, np.rad2deg(c["veh_pitch"]), label="pitch")
    ax[2].axhline(3.0, color="k", linestyle="--", linewidth=0.8)
    ax[2].axhline(-3.0, color="k", linestyle="--", linewidth=0.8)
    ax[2].set_ylabel("attitude (deg)")
    ax[2].legend(loc="upper right", fontsize=8)
    ax[3].plot(run.t, c["veh_z"])
    ax[3].set_ylabel("veh_z (m)")
    ax[3].set_xlabel("t (s)")
    fig.suptitle(f"{sp.surface}, {sp.source}, current {tuple(sp.current_w)} m/s")
    return fig


def thruster_figure(run):
    """thr_1..thr_8 against time, saturated periods shaded, a failed thruster marked."""
    from matplotlib.figure import Figure

    sp, c = run.spec, run.columns
    fig = Figure(figsize=(8.0, 4.5), layout="constrained")
    ax = fig.subplots(2, 1, sharex=True, height_ratios=(3, 1))
    for i in range(1, 9):
        ax[0].plot(run.t, c[f"thr_{i}"], linewidth=0.8, label=f"thr_{i}")
    ax[0].fill_between(run.t, -1, 1, where=c["thr_saturated"] > 0, alpha=0.2, step="mid")
    ax[0].set_ylim(-1.05, 1.05)
    ax[0].set_ylabel("command (1)")
    ax[0].legend(ncol=4, fontsize=7, loc="lower right")
    for f in sp.faults:  # each failure's window
        ax[0].axvline(f.start_s, color="r", linewidth=0.8)
        if f.start_s + f.duration_s < sp.duration_s:
            ax[0].axvline(f.start_s + f.duration_s, color="g", linewidth=0.8)
    ax[1].plot(run.t, c["thr_saturated"], drawstyle="steps-post")
    ax[1].set_ylim(-0.1, 1.1)
    ax[1].set_ylabel("saturated")
    ax[1].set_xlabel("t (s)")
    fig.suptitle("; ".join(["thrusters", *_fault_texts(sp)]))
    return fig


def _value_text(name: str, value: float) -> str:
    unit = CLAIM_TEXT[name][1]
    if unit == "m":
        return f"{1e3 * value:.3g} mm"
    if unit == "1":
        return f"{100 * value:.3g} %"
    return f"{value:.3g} {unit}"


def _claim_rows(result: dict) -> list[list[str]]:
    return [
        [name, CLAIM_TEXT[name][0], _value_text(name, v), "<= " + _value_text(name, b),
         "PASS" if ok else "FAIL"]
        for name, (ok, v, b) in result.items()
    ]  # fmt: skip


_SWEEP_HEAD = (
    "source", "current_x", "current_y", "current_z", "force_err_n", "path_err_m",
    "attitude_deg", "saturated_fraction", "all_pass",
)  # fmt: skip


def _sweep_rows(rows: list[dict]) -> list[list]:
    return [
        [r["source"], *map(float, r["current_w"]), float(r["force_band"][1]),
         float(r["path_error"][1]), float(r["attitude"][1]), float(r["saturation"][1]),
         int(all(r[k][0] for k in CLAIM_TEXT))]
        for r in rows
    ]  # fmt: skip


def _md_table(head, rows) -> list[str]:
    def cell(x: object) -> str:
        return str(x).replace("|", "\\|")

    out = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    return out + ["| " + " | ".join(cell(x) for x in r) + " |" for r in rows] + [""]


def _html_table(head, rows) -> list[str]:
    out = ["<table>", "<tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in head) + "</tr>"]
    for r in rows:
        cls = {"PASS": ' class="pass"', "FAIL": ' class="fail"'}.get(str(r[-1]), "")
        out.append(f"<tr{cls}>" + "".join(f"<td>{html.escape(str(x))}</td>" for x in r) + "</tr>")
    return out + ["</table>"]


_CSS = (
    "body{font-family:sans-serif;margin:2em auto;max-width:70em;color:#222}"
    "table{border-collapse:collapse;margin:.8em 0 1.6em;font-size:.9em}"
    "th,td{border:1px solid #bbb;padding:.3em .6em;text-align:left}th{background:#eee}"
    "tr.pass td:last-child{background:#c8efc8}tr.fail td:last-child{background:#f6c6c6}"
    "img{max-width:48%;border:1px solid #ccc;margin:.3em}"
)


def _fault_texts(spec) -> list[str]:
    """One phrase per ``[[faults]]`` entry of a case, e.g. "thruster 3 fails at 10 s"."""
    out = []
    for f in spec.faults:
        text = f"thruster {f.thruster} fails at {f.start_s:g} s"
        if f.start_s + f.duration_s < spec.duration_s:
            text += f" for {f.duration_s:g} s"
        out.append(text)
    return out


def _case_line(spec) -> str:
    fail = "".join("; " + t for t in _fault_texts(spec))
    return (
        f"parameter set {spec.source}; current {tuple(spec.current_w)} m/s in w; "
        f"{spec.force_n:g} N over {spec.sweep_m:g} m; {spec.duration_s:g} s{fail}"
    )


def _reports(out: Path, cases: dict, sweep: tuple | None) -> tuple[Path, Path, int, int]:
    """report.md and report.html; (md, html, n_pass, n_fail)."""
    n_pass = n_fail = 0
    title = f"BlueROV2 Heavy + Reach Alpha 5: the bluerov suite (uvms {__version__})"
    intro = (
        "Each case's claims measured on this run (issue 15; the models, the parameters and "
        "their sources: docs/bluerov2-alpha5.md). Signals: one row per 10 ms control period."
    )
    md = [f"# {title}", "", intro, ""]
    ht = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">']
    ht += [f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>"]
    ht += [f"<h1>{html.escape(title)}</h1>", f"<p>{html.escape(intro)}</p>"]
    md_at, ht_at = len(md), len(ht)  # the totals go here, once counted
    head = ("claim", "what", "this run", "bound", "result")
    for name, (desc, spec, result, figs) in cases.items():
        rows = _claim_rows(result)
        n_pass += sum(r[-1] == "PASS" for r in rows)
        n_fail += sum(r[-1] == "FAIL" for r in rows)
        md += [f"## {name}", "", desc + ".", "", _case_line(spec), ""] + _md_table(head, rows)
        md += [f"![{name} {Path(f).stem}]({quote(f)})" for f in figs] + [""]
        replay = f"{name}/replay.html"
        if (out / replay).exists():
            md += [f"3-D replay: [{replay}]({quote(replay)})", ""]
        ht += [f"<h2>{html.escape(name)}</h2>", f"<p>{html.escape(desc)}.</p>"]
        ht += [f"<p>{html.escape(_case_line(spec))}</p>"] + _html_table(head, rows)
        ht += [f'<img src="{html.escape(quote(f))}" alt="{html.escape(f)}">' for f in figs]
        if (out / replay).exists():
            ht += [f'<p>3-D replay: <a href="{html.escape(quote(replay))}">{replay}</a></p>']
    if sweep is not None:
        srows, fig = sweep
        shown = [
            [r[0], f"({r[1]:g}, {r[2]:g}, {r[3]:g})", f"{r[4]:.3g}", f"{1e3 * r[5]:.3g}",
             f"{r[6]:.3g}", f"{100 * r[7]:.3g}", "PASS" if r[8] else "FAIL"]
            for r in srows
        ]  # fmt: skip
        n_pass += sum(r[-1] == "PASS" for r in shown)
        n_fail += sum(r[-1] == "FAIL" for r in shown)
        sh = ("source", "current (m/s, w)", "force error (N)", "path error (mm)",
              "roll/pitch (deg)", "saturated (%)", "all claims")  # fmt: skip
        text = "The sweep preset: hull-cleaning with both parameter sets against the current."
        md += ["## sweep", "", text, ""] + _md_table(sh, shown) + [f"![sweep]({quote(fig)})", ""]
        ht += ["<h2>sweep</h2>", f"<p>{html.escape(text)}</p>"] + _html_table(sh, shown)
        ht += [f'<img src="{html.escape(quote(fig))}" alt="sweep">']
    total = f"{n_pass} PASS, {n_fail} FAIL."
    md.insert(md_at, f"**{total}**\n")
    ht.insert(ht_at, f'<p class="totals"><b>{html.escape(total)}</b></p>')
    ht += ["</body></html>", ""]
    md_path = write_text_atomic(out / "report.md", "\n".join(md))
    html_path = write_text_atomic(out / "report.html", "\n".join(ht))
    return md_path, html_path, n_pass, n_fail


def write_suite(
    out: Path, specs: dict, how: str, sweep=None, say=print, mcap: bool = False
) -> tuple:
    """Run the cases ``specs`` (name -> HullCleaning) and, with ``sweep`` (a HullCleaning, or
    None), the sweep preset on it; write their files into ``out`` (the module's list); with
    ``mcap`` also each case's ``run.mcap`` and ``robot.urdf`` (:func:`write_case_mcap`).
    Returns (written paths, n_pass, n_fail, runs: name -> {"complete", "stop_reason"})."""
    from uvms.report.figures import save_png
    from uvms.sim.hull_cleaning import claims, simulate_hull_cleaning, sweep_figure
    from uvms.sim.hull_cleaning import sweep as run_sweep
    from uvms.viz.hull_replay import write_hull_replay

    written: list[Path] = []
    cases, runs = {}, {}
    for name, spec in specs.items():
        folder = out / name
        (folder / "figures").mkdir(parents=True, exist_ok=True)
        written.append(write_text_atomic(folder / "case.toml", _spec_toml(name, spec, how)))
        say(f"{name}: running {spec.duration_s:g} s ...", file=sys.stderr, flush=True)
        run = simulate_hull_cleaning(spec)
        names, data = run.signals()
        written.append(_write_csv(folder / "signals.csv", names, data.tolist()))
        finite = bool(np.all(np.isfinite(data)))
        runs[name] = {"complete": finite, "stop_reason": "" if finite else "not finite"}
        figs = [
            save_png(force_attitude_figure(run), folder / "figures" / "force_attitude.png"),
            save_png(thruster_figure(run), folder / "figures" / "thrusters.png"),
        ]
        written += figs
        try:
            written.append(write_hull_replay(run, folder / "replay.html", name, CASES[name][0]))
        except ValueError as exc:  # no drawable row (a diverged run): the rest still stands
            say(f"{name}: replay.html not written: {exc}", file=sys.stderr)
        if mcap:
            written += write_case_mcap(run, folder, name, runs[name]["stop_reason"])
        result = claims(run)
        n_ok = sum(ok for ok, _, _ in result.values())
        say(f"{name}: {len(run.t)} rows, {n_ok} of {len(result)} claims hold")
        rel = [p.relative_to(out).as_posix() for p in figs]
        cases[name] = (CASES[name][0], spec, result, rel)
    sweep_out = None
    if sweep is not None:
        (out / "sweep").mkdir(parents=True, exist_ok=True)
        say("sweep: 2 parameter sets x 4 currents on hull-cleaning ...", file=sys.stderr)
        rows = run_sweep(sweep)
        srows = _sweep_rows(rows)
        written.append(_write_csv(out / "sweep" / "sweep.csv", _SWEEP_HEAD, srows))
        written.append(save_png(sweep_figure(rows), out / "sweep" / "sweep.png"))
        sweep_out = (srows, "sweep/sweep.png")
    md_path, html_path, n_pass, n_fail = _reports(out, cases, sweep_out)
    return [*written, md_path, html_path], n_pass, n_fail, runs


def write_case_mcap(run, folder: Path, name: str, stop_reason: str = "") -> list[Path]:
    """``run.mcap`` and ``robot.urdf`` of one case into ``folder`` (beside its signals.csv),
    through :func:`uvms.export.write_mcap`: the Alpha 5 (its URDF, 4 joints q1..q4, u1..u4 the
    rate commands its ideal joints follow) on the plant's mount, the vehicle in 6 DOF (``/odom``
    and ``/tf`` from veh_x, veh_y, veh_z, veh_yaw (D.1), veh_roll, veh_pitch; the twist
    veh_u, veh_v, veh_w, veh_p, veh_q, veh_r), the wrench in the wrist frame p, the surface of
    the case (:func:`uvms.viz.hull_replay.hull_result`). Returns both paths."""
    from uvms.arms.reach_alpha5 import reach_alpha5_urdf_path
    from uvms.export.mcap_log import write_mcap
    from uvms.export.robot import robot_model
    from uvms.scenarios.schema import ArmSpec
    from uvms.viz.hull_replay import alpha5_mounting, hull_result

    arm = ArmSpec(
        urdf=str(reach_alpha5_urdf_path()),
        base_link="base_link",
        tip_link="tool_link",
        wrist_link="wrist_link",
    )
    model = robot_model(arm, alpha5_mounting())
    scenario = hull_result(run, name, CASES[name][0]).scenario
    return write_mcap(folder, stop_reason, model=model, scenario=scenario)


def _compiled() -> bool:
    """Whether the 6-DOF plant kernel is in numba's on-disk cache (else this run compiles)."""
    import uvms.kernels

    cache = Path(uvms.kernels.__file__).parent / "__pycache__"
    return any(cache.glob("plant6.plant6_run-*.nbi"))


def run(args: argparse.Namespace) -> int:
    """``uvms reproduce --suite bluerov``: see the module. Exit 0 when every claim holds."""
    from uvms.outputs import OutputDir

    if getattr(args, "engine", "auto") != "auto":
        raise UsageError("--engine: --suite bluerov runs its compiled kernels; leave it out")
    if getattr(args, "plant", "internal") != "internal":
        raise UsageError("--plant: --suite bluerov runs on its own 6-DOF plant; leave it out")
    fault = (args.thruster_fail, args.thruster_fail_at)
    case_file = getattr(args, "case_file", None)
    specs = case_specs(args.only, args.set, *fault, case_file=case_file)
    # the sweep preset runs on the hull-cleaning case, with the same file, --set and fault
    sweep = (
        case_specs(["hull-cleaning"], args.set, *fault, case_file=case_file)["hull-cleaning"]
        if args.sweep
        else None
    )
    words = ["uvms", "reproduce", "--suite", "bluerov"]
    for n in args.only or ():
        words += ["--only", n]
    if case_file is not None:
        words += ["--case-file", str(case_file)]
    for a in args.set:
        words += ["--set", a]
    if args.thruster_fail is not None:
        words += ["--thruster-fail", str(args.thruster_fail)]
    if args.thruster_fail_at is not None:
        words += ["--thruster-fail-at", f"{args.thruster_fail_at:g}"]
    if args.sweep:
        words.append("--sweep")
    if getattr(args, "mcap", False):
        words.append("--mcap")
    how = shlex.join(words)
    with OutputDir(args.out, args.force, how) as output:
        if not _compiled():
            print(
                "uvms: compiling the 6-DOF kernels (first run only, up to a minute) ...",
                file=sys.stderr,
                flush=True,
            )
        mcap = bool(getattr(args, "mcap", False))
        written, n_pass, n_fail, runs = write_suite(output.out, specs, how, sweep, mcap=mcap)
        complete = all(r["complete"] for r in runs.values())
        reasons = "; ".join(f"{n}: {r['stop_reason']}" for n, r in runs.items() if r["stop_reason"])
        output.finish(complete, reasons, runs)
    print(f"{n_pass} checks pass, {n_fail} fail")
    for path in written[-2:]:
        print(f"wrote {output.published(path)}")
    return 0 if n_fail == 0 and complete else 1
