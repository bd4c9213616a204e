"""Small pieces of the arm laws for NumPy callers: damped least squares, orientation errors,
the constraint frame.

Each function is a thin wrapper: it converts arrays to the tuples the kernels take, calls the
one kernel of :mod:`uvms.kernels` that holds the law, and returns new arrays. The laws
themselves (and their equation numbers) are in :mod:`uvms.kernels.coupled` (damped least
squares), :mod:`uvms.kernels.orientation` (the RPY error and rates),
:mod:`uvms.kernels.rotation` (quaternion error, rotation angle) and :mod:`uvms.kernels.frames`
(the surface frame).
"""

from __future__ import annotations

import numpy as np

from uvms.kernels import coupled, frames, orientation, rotation
from uvms.kernels.records import floats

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
    A: np.ndarray, b: np.ndarray, sigma_min: float, lambda_max: float
) -> tuple[np.ndarray, bool]:
    """Solve ``A x = b``, damped near a singularity; returns ``(x, damped)``.

    A: (m, n), b: (m,). :func:`uvms.kernels.coupled.dls_solve`: a plain (least-squares) solve
    while A's smallest singular value s >= ``sigma_min``; below it damped least squares with
    ``lambda^2 = lambda_max^2 (1 - (s / sigma_min)^2)``. Units: those of A. A singular A
    solved without damping gives a non-finite x.
    """
    A = np.ascontiguousarray(A, dtype=float)
    b = np.ascontiguousarray(b, dtype=float).reshape(-1)
    x, damped, _cond = coupled.dls_solve(A, b, float(sigma_min), float(lambda_max))
    return np.asarray(x), bool(damped)


def wrap_angle(a: float | np.ndarray) -> float | np.ndarray:
    """Angle(s) (rad) wrapped to [-pi, pi) by :func:`uvms.kernels.orientation.wrap_angle`."""
    if np.ndim(a) == 0:
        return orientation.wrap_angle(float(a))
    arr = np.asarray(a, dtype=float)
    return np.array([orientation.wrap_angle(float(v)) for v in arr.reshape(-1)]).reshape(arr.shape)


def rpy_error(R_we: np.ndarray, R_we_d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """RPY error (4.44) ``(e_phi, phi, phi_d)``, (3,) rad each, of
    :func:`uvms.kernels.orientation.rpy_error` (the short way round, nearest branch)."""
    e, phi, phi_d = orientation.rpy_error(floats(R_we), floats(R_we_d))
    return np.array(e), np.array(phi), np.array(phi_d)


def quaternion_error(R_we: np.ndarray, R_we_d: np.ndarray) -> np.ndarray:
    """Orientation error ``2 delta eps`` of ``Q_d Q^-1`` (world frame), (3,) rad
    (:func:`uvms.kernels.rotation.quaternion_error`)."""
    return np.array(rotation.quaternion_error(floats(R_we), floats(R_we_d)))


def rotation_angle(R_we: np.ndarray, R_we_d: np.ndarray) -> float:
    """Angle (rad, in [0, pi]) of ``R_we^T R_we_d``
    (:func:`uvms.kernels.rotation.rotation_angle`)."""
    return float(rotation.rotation_angle(floats(R_we), floats(R_we_d)))


def rpy_to_omega(rpy: np.ndarray) -> np.ndarray:
    """``E(rpy)`` (3, 3) with ``omega = E rpy_dot``, the inverse of ``J_R`` of (2.20)
    (:func:`uvms.kernels.orientation.rpy_to_omega`)."""
    return np.array(orientation.rpy_to_omega(floats(rpy))).reshape(3, 3)


def tangent_frame(normal_in_w: np.ndarray) -> np.ndarray:
    """Rotation R_wr (3, 3) of a frame r with z along ``normal_in_w`` (w) (5.2-5.5), by
    :func:`uvms.kernels.frames.tangent_frame`. ValueError when the vector is zero or not
    finite."""
    R, ok = frames.tangent_frame(floats(normal_in_w))
    if not ok:
        raise ValueError(f"normal_in_w: expected a finite non-zero vector, got {normal_in_w!r}")
    return np.array(R).reshape(3, 3)
