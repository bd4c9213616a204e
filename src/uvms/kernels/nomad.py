"""The Nomad's velocity loop (fig. 3.4): a saturated command and a first-order lag with
acceleration limits, stepped exactly over each plant step.

Kernels:

- ``lag_error(e0, tau, a_max, dt, e_dt, em1_dt)``: the error e = |c - w| over dt: it shrinks
  at a_max while e > a_max tau, then as e' = -e / tau. Returns (e(dt), integral of e over dt).
  e_dt = exp(-dt / tau), em1_dt = expm1(-dt / tau) precomputed (the unsaturated case).
- ``lag2(w0, w1, c0, c1, tau, a_max, dt, e_dt, em1_dt)``: the planar lag; (w0', w1', dx0, dx1).
- ``lag1(w0, c0, tau, a_max, dt, e_dt, em1_dt)``: the yaw-rate lag; (w', dx).
- ``nomad_step(nomad, eta, eta_dot, cmd, dt, e_dt, em1_dt)``: saturate the command
  (``v_max`` m/s on the planar speed, ``omega_max`` rad/s), then step eta (3,) (m, m, rad, w)
  and eta_dot (3,) in place. nomad: the record of :class:`uvms.scenarios.schema.NomadSpec`
  (tau_s s, v_max m/s, omega_max rad/s, a_max m/s^2, alpha_max rad/s^2). cmd: world velocity.
"""

from __future__ import annotations

import math

from uvms.kernels.jit import kernel

__all__ = ["lag_error", "lag2", "lag1", "nomad_step"]


@kernel
def lag_error(e0, tau, a_max, dt, e_dt, em1_dt):
    """(e at dt, integral of e over dt) of the lag error from e0 (fig. 3.4)."""
    e_knee = a_max * tau
    integral, rest, e_start = 0.0, dt, e0
    if e0 > e_knee:  # acceleration-limited first
        t1 = (e0 - e_knee) / a_max
        if dt <= t1:
            return e0 - a_max * dt, e0 * dt - 0.5 * a_max * dt * dt
        integral = e0 * t1 - 0.5 * a_max * t1 * t1
        rest, e_start = dt - t1, e_knee
    if rest == dt:  # e' = -e / tau: e = e0 exp(-t / tau)
        return e_start * e_dt, integral + e_start * tau * -em1_dt
    return e_start * math.exp(-rest / tau), integral + e_start * tau * -math.expm1(-rest / tau)


@kernel
def lag2(w0, w1, c0, c1, tau, a_max, dt, e_dt, em1_dt):
    """Exact step of the planar lag towards (c0, c1): (w0', w1', dx0, dx1)."""
    d0, d1 = c0 - w0, c1 - w1
    e0 = math.sqrt(d0 * d0 + d1 * d1)
    if e0 == 0.0:
        return c0, c1, c0 * dt, c1 * dt
    d0, d1 = d0 / e0, d1 / e0
    e, g = lag_error(e0, tau, a_max, dt, e_dt, em1_dt)
    return c0 - e * d0, c1 - e * d1, c0 * dt - g * d0, c1 * dt - g * d1


@kernel
def lag1(w0, c0, tau, a_max, dt, e_dt, em1_dt):
    """Exact step of the yaw-rate lag towards c0: (w', dx)."""
    e0 = abs(c0 - w0)
    if e0 == 0.0:
        return c0, c0 * dt
    d0 = (c0 - w0) / e0
    e, g = lag_error(e0, tau, a_max, dt, e_dt, em1_dt)
    return c0 - e * d0, c0 * dt - g * d0


@kernel
def nomad_step(nomad, eta, eta_dot, cmd, dt, e_dt, em1_dt):
    """Saturate cmd, then the exact lagged step of eta_dot and eta (in place) over dt."""
    c0, c1, c2 = cmd
    speed = math.hypot(c0, c1)
    v_max = nomad.v_max
    if speed > v_max:
        f = v_max / speed
        c0, c1 = c0 * f, c1 * f
    c2 = min(max(c2, -nomad.omega_max), nomad.omega_max)
    tau = nomad.tau_s
    w0, w1, dx0, dx1 = lag2(eta_dot[0], eta_dot[1], c0, c1, tau, nomad.a_max, dt, e_dt, em1_dt)
    w2, dx2 = lag1(eta_dot[2], c2, tau, nomad.alpha_max, dt, e_dt, em1_dt)
    eta[0] += dx0
    eta[1] += dx1
    eta[2] += dx2
    eta_dot[0], eta_dot[1], eta_dot[2] = w0, w1, w2
