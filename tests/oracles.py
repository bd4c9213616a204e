"""NumPy copies of laws, kept only as test oracles (the package's laws are the kernels of
:mod:`uvms.kernels`): written from the thesis's equations, independently of the kernels, so
a test can hold a kernel against them. Imported by tests as ``from oracles import ...`` (the
tests folder is on pytest's ``pythonpath``)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["rk4_step", "coriolis_from_mass", "damping_matrix"]


def _skew(a: np.ndarray) -> np.ndarray:
    """S(a) (3, 3) with S(a) b = a x b."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def rk4_step(f: Callable[..., np.ndarray], x: np.ndarray, dt: float, *args: Any) -> np.ndarray:
    """One classical RK4 step of ``x_dot = f(x, *args)`` over dt (s), args held constant.

    x: (n,) state (not modified). Returns the new (n,) state. Global error O(dt^4).
    """
    x = np.asarray(x, dtype=float)
    k1 = np.asarray(f(x, *args), dtype=float)
    k2 = np.asarray(f(x + 0.5 * dt * k1, *args), dtype=float)
    k3 = np.asarray(f(x + 0.5 * dt * k2, *args), dtype=float)
    k4 = np.asarray(f(x + dt * k3, *args), dtype=float)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def coriolis_from_mass(M: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """Coriolis-centripetal matrix of any symmetric inertia M, Eq. (3.4a).

    ``C(nu) = [[0, -S(M11 v1 + M12 v2)], [-S(M11 v1 + M12 v2), -S(M21 v1 + M22 v2)]]`` with
    ``nu = (v1; v2)`` (linear m/s; angular rad/s, frame v) and M split into 3x3 blocks. Skew-
    symmetric (3.4b), so ``nu^T C(nu) nu = 0``. M: (6, 6); nu: (6,). Returns (6, 6).
    """
    M = np.asarray(M, dtype=float)
    nu = np.asarray(nu, dtype=float)
    a = M[:3, :3] @ nu[:3] + M[:3, 3:] @ nu[3:]
    b = M[3:, :3] @ nu[:3] + M[3:, 3:] @ nu[3:]
    C = np.zeros((6, 6))
    C[:3, 3:] = -_skew(a)
    C[3:, :3] = -_skew(a)
    C[3:, 3:] = -_skew(b)
    return C


def damping_matrix(p: Any, nu: np.ndarray) -> np.ndarray:
    """Damping ``D(nu) = D_lin + diag(d_quad |nu|)`` (Eq. 3.5; 3.14 in 6-DOF), (6, 6), of a
    :class:`uvms.vehicles.rov6.Rov6Params` ``p``. nu: (6,) body velocity in frame v (m/s,
    rad/s)."""
    return p.D_lin + np.diag(p.d_quad * np.abs(np.asarray(nu, dtype=float)))
