"""Orientation: RPY angles, their rate Jacobian, orientation errors, the closed loop (4.43).

Conventions of :mod:`uvms.spatial`: a rotation is a row-major 9-tuple ``R_ij``; RPY angles are
``rpy = (psi, theta, phi)`` (roll about x, pitch about y, yaw about z) with
``R = Rz(phi) Ry(theta) Rx(psi)`` (B.1); angular velocities are 3-tuples in rad/s.

The closed-loop orientation law (4.43) is split so that the PID stays the caller's:

1. :func:`orientation_error` gives the error fed to the PID (6.10): the RPY error (4.44) or
   the quaternion error ``2 delta eps`` of ``Q_d Q^-1``;
2. the caller runs its PID on that error, ``u_phi = PID(e)`` (rad/s);
3. :func:`omega_command` turns ``u_phi`` and the reference's ``omega_d`` into the world
   angular velocity wanted for the tool.

The quaternion kernels :func:`rot_to_quat` and :func:`quaternion_error` live in
:mod:`uvms.kernels.zebra` and are re-exported here, the module of their concept.
"""

from __future__ import annotations

import math

from uvms.kernels.jit import kernel
from uvms.kernels.linalg import add, mv
from uvms.kernels.records import codes
from uvms.kernels.zebra import quaternion_error, rot_to_quat
from uvms.scenarios.schema import ArmSpec

__all__ = [
    "ORIENTATIONS",
    "ORIENTATION_OPEN_LOOP",
    "ORIENTATION_RPY",
    "ORIENTATION_QUATERNION",
    "wrap_angle",
    "rot_to_rpy",
    "rpy_error",
    "rpy_rate_jacobian",
    "rpy_to_omega",
    "rot_to_quat",
    "quaternion_error",
    "rotation_angle",
    "orientation_error",
    "omega_command_rpy",
    "omega_command_quaternion",
    "omega_command",
]

#: The names of ``ArmSpec.orientation``; a kernel takes the index (an int) as ``orientation``.
ORIENTATIONS = ("open_loop", "rpy", "quaternion")
# arm.orientation: "open_loop" 6.4.1, the wrist joints sent to the wrist IK (no error here);
# "rpy" (4.43) with the RPY error (4.44); "quaternion" (4.43) with the quaternion error.
ORIENTATION_OPEN_LOOP, ORIENTATION_RPY, ORIENTATION_QUATERNION = codes(
    ArmSpec, "orientation", "open_loop", "rpy", "quaternion"
)

_TWO_PI = 2.0 * math.pi
_GIMBAL = 1e-9  # cos(theta) below which (B.3) is replaced by the gimbal-lock solution
_SINGULAR = 1e-12  # |cos(theta)| below which J_R of (2.20) is reported singular


@kernel
def wrap_angle(a):
    """Angle ``a`` (rad, float) wrapped to [-pi, pi)."""
    return (a + math.pi) % _TWO_PI - math.pi


@kernel
def _wrap_closed(a):
    """Angle ``a`` (rad) wrapped to (-pi, pi] (the range of :func:`uvms.spatial.rot_to_rpy`)."""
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
def rpy_error(R_we, R_we_d):
    """RPY error (4.44) ``e_phi = phi_d - phi``: ``(e_phi, phi, phi_d)``, three 3-tuples (rad).

    R_we, R_we_d: actual and desired tool rotations (9-tuples, world frame w). phi is the
    (B.3) branch of R_we. Of the two branches (B.3)/(B.4) of R_we_d, the one nearest to phi
    (smallest norm of the wrapped difference; B.3 on a tie) gives the error, each component
    wrapped to [-pi, pi), so it is the short way round; ``phi_d = phi + e_phi`` is that
    branch, unwrapped next to phi (continuous for the rate Jacobian of :func:`omega_command`).
    """
    phi = rot_to_rpy(R_we, 0)
    best = (0.0, 0.0, 0.0)
    best_n2 = math.inf
    for branch in range(2):
        c = rot_to_rpy(R_we_d, branch)
        e = (wrap_angle(c[0] - phi[0]), wrap_angle(c[1] - phi[1]), wrap_angle(c[2] - phi[2]))
        n2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2]
        if n2 < best_n2:
            best, best_n2 = e, n2
    return best, phi, add(phi, best)  # (4.44)


@kernel
def rpy_rate_jacobian(rpy):
    """``(J_R, ok)``: ``rpy_dot = J_R(rpy) omega`` (2.20), J_R a 9-tuple (1/1), ok a bool.

    rpy: (psi, theta, phi) of ``R_ij`` (rad); omega: angular velocity of j relative to i in
    frame i (rad/s). J_R is the inverse of :func:`rpy_to_omega`. At the representation
    singularity |cos theta| < 1e-12 it does not exist: ok is False and J_R is all zeros
    (the caller decides; :func:`omega_command_rpy` reports it).
    """
    theta, phi = rpy[1], rpy[2]
    c_theta = math.cos(theta)
    if abs(c_theta) < _SINGULAR:
        return (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), False
    c_phi, s_phi, t_theta = math.cos(phi), math.sin(phi), math.tan(theta)
    J_R = (  # (2.20)
        c_phi / c_theta, s_phi / c_theta, 0.0,
        -s_phi, c_phi, 0.0,
        c_phi * t_theta, s_phi * t_theta, 1.0,
    )  # fmt: skip
    return J_R, True


@kernel
def rpy_to_omega(rpy):
    """``E(rpy)`` (9-tuple) with ``omega = E rpy_dot``: ``J_R^-1`` of (2.20), bounded everywhere.

    rpy: (psi, theta, phi) (rad). For R = Rz(phi) Ry(theta) Rx(psi) (B.1) the columns are the
    axes of the three elementary rotations written in the outer frame: ``Rz(phi) Ry(theta) x``,
    ``Rz(phi) y``, ``z``. Of rank 2 at cos(theta) = 0.
    """
    theta, phi = rpy[1], rpy[2]
    c_phi, s_phi = math.cos(phi), math.sin(phi)
    c_theta, s_theta = math.cos(theta), math.sin(theta)
    return (
        c_phi * c_theta, -s_phi, 0.0,
        s_phi * c_theta, c_phi, 0.0,
        -s_theta, 0.0, 1.0,
    )  # fmt: skip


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
def orientation_error(orientation, R_we, R_we_d):
    """The error fed to the orientation PID (6.10): ``(e, phi, phi_d)``, 3-tuples (rad).

    orientation: :data:`ORIENTATION_RPY` for the RPY error (4.44) (then phi, phi_d are the
    angles of :func:`rpy_error`), else the quaternion error ``2 delta eps`` of ``Q_d Q^-1``
    in w (:func:`quaternion_error`; phi and phi_d are zeros). R_we, R_we_d: actual and
    desired tool rotations (9-tuples, w).
    """
    if orientation == ORIENTATION_RPY:
        return rpy_error(R_we, R_we_d)
    z = (0.0, 0.0, 0.0)
    return quaternion_error(R_we, R_we_d), z, z


@kernel
def omega_command_rpy(omega_d, u_phi, phi, phi_d):
    """World angular velocity wanted for the tool, RPY form of (4.43): ``(omega_cmd, singular)``.

    ``omega_cmd = J_R(phi)^-1 (J_R(phi_d) omega_d + u_phi)`` (4.43, 2.20): the desired RPY rate
    of the reference plus the PID output ``u_phi`` (rad/s, on the RPY error of
    :func:`rpy_error`), mapped to omega by the bounded ``E(phi)`` of :func:`rpy_to_omega`.
    omega_d: reference angular velocity (rad/s, w); phi, phi_d: from :func:`rpy_error` (rad).
    Where the desired pitch is at +-90 deg the RPY rate of omega_d is not defined: omega_d is
    fed forward as it is, ``omega_cmd = omega_d + E(phi) u_phi``, and singular is True.
    """
    E = rpy_to_omega(phi)
    J_R_d, ok = rpy_rate_jacobian(phi_d)
    if not ok:
        return add(omega_d, mv(E, u_phi)), True
    return mv(E, add(mv(J_R_d, omega_d), u_phi)), False  # (4.43)


@kernel
def omega_command_quaternion(omega_d, u_phi):
    """Quaternion form of (4.43): ``(omega_cmd, False)``, ``omega_cmd = omega_d + u_phi``.

    omega_d: reference angular velocity (rad/s, w); u_phi: PID output on the quaternion error
    (rad/s, w). Free of representation singularities (singular is always False).
    """
    return add(omega_d, u_phi), False  # (4.43)


@kernel
def omega_command(orientation, omega_d, u_phi, phi, phi_d):
    """(4.43) for either error: ``(omega_cmd, singular)``, omega_cmd a 3-tuple (rad/s, w).

    orientation: :data:`ORIENTATION_RPY` (:func:`omega_command_rpy`) or else quaternion
    (:func:`omega_command_quaternion`). u_phi: the PID output on the error of
    :func:`orientation_error`; phi, phi_d: the angles it returned.
    """
    if orientation == ORIENTATION_RPY:
        return omega_command_rpy(omega_d, u_phi, phi, phi_d)
    return omega_command_quaternion(omega_d, u_phi)
