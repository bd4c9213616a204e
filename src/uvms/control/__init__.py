"""Controllers: the PID (6.6), the arm's kinematic laws, the vehicle's reference and PID.

Thin wrappers over the kernels of :mod:`uvms.kernels` (where each law is written once), with
explicit state: ``state = ctl.init_state()``, ``state, out = ctl.step(state, inputs)``.
"""

from uvms.control.arm import ArmController, ArmInputs, ArmOutput
from uvms.control.pid import Pid, PidGains
from uvms.control.vehicle import VehicleController, VehicleInputs, VehicleOutput

__all__ = [
    "Pid",
    "PidGains",
    "ArmController",
    "ArmInputs",
    "ArmOutput",
    "VehicleController",
    "VehicleInputs",
    "VehicleOutput",
]
