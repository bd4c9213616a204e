"""Reduced 3-DOF ROV model of the emulation: surge, sway and yaw (thesis section 3.3.2).

The vehicle moves in the plane of its frame v, with body velocity ``nu = (u, v, r)``: ``u`` along
``x_v`` (m/s), ``v`` along ``y_v`` (m/s) and the yaw rate ``r`` about ``z_v`` (rad/s), which is
``phi_dot`` of the heading of (D.1). The dynamics are (3.8) reduced by (3.11)-(3.14):

    M nu_dot + C(nu) nu + D(nu) nu = tau + tau_E,        g = 0 in the plane,

with ``M = diag(m1, m2, m6)`` (3.13), ``C(nu)`` of (3.12) and ``D(nu) = diag(d_lin + d_quad |nu|)``
(3.14). Every function here takes the total generalised force ``tau`` (N, N, N m, in frame v):
the caller adds the contact term ``tau_E`` of (3.8) into it.

The model itself is written once, in the kernel :func:`uvms.kernels.rov.nu_dot` (and its RK4
step :func:`uvms.kernels.rov.rk4_nu`); :func:`nu_dot` here is its wrapper for NumPy callers.
:func:`steady_velocity` and :func:`kinetic_energy` are analyses of the model (its equilibrium
and its energy), not the model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uvms import _validate
from uvms.kernels import records
from uvms.kernels import rov as rov_kernels

__all__ = ["Rov3Params", "nu_dot", "steady_velocity", "kinetic_energy"]


@dataclass(frozen=True, eq=False)
class Rov3Params:
    """Parameters of the reduced ROV model (3.13), (3.14); defaults are table 6.1.

    The defaults are the 185 kg ROV of Fjellstad & Fossen (1994) as tabulated in the thesis.

    m: (3,) ``(m1, m2, m6)``: inertia in surge, sway (kg) and yaw (kg m^2), added mass included.
    d_lin: (3,) ``(d̄1, d̄2, d̄6)``: linear damping (N s/m, N s/m, N m s/rad), each > 0 so that
        D(nu) is positive definite (3.5b).
    d_quad: (3,) ``(d1, d2, d6)``: quadratic damping (N s^2/m^2, N s^2/m^2, N m s^2/rad^2), >= 0.
    """

    m: np.ndarray = (215.0, 265.0, 80.0)  # type: ignore[assignment]
    d_lin: np.ndarray = (70.0, 100.0, 50.0)  # type: ignore[assignment]
    d_quad: np.ndarray = (100.0, 200.0, 100.0)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        m = _validate.vector("m", self.m, 3)
        d_lin = _validate.vector("d_lin", self.d_lin, 3)
        d_quad = _validate.vector("d_quad", self.d_quad, 3)
        for i in range(3):
            _validate.positive(f"m[{i}]", m[i])
            _validate.positive(f"d_lin[{i}]", d_lin[i])
            _validate.non_negative(f"d_quad[{i}]", d_quad[i])
        object.__setattr__(self, "m", m)
        object.__setattr__(self, "d_lin", d_lin)
        object.__setattr__(self, "d_quad", d_quad)
        # the kernels' record of these parameters (fields m, d_lin, d_quad), built once
        object.__setattr__(self, "_record", records.record(self))


def nu_dot(p: Rov3Params, nu: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Body acceleration from ``M nu_dot + C(nu) nu + D(nu) nu = tau``, Eq. (3.8) with g = 0,
    by the kernel :func:`uvms.kernels.rov.nu_dot`.

    nu: (3,) body velocity ``(u, v, r)`` in frame v (m/s, m/s, rad/s).
    tau: (3,) total force and torque in frame v (N, N, N m): control ``tau`` plus the contact
        term ``tau_E`` of (3.8), added by the caller.
    Returns (3,) ``nu_dot`` (m/s^2, m/s^2, rad/s^2).
    """
    u, v, r = (float(x) for x in np.asarray(nu, dtype=float).reshape(3))
    t0, t1, t2 = (float(x) for x in np.asarray(tau, dtype=float).reshape(3))
    return np.array(rov_kernels.nu_dot(p._record, (u, v, r), (t0, t1, t2)))


def steady_velocity(p: Rov3Params, tau: np.ndarray) -> np.ndarray:
    """Velocity that solves ``D(nu) nu = tau`` axis by axis, in closed form (Eq. 3.14).

    Each axis solves ``d_i |x| x + d̄_i x = t``, so ``x = 2 t / (d̄_i + sqrt(d̄_i^2 + 4 d_i |t|))``
    (the root of the quadratic written without cancellation). This is the steady state of
    (3.8) whenever ``C(nu) nu = 0`` there, i.e. for a force along one axis alone (pure surge,
    pure sway, pure yaw); for combined motions the Munk moment ``(m2 - m1) u v`` and the terms
    ``-m2 v r``, ``m1 u r`` of (3.12) shift the equilibrium.

    tau: (3,) constant force and torque in frame v (N, N, N m). Returns (3,) nu (m/s, m/s, rad/s).
    """
    tau = np.asarray(tau, dtype=float)
    return 2.0 * tau / (p.d_lin + np.sqrt(p.d_lin**2 + 4.0 * p.d_quad * np.abs(tau)))


def kinetic_energy(p: Rov3Params, nu: np.ndarray) -> float:
    """Kinetic energy ``nu^T M nu / 2`` (J) of the body velocity nu (3,) (Eq. 3.13)."""
    nu = np.asarray(nu, dtype=float)
    return 0.5 * float(nu @ (p.m * nu))
