"""Reduced 3-DOF ROV model of the emulation: surge, sway and yaw (thesis section 3.3.2).

The vehicle moves in the plane of its frame v, with body velocity ``nu = (u, v, r)``: ``u`` along
``x_v`` (m/s), ``v`` along ``y_v`` (m/s) and the yaw rate ``r`` about ``z_v`` (rad/s), which is
``phi_dot`` of the heading of (D.1). The dynamics are (3.8) reduced by (3.11)-(3.14):

    M nu_dot + C(nu) nu + D(nu) nu = tau + tau_E,        g = 0 in the plane,

with ``M = diag(m1, m2, m6)`` (3.13), ``C(nu)`` of (3.12) and ``D(nu) = diag(d_lin + d_quad |nu|)``
(3.14). Every function here takes the total generalised force ``tau`` (N, N, N m, in frame v):
the caller adds the contact term ``tau_E`` of (3.8) into it.

The model itself is written once, the 6-DOF (3.1) of :mod:`uvms.kernels.rov6`, which the
reduced model is restricted to the plane (:func:`uvms.vehicles.model.vehicle_model`);
:func:`nu_dot` here is its wrapper for NumPy callers.
:func:`steady_velocity` and :func:`kinetic_energy` are analyses of the model (its equilibrium
and its energy), not the model. Its parameters are declared once, as the scenario's ``[rov]``
table (:class:`uvms.scenarios.schema.RovSpec`; :data:`Rov3Params` is that class).
"""

from __future__ import annotations

import functools

import numpy as np

from uvms.kernels import rov6 as rov6_kernels
from uvms.scenarios.schema import RovSpec
from uvms.vehicles.model import vehicle_model

__all__ = ["Rov3Params", "nu_dot", "steady_velocity", "kinetic_energy"]


Rov3Params = RovSpec
"""The reduced ROV's parameters (3.13), (3.14): the schema's :class:`uvms.scenarios.schema.RovSpec`
itself (m, d_lin, d_quad, each (3,); defaults table 6.1, validation there), with
``model = "reduced"`` and no current (this module's model has neither)."""

_LEVEL = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)  # R_wv: no restoring, no current here


@functools.lru_cache(maxsize=64)
def _records(p: RovSpec) -> np.record:
    """The kernels' record of the model (3.1) restricted to the plane, once per value."""
    return vehicle_model(p).record


def _record(p: RovSpec) -> np.record:
    """The kernels' record of ``p``, made once per value (the kernel only reads it)."""
    if not isinstance(p, RovSpec):
        raise TypeError(f"p: expected a RovSpec, got {type(p).__name__}")
    if p.model != "reduced" or any(p.current_w):
        raise ValueError(
            f'p: the reduced model (3.12)-(3.14) takes model = "reduced" and current_w = 0, '
            f"got model = {p.model!r}, current_w = {p.current_w!r}"
        )
    return _records(p)


def nu_dot(p: RovSpec, nu: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Body acceleration from ``M nu_dot + C(nu) nu + D(nu) nu = tau``, Eq. (3.8) with g = 0,
    by the kernel :func:`uvms.kernels.rov6.nu_dot6` on the model restricted to the plane.

    nu: (3,) body velocity ``(u, v, r)`` in frame v (m/s, m/s, rad/s).
    tau: (3,) total force and torque in frame v (N, N, N m): control ``tau`` plus the contact
        term ``tau_E`` of (3.8), added by the caller.
    Returns (3,) ``nu_dot`` (m/s^2, m/s^2, rad/s^2).
    """
    u, v, r = (float(x) for x in np.asarray(nu, dtype=float).reshape(3))
    t0, t1, t2 = (float(x) for x in np.asarray(tau, dtype=float).reshape(3))
    a = rov6_kernels.nu_dot6(_record(p), (u, v, 0.0, 0.0, 0.0, r), (t0, t1, 0.0, 0.0, 0.0, t2),
                             _LEVEL, (0.0, 0.0, 0.0))  # fmt: skip
    return np.array([a[0], a[1], a[5]])


def steady_velocity(p: RovSpec, tau: np.ndarray) -> np.ndarray:
    """Velocity that solves ``D(nu) nu = tau`` axis by axis, in closed form (Eq. 3.14).

    Each axis solves ``d_i |x| x + d̄_i x = t``, so ``x = 2 t / (d̄_i + sqrt(d̄_i^2 + 4 d_i |t|))``
    (the root of the quadratic written without cancellation). This is the steady state of
    (3.8) whenever ``C(nu) nu = 0`` there, i.e. for a force along one axis alone (pure surge,
    pure sway, pure yaw); for combined motions the Munk moment ``(m2 - m1) u v`` and the terms
    ``-m2 v r``, ``m1 u r`` of (3.12) shift the equilibrium.

    tau: (3,) constant force and torque in frame v (N, N, N m). Returns (3,) nu (m/s, m/s, rad/s).
    """
    tau = np.asarray(tau, dtype=float)
    d_lin, d_quad = np.array(p.d_lin), np.array(p.d_quad)
    return 2.0 * tau / (d_lin + np.sqrt(d_lin**2 + 4.0 * d_quad * np.abs(tau)))


def kinetic_energy(p: RovSpec, nu: np.ndarray) -> float:
    """Kinetic energy ``nu^T M nu / 2`` (J) of the body velocity nu (3,) (Eq. 3.13)."""
    nu = np.asarray(nu, dtype=float)
    return 0.5 * float(nu @ (np.array(p.m) * nu))
