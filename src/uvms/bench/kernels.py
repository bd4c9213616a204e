"""Compiled kernels timed by the benchmarks (numba, cached): kinematics and one ROV step.

``kin_tool`` computes what the per-call kinematics benchmark asks of every implementation:
the tool pose ``T_be``, the 6x6 geometric tool Jacobian in b (Eq. 2.15-2.18) and the
manipulability ``|det J_p|`` (6.3), from the closed form of appendix D
(:mod:`uvms.kernels.zebra`), writing into caller-owned arrays (no allocation).
"""

from __future__ import annotations

from numba import njit

from uvms.kernels.linalg import det3, mm, mv, skew
from uvms.kernels.zebra import fk_wrist, jacobian_wrist
from uvms.sim.compiled import layout as L
from uvms.sim.compiled.plant import _rk4_nu

__all__ = ["kin_tool", "kin_loop", "rov_loop"]

_JIT = {"cache": True, "nogil": True}


@njit(**_JIT)
def kin_tool(q, L1, L2, L3, T, J):
    """Tool pose into T (4, 4), tool Jacobian into J (6, 6); returns |det J_p| (m^3)."""
    R, x = fk_wrist(q, L1, L2)
    for i in range(3):
        for j in range(3):
            T[i, j] = R[3 * i + j]
        T[i, 3] = R[3 * i + 2] * L3 + x[i]
        T[3, i] = 0.0
    T[3, 3] = 1.0
    J11, J21, J22 = jacobian_wrist(q, L1, L2)
    r = mv(R, (0.0, 0.0, L3))  # wrist centre to tool tip, in b
    S = skew(r)
    A = mm(S, J21)
    B = mm(S, J22)
    for i in range(3):
        for j in range(3):
            J[i, j] = J11[3 * i + j] - A[3 * i + j]  # (2.18): v_e = v_p + omega x r
            J[i, 3 + j] = -B[3 * i + j]
            J[3 + i, j] = J21[3 * i + j]
            J[3 + i, 3 + j] = J22[3 * i + j]
    return abs(det3(J11))


@njit(**_JIT)
def kin_loop(qs, L1, L2, L3, T, J):
    """kin_tool over the rows of qs (n, 6); returns a checksum (keeps the work alive)."""
    acc = 0.0
    for k in range(qs.shape[0]):
        acc += kin_tool(qs[k], L1, L2, L3, T, J) + T[0, 3] + J[0, 0]
    return acc


@njit(**_JIT)
def rov_loop(fp, nu0, tau, dt, n):
    """n RK4 steps of the 3-DOF ROV (3.8) from nu0 under tau (3-tuples); returns nu."""
    nu = nu0
    for _ in range(n):
        nu = _rk4_nu(fp, nu, tau, dt)
    return nu


def rov_params_array(m, d_lin, d_quad):
    """A parameter array with the ROV's numbers at the compiled engine's offsets."""
    import numpy as np

    fp = np.zeros(L.N_FLOAT)
    fp[L.P_M : L.P_M + 3] = m
    fp[L.P_DLIN : L.P_DLIN + 3] = d_lin
    fp[L.P_DQUAD : L.P_DQUAD + 3] = d_quad
    return fp
