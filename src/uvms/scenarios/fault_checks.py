"""Load-time check of a scenario's ``[[faults]]`` against its plant.

A ``thruster_fail`` fault needs thrusters (``rov.actuation = "thrusters"``): on the Nomad's
emulation or a wrench-actuated model it would change nothing, so it is refused when the
scenario is built, naming the table. (That the thrusters failed together leave the others
able to produce every wrench is checked with the thrusters' geometry, when the run's
parameters are built: :func:`uvms.sim.params.check_thruster_faults`.) Called by
:class:`uvms.scenarios.schema.Scenario`.
"""

from __future__ import annotations

from typing import Any

__all__ = ["check_plant_faults"]


def check_plant_faults(scenario: Any) -> None:
    """Raise ``ValueError`` naming ``faults.I.kind`` (I 0-based, the loader's key path) for a
    ``thruster_fail`` fault of ``scenario`` (a :class:`~uvms.scenarios.schema.Scenario`)
    whose plant has no thrusters."""
    thr = [f for f in scenario.faults if f.kind == "thruster_fail"]
    if not thr:
        return
    if scenario.rov.actuation != "thrusters":
        i = next(i for i, f in enumerate(scenario.faults) if f.kind == "thruster_fail")
        raise ValueError(
            f"faults.{i}.kind: 'thruster_fail' needs thrusters, and this scenario's vehicle is "
            f"actuated by {scenario.rov.actuation!r}; set rov.actuation = \"thrusters\" "
            "(the BlueROV2 Heavy, e.g. the built-in hull-cleaning)"
        )
