"""The claims of the thesis's chapters 7 and 8, as data that a run can be checked against.

Each :class:`Claim` names its case (a built-in scenario), what the thesis says, the rule a run
must meet (``tolerance``, with its numbers) and an evaluator that measures the run. The rule's
numbers are written once, in the factory that builds the claim, and appear in the report.
:func:`evaluate_claims` measures every claim whose cases were run; the others are "not run".
Each measurement states its margin: how far inside each condition of its rule the run is.

Every claim can fail when the controller is wrong. Where the thesis's words hold by
construction (its plotted tool point is the deformed tip, on the surface whenever it touches),
the claim measures the rigid tool point that the joints place instead: C2 its depth against
f_d/K, C3 that depth throughout the motion, C8 the force error's decay against (5.10c) with the
tip's stiffness, C14 the posture against the one the press needs (docs/errata.md, "Statements of
chapter 7 that hold by construction").

Signals are those of :data:`uvms.sim.result.SIGNALS` (SI units, radians, the thesis's force
sign: compression negative, so a 10 N push on the surface reads force_z = -10 N).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from uvms.arms import Arm, from_urdf, zebra_zero
from uvms.contact import Cylinder, Plane
from uvms.scenarios.schema import Q_STAR_DEG
from uvms.sim.result import Result

__all__ = ["Measured", "Claim", "thesis_claims", "evaluate_claims", "NOT_RUN"]

NOT_RUN = "not run"


@dataclass(frozen=True)
class Measured:
    """What a run shows for one claim.

    value_text: the measurement for the report, with units, ending with its margin. value: its
    main number (units in value_text; nan when not run). tolerance_text: the pass rule. passed:
    True / False, or None when the claim's cases were not run. margin: how far inside its
    tolerance the run is, as a fraction of the tolerance (1 = at the ideal value, 0 = on the
    edge, negative = outside), the smallest over the rule's conditions; nan when not measured.
    margin_text: each condition's margin in its own unit ("0.499 N, 1.94 s").
    """

    value_text: str
    value: float
    tolerance_text: str
    passed: bool | None
    margin: float = math.nan
    margin_text: str = ""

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


@dataclass(frozen=True)
class _Margin:
    """One condition's margin: ``amount`` (in ``unit``) inside its bound, negative outside;
    ``scale`` (same unit, > 0) the size of the tolerance the fraction is taken of; ``label``
    names the condition when a rule has several."""

    amount: float
    unit: str
    scale: float
    label: str = ""

    def labelled(self, label: str) -> _Margin:
        return _Margin(self.amount, self.unit, self.scale, label)

    @property
    def text(self) -> str:
        head = f"{self.label} " if self.label else ""
        return f"{head}{self.amount:.3g} {self.unit}".rstrip()


def _within(value: float, target: float, tol: float, unit: str) -> _Margin:
    """Margin of the rule |value - target| <= tol."""
    return _Margin(tol - abs(value - target), unit, tol)


def _below(value: float, bound: float, unit: str) -> _Margin:
    """Margin of the rule value < bound (bound > 0)."""
    return _Margin(bound - value, unit, bound)


def _above(value: float, bound: float, unit: str, scale: float | None = None) -> _Margin:
    """Margin of the rule value > bound; scale defaults to |bound|."""
    return _Margin(value - bound, unit, abs(bound) if scale is None else scale)


def _measured(
    tol: str, text: str, value: float, passed: bool, margins: Sequence[_Margin] = ()
) -> Measured:
    """A measurement whose value_text ends with the margin of each condition of its rule."""
    amounts = [m for m in margins if math.isfinite(m.amount)]
    margin_text = ", ".join(m.text for m in amounts)
    fractions = [m.amount / m.scale for m in margins if m.scale > 0.0]
    margin = min(fractions) if fractions and all(map(math.isfinite, fractions)) else math.nan
    if margins:
        text = f"{text}; margin {margin_text}" if margin_text else f"{text}; margin: none"
    return Measured(text, float(value), tol, bool(passed), float(margin), margin_text)


# --- claim factories: each writes its numbers once ---------------------------------------------


def _force_settles(
    cid: str, case: str, fig: str, window_s: float = 5.0, tol_n: float = 0.5
) -> Claim:
    target = 10.0
    tol = f"mean of -force_z over the last {window_s:g} s within {tol_n:g} N of {target:g} N"

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        f = _mean(-r["force_z"][_last(r, window_s)])
        margins = [_within(f, target, tol_n, "N")]
        return _measured(tol, f"{f:.3f} N", f, abs(f - target) <= tol_n, margins)

    text = "The contact force settles at the desired 10 N."
    return Claim(cid, case, text, f"10 N ({fig})", tol, evaluate)


def _depth_error(r: Result) -> np.ndarray:
    """f_d / K - penetration (n,) in m: how much less the rigid tool point is pressed in than
    the force reference needs. f_d = |force_ref_z| (N), K = the run's tip_stiffness (N/m). As
    the contact force is K x penetration (D.3), this is the true force error over K, free of the
    sensor's noise: the thesis's e_f = f^d - f of (5.10c) is -K times it."""
    return np.abs(r["force_ref_z"]) / r.scenario.tip_stiffness - r["penetration"]


def _press_m(r: Result) -> float:
    """f_d / K (m): the depth of the rigid tool point that gives the task's force."""
    return r.scenario.task.force_n / r.scenario.tip_stiffness


def _rigid_x_error(cid: str, case: str, thesis_mm: float, thesis: str) -> Claim:
    window_s, tol_n = 5.0, 0.5
    tol = (
        f"mean over the last {window_s:g} s of the forward-kinematics tool point's error along "
        f"the plane's inward normal, (ee_ref - ee_rigid) . (-n) (the x error for n = -x), within "
        f"1000 x {tol_n:g} N / K mm (the force tolerance of C1 as a depth) of {thesis_mm:g} mm "
        "- 1000 f_d/K (f_d = task.force_n, K = tip_stiffness)"
    )

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        s = r.scenario.surface
        if s.kind != "plane":
            return _measured(tol, f"surface is a {s.kind}, not a plane", math.nan, False)
        inward = -Plane(s.point, s.normal).normal_w
        err = (r.columns("ee_ref_x", "ee_ref_y", "ee_ref_z") - _tool_xyz(r, rigid=True)) @ inward
        e = 1e3 * _mean(err[_last(r, window_s)])
        press = 1e3 * _press_m(r)
        target = thesis_mm - press
        tol_mm = 1e3 * tol_n / r.scenario.tip_stiffness
        text = (
            f"rigid tool point's error {e:.3f} mm; the force needs {thesis_mm:g} - {press:.3f} "
            f"= {target:.3f} mm (+-{tol_mm:.3f} mm)"
        )
        margins = [_within(e, target, tol_mm, "mm")]
        return _measured(tol, text, e, abs(e - target) <= tol_mm, margins)

    text = (
        "The force loop presses the tool's rigid point f_d/K into the plane: the deformed tip "
        f"stops on it (the thesis's {thesis_mm:g} mm x error), the rigid point goes f_d/K further."
    )
    return Claim(cid, case, text, thesis, tol, evaluate)


def _stays_pressed(cid: str, case: str) -> Claim:
    band = 0.10
    tol = (
        "penetration > 0 in every row, and from the start of the motion (task.timing.t_start_s) "
        f"to the end |f_d/K - penetration| < {band:.0%} of task.force_n / K in every row "
        "(f_d = |force_ref_z|, K = tip_stiffness: the true force within 10 % of the task's)"
    )

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        need = 1e3 * _press_m(r)
        if not need > 0.0:
            return _measured(tol, "no force in this task", math.nan, False)
        pen = 1e3 * r["penetration"]
        dev = _max(1e3 * np.abs(_depth_error(r))[r.t >= r.scenario.task.timing.t_start_s])
        lowest = float(np.min(pen))
        share = 100.0 * float(np.mean(pen > 0.0))
        text = (
            f"in contact in {share:.1f} % of rows (least penetration {lowest:.3f} mm); depth "
            f"within {dev:.3f} mm of the {need:.3f} mm the force needs"
        )
        margins = [
            _above(lowest, 0.0, "mm", scale=need).labelled("contact"),
            _below(dev, band * need, "mm").labelled("depth"),
        ]
        return _measured(tol, text, dev, share == 100.0 and dev < band * need, margins)

    text = (
        "The tool stays on the plane, in contact for the whole run, pressed as the force asks "
        "(the rigid point f_d/K deep) throughout the motion."
    )
    return Claim(cid, case, text, "on the plane throughout (figs 7.3, 7.6)", tol, evaluate)


def _sampled_rate(rate: float, period_s: float) -> float:
    """Decay rate (1/s) of e_dot = -rate e when e is sampled every period_s and the command held
    between samples: e falls by 1 - rate T per tick, so -ln(1 - rate T) / T; inf when
    rate T >= 1 (the sampled loop no longer decays monotonically)."""
    x = rate * period_s
    return -math.log1p(-x) / period_s if x < 1.0 else math.inf


def _force_decay(cid: str, case: str, kp_f: float, table: str) -> Claim:
    tol_rel, drop = 0.20, 0.1
    tol = (
        "decay rate of the force error (f_d/K - penetration: the true force error over K), the "
        "least-squares slope of its log from the first row in contact with the force reference "
        f"at task.force_n until it falls to {drop:g} of that row's value, within {tol_rel:.0%} "
        f"of -ln(1 - K |Kp_f| T) / T (K |Kp_f| of (5.10c) sampled every arm tick T), Kp_f = "
        f"{kp_f:g} ({table}), K = tip_stiffness, T = arm.period_s"
    )

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        f_d = r.scenario.task.force_n
        if not f_d > 0.0:
            return _measured(tol, "no force in this task", math.nan, False)
        rate_c = r.scenario.tip_stiffness * abs(kp_f)
        predicted = _sampled_rate(rate_c, r.scenario.arm.period_s)
        e = _depth_error(r)
        ready = (r["penetration"] > 0.0) & (np.abs(r["force_ref_z"]) >= f_d * (1.0 - 1e-9))
        start = np.flatnonzero(ready)
        if not start.size:
            return _measured(tol, "never in contact with the force reference at f_d", 0.0, False)
        i0 = int(start[0])
        e0 = float(e[i0])
        if not e0 > 0.0:
            return _measured(tol, f"no force error to decay at t = {r.t[i0]:.3f} s", 0.0, False)
        fallen = np.flatnonzero(e[i0:] <= drop * e0)
        if not fallen.size:
            text = f"the force error never fell from {1e3 * e0:.3f} mm to {drop:g} of it"
            margins = [_within(0.0, predicted, tol_rel * predicted, "1/s")]
            return _measured(tol, text, 0.0, False, margins)
        i1 = i0 + int(fallen[0])
        t, x = r.t[i0 : i1 + 1], e[i0 : i1 + 1]
        keep = x > 0.0
        rate = -float(np.polyfit(t[keep], np.log(x[keep]), 1)[0])
        text = (
            f"{rate:.3f} 1/s ({100.0 * (rate / predicted - 1.0):+.1f} % of the {predicted:.3f} "
            f"1/s of K |Kp_f| = {rate_c:.3f} 1/s sampled): from {1e3 * e0:.3f} mm at t = "
            f"{r.t[i0]:.3f} s to {drop:g} of it in {r.t[i1] - r.t[i0]:.3f} s"
        )
        margins = [_within(rate, predicted, tol_rel * predicted, "1/s")]
        return _measured(tol, text, rate, abs(rate - predicted) <= tol_rel * predicted, margins)

    text = (
        "After the touch-down the force error decays at the rate of (5.10c) with the tip's "
        f"stiffness, K |Kp_f|: the slower force gains of {table}."
    )
    thesis = (
        "x error -20 mm = 0.6855 - 0.7055 at the deformed tip (fig. 7.10); slower force "
        f"control: K |Kp_f| = 800 x {abs(kp_f):g} = {800 * abs(kp_f):g} 1/s by (5.10c), "
        "docs/errata.md item 6"
    )
    return Claim(cid, case, text, thesis, tol, evaluate)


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
        text = f"{d:.1f} mm behind its reference"
        return _measured(tol, text, d, d > min_mm, [_above(d, min_mm, "mm")])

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
        margins = [
            _within(1e3 * dy, 1e3 * dy_m, 1e3 * tol_m, "mm").labelled("distance"),
            _below(1e3 * e, 1e3 * tol_m, "mm").labelled("error"),
        ]
        return _measured(tol, text, 1e3 * dy, abs(dy - dy_m) <= tol_m and e < tol_m, margins)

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
        margin = _Margin(min(t - lo, hi - t), "s", (hi - lo) / 2.0)
        return _measured(tol, text, t, lo <= t <= hi, [margin])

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
        # the rule is a sign: the margin is the smallest difference itself, as a fraction of 1 deg
        margins = [_above(min(diff), 0.0, "deg", scale=1.0)]
        return _measured(tol, text, min(diff), all(d > 0.0 for d in diff), margins)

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
        return _measured(tol, f"max {m:.3f} mm", m, m < tol_mm, [_below(m, tol_mm, "mm")])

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
        margins = [
            _within(f, 10.0, tol_n, "N").labelled("mean"),
            _below(dt, reach_s, "s").labelled("time"),
        ]
        return _measured(tol, text, f, abs(f - 10.0) <= tol_n and dt < reach_s, margins)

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
        text = f"max |force_x| = {m:.3f} N"
        return _measured(tol, text, m, m > min_n, [_above(m, min_n, "N")])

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
        margins = [_below(ratio, ratio_max, "")]
        return _measured(tol, text, ratio, bool(_motion(r)[i]) and ratio < ratio_max, margins)

    text = (
        "The reaction pushes the vehicle off its path (about t = 7 s) and the integral action "
        "brings it back."
    )
    return Claim(
        cid, case, text, "pushed off near t = 7 s, returns (figs 7.19, 7.20)", tol, evaluate
    )


def _arm_of(r: Result) -> Arm:
    """The run's arm: the Zebra-Zero in closed form, or the scenario's URDF chain."""
    spec = r.scenario.arm
    if getattr(spec, "urdf", None) is None:
        return zebra_zero()
    return from_urdf(spec.urdf, spec.base_link, spec.tip_link, spec.wrist_link)


def _pressed_posture(arm: Arm, q_star: np.ndarray, depth_m: float) -> np.ndarray:
    """(6,) rad: q_star moved so the tool point goes ``depth_m`` (m) along its own axis z_e,
    orientation kept (Newton on the tool's pose with the geometric Jacobian of frame b).
    All nan when it does not converge to 1e-10 m and 1e-10 rad in 50 steps."""
    T0 = arm.fk(q_star)
    target, R0 = T0[:3, 3] + depth_m * T0[:3, 2], T0[:3, :3]
    q = np.array(q_star, dtype=float)
    for _ in range(50):
        T = arm.fk(q)
        D = R0 @ T[:3, :3].T  # remaining rotation, in b
        err = np.concatenate([target - T[:3, 3], 0.5 * np.array([D[2, 1] - D[1, 2],
                              D[0, 2] - D[2, 0], D[1, 0] - D[0, 1]])])  # fmt: skip
        if np.max(np.abs(err)) < 1e-10:
            return q
        q = q + np.linalg.lstsq(arm.jacobian(q, point="tool"), err, rcond=None)[0]
    return np.full(q.shape, math.nan)


def _back_at_q_star(cid: str, case: str) -> Claim:
    tol_deg = 5.0
    tol = (
        f"max over q1..q3 of |q - q_f| in the last row < {tol_deg:g} deg, q_f the posture the "
        "task needs with the vehicle at its reference: q* (the run's meta q_star_deg, else "
        "(6.4)) with the tool point moved f_d/K along its axis (f_d = task.force_n, K = "
        "tip_stiffness), orientation kept; differences wrapped to +-180 deg"
    )

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        q_star = _q_star_deg(r)
        try:
            arm = _arm_of(r)
        except ValueError as exc:
            return _measured(tol, f"no arm kinematics for this run: {exc}", math.nan, False)
        q_f = np.degrees(_pressed_posture(arm, np.radians(q_star), _press_m(r)))
        if not np.all(np.isfinite(q_f)):
            return _measured(tol, "no posture reaches the press", math.nan, False)
        q = _q_deg(r, len(r.t) - 1)
        d = np.abs(_wrap_deg(q - q_f))[:3]
        raw = np.abs(_wrap_deg(q - q_star))[:3]
        press = np.abs(_wrap_deg(q_f - q_star))[:3]

        def deg3(v: np.ndarray) -> str:
            return "(" + ", ".join(f"{x:.2f}" for x in v) + ") deg"

        text = (
            f"|q - q_f| = {deg3(d)} for q1..q3; |q - q*| = {deg3(raw)}, of which the press "
            f"of {1e3 * _press_m(r):.2f} mm needs {deg3(press)}"
        )
        m = float(d.max())
        return _measured(tol, text, m, m < tol_deg, [_below(m, tol_deg, "deg")])

    text = (
        "At the end the vehicle is back where the arm does its task at q*: the arm differs from "
        "q* only by the deflection the press needs ('consiga ficar na posição de máxima "
        "manipulabilidade', 7.2)."
    )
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
        return _measured(tol, f"max {e:.3f} mm", e, e < tol_mm, [_below(e, tol_mm, "mm")])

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
        return _measured(tol, text, ratio, ratio > factor, [_above(ratio, factor, "x")])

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
        return _measured(tol, text, off, abs(off) <= tol_deg, [_within(off, 0.0, tol_deg, "deg")])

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
        return _measured(tol, text, s, abs(s) < tol_deg, [_within(s, 0.0, tol_deg, "deg")])

    text = "Joint q1 compensates the vehicle's turn, so the tool keeps its place."
    return Claim(cid, case, text, "q1 mirrors the heading (figs 8.4, 8.6)", tol, evaluate)


_C2_THESIS = (
    "x error 10 mm = 0.6855 - 0.6755 at the deformed tip (fig. 7.3); the rigid point "
    "10 - 12.5 = -2.5 mm for 10 N at K = 800 N/m"
)


def thesis_claims() -> tuple[Claim, ...]:
    """Every claim of chapters 7 and 8 (thesis.md section 5), C1..C20, in the thesis's order."""
    lc, la, ci, re, tr = "line-contact", "line-approach", "circle", "regulation", "tracking"
    return (
        _force_settles("C1", lc, "fig. 7.2"),
        _rigid_x_error("C2", lc, 10.0, _C2_THESIS),
        _stays_pressed("C3", lc),
        _vehicle_behind("C4", lc),
        _follows_line("C5", lc, -0.5, 0.005, "500 mm along -y (fig. 7.1)"),
        _contact_time("C6", la),
        _force_settles("C7", la, "fig. 7.9"),
        _force_decay("C8", la, -0.005, "table 7.2"),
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
