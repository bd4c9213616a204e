"""The Nomad XR4000 base that emulates the ROV (thesis section 3.3.3, figs. 3.4 and 3.5).

The Nomad takes a world-frame velocity command ``cmd_w = (x_dot, y_dot, phi_dot)`` (m/s, m/s,
rad/s) and its own fast wheel loop follows it (fig. 3.4, identified by step responses in Nunes et
al. 2002). Here that loop is a first-order lag with time constant ``tau_s``, a speed limit (the
command is saturated: ``|(x_dot, y_dot)| <= v_max``, ``|phi_dot| <= omega_max``) and an
acceleration limit (``|d/dt (x_dot, y_dot)| <= a_max``, ``|d/dt phi_dot| <= alpha_max``):

    w_dot = sat_a((sat_v(cmd_w) - w) / tau_s),        eta_dot = w,

with ``w`` the actual world velocity and ``eta = (x, y, phi)`` the pose of (3.15), (D.1). The
translational limits act on the norm of the planar vector (the base is holonomic), the
rotational ones on phi_dot. With the command held over a step, ``w`` moves on the straight
segment towards the saturated command, at the limited rate ``a_max`` while the lag would ask for
more and then exponentially; :func:`nomad_step` integrates this exactly (no step-size limit).

The model is written once, in the kernel :func:`uvms.kernels.nomad.nomad_step` (saturation,
the exact lagged step); :func:`nomad_step` here is its wrapper for NumPy callers, and
:func:`rov_emulation_command` the command of fig. 3.5 by :func:`uvms.kernels.linalg.mv`. Its
parameters are declared once, as the scenario's ``[nomad]`` table
(:class:`uvms.scenarios.schema.NomadSpec`; :data:`NomadParams` is that class).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from uvms import _validate
from uvms.kernels import linalg, records
from uvms.kernels import nomad as nomad_kernels
from uvms.kernels.records import floats
from uvms.scenarios.schema import NomadSpec

__all__ = ["NomadParams", "NomadState", "nomad_step", "rov_emulation_command"]


NomadParams = NomadSpec
"""The Nomad's velocity loop (fig. 3.4): the schema's :class:`uvms.scenarios.schema.NomadSpec`
itself (tau_s, v_max, omega_max, a_max, alpha_max; defaults and validation there)."""


_records = functools.lru_cache(maxsize=64)(records.record)  # per value of a frozen spec


def _record(params: NomadSpec) -> np.record:
    """The kernels' record of ``params``, made once per value (the kernel only reads it)."""
    if not isinstance(params, NomadSpec):
        raise TypeError(f"params: expected a NomadSpec, got {type(params).__name__}")
    return _records(params)


@dataclass(frozen=True, eq=False)
class NomadState:
    """State of the Nomad: pose and actual world velocity.

    eta: (3,) pose ``(x, y, phi)`` in the world frame (m, m, rad), Eq. (3.15), (D.1).
    eta_dot: (3,) actual velocity ``(x_dot, y_dot, phi_dot)`` in the world frame (m/s, rad/s).
    """

    eta: np.ndarray = (0.0, 0.0, 0.0)  # type: ignore[assignment]
    eta_dot: np.ndarray = (0.0, 0.0, 0.0)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        object.__setattr__(self, "eta", _validate.vector("eta", self.eta, 3))
        object.__setattr__(self, "eta_dot", _validate.vector("eta_dot", self.eta_dot, 3))


def nomad_step(params: NomadSpec, state: NomadState, cmd_w: np.ndarray, dt: float) -> NomadState:
    """Advance the Nomad by dt (s) with the command held constant (zero-order hold), exactly.

    The planar velocity and the yaw rate each move straight towards the saturated command:
    first at the acceleration limit while ``|c - w| > a_max tau_s``, then with the exponential
    ``e(t) = e(t1) exp(-(t - t1)/tau_s)``; the pose gets the exact integral of that velocity.
    Hence any dt is stable and ``nomad_step(dt)`` equals two ``nomad_step(dt / 2)``.

    params: the velocity loop (:class:`uvms.scenarios.schema.NomadSpec`). cmd_w: (3,) world
    velocity command (m/s, m/s, rad/s), e.g. from :func:`rov_emulation_command`. Returns the
    new :class:`NomadState`.
    """
    record = _record(params)
    dt = _validate.positive("dt", dt)
    c = _validate.vector("cmd_w", cmd_w, 3)
    eta, eta_dot = np.array(state.eta, dtype=float), np.array(state.eta_dot, dtype=float)
    x = -dt / params.tau_s
    nomad_kernels.nomad_step(record, eta, eta_dot, (float(c[0]), float(c[1]),
                             float(c[2])), dt, math.exp(x), math.expm1(x))  # fmt: skip
    return NomadState(eta=eta, eta_dot=eta_dot)


def rov_emulation_command(R_wv: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """Nomad command of the emulated ROV: its body velocity rotated into the world (fig. 3.5).

    ``cmd_w = R_wv @ nu``: since z_v stays parallel to z_w, the reduced vector ``(u, v, r)`` is
    rotated directly (section 3.3.3) and the yaw rate passes unchanged, ``phi_dot = r``.
    R_wv: (3, 3) planar attitude of (D.1), third row and column ``(0, 0, 1)``.
    nu: (3,) body velocity ``(u, v, r)`` in frame v (m/s, m/s, rad/s). Returns (3,) (world).
    """
    R_wv = _validate.matrix("R_wv", R_wv, (3, 3))
    if not (np.allclose(R_wv[2], [0.0, 0.0, 1.0]) and np.allclose(R_wv[:, 2], [0.0, 0.0, 1.0])):
        raise ValueError("R_wv: must be a rotation about z (z_v parallel to z_w), as in (D.1)")
    nu = _validate.vector("nu", nu, 3)
    return np.array(linalg.mv(floats(R_wv, 9), floats(nu, 3)))
