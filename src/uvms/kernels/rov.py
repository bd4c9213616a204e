"""The emulated ROV: the reduced planar model (3.8) with (3.12)-(3.14), stepped by RK4.

Kernels:

- ``nu_dot(rov, nu, tau)``: (3.8) with g = 0, ``M nu_dot = tau - C(nu) nu - D(nu) nu``.
  rov: the record of :class:`uvms.scenarios.schema.RovSpec` (fields ``m``, ``d_lin``,
  ``d_quad``, each (3,): kg, kg, kg m^2; N s/m ...; N s^2/m^2 ...). nu: (u, v, r) body
  velocity in v (m/s, m/s, rad/s). tau: (X, Y, N) in v (N, N, N m). Returns nu_dot (3-tuple).
- ``rk4_nu(rov, nu, tau, dt)``: one classical RK4 step of (3.8) over dt (s), tau held.
"""

from __future__ import annotations

from uvms.kernels.jit import kernel

__all__ = ["nu_dot", "rk4_nu"]


@kernel
def nu_dot(rov, nu, tau):
    """(3.8), g = 0: ``(tau - C(nu) nu - D(nu) nu) / M`` of the diagonal model (3.12)-(3.14)."""
    u, v, r = nu
    m = rov.m
    dl = rov.d_lin
    dq = rov.d_quad
    m1, m2 = m[0], m[1]
    c = (-m2 * v * r, m1 * u * r, m2 * v * u + (-m1 * u) * v)  # C(nu) nu (3.13)
    out0 = (tau[0] - c[0] - (dl[0] + dq[0] * abs(u)) * u) / m[0]  # D(nu) nu (3.14)
    out1 = (tau[1] - c[1] - (dl[1] + dq[1] * abs(v)) * v) / m2
    out2 = (tau[2] - c[2] - (dl[2] + dq[2] * abs(r)) * r) / m[2]
    return (out0, out1, out2)


@kernel
def rk4_nu(rov, nu, tau, dt):
    """nu after dt (s) by classical RK4 of :func:`nu_dot`, tau held over the step."""
    h = 0.5 * dt
    k1 = nu_dot(rov, nu, tau)
    k2 = nu_dot(rov, (nu[0] + h * k1[0], nu[1] + h * k1[1], nu[2] + h * k1[2]), tau)
    k3 = nu_dot(rov, (nu[0] + h * k2[0], nu[1] + h * k2[1], nu[2] + h * k2[2]), tau)
    k4 = nu_dot(rov, (nu[0] + dt * k3[0], nu[1] + dt * k3[1], nu[2] + dt * k3[2]), tau)
    w = dt / 6.0
    return (
        nu[0] + w * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        nu[1] + w * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        nu[2] + w * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
    )
