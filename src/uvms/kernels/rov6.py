"""The full 6-DOF ROV (thesis 3.1, Eq. 3.1-3.7; Fossen 2011), with an ocean current.

    M nu_r_dot + C(nu_r) nu_r + D(nu_r) nu_r + g(R_wv) = tau,   nu_r = nu - nu_c     (3.1)

Kernels (every 6-vector a tuple, order [linear; angular]; frame v, about its origin):

- ``restoring(veh, R_wv)``: g of (3.1), (3.6), (N, N m).
- ``coriolis_times(veh, nu)``: C(nu) nu of (3.4a) with the vehicle's total inertia M.
- ``damping_times(veh, nu)``: D(nu) nu = D_lin nu + diag(d_quad |nu|) nu, (3.5).
- ``nu_dot6(veh, nu, tau, R_wv, v_c_w)``: the body acceleration (m/s^2, rad/s^2).
- ``rk4_nu6(veh, nu, tau, R_wv, v_c_w, dt)``: one RK4 step of ``nu_dot6``; tau, R_wv, v_c_w held.
- ``pose_step(x_w, R_wv, nu, dt)``: the pose after dt at the body velocity nu held.

``veh`` is the record of :class:`uvms.vehicles.rov6.Rov6Params` (``uvms.kernels.records.record``):
``M``, ``M_inv``, ``D_lin`` (6, 6), ``d_quad`` (6,), ``W``, ``B`` (N), ``r_g``, ``r_b`` (3,) in v
(m), ``down_w`` (3,) gravity's direction in w. ``R_wv`` is a row-major 9-tuple (v into w).

Ocean current: ``v_c_w`` (3-tuple, m/s) is the water's velocity in w, irrotational and constant
(or slowly varying: held over a step). ``nu_c = (R_wv^T v_c_w; 0)``. For such a current the
rigid-body terms obey ``M_RB nu_dot + C_RB(nu) nu = M_RB nu_r_dot + C_RB(nu_r) nu_r``
(Fossen 2011, property 8.1), so the whole of (3.1) is written in the relative velocity nu_r,
damping included; the state stays the absolute nu, with ``nu_dot = nu_r_dot + nu_c_dot`` and
``nu_c_dot = (-omega x R_wv^T v_c_w; 0)``. With ``v_c_w = 0`` this is (3.1) as printed.
"""

from __future__ import annotations

import math

from uvms.kernels.jit import kernel
from uvms.kernels.linalg import add, cross, mm, mtv, mv, scale
from uvms.kernels.rotation import axis_rotation

__all__ = [
    "restoring",
    "coriolis_times",
    "damping_times",
    "nu_dot6",
    "rk4_nu6",
    "pose_step",
]


@kernel(inline=True)
def _row(A, i, x):
    """Row i of the 6x6 array A times the 6-tuple x."""
    return (
        A[i, 0] * x[0] + A[i, 1] * x[1] + A[i, 2] * x[2]
        + A[i, 3] * x[3] + A[i, 4] * x[4] + A[i, 5] * x[5]
    )  # fmt: skip


@kernel(inline=True)
def _mv6(A, x, diagonal):
    """A @ x of a 6x6 array and a 6-tuple; ``diagonal`` (A known diagonal, the record's flag)
    skips the zero terms, which add nothing: the same numbers, fewer operations."""
    if diagonal != 0.0:
        return (A[0, 0] * x[0], A[1, 1] * x[1], A[2, 2] * x[2], A[3, 3] * x[3],
                A[4, 4] * x[4], A[5, 5] * x[5])  # fmt: skip
    return (_row(A, 0, x), _row(A, 1, x), _row(A, 2, x), _row(A, 3, x), _row(A, 4, x),
            _row(A, 5, x))  # fmt: skip


@kernel
def restoring(veh, R_wv):
    """g(R_wv) of (3.1), (3.6): weight W at r_g, buoyancy B at r_b, on the left-hand side.

    ``down_v = R_wv^T down_w``, ``f_g = W down_v``, ``f_b = -B down_v``;
    ``g = -[f_g + f_b; r_g x f_g + r_b x f_b]`` (Fossen 2011, Eq. 4.5-4.6 with R instead of
    roll and pitch). Returns a 6-tuple (N, N m) in v.
    """
    d = mtv(R_wv, (veh.down_w[0], veh.down_w[1], veh.down_w[2]))
    f_g = scale(veh.W, d)
    f_b = scale(-veh.B, d)
    r_g = (veh.r_g[0], veh.r_g[1], veh.r_g[2])
    r_b = (veh.r_b[0], veh.r_b[1], veh.r_b[2])
    f = add(f_g, f_b)
    m = add(cross(r_g, f_g), cross(r_b, f_b))
    return (-f[0], -f[1], -f[2], -m[0], -m[1], -m[2])


@kernel
def coriolis_times(veh, nu):
    """C(nu) nu of (3.4a) for the total inertia M: with ``(a; b) = M nu`` (3 + 3),
    ``C(nu) nu = (omega x a; v x a + omega x b)``, v and omega the halves of nu. 6-tuple."""
    Mnu = _mv6(veh.M, nu, veh.M_diagonal)
    a = (Mnu[0], Mnu[1], Mnu[2])
    b = (Mnu[3], Mnu[4], Mnu[5])
    v = (nu[0], nu[1], nu[2])
    w = (nu[3], nu[4], nu[5])
    top = cross(w, a)
    bot = add(cross(v, a), cross(w, b))
    return (top[0], top[1], top[2], bot[0], bot[1], bot[2])


@kernel
def damping_times(veh, nu):
    """D(nu) nu = D_lin nu + diag(d_quad |nu|) nu, (3.5) (3.14 in 6 DOF). 6-tuple (N, N m)."""
    L = _mv6(veh.D_lin, nu, veh.D_diagonal)
    q = veh.d_quad
    return (
        L[0] + q[0] * abs(nu[0]) * nu[0], L[1] + q[1] * abs(nu[1]) * nu[1],
        L[2] + q[2] * abs(nu[2]) * nu[2], L[3] + q[3] * abs(nu[3]) * nu[3],
        L[4] + q[4] * abs(nu[4]) * nu[4], L[5] + q[5] * abs(nu[5]) * nu[5],
    )  # fmt: skip


@kernel(inline=True)
def _nu_dot_held(veh, nu, tau, g, v_c):
    """nu_dot of (3.1) with what is held over a step computed once: g the restoring forces
    g(R_wv) and v_c = R_wv^T v_c_w the current in v (both 3-/6-tuples, R_wv held)."""
    nu_r = (nu[0] - v_c[0], nu[1] - v_c[1], nu[2] - v_c[2], nu[3], nu[4], nu[5])
    c = coriolis_times(veh, nu_r)
    d = damping_times(veh, nu_r)
    rhs = (
        tau[0] - c[0] - d[0] - g[0], tau[1] - c[1] - d[1] - g[1], tau[2] - c[2] - d[2] - g[2],
        tau[3] - c[3] - d[3] - g[3], tau[4] - c[4] - d[4] - g[4], tau[5] - c[5] - d[5] - g[5],
    )  # fmt: skip
    a = _mv6(veh.M_inv, rhs, veh.M_diagonal)
    vc_dot = cross((nu[3], nu[4], nu[5]), v_c)  # nu_c_dot = -omega x v_c
    return (a[0] - vc_dot[0], a[1] - vc_dot[1], a[2] - vc_dot[2], a[3], a[4], a[5])


@kernel
def nu_dot6(veh, nu, tau, R_wv, v_c_w):
    """nu_dot (6-tuple, m/s^2, rad/s^2) of (3.1) in the relative velocity (module docstring).

    nu: body velocity (6-tuple, v). tau: force and torque in v about its origin (6-tuple, N,
    N m): thrust plus the contact term tau_E of (3.8). R_wv: 9-tuple. v_c_w: current in w.
    """
    return _nu_dot_held(veh, nu, tau, restoring(veh, R_wv), mtv(R_wv, v_c_w))


@kernel(inline=True)
def _axpy6(x, h, k):
    return (x[0] + h * k[0], x[1] + h * k[1], x[2] + h * k[2], x[3] + h * k[3],
            x[4] + h * k[4], x[5] + h * k[5])  # fmt: skip


@kernel
def rk4_nu6(veh, nu, tau, R_wv, v_c_w, dt):
    """nu after dt (s) by classical RK4 of :func:`nu_dot6`; tau, R_wv and v_c_w held."""
    h = 0.5 * dt
    g, v_c = restoring(veh, R_wv), mtv(R_wv, v_c_w)  # held over the step with R_wv
    k1 = _nu_dot_held(veh, nu, tau, g, v_c)
    k2 = _nu_dot_held(veh, _axpy6(nu, h, k1), tau, g, v_c)
    k3 = _nu_dot_held(veh, _axpy6(nu, h, k2), tau, g, v_c)
    k4 = _nu_dot_held(veh, _axpy6(nu, dt, k3), tau, g, v_c)
    w = dt / 6.0
    return (
        nu[0] + w * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        nu[1] + w * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        nu[2] + w * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
        nu[3] + w * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]),
        nu[4] + w * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]),
        nu[5] + w * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5]),
    )


@kernel
def pose_step(x_w, R_wv, nu, dt):
    """(x_w', R_wv') after dt (s) at the body velocity nu held (the kinematics of 2.20, 2.21).

    The body screw ``(v, omega)`` held over dt is integrated exactly:
    ``R' = R Rot(omega/|omega|, |omega| dt)`` and ``x' = x + R V(omega dt) v dt``, with
    ``V(phi) = I + (1 - cos t)/t^2 S(phi) + (t - sin t)/t^3 S(phi)^2``, t = |phi| (the SE(3)
    exponential). x_w: 3-tuple (m); R_wv: 9-tuple; nu: 6-tuple in v. Stays a rotation to
    rounding (no drift of the attitude's orthogonality beyond 1e-15 per step).
    """
    v = (nu[0], nu[1], nu[2])
    p = (nu[3] * dt, nu[4] * dt, nu[5] * dt)
    t = math.sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2])
    R_d = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    if t < 1e-4:  # V's coefficients by their series (cancellation below); error < 1e-17
        a1, a2 = 0.5 - t * t / 24.0, 1.0 / 6.0 - t * t / 120.0
        if t > 0.0:
            R_d = axis_rotation((p[0] / t, p[1] / t, p[2] / t), math.cos(t), math.sin(t))
    else:
        a1 = (1.0 - math.cos(t)) / (t * t)
        a2 = (t - math.sin(t)) / (t * t * t)
        R_d = axis_rotation((p[0] / t, p[1] / t, p[2] / t), math.cos(t), math.sin(t))
    pv = cross(p, v)
    ppv = cross(p, pv)
    Vv = (v[0] + a1 * pv[0] + a2 * ppv[0], v[1] + a1 * pv[1] + a2 * ppv[1],
          v[2] + a1 * pv[2] + a2 * ppv[2])  # fmt: skip
    x_new = add(x_w, scale(dt, mv(R_wv, Vv)))
    return x_new, mm(R_wv, R_d)
