"""Injected measurement faults (``[[faults]]``, :class:`uvms.scenarios.schema.FaultSpec`):
what the controllers read, made to lie, while the plant's physics goes on unchanged.

One kernel, :func:`measure_faults`, is called where a controller reads the plant: by the
simulator's loop at each controller tick (:mod:`uvms.kernels.loop`) and by the runtime's plant
node when it publishes (every arm period, :func:`uvms.sim.plant.plant_measurements`), so both
apply it the same way, at the same instants. It first copies the clean measurements into the
plant state's ``*_meas`` fields (``w_meas`` (6,) the reading [f; m] in p, ``sat_meas`` (6,) its
flags, ``count_meas`` the sample counter, ``t_sample_meas`` its timestamp (s), ``q_meas`` (n,)
joints (rad), the navigation ``x_w_meas`` (3,) m, ``R_wv_meas`` (9,) row-major, ``v_w_meas``,
``omega_w_meas`` (3,) m/s, rad/s (the vehicle's pose and velocity in w), ``nav_t`` its
timestamp (s)), then
lets each fault active at t (``start_s <= t < start_s + duration_s``) change them:

- sensor_freeze: the reading and its flags keep their last value; counter, timestamp go on;
- sensor_nan: every channel NaN;
- sensor_saturate: the force channels clipped at +-level_n, flagged saturated;
- sensor_slow: the whole sample (reading, flags, counter, timestamp) renewed only when a
  sample at rate_hz is due;
- nav_nan: pose and velocity NaN (timestamp current);
- nav_freeze: pose, velocity and timestamp keep their last value;
- joint_read_nan: joint ``joint`` (1-based) reads NaN.

``thruster_fail`` is the plant's own fault, not a measurement's: thruster ``thruster``
gives no thrust while it is active (:func:`thrusters_alive`, called by the plant's step and
by the vehicle controller, which re-allocates over the others); a scenario without thrusters
refuses it at load.

Without faults the ``*_meas`` fields are the clean values bit for bit.

The table: :class:`FaultTable` (record ``p.inject``), built by :func:`fault_table` from the
scenario's FaultSpecs: ``n`` faults; per fault (MAX_FAULTS,) ``kind`` (the index in
FAULT_KINDS), ``start_s``, ``end_s``, ``level_n``, ``rate_hz``, ``joint`` (0-based), ``thruster``
(0-based).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from uvms.kernels.jit import kernel
from uvms.kernels.records import codes
from uvms.kernels.sensor import sample_index
from uvms.scenarios.schema import FAULT_KINDS, MAX_FAULTS, FaultSpec

__all__ = ["FaultTable", "fault_table", "measure_faults", "thrusters_alive"]

(SENSOR_FREEZE, SENSOR_NAN, SENSOR_SATURATE, SENSOR_SLOW, NAV_NAN, NAV_FREEZE,
 JOINT_READ_NAN, THRUSTER_FAIL) = codes(FaultSpec, "kind", *FAULT_KINDS)  # fmt: skip

_ZF = (0.0,) * MAX_FAULTS


@dataclass(frozen=True)
class FaultTable:
    """Declaration of the injected faults' record (fields in the module docstring)."""

    n: int = 0
    kind: tuple[float, ...] = _ZF
    start_s: tuple[float, ...] = _ZF
    end_s: tuple[float, ...] = _ZF
    level_n: tuple[float, ...] = _ZF
    rate_hz: tuple[float, ...] = _ZF
    joint: tuple[float, ...] = _ZF
    thruster: tuple[float, ...] = _ZF


def fault_table(specs: tuple[FaultSpec, ...]) -> FaultTable:
    """The :class:`FaultTable` of a scenario's ``faults`` (at most MAX_FAULTS)."""
    if len(specs) > MAX_FAULTS:
        raise ValueError(f"faults: at most {MAX_FAULTS} [[faults]] tables, got {len(specs)}")

    def col(values) -> tuple[float, ...]:  # noqa: ANN001
        v = [float(x) for x in values]
        return tuple(v + [0.0] * (MAX_FAULTS - len(v)))

    return FaultTable(
        n=len(specs),
        kind=col(FAULT_KINDS.index(f.kind) for f in specs),
        start_s=col(f.start_s for f in specs),
        end_s=col(f.start_s + f.duration_s for f in specs),
        level_n=col(f.level_n or 0.0 for f in specs),
        rate_hz=col(f.rate_hz or 0.0 for f in specs),
        joint=col((f.joint or 1) - 1 for f in specs),
        thruster=col((f.thruster or 1) - 1 for f in specs),
    )


@kernel
def measure_faults(ps, tab, t):
    """The controllers' measurements at time t (s), with the faults of tab active at t."""
    ss = ps.sensor
    freeze = nan_w = nav_nan = nav_freeze = False
    level, rate = math.inf, 0.0
    for i in range(tab.n):
        if not (tab.start_s[i] <= t < tab.end_s[i]):
            continue
        kind = int(tab.kind[i])
        if kind == SENSOR_FREEZE:
            freeze = True
        elif kind == SENSOR_NAN:
            nan_w = True
        elif kind == SENSOR_SATURATE:
            level = min(level, tab.level_n[i])
        elif kind == SENSOR_SLOW:
            rate = tab.rate_hz[i] if rate == 0.0 else min(rate, tab.rate_hz[i])
        elif kind == NAV_NAN:
            nav_nan = True
        elif kind == NAV_FREEZE:
            nav_freeze = True
    # the sensor: a whole sample, unless a slow sensor has none due
    renew = True
    if rate > 0.0:
        k = float(sample_index(rate, t))
        renew = k != ps.k_slow
        ps.k_slow = k
    else:
        ps.k_slow = -1.0
    if renew:
        ps.count_meas = ss.count
        ps.t_sample_meas = ss.t_sample
        if not freeze:
            for j in range(6):
                ps.w_meas[j] = ss.out[j]
                ps.sat_meas[j] = ss.saturated[j]
    if nan_w:
        for j in range(6):
            ps.w_meas[j] = math.nan
    if level < math.inf:
        for j in range(3):
            y = ps.w_meas[j]
            if abs(y) >= level:
                ps.w_meas[j] = min(max(y, -level), level)
                ps.sat_meas[j] = 1.0
    # navigation
    if not nav_freeze:
        for j in range(3):
            ps.x_w_meas[j] = ps.x_w[j]
            ps.v_w_meas[j] = ps.v_w[j]
            ps.omega_w_meas[j] = ps.omega_w[j]
        for j in range(9):
            ps.R_wv_meas[j] = ps.R_wv[j]
        ps.nav_t = t
    if nav_nan:
        for j in range(3):
            ps.x_w_meas[j] = math.nan
            ps.v_w_meas[j] = math.nan
            ps.omega_w_meas[j] = math.nan
        for j in range(9):
            ps.R_wv_meas[j] = math.nan
    # joints
    for j in range(ps.q.shape[0]):
        ps.q_meas[j] = ps.q[j]
    for i in range(tab.n):
        if tab.start_s[i] <= t < tab.end_s[i] and int(tab.kind[i]) == JOINT_READ_NAN:
            jj = int(tab.joint[i])
            if jj < ps.q_meas.shape[0]:
                ps.q_meas[jj] = math.nan


@kernel
def thrusters_alive(tab, t, alive):
    """alive (n,) 1/0 per thruster at time t (s): 0 for the thruster of a ``thruster_fail``
    fault active at t (``start_s <= t < end_s``). In place; True when an entry changed."""
    changed = False
    for k in range(alive.shape[0]):
        a = 1.0
        for i in range(tab.n):
            if (int(tab.kind[i]) == THRUSTER_FAIL and int(tab.thruster[i]) == k
                    and tab.start_s[i] <= t < tab.end_s[i]):  # fmt: skip
                a = 0.0
        if alive[k] != a:
            alive[k] = a
            changed = True
    return changed
