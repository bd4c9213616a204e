"""The claims of the BlueROV2 Heavy + Reach Alpha 5 cases (``uvms reproduce --suite bluerov``),
as :class:`uvms.report.claims.Claim` objects: measured, reported and counted by the same code
as the thesis's claims (:func:`uvms.report.claims.evaluate_claims`,
:func:`uvms.report.reproduce.write_reproduction`).

Each case (any scenario with a force task on a surface) gets four claims, their bounds written
once in :func:`platform_claims`:

- force band: while the tool moves along the surface (from the path's start,
  ``task.timing.t_start_s``, and at least 1 s after the force ramp's end, to the path's end
  ``task.timing.t_end_s``), the force error along the control frame's force axis (``ef_z``)
  stays within 10 % of f_d;
- path error: the rigid tool point's tangential error (``ep_x``, ``ep_y``, control frame) in
  that window is at most 10 mm;
- attitude: the vehicle's roll and pitch stay within 3 deg over the whole run;
- saturation: the thrusters are saturated (``thr_saturated``) at most 5 % of the rows.

A run that stopped early fails its claims: a window it did not reach has no rows.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from uvms.report.claims import Claim, Measured, _below, _measured
from uvms.sim.result import Result

__all__ = ["platform_claims", "FORCE_BAND", "PATH_ERROR_M", "ATTITUDE_DEG", "SATURATED"]

FORCE_BAND = 0.10  # of f_d
PATH_ERROR_M = 0.010
ATTITUDE_DEG = 3.0
SATURATED = 0.05  # of the rows

_BOUND = "suite bound"


def _window(r: Result) -> np.ndarray:
    """Rows while the tool moves along the surface (module docstring), (n,) bool."""
    tk = r.scenario.task
    start = max(tk.force_ramp_s + 1.0, tk.timing.t_start_s)
    return (r.t >= start) & (r.t <= tk.timing.t_end_s)


def _stopped(r: Result, tol: str) -> Measured | None:
    """A failed measurement when the run stopped early (its reason), else None."""
    if r.complete:
        return None
    return Measured(f"the run stopped: {r.stop_reason}", math.nan, tol, False)


def _force_band(cid: str, case: str) -> Claim:
    tol = f"|f - f_d| <= {100 * FORCE_BAND:g} % of f_d"

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        f_d = r.scenario.task.force_n
        w = _window(r)
        err = float(np.max(np.abs(r["ef_z"][w]))) if w.any() else math.nan
        bound = FORCE_BAND * f_d
        return _stopped(r, tol) or _measured(
            tol, f"max |f - f_d| = {err:.3g} N (f_d = {f_d:g} N)", err, err <= bound,
            [_below(err, bound, "N")],
        )  # fmt: skip

    return Claim(cid, case, "force within 10 % of f_d while the tool moves on the surface",
                 _BOUND, tol, evaluate)  # fmt: skip


def _path_error(cid: str, case: str) -> Claim:
    tol = f"<= {1e3 * PATH_ERROR_M:g} mm"

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        w = _window(r)
        e = np.hypot(r["ep_x"][w], r["ep_y"][w])
        err = float(np.max(e)) if e.size else math.nan
        return _stopped(r, tol) or _measured(
            tol, f"max tangential error {1e3 * err:.3g} mm", err, err <= PATH_ERROR_M,
            [_below(1e3 * err, 1e3 * PATH_ERROR_M, "mm")],
        )  # fmt: skip

    return Claim(cid, case, "tool path error along the surface while it moves (max)", _BOUND,
                 tol, evaluate)  # fmt: skip


def _attitude(cid: str, case: str) -> Claim:
    tol = f"<= {ATTITUDE_DEG:g} deg"

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        a = float(np.degrees(np.max(np.abs(np.concatenate((r["veh_roll"], r["veh_pitch"]))))))
        return _stopped(r, tol) or _measured(
            tol, f"max |roll|, |pitch| = {a:.3g} deg", a, a <= ATTITUDE_DEG,
            [_below(a, ATTITUDE_DEG, "deg")],
        )  # fmt: skip

    return Claim(cid, case, "vehicle roll and pitch over the whole run (max |angle|)", _BOUND,
                 tol, evaluate)  # fmt: skip


def _saturation(cid: str, case: str) -> Claim:
    tol = f"<= {100 * SATURATED:g} % of the run"

    def evaluate(results: Mapping[str, Result]) -> Measured:
        r = results[case]
        s = float(np.mean(r["thr_saturated"]))
        return _stopped(r, tol) or _measured(
            tol, f"saturated {100 * s:.3g} % of the rows", s, s <= SATURATED,
            [_below(100 * s, 100 * SATURATED, "%")],
        )  # fmt: skip

    return Claim(cid, case, "time with the thrusters saturated", _BOUND, tol, evaluate)


def platform_claims(cases: Sequence[str]) -> tuple[Claim, ...]:
    """The four claims (module docstring) of each case, ids ``K1..K4`` for the k-th case
    (``A`` the first: A1..A4, B1..B4, ...)."""
    out: list[Claim] = []
    for k, case in enumerate(cases):
        p = chr(ord("A") + k) if k < 26 else f"Z{k}."
        out += [
            _force_band(f"{p}1", case), _path_error(f"{p}2", case), _attitude(f"{p}3", case),
            _saturation(f"{p}4", case),
        ]  # fmt: skip
    return tuple(out)
