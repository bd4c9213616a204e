"""The pieces of a run built from a scenario exactly as :func:`uvms.sim.simulate` builds them,
so the nodes compute what the in-process loop computes: the same parameter record
(:func:`uvms.sim.params.build_params`) for the same kernels."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uvms.arms import zebra_zero
from uvms.control.arm import ArmController, kernel_unsupported
from uvms.control.vehicle import VehicleController
from uvms.frames import zenom_mounting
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

    The nodes run the kernels: an option they do not have yet is refused here, naming it
    (both coordinations run: ``"contact"`` through the arm node's ContactState and the
    vehicle's ContactReference, docs/runtime.md)."""
    if s.rov.actuation != "nomad" or s.arm.urdf is not None:
        raise ValueError(
            "rov.actuation: the runtime's nodes run the thesis's ZENOM (the Zebra-Zero on the "
            f"Nomad); this scenario's vehicle is {s.rov.model!r} actuated by "
            f"{s.rov.actuation!r}{' with a URDF arm' if s.arm.urdf else ''}, which the "
            "simulator runs (uvms run) and the nodes do not yet"
        )
    arm, mounting = zebra_zero(), zenom_mounting()
    why = kernel_unsupported(arm, mounting, s.arm)
    if why is not None:
        raise ValueError(f"{why}: the runtime's kernels do not have this option yet")
    dt = s.plant_dt_s
    q0, eta0, T_we0, task, q_star = run_start(s, arm, mounting)
    return RunSetup(
        s, arm, mounting, build_surface(s.surface), task,
        q_star, q0, eta0, T_we0[:3, 3], dt,
        round(s.arm.period_s / dt), round(s.vehicle.period_s / dt), round(s.duration_s / dt),
        build_params(s, arm, mounting),
    )  # fmt: skip
