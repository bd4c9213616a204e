"""Fixed-step fourth-order Runge-Kutta and its stability limits for the vehicle models.

RK4 applied to ``x_dot = lambda x`` multiplies x by ``R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24``
per step, ``z = lambda dt``; it is stable while ``|R(z)| <= 1``. On the negative real axis that
holds for ``|z| <= 2.7853`` (the real root of ``R(z) = 1``), on the imaginary axis for
``|z| <= sqrt(8)``. The vehicle models are stiffest in their damping: linearising
``D(nu) nu`` gives ``d_lin + 2 d_quad |nu|`` per axis, so the limits below grow with speed.
The RK4 step itself is the kernel's (:func:`uvms.kernels.rov6.rk4_nu6`, for every vehicle
model: the reduced one is (3.1) restricted to the plane).
"""

from __future__ import annotations

import numpy as np

from uvms import _validate
from uvms.vehicles.nomad import NomadParams
from uvms.vehicles.rov3 import Rov3Params
from uvms.vehicles.rov6 import Rov6Params

__all__ = [
    "RK4_REAL_AXIS_LIMIT",
    "rk4_amplification",
    "rk4_stable_dt",
    "rk4_stable_dt_rov3",
    "rk4_stable_dt_rov6",
    "rk4_stable_dt_nomad",
]

#: Largest |lambda dt| for which RK4 is stable on the negative real axis (root of R(z) = 1).
RK4_REAL_AXIS_LIMIT = 2.785293563405282


def rk4_amplification(z: complex | np.ndarray) -> complex | np.ndarray:
    """RK4 growth factor per step, ``R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24``, z = lambda dt."""
    return 1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)))


def _ray_limit(lam: complex) -> float:
    """Largest h with |R(h lam)| <= 1 on [0, h], by a scan in |z| and bisection."""
    r = abs(lam)
    unit = lam / r
    s = np.linspace(0.0, 3.5, 3501)[1:]
    bad = np.flatnonzero(np.abs(rk4_amplification(s * unit)) > 1.0 + 1e-13)
    if bad.size == 0:  # pragma: no cover - the RK4 region is bounded by |z| < 3.5
        return np.inf
    hi = float(s[bad[0]])
    lo = float(s[bad[0] - 1]) if bad[0] > 0 else 0.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if abs(rk4_amplification(mid * unit)) > 1.0 + 1e-13:
            hi = mid
        else:
            lo = mid
    return lo / r


def rk4_stable_dt(eigenvalues: np.ndarray) -> float:
    """Largest dt (s) for which RK4 is stable on ``x_dot = A x`` with these eigenvalues of A.

    eigenvalues: (k,) real or complex (1/s); zero eigenvalues impose nothing and ``inf`` is
    returned if all are zero. Real negative lambda gives ``2.7853 / |lambda|``. An eigenvalue
    with positive real part (an unstable ODE) raises ``ValueError``.
    """
    lam = np.atleast_1d(np.asarray(eigenvalues, dtype=complex))
    if not np.all(np.isfinite(lam)):
        raise ValueError("eigenvalues: must be finite")
    scale = max(1.0, float(np.max(np.abs(lam)))) if lam.size else 1.0
    if np.any(lam.real > 1e-12 * scale):
        raise ValueError("eigenvalues: a positive real part makes the ODE itself unstable")
    dt = np.inf
    for value in lam:
        if abs(value) == 0.0:
            continue
        if abs(value.imag) <= 1e-12 * abs(value):
            dt = min(dt, RK4_REAL_AXIS_LIMIT / abs(value))
        else:
            dt = min(dt, _ray_limit(complex(value)))
    return float(dt)


def _speeds(name: str, nu_max: object, n: int) -> np.ndarray:
    if np.ndim(nu_max) == 0:
        v = np.full(n, _validate.finite_scalar(name, nu_max))
    else:
        v = _validate.vector(name, nu_max, n)
    for i in range(n):
        _validate.non_negative(f"{name}[{i}]", v[i])
    return v


def rk4_stable_dt_rov3(p: Rov3Params, nu_max: object) -> float:
    """RK4 step limit (s) of the 3-DOF model (3.8) for speeds up to nu_max (per axis or scalar).

    The damping of (3.14) linearised at ``|nu_i| = nu_max_i`` gives per axis
    ``lambda_i = -(d̄_i + 2 d_i nu_max_i) / m_i``; RK4 is stable for
    ``dt <= 2.7853 / max |lambda_i|``. The Coriolis terms (3.12), of order |nu| (1/s), are left
    out. nu_max: scalar or (3,) (m/s, m/s, rad/s), >= 0.
    """
    v = _speeds("nu_max", nu_max, 3)
    lam = (np.array(p.d_lin) + 2.0 * np.array(p.d_quad) * v) / np.array(p.m)
    return float(RK4_REAL_AXIS_LIMIT / np.max(lam))


def rk4_stable_dt_rov6(p: Rov6Params, nu_max: object) -> float:
    """RK4 step limit (s) of the 6-DOF model (3.1) for speeds up to nu_max (per axis or scalar).

    Uses the eigenvalues of ``-M^-1 (D_lin + diag(2 d_quad nu_max))``, the linearised damping;
    Coriolis and restoring terms are left out. nu_max: scalar or (6,) (m/s, rad/s), >= 0.
    """
    v = _speeds("nu_max", nu_max, 6)
    A = -p.M_inv @ (p.D_lin + np.diag(2.0 * p.d_quad * v))
    return rk4_stable_dt(np.linalg.eigvals(A))


def rk4_stable_dt_nomad(params: NomadParams) -> float:
    """RK4 step limit (s) of the Nomad's velocity lag integrated as an ODE: ``2.7853 tau_s``.

    Only for the lag of fig. 3.4 written as an ODE under RK4; ``nomad_step`` is exact.
    """
    return RK4_REAL_AXIS_LIMIT * params.tau_s
