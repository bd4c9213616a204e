"""The pieces of a run built from a scenario exactly as :func:`uvms.sim.simulate` builds them,
so the nodes compute what the in-process loop computes: the same parameter record
(:func:`uvms.sim.params.build_params`) for the same kernels."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uvms.arms.select import arm_of_scenario
from uvms.control.arm import ArmController
from uvms.control.vehicle import VehicleController
from uvms.frames import mounting_of
from uvms.scenarios.schema import Scenario
from uvms.sim.params import Params, build_params, build_surface, run_start
from uvms.sim.plant import Plant

__all__ = ["RunSetup", "build_setup"]


@dataclass(frozen=True)
class RunSetup:
    """Scenario, arm, mounting, surface, task, q* and the integer periods (plant ticks);
    params: the kernels' parameters of the run (record, pushes, noise table)."""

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
    params: Params

    def plant(self) -> Plant:
        return Plant(self.params)

    def arm_controller(self, spec=None) -> ArmController:
        s = self.scenario
        return ArmController(self.arm, self.mounting, spec or s.arm, s.tip_stiffness)

    def vehicle_controller(self) -> VehicleController:
        return VehicleController(self.arm, self.mounting, self.scenario.vehicle, self.q_star)


def build_setup(s: Scenario) -> RunSetup:
    """Check and build the run's pieces (ValueError naming the field, as simulate does).

    The arm and its mounting are the scenario's, as :func:`uvms.sim.simulate` takes them
    (:func:`uvms.arms.select.arm_of_scenario`, :func:`uvms.frames.mounting_of`): the thesis's
    Zebra-Zero on the Nomad, or a URDF chain (the Reach Alpha 5) on a 6-DOF vehicle actuated
    by ``"nomad"``, ``"wrench"`` or ``"thrusters"`` (docs/runtime.md). The nodes run the
    kernels: an option they do not have is refused here, naming it (both coordinations run:
    ``"contact"`` through the arm node's ContactState and the vehicle's ContactReference)."""
    arm, mounting = arm_of_scenario(s), mounting_of(s)
    dt = s.plant_dt_s
    q0, eta0, T_we0, task, q_star = run_start(s, arm, mounting)
    return RunSetup(
        s, arm, mounting, build_surface(s.surface), task,
        q_star, q0, eta0, T_we0[:3, 3], dt,
        round(s.arm.period_s / dt), round(s.vehicle.period_s / dt), round(s.duration_s / dt),
        build_params(s, arm, mounting),
    )  # fmt: skip
