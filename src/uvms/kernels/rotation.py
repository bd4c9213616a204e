"""Rotations and unit quaternions: the ground floor of the kernels (appendices B, C, D.1).

Every kernel that turns a heading, an axis and angle, RPY angles or a quaternion into a rotation,
or back, takes it from here; nothing above restates these formulas (the arm modules
:mod:`uvms.kernels.zebra` and :mod:`uvms.kernels.chain`, the vehicle models, the controllers,
and the NumPy API :mod:`uvms.spatial` all call these kernels). This module imports only
:mod:`uvms.kernels.jit` and :mod:`uvms.kernels.linalg`.

Conventions (those of :mod:`uvms.spatial`): a rotation ``R_ij`` (rotates vectors written in j
into i) is a row-major 9-tuple; a vector a 3-tuple; RPY angles ``rpy = (psi, theta, phi)``
(roll about x, pitch about y, yaw about z) with ``R = Rz(phi) Ry(theta) Rx(psi)`` (B.1); a unit
quaternion ``Q = (delta, eps_x, eps_y, eps_z)``, scalar first (C.1); angles in rad.

- ``R_wv(phi)``: the vehicle's planar attitude of the heading phi (D.1).
- ``axis_rotation(a, c, s)``: Rodrigues (2.3), the rotation about the unit axis a by the angle
  of cosine c and sine s.
- ``rpy_to_rot(rpy)`` (B.1), ``rot_to_rpy(R, branch)`` (B.3)/(B.4).
- ``quat_to_rot(Q)`` (C.3), ``rot_to_quat(R)`` (C.5 by Shepperd's method, docs/errata.md
  item 1), ``quat_multiply(Q1, Q2)`` (C.7), ``quaternion_error(R, R_d)``, ``2 delta eps`` of
  ``Q_d Q^-1`` (C.6, C.7).
- ``rotation_log(R)``: the rotation vector theta k; ``rotation_angle(R_a, R_b)``: the angle of
  ``R_a^T R_b``; ``is_rotation(R)``: orthonormal with det >= 0, to 1e-9.
"""

from __future__ import annotations

import math

from uvms.kernels.jit import kernel
from uvms.kernels.linalg import mtm

__all__ = [
    "R_wv",
    "heading",
    "axis_rotation",
    "rpy_to_rot",
    "rot_to_rpy",
    "quat_to_rot",
    "rot_to_quat",
    "quat_multiply",
    "quaternion_error",
    "rotation_log",
    "rotation_angle",
    "is_rotation",
]

_TWO_PI = 2.0 * math.pi
_GIMBAL = 1e-9  # cos(theta) below which (B.3) is replaced by the gimbal-lock solution


@kernel
def R_wv(phi):
    """Rotation of v into w for the heading phi (rad), (D.1): a 9-tuple.

    ``[[sin phi, cos phi, 0], [-cos phi, sin phi, 0], [0, 0, 1]]``: at phi = 0 the vehicle's
    front, its +y axis, points along world +x.
    """
    sp, cp = math.sin(phi), math.cos(phi)
    return (sp, cp, 0.0, -cp, sp, 0.0, 0.0, 0.0, 1.0)


@kernel
def heading(R):
    """The heading phi (rad, in (-pi/2, 3pi/2]) of D.1 of the rotation R (9-tuple): its yaw
    of (B.3) plus pi/2, so that ``R = R_wv(phi) Ry(roll) Rx(pitch)`` (the inverse of D.1 for
    a rotation about z alone)."""
    return math.atan2(R[3], R[0]) + math.pi / 2


@kernel
def axis_rotation(a, c, s):
    """Rotation by the angle with cosine c, sine s about the unit axis a: Rodrigues (2.3).

    ``R = c I + s S(a) + (1 - c) a a^T``; a: 3-tuple, returns a 9-tuple.
    """
    k = 1.0 - c
    return (
        c + k * a[0] * a[0], k * a[0] * a[1] - s * a[2], k * a[0] * a[2] + s * a[1],
        k * a[0] * a[1] + s * a[2], c + k * a[1] * a[1], k * a[1] * a[2] - s * a[0],
        k * a[0] * a[2] - s * a[1], k * a[1] * a[2] + s * a[0], c + k * a[2] * a[2],
    )  # fmt: skip


@kernel
def rpy_to_rot(rpy):
    """``R = Rz(phi) Ry(theta) Rx(psi)`` (9-tuple) of the RPY angles rpy = (psi, theta, phi)
    (rad), (B.1a)/(B.1b)."""
    psi, theta, phi = rpy[0], rpy[1], rpy[2]
    cps, sps = math.cos(psi), math.sin(psi)
    cth, sth = math.cos(theta), math.sin(theta)
    cph, sph = math.cos(phi), math.sin(phi)
    return (
        cph * cth, cph * sth * sps - sph * cps, cph * sth * cps + sph * sps,
        sph * cth, sph * sth * sps + cph * cps, sph * sth * cps - cph * sps,
        -sth, cth * sps, cth * cps,
    )  # fmt: skip


@kernel
def _wrap_closed(a):
    """Angle ``a`` (rad) wrapped to (-pi, pi] (the range of :func:`rot_to_rpy`)."""
    return math.pi - (math.pi - a) % _TWO_PI


@kernel
def rot_to_rpy(R, branch):
    """RPY angles ``(psi, theta, phi)`` (rad, 3-tuple) of the rotation ``R`` (9-tuple), (B.3)/(B.4).

    branch: 0 gives theta in [-pi/2, pi/2] (B.3); 1 the other solution, theta in
    [pi/2, 3pi/2] wrapped to (-pi, pi] (B.4); any other value is taken as 0. Both rebuild R by
    (B.1). At the representation singularity cos(theta) < 1e-9 only ``phi -+ psi`` is defined:
    psi = 0 and the whole rotation goes into phi (branch 1: psi = pi), as
    :func:`uvms.spatial.rot_to_rpy` does.
    """
    c_theta = math.hypot(R[7], R[8])  # |cos theta| = |(r32, r33)|
    if c_theta < _GIMBAL:  # gimbal lock: R = Rz(phi) Ry(+-pi/2) Rx(psi) depends on phi -+ psi
        theta = math.atan2(-R[6], 0.0)
        phi = math.atan2(-R[1], R[4])
        if branch == 1:  # the same rotation with theta' = pi - theta, psi' = pi, phi' = phi + pi
            return (math.pi, _wrap_closed(math.pi - theta), _wrap_closed(phi + math.pi))
        return (0.0, theta, phi)
    if branch == 1:
        psi = math.atan2(-R[7], -R[8])  # (B.4a)
        theta = math.atan2(-R[6], -c_theta)  # (B.4b)
        phi = math.atan2(-R[3], -R[0])  # (B.4c)
        return (psi, theta, phi)
    psi = math.atan2(R[7], R[8])  # (B.3a)
    theta = math.atan2(-R[6], c_theta)  # (B.3b)
    phi = math.atan2(R[3], R[0])  # (B.3c)
    return (psi, theta, phi)


@kernel
def quat_to_rot(Q):
    """Rotation (9-tuple) of the quaternion Q = (delta, eps) (4-tuple), (C.3).

    Q is normalised first, so that a small drift of its norm does not skew the result; a zero
    or non-finite Q gives NaN entries.
    """
    n = math.sqrt(Q[0] * Q[0] + Q[1] * Q[1] + Q[2] * Q[2] + Q[3] * Q[3])
    if not n > 0.0:
        nan = math.nan
        return (nan, nan, nan, nan, nan, nan, nan, nan, nan)
    d, ex, ey, ez = Q[0] / n, Q[1] / n, Q[2] / n, Q[3] / n
    return (
        2 * (d * d + ex * ex) - 1, 2 * (ex * ey - d * ez), 2 * (ex * ez + d * ey),
        2 * (ex * ey + d * ez), 2 * (d * d + ey * ey) - 1, 2 * (ey * ez - d * ex),
        2 * (ex * ez - d * ey), 2 * (ey * ez + d * ex), 2 * (d * d + ez * ez) - 1,
    )  # fmt: skip


@kernel
def rot_to_quat(R):
    """Unit quaternion (delta, e1, e2, e3), delta >= 0, of the rotation R (9-tuple), (C.5).

    Shepperd's method: the largest of the four ``4 q_k^2`` (``1 + tr R`` and
    ``1 + 2 r_kk - tr R``, the diagonal combinations of C.5) gives its component by a square
    root, the three others come from the sums and differences of the off-diagonal entries.
    Equal to the printed (C.5) wherever it is defined, and exact at the rotations by pi where
    (C.5) loses the signs (docs/errata.md item 1).
    """
    t = R[0] + R[4] + R[8]
    sq = (t + 1.0, 1.0 + 2 * R[0] - t, 1.0 + 2 * R[4] - t, 1.0 + 2 * R[8] - t)
    k = 0
    for i in range(1, 4):
        if sq[i] > sq[k]:
            k = i
    s = 0.5 * math.sqrt(max(sq[k], 0.0))
    f = 0.25 / s
    if k == 0:
        Q = (s, (R[7] - R[5]) * f, (R[2] - R[6]) * f, (R[3] - R[1]) * f)
    elif k == 1:
        Q = ((R[7] - R[5]) * f, s, (R[1] + R[3]) * f, (R[2] + R[6]) * f)
    elif k == 2:
        Q = ((R[2] - R[6]) * f, (R[1] + R[3]) * f, s, (R[5] + R[7]) * f)
    else:
        Q = ((R[3] - R[1]) * f, (R[2] + R[6]) * f, (R[5] + R[7]) * f, s)
    if Q[0] < 0.0:
        Q = (-Q[0], -Q[1], -Q[2], -Q[3])
    n = math.sqrt(Q[0] * Q[0] + Q[1] * Q[1] + Q[2] * Q[2] + Q[3] * Q[3])
    return (Q[0] / n, Q[1] / n, Q[2] / n, Q[3] / n)


@kernel
def quat_multiply(Q1, Q2):
    """The quaternion product ``Q1 * Q2`` (4-tuple), the quaternion of ``R1 R2``, (C.7).

    ``{d1 d2 - e1 . e2, d1 e2 + d2 e1 + e1 x e2}``; Q1, Q2 scalar first.
    """
    a0, a1, a2, a3 = Q1[0], Q1[1], Q1[2], Q1[3]
    b0, b1, b2, b3 = Q2[0], Q2[1], Q2[2], Q2[3]
    return (
        a0 * b0 - (a1 * b1 + a2 * b2 + a3 * b3),
        a0 * b1 + b0 * a1 + (a2 * b3 - a3 * b2),
        a0 * b2 + b0 * a2 + (a3 * b1 - a1 * b3),
        a0 * b3 + b0 * a3 + (a1 * b2 - a2 * b1),
    )


@kernel
def quaternion_error(R, R_d):
    """``2 delta eps`` (3-tuple, rad) of ``Q_d Q^-1`` (C.6, C.7), taken with delta >= 0.

    R, R_d: actual and desired rotations (9-tuples, of a frame in w); the error is in w and
    equals ``sin(theta) k`` for the rotation ``R_d R^T = Rot(k, theta)``: the rotation vector
    to first order. The orientation error of (4.43) (:mod:`uvms.kernels.orientation`).
    """
    Q_d = rot_to_quat(R_d)
    d1, x1, y1, z1 = rot_to_quat(R)
    d, ex, ey, ez = quat_multiply(Q_d, (d1, -x1, -y1, -z1))  # Q^-1 = {delta, -eps} (C.6)
    if d < 0.0:
        d, ex, ey, ez = -d, -ex, -ey, -ez
    return (2.0 * d * ex, 2.0 * d * ey, 2.0 * d * ez)


@kernel
def rotation_log(R):
    """theta k (3-tuple, rad) with ``R = Rot(k, theta)``, 0 <= theta <= pi (inverse of 2.3).

    From the unit quaternion (delta, eps) of R (delta >= 0): theta = 2 atan2(|eps|, delta);
    exact near theta = 0 (limit 2 eps) and at theta = pi.
    """
    d, e1, e2, e3 = rot_to_quat(R)
    s = math.sqrt(e1 * e1 + e2 * e2 + e3 * e3)
    if s < 1e-300:
        return (2.0 * e1, 2.0 * e2, 2.0 * e3)
    f = 2.0 * math.atan2(s, d) / s
    return (f * e1, f * e2, f * e3)


@kernel
def rotation_angle(R_we, R_we_d):
    """Angle (rad, in [0, pi]) of ``M = R_we^T R_we_d`` between two rotations (9-tuples).

    ``atan2(|vee(M - M^T)| / 2, (tr M - 1) / 2)``: the sine and the cosine of the angle, so it
    is exact to rounding at every angle. (``acos((tr M - 1) / 2)`` alone turns a rounding of
    1e-16 in M into 1e-8 rad near 0.) Returns NaN for non-finite input.
    """
    A, B = R_we, R_we_d
    # M = A^T B, M_ij = sum_k A_ki B_kj
    m01 = A[0] * B[1] + A[3] * B[4] + A[6] * B[7]
    m02 = A[0] * B[2] + A[3] * B[5] + A[6] * B[8]
    m10 = A[1] * B[0] + A[4] * B[3] + A[7] * B[6]
    m12 = A[1] * B[2] + A[4] * B[5] + A[7] * B[8]
    m20 = A[2] * B[0] + A[5] * B[3] + A[8] * B[6]
    m21 = A[2] * B[1] + A[5] * B[4] + A[8] * B[7]
    t = 0.0  # tr M
    t += A[0] * B[0] + A[3] * B[3] + A[6] * B[6]
    t += A[1] * B[1] + A[4] * B[4] + A[7] * B[7]
    t += A[2] * B[2] + A[5] * B[5] + A[8] * B[8]
    c = (t - 1.0) / 2.0
    s = 0.5 * math.sqrt((m21 - m12) ** 2 + (m02 - m20) ** 2 + (m10 - m01) ** 2)
    if not (math.isfinite(c) and math.isfinite(s)):
        return math.nan
    return math.atan2(s, c)


@kernel
def is_rotation(R):
    """Whether R (9-tuple) is a rotation: ``R^T R = I`` to 1e-9 (1e-5 relative on the
    diagonal) and ``det R >= 0``; False for non-finite entries."""
    G = mtm(R, R)
    for i in range(9):
        ident = 1.0 if i % 4 == 0 else 0.0
        if not abs(G[i] - ident) <= 1e-9 + 1e-5 * ident:
            return False
    det = (
        R[0] * (R[4] * R[8] - R[5] * R[7])
        - R[1] * (R[3] * R[8] - R[5] * R[6])
        + R[2] * (R[3] * R[7] - R[4] * R[6])
    )
    return det >= 0.0
