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

The conversions these build on (:func:`~uvms.kernels.rotation.rot_to_rpy` (B.3)/(B.4),
:func:`~uvms.kernels.rotation.quaternion_error`, the rotation angle) are the ground floor's,
:mod:`uvms.kernels.rotation`.
"""

from __future__ import annotations

import math

from uvms.kernels.jit import kernel
from uvms.kernels.linalg import add, mv
from uvms.kernels.records import codes
from uvms.kernels.rotation import quaternion_error, rot_to_rpy
from uvms.scenarios.schema import ArmSpec

__all__ = [
    "ORIENTATIONS",
    "ORIENTATION_OPEN_LOOP",
    "ORIENTATION_RPY",
    "ORIENTATION_QUATERNION",
    "wrap_angle",
    "rpy_error",
    "rpy_rate_jacobian",
    "rpy_to_omega",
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
_SINGULAR = 1e-12  # |cos(theta)| below which J_R of (2.20) is reported singular


@kernel
def wrap_angle(a):
    """Angle ``a`` (rad, float) wrapped to [-pi, pi)."""
    return (a + math.pi) % _TWO_PI - math.pi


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
