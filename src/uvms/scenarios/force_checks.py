"""Load-time check of the force set point against the force limit and the sensor's range.

A set force the arm may not reach is refused when the scenario is built, before any run: at
``task.force_n >= arm.force_limit_n`` the protective stop (docs/safety.md) ends every run on
contact, and at ``task.force_n >=`` the sensor's range the reading saturates at the range, so
the force loop would push blind. Called by :class:`uvms.scenarios.schema.Scenario`.
"""

from __future__ import annotations

import math
from typing import Any

__all__ = ["check_force_set_point"]

_AXES = ("f_x", "f_y", "f_z")


def check_force_set_point(scenario: Any) -> None:
    """Raise ``ValueError`` naming ``task.force_n`` when ``scenario`` cannot press with it.

    scenario: a :class:`~uvms.scenarios.schema.Scenario` (its ``task``, ``arm`` and
    ``sensor`` tables). task.force_n (N, along the tool axis, Eq. 6.1) must be below
    ``arm.force_limit_n`` (N, on the measured ``|f_p|``) and below the sensor's range
    ``sensor.saturation`` (N per channel, wrist frame p; 0 = no limit). For the Zebra-Zero
    in closed form the tool axis is the wrist's z (appendix D: e is p moved by L3 along z),
    so the set force is read on f_z alone. For a URDF arm the tool axis in p is the URDF's;
    the check then refuses only a force that no direction could read, ``force_n >=
    |(s_x, s_y, s_z)|``, with every force channel limited.
    """
    f_d = scenario.task.force_n
    if f_d <= 0.0:
        return
    limit = scenario.arm.force_limit_n
    if f_d >= limit:
        raise ValueError(
            f"task.force_n: {f_d:g} N is not below arm.force_limit_n = {limit:g} N; the "
            "protective stop would end the run at contact (lower task.force_n or raise "
            "arm.force_limit_n)"
        )
    sat = scenario.sensor.limit[:3]  # inf: no limit (SensorSpec.limit)
    if scenario.arm.urdf is None:
        axes, reach = (2,), sat[2]
    else:
        axes, reach = (0, 1, 2), math.hypot(*sat)  # inf when any channel has no limit
    if f_d >= reach:
        names = ", ".join(f"{_AXES[i]} = {sat[i]:g} N" for i in axes)
        raise ValueError(
            f"task.force_n: {f_d:g} N is not below the force sensor's range (sensor.saturation "
            f"{names}); the reading would saturate and the force loop push blind (lower "
            "task.force_n or raise sensor.saturation)"
        )
