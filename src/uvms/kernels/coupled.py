"""Joint rates from task velocities: damped least squares, the coupled (4.23) and decoupled
(4.32)+(4.43) laws.

The arm's joints have a fast inner velocity loop, so the command u is q_dot (4.22). The
task-space inputs are in the arm base frame b: ``v_e_b`` the tool-tip velocity wanted (m/s)
and ``omega_p_b`` the wrist's (= the tool's) angular velocity relative to the base (rad/s),
``b_omega_p = R_bw (omega_cmd - w_omega_v)`` (4.16), :func:`wrist_angular_velocity`.

Near a singularity the inverse is damped (variable damping, Nakamura and Hanafusa 1986;
Chiaverini 1997): with ``s`` the smallest singular value of A, a plain solve while
``s >= sigma_min`` (or ``sigma_min = 0``), else ``x = A^T (A A^T + lambda^2 I)^-1 b`` with
``lambda^2 = lambda_max^2 (1 - (s / sigma_min)^2)``, continuous at the threshold. The general
m x n form (:func:`dls_solve`) uses an SVD and allocates (the coupled law is not the thesis's
hot path); the decoupled law uses the allocation-free 3x3 kernels of
:mod:`uvms.kernels.linalg`.
"""

from __future__ import annotations

import math

import numpy as np

from uvms.kernels.jit import kernel
from uvms.kernels.linalg import cross, det3, dls3_s, mm, mtv, mv, singular_extremes, skew, sub

__all__ = [
    "singular_values",
    "condition_number",
    "dls_solve",
    "dls_solve_svd",
    "wrist_angular_velocity",
    "coupled_law",
    "spherical_tool_jacobian",
    "decoupled_law",
    "decoupled_law_s",
]


@kernel
def singular_values(A):
    """Singular values of A ((m, n) float64 array), descending: a new (min(m, n),) array."""
    return np.linalg.svd(np.ascontiguousarray(A), full_matrices=False)[1]


@kernel
def condition_number(s):
    """``s[0] / s[-1]`` of descending singular values s ((k,) array); inf when s[-1] = 0."""
    lo = s[s.size - 1]
    return s[0] / lo if lo > 0.0 else math.inf


@kernel
def dls_solve_svd(U, s, Vt, b, sigma_min, lambda_max):
    """``(x, damped)``: :func:`dls_solve` from A's thin SVD ``A = U diag(s) Vt``.

    U: (m, k), s: (k,) descending, Vt: (k, n), k = min(m, n); b: (m,). Unit of sigma_min and
    lambda_max: that of A (m/rad for a position Jacobian). In the SVD basis the damped
    solution is ``x = sum_i s_i / (s_i^2 + lambda^2) (u_i . b) v_i``; undamped (lambda = 0)
    this is ``A^+ b``, A's inverse for a square A. x is a new (n,) array, all NaN when A is
    singular and undamped (s_min = lambda = 0: the caller stops).
    """
    k = s.size
    n = Vt.shape[1]
    s_min = s[k - 1]
    damped = sigma_min != 0.0 and s_min < sigma_min
    lam2 = 0.0
    if damped:
        r = s_min / sigma_min
        lam2 = lambda_max * lambda_max * (1.0 - r * r)
    x = np.zeros(n)
    if not (s_min > 0.0 or lam2 > 0.0):  # singular, nothing to damp it: no solution
        x[:] = math.nan
        return x, damped
    for i in range(k):
        c = 0.0
        for j in range(U.shape[0]):
            c += U[j, i] * b[j]  # u_i . b
        w = c / s[i] if lam2 == 0.0 else s[i] * c / (s[i] * s[i] + lam2)
        for j in range(n):
            x[j] += w * Vt[i, j]
    return x, damped


@kernel
def dls_solve(A, b, sigma_min, lambda_max):
    """``(x, damped, cond)``: damped least squares for ``A x = b``, A any (m, n) array.

    A: (m, n) float64, b: (m,) float64. Plain (minimum-norm least-squares) solve ``x = A^+ b``
    (A^-1 b for a square A) while the smallest of A's min(m, n) singular values
    ``s >= sigma_min`` or sigma_min = 0; below it ``x = A^T (A A^T + lambda^2 I)^-1 b``,
    ``lambda^2 = lambda_max^2 (1 - (s / sigma_min)^2)``: continuous at the threshold,
    lambda_max at s = 0. cond: sigma_max / sigma_min of A (inf when singular, NaN when A is
    not finite). x: a new (n,) array; non-finite for a singular A solved without damping, or
    a non-finite A.
    """
    if not np.all(np.isfinite(A)):  # the SVD would raise: report instead
        return np.full(A.shape[1], math.nan), False, math.nan
    U, s, Vt = np.linalg.svd(np.ascontiguousarray(A), full_matrices=False)
    x, damped = dls_solve_svd(U, s, Vt, b, sigma_min, lambda_max)
    return x, damped, condition_number(s)


@kernel
def wrist_angular_velocity(R_wb, omega_cmd_w, omega_v_w):
    """``b_omega_p = R_bw (omega_cmd - w_omega_v)`` (4.16): 3-tuple, rad/s, base frame b.

    R_wb: base rotation in w (9-tuple); omega_cmd_w: the tool's angular velocity wanted, from
    (4.43) (rad/s, w); omega_v_w: the vehicle's angular velocity (rad/s, w).
    """
    return mtv(R_wb, sub(omega_cmd_w, omega_v_w))  # (4.16)


@kernel
def coupled_law(J, v_e_b, omega_p_b, sigma_min, lambda_max):
    """Coupled law (4.23): ``(u, damped, cond)`` with ``u = J^+ [v_e_b; omega_p_b]``.

    J: (6, n) geometric Jacobian of the tool tip e in the base frame b, rows [linear;
    angular] (m/rad, then 1). v_e_b: tool velocity wanted (m/s, 3-tuple, b), already
    holding the feed-forwards and the PID output of (4.23), (6.11); omega_p_b: angular
    velocity wanted relative to the base (rad/s, 3-tuple, b), (4.16). sigma_min, lambda_max:
    the damping of :func:`dls_solve` (unit of J). u: (n,) joint rates (rad/s), a new array;
    cond: J's condition number (1).
    """
    b = np.empty(6)
    b[0], b[1], b[2] = v_e_b
    b[3], b[4], b[5] = omega_p_b
    return dls_solve(J, b, sigma_min, lambda_max)  # (4.23)


@kernel
def _msub(A, B):
    """A - B of two 3x3 matrices (9-tuples)."""
    return (
        A[0] - B[0], A[1] - B[1], A[2] - B[2],
        A[3] - B[3], A[4] - B[4], A[5] - B[5],
        A[6] - B[6], A[7] - B[7], A[8] - B[8],
    )  # fmt: skip


@kernel
def spherical_tool_jacobian(out, J11, J21, J22, r_b):
    """The (6, 6) tool-tip Jacobian in b of a spherical-wrist arm, written to ``out``; returns it.

    ``[[J11 - S(r_b) J21, -S(r_b) J22], [J21, J22]]``: the wrist Jacobian
    ``[[J11, 0], [J21, J22]]`` (2.17, 4.28; blocks as 9-tuples, m/rad and 1) moved from the
    wrist centre to the tip by ``r_b`` (wrist centre to tip, m, b), (2.18). out: a (6, 6)
    float64 array; for :func:`coupled_law` on an arm given by its wrist blocks.
    """
    S = skew(r_b)
    _put_block(out, 0, 0, _msub(J11, mm(S, J21)))  # (2.18): v_e = v_p + omega x r
    _put_block(out, 0, 3, _msub((0.0,) * 9, mm(S, J22)))  # = v_p - S(r) omega
    _put_block(out, 3, 0, J21)
    _put_block(out, 3, 3, J22)
    return out


@kernel
def _put_block(out, r, c, M):
    """out[r:r+3, c:c+3] = M (a 9-tuple, indexed statically: it may mix ints and floats)."""
    out[r, c], out[r, c + 1], out[r, c + 2] = M[0], M[1], M[2]
    out[r + 1, c], out[r + 1, c + 1], out[r + 1, c + 2] = M[3], M[4], M[5]
    out[r + 2, c], out[r + 2, c + 1], out[r + 2, c + 2] = M[6], M[7], M[8]


@kernel
def _dls3_checked(A, b, s, sigma_min, lambda_max):
    """``(x, damped, singular)`` of :func:`uvms.kernels.linalg.dls3_s`, with an exactly singular
    A (det A = 0) that nothing damps (a plain solve, or lambda_max = 0) answered by NaN rates
    and singular = True instead of a division by a zero pivot."""
    undamped = sigma_min == 0.0 or s >= sigma_min or lambda_max == 0.0
    if undamped and det3(A) == 0.0:
        return (math.nan, math.nan, math.nan), sigma_min != 0.0 and s < sigma_min, True
    x, damped = dls3_s(A, b, s, sigma_min, lambda_max)
    return x, damped, False


@kernel
def decoupled_law_s(
    J11, J21, J22, v_e_b, omega_p_b, r_b, s11, s22,
    sigma_min, lambda_max, sigma_min_wrist, lambda_max_wrist,
):  # fmt: skip
    """:func:`decoupled_law` with the smallest singular values s11 of J11 and s22 of J22
    already known (the tick's shared kinematics): ``(u_p, u_o, damped, singular)``, singular
    True when an exactly singular block was left undamped (then the rates are NaN).
    Allocation-free."""
    x_dot_ffe = cross(omega_p_b, r_b)  # (4.32) b_x_dot_ffe = b_omega_p x b_(R_bp p_x_e)
    u_p, d_p, sing_p = _dls3_checked(J11, sub(v_e_b, x_dot_ffe), s11, sigma_min, lambda_max)
    u_o, d_o, sing_o = _dls3_checked(
        J22, sub(omega_p_b, mv(J21, u_p)), s22, sigma_min_wrist, lambda_max_wrist
    )  # (4.43), (4.37): u_o = J22^-1 (b_omega_p - J21 u_p)
    return u_p, u_o, d_p or d_o, sing_p or sing_o


@kernel
def decoupled_law(
    J11, J21, J22, v_e_b, omega_p_b, r_b, sigma_min, lambda_max, sigma_min_wrist, lambda_max_wrist
):
    """Decoupled law of a spherical wrist, (4.32) then (4.43): ``(u_p, u_o, damped, cond)``.

    J11 (m/rad), J21, J22 (1): blocks of the wrist Jacobian ``[[J11, 0], [J21, J22]]`` in b
    (2.17, 4.28), 9-tuples. v_e_b: tool-tip velocity wanted (m/s, b); omega_p_b: the wrist's
    angular velocity wanted relative to b (rad/s), (4.16); r_b: wrist centre to tool tip,
    ``R_bp p_x_e`` (m, b). sigma_min, lambda_max: damping of J11 (m/rad); sigma_min_wrist,
    lambda_max_wrist: of J22 (1). Returns the arm and wrist joint rates u_p, u_o (rad/s,
    3-tuples), whether either solve was damped, and ``max(cond J11, cond J22)`` (inf when
    singular; an exactly singular block left undamped gives NaN rates and cond = inf).
    omega_p_b is known before u_p (docs/errata.md item 9), so the wrist-rotation
    feed-forward x_dot_ffe is exact. Allocation-free.
    """
    lo11, hi11 = singular_extremes(J11)
    lo22, hi22 = singular_extremes(J22)
    u_p, u_o, damped, singular = decoupled_law_s(
        J11, J21, J22, v_e_b, omega_p_b, r_b, lo11, lo22,
        sigma_min, lambda_max, sigma_min_wrist, lambda_max_wrist,
    )  # fmt: skip
    if singular:
        return u_p, u_o, damped, math.inf
    cond11 = hi11 / lo11 if lo11 > 0.0 else math.inf
    cond22 = hi22 / lo22 if lo22 > 0.0 else math.inf
    return u_p, u_o, damped, max(cond11, cond22)
