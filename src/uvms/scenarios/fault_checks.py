"""Load-time check of a scenario's ``[[faults]]`` against its plant.

A ``thruster_fail`` fault needs thrusters (``rov.actuation = "thrusters"``): on the Nomad's
emulation or a wrench-actuated model it would change nothing, so it is refused when the
scenario is built, naming the table. Thrusters failed together must leave the others able
to produce every wrench (the allocation's B W B^T invertible), or the run could not go on:
refused too. Called by :class:`uvms.scenarios.schema.Scenario`.
"""

from __future__ import annotations

from typing import Any

__all__ = ["check_plant_faults"]


def check_plant_faults(scenario: Any) -> None:
    """Raise ``ValueError`` naming ``faults.I.kind`` (I 0-based, the loader's key path) for a
    ``thruster_fail`` fault of ``scenario`` (a :class:`~uvms.scenarios.schema.Scenario`)
    whose plant has no thrusters, or naming ``faults`` when the thrusters failed together at
    some fault's start leave a wrench the others cannot produce."""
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
    import numpy as np

    from uvms.vehicles.thrusters import allocation_pinv, bluerov2_heavy_thrusters

    layout = bluerov2_heavy_thrusters()
    for f in thr:  # the set failed together is largest at some fault's start
        alive = np.ones(layout.n)
        for g in thr:
            if g.start_s <= f.start_s < g.start_s + g.duration_s:
                alive[g.thruster - 1] = 0.0
        try:
            allocation_pinv(layout, alive)
        except ValueError:
            dead = ", ".join(str(i + 1) for i in np.flatnonzero(alive == 0.0))
            raise ValueError(
                f"faults: thrusters {dead} failed together (at {f.start_s:g} s) leave a wrench "
                "the others cannot produce"
            ) from None
