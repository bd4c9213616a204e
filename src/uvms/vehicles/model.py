"""The vehicle model of a scenario's ``[rov]`` table: one model, (3.1) with restoring forces.

:func:`vehicle_model` gives the :class:`~uvms.vehicles.rov6.Rov6Params` the kernels of
:mod:`uvms.kernels.rov6` step for every platform: the BlueROV2 Heavy of a published set, or
the thesis's reduced model (3.12)-(3.14) as (3.1) restricted to surge, sway and yaw.
"""

from __future__ import annotations

import numpy as np

from uvms.scenarios.schema import RovSpec
from uvms.vehicles.rov6 import Rov6Params

__all__ = ["vehicle_model", "PARAMETER_SETS"]

#: ``rov.parameters`` -> the ``source`` of :meth:`uvms.vehicles.rov6.Rov6Params.bluerov2_heavy`.
PARAMETER_SETS = {"vonbenzon2022": "von_benzon2022", "wu2018": "wu2018"}


def vehicle_model(rov: RovSpec) -> Rov6Params:
    """The model (3.1) of ``rov``: the BlueROV2 Heavy of ``rov.parameters`` in the thesis's
    vehicle frame, or the reduced model as (3.1) restricted to the plane: M = diag(m1, m2, 1,
    1, 1, m3) (kg, kg m^2), D_lin = diag(d_lin) likewise, d_quad on x_v, y_v and about z_v, no
    restoring forces (W = B = 0). The unit entries belong to heave, roll and pitch, which
    carry no motion: the plant applies tau on X, Y and N only, and with a diagonal M a planar
    velocity stays planar under (3.1) (C(nu) nu has no z, roll or pitch part then)."""
    if rov.model == "bluerov2_heavy":
        return Rov6Params.bluerov2_heavy(source=PARAMETER_SETS[rov.parameters])
    m, dl, dq = rov.m, rov.d_lin, rov.d_quad
    return Rov6Params(
        M=np.diag([m[0], m[1], 1.0, 1.0, 1.0, m[2]]),
        D_lin=np.diag([dl[0], dl[1], 1.0, 1.0, 1.0, dl[2]]),
        d_quad=np.array([dq[0], dq[1], 0.0, 0.0, 0.0, dq[2]]), W=0.0, B=0.0,
    )  # fmt: skip
