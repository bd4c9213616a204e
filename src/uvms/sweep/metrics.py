"""Per-run metrics of a sweep, computed from a :class:`~uvms.sim.Result`'s signals.

All of them read only the named signals of :data:`uvms.sim.result.SIGNALS` (and the scenario's
``task.force_n`` and ``arm.selection``), so a synthetic result tests them. A metric that does
not apply (no force control, no contact, never settled) is NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["METRICS", "MetricOptions", "compute_metrics", "run_status"]

# name -> (unit, description), in the order of the results table
METRICS: dict[str, tuple[str, str]] = {
    "t_contact_s": ("s", "first time the tip touches the surface (penetration > 0)"),
    "force_err_rms_n": ("N", "RMS of the force error ef_z from the first contact to the end"),
    "force_settling_s": (
        "s",
        "time from the first contact until the smoothed |ef_z| stays within the band",
    ),
    "max_tracking_err_m": (
        "m",
        "max norm of the position error ep over the position-controlled axes (selection 0)",
    ),
    "vehicle_excursion_m": ("m", "max horizontal distance of the vehicle from its reference"),
    "min_manipulability_m3": ("m^3", "minimum of |det J_p| (6.3) over the run"),
    "dls_ticks": ("1", "arm ticks on which damped least squares replaced the inverse"),
    "joint_limited_ticks": ("1", "arm ticks on which a joint command was cut by a limit"),
    "sensor_saturated_ticks": ("1", "arm ticks on which a sensor axis was at its limit"),
}


@dataclass(frozen=True)
class MetricOptions:
    """How the force settling time is measured.

    settle_band_rel: the band is this fraction of ``task.force_n`` (N); settle_window_s: ef_z
    is first averaged over a trailing window of this length (s) so that sensor noise of the
    size of the band does not hold the force "unsettled" for ever.
    """

    settle_band_rel: float = 0.05
    settle_window_s: float = 0.1


def _nan_max(x: np.ndarray) -> float:
    x = x[np.isfinite(x)]
    return float(np.max(x)) if x.size else math.nan


def _settling(t: np.ndarray, ef: np.ndarray, band: float, window_s: float) -> float:
    """Time from t[0] after which the trailing mean of |ef| stays <= band (NaN: never)."""
    if t.size < 2:
        return math.nan
    dt = float(np.median(np.diff(t)))
    w = max(1, min(t.size, round(window_s / dt)))
    smooth = np.convolve(ef, np.ones(w) / w, mode="valid")  # smooth[j] ends at row j + w - 1
    outside = np.flatnonzero(~(np.abs(smooth) <= band))  # NaN counts as outside
    if outside.size == 0:
        return float(t[w - 1] - t[0])
    last = outside[-1] + w - 1
    if last >= t.size - 1:
        return math.nan
    return float(t[last + 1] - t[0])


def compute_metrics(result, options: MetricOptions | None = None) -> dict[str, float]:
    """The :data:`METRICS` of one run (``result`` a :class:`~uvms.sim.Result`).

    Force metrics (``t_contact_s``, ``force_err_rms_n``, ``force_settling_s``) need
    ``task.force_n > 0`` and a contact; the counts sum the 0/1 signals ``dls_active``,
    ``joint_limited`` and ``sensor_saturated`` (one row per arm tick).
    """
    opt = MetricOptions() if options is None else options
    s = result.scenario
    t = np.asarray(result["t"], dtype=float)
    out: dict[str, float] = dict.fromkeys(METRICS, math.nan)

    in_contact = np.flatnonzero(np.asarray(result["penetration"]) > 0)
    if s.task.force_n > 0 and in_contact.size:
        i0 = int(in_contact[0])
        ef = np.asarray(result["ef_z"], dtype=float)[i0:]
        out["t_contact_s"] = float(t[i0])
        out["force_err_rms_n"] = float(np.sqrt(np.mean(ef**2)))
        band = opt.settle_band_rel * s.task.force_n
        out["force_settling_s"] = _settling(t[i0:], ef, band, opt.settle_window_s)

    free = [j for j, sel in enumerate(s.arm.selection) if sel == 0.0]
    if free:
        ep = result.columns(*[f"ep_{'xyz'[j]}" for j in free])
        out["max_tracking_err_m"] = _nan_max(np.linalg.norm(ep, axis=1))
    dxy = result.columns("veh_x", "veh_y") - result.columns("veh_ref_x", "veh_ref_y")
    out["vehicle_excursion_m"] = _nan_max(np.linalg.norm(dxy, axis=1))
    w = np.asarray(result["manipulability"], dtype=float)
    w = w[np.isfinite(w)]
    out["min_manipulability_m3"] = float(np.min(w)) if w.size else math.nan
    for name, signal in (
        ("dls_ticks", "dls_active"),
        ("joint_limited_ticks", "joint_limited"),
        ("sensor_saturated_ticks", "sensor_saturated"),
    ):
        out[name] = int(np.nansum(np.asarray(result[signal]) > 0.5))
    return out


def run_status(result) -> tuple[str, str]:
    """("ok", "") for a complete run, ("unstable", reason) for one that stopped early."""
    if getattr(result, "complete", True):
        return "ok", ""
    return "unstable", str(getattr(result, "stop_reason", "") or "stopped early")
