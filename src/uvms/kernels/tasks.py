"""The tasks: timing profiles s(t), the hold / line / circle references, the force reference.

Kernels:

- ``timing(timing, t)``: (s, s_dot) of the path parameter, s in [0, 1] (1/s for s_dot).
  timing: the record of :class:`uvms.scenarios.schema.TimingSpec` (t_start_s, t_end_s,
  profile index 0 cycloidal, 1 quintic, 2 trapezoid, ramp_s).
- ``ramp(t, r, v)``: (s, s_dot) of a raised-cosine speed ramp of length r to speed v.
- ``task_reference(task, x0, R0, c, a, angle, t)``: (x_w, x_dot_w, R_we, omega_w) at t of
  the task (record of :class:`TaskSpec`; kind 0 hold, 1 line, 2 circle): x0 (w, m) and R0
  (9-tuple) the start pose of the tool; for the circle c the axis point, a the unit axis
  (w), angle the signed total angle (rad, ccw positive about a).
- ``force_reference(force_n, ramp_s, t)``: (f_d N, f_d_dot N/s): a raised-cosine rise from 0
  to force_n over ramp_s, then constant.
"""

from __future__ import annotations

import math

from uvms.kernels.jit import kernel
from uvms.kernels.linalg import add, cross, mm, mv, skew, sub
from uvms.kernels.records import codes
from uvms.scenarios.schema import TaskSpec, TimingSpec

__all__ = ["HOLD", "LINE", "CIRCLE", "timing", "ramp", "task_reference", "force_reference"]

HOLD, LINE, CIRCLE = codes(TaskSpec, "kind", "hold", "line", "circle")
CYCLOIDAL, QUINTIC, TRAPEZOID = codes(
    TimingSpec, "profile", "cycloidal", "quintic", "trapezoid"
)


@kernel
def ramp(t, r, v):
    """(s, s_dot) at t of a raised-cosine ramp of length r (s) up to speed v (1/s)."""
    return v * (t / 2 - r / (2 * math.pi) * math.sin(math.pi * t / r)), v * (
        1 - math.cos(math.pi * t / r)
    ) / 2


@kernel
def timing(timing, t):
    """(s, s_dot) of the timing profile at t."""
    t0 = timing.t_start_s
    T = timing.t_end_s - t0  # > 0 (TimingSpec checks it)
    tau = (t - t0) / T
    if tau <= 0.0:
        return 0.0, 0.0
    if tau >= 1.0:
        return 1.0, 0.0
    prof = timing.profile
    if prof == CYCLOIDAL:
        return tau - math.sin(2 * math.pi * tau) / (2 * math.pi), (
            1 - math.cos(2 * math.pi * tau)
        ) / T
    if prof == QUINTIC:
        return tau**3 * (10 - 15 * tau + 6 * tau**2), 30 * tau**2 * (1 - tau) ** 2 / T
    tt, r = t - t0, timing.ramp_s
    v = 1.0 / (T - r)  # 2 r <= T (TimingSpec checks it)
    if r == 0.0:
        return tt * v, v
    if tt < r:
        return ramp(tt, r, v)
    if tt <= T - r:
        return v * (tt - r / 2), v
    s_end, s_dot = ramp(T - tt, r, v)
    return 1.0 - s_end, s_dot


@kernel
def task_reference(task, x0, R0, c, a, angle, t):
    """(x_w, x_dot_w, R_we, omega_w) of the task at t."""
    kind = task.kind
    zero = (0.0, 0.0, 0.0)
    if kind == HOLD:
        return x0, zero, R0, zero
    s, s_dot = timing(task.timing, t)
    if kind == LINE:
        d = task.displacement_m
        x = (x0[0] + s * d[0], x0[1] + s * d[1], x0[2] + s * d[2])
        return x, (s_dot * d[0], s_dot * d[1], s_dot * d[2]), R0, zero
    alpha, alpha_dot = angle * s, angle * s_dot
    K = skew(a)
    KK = mm(K, K)
    sa, ca = math.sin(alpha), 1 - math.cos(alpha)
    R = (  # Rodrigues: rotation by alpha about a
        1.0 + sa * K[0] + ca * KK[0], sa * K[1] + ca * KK[1], sa * K[2] + ca * KK[2],
        sa * K[3] + ca * KK[3], 1.0 + sa * K[4] + ca * KK[4], sa * K[5] + ca * KK[5],
        sa * K[6] + ca * KK[6], sa * K[7] + ca * KK[7], 1.0 + sa * K[8] + ca * KK[8],
    )  # fmt: skip
    x = add(c, mv(R, sub(x0, c)))
    omega = (alpha_dot * a[0], alpha_dot * a[1], alpha_dot * a[2])
    return x, cross(omega, sub(x, c)), mm(R, R0), omega


@kernel
def force_reference(force_n, ramp_s, t):
    """(f_d, f_d_dot) at t (N, N/s)."""
    F, r = force_n, ramp_s
    if r <= 0.0 or t >= r:
        return F, 0.0
    if t <= 0.0:
        return 0.0, 0.0
    x = math.pi * t / r
    return F * (1 - math.cos(x)) / 2, F * math.pi * math.sin(x) / (2 * r)
