"""The task, the arm and the vehicle controllers of :mod:`uvms.control` as numba kernels.

Same equations as the Python controllers, for the options the compiled engine supports:
the decoupled law (4.32) with the open-loop wrist (6.4.1) and the hybrid position/force
loop (6.11) in the wrist or world frame, with or without the velocity feed-forward of (6.1);
the vehicle's reference (4.48)-(4.50), hysteresis (6.5), force alignment (4.51)-(4.57) and
PID (6.7). The PIDs of (6.6) have no output limits here (the controllers build theirs with
none). State lives in ``s``; every kernel is allocation-free.
"""

from __future__ import annotations

import math

from numba import njit

from uvms.kernels.linalg import (
    add,
    cond3,
    cross,
    det3,
    dls3,
    dls3_s,
    mm,
    mtm,
    mtv,
    mv,
    singular_extremes,
    skew,
    sub,
)
from uvms.kernels.zebra import fk_wrist, jacobian_wrist, quaternion_error, wrist_ik
from uvms.sim.compiled import layout as L
from uvms.sim.compiled.plant import R_wv, _mat, _vec

__all__ = ["task_reference", "force_reference", "arm_step", "vehicle_step", "manipulability"]

_JIT = {"cache": True, "nogil": True}


@njit(**_JIT)
def _wrap(a):
    """Angle wrapped to [-pi, pi) (control.kinematic.wrap_angle)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


@njit(**_JIT)
def _ramp(t, r, v):
    return v * (t / 2 - r / (2 * math.pi) * math.sin(math.pi * t / r)), v * (
        1 - math.cos(math.pi * t / r)
    ) / 2


@njit(**_JIT)
def _timing(fp, ip, t):
    """(s, s_dot) of tasks.Timing."""
    t0 = fp[L.P_TT0]
    T = fp[L.P_TT1] - t0
    tau = (t - t0) / T
    if tau <= 0.0:
        return 0.0, 0.0
    if tau >= 1.0:
        return 1.0, 0.0
    prof = ip[L.I_PROF]
    if prof == 0:
        return tau - math.sin(2 * math.pi * tau) / (2 * math.pi), (
            1 - math.cos(2 * math.pi * tau)
        ) / T
    if prof == 1:
        return tau**3 * (10 - 15 * tau + 6 * tau**2), 30 * tau**2 * (1 - tau) ** 2 / T
    tt, r = t - t0, fp[L.P_TRAMP]
    v = 1.0 / (T - r)
    if r == 0.0:
        return tt * v, v
    if tt < r:
        return _ramp(tt, r, v)
    if tt <= T - r:
        return v * (tt - r / 2), v
    s_end, s_dot = _ramp(T - tt, r, v)
    return 1.0 - s_end, s_dot


@njit(**_JIT)
def task_reference(fp, ip, t):
    """(x_w, x_dot_w, R_we, omega_w) of the task at t (tasks.HoldTask, LineTask, CircleTask)."""
    x0 = _vec(fp, L.P_X0)
    R0 = _mat(fp, L.P_R0)
    kind = ip[L.I_TASK]
    zero = (0.0, 0.0, 0.0)
    if kind == 0:
        return x0, zero, R0, zero
    s, s_dot = _timing(fp, ip, t)
    if kind == 1:
        d = _vec(fp, L.P_DISP)
        x = (x0[0] + s * d[0], x0[1] + s * d[1], x0[2] + s * d[2])
        return x, (s_dot * d[0], s_dot * d[1], s_dot * d[2]), R0, zero
    ang = fp[L.P_CANG]
    alpha, alpha_dot = ang * s, ang * s_dot
    a = _vec(fp, L.P_CAX)
    c = _vec(fp, L.P_CPT)
    K = skew(a)
    KK = mm(K, K)
    sa, ca = math.sin(alpha), 1 - math.cos(alpha)
    R = (
        1.0 + sa * K[0] + ca * KK[0], sa * K[1] + ca * KK[1], sa * K[2] + ca * KK[2],
        sa * K[3] + ca * KK[3], 1.0 + sa * K[4] + ca * KK[4], sa * K[5] + ca * KK[5],
        sa * K[6] + ca * KK[6], sa * K[7] + ca * KK[7], 1.0 + sa * K[8] + ca * KK[8],
    )  # fmt: skip
    x = add(c, mv(R, sub(x0, c)))
    omega = (alpha_dot * a[0], alpha_dot * a[1], alpha_dot * a[2])
    return x, cross(omega, sub(x, c)), mm(R, R0), omega


@njit(**_JIT)
def force_reference(fp, t):
    """(f_d, f_d_dot) of tasks.force_reference (N, N/s)."""
    F, ramp = fp[L.P_FN], fp[L.P_FRAMP]
    if ramp <= 0.0 or t >= ramp:
        return F, 0.0
    if t <= 0.0:
        return 0.0, 0.0
    x = math.pi * t / ramp
    return F * (1 - math.cos(x)) / 2, F * math.pi * math.sin(x) / (2 * ramp)


@njit(**_JIT)
def _pid(s, o, fp, kp, ki, kd, e, dt):
    """One step of the PID (6.6) with state at s[o:o+7]; returns u (3-tuple)."""
    first = s[o + 6] == 0.0
    u0 = u1 = u2 = 0.0
    for i in range(3):
        e_dot = 0.0 if first else (e[i] - s[o + 3 + i]) / dt
        integral = s[o + i] + e[i] * dt
        u = fp[kp + i] * (e[i] + fp[kd + i] * e_dot + fp[ki + i] * integral)
        s[o + i] = integral
        s[o + 3 + i] = e[i]
        if i == 0:
            u0 = u
        elif i == 1:
            u1 = u
        else:
            u2 = u
    s[o + 6] = 1.0
    return (u0, u1, u2)


@njit(**_JIT)
def manipulability(q, fp):
    """|det J_p| of the wrist position Jacobian (6.3), m^3."""
    J11, _, _ = jacobian_wrist(q, fp[L.P_L1], fp[L.P_L2])
    return abs(det3(J11))


@njit(**_JIT)
def _wrist_command(fp, R_bp_d, qp0, qp1, qp2, q, J22, R_bp):
    """ArmController._wrist_command: (u_o, reachable)."""
    T = fp[L.P_AT]
    lo, hi = L.P_QMIN + 3, L.P_QMAX + 3
    ok, a, b, c = wrist_ik(
        R_bp_d, qp0, qp1, qp2, q[3], q[4], q[5],
        fp[lo], fp[lo + 1], fp[lo + 2], fp[hi], fp[hi + 1], fp[hi + 2],
    )  # fmt: skip
    if ok:
        return ((a - q[3]) / T, (b - q[4]) / T, (c - q[5]) / T), True
    e = quaternion_error(R_bp, R_bp_d)
    u_o, _ = dls3(J22, (e[0] / T, e[1] / T, e[2] / T), fp[L.P_DLSW_S], fp[L.P_DLSW_L])
    return u_o, False


@njit(**_JIT)
def arm_step(s, fp, ip, ref_x, ref_xd, ref_R, f_d, f_d_dot):
    """ArmController.step: writes u to s[S_U] and a fault to s[S_FAULT].

    Returns (e_x_r, e_f_z, ori_err, dls, limited, cond, speed_scale, |det J_p|). The protections are
    those of the Python controller: a measured force above arm.force_limit_n, a condition
    number at arm.cond_stop, a singular Jacobian solved without damping (seen here as a
    non-finite command with an infinite condition number), a non-finite task velocity or
    command latch a fault (u = 0); above arm.cond_slow the command is slowed. A non-finite
    sensor frame is replaced by the last good one (s[S_HELD] says so), a fault after more
    than arm.sensor_max_bad_frames in a row.
    """
    # the frame gate: a non-finite sensor frame is replaced by the last good one, a fault
    # after more than arm.sensor_max_bad_frames in a row
    finite = True
    for j in range(6):
        finite &= math.isfinite(s[L.S_SOUT + j])
    held = not finite
    if finite:
        s[L.S_NBAD] = 0.0
        for j in range(6):
            s[L.S_WGOOD + j] = s[L.S_SOUT + j]
    else:
        s[L.S_NBAD] += 1.0
        if s[L.S_NBAD] > fp[L.P_MAXBAD] and s[L.S_FAULT] == 0.0:
            s[L.S_FAULT] = 2.0
            s[L.S_FAULT_VAL] = s[L.S_NBAD]
    s[L.S_HELD] = 1.0 if held else 0.0
    o = L.S_WGOOD
    f_norm = math.sqrt(s[o] * s[o] + s[o + 1] * s[o + 1] + s[o + 2] * s[o + 2])
    if f_norm > fp[L.P_FLIM] and s[L.S_FAULT] == 0.0:
        s[L.S_FAULT] = 1.0
        s[L.S_FAULT_VAL] = f_norm
    q = s[L.S_Q : L.S_Q + 6]
    x, y, phi = s[L.S_ETA], s[L.S_ETA + 1], s[L.S_ETA + 2]
    Rw = R_wv(phi)
    R_vb = _mat(fp, L.P_RVB)
    R_wb = mm(Rw, R_vb)
    x_v_w = (x, y, 0.0)
    R_bp, x_bp = fk_wrist(q, fp[L.P_L1], fp[L.P_L2])
    L3 = fp[L.P_L3]
    x_be = (R_bp[2] * L3 + x_bp[0], R_bp[5] * L3 + x_bp[1], R_bp[8] * L3 + x_bp[2])
    R_be = R_bp
    x_e_w = add(x_v_w, mv(Rw, add(_vec(fp, L.P_XBV), mv(R_vb, x_be))))
    R_we = mm(R_wb, R_be)
    R_wp = mm(R_wb, R_bp)
    omega_v = (0.0, 0.0, s[L.S_ETAD + 2])
    x_dot_ffv = add((s[L.S_ETAD], s[L.S_ETAD + 1], 0.0), cross(omega_v, sub(x_e_w, x_v_w)))

    if ip[L.I_FRAME] == 0:
        R_wr = R_wp
    else:
        R_wr = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    e_x_r = mtv(R_wr, sub(ref_x, x_e_w))
    f_r = mtv(R_wr, mv(R_wp, (s[o], s[o + 1], s[o + 2])))
    e_f_r = (0.0 - f_r[0], 0.0 - f_r[1], -f_d - f_r[2])
    T = fp[L.P_AT]
    v_x = _pid(s, L.S_PIDX, fp, L.P_KPX, L.P_KIX, L.P_KDX, e_x_r, T)
    v_f = _pid(s, L.S_PIDF, fp, L.P_KPF, L.P_KIF, L.P_KDF, e_f_r, T)
    if ip[L.I_VFF]:
        v_x = add(v_x, mtv(R_wr, ref_xd))
        v_f = (v_f[0] + 0.0, v_f[1] + 0.0, v_f[2] + f_d_dot / fp[L.P_K])
    sg = _vec(fp, L.P_SEL)
    v_r = (
        sg[0] * v_f[0] + (1.0 - sg[0]) * v_x[0],
        sg[1] * v_f[1] + (1.0 - sg[1]) * v_x[1],
        sg[2] * v_f[2] + (1.0 - sg[2]) * v_x[2],
    )
    v_e_b = mtv(R_wb, sub(mv(R_wr, v_r), x_dot_ffv))
    if not (math.isfinite(v_e_b[0]) and math.isfinite(v_e_b[1]) and math.isfinite(v_e_b[2])):
        _stop(s, 4, 0.0)  # a diverging loop (or state)
        return e_x_r, e_f_r[2], math.nan, False, False, math.nan, 0.0, manipulability(q, fp)

    J11, J21, J22 = jacobian_wrist(q, fp[L.P_L1], fp[L.P_L2])
    r_b = sub(x_be, x_bp)
    # open-loop wrist (6.4.1): wrist joints to the IK of R_bp^d at the next tick's arm joints
    R_bp_d = mm(mtm(R_wb, ref_R), mtm(R_be, R_bp))
    S_r = skew(r_b)
    SJ21 = mm(S_r, J21)
    A = (
        J11[0] - SJ21[0], J11[1] - SJ21[1], J11[2] - SJ21[2],
        J11[3] - SJ21[3], J11[4] - SJ21[4], J11[5] - SJ21[5],
        J11[6] - SJ21[6], J11[7] - SJ21[7], J11[8] - SJ21[8],
    )  # fmt: skip
    s_lo, s_hi = singular_extremes(A)
    cond = max(s_hi / s_lo if s_lo > 0 else math.inf, cond3(J22))
    w_manip = abs(det3(J11))
    SJ22 = mm(S_r, J22)
    qp0, qp1, qp2 = q[0], q[1], q[2]
    wrist_limited = False
    d = False
    u_p = (0.0, 0.0, 0.0)
    u_o = (0.0, 0.0, 0.0)
    for _ in range(2):
        u_o, reachable = _wrist_command(fp, R_bp_d, qp0, qp1, qp2, q, J22, R_bp)
        wrist_limited |= not reachable
        u_p, d = dls3_s(A, add(v_e_b, mv(SJ22, u_o)), s_lo, fp[L.P_DLS_S], fp[L.P_DLS_L])
        qp0, qp1, qp2 = q[0] + u_p[0] * T, q[1] + u_p[1] * T, q[2] + u_p[2] * T
    dls = d
    tr_ = 0.0
    for i in range(3):  # trace(R_we^T R_we^d)
        tr_ += R_we[i] * ref_R[i] + R_we[3 + i] * ref_R[3 + i] + R_we[6 + i] * ref_R[6 + i]
    ori = math.acos(min(1.0, max(-1.0, (tr_ - 1.0) / 2.0)))
    u = (u_p[0], u_p[1], u_p[2], u_o[0], u_o[1], u_o[2])
    finite = True
    for j in range(6):
        finite &= math.isfinite(u[j])
    if not finite and cond == math.inf:  # an exactly singular Jacobian, no damping
        _stop(s, 6, 0.0)
        return e_x_r, e_f_r[2], ori, dls, True, math.inf, 0.0, w_manip
    if not finite:
        _stop(s, 5, 0.0)
        return e_x_r, e_f_r[2], ori, dls, False, cond, 0.0, w_manip
    # condition_scale: 1 up to cond_slow, linear down to min_scale at cond_stop, then 0
    c_slow, c_stop = fp[L.P_CSLOW], fp[L.P_CSTOP]
    if cond <= c_slow:
        scale = 1.0
    elif not cond < c_stop:
        scale = 0.0
    else:
        scale = 1.0 - (1.0 - fp[L.P_CMIN]) * (cond - c_slow) / (c_stop - c_slow)
    if scale == 0.0:
        _stop(s, 3, cond)
    if s[L.S_FAULT] != 0.0:
        for j in range(6):
            s[L.S_U + j] = 0.0
        return e_x_r, e_f_r[2], ori, dls, True, cond, scale, w_manip
    # limit_joint_rates(q, u scale, qd_max scale): speed limits slowed alike, direction kept,
    # then the position limits
    sp = math.inf
    for j in range(6):
        a = abs(u[j] * scale)
        if a > 0:
            sp = min(sp, fp[L.P_QDMAX + j] * scale / max(a, 1e-300))
    limited = sp < 1.0
    for j in range(6):
        uj = u[j] * scale
        if limited:
            uj = uj * sp
        lim = fp[L.P_QDMAX + j] * scale
        uj = min(max(uj, -lim), lim)
        qn = q[j] + uj * T
        if qn > fp[L.P_QMAX + j]:
            limited = True
            uj = max(0.0, (fp[L.P_QMAX + j] - q[j]) / T)
        elif qn < fp[L.P_QMIN + j]:
            limited = True
            uj = min(0.0, (fp[L.P_QMIN + j] - q[j]) / T)
        s[L.S_U + j] = uj
    limited |= wrist_limited
    return e_x_r, e_f_r[2], ori, dls, limited, cond, scale, w_manip


@njit(**_JIT)
def _stop(s, code, value):
    """Latch an arm fault (the first one is kept) and command zero rates."""
    if s[L.S_FAULT] == 0.0:
        s[L.S_FAULT] = code
        s[L.S_FAULT_VAL] = value
    for j in range(6):
        s[L.S_U + j] = 0.0


@njit(**_JIT)
def vehicle_step(s, fp, ip, ref_x, ref_R):
    """VehicleController.step: writes tau, eta_ref, mu, moving (and the heading unwrap)."""
    eta0, eta1, eta2 = s[L.S_ETA], s[L.S_ETA + 1], s[L.S_ETA + 2]
    if s[L.S_PHIP_SET] == 0.0:
        s[L.S_PHIP] = eta2
        s[L.S_PHIP_SET] = 1.0
    R_vb = _mat(fp, L.P_RVB)
    # reference (4.48)-(4.50)
    Rs = mm(mm(ref_R, _tr(_mat(fp, L.P_RBES))), _tr(R_vb))
    phi = _wrap(math.atan2(Rs[3], Rs[0]) + math.pi / 2)
    phi = s[L.S_PHIP] + _wrap(phi - s[L.S_PHIP])
    s[L.S_PHIP] = phi
    off = add(_vec(fp, L.P_XBV), mv(R_vb, _vec(fp, L.P_XEBS)))
    xv = sub(ref_x, mv(R_wv(phi), off))
    xr0, xr1 = xv[0], xv[1]
    q = s[L.S_Q : L.S_Q + 6]
    if ip[L.I_HYST]:  # (6.5)
        w = manipulability(q, fp)
        moving = s[L.S_MOVING] != 0.0
        if moving and w > fp[L.P_WHI] * fp[L.P_WSTAR]:
            moving = False
        elif not moving and w < fp[L.P_WLO] * fp[L.P_WSTAR]:
            moving = True
        s[L.S_MOVING] = 1.0 if moving else 0.0
        if not moving:
            xr0, xr1 = eta0, eta1
    R_bp, _ = fk_wrist(q, fp[L.P_L1], fp[L.P_L2])
    o = L.S_SOUT
    f_v = mv(mm(R_vb, R_bp), (s[o], s[o + 1], s[o + 2]))
    mu_raw = 0.0
    if ip[L.I_ALIGN] and math.hypot(f_v[0], f_v[1]) >= fp[L.P_ATHR]:  # (4.54)
        phi_f = math.atan2(f_v[0], -f_v[1])
        mu_raw = _wrap(eta2 + phi_f - phi)
    if ip[L.I_ALIGN]:
        a = fp[L.P_AFILT]
        s[L.S_MU] = a * s[L.S_MU] + (1.0 - a) * mu_raw  # H(s) (6.6)
    ref2 = phi + s[L.S_MU]
    s[L.S_VREF], s[L.S_VREF + 1], s[L.S_VREF + 2] = xr0, xr1, ref2
    e0, e1, e2 = xr0 - eta0, xr1 - eta1, _wrap(ref2 - eta2)
    sp, cp = math.sin(eta2), math.cos(eta2)
    e_v = (sp * e0 + (-cp) * e1, cp * e0 + sp * e1, e2)  # (4.59)
    tau = _pid(s, L.S_PIDV, fp, L.P_KPV, L.P_KIV, L.P_KDV, e_v, fp[L.P_VT])  # (6.7)
    s[L.S_VTAU], s[L.S_VTAU + 1], s[L.S_VTAU + 2] = tau


@njit(**_JIT)
def _tr(A):
    return (A[0], A[3], A[6], A[1], A[4], A[7], A[2], A[5], A[8])
