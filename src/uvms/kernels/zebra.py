"""The Zebra-Zero's closed-form kinematics (appendix D) as allocation-free numba kernels.

The same equations as :mod:`uvms.arms.zebra_zero`: the chain ``T_bp = T01 T12 T23 T36`` of
(D.3), the tool on the wrist z axis at ``L3`` (D.8), the wrist Jacobian blocks J11 (the
corrected D.7), J21, J22 (the joint axes in b) and the spherical-wrist inverse kinematics of
section 6.4.1. q is read from an array ``q`` (6,) rad; matrices are row-major 9-tuples.
"""

from __future__ import annotations

import math

from uvms.kernels.jit import kernel
from uvms.kernels.linalg import mm, mv
from uvms.kernels.rotation import is_rotation

__all__ = [
    "link_frames",
    "fk_wrist",
    "R03",
    "jacobian_wrist",
    "wrist_ik",
]


@kernel(inline=True)
def link_frames(q, L1, L2):
    """The frames of the chain (D.3) in b: (R01, R02, x02, R03, x03, R36).

    q: (6,) rad; L1, L2 (m). Rotations are 9-tuples, x02 the elbow (origin of frame 2) and
    x03 the wrist centre (origin of frame 3, = b_x_p of D.5), m. R36 is the wrist's rotation
    in frame 3, so ``R_bp = R03 R36``.
    """
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    c2, s2 = math.cos(q[1]), math.sin(q[1])
    c3, s3 = math.cos(q[2]), math.sin(q[2])
    c4, s4 = math.cos(q[3]), math.sin(q[3])
    c5, s5 = math.cos(q[4]), math.sin(q[4])
    c6, s6 = math.cos(q[5]), math.sin(q[5])
    R01 = (c1, 0.0, s1, s1, 0.0, -c1, 0.0, 1.0, 0.0)
    R12 = (c2, -s2, 0.0, s2, c2, 0.0, 0.0, 0.0, 1.0)
    x12 = (L1 * c2, L1 * s2, 0.0)
    R23 = (-s3, -c3, 0.0, c3, -s3, 0.0, 0.0, 0.0, 1.0)
    x23 = (-L2 * s3, L2 * c3, 0.0)
    R36 = (
        s5 * c6, -s5 * s6, c5,
        -(c4 * c5 * c6 - s4 * s6), c4 * c5 * s6 + s4 * c6, c4 * s5,
        -(s4 * c5 * c6 + c4 * s6), s4 * c5 * s6 - c4 * c6, s4 * s5,
    )  # fmt: skip
    R02 = mm(R01, R12)
    x02 = mv(R01, x12)
    R03_ = mm(R02, R23)
    d = mv(R02, x23)
    x03 = (d[0] + x02[0], d[1] + x02[1], d[2] + x02[2])
    return R01, R02, x02, R03_, x03, R36


@kernel
def fk_wrist(q, L1, L2):
    """(R_bp, b_x_p): wrist rotation (9-tuple) and centre (m) in b, Eq. (D.3)-(D.5)."""
    _, _, _, R03_, x03, R36 = link_frames(q, L1, L2)
    return mm(R03_, R36), x03


@kernel
def R03(q0, q1, q2):
    """Rotation of frame 3 into b, closed form of R01 R12 R23 (D.3)."""
    c1, s1 = math.cos(q0), math.sin(q0)
    c23, s23 = math.cos(q1 + q2), math.sin(q1 + q2)
    return (-c1 * s23, -c1 * c23, s1, -s1 * s23, -s1 * c23, -c1, c23, -s23, 0.0)


@kernel
def jacobian_wrist(q, L1, L2):
    """(J11, J21, J22) of the wrist Jacobian ``[[J11, 0], [J21, J22]]`` in b (Eq. 2.17, 4.28).

    J11 (m/rad) is the corrected (D.7) (docs/errata.md item 12: column 2, rows 1 and 2);
    J21, J22 hold the joint axes z0..z5 in b as columns.
    """
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    c2, s2 = math.cos(q[1]), math.sin(q[1])
    c23, s23 = math.cos(q[1] + q[2]), math.sin(q[1] + q[2])
    reach = L1 * c2 - L2 * s23
    height = L1 * s2 + L2 * c23
    J11 = (
        -s1 * reach, -c1 * height, -L2 * c1 * c23,
        c1 * reach, -s1 * height, -L2 * s1 * c23,
        0.0, reach, -L2 * s23,
    )  # fmt: skip
    z12 = (math.sin(q[0]), -math.cos(q[0]), 0.0)
    J21 = (0.0, z12[0], z12[0], 0.0, z12[1], z12[1], 1.0, z12[2], z12[2])
    R = R03(q[0], q[1], q[2])
    c4, s4 = math.cos(q[3]), math.sin(q[3])
    c5, s5 = math.cos(q[4]), math.sin(q[4])
    z3 = mv(R, (1.0, 0.0, 0.0))
    z4 = mv(R, (0.0, -s4, c4))
    z5 = mv(R, (c5, c4 * s5, s4 * s5))
    J22 = (z3[0], z4[0], z5[0], z3[1], z4[1], z5[1], z3[2], z4[2], z5[2])
    return J11, J21, J22


@kernel
def wrist_ik(R_bp, q0, q1, q2, p4, p5, p6, lo4, lo5, lo6, hi4, hi5, hi6):
    """(ok, q4, q5, q6) of :func:`uvms.arms.zebra_zero.wrist_ik` (rad).

    R_bp: desired wrist rotation in b (9-tuple); q0..q2 the arm joints; p4..p6 the previous
    wrist joints; lo, hi the wrist limits. ok is False where the Python function raises (no
    solution within the limits, or R_bp not a rotation).
    """
    if not is_rotation(R_bp):
        return False, 0.0, 0.0, 0.0
    Qt = (0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0)  # Q^T (Q: frame 3 to the Z-Y-Z wrist, D.3)
    Rz_pi_t = (-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0)
    R = R03(q0, q1, q2)
    M = mm(mm(mm(Qt, (R[0], R[3], R[6], R[1], R[4], R[7], R[2], R[5], R[8])), R_bp), Rz_pi_t)
    s5 = math.hypot(M[2], M[5])
    n_cand = 0
    a4, a5, a6, b4, b5, b6 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    if s5 > 1e-12:
        a5 = math.atan2(s5, M[8])
        a4 = math.atan2(M[5], M[2])
        a6 = math.atan2(M[7], -M[6])
        b4, b5, b6 = a4 + math.pi, -a5, a6 + math.pi
        n_cand = 2
    elif M[8] > 0.0:
        a4 = min(max(p4, lo4), hi4)
        a5 = 0.0
        a6 = math.atan2(M[3], M[0]) - a4
        n_cand = 1
    tol = 1e-12
    best_d = math.inf
    r4, r5, r6 = 0.0, 0.0, 0.0
    found = False
    two_pi = 2 * math.pi
    for c in range(n_cand):
        c4, c5, c6 = (a4, a5, a6) if c == 0 else (b4, b5, b6)
        if not (c5 >= lo5 - tol and c5 <= hi5 + tol):
            continue
        for k4 in range(-2, 3):
            x4 = c4 + two_pi * k4
            if not (x4 >= lo4 - tol and x4 <= hi4 + tol):
                continue
            for k6 in range(-2, 3):
                x6 = c6 + two_pi * k6
                if x6 >= lo6 - tol and x6 <= hi6 + tol:
                    e4, e5, e6 = x4 - p4, c5 - p5, x6 - p6
                    dist = math.sqrt(e4 * e4 + e5 * e5 + e6 * e6)
                    if dist < best_d:
                        best_d = dist
                        r4 = min(max(x4, lo4), hi4)
                        r5 = min(max(c5, lo5), hi5)
                        r6 = min(max(x6, lo6), hi6)
                        found = True
    return found, r4, r5, r6
