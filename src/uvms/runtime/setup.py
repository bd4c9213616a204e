"""The pieces of a run built from a scenario exactly as :func:`uvms.sim.simulate` builds them,
so the nodes compute what the in-process loop computes."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uvms.arms import zebra_zero
from uvms.contact import CompliantTip, Push
from uvms.control.arm import ArmController
from uvms.control.vehicle import VehicleController
from uvms.frames import pose_in_world, zenom_mounting
from uvms.scenarios.schema import Scenario
from uvms.sim.plant import Plant
from uvms.sim.simulate import _sensor_params, build_surface, preferred_posture
from uvms.tasks import task_from_spec
from uvms.vehicles import NomadParams, Rov3Params

__all__ = ["RunSetup", "build_setup"]


@dataclass(frozen=True)
class RunSetup:
    """Scenario, arm, mounting, surface, task, q* and the integer periods (plant ticks)."""

    scenario: Scenario
    arm: object
    mounting: object
    surface: object
    task: object
    q_star: np.ndarray
    q0: np.ndarray
    eta0: np.ndarray
    x_e0_w: np.ndarray
    dt: float
    n_arm: int
    n_veh: int
    n_ticks: int

    def plant(self) -> Plant:
        s = self.scenario
        pushes = tuple(Push(p.t_start_s, p.duration_s, p.force_n, p.rise_s) for p in s.pushes)
        T = s.arm.joint_time_constant_s if s.arm.joint_model == "first_order" else None
        return Plant(
            self.arm, self.mounting, self.surface, CompliantTip(s.tip_stiffness),
            _sensor_params(s), Rov3Params(s.rov.m, s.rov.d_lin, s.rov.d_quad),
            NomadParams(s.nomad.tau_s, s.nomad.v_max, s.nomad.omega_max, s.nomad.a_max,
                        s.nomad.alpha_max),
            pushes, self.dt, T,
        )  # fmt: skip

    def arm_controller(self, spec=None) -> ArmController:
        s = self.scenario
        return ArmController(self.arm, self.mounting, spec or s.arm, s.tip_stiffness)

    def vehicle_controller(self) -> VehicleController:
        return VehicleController(self.arm, self.mounting, self.scenario.vehicle, self.q_star)


def build_setup(s: Scenario) -> RunSetup:
    """Check and build the run's pieces (ValueError naming the field, as simulate does)."""
    arm, mounting = zebra_zero(), zenom_mounting()
    dt = s.plant_dt_s
    q0 = np.radians(np.array(s.q0_deg))
    if q0.shape != (arm.n,):
        raise ValueError(f"q0_deg: expected {arm.n} joints, got {q0.size}")
    if not arm.within_limits(q0):
        raise ValueError(f"q0_deg: {list(s.q0_deg)} is outside the joint limits")
    eta0 = np.array([s.vehicle0[0], s.vehicle0[1], math.radians(s.vehicle0[2])])
    T_we0 = pose_in_world(arm.fk(q0), eta0, mounting)
    axis = (None, None) if s.surface.kind != "cylinder" else (s.surface.point, s.surface.axis)
    task = task_from_spec(s.task, T_we0[:3, 3], T_we0[:3, :3], *axis)
    return RunSetup(
        s, arm, mounting, build_surface(s.surface), task,
        preferred_posture(arm, s.vehicle.posture), q0, eta0, T_we0[:3, 3], dt,
        round(s.arm.period_s / dt), round(s.vehicle.period_s / dt), round(s.duration_s / dt),
    )  # fmt: skip
