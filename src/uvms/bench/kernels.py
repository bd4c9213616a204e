"""Compiled loops timed by the benchmarks: they call the library's kernels, they restate none.

``kin_tool`` computes what the per-call kinematics benchmark asks of every implementation:
the tool pose ``T_be``, the 6x6 geometric tool Jacobian in b (Eq. 2.15-2.18) and the
manipulability ``|det J_p|`` (6.3), from the closed form of appendix D
(:mod:`uvms.kernels.zebra`), writing into caller-owned arrays (no allocation). ``rov_loop``
repeats the vehicle's RK4 step :func:`uvms.kernels.rov6.rk4_nu6` (3.1; the thesis's reduced
model restricted to the plane) in a compiled loop.
"""

from __future__ import annotations

from uvms.kernels.jit import kernel
from uvms.kernels.linalg import det3, mm, mv, skew
from uvms.kernels.rov6 import rk4_nu6
from uvms.kernels.zebra import fk_wrist, jacobian_wrist

__all__ = ["kin_tool", "kin_loop", "rov_loop"]


@kernel
def kin_tool(q, L1, L2, L3, T, J):
    """Tool pose into T (4, 4), tool Jacobian in b into J (6, 6); returns |det J_p| (m^3).

    q: (6,) joint angles (rad); L1, L2, L3: link lengths (m, appendix D).
    """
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


@kernel
def kin_loop(qs, L1, L2, L3, T, J):
    """kin_tool over the rows of qs (n, 6); returns a checksum (keeps the work alive)."""
    acc = 0.0
    for k in range(qs.shape[0]):
        acc += kin_tool(qs[k], L1, L2, L3, T, J) + T[0, 3] + J[0, 0]
    return acc


@kernel
def rov_loop(rov, nu0, tau, dt, n):
    """n RK4 steps of the vehicle (3.1) from nu0 under tau (6-tuples, v frame) over dt (s),
    level, no current; returns nu. rov: the record of the model
    (:func:`uvms.vehicles.model.vehicle_model`)."""
    nu = nu0
    for _ in range(n):
        nu = rk4_nu6(rov, nu, tau, (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
                     (0.0, 0.0, 0.0), dt)  # fmt: skip
    return nu
