"""Controllers: the PID (6.6), the arm's kinematic laws, the vehicle's reference and PID."""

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
