"""The Nomad's velocity loop of fig. 3.4 written as an ODE, the reference the exact step of
:func:`uvms.vehicles.nomad_step` (the kernel :func:`uvms.kernels.nomad.nomad_step`) is checked
against: ``w_dot = sat_a((sat_v(cmd) - w) / tau_s)``, ``eta_dot = w``, written out here."""

from __future__ import annotations

import numpy as np


def saturated(v: np.ndarray, v_max: float, omega_max: float) -> np.ndarray:
    """The planar part scaled to norm <= v_max, the yaw part clipped to +-omega_max."""
    c = np.array(v, dtype=float)
    speed = float(np.hypot(c[0], c[1]))
    if speed > v_max:
        c[:2] *= v_max / speed
    c[2] = np.clip(c[2], -omega_max, omega_max)
    return c


def nomad_ode(x: np.ndarray, params, cmd_w: np.ndarray) -> np.ndarray:
    """(6,) d/dt of x = (eta, eta_dot) for the command cmd_w (3,) held (fig. 3.4)."""
    w = x[3:]
    acc = (saturated(cmd_w, params.v_max, params.omega_max) - w) / params.tau_s
    acc = saturated(acc, params.a_max, params.alpha_max)
    return np.concatenate((w, acc))
