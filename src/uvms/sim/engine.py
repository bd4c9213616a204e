"""Which engine runs a scenario: :func:`resolve_engine`, and what the kernels do not have,
:func:`unsupported_option`.

Beneath both loops that run a scenario: the kernels' (:func:`uvms.sim.simulate`) and the
Python loop on the MuJoCo plant (:func:`uvms.sim.mujoco_run.simulate_mujoco`), which refuses
the same runs.
"""

from __future__ import annotations

from uvms.arms.base import Arm
from uvms.arms.urdf import UrdfArm
from uvms.arms.zebra_zero import ZebraZero
from uvms.frames import Mounting
from uvms.scenarios.schema import Scenario

__all__ = ["ENGINES", "PLANTS", "unsupported_option", "unsupported_plant", "resolve_engine"]

ENGINES = ("auto", "compiled", "python")
PLANTS = ("internal", "mujoco")


def unsupported_plant(s: Scenario, plant: str) -> str | None:
    """Why ``plant`` cannot run ``s`` ("plant: ..."), or None. The MuJoCo plant's model is the
    thesis's Nomad: a 6-DOF vehicle (``rov.actuation`` other than "nomad") has none yet."""
    if plant not in PLANTS:
        return f"plant: expected one of {', '.join(PLANTS)}, got {plant!r}"
    if plant == "mujoco" and s.rov.actuation != "nomad":
        return (
            f'plant: the MuJoCo plant models the thesis\'s Nomad (rov.actuation = "nomad"); '
            f"this scenario's vehicle is the 6-DOF {s.rov.model} actuated by "
            f'{s.rov.actuation!r}, which has no MuJoCo model yet (use plant = "internal")'
        )
    return None


def unsupported_option(s: Scenario, arm: Arm | None, mounting: Mounting | None) -> str | None:
    """The first option of this run the kernels do not have, or None.

    Kernels: the Zebra-Zero (any :class:`ZebraZeroParams`) in closed form, or a serial arm of
    3 to 6 joints from URDF (:class:`UrdfArm`, the chain kernel; fewer than six: the tool
    point only), on any :class:`Mounting`, with every option of the scenario (both laws,
    every orientation and control frame; the decoupled law and the open-loop wrist need a
    spherical wrist, checked when the run's parameters are built). Not: another arm class,
    a chain of another length.
    """
    if arm is not None and type(arm) not in (ZebraZero, UrdfArm):
        return (
            f"arm: {type(arm).__name__} (the kernels have the Zebra-Zero in closed form and "
            "serial arms from URDF, uvms.arms.UrdfArm)"
        )
    if isinstance(arm, UrdfArm) and not 3 <= arm.n <= 6:
        return f"arm: a UrdfArm of {arm.n} joints (the loop runs arms of 3 to 6 joints)"
    if mounting is not None and type(mounting) is not Mounting:
        return f"mounting: {type(mounting).__name__} (expected a uvms.frames.Mounting)"
    return None


def resolve_engine(
    engine: str, s: Scenario, arm: Arm | None = None, mounting: Mounting | None = None
) -> str:
    """ "compiled" or "python" for ``engine`` ("auto" is compiled).

    Raises ValueError naming ``engine`` for an unknown name, or naming the option when the
    run needs one the kernels lack (:func:`unsupported_option`), whatever the engine.
    """
    if engine not in ENGINES:
        raise ValueError(f"engine: expected one of {', '.join(ENGINES)}, got {engine!r}")
    reason = unsupported_option(s, arm, mounting)
    if reason is not None:
        raise ValueError(f"{reason}: not in the kernels yet (no engine runs it)")
    return "python" if engine == "python" else "compiled"
