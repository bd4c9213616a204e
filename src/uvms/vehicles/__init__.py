"""Vehicle models: the reduced 3-DOF ROV (3.11-3.14), the full 6-DOF ROV (3.1), the Nomad (3.3.3).

The two ROV modules share function names (``nu_dot``, ``steady_velocity``, ...); import them
as modules (``from uvms.vehicles import rov3, rov6``). The parameter and state classes and the
Nomad and integrator functions are exported here directly.
"""

from uvms.vehicles import integrate, nomad, rov3, rov6
from uvms.vehicles.integrate import (
    RK4_REAL_AXIS_LIMIT,
    rk4_amplification,
    rk4_stable_dt,
    rk4_stable_dt_nomad,
    rk4_stable_dt_rov3,
    rk4_stable_dt_rov6,
)
from uvms.vehicles.nomad import NomadParams, NomadState, nomad_step, rov_emulation_command
from uvms.vehicles.rov3 import Rov3Params
from uvms.vehicles.rov6 import Rov6Params, rigid_body_mass_matrix

__all__ = [
    "integrate",
    "nomad",
    "rov3",
    "rov6",
    "Rov3Params",
    "Rov6Params",
    "rigid_body_mass_matrix",
    "NomadParams",
    "NomadState",
    "nomad_step",
    "rov_emulation_command",
    "RK4_REAL_AXIS_LIMIT",
    "rk4_amplification",
    "rk4_stable_dt",
    "rk4_stable_dt_nomad",
    "rk4_stable_dt_rov3",
    "rk4_stable_dt_rov6",
]
