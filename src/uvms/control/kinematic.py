"""Small pieces shared by the arm laws: damped least squares, orientation errors, frames.

Pure functions; each returns new arrays.
"""

from __future__ import annotations

import math

import numpy as np

from uvms.spatial import quat_inverse, quat_multiply, rot_to_quat, rot_to_rpy

__all__ = [
    "dls_solve",
    "wrap_angle",
    "rpy_error",
    "quaternion_error",
    "rotation_angle",
    "rpy_to_omega",
    "tangent_frame",
]


def dls_solve(
    A: np.ndarray,
    b: np.ndarray,
    sigma_min: float,
    lambda_max: float,
    sv: np.ndarray | None = None,
) -> tuple[np.ndarray, bool]:
    """Solve ``A x = b`` (A square), damped near a singularity; returns ``(x, damped)``.

    Plain solve while the smallest singular value ``s`` of A is >= ``sigma_min``; below it,
    damped least squares ``x = A^T (A A^T + lambda^2 I)^-1 b`` with
    ``lambda^2 = lambda_max^2 (1 - (s / sigma_min)^2)`` (Nakamura and Hanafusa 1986;
    Chiaverini's variable damping): continuous at the threshold, ``lambda_max`` at s = 0.
    Units: sigma_min and lambda_max in the unit of A (m/rad for a position Jacobian).
    sv: A's singular values, descending, when the caller has them already (not recomputed).
    """
    s = np.linalg.svd(A, compute_uv=False) if sv is None else sv
    s_min = float(s[-1])
    if s_min >= sigma_min or sigma_min == 0.0:
        return np.linalg.solve(A, b), False
    lam2 = lambda_max**2 * (1.0 - (s_min / sigma_min) ** 2)
    n = A.shape[0]
    return A.T @ np.linalg.solve(A @ A.T + lam2 * np.eye(n), b), True


def wrap_angle(a: float | np.ndarray) -> float | np.ndarray:
    """Angle(s) wrapped to [-pi, pi) (rad)."""
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


def rpy_error(R_we: np.ndarray, R_we_d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """RPY error ``e_phi = phi_d - phi`` (Eq. 4.44), each difference wrapped to [-pi, pi).

    Returns ``(e_phi, phi, phi_d)`` (3,) rad, angles (psi, theta, phi) of (B.3). The branch of
    ``phi_d`` is the one nearest to ``phi`` (B.3 or B.4), so the error is the short way round.
    """
    phi = rot_to_rpy(R_we)
    best = None
    for branch in (0, 1):
        phi_d = rot_to_rpy(R_we_d, branch)
        e = wrap_angle(phi_d - phi)
        if best is None or np.linalg.norm(e) < np.linalg.norm(best[0]):
            best = (e, phi_d)
    assert best is not None
    return best[0], phi, phi + best[0]


def quaternion_error(R_we: np.ndarray, R_we_d: np.ndarray) -> np.ndarray:
    """Orientation error ``2 delta eps`` of ``Q_d Q^-1`` (world frame), (3,) rad.

    With ``Q_e = Q_d Q^-1 = (delta, eps)`` taken with delta >= 0, the error
    ``e = 2 delta eps = sin(angle) axis`` is the rotation from the actual to the desired
    orientation: for small errors the rotation vector, and ``omega = omega_d + K e`` gives
    ``d/dt angle = -K sin(angle)`` in closed loop, free of representation singularities
    (Siciliano et al., Robotics, 2009, sec. 3.7.3 use eps alone; 2 delta eps has unit slope).
    """
    Q = quat_multiply(rot_to_quat(R_we_d), quat_inverse(rot_to_quat(R_we)))
    if Q[0] < 0:
        Q = -Q
    return 2.0 * Q[0] * Q[1:]


def rotation_angle(R_we: np.ndarray, R_we_d: np.ndarray) -> float:
    """Angle (rad, in [0, pi]) of the rotation ``R_we^T R_we_d`` between two orientations."""
    c = (np.trace(R_we.T @ R_we_d) - 1.0) / 2.0
    return float(math.acos(min(1.0, max(-1.0, c))))


def rpy_to_omega(rpy: np.ndarray) -> np.ndarray:
    """``E(rpy)`` (3, 3) with ``omega = E rpy_dot``, the inverse of ``J_R`` of (2.20).

    For R = Rz(phi) Ry(theta) Rx(psi) (B.1) the columns are the axes of the three elementary
    rotations in w: ``Rz(phi) Ry(theta) x``, ``Rz(phi) y``, ``z``. Bounded everywhere, of rank 2
    at cos(theta) = 0 (the representation singularity).
    """
    _psi, theta, phi = (float(v) for v in rpy)
    cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    return np.array([[cf * ct, -sf, 0.0], [sf * ct, cf, 0.0], [-st, 0.0, 1.0]])


def tangent_frame(normal_in_w: np.ndarray) -> np.ndarray:
    """Rotation R_wr (3, 3) of a frame r with z along ``normal_in_w`` (unit, w) (5.2-5.5).

    x is the world axis least aligned with z, made orthogonal to it; y = z x x. Used for the
    constraint frame fixed to the surface: z the pressing direction (inward normal).
    """
    z = np.asarray(normal_in_w, dtype=float)
    e = np.eye(3)[int(np.argmin(np.abs(z)))]
    x = e - (e @ z) * z
    x /= np.linalg.norm(x)
    return np.column_stack((x, np.cross(z, x), z))
