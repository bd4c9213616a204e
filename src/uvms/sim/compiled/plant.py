"""The plant of :mod:`uvms.sim.plant` as numba kernels: joints, ROV RK4, Nomad, contact, sensor.

Each kernel reads parameters from ``fp``/``ip`` and reads and writes the state array ``s``
in place (offsets of :mod:`uvms.sim.compiled.layout`); none allocates. The equations and
their order are those of the Python plant: (4.22) or the first-order joint loop, (3.8) with
(3.12)-(3.14) by RK4, the Nomad's exact lagged step (fig. 3.4), the compliant tip (D.3),
pushes, the wrench in the wrist frame (4.51), the sensor model (6.2) and tau_E (4.51).
"""

from __future__ import annotations

import math

from numba import njit

from uvms.kernels.linalg import add, cross, dot, mm, mtv, mv, sub
from uvms.kernels.zebra import fk_wrist
from uvms.sim.compiled import layout as L

__all__ = ["measure", "plant_step", "R_wv"]

_JIT = {"cache": True, "nogil": True}


@njit(**_JIT)
def R_wv(phi):
    """Rotation of v into w for heading phi (D.1), 9-tuple."""
    sp, cp = math.sin(phi), math.cos(phi)
    return (sp, cp, 0.0, -cp, sp, 0.0, 0.0, 0.0, 1.0)


@njit(**_JIT)
def _vec(a, o):
    return (a[o], a[o + 1], a[o + 2])


@njit(**_JIT)
def _mat(a, o):
    return (a[o], a[o + 1], a[o + 2], a[o + 3], a[o + 4], a[o + 5], a[o + 6], a[o + 7], a[o + 8])


@njit(**_JIT)
def _nu_dot(fp, nu, tau):
    """(3.8) with g = 0: ``(tau - C(nu) nu - D(nu) nu) / M``."""
    u, v, r = nu
    m1, m2 = fp[L.P_M], fp[L.P_M + 1]
    c = (-m2 * v * r, m1 * u * r, m2 * v * u + (-m1 * u) * v)
    out0 = (tau[0] - c[0] - (fp[L.P_DLIN] + fp[L.P_DQUAD] * abs(u)) * u) / fp[L.P_M]
    out1 = (tau[1] - c[1] - (fp[L.P_DLIN + 1] + fp[L.P_DQUAD + 1] * abs(v)) * v) / m2
    out2 = (tau[2] - c[2] - (fp[L.P_DLIN + 2] + fp[L.P_DQUAD + 2] * abs(r)) * r) / fp[L.P_M + 2]
    return (out0, out1, out2)


@njit(**_JIT)
def _rk4_nu(fp, nu, tau, dt):
    h = 0.5 * dt
    k1 = _nu_dot(fp, nu, tau)
    k2 = _nu_dot(fp, (nu[0] + h * k1[0], nu[1] + h * k1[1], nu[2] + h * k1[2]), tau)
    k3 = _nu_dot(fp, (nu[0] + h * k2[0], nu[1] + h * k2[1], nu[2] + h * k2[2]), tau)
    k4 = _nu_dot(fp, (nu[0] + dt * k3[0], nu[1] + dt * k3[1], nu[2] + dt * k3[2]), tau)
    w = dt / 6.0
    return (
        nu[0] + w * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        nu[1] + w * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        nu[2] + w * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
    )


@njit(**_JIT)
def _lag_error(e0, tau, a_max, dt, e_dt, em1_dt):
    """The error e = |c - w| of nomad._lag_exact over dt: (e at dt, integral of e over dt).

    e shrinks at a_max while e > a_max tau, then as e' = -e / tau; e_dt = exp(-dt / tau) and
    em1_dt = expm1(-dt / tau) are precomputed for the common case of no saturation.
    """
    e_knee = a_max * tau
    integral, rest, e_start = 0.0, dt, e0
    if e0 > e_knee:
        t1 = (e0 - e_knee) / a_max
        if dt <= t1:
            return e0 - a_max * dt, e0 * dt - 0.5 * a_max * dt * dt
        integral = e0 * t1 - 0.5 * a_max * t1 * t1
        rest, e_start = dt - t1, e_knee
    if rest == dt:
        return e_start * e_dt, integral + e_start * tau * -em1_dt
    return e_start * math.exp(-rest / tau), integral + e_start * tau * -math.expm1(-rest / tau)


@njit(**_JIT)
def _lag2(w0, w1, c0, c1, tau, a_max, dt, e_dt, em1_dt):
    """Exact step of the planar lag (nomad._lag_exact): (w0', w1', dx0, dx1)."""
    d0, d1 = c0 - w0, c1 - w1
    e0 = math.sqrt(d0 * d0 + d1 * d1)
    if e0 == 0.0:
        return c0, c1, c0 * dt, c1 * dt
    d0, d1 = d0 / e0, d1 / e0
    e, g = _lag_error(e0, tau, a_max, dt, e_dt, em1_dt)
    return c0 - e * d0, c1 - e * d1, c0 * dt - g * d0, c1 * dt - g * d1


@njit(**_JIT)
def _lag1(w0, c0, tau, a_max, dt, e_dt, em1_dt):
    """Exact step of the yaw-rate lag: (w', dx)."""
    e0 = abs(c0 - w0)
    if e0 == 0.0:
        return c0, c0 * dt
    d0 = (c0 - w0) / e0
    e, g = _lag_error(e0, tau, a_max, dt, e_dt, em1_dt)
    return c0 - e * d0, c0 * dt - g * d0


@njit(**_JIT)
def _nomad_step(s, fp, cmd, dt):
    """nomad_step: the saturated command, then the exact lagged step of w and eta."""
    c0, c1, c2 = cmd
    speed = math.hypot(c0, c1)
    v_max = fp[L.P_VMAX]
    if speed > v_max:
        f = v_max / speed
        c0, c1 = c0 * f, c1 * f
    c2 = min(max(c2, -fp[L.P_OMAX]), fp[L.P_OMAX])
    tau = fp[L.P_NTAU]
    e = L.S_ETAD
    ed, em1 = fp[L.P_NEXP], fp[L.P_NEXPM1]
    w0, w1, dx0, dx1 = _lag2(s[e], s[e + 1], c0, c1, tau, fp[L.P_AMAX], dt, ed, em1)
    w2, dx2 = _lag1(s[e + 2], c2, tau, fp[L.P_ALMAX], dt, ed, em1)
    s[L.S_ETA] += dx0
    s[L.S_ETA + 1] += dx1
    s[L.S_ETA + 2] += dx2
    s[e], s[e + 1], s[e + 2] = w0, w1, w2


@njit(**_JIT)
def _push(fp, pushes, t):
    """Sum of the pushes' forces at t (w, N), contact.pushes.push_force."""
    f0, f1, f2 = 0.0, 0.0, 0.0
    for i in range(pushes.shape[0]):
        tau = t - pushes[i, 0]
        dur, rise = pushes[i, 1], pushes[i, 2]
        if tau < 0.0 or tau >= dur:
            p = 0.0
        elif rise == 0.0:
            p = 1.0
        else:
            edge = min(tau, dur - tau)
            p = 1.0 if edge >= rise else 0.5 * (1.0 - math.cos(math.pi * edge / rise))
        f0, f1, f2 = f0 + p * pushes[i, 3], f1 + p * pushes[i, 4], f2 + p * pushes[i, 5]
    return (f0, f1, f2)


@njit(**_JIT)
def _contact(s, fp, ip, x):
    """Compliant tip on the surface (D.3): writes delta and the tip; returns the force in w."""
    kind = ip[L.I_SURF]
    s[L.S_XT], s[L.S_XT + 1], s[L.S_XT + 2] = x
    s[L.S_DELTA] = 0.0
    s[L.S_FW] = s[L.S_FW + 1] = s[L.S_FW + 2] = 0.0
    if kind == 0:
        return (0.0, 0.0, 0.0)
    pt = _vec(fp, L.P_SPT)
    a = _vec(fp, L.P_SN)
    if kind == 1:
        n = a
        d = dot(sub(x, pt), n)
        closest = (x[0] - d * n[0], x[1] - d * n[1], x[2] - d * n[2])
    else:
        dd = sub(x, pt)
        h = dot(dd, a)
        foot = (pt[0] + h * a[0], pt[1] + h * a[1], pt[2] + h * a[2])
        r = sub(x, foot)
        rho = math.sqrt(dot(r, r))
        radius = fp[L.P_SRAD]
        if rho <= 1e-12 * radius:
            n = _vec(fp, L.P_SFB)
        else:
            n = (r[0] / rho, r[1] / rho, r[2] / rho)
        d = rho - radius
        closest = (foot[0] + radius * n[0], foot[1] + radius * n[1], foot[2] + radius * n[2])
    if d < 0.0:
        delta = -d
        s[L.S_DELTA] = delta
        s[L.S_XT], s[L.S_XT + 1], s[L.S_XT + 2] = closest
        k = fp[L.P_K] * delta
        f = (k * n[0], k * n[1], k * n[2])
        s[L.S_FW], s[L.S_FW + 1], s[L.S_FW + 2] = f
        return f
    return (0.0, 0.0, 0.0)


@njit(**_JIT)
def _sensor(s, fp, w, t, noise):
    """sensor_step: sample when due, exact m-sample filter, noise from the table, saturate."""
    for j in range(6):
        if not math.isfinite(w[j]):
            return  # rejected: the held reading stays, no noise drawn
    rate = fp[L.P_SRATE]
    k = math.floor(t * rate + 1e-6)
    if s[L.S_SKL] >= 0.0 and k <= s[L.S_SKL]:
        return  # held between samples
    t_sample = k / rate
    m = round((t_sample - s[L.S_STF]) * rate)
    i = int(s[L.S_SNI])
    T = fp[L.P_STC]
    a_m, gain = 1.0, 1.0
    if T > 0.0:
        if m != s[L.S_SM]:  # a^m and the noise gain depend on m alone: keep the last ones
            a = fp[L.P_SA]
            am = a**m
            s[L.S_SAM] = am
            s[L.S_SGAIN] = math.sqrt((1.0 - a) * (1.0 - am * am) / (1.0 + a))
            s[L.S_SM] = m
        a_m, gain = s[L.S_SAM], s[L.S_SGAIN]
    for sweep in range(2):  # first check that no axis overflows, then commit
        for j in range(6):
            n = noise[i, j] if i < noise.shape[0] else 0.0
            u = w[j] + fp[L.P_BIAS + j]
            if T > 0.0:
                y = a_m * s[L.S_SY + j] + (1.0 - a_m) * u + gain * fp[L.P_STD + j] * n
            else:
                y = u + fp[L.P_STD + j] * n
            if sweep == 0:
                if not math.isfinite(y):
                    return  # overflow: rejected, state (and the noise sequence) unchanged
                continue
            lim = fp[L.P_SLIM + j]
            s[L.S_SY + j] = y
            s[L.S_SOUT + j] = min(max(y, -lim), lim)
            s[L.S_SSAT + j] = 1.0 if abs(y) > lim else 0.0
    s[L.S_SNI] = i + 1
    s[L.S_STF] = t_sample
    s[L.S_SKL] = k


@njit(**_JIT)
def measure(s, fp, ip, pushes, noise, t, first):
    """Plant._measure at the state's q and pose, time t: contact, push, sensor, tau_E."""
    q = s[L.S_Q : L.S_Q + 6]
    R_bp, x_bp = fk_wrist(q, fp[L.P_L1], fp[L.P_L2])
    L3 = fp[L.P_L3]
    x_be = (R_bp[2] * L3 + x_bp[0], R_bp[5] * L3 + x_bp[1], R_bp[8] * L3 + x_bp[2])
    R_vb = _mat(fp, L.P_RVB)
    x_b_v = _vec(fp, L.P_XBV)
    sp, cp = math.sin(s[L.S_ETA + 2]), math.cos(s[L.S_ETA + 2])
    s[L.S_SPHI], s[L.S_CPHI] = sp, cp
    Rw = (sp, cp, 0.0, -cp, sp, 0.0, 0.0, 0.0, 1.0)  # R_wv (D.1)
    x_v = (s[L.S_ETA], s[L.S_ETA + 1], 0.0)
    R_wb = mm(Rw, R_vb)
    x_b_w = add(x_v, mv(Rw, x_b_v))
    x_rigid = add(x_b_w, mv(R_wb, x_be))
    x_p = add(x_b_w, mv(R_wb, x_bp))
    R_wp = mm(R_wb, R_bp)
    s[L.S_XR], s[L.S_XR + 1], s[L.S_XR + 2] = x_rigid
    force_w = _contact(s, fp, ip, x_rigid)
    push_w = _push(fp, pushes, t)
    s[L.S_PUSH], s[L.S_PUSH + 1], s[L.S_PUSH + 2] = push_w
    x_c = (s[L.S_XT], s[L.S_XT + 1], s[L.S_XT + 2])
    f_p = mtv(R_wp, add(force_w, push_w))
    m_p = cross(mtv(R_wp, sub(x_c, x_p)), f_p)
    w = (f_p[0], f_p[1], f_p[2], m_p[0], m_p[1], m_p[2])
    if first:  # sensor_init: at rest under the initial wrench
        for j in range(6):
            y = w[j] + fp[L.P_BIAS + j]
            lim = fp[L.P_SLIM + j]
            s[L.S_SY + j] = y
            s[L.S_SOUT + j] = min(max(y, -lim), lim)
            s[L.S_SSAT + j] = 1.0 if abs(y) > lim else 0.0
        s[L.S_STF] = t
        s[L.S_SKL] = -1.0
    _sensor(s, fp, w, t, noise)
    R_vp = mm(R_vb, R_bp)
    x_p_v = add(x_b_v, mv(R_vb, x_bp))
    o = L.S_SOUT
    f_v = mv(R_vp, (s[o], s[o + 1], s[o + 2]))
    m_v = add(cross(x_p_v, f_v), mv(R_vp, (s[o + 3], s[o + 4], s[o + 5])))
    e = L.S_TAUE6
    s[e], s[e + 1], s[e + 2] = f_v
    s[e + 3], s[e + 4], s[e + 5] = m_v


@njit(**_JIT)
def plant_step(s, fp, ip, pushes, noise, t_next):
    """Plant.step with the held u (s[S_U]) and tau (s[S_VTAU]) over dt, to time t_next."""
    dt = fp[L.P_DT]
    limited = False
    a = math.exp(-dt / fp[L.P_TJ]) if ip[L.I_JFO] else 0.0
    for j in range(6):
        u = s[L.S_U + j]
        qd = u + (s[L.S_QD + j] - u) * a if ip[L.I_JFO] else u
        qn = s[L.S_Q + j] + qd * dt
        qc = min(max(qn, fp[L.P_QMIN + j]), fp[L.P_QMAX + j])
        if qc != qn:
            limited = True
            qd = 0.0
        s[L.S_Q + j] = qc
        s[L.S_QD + j] = qd
    s[L.S_JLIM] = 1.0 if limited else 0.0
    e = L.S_TAUE6
    tau = (s[L.S_VTAU] + s[e], s[L.S_VTAU + 1] + s[e + 1], s[L.S_VTAU + 2] + s[e + 5])
    nu = _rk4_nu(fp, _vec(s, L.S_NU), tau, dt)
    s[L.S_NU], s[L.S_NU + 1], s[L.S_NU + 2] = nu
    sp, cp = s[L.S_SPHI], s[L.S_CPHI]  # R_wv of the heading now, from the last measure
    cmd = mv((sp, cp, 0.0, -cp, sp, 0.0, 0.0, 0.0, 1.0), nu)  # fig. 3.5
    _nomad_step(s, fp, cmd, dt)
    measure(s, fp, ip, pushes, noise, t_next, False)
