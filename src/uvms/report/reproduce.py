"""The reproduction report: the thesis's claims of chapters 7 and 8 against this run's results.

:func:`write_reproduction` writes into one folder the thesis's figures (``figures/fig_7_1.png``
... and the manipulability map ``figures/fig_6_5.png``), each case's 3-D replay
``NAME/replay.html`` (:func:`uvms.viz.write_replay`), ``report.md`` and ``report.html`` (one
self-contained page, inline CSS, figures and replays by relative path). Every file is written
under a temporary name and renamed once complete, so a reader never sees half a file.
"""

from __future__ import annotations

import html
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import quote

import numpy as np

from uvms import __version__
from uvms.arms import manipulability, manipulability_map, optimize_posture, zebra_zero
from uvms.atomic import write_text_atomic
from uvms.report.claims import Claim, Measured, evaluate_claims
from uvms.report.figures import (
    THESIS_CASES,
    figure_titles,
    generic_titles,
    plottable,
    save_png,
    write_generic_figures,
    write_thesis_figures,
)
from uvms.report.posture import plot_manipulability_map
from uvms.scenarios.schema import Q_STAR_DEG, Scenario
from uvms.sim.result import Result
from uvms.viz import write_replay

__all__ = ["ReproductionSummary", "write_reproduction"]


@dataclass(frozen=True)
class ReproductionSummary:
    """What :func:`write_reproduction` wrote: claim counts and the paths of its files."""

    n_pass: int
    n_fail: int
    n_not_run: int
    md_path: Path
    html_path: Path
    figure_paths: tuple[Path, ...]


@dataclass(frozen=True)
class _Fig:
    """One figure of the report: title and path relative to the report's folder."""

    title: str
    rel: str


@dataclass(frozen=True)
class _Posture:
    """Fig. 6.5's numbers: thesis q* and the optimum (deg), their |det J_p| (m^3)."""

    fig: _Fig
    q_opt_deg: tuple[float, ...]
    w_thesis: float
    w_opt: float


@dataclass(frozen=True)
class _Content:
    """Everything the two report formats show, already measured."""

    results: Mapping[str, Result]
    cases: tuple[str, ...]
    evaluated: tuple[tuple[Claim, Measured], ...]
    figures: Mapping[str, tuple[_Fig, ...]]
    posture: _Posture | None  # fig. 6.5 (the thesis's suite), None for another suite
    replays: Mapping[str, str] = field(default_factory=dict)  # case -> replay.html, relative
    title: str = ""
    intro: str = ""


# --- files ------------------------------------------------------------------------------------


def _write_text(path: Path, text: str) -> Path:
    """Write ``text`` (UTF-8) under a temporary name, then rename it to ``path``."""
    return write_text_atomic(path, text)


def _rel(path: Path, root: Path) -> str:
    return path.relative_to(root).as_posix()


def _write_figures(name: str, r: Result, out: Path) -> tuple[_Fig, ...]:
    """The thesis's figures of a built-in case, the generic set (in its own folder) otherwise."""
    figs = out / "figures"
    r = plottable(r)  # a diverged run's figures draw what can be drawn
    if name in THESIS_CASES:
        titles, paths = figure_titles(name), write_thesis_figures(name, r, figs)
    else:
        titles, paths = generic_titles(name), write_generic_figures(r, figs / _safe(name))
    return tuple(_Fig(titles[k], _rel(p, out)) for k, p in paths.items())


def _write_replay(name: str, r: Result, out: Path) -> str | None:
    """``NAME/replay.html``, the run in 3-D (relative path), or None when no row has a pose."""
    (out / _safe(name)).mkdir(parents=True, exist_ok=True)
    try:
        return _rel(write_replay(r, out / _safe(name) / "replay.html"), out)
    except ValueError:
        return None


def _safe(name: str) -> str:
    """A folder name made of name's letters, digits, '-' and '_'."""
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name) or "case"


def _write_posture(out: Path) -> _Posture:
    """Fig. 6.5: |det J_p| over (q2, q3) with q1 = 0, thesis q* (6.4) and the optimum marked."""
    arm = zebra_zero()
    q_star = np.radians(Q_STAR_DEG)
    # the wrist joints keep q*'s values (q5 = 0 would be the wrist singularity), as uvms posture
    q_opt, w_opt = optimize_posture(arm, free_joints=(1, 2), fixed={0: 0.0}, q0=q_star)
    qi, qj, W = manipulability_map(arm, 1, 2, fixed={0: 0.0}, n=121)
    marks = {"thesis q* (6.4)": q_star[1:3], "optimum": np.asarray(q_opt)[1:3]}
    path = save_png(plot_manipulability_map(qi, qj, W, marks), out / "figures" / "fig_6_5.png")
    title = "Fig. 6.5 — Manipulability |det J_p| over q2, q3 with q1 = 0 (thesis q* and optimum)"
    return _Posture(
        _Fig(title, _rel(path, out)),
        tuple(float(v) for v in np.degrees(q_opt)),
        float(manipulability(arm.jacobian(q_star, point="wrist")[:3, :3])),
        float(w_opt),
    )


# --- facts of the scenarios and runs ----------------------------------------------------------


def _vec(v: Sequence[float], unit: str = "") -> str:
    return "(" + ", ".join(f"{x:g}" for x in v) + ")" + (f" {unit}" if unit else "")


def _surface_text(s: Scenario) -> str:
    surf = s.surface
    if surf.kind == "plane":
        return f"plane through {_vec(surf.point, 'm')}, normal {_vec(surf.normal)}"
    if surf.kind == "cylinder":
        axis = _vec(surf.axis)
        return f"cylinder r = {surf.radius:g} m, axis {axis} through {_vec(surf.point, 'm')}"
    return "none"


def _task_text(s: Scenario) -> str:
    task, tm = s.task, s.task.timing
    what = {
        "hold": "hold x_e0",
        "line": f"line by {_vec(task.displacement_m, 'm')}",
        "circle": f"{task.turns:g} turn(s) {task.direction}",
    }[task.kind]
    timing = f"{tm.profile} {tm.t_start_s:g}-{tm.t_end_s:g} s"
    if tm.profile == "trapezoid":
        timing += f", ramps {tm.ramp_s:g} s"
    force = f"{task.force_n:g} N (ramp {task.force_ramp_s:g} s)" if task.force_n > 0 else "none"
    if task.kind == "hold":
        return f"{what}; force {force}"
    return f"{what}; timing {timing}; force {force}"


def _push_text(s: Scenario) -> str:
    if not s.pushes:
        return "none"
    return "; ".join(
        f"{p.t_start_s:g}-{p.t_start_s + p.duration_s:g} s, {_vec(p.force_n, 'N')} in w, "
        f"rise {p.rise_s:g} s"
        for p in s.pushes
    )


def _sensor_text(s: Scenario) -> str:
    n = s.sensor
    return (
        f"noise std force {_vec(n.noise_std[:3], 'N')}, moment {_vec(n.noise_std[3:], 'N m')}; "
        f"bias {_vec(n.bias[:3], 'N')}; filter {n.time_constant_s:g} s; {n.sample_rate_hz:g} Hz"
    )


def _vehicle_text(s: Scenario) -> str:
    v, r = s.vehicle, s.rov
    if r.actuation == "nomad":
        plant = f"Nomad tau {s.nomad.tau_s:g} s"
    else:
        model = "reduced model" if r.model == "reduced" else f"{r.model} ({r.parameters})"
        plant = f"{model}, {r.actuation}; current {_vec(r.current_w, 'm/s')}"
    return (
        f"{plant}; posture {v.posture}; alignment "
        f"{'on' if v.alignment else 'off'}; hysteresis {'on' if v.hysteresis else 'off'}"
    )


def _run_cases(c: _Content) -> list[str]:
    return [name for name in c.cases if name in c.results]


def _scenario_rows(c: _Content) -> list[list[str]]:
    rows = []
    for name in _run_cases(c):
        r = c.results[name]
        s = r.scenario
        source = str(r.meta.get("scenario_file", f"built-in {s.name}"))
        rows.append(
            [name, source, _surface_text(s), _task_text(s), _push_text(s), _sensor_text(s)]
            + [_vehicle_text(s)]
        )
    return rows


def _count(meta: Mapping[str, object], key: str) -> str:
    v = meta.get(key)
    return "-" if v is None else str(v)


def _run_rows(c: _Content) -> list[list[str]]:
    rows = []
    for name in _run_cases(c):
        r = c.results[name]
        wall = r.meta.get("wall_time_s")
        wall_text = "-" if wall is None else f"{float(wall):.1f} s"
        state = "complete" if r.complete else f"stopped: {r.stop_reason}"
        span = f"{r.t[-1]:.3f} s of {r.scenario.duration_s:g} s" if r.t.size else "no rows"
        rows.append(
            [name, span, str(r.t.size), wall_text, _count(r.meta, "dls_ticks")]
            + [_count(r.meta, "joint_limited_ticks"), state]
        )
    return rows


def _claim_rows(c: _Content, case: str) -> list[tuple[Claim, Measured]]:
    return [(cl, m) for cl, m in c.evaluated if cl.case == case]


def _totals(evaluated: Sequence[tuple[Claim, Measured]]) -> tuple[int, int, int]:
    statuses = [m.status for _, m in evaluated]
    return statuses.count("PASS"), statuses.count("FAIL"), statuses.count("NOT RUN")


def _cases(results: Mapping[str, Result], evaluated: Sequence[tuple[Claim, Measured]]) -> tuple:
    """Built-in cases in the thesis's order (run or claimed), then any other run."""
    claimed = {cl.case for cl, _ in evaluated}
    builtin = [n for n in THESIS_CASES if n in results or n in claimed]
    return tuple(builtin + [n for n in results if n not in THESIS_CASES])


_SCENARIO_HEAD = ("case", "scenario", "surface", "task and timing", "push", "sensor", "vehicle")
_RUN_HEAD = ("case", "duration", "rows", "wall time", "DLS ticks", "joint-limited ticks", "state")
_CLAIM_HEAD = ("id", "claim", "thesis", "this run", "tolerance", "result")
_INTRO = (
    "Each claim of the thesis's chapters 7 and 8 (Betoni Parodi 2003), checked against this "
    "run. Rows are one per 7 ms arm tick; forces use the thesis's sign (compression negative)."
)


def _posture_text(p: _Posture) -> str:
    q = ", ".join(f"{v:.2f}" for v in p.q_opt_deg)
    return (
        f"Manipulability w = |det J_p| at the thesis's q* (6.4) = {p.w_thesis:.6f} m^3; "
        f"the optimum over q2, q3 "
        f"(q1 = 0) is {p.w_opt:.6f} m^3 at q = ({q}) deg."
    )


# --- markdown ---------------------------------------------------------------------------------


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _md_table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    lines += ["| " + " | ".join(_md_cell(x) for x in row) + " |" for row in rows]
    return lines + [""]


def _claim_cells(cl: Claim, m: Measured) -> list[str]:
    return [cl.id, cl.text, cl.thesis_value, m.value_text, m.tolerance_text, m.status]


def _plant_text(c: _Content) -> str:
    """Which plant the runs ran on (``Result.meta["plant"]``), with MuJoCo's version."""
    by: dict[str, list[str]] = {}
    for name, r in c.results.items():
        plant = str(r.meta.get("plant", "internal"))
        if plant == "internal":
            plant = "internal (the project's own plant)"
        elif plant == "mujoco":
            version = r.meta.get("mujoco_version")
            plant = f"mujoco (the same controllers on MuJoCo {version or ''}".rstrip() + ")"
        by.setdefault(plant, []).append(name)
    if len(by) <= 1:
        return f"Plant: {next(iter(by), 'none run')}."
    return "Plants: " + "; ".join(f"{p}: {', '.join(n)}" for p, n in by.items()) + "."


def _markdown(c: _Content) -> str:
    n_pass, n_fail, n_not = _totals(c.evaluated)
    out = [f"# {c.title} (uvms {__version__})", "", c.intro, ""]
    out += [f"**{_plant_text(c)}**", ""]
    out += [f"**{n_pass} PASS, {n_fail} FAIL, {n_not} NOT RUN** of {len(c.evaluated)} claims.", ""]
    out += ["## Scenarios", ""] + _md_table(_SCENARIO_HEAD, _scenario_rows(c))
    out += ["## Runs", ""] + _md_table(_RUN_HEAD, _run_rows(c))
    for case in c.cases:
        out += [f"## {case}", ""]
        rows = _claim_rows(c, case)
        if rows:
            out += _md_table(_CLAIM_HEAD, [_claim_cells(cl, m) for cl, m in rows])
        if case in c.replays:
            out += [f"[3-D replay of {case}]({quote(c.replays[case])})", ""]
        out += [f"![{_md_cell(f.title)}]({quote(f.rel)})" for f in c.figures.get(case, ())] + [""]
    if c.posture is not None:
        out += ["## Preferred posture", "", _posture_text(c.posture), ""]
        out += [f"![{c.posture.fig.title}]({quote(c.posture.fig.rel)})", ""]
    return "\n".join(out)


# --- html -------------------------------------------------------------------------------------

_CSS = """
body { font-family: sans-serif; margin: 2em auto; max-width: 78em; color: #222; }
table { border-collapse: collapse; margin: 0.8em 0 1.6em; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.3em 0.6em; text-align: left; vertical-align: top; }
th { background: #eee; }
td.status { font-weight: bold; text-align: center; }
tr.pass td.status { background: #c8efc8; color: #145214; }
tr.fail td.status { background: #f6c6c6; color: #7a1010; }
tr.notrun td.status { background: #e4e4e4; color: #555; }
figure { display: inline-block; margin: 0.5em; max-width: 48%; vertical-align: top; }
figure img { max-width: 100%; border: 1px solid #ccc; }
figcaption { font-size: 0.85em; color: #444; }
.totals { font-size: 1.1em; font-weight: bold; }
"""

_ROW_CLASS = {"PASS": "pass", "FAIL": "fail", "NOT RUN": "notrun"}


def _esc(text: object) -> str:
    return html.escape(str(text), quote=True)


def _html_table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    out = ["<table>", "<tr>" + "".join(f"<th>{_esc(h)}</th>" for h in head) + "</tr>"]
    out += ["<tr>" + "".join(f"<td>{_esc(x)}</td>" for x in row) + "</tr>" for row in rows]
    return out + ["</table>"]


def _html_claims(rows: Sequence[tuple[Claim, Measured]]) -> list[str]:
    out = ["<table>", "<tr>" + "".join(f"<th>{_esc(h)}</th>" for h in _CLAIM_HEAD) + "</tr>"]
    for cl, m in rows:
        cells = _claim_cells(cl, m)
        tds = "".join(f"<td>{_esc(x)}</td>" for x in cells[:-1])
        cls = _ROW_CLASS[m.status]
        out.append(
            f'<tr id="claim-{_esc(cl.id)}" class="{cls}">{tds}'
            f'<td class="status">{_esc(m.status)}</td></tr>'
        )
    return out + ["</table>"]


def _html_figure(f: _Fig) -> str:
    return (
        f'<figure><img src="{_esc(quote(f.rel))}" alt="{_esc(f.title)}">'
        f"<figcaption>{_esc(f.title)}</figcaption></figure>"
    )


def _html(c: _Content) -> str:
    n_pass, n_fail, n_not = _totals(c.evaluated)
    title = f"{c.title} (uvms {__version__})"
    out = ["<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">']
    out += [f"<title>{_esc(title)}</title>", f"<style>{_CSS}</style>", "</head>", "<body>"]
    out += [f"<h1>{_esc(title)}</h1>", f"<p>{_esc(c.intro)}</p>"]
    out += [f'<p class="plant"><b>{_esc(_plant_text(c))}</b></p>']
    out += [
        f'<p class="totals">{n_pass} PASS, {n_fail} FAIL, {n_not} NOT RUN '
        f"of {len(c.evaluated)} claims.</p>"
    ]
    out += ["<h2>Scenarios</h2>"] + _html_table(_SCENARIO_HEAD, _scenario_rows(c))
    out += ["<h2>Runs</h2>"] + _html_table(_RUN_HEAD, _run_rows(c))
    for case in c.cases:
        out.append(f'<h2 id="case-{_esc(case)}">{_esc(case)}</h2>')
        rows = _claim_rows(c, case)
        if rows:
            out += _html_claims(rows)
        if case in c.replays:
            out.append(
                f'<p class="replay"><a href="{_esc(quote(c.replays[case]))}">'
                f"3-D replay of {_esc(case)}</a> (opens offline in the browser)</p>"
            )
        out += [_html_figure(f) for f in c.figures.get(case, ())]
    if c.posture is not None:
        out += ["<h2>Preferred posture</h2>", f"<p>{_esc(_posture_text(c.posture))}</p>"]
        out += [_html_figure(c.posture.fig)]
    out += ["</body>", "</html>", ""]
    return "\n".join(out)


# --- entry point ------------------------------------------------------------------------------


THESIS_TITLE = "Reproduction of the thesis's experiments"


def write_reproduction(
    results: Mapping[str, Result],
    out_dir: str | os.PathLike[str],
    claims: Sequence[Claim] | None = None,
    title: str = THESIS_TITLE,
    intro: str = _INTRO,
) -> ReproductionSummary:
    """Write the reproduction report of ``results`` (case name -> Result) into ``out_dir``.

    Writes ``figures/fig_7_1.png`` ... for each built-in case run (other cases: the generic
    figure set under ``figures/<name>/``), ``<name>/replay.html`` (linked from each case's
    section), ``report.md`` and ``report.html``. claims: default the thesis's
    (:func:`uvms.report.claims.thesis_claims`, with fig. 6.5, ``figures/fig_6_5.png``);
    another suite's (e.g. :func:`uvms.report.platform_claims.platform_claims`) with its
    ``title`` and ``intro``. Claims of cases not in ``results`` are listed as NOT RUN.
    """
    out = Path(out_dir)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    evaluated = tuple(evaluate_claims(results, claims))
    figures = {name: _write_figures(name, r, out) for name, r in results.items()}
    replays = {name: rel for name, r in results.items() if (rel := _write_replay(name, r, out))}
    posture = _write_posture(out) if claims is None else None
    content = _Content(
        results, _cases(results, evaluated), evaluated, figures, posture, replays, title, intro
    )
    md_path = _write_text(out / "report.md", _markdown(content))
    html_path = _write_text(out / "report.html", _html(content))
    n_pass, n_fail, n_not = _totals(evaluated)
    paths = [out / f.rel for figs in figures.values() for f in figs]
    paths += [out / posture.fig.rel] if posture is not None else []
    return ReproductionSummary(n_pass, n_fail, n_not, md_path, html_path, tuple(paths))
