"""The vehicle controller of the lower computer, every 140 ms (sections 4.3, 6.4.3, 6.6).

1. Reference from the tool task and the preferred posture q* (4.48)-(4.50):
   ``R_wv^d* = R_we^d R_eb* R_bv`` and ``x_v^d = x_e^d - R_wv^d* (v_x_b + R_vb b_x_e*)``. The
   planar vehicle takes the heading of R_wv^d* about z (for R_wv of D.1,
   ``phi = atan2(R[1, 0], R[0, 0]) + pi/2``), unwrapped so it is continuous in time.
2. Hysteresis (6.5), optional: ``x_v^d = Gamma x_v^d* + (1 - Gamma) x_v``, Gamma switching on
   when w(q) < w_low and off when w(q) > w_high (fig. 6.6).
3. Force alignment (4.51)-(4.57), optional: the measured force carried to v; above the
   threshold F (4.54) the heading reference becomes ``phi* + mu``, mu through H(s) = 1/(1+Ts)
   (6.6). Only the heading changes (4.55).
4. PID (6.7) on ``v_e_v = R_vw (eta_bar^d - eta)``, the yaw error wrapped to [-pi, pi).

On mu: (4.52) adds the force's angle in the vehicle frame, ``v_phi_f``, to phi*. As the
vehicle turns towards a force fixed in w, v_phi_f shrinks by the same angle, and the loop
settles half-way (phi - phi* = v_phi_f0 / 2). Here mu is the angle of the force's source
in w relative to phi*, ``mu = wrap(phi + v_phi_f - phi*)``, which equals (4.52) at the instant
the force appears and settles with the vehicle facing the force, as the thesis intends.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from uvms.arms.base import Arm
from uvms.arms.manipulability import manipulability
from uvms.control.kinematic import wrap_angle
from uvms.control.pid import Pid, PidGains
from uvms.frames import Mounting, R_wv
from uvms.scenarios.schema import VehicleSpec
from uvms.tasks import Reference

__all__ = ["VehicleInputs", "VehicleOutput", "VehicleController", "heading_of"]


def heading_of(R_wv_: np.ndarray) -> float:
    """Heading phi (rad) of D.1 of a vehicle orientation (3, 3), its rotation about z only."""
    return float(wrap_angle(math.atan2(R_wv_[1, 0], R_wv_[0, 0]) + math.pi / 2))


class VehicleInputs(NamedTuple):
    """eta: (3,) vehicle pose (m, m, rad). q: (n,) joints (rad). wrench_p: (6,) measured
    wrench on the tool, wrist frame (N, N m). ref: the tool reference now."""

    eta: np.ndarray
    q: np.ndarray
    wrench_p: np.ndarray
    ref: Reference


class VehicleOutput(NamedTuple):
    """tau: (3,) control (N, N, N m) in v (6.7). eta_ref: (3,) reference (4.58).
    mu: filtered heading offset (rad). moving: Gamma of (6.5). f_v: (3,) measured force in v."""

    tau: np.ndarray
    eta_ref: np.ndarray
    mu: float
    moving: bool
    f_v: np.ndarray


class VehicleController:
    """Coordinated vehicle control (4.48)-(4.59), (6.5), (6.7).

    arm, mounting: the arm and T_vb (D.2). spec: gains and options. q_star: (n,) preferred
    posture (rad, 6.4 or the optimum). Call :meth:`reset`, then :meth:`step` every period.
    """

    def __init__(self, arm: Arm, mounting: Mounting, spec: VehicleSpec, q_star: np.ndarray) -> None:
        self.arm, self.mounting, self.spec = arm, mounting, spec
        self.q_star = np.array(q_star, dtype=float)
        T_be = arm.fk(self.q_star)
        self.R_be_star = T_be[:3, :3]
        self.x_e_b_star = T_be[:3, 3]  # (4.50)
        self.w_star = self.manipulability(self.q_star)
        g = spec.gains
        self.pid = Pid(PidGains.of(g.kp, g.ki, g.kd), spec.period_s)
        self.a_filter = math.exp(-spec.period_s / spec.alignment_filter_s)  # H(s), exact ZOH

    def manipulability(self, q: np.ndarray) -> float:
        """|det J_p| of the arm joints at q (6.3): w of the wrist position Jacobian."""
        return manipulability(self.arm.jacobian(q, point="wrist")[:3, :3])

    def reset(self) -> None:
        """Zero the integrator, the filter, the hysteresis switch and the heading unwrap."""
        self.pid.reset()
        self.mu = 0.0
        self.moving = not self.spec.hysteresis
        self.phi_prev: float | None = None

    def reference(self, ref: Reference) -> tuple[np.ndarray, float]:
        """(x_v^d (2,) m, phi* rad) from the tool reference and q* (4.48)-(4.50)."""
        M = self.mounting
        R_star = ref.R_we @ self.R_be_star.T @ M.R_vb.T  # (4.49)
        phi = heading_of(R_star)
        if self.phi_prev is not None:
            phi = self.phi_prev + float(wrap_angle(phi - self.phi_prev))
        self.phi_prev = phi
        x_v = ref.x_w - R_wv(phi) @ (M.x_b_v + M.R_vb @ self.x_e_b_star)  # (4.48)
        return x_v[:2], phi

    def step(self, inp: VehicleInputs) -> VehicleOutput:
        """Control tau for this period (Eqs. 4.48-4.59, 6.5, 6.7)."""
        s = self.spec
        eta = np.asarray(inp.eta, dtype=float)
        if self.phi_prev is None:  # unwrap the heading reference next to the vehicle's own
            self.phi_prev = float(eta[2])
        x_ref, phi_star = self.reference(inp.ref)
        if s.hysteresis:  # (6.5), fig. 6.6
            w = self.manipulability(np.asarray(inp.q, dtype=float))
            if self.moving and w > s.w_high_ratio * self.w_star:
                self.moving = False
            elif not self.moving and w < s.w_low_ratio * self.w_star:
                self.moving = True
            if not self.moving:
                x_ref = eta[:2].copy()
        # force alignment (4.51)-(4.57): the measured force in v
        R_vp = self.mounting.R_vb @ self.arm.fk_wrist(np.asarray(inp.q, dtype=float))[:3, :3]
        f_v = R_vp @ np.asarray(inp.wrench_p[:3], dtype=float)
        mu_raw = 0.0
        if s.alignment and math.hypot(f_v[0], f_v[1]) >= s.alignment_threshold_n:  # (4.54)
            # the force's source lies along -f_v; its angle from the front +y_v, about +z
            phi_f = math.atan2(f_v[0], -f_v[1])
            mu_raw = float(wrap_angle(eta[2] + phi_f - phi_star))
        if s.alignment:
            self.mu = self.a_filter * self.mu + (1.0 - self.a_filter) * mu_raw  # H(s) (6.6)
        eta_ref = np.array([x_ref[0], x_ref[1], phi_star + self.mu])  # (4.58)
        e_w = eta_ref - eta
        e_w[2] = float(wrap_angle(e_w[2]))
        R_vw2 = R_wv(eta[2])[:2, :2].T
        e_v = np.array([*(R_vw2 @ e_w[:2]), e_w[2]])  # (4.59): v_e_v = R_vw w_e_v
        tau = self.pid.step(e_v)  # (6.7)
        return VehicleOutput(tau, eta_ref, self.mu, self.moving, f_v)
