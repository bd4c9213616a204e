"""Any serial chain's kinematics (thesis chapter 2) as allocation-free numba kernels.

The chain is given by arrays that :class:`uvms.arms.chain_params.ChainParams` derives from each
joint's placement (the fixed transform ``[P_R, P_t]`` from the frame of joint i - 1 after its
motion, b for i = 0, to joint i's frame at q_i = 0) and its unit axis ``a`` in its own frame:

- ``links`` (n, 3, 3, 3): ``[P_R, P_R S(a), P_R S(a)^2]`` for a revolute joint, so that the
  link's rotation is ``P_R Rot(a, q) = links[i, 0] + sin q links[i, 1] + (1 - cos q)
  links[i, 2]`` (Rodrigues, Eq. 2.3); ``[P_R, 0, 0]`` for a prismatic joint.
- ``offsets`` (n, 2, 3): ``P_t`` (m), and ``P_R a``, the joint's axis in the previous frame.
- ``ends`` (2, 4, 4): the wrist link p in the frame of joint ``wrist_joint``, the tool tip e
  in the last joint's frame (translations in m).
- ``kinds`` (n,) int: :data:`REVOLUTE` (q_i in rad) or :data:`PRISMATIC` (q_i in m, a
  translation ``q_i a``).
- ``wrist_joint``: the joint whose frame carries the wrist link (-1: the base b).

The pose is the product of the link transforms (Eq. 2.8-2.10); the geometric Jacobian of a
point x has the columns ``[z_i x (x - o_i); z_i]`` for a revolute joint and ``[z_i; 0]`` for a
prismatic one, with z_i, o_i the joint's axis and origin in b (Eq. 2.15, 2.16). Rows are
[linear (m/s); angular (rad/s)] per unit joint rate. Matrices are row-major 9-tuples,
vectors 3-tuples (:mod:`uvms.kernels.linalg`). The joint loop has no branch on the joint
kind: the kind enters as the factor 0 or 1 of the slide.
"""

from __future__ import annotations

import math

from uvms.kernels.jit import kernel
from uvms.kernels.linalg import add, cross, mm, mmt, mtm, mtv, mv, scale, solve3, sub
from uvms.kernels.rotation import is_rotation, rotation_log

__all__ = [
    "REVOLUTE",
    "PRISMATIC",
    "chain_fk",
    "chain_jacobian",
    "wrist_blocks",
    "chain_wrist_ik",
]

REVOLUTE = 0
PRISMATIC = 1

_IK_MAX_ITER = 100
_IK_TOL = 1e-12  # rad, rotation angle of R_bp_d R_bp(q)^T at convergence
_IK_STEP_TOL = 1e-7  # rad: a Newton step this short leaves an error of order its square
_IK_MAX_STEP = 0.5  # rad, the largest Newton step (keeps far starts on the nearest branch)
_IK_LIMIT_TOL = 1e-12  # rad, as uvms.kernels.zebra.wrist_ik


@kernel(inline=True)
def _end(R, p, ends, k):
    """The frame ``T [R_k, p_k]`` of the fixed transform ``ends[k]`` after T = (R, p) (2.10)."""
    E = ends
    R_k = (
        E[k, 0, 0], E[k, 0, 1], E[k, 0, 2], E[k, 1, 0], E[k, 1, 1], E[k, 1, 2],
        E[k, 2, 0], E[k, 2, 1], E[k, 2, 2],
    )  # fmt: skip
    return mm(R, R_k), add(p, mv(R, (E[k, 0, 3], E[k, 1, 3], E[k, 2, 3])))


@kernel(inline=True)
def _link_rotation(links, i, c, s):
    """``P_R Rot(a, q)`` of link i (9-tuple) from cos q, sin q (Eq. 2.3, see the module)."""
    L = links
    k = 1.0 - c
    return (
        L[i, 0, 0, 0] + s * L[i, 1, 0, 0] + k * L[i, 2, 0, 0],
        L[i, 0, 0, 1] + s * L[i, 1, 0, 1] + k * L[i, 2, 0, 1],
        L[i, 0, 0, 2] + s * L[i, 1, 0, 2] + k * L[i, 2, 0, 2],
        L[i, 0, 1, 0] + s * L[i, 1, 1, 0] + k * L[i, 2, 1, 0],
        L[i, 0, 1, 1] + s * L[i, 1, 1, 1] + k * L[i, 2, 1, 1],
        L[i, 0, 1, 2] + s * L[i, 1, 1, 2] + k * L[i, 2, 1, 2],
        L[i, 0, 2, 0] + s * L[i, 1, 2, 0] + k * L[i, 2, 2, 0],
        L[i, 0, 2, 1] + s * L[i, 1, 2, 1] + k * L[i, 2, 2, 1],
        L[i, 0, 2, 2] + s * L[i, 1, 2, 2] + k * L[i, 2, 2, 2],
    )


@kernel(inline=True)
def _joint_step(R, p, links, offsets, kinds, i, q_i):
    """One link of the chain (Eq. 2.8, 2.9): from joint i - 1's frame (R, p) in b to joint i's.

    Returns (R', p', z_i, o_i): joint i's frame after its motion q_i (rad or m), and its axis
    (unit) and origin (m) in b, the two entries of its Jacobian column (Eq. 2.16).
    """
    o = add(p, mv(R, (offsets[i, 0, 0], offsets[i, 0, 1], offsets[i, 0, 2])))
    z = mv(R, (offsets[i, 1, 0], offsets[i, 1, 1], offsets[i, 1, 2]))
    R_next = mm(R, _link_rotation(links, i, math.cos(q_i), math.sin(q_i)))
    return R_next, add(o, scale(kinds[i] * q_i, z)), z, o  # slide q_i a if prismatic


@kernel(inline=True)
def chain_fk(q, links, offsets, ends, kinds, wrist_joint):
    """(R_bp, b_x_p, R_be, b_x_e): wrist and tool-tip poses in the base frame b (Eq. 2.10).

    q: (n,) joint positions (rad / m). Rotations are 9-tuples, positions 3-tuples (m). See the
    module docstring for the chain arrays.
    """
    n = kinds.shape[0]
    R = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    p = (0.0, 0.0, 0.0)
    R_w, p_w = R, p
    for i in range(n):
        R, p, z, o = _joint_step(R, p, links, offsets, kinds, i, q[i])
        if i == wrist_joint:
            R_w, p_w = R, p
    R_bp, x_p = _end(R_w, p_w, ends, 0)
    R_be, x_e = _end(R, p, ends, 1)
    return R_bp, x_p, R_be, x_e


@kernel(inline=True)
def _column(z, o, x, slide):
    """(linear, angular) Jacobian column of a joint with axis z at o for the point x (2.16).

    slide: 0 for a revolute joint ``[z x (x - o); z]``, 1 for a prismatic one ``[z; 0]``.
    """
    turn = 1.0 - slide
    return add(scale(turn, cross(z, sub(x, o))), scale(slide, z)), scale(turn, z)


@kernel(inline=True)
def chain_jacobian(q, links, offsets, ends, kinds, wrist_joint, J_p, J_e):
    """Geometric Jacobians of the wrist p and the tool tip e in b, and the poses (Eq. 2.15-2.16).

    q: (n,) (rad / m). Writes ``J_p`` and ``J_e`` (6, n) in place, rows [linear (m/s); angular
    (rad/s)] per unit joint rate, all in b; the columns of joints after ``wrist_joint`` are
    zero in J_p. Returns (R_bp, b_x_p, R_be, b_x_e) as :func:`chain_fk` (one pass for both).
    J_e's storage holds each joint's origin and axis between the two passes: nothing allocates.
    """
    n = kinds.shape[0]
    R = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    p = (0.0, 0.0, 0.0)
    R_w, p_w = R, p
    for i in range(n):
        R, p, z, o = _joint_step(R, p, links, offsets, kinds, i, q[i])
        if i == wrist_joint:
            R_w, p_w = R, p
        for r in range(3):
            J_e[r, i] = o[r]
            J_e[3 + r, i] = z[r]
    R_bp, x_p = _end(R_w, p_w, ends, 0)
    R_be, x_e = _end(R, p, ends, 1)
    for i in range(n):
        o = (J_e[0, i], J_e[1, i], J_e[2, i])
        z = (J_e[3, i], J_e[4, i], J_e[5, i])
        slide = 1.0 * kinds[i]
        lin, ang = _column(z, o, x_e, slide)
        on_wrist = 1.0 if i <= wrist_joint else 0.0
        lin_p, ang_p = _column(z, o, x_p, slide)
        for r in range(3):
            J_e[r, i] = lin[r]
            J_e[3 + r, i] = ang[r]
            J_p[r, i] = on_wrist * lin_p[r]
            J_p[3 + r, i] = on_wrist * ang_p[r]
    return R_bp, x_p, R_be, x_e


@kernel(inline=True)
def wrist_blocks(J_p):
    """(J11, J21, J22) of a 6-joint wrist Jacobian ``[[J11, J12], [J21, J22]]`` (Eq. 2.17, 4.28).

    J_p: (6, 6) from :func:`chain_jacobian`. J11 (m/rad): wrist-point velocity per arm joint
    rate; J21, J22: angular velocity per arm / wrist joint rate; 9-tuples in b, as
    :func:`uvms.kernels.zebra.jacobian_wrist`. J12 is zero for a spherical wrist (the wrist
    point on the last three axes), which :class:`uvms.arms.chain_params.ChainParams` checks.
    """
    J11 = (
        J_p[0, 0], J_p[0, 1], J_p[0, 2], J_p[1, 0], J_p[1, 1], J_p[1, 2],
        J_p[2, 0], J_p[2, 1], J_p[2, 2],
    )  # fmt: skip
    J21 = (
        J_p[3, 0], J_p[3, 1], J_p[3, 2], J_p[4, 0], J_p[4, 1], J_p[4, 2],
        J_p[5, 0], J_p[5, 1], J_p[5, 2],
    )  # fmt: skip
    J22 = (
        J_p[3, 3], J_p[3, 4], J_p[3, 5], J_p[4, 3], J_p[4, 4], J_p[4, 5],
        J_p[5, 3], J_p[5, 4], J_p[5, 5],
    )  # fmt: skip
    return J11, J21, J22


@kernel(inline=True)
def _wrist_rotation(links, offsets, w0, w1, w2):
    """(R_a6, J22_a) for the wrist joints (w0, w1, w2) (rad) of an n-joint chain.

    Frame a: joint n - 4's frame after its motion. R_a6 (9-tuple): the last joint's frame in a
    after the three wrist motions; J22_a: their axes in a, the columns of J22 (Eq. 2.16)
    written in a. The last three joints are revolute.
    """
    n = links.shape[0]
    z0 = (offsets[n - 3, 1, 0], offsets[n - 3, 1, 1], offsets[n - 3, 1, 2])
    R = _link_rotation(links, n - 3, math.cos(w0), math.sin(w0))
    z1 = mv(R, (offsets[n - 2, 1, 0], offsets[n - 2, 1, 1], offsets[n - 2, 1, 2]))
    R = mm(R, _link_rotation(links, n - 2, math.cos(w1), math.sin(w1)))
    z2 = mv(R, (offsets[n - 1, 1, 0], offsets[n - 1, 1, 1], offsets[n - 1, 1, 2]))
    R = mm(R, _link_rotation(links, n - 1, math.cos(w2), math.sin(w2)))
    return R, (z0[0], z1[0], z2[0], z0[1], z1[1], z2[1], z0[2], z1[2], z2[2])


@kernel(inline=True)
def _rotation_error(R_err):
    """A 3-vector e (rad) that vanishes with the rotation R_err, with de = omega dt at e = 0.

    ``vee(R_err - R_err^T) / 2 = sin(theta) k`` while theta < pi / 2 (cheap, exact at the
    root), else :func:`rotation_log` ``theta k``.
    """
    if R_err[0] + R_err[4] + R_err[8] > 1.0:
        return (
            0.5 * (R_err[7] - R_err[5]),
            0.5 * (R_err[2] - R_err[6]),
            0.5 * (R_err[3] - R_err[1]),
        )
    return rotation_log(R_err)


@kernel(inline=True)
def _into_limits(x, prev, lo, hi):
    """x + 2 pi k (k in -2..2) within [lo, hi] (a tolerance of 1e-12) closest to prev.

    Returns (ok, value clipped into [lo, hi]); ok is False when no shift fits.
    """
    best = 0.0
    best_d = math.inf
    for k in range(-2, 3):
        y = x + 2.0 * math.pi * k
        if y >= lo - _IK_LIMIT_TOL and y <= hi + _IK_LIMIT_TOL and abs(y - prev) < best_d:
            best_d = abs(y - prev)
            best = min(max(y, lo), hi)
    return best_d < math.inf, best


@kernel(inline=True)
def _newton_wrist(R_a6_d, links, offsets, w0, w1, w2):
    """(converged, w0, w1, w2): damped Newton on the wrist joints from (w0, w1, w2) (rad).

    R_a6_d: the last joint frame's rotation wanted, in frame a (:func:`_wrist_rotation`;
    ``R_a^T R_bp_d R_6p^T``). Solves ``e(R_a6_d R_a6(w)^T) = 0`` (:func:`_rotation_error`,
    in a: the error in b rotated by R_a^T, the same Newton steps) with the Jacobian J22_a:
    ``dw = J22^T (J22 J22^T + lambda^2 I)^-1 e``, ``lambda^2 = max(1e-4 min(|e|, 1), 1e-12)``
    (finite at the wrist singularity, where J22 loses rank; quadratic Newton as e -> 0),
    steps at most 0.5 rad. Converged once |e| <= 1e-12 rad, or once the step is at most
    1e-7 rad with |e| <= 1e-6 rad: Newton's remainder is of the order of the step squared
    (about 1e-14 rad), so that step ends the iteration without a check of its own (one
    evaluation fewer per call in the loop); the step taken at convergence polishes the result.
    """
    for _ in range(_IK_MAX_ITER):
        R, J22 = _wrist_rotation(links, offsets, w0, w1, w2)
        e = _rotation_error(mmt(R_a6_d, R))  # R_a6_d = Rot(e) R_a6
        err = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
        if not math.isfinite(err):
            return False, w0, w1, w2
        lam2 = max(1e-4 * min(err, 1.0), 1e-12)  # G stays positive definite when rounded
        G = mmt(J22, J22)
        G = (G[0] + lam2, G[1], G[2], G[3], G[4] + lam2, G[5], G[6], G[7], G[8] + lam2)
        dw = mtv(J22, solve3(G, e))
        norm = math.sqrt(dw[0] * dw[0] + dw[1] * dw[1] + dw[2] * dw[2])
        if not math.isfinite(norm):
            return False, w0, w1, w2
        f = _IK_MAX_STEP / norm if norm > _IK_MAX_STEP else 1.0
        w0, w1, w2 = w0 + f * dw[0], w1 + f * dw[1], w2 + f * dw[2]
        if err <= _IK_TOL or (norm <= _IK_STEP_TOL and err <= 1e-6):
            return True, w0, w1, w2
    return False, w0, w1, w2


@kernel(inline=True)
def _wrist_candidate(found, w0, w1, w2, p4, p5, p6, q_min, q_max, n):
    """(ok, distance to the start (rad), q4, q5, q6) of a Newton result put into the limits."""
    if not found:
        return False, math.inf, 0.0, 0.0, 0.0
    ok4, r4 = _into_limits(w0, p4, q_min[n - 3], q_max[n - 3])
    ok5, r5 = _into_limits(w1, p5, q_min[n - 2], q_max[n - 2])
    ok6, r6 = _into_limits(w2, p6, q_min[n - 1], q_max[n - 1])
    if not (ok4 and ok5 and ok6):
        return False, math.inf, 0.0, 0.0, 0.0
    d = math.sqrt((r4 - p4) ** 2 + (r5 - p5) ** 2 + (r6 - p6) ** 2)
    return True, d, r4, r5, r6


@kernel
def chain_wrist_ik(
    R_bp_d, q_arm, q_wrist_prev, q_min, q_max, links, offsets, ends, kinds, wrist_joint
):
    """(ok, q4, q5, q6): spherical-wrist joints giving the wrist rotation R_bp_d (6.4.1).

    Numeric counterpart of :func:`uvms.kernels.zebra.wrist_ik` for a chain whose last three
    joints are revolute and carry the wrist link (``wrist_joint == n - 1``). R_bp_d: desired
    rotation of p in b (9-tuple). q_arm: the first n - 3 joints (an (n,) q may be given: only
    those are read). q_wrist_prev: the previous wrist joints (3 entries, rad). q_min, q_max:
    (n,) joint limits (rad); the last three are read.

    Newton (:func:`_newton_wrist`) from the previous joints converges to the nearest
    solution; each joint is shifted by 2 pi into its limits (nearest the start) and clipped.
    When that moves it by more than pi / 2 (a limit is in the way), Newton also runs from the
    other branch ``(p4 + pi, -p5, p6 + pi)`` and the solution closer to the start is taken:
    the choice of :func:`uvms.kernels.zebra.wrist_ik` (closest within the limits) for a Z-Y-Z
    wrist away from its singularity. ok is False (q4..q6 then the start) when the chain has no
    such wrist, R_bp_d is not a rotation, or no converged solution (|e| <= 1e-12 rad within
    100 iterations) lies within the limits.
    """
    n = kinds.shape[0]
    p4, p5, p6 = q_wrist_prev[0], q_wrist_prev[1], q_wrist_prev[2]
    if n < 3 or wrist_joint != n - 1 or not is_rotation(R_bp_d):
        return False, p4, p5, p6
    for i in range(n - 3, n):
        if kinds[i] != REVOLUTE:
            return False, p4, p5, p6
    R = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    p = (0.0, 0.0, 0.0)
    for i in range(n - 3):
        R, p, z, o = _joint_step(R, p, links, offsets, kinds, i, q_arm[i])
    E = ends  # R_a6_d = R_a^T R_bp_d R_6p^T, R_6p the wrist link in the last joint's frame
    R_6p = (
        E[0, 0, 0], E[0, 0, 1], E[0, 0, 2], E[0, 1, 0], E[0, 1, 1], E[0, 1, 2],
        E[0, 2, 0], E[0, 2, 1], E[0, 2, 2],
    )  # fmt: skip
    R_a6_d = mmt(mtm(R, R_bp_d), R_6p)
    found, w0, w1, w2 = _newton_wrist(R_a6_d, links, offsets, p4, p5, p6)
    ok, d, r4, r5, r6 = _wrist_candidate(found, w0, w1, w2, p4, p5, p6, q_min, q_max, n)
    if ok and d <= 0.5 * math.pi:
        return True, r4, r5, r6
    found, w0, w1, w2 = _newton_wrist(R_a6_d, links, offsets, p4 + math.pi, -p5, p6 + math.pi)
    ok_b, d_b, b4, b5, b6 = _wrist_candidate(found, w0, w1, w2, p4, p5, p6, q_min, q_max, n)
    if ok_b and d_b < d:
        return True, b4, b5, b6
    if ok:
        return True, r4, r5, r6
    return False, p4, p5, p6
