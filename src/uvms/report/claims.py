"""The claims of the thesis's chapters 7 and 8, as data that a run can be checked against.

Each :class:`Claim` names its case (a built-in scenario), what the thesis says, the rule a run
must meet (``tolerance``, with its numbers) and an evaluator that measures the run. The rule's
numbers are written once, in the factory that builds the claim, and appear in the report.
:func:`evaluate_claims` measures every claim whose cases were run; the others are "not run".

Signals are those of :data:`uvms.sim.result.SIGNALS` (SI units, radians, the thesis's force
sign: compression negative, so a 10 N push on the surface reads force_z = -10 N).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from uvms.contact import Cylinder, Plane
from uvms.scenarios.schema import Q_STAR_DEG
from uvms.sim.result import Result

__all__ = ["Measured", "Claim", "thesis_claims", "evaluate_claims", "NOT_RUN"]

NOT_RUN = "not run"


@dataclass(frozen=True)
class Measured:
    """What a run shows for one claim.

    value_text: the measurement for the report, with units. value: its main number (units in
    value_text; nan when not run). tolerance_text: the pass rule. passed: True / False, or None
    when the claim's cases were not run.
    """

    value_text: str
    value: float
    tolerance_text: str
    passed: bool | None

    @property
    def status(self) -> str:
        """ "PASS", "FAIL" or "NOT RUN"."""
        if self.passed is None:
            return "NOT RUN"
        return "PASS" if self.passed else "FAIL"


@dataclass(frozen=True)
class Claim:
    """One claim of the thesis about one case.

    id: "C1", ... case: built-in scenario name it is about. text: the claim in words.
    thesis_value: what the thesis states or shows. tolerance: the pass rule with its numbers.
    evaluate: results by case name -> :class:`Measured`. needs: every case the evaluator reads
    (default: ``case`` alone).
    """

    id: str
    case: str
    text: str
    thesis_value: str
    tolerance: str
    evaluate: Callable[[Mapping[str, Result]], Measured]
    needs: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not self.needs:
            object.__setattr__(self, "needs", (self.case,))


# --- measurements on one run -----------------------------------------------------------------


def _mean(x: np.ndarray) -> float:
    """Mean of x, nan (without a warning) when x is empty."""
    return float(np.mean(x)) if x.size else math.nan


def _max(x: np.ndarray) -> float:
    return float(np.max(x)) if x.size else math.nan


def _last(r: Result, seconds: float) -> np.ndarray:
    """Rows of the last ``seconds`` of the run, (n,) bool."""
    return r.t >= r.t[-1] - seconds


def _motion(r: Result) -> np.ndarray:
    """Rows while the path parameter moves (task timing t_start_s..t_end_s), (n,) bool."""
    timing = r.scenario.task.timing
    return (r.t >= timing.t_start_s) & (r.t <= timing.t_end_s)


def _first_time(r: Result, mask: np.ndarray) -> float:
    """Time (s) of the first row where mask holds, inf if none."""
    idx = np.flatnonzero(mask)
    return float(r.t[idx[0]]) if idx.size else math.inf


def _tool_xyz(r: Result, rigid: bool = False) -> np.ndarray:
    """Tool point (n, 3) in w (m): deformed tip, or forward kinematics (rigid) when asked."""
    p = "ee_rigid" if rigid and "ee_rigid_x" in r.names else "ee"
    return r.columns(f"{p}_x", f"{p}_y", f"{p}_z")


def _tool_error(r: Result, rigid: bool = False) -> np.ndarray:
    """Norm of x_e^d - x_e (n,) in w (m)."""
    return np.linalg.norm(
        r.columns("ee_ref_x", "ee_ref_y", "ee_ref_z") - _tool_xyz(r, rigid), axis=1
    )


def _wrap_deg(a: np.ndarray | float) -> np.ndarray | float:
    """Angle(s) in degrees wrapped to [-180, 180)."""
    return (np.asarray(a) + 180.0) % 360.0 - 180.0


def _q_deg(r: Result, i: int) -> np.ndarray:
    """Joints (6,) in degrees at row i."""
    return np.degrees([r[f"q{k}"][i] for k in range(1, 7)])


def _push_row(r: Result) -> int | None:
    """Last row where the horizontal push is at >= 90 % of its peak (the push fully on)."""
    push = np.hypot(r["push_x"], r["push_y"])
    peak = _max(push)
    if not peak > 0.0:
        return None
    return int(np.flatnonzero(push >= 0.9 * peak)[-1])


def _measured(tol: str, text: str, value: float, passed: bool) -> Measured:
    return Measured(text, float(value), tol, bool(passed))


# --- claim factories: each writes its numbers once ---------------------------------------------


def _force_settles(
    cid: str, case: str, fig: str, window_s: float = 5.0, tol_n: float = 0.5
) -> Claim:
    target = 10.0
    tol = f"mean of -force_z over the last {window_s:g} s within {tol_n:g} N of {target:g} N"

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        f = _mean(-r["force_z"][_last(r, window_s)])
        return _measured(tol, f"{f:.3f} N", f, abs(f - target) <= tol_n)

    text = "The contact force settles at the desired 10 N."
    return Claim(cid, case, text, f"10 N ({fig})", tol, evaluate)


def _x_error_settles(cid: str, case: str, target_mm: float, thesis: str) -> Claim:
    window_s, tol_mm = 5.0, 1.0
    tol = (
        f"mean of ee_ref_x - ee_x over the last {window_s:g} s within {tol_mm:g} mm "
        f"of {target_mm:g} mm"
    )

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        e = 1e3 * _mean((r["ee_ref_x"] - r["ee_x"])[_last(r, window_s)])
        return _measured(tol, f"{e:.3f} mm", e, abs(e - target_mm) <= tol_mm)

    text = "The x error settles at exactly w_x_e0 - x_plane: the plane stops the tool."
    return Claim(cid, case, text, thesis, tol, evaluate)


def _on_plane(cid: str, case: str) -> Claim:
    tol_mm = 1.0
    tol = f"max distance of ee from the plane < {tol_mm:g} mm, and penetration > 0 in every row"

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        s = r.scenario.surface
        if s.kind != "plane":
            return _measured(tol, f"surface is a {s.kind}, not a plane", math.nan, False)
        d = 1e3 * _max(np.abs(Plane(s.point, s.normal).signed_distance(_tool_xyz(r))))
        share = 100.0 * float(np.mean(r["penetration"] > 0.0))
        text = f"max {d:.3f} mm from the plane; in contact in {share:.1f} % of rows"
        return _measured(tol, text, d, d < tol_mm and share == 100.0)

    text = "The tool stays on the plane, in contact for the whole run."
    return Claim(cid, case, text, "on the plane throughout (figs 7.3, 7.6)", tol, evaluate)


def _vehicle_behind(cid: str, case: str) -> Claim:
    window_s, min_mm = 5.0, 20.0
    tol = (
        f"mean over the last {window_s:g} s of (veh_ref - veh) along the vehicle's front "
        f"(cos yaw_ref, sin yaw_ref) > {min_mm:g} mm"
    )

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        yaw = r["veh_ref_yaw"]
        lag = (r["veh_ref_x"] - r["veh_x"]) * np.cos(yaw) + (r["veh_ref_y"] - r["veh_y"]) * np.sin(
            yaw
        )
        d = 1e3 * _mean(lag[_last(r, window_s)])
        return _measured(tol, f"{d:.1f} mm behind its reference", d, d > min_mm)

    text = (
        "The reaction force pushes the vehicle away from its reference (backwards, "
        "towards -x at heading 0), while the tool stays on the plane."
    )
    return Claim(
        cid, case, text, "vehicle drifts from its reference (figs 7.5, 7.6)", tol, evaluate
    )


def _follows_line(
    cid: str, case: str, dy_m: float, tol_m: float, thesis: str, rigid: bool = False
) -> Claim:
    point = "forward-kinematics tool point" if rigid else "ee"
    tol = (
        f"{point}: final y - initial y within {1e3 * tol_m:g} mm of {1e3 * dy_m:g} mm, and max "
        f"|ee_ref - tool| {'(norm)' if rigid else '(y)'} < {1e3 * tol_m:g} mm"
    )

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        x = _tool_xyz(r, rigid)
        dy = x[-1, 1] - x[0, 1]
        err = _tool_error(r, rigid) if rigid else np.abs(r["ee_ref_y"] - x[:, 1])
        e = _max(err)
        text = f"moved {1e3 * dy:.2f} mm along y; max error {1e3 * e:.2f} mm"
        return _measured(tol, text, 1e3 * dy, abs(dy - dy_m) <= tol_m and e < tol_m)

    if rigid:
        text = "The tool follows 100 mm along -y with errors of about 1 mm (forward kinematics)."
    else:
        text = "The tool follows the 500 mm line along -y."
    return Claim(cid, case, text, thesis, tol, evaluate)


def _contact_time(cid: str, case: str) -> Claim:
    lo, hi = 0.3, 2.5
    tol = f"first row with penetration > 0 at {lo:g} s <= t <= {hi:g} s"

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        t = _first_time(r, r["penetration"] > 0.0)
        text = "no contact" if math.isinf(t) else f"first contact at t = {t:.3f} s"
        return _measured(tol, text, t, lo <= t <= hi)

    text = "The tool starts 20 mm from the plane and touches it about 1 s later."
    return Claim(cid, case, text, "about 1 s (figs 7.8, 7.9)", tol, evaluate)


def _q_star_deg(r: Result) -> np.ndarray:
    """q* of the run (deg), from its meta, else the thesis's (6.4)."""
    return np.asarray(r.meta.get("q_star_deg", Q_STAR_DEG), dtype=float)


def _more_stretched(cid: str, case: str, other: str) -> Claim:
    window_s, joints = 1.0, (2, 3, 5)
    tol = (
        f"mean over the last {window_s:g} s of |q - q*| for q2, q3 and q5 minus {other}'s: "
        "all three > 0"
    )

    def evaluate(results: Mapping[str, Result]) -> Measured:
        a, b = results[case], results[other]
        q_star = _q_star_deg(a)

        def deflection(r: Result, k: int) -> float:
            q = math.degrees(_mean(r[f"q{k}"][_last(r, window_s)]))
            return abs(q - q_star[k - 1])

        diff = [deflection(a, k) - deflection(b, k) for k in joints]
        text = ", ".join(f"d|q{k} - q*| = {d:+.3f} deg" for k, d in zip(joints, diff, strict=True))
        return _measured(tol, text, min(diff), all(d > 0.0 for d in diff))

    text = (
        f"The arm ends more stretched than in {other}: q2, q3 and q5 further from q* (the "
        "thesis: 'maiores, indicando a maior deflexão'; as signed angles q2 is smaller here)."
    )
    return Claim(
        cid, case, text, "larger deflection of q2, q3, q5 (fig. 7.14 vs 7.7)", tol, evaluate,
        (case, other),
    )  # fmt: skip


def _circle_tracking(cid: str, case: str) -> Claim:
    after_s, tol_mm = 2.0, 5.0
    tol = (
        f"max tangential error (ee_ref - ee less its component on the surface normal at the "
        f"tip) after t = {after_s:g} s < {tol_mm:g} mm"
    )

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        s = r.scenario.surface
        if s.kind != "cylinder":
            return _measured(tol, f"surface is a {s.kind}, not a cylinder", math.nan, False)
        x = _tool_xyz(r)
        e = r.columns("ee_ref_x", "ee_ref_y", "ee_ref_z") - x
        n = Cylinder(np.array(s.point), np.array(s.axis), s.radius).normal(x)
        tangential = e - np.sum(e * n, axis=1, keepdims=True) * n
        m = 1e3 * _max(np.linalg.norm(tangential, axis=1)[r.t > after_s])
        return _measured(tol, f"max {m:.3f} mm", m, m < tol_mm)

    text = "The tool follows the circle around the cylinder with good precision."
    return Claim(cid, case, text, "good tracking (fig. 7.15)", tol, evaluate)


def _force_quickly(cid: str, case: str) -> Claim:
    after_s, tol_n, reach_n, reach_s = 3.0, 0.5, 9.0, 2.0
    tol = (
        f"mean of -force_z after t = {after_s:g} s within {tol_n:g} N of 10 N, and -force_z "
        f"first >= {reach_n:g} N less than {reach_s:g} s after the first contact"
    )

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        f = _mean(-r["force_z"][r.t > after_s])
        t0 = _first_time(r, r["penetration"] > 0.0)
        dt = _first_time(r, (-r["force_z"] >= reach_n) & (r.t >= t0)) - t0
        text = f"mean {f:.3f} N; {reach_n:g} N reached {dt:.3f} s after contact"
        return _measured(tol, text, f, abs(f - 10.0) <= tol_n and dt < reach_s)

    text = "The force control acts quickly and the force settles at 10 N."
    return Claim(cid, case, text, "10 N, fast (fig. 7.16)", tol, evaluate)


def _force_on_px(cid: str, case: str) -> Claim:
    smooth_s, min_n = 0.25, 0.05
    tol = (
        f"max |force_x| during the motion > {min_n:g} N, force_x first averaged over "
        f"{smooth_s:g} s windows (so sensor noise alone does not pass)"
    )

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        dt = float(np.median(np.diff(r.t))) if r.t.size > 1 else 1.0
        k = max(1, round(smooth_s / dt))
        fx = r["force_x"][_motion(r)]
        avg = np.convolve(fx, np.ones(k) / k, mode="valid") if fx.size >= k else fx[:0]
        m = _max(np.abs(avg))
        return _measured(tol, f"max |force_x| = {m:.3f} N", m, m > min_n)

    text = "A force component appears on p_x while the tool turns around the cylinder."
    return Claim(cid, case, text, "nonzero f_x (fig. 7.16)", tol, evaluate)


def _vehicle_recovers(cid: str, case: str) -> Claim:
    ratio_max = 1.0 / 3.0
    tol = (
        "max of |veh_ref - veh| (x, y) falls during the motion, and the final error is "
        f"< {ratio_max:.3g} of that maximum"
    )

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        e = np.hypot(r["veh_ref_x"] - r["veh_x"], r["veh_ref_y"] - r["veh_y"])
        i = int(np.argmax(e))
        ratio = float(e[-1] / e[i]) if e[i] > 0.0 else math.inf
        text = (
            f"max {1e3 * e[i]:.1f} mm at t = {r.t[i]:.2f} s; at the end {1e3 * e[-1]:.1f} mm "
            f"({ratio:.2f} of the max)"
        )
        return _measured(tol, text, ratio, bool(_motion(r)[i]) and ratio < ratio_max)

    text = (
        "The reaction pushes the vehicle off its path (about t = 7 s) and the integral action "
        "brings it back."
    )
    return Claim(
        cid, case, text, "pushed off near t = 7 s, returns (figs 7.19, 7.20)", tol, evaluate
    )


def _back_at_q_star(cid: str, case: str) -> Claim:
    tol_deg = 5.0
    tol = (
        f"max |q - q*| over q1..q3 in the last row < {tol_deg:g} deg (q* from the run's "
        "meta q_star_deg, else (6.4); differences wrapped to +-180 deg)"
    )

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        q_star = _q_star_deg(r)
        d = np.abs(_wrap_deg(_q_deg(r, len(r.t) - 1) - q_star))[:3]
        text = ", ".join(f"|dq{k}| = {v:.2f} deg" for k, v in enumerate(d, start=1))
        return _measured(tol, text, float(d.max()), float(d.max()) < tol_deg)

    text = "At the end the arm is back near its preferred posture q*."
    return Claim(cid, case, text, "back near q* (fig. 7.21)", tol, evaluate)


def _regulation_error(cid: str, case: str) -> Claim:
    tol_mm = 2.0
    tol = (
        f"max |ee_ref - ee| (norm, tool point from forward kinematics) while any push acts "
        f"< {tol_mm:g} mm"
    )

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        pushing = np.linalg.norm(r.columns("push_x", "push_y", "push_z"), axis=1) > 0.0
        if not pushing.any():
            return _measured(tol, "no push in this run", math.nan, False)
        e = 1e3 * _max(_tool_error(r, rigid=True)[pushing])
        return _measured(tol, f"max {e:.3f} mm", e, e < tol_mm)

    text = "The tool holds its position with errors of about 1 mm while it is pushed."
    return Claim(cid, case, text, "about 1 mm (fig. 8.2)", tol, evaluate)


def _vehicle_moves_a_lot(cid: str, case: str) -> Claim:
    factor = 20.0
    tol = f"max displacement of the vehicle from its start > {factor:g} x the max tool error"

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        moved = _max(np.hypot(r["veh_x"] - r["veh_x"][0], r["veh_y"] - r["veh_y"][0]))
        err = _max(_tool_error(r, rigid=True))
        ratio = moved / err if err > 0.0 else math.inf
        text = f"vehicle moved {1e3 * moved:.1f} mm, tool error {1e3 * err:.2f} mm ({ratio:.0f}x)"
        return _measured(tol, text, ratio, ratio > factor)

    text = "The tool hardly moves while the vehicle reacts considerably to the push."
    return Claim(cid, case, text, "vehicle moves a lot (figs 8.4, 8.5)", tol, evaluate)


def _faces_force(cid: str, case: str, figs: str) -> Claim:
    tol_deg = 10.0
    tol = (
        "at the last row with the push at >= 90 % of its peak: heading within "
        f"{tol_deg:g} deg of the direction opposite the push in the x-y plane, "
        "atan2(-push_y, -push_x) (the front +y_v is column 2 of R_wv: (cos yaw, sin yaw))"
    )

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        i = _push_row(r)
        if i is None:
            return _measured(tol, "no horizontal push in this run", math.nan, False)
        target = math.degrees(math.atan2(-r["push_y"][i], -r["push_x"][i]))
        yaw = math.degrees(r["veh_yaw"][i])
        off = float(_wrap_deg(yaw - target))
        text = (
            f"heading {yaw:.1f} deg (turned {yaw - math.degrees(r['veh_yaw'][0]):+.1f} deg) at "
            f"t = {r.t[i]:.2f} s; facing the push needs {target:.1f} deg"
        )
        return _measured(tol, text, off, abs(off) <= tol_deg)

    text = "The vehicle turns to face the force (force alignment, 4.51-4.57)."
    return Claim(cid, case, text, f"aligns with the force ({figs})", tol, evaluate)


def _q1_compensates(cid: str, case: str) -> Claim:
    tol_deg = 3.0
    tol = f"at the row of the heading claim: |(q1 - q1(0)) + (yaw - yaw(0))| < {tol_deg:g} deg"

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        i = _push_row(r)
        if i is None:
            return _measured(tol, "no horizontal push in this run", math.nan, False)
        dq1 = math.degrees(r["q1"][i] - r["q1"][0])
        dyaw = math.degrees(r["veh_yaw"][i] - r["veh_yaw"][0])
        s = float(_wrap_deg(dq1 + dyaw))
        text = f"q1 turned {dq1:+.2f} deg, heading {dyaw:+.2f} deg: sum {s:+.2f} deg"
        return _measured(tol, text, s, abs(s) < tol_deg)

    text = "Joint q1 compensates the vehicle's turn, so the tool keeps its place."
    return Claim(cid, case, text, "q1 mirrors the heading (figs 8.4, 8.6)", tol, evaluate)


def thesis_claims() -> tuple[Claim, ...]:
    """Every claim of chapters 7 and 8 (thesis.md section 5), C1..C20, in the thesis's order."""
    lc, la, ci, re, tr = "line-contact", "line-approach", "circle", "regulation", "tracking"
    return (
        _force_settles("C1", lc, "fig. 7.2"),
        _x_error_settles("C2", lc, 10.0, "10 mm = 0.6855 - 0.6755 (fig. 7.3)"),
        _on_plane("C3", lc),
        _vehicle_behind("C4", lc),
        _follows_line("C5", lc, -0.5, 0.005, "500 mm along -y (fig. 7.1)"),
        _contact_time("C6", la),
        _force_settles("C7", la, "fig. 7.9"),
        _x_error_settles("C8", la, -20.0, "-20 mm = 0.6855 - 0.7055 (fig. 7.10)"),
        _more_stretched("C9", la, lc),
        _circle_tracking("C10", ci),
        _force_quickly("C11", ci),
        _force_on_px("C12", ci),
        _vehicle_recovers("C13", ci),
        _back_at_q_star("C14", ci),
        _regulation_error("C15", re),
        _vehicle_moves_a_lot("C16", re),
        _faces_force("C17", re, "fig. 8.5"),
        _q1_compensates("C18", re),
        _follows_line("C19", tr, -0.1, 0.002, "about 1 mm errors (figs 8.7, 8.8)", rigid=True),
        _faces_force("C20", tr, "fig. 8.11"),
    )


def evaluate_claims(
    results: Mapping[str, Result], claims: Sequence[Claim] | None = None
) -> list[tuple[Claim, Measured]]:
    """Measure each claim (default :func:`thesis_claims`) on ``results`` (case name -> Result).

    A claim needing a case that is not in ``results`` gets ``Measured("not run", nan, tolerance,
    None)``: neither a pass nor a failure. A run without rows fails every claim on it.
    """
    out = []
    for claim in thesis_claims() if claims is None else claims:
        if not all(case in results for case in claim.needs):
            out.append((claim, Measured(NOT_RUN, math.nan, claim.tolerance, None)))
        elif any(results[case].t.size == 0 for case in claim.needs):
            out.append((claim, Measured("the run has no rows", math.nan, claim.tolerance, False)))
        else:
            out.append((claim, claim.evaluate(results)))
    return out
