"""The figures of the thesis's chapters 7 and 8, drawn from one run's log.

:func:`thesis_figures` gives, for each built-in scenario, the figures with the thesis's numbers
(7.1-7.21, 8.1-8.12) and the contents of their captions; :func:`write_run_figures` writes them
(or a generic set, for any other scenario) as PNG files. Figures use matplotlib's object API
(``Figure``); saving renders with Agg, nothing is shown and no global plotting state is used.

Units at the edge of the plots: positions in m, position errors in mm, forces in N, angles in
degrees. Signals are those of :data:`uvms.sim.result.SIGNALS`.
"""

from __future__ import annotations

import dataclasses
import functools
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Rectangle

from uvms.atomic import atomic_path
from uvms.frames import R_wv, mounting_of, pose_in_world
from uvms.report.posture import NOMAD_RADIUS_M
from uvms.scenarios.schema import SurfaceSpec
from uvms.sim.result import Result

__all__ = [
    "THESIS_CASES",
    "GENERIC_FIGURES",
    "DPI",
    "figure_numbers",
    "figure_titles",
    "generic_titles",
    "thesis_figures",
    "generic_figures",
    "write_run_figures",
    "write_thesis_figures",
    "write_generic_figures",
    "save_png",
    "figure_file_name",
]

DPI = 110

_CH7 = ("tool_position", "force", "position_errors", "wrist_errors", "vehicle", "plane", "joints")
_CH8 = ("tool_position", "position_error", "vehicle_force", "vehicle", "plane", "joints")


@dataclass(frozen=True)
class _Case:
    """How one scenario's figures are numbered and drawn.

    chapter, first: number of the first figure (7, 1 gives 7.1). caption: the thesis's case
    name in the titles. kinds: contents, in the thesis's order. rigid: tool point from forward
    kinematics (chapter 8's footnote) instead of the deformed tip. snapshots: times (s) of the
    robot drawings, None for the end of the run. views: "xy" top view, "xz" side view.
    """

    chapter: int
    first: int
    caption: str
    kinds: tuple[str, ...]
    rigid: bool = False
    snapshots: tuple[float | None, ...] = (0.0, None)
    views: tuple[str, ...] = ("xy",)


THESIS_CASES: Mapping[str, _Case] = MappingProxyType(
    {
        "line-contact": _Case(7, 1, "straight line with contact at t = 0", _CH7),
        "line-approach": _Case(7, 8, "straight line without contact at t = 0", _CH7),
        "circle": _Case(7, 15, "circular path", _CH7, snapshots=(0.0, 7.0, None)),
        "regulation": _Case(8, 1, "regulation", _CH8, rigid=True),
        "tracking": _Case(8, 7, "tracking", _CH8, rigid=True, views=("xy", "xz")),
    }
)

# generic figure set for scenarios other than the thesis's: file stem -> contents
GENERIC_FIGURES: Mapping[str, str] = MappingProxyType(
    {
        "tool_position": "tool_position",
        "force": "force",
        "errors": "position_errors",
        "vehicle": "vehicle",
        "vehicle_force": "vehicle_force",
        "plane_xy": "plane",
        "joints": "joints",
    }
)

_CONTENT = MappingProxyType(
    {
        "tool_position": "Tool position",
        "force": "Force on the tool, wrist frame",
        "position_errors": "Tool position error",
        "wrist_errors": "Tool position and force errors, wrist frame",
        "position_error": "Tool position error",
        "vehicle": "Vehicle position",
        "vehicle_force": "Force transferred to the vehicle",
        "plane": "The vehicle and the tool in the x-y plane",
        "joints": "Arm joints",
    }
)

_AXES = ("x", "y", "z")

Line = tuple[str, np.ndarray, str]  # label, values (n,), matplotlib format
Panel = tuple[str, Sequence[Line]]  # y-axis label with unit, lines


# --- signals against time -----------------------------------------------------------------


def _time_figure(t: np.ndarray, panels: Sequence[Panel], title: str, ncols: int = 1) -> Figure:
    """One figure of stacked panels sharing the time axis t (n,) s."""
    nrows = -(-len(panels) // ncols)
    fig = Figure(figsize=(7.5 if ncols == 1 else 10.0, 1.8 * nrows + 0.9), layout="constrained")
    axes = fig.subplots(nrows, ncols, sharex=True, squeeze=False).ravel()
    for ax, (ylabel, lines) in zip(axes, panels, strict=False):
        for label, y, fmt in lines:
            ax.plot(t, y, fmt, lw=1.2, label=label)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        if len(lines) > 1:
            ax.legend(loc="upper right", fontsize=7)
    for ax in axes[len(panels) :]:
        fig.delaxes(ax)
    for ax in axes[len(panels) - ncols : len(panels)]:
        ax.set_xlabel("t [s]")
    fig.suptitle(title)
    return fig


def _tool_point(r: Result, rigid: bool) -> tuple[str, str]:
    """Signal prefix of the tool point drawn and its legend label."""
    if rigid and "ee_rigid_x" in r.names:
        return "ee_rigid", "tool (forward kinematics)"
    return "ee", "tool"


def _tool_position(r: Result, case: _Case) -> list[Panel]:
    p, label = _tool_point(r, case.rigid)
    return [
        (f"{c}_w [m]", [(label, r[f"{p}_{c}"], "-"), ("reference", r[f"ee_ref_{c}"], "--")])
        for c in _AXES
    ]


def _force(r: Result, case: _Case) -> list[Panel]:
    panels: list[Panel] = []
    for c in _AXES:
        lines: list[Line] = [("measured", r[f"force_{c}"], "-")]
        if c == "z":
            lines.append(("reference", r["force_ref_z"], "--"))
        panels.append((f"f_{c} in p [N]", lines))
    return panels


def _position_errors(r: Result, case: _Case) -> list[Panel]:
    frame = r.scenario.arm.frame
    return [
        (
            f"e_{c} [mm]",
            [
                ("in w: ref - tool", 1e3 * (r[f"ee_ref_{c}"] - r[f"ee_{c}"]), "-"),
                (f"in the {frame} frame (rigid tip)", 1e3 * r[f"ep_{c}"], "--"),
            ],
        )
        for c in _AXES
    ]


def _wrist_errors(r: Result, case: _Case) -> list[Panel]:
    return [
        ("e_x in p [mm]", [("position error", 1e3 * r["ep_x"], "-")]),
        ("e_y in p [mm]", [("position error", 1e3 * r["ep_y"], "-")]),
        ("e_f,z in p [N]", [("force error f_ref - f", r["ef_z"], "-")]),
    ]


def _position_error(r: Result, case: _Case) -> list[Panel]:
    p, label = _tool_point(r, case.rigid)
    return [
        (f"e_{c} in w [mm]", [(f"ref - {label}", 1e3 * (r[f"ee_ref_{c}"] - r[f"{p}_{c}"]), "-")])
        for c in _AXES
    ]


def _vehicle(r: Result, case: _Case) -> list[Panel]:
    panels: list[Panel] = [
        (f"{c}_v [m]", [("vehicle", r[f"veh_{c}"], "-"), ("reference", r[f"veh_ref_{c}"], "--")])
        for c in ("x", "y")
    ]
    yaw = [
        ("vehicle", np.degrees(r["veh_yaw"]), "-"),
        ("reference", np.degrees(r["veh_ref_yaw"]), "--"),
    ]
    panels.append(("heading phi [deg]", yaw))
    return panels


def _vehicle_force(r: Result, case: _Case) -> list[Panel]:
    return [(f"f_{c} in v [N]", [("force on v", r[f"veh_force_{c}"], "-")]) for c in ("x", "y")]


def _joints(r: Result, case: _Case) -> list[Panel]:
    return [(f"q{k} [deg]", [(f"q{k}", np.degrees(r[f"q{k}"]), "-")]) for k in range(1, 7)]


_PANELS: Mapping[str, Callable[[Result, _Case], list[Panel]]] = MappingProxyType(
    {
        "tool_position": _tool_position,
        "force": _force,
        "position_errors": _position_errors,
        "wrist_errors": _wrist_errors,
        "position_error": _position_error,
        "vehicle": _vehicle,
        "vehicle_force": _vehicle_force,
        "joints": _joints,
    }
)


# --- the robot seen from above and from the side ------------------------------------------

_VIEW_AXIS = MappingProxyType({"xy": 1, "xz": 2})
_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:purple")


def _robot_at(r: Result, i: int) -> tuple[np.ndarray, np.ndarray]:
    """Vehicle pose eta (3,) (m, m, rad) and the arm's points (4, 3) in w (m) at row i.

    The points are shoulder, elbow, wrist centre and tool tip, ``link_origins`` carried to the
    world by ``T_wb = T_wv(eta) T_vb`` (Eq. 2.14, D.1, D.2).
    """
    eta = np.array([r["veh_x"][i], r["veh_y"][i], r["veh_yaw"][i]])
    arm = _arm_of(r.scenario)
    q = np.array([r[f"q{k}"][i] for k in range(1, arm.n + 1)])
    T_wb = pose_in_world(np.eye(4), eta, mounting_of(r.scenario))  # the planar pose, drawn
    pts = arm.link_origins(q) @ T_wb[:3, :3].T + T_wb[:3, 3]
    return eta, pts


@functools.lru_cache(maxsize=8)
def _arm_of(s: object) -> object:
    """The scenario's arm (:func:`uvms.arms.select.arm_of_scenario`), read once."""
    from uvms.arms.select import arm_of_scenario

    return arm_of_scenario(s)


def _draw_robot(ax: Axes, r: Result, i: int, k: int, view: str) -> None:
    """The vehicle (circle of radius 0.30 m, its front +y_v marked) and the arm at row i."""
    j, colour = _VIEW_AXIS[view], _COLOURS[k % len(_COLOURS)]
    eta, pts = _robot_at(r, i)
    label = f"t = {r.t[i]:.3g} s"
    if view == "xy":
        ax.add_patch(Circle(eta[:2], NOMAD_RADIUS_M, fill=False, ec=colour, lw=1.5))
        front = eta[:2] + NOMAD_RADIUS_M * R_wv(eta[2])[:2, 1]  # +y_v is column 2 of R_wv
        ax.plot(*np.column_stack([eta[:2], front]), "-", color=colour, lw=2.5, gid=f"front-{k}")
    else:
        ax.add_patch(
            Rectangle(
                (eta[0] - NOMAD_RADIUS_M, -0.5), 2 * NOMAD_RADIUS_M, 0.5, fill=False, ec=colour
            )
        )
    lw = max(1.0, 3.0 - 0.7 * k)  # later instants thinner, so a posture that repeats shows
    ax.plot(pts[:, 0], pts[:, j], "-o", color=colour, lw=lw, ms=4, label=label, gid=f"arm-{k}")


def _draw_surface(ax: Axes, surface: SurfaceSpec, view: str) -> None:
    """The plane as a line, the cylinder as its section or its outline, in the view."""
    j = _VIEW_AXIS[view]
    style = {"color": "saddlebrown", "lw": 1.5, "alpha": 0.8}
    if surface.kind == "plane":
        p, n = np.array(surface.point), np.array(surface.normal)
        n2 = np.array([n[0], n[j]])
        if np.linalg.norm(n2) > 1e-9:
            d = np.array([-n2[1], n2[0]])
            p2 = np.array([p[0], p[j]])
            ax.axline(tuple(p2), tuple(p2 + d), label="plane", **style)
    elif surface.kind == "cylinder":
        p, a = np.array(surface.point), np.array(surface.axis)
        if abs(a[2]) > 0.999 and view == "xy":
            ax.add_patch(
                Circle((p[0], p[1]), surface.radius, fill=False, label="cylinder", **style)
            )
        elif abs(a[2]) > 0.999:
            for x in (p[0] - surface.radius, p[0] + surface.radius):
                ax.axvline(x, **style)


def _draw_paths(ax: Axes, r: Result, view: str, rigid: bool) -> None:
    """Tool path, its reference and (top view) the vehicle's path over the whole run."""
    j, c = _VIEW_AXIS[view], _AXES[_VIEW_AXIS[view]]
    p, label = _tool_point(r, rigid)
    ax.plot(r["ee_ref_x"], r[f"ee_ref_{c}"], "--", color="0.5", lw=1, label="tool reference")
    ax.plot(r[f"{p}_x"], r[f"{p}_{c}"], "-", color="k", lw=1, label=f"{label} path")
    if j == 1:
        ax.plot(r["veh_x"], r["veh_y"], ":", color="0.3", lw=1, label="vehicle path")


def _snapshot_rows(r: Result, times: Sequence[float | None]) -> list[int]:
    rows = []
    for t in times:
        if t is None:
            rows.append(len(r.t) - 1)
        elif t <= r.t[-1]:
            rows.append(r.at(t))
    return rows


def _plane_figure(r: Result, case: _Case, title: str) -> Figure:
    """Top (x-y) and, when asked, side (x-z) views of the ZENOM at the snapshot times."""
    fig = Figure(figsize=(6.5 * len(case.views), 6.0), layout="constrained")
    axes = fig.subplots(1, len(case.views), squeeze=False)[0]
    rows = _snapshot_rows(r, case.snapshots)
    for ax, view in zip(axes, case.views, strict=True):
        _draw_surface(ax, r.scenario.surface, view)
        _draw_paths(ax, r, view, case.rigid)
        for k, i in enumerate(rows):
            _draw_robot(ax, r, i, k, view)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x_w [m]")
        ax.set_ylabel(f"{_AXES[_VIEW_AXIS[view]]}_w [m]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize=7)
    fig.suptitle(title)
    return fig


# --- assembling -----------------------------------------------------------------------------


def _content(kind: str, case: _Case) -> str:
    if kind == "plane" and "xz" in case.views:
        return "ZENOM in the x-y and x-z planes"
    return _CONTENT[kind]


def _build(r: Result, kind: str, case: _Case, title: str) -> Figure:
    if kind == "plane":
        return _plane_figure(r, case, title)
    ncols = 2 if kind == "joints" else 1
    return _time_figure(r.t, _PANELS[kind](r, case), title, ncols=ncols)


def _thesis_case(name: str) -> _Case:
    if name not in THESIS_CASES:
        raise ValueError(
            f"name: {name!r} is not a built-in scenario; expected one of {', '.join(THESIS_CASES)}"
        )
    return THESIS_CASES[name]


def figure_numbers(name: str) -> list[str]:
    """The thesis's figure numbers for built-in scenario ``name``, e.g. ["7.1", ..., "7.7"]."""
    case = _thesis_case(name)
    return [f"{case.chapter}.{case.first + k}" for k in range(len(case.kinds))]


def figure_titles(name: str) -> dict[str, str]:
    """Titles of built-in scenario ``name``'s figures by number, e.g. "7.1" ->
    "Fig. 7.1 — Tool position, straight line with contact at t = 0 (this run)"."""
    case = _thesis_case(name)
    return {
        number: f"Fig. {number} — {_content(kind, case)}, {case.caption} (this run)"
        for number, kind in zip(figure_numbers(name), case.kinds, strict=True)
    }


def _iter_thesis(name: str, result: Result) -> Iterator[tuple[str, Figure]]:
    case = _thesis_case(name)
    for (number, title), kind in zip(figure_titles(name).items(), case.kinds, strict=True):
        yield number, _build(result, kind, case, title)


def _generic_case(name: str) -> _Case:
    return _Case(0, 0, name, tuple(GENERIC_FIGURES.values()))


def generic_titles(name: str) -> dict[str, str]:
    """Titles of the generic figures of scenario ``name`` by file stem."""
    case = _generic_case(name)
    return {
        stem: f"{_content(kind, case)} — {name} (this run)"
        for stem, kind in GENERIC_FIGURES.items()
    }


def _iter_generic(result: Result) -> Iterator[tuple[str, Figure]]:
    case = _generic_case(result.scenario.name)
    titles = generic_titles(result.scenario.name)
    for stem, kind in GENERIC_FIGURES.items():
        yield stem, _build(result, kind, case, titles[stem])


def thesis_figures(name: str, result: Result) -> dict[str, Figure]:
    """Figures of built-in scenario ``name`` keyed by the thesis's numbers ("7.1", ...).

    line-contact: 7.1-7.7, line-approach: 7.8-7.14, circle: 7.15-7.21 (tool position, force,
    position errors in w and the control frame, wrist-frame position and force errors, vehicle,
    top view at t = 0 (7 s) and the end, joints); regulation: 8.1-8.6, tracking: 8.7-8.12 (tool
    position, error, force on the vehicle (4.51), vehicle, top (and side) view, joints).
    Raises ``ValueError`` naming ``name`` for any other name.
    """
    return dict(_iter_thesis(name, result))


def generic_figures(result: Result) -> dict[str, Figure]:
    """The figure set of any scenario, keyed by content (file stems of :data:`GENERIC_FIGURES`)."""
    return dict(_iter_generic(result))


def figure_file_name(number: str) -> str:
    """File name of thesis figure ``number``: "7.1" -> "fig_7_1.png"."""
    return "fig_" + number.replace(".", "_") + ".png"


def save_png(fig: Figure, path: str | os.PathLike[str]) -> Path:
    """Render ``fig`` to PNG at :data:`DPI` under a temporary name, then rename it to ``path``.

    The figure is cleared afterwards, so its artists can be freed.
    """
    path = Path(path)
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=DPI, format="png")
    finally:
        fig.clear()
    return path


def write_thesis_figures(
    name: str, result: Result, out_dir: str | os.PathLike[str]
) -> dict[str, Path]:
    """Write built-in scenario ``name``'s figures into ``out_dir`` as ``fig_7_1.png`` etc.

    Returns number -> path. One figure is alive at a time. ``ValueError`` for another name.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return {n: save_png(fig, out / figure_file_name(n)) for n, fig in _iter_thesis(name, result)}


def write_generic_figures(result: Result, out_dir: str | os.PathLike[str]) -> dict[str, Path]:
    """Write the generic figure set into ``out_dir`` as ``tool_position.png`` etc.

    Returns file stem -> path (stems of :data:`GENERIC_FIGURES`).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return {stem: save_png(fig, out / f"{stem}.png") for stem, fig in _iter_generic(result)}


# past this magnitude a value is not drawn (a diverged run's 1e308 overflows the axis ticks)
MAX_PLOTTED = 1.0e30


def plottable(result: Result) -> Result:
    """``result`` with every value past ``MAX_PLOTTED`` (any unit) made NaN (a gap in a line),
    so that a diverged run's figures draw what can be drawn; ``result`` itself is unchanged."""
    with np.errstate(invalid="ignore"):
        beyond = np.abs(result.data) > MAX_PLOTTED
    if not beyond.any():
        return result
    return dataclasses.replace(result, data=np.where(beyond, np.nan, result.data))


def write_run_figures(result: Result, out_dir: str | os.PathLike[str]) -> list[Path]:
    """Write the run's figures as PNG into ``out_dir`` (created if needed); returns the paths.

    A built-in scenario (``result.scenario.name``) gets the thesis's figures, ``fig_7_1.png``
    etc.; any other scenario the generic set, ``tool_position.png``, ``force.png``, ...
    """
    name = result.scenario.name
    result = plottable(result)
    if name in THESIS_CASES:
        return list(write_thesis_figures(name, result, out_dir).values())
    return list(write_generic_figures(result, out_dir).values())
