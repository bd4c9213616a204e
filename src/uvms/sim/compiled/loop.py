"""The tick loop of :func:`uvms.sim.simulate` as one numba kernel, the compiled engine's entry.

Same schedule as the Python engine: plant ticks k (t = k dt); the vehicle controller when k is
a multiple of its period in ticks, then the arm controller when k is a multiple of its own,
each holding its output; one log row per arm tick, before the plant moves on. The run stops
after the row of an arm fault, or after the plant step where a checked quantity of the state
leaves its stability bound (as simulate._diverged).
"""

from __future__ import annotations

from numba import njit

from uvms.sim.compiled import layout as L
from uvms.sim.compiled.control import arm_step, force_reference, task_reference, vehicle_step
from uvms.sim.compiled.plant import measure, plant_step

__all__ = ["run_ticks", "initial_state"]

_JIT = {"cache": True, "nogil": True}


@njit(**_JIT)
def initial_state(s, fp, ip, pushes, noise):
    """Plant.initial_state and the controllers' reset: at rest at q0, eta0, sensor settled."""
    for j in range(6):
        s[L.S_Q + j] = fp[L.P_Q0 + j]
        s[L.S_QD + j] = 0.0
        s[L.S_U + j] = 0.0
    for j in range(3):
        s[L.S_ETA + j] = fp[L.P_ETA0 + j]
        s[L.S_ETAD + j] = 0.0
        s[L.S_NU + j] = 0.0
    s[L.S_SNI] = 0.0
    s[L.S_SM] = -1.0
    measure(s, fp, ip, pushes, noise, 0.0, True)
    s[L.S_JLIM] = 0.0
    s[L.S_MU] = 0.0
    s[L.S_MOVING] = 0.0 if ip[L.I_HYST] else 1.0
    s[L.S_PHIP_SET] = 0.0
    for j in range(6):
        s[L.S_WGOOD + j] = 0.0
    s[L.S_NBAD] = 0.0
    s[L.S_HELD] = 0.0
    for o in (L.S_PIDX, L.S_PIDF, L.S_PIDV):
        for j in range(7):
            s[o + j] = 0.0
    s[L.S_LSL] = 0.0
    s[L.S_CNT] = s[L.S_CNT + 1] = s[L.S_CNT + 2] = 0.0
    s[L.S_ROW] = 0.0
    s[L.S_STOP] = 0.0
    s[L.S_FAULT] = 0.0
    s[L.S_K] = 0.0
    s[L.S_INIT] = 1.0


@njit(**_JIT)
def _log_row(s, log, t, ref_x, e_x_r, e_f_z, ori, f_d, dls, limited, sat, cond, scale, w):
    r = int(s[L.S_ROW])
    row = log[r]
    row[0] = t
    for j in range(3):
        row[1 + j] = s[L.S_XT + j]  # the deformed tip (the rigid point when free)
        row[4 + j] = ref_x[j]
        row[7 + j] = s[L.S_SOUT + j]
        row[10 + j] = s[L.S_ETA + j]
        row[13 + j] = s[L.S_VREF + j]
        row[24 + j] = s[L.S_SOUT + 3 + j]
        row[28 + j] = e_x_r[j]
        row[33 + j] = s[L.S_XR + j]
        row[43 + j] = s[L.S_NU + j]
        row[46 + j] = s[L.S_VTAU + j]
        row[50 + j] = s[L.S_PUSH + j]
    for j in range(6):
        row[16 + j] = s[L.S_Q + j]
        row[37 + j] = s[L.S_U + j]
    row[22] = s[L.S_TAUE6]
    row[23] = s[L.S_TAUE6 + 1]
    row[27] = -f_d
    row[31] = e_f_z
    row[32] = ori
    row[36] = s[L.S_DELTA]
    row[49] = s[L.S_TAUE6 + 5]
    row[53] = w  # |det J_p| at this tick's q (6.3)
    row[54] = s[L.S_MU]
    row[55] = s[L.S_MOVING]
    row[56] = 1.0 if dls else 0.0
    row[57] = 1.0 if limited else 0.0
    row[58] = 1.0 if sat else 0.0
    row[59] = cond
    row[60] = scale
    row[61] = s[L.S_HELD]
    s[L.S_ROW] = r + 1


@njit(**_JIT)
def _peak(s, o, n):
    """max |s[o:o+n]|, NaN when any entry is NaN (as np.max)."""
    p = 0.0
    for j in range(n):
        a = abs(s[o + j])
        if a != a:
            return a
        p = max(p, a)
    return p


@njit(**_JIT)
def _within(s, o, n, bound):
    ok = True
    for j in range(n):
        ok &= abs(s[o + j]) <= bound  # False for NaN
    return ok


@njit(**_JIT)
def _diverged(s, fp):
    """simulate._diverged: the first checked quantity past its bound (or not finite)."""
    b = L.P_BOUNDS
    if (
        _within(s, L.S_Q, 6, fp[b]) and _within(s, L.S_QD, 6, fp[b + 1])
        and _within(s, L.S_ETA, 2, fp[b + 2]) and _within(s, L.S_ETA + 2, 1, fp[b + 3])
        and _within(s, L.S_ETAD, 3, fp[b + 4]) and _within(s, L.S_NU, 3, fp[b + 5])
        and _within(s, L.S_XR, 3, fp[b + 6]) and _within(s, L.S_SOUT, 6, fp[b + 7])
        and _within(s, L.S_TAUE6, 6, fp[b + 8]) and _within(s, L.S_VTAU, 3, fp[b + 9])
        and _within(s, L.S_FW, 3, fp[b + 10]) and _within(s, L.S_PUSH, 3, fp[b + 11])
    ):  # fmt: skip
        return False
    checked = (
        (L.S_Q, 6), (L.S_QD, 6), (L.S_ETA, 2), (L.S_ETA + 2, 1), (L.S_ETAD, 3), (L.S_NU, 3),
        (L.S_XR, 3), (L.S_SOUT, 6), (L.S_TAUE6, 6), (L.S_VTAU, 3), (L.S_FW, 3), (L.S_PUSH, 3),
    )  # fmt: skip
    for i in range(12):
        o, n = checked[i]
        peak = _peak(s, o, n)
        if not peak <= fp[b + i]:
            s[L.S_DIV_I] = i
            s[L.S_DIV_PEAK] = peak
            return True
    return False


@njit(**_JIT)
def run_ticks(s, fp, ip, pushes, noise, log, k_stop):
    """Run plant ticks from s[S_K] up to (not including) k_stop, or to the end of the run.

    s: (N_STATE,) state, set up by :func:`initial_state` when s[S_INIT] is 0. fp, ip: the
    parameters. pushes: (n, 6) rows (t_start, duration, rise, f_x, f_y, f_z) in s, s, s, N.
    noise: (m, 6) standard normal draws, one row per sensor sample, in the order the Python
    sensor draws them. log: (rows, N_COLUMNS) output, columns :data:`layout.COLUMNS`.
    Returns True when the run is over (end reached or stopped).
    """
    if s[L.S_INIT] == 0.0:
        initial_state(s, fp, ip, pushes, noise)
    dt = fp[L.P_DT]
    n_arm, n_veh, n_ticks = ip[L.I_NARM], ip[L.I_NVEH], ip[L.I_NTICKS]
    k = int(s[L.S_K])
    k_end = min(k_stop, n_ticks + 1)
    while k < k_end:
        t = k * dt
        if s[L.S_JLIM] != 0.0:
            s[L.S_LSL] = 1.0
        arm_tick = k % n_arm == 0
        veh_tick = k % n_veh == 0
        if arm_tick or veh_tick:
            ref_x, ref_xd, ref_R, _omega = task_reference(fp, ip, t)
            if veh_tick:
                vehicle_step(s, fp, ip, ref_x, ref_R)
            if arm_tick:
                f_d, f_d_dot = force_reference(fp, t)
                e_x_r, e_f_z, ori, dls, lim, cond, scale, w_manip = arm_step(
                    s, fp, ip, ref_x, ref_xd, ref_R, f_d, f_d_dot
                )
                limited = lim or s[L.S_LSL] != 0.0
                s[L.S_LSL] = 0.0
                sat = False
                for j in range(6):
                    sat |= s[L.S_SSAT + j] != 0.0
                s[L.S_CNT] += 1.0 if dls else 0.0
                s[L.S_CNT + 1] += 1.0 if limited else 0.0
                s[L.S_CNT + 2] += 1.0 if sat else 0.0
                _log_row(
                    s,
                    log,
                    t,
                    ref_x,
                    e_x_r,
                    e_f_z,
                    ori,
                    f_d,
                    dls,
                    limited,
                    sat,
                    cond,
                    scale,
                    w_manip,
                )
                if s[L.S_FAULT] != 0.0:  # latched by the controller, which commanded u = 0
                    s[L.S_STOP] = 1.0
                    s[L.S_T_STOP] = t
                    s[L.S_K] = n_ticks + 1
                    return True
        if k == n_ticks:
            s[L.S_K] = n_ticks + 1
            return True
        plant_step(s, fp, ip, pushes, noise, (k + 1) * dt)
        k += 1
        s[L.S_K] = k
        if _diverged(s, fp):
            s[L.S_STOP] = 2.0
            s[L.S_T_STOP] = k * dt
            s[L.S_K] = n_ticks + 1
            return True
    return k > n_ticks
