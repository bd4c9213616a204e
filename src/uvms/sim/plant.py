"""The plant: arm joints, the emulated ROV driving the Nomad, the tip's contact, the sensor.

One :meth:`Plant.step` advances every part by the plant period dt with the controllers'
outputs held (zero-order hold):

- joints: ideal velocity tracking ``q_dot = u`` (4.22) or a first-order inner loop
  ``q_ddot = (u - q_dot) / T`` (fig. 4.2), clamped to the joint limits;
- ROV emulation (fig. 3.5): ``M nu_dot + C nu + D nu = tau + tau_E`` (3.8), RK4, then the Nomad
  follows ``R_wv nu`` through its own fast loop (exact step);
- contact: the rigid tool point against the surface gives ``K delta n`` (D.3), plus pushes;
  the wrench on the tool, in the wrist frame, goes through the sensor model (6.2);
- ``tau_E``: the measured wrench carried to the vehicle (4.51), as the ZENOM's emulation did.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uvms.arms.base import Arm
from uvms.contact import (
    CompliantTip,
    ForceSensorParams,
    Push,
    Surface,
    contact,
    contact_wrench_in_wrist,
    push_force,
    sensor_init,
    sensor_step,
)
from uvms.contact.reaction import planar_wrench, wrench_on_vehicle
from uvms.frames import Mounting, R_wv
from uvms.vehicles import NomadParams, NomadState, Rov3Params, nomad_step, rk4_step, rov3

__all__ = ["PlantState", "Plant"]


@dataclass
class PlantState:
    """Everything that evolves in the plant (SI units, world frame unless named).

    q, q_dot: (n,) joints (rad, rad/s). nomad: pose and world velocity of the base.
    nu: (3,) emulated ROV body velocity in v. sensor: the sensor model's state.
    reading: the last sensor reading. tau_E: (3,) planar contact wrench on the vehicle in v.
    x_rigid_w: (3,) rigid tool point; tip: the last :class:`uvms.contact.Contact`.
    push_w: (3,) push force on the tool now. joint_limited: a joint hit a limit this step.
    """

    q: np.ndarray
    q_dot: np.ndarray
    nomad: NomadState
    nu: np.ndarray
    sensor: object
    reading: object
    tau_E: np.ndarray
    tau_E6: np.ndarray
    x_rigid_w: np.ndarray
    tip: object
    push_w: np.ndarray
    joint_limited: bool = False


class Plant:
    """The ZENOM's physics for the simulator. surface may be None (no contact)."""

    def __init__(
        self,
        arm: Arm,
        mounting: Mounting,
        surface: Surface | None,
        tip: CompliantTip,
        sensor: ForceSensorParams,
        rov: Rov3Params,
        nomad: NomadParams,
        pushes: tuple[Push, ...],
        dt: float,
        joint_time_constant: float | None,
    ) -> None:
        self.arm, self.mounting, self.surface, self.tip = arm, mounting, surface, tip
        self.sensor_params, self.rov, self.nomad_params = sensor, rov, nomad
        self.pushes, self.dt, self.T_joint = pushes, dt, joint_time_constant

    def _measure(self, q: np.ndarray, nomad: NomadState, t: float, state_sensor, first: bool):
        """Contact, push and sensor at (q, pose, t); returns the pieces of a PlantState."""
        M = self.mounting
        T_bp, T_be = self.arm.fk_wrist(q), self.arm.fk(q)
        R_wv_ = R_wv(float(nomad.eta[2]))
        x_v = np.array([nomad.eta[0], nomad.eta[1], 0.0])
        R_wb = R_wv_ @ M.R_vb
        x_b_w = x_v + R_wv_ @ M.x_b_v
        x_rigid = x_b_w + R_wb @ T_be[:3, 3]
        x_p = x_b_w + R_wb @ T_bp[:3, 3]
        R_wp = R_wb @ T_bp[:3, :3]
        if self.surface is None:
            tip_c = None
            force_w, x_c = np.zeros(3), x_rigid
        else:
            tip_c = contact(self.tip, self.surface, x_rigid)
            force_w, x_c = tip_c.force_w, tip_c.x_tip_w
        push_w = push_force(self.pushes, t) if self.pushes else np.zeros(3)
        wrench_p = contact_wrench_in_wrist(R_wp, x_p, force_w + push_w, x_c)
        if first:
            state_sensor = sensor_init(self.sensor_params, t, wrench_p)
        reading, state_sensor = sensor_step(self.sensor_params, state_sensor, wrench_p, t)
        R_vp = M.R_vb @ T_bp[:3, :3]
        x_p_v = M.x_b_v + M.R_vb @ T_bp[:3, 3]
        tau_E6 = wrench_on_vehicle(R_vp, x_p_v, reading.wrench[:3], reading.wrench[3:])
        return x_rigid, tip_c, push_w, state_sensor, reading, tau_E6

    def initial_state(self, q0: np.ndarray, eta0: np.ndarray) -> PlantState:
        """At rest at q0 (rad) and eta0 (m, m, rad), sensor settled on the initial contact."""
        nomad = NomadState(eta0, np.zeros(3))
        q0 = np.array(q0, dtype=float)
        x, tip_c, push_w, s, reading, tau_E6 = self._measure(q0, nomad, 0.0, None, True)
        return PlantState(
            q0, np.zeros(self.arm.n), nomad, np.zeros(3), s, reading,
            planar_wrench(tau_E6), tau_E6, x, tip_c, push_w,
        )  # fmt: skip

    def step(self, st: PlantState, u: np.ndarray, tau: np.ndarray, t_next: float) -> PlantState:
        """Advance by dt to time ``t_next`` with joint command u (n,) and ROV control tau (3,)."""
        dt, arm = self.dt, self.arm
        if self.T_joint is None:
            q_dot = u
        else:  # first-order inner velocity loop, exact for u held over dt
            a = np.exp(-dt / self.T_joint)
            q_dot = u + (st.q_dot - u) * a
        q = st.q + q_dot * dt
        q_c = np.clip(q, arm.q_min, arm.q_max)
        limited = bool(np.any(q_c != q))
        if limited:
            q_dot = np.where(q_c != q, 0.0, q_dot)
        tau_total = np.asarray(tau, dtype=float) + st.tau_E
        nu = rk4_step(lambda x: rov3.nu_dot(self.rov, x, tau_total), st.nu, dt)
        cmd = R_wv(float(st.nomad.eta[2])) @ nu  # fig. 3.5
        nomad = nomad_step(self.nomad_params, st.nomad, cmd, dt)
        x, tip_c, push_w, s, reading, tau_E6 = self._measure(q_c, nomad, t_next, st.sensor, False)
        return PlantState(
            q_c, q_dot, nomad, nu, s, reading, planar_wrench(tau_E6), tau_E6, x, tip_c,
            push_w, limited,
        )  # fmt: skip
