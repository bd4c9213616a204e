"""The kernels' parameter record for the public controllers, built from their own arguments.

The kernels of :mod:`uvms.kernels.arm` and :mod:`uvms.kernels.vehicle` read a run's
parameter record ``p`` (``p.arm``, ``p.vehicle``, ``p.geom``, ``p.mount``, ``p.d``, ...), the
one :func:`uvms.sim.params.build_params` makes from a scenario. A controller built from an
arm, a mounting and its spec (:class:`uvms.control.ArmController`,
:class:`uvms.control.VehicleController`) gets the same record here: its own tables in their
places, the scenario's defaults in the others (which these kernels do not read), and the
derived numbers (:class:`uvms.sim.params.Derived`) it needs. Same fields, same dtype as the
simulator's, so the kernels compiled for one serve the other. The arm is the Zebra-Zero in
closed form (``p.d.arm_kind`` ARM_CLOSED_FORM) or a six-joint URDF chain (ARM_CHAIN, its
record by :func:`uvms.arms.chain_params.chain_params`, its limits in ``p.geom``).
"""

from __future__ import annotations

import math

import numpy as np

from uvms.arms.chain_params import ChainParams, chain_params
from uvms.arms.urdf import UrdfArm
from uvms.arms.zebra_zero import ZebraZero
from uvms.frames import Mounting
from uvms.kernels import records
from uvms.kernels.inject import FaultTable
from uvms.scenarios.schema import (
    TIP_STIFFNESS,
    ArmSpec,
    NomadSpec,
    RovSpec,
    SensorSpec,
    StabilitySpec,
    SurfaceSpec,
    TaskSpec,
    ThrusterSpec,
    ToolSpec,
    VehicleSpec,
)
from uvms.sim.params import (
    LOOP_JOINTS,
    Derived,
    arm_part,
    platform_records,
    posture_numbers,
    qdd_max_of,
)

__all__ = ["controller_params", "LOOP_JOINTS"]


def _chain_of(arm: ZebraZero | UrdfArm) -> ChainParams | None:
    """None for the Zebra-Zero, the chain of a six-joint URDF arm; ValueError naming ``arm``
    (or ``arm.urdf``) for another arm."""
    if isinstance(arm, ZebraZero):
        return None
    if not isinstance(arm, UrdfArm) or arm.n != LOOP_JOINTS:
        raise ValueError(
            f"arm: the kernels take the Zebra-Zero or a {LOOP_JOINTS}-joint URDF chain, got "
            f"{type(arm).__name__} with {arm.n} joints"
        )
    try:
        return chain_params(arm)
    except ValueError as exc:
        raise ValueError(f"arm.urdf: {exc}") from None


def controller_params(
    arm: ZebraZero | UrdfArm,
    mounting: Mounting,
    *,
    arm_spec: ArmSpec | None = None,
    vehicle_spec: VehicleSpec | None = None,
    tip_stiffness: float = TIP_STIFFNESS,
    q_star: np.ndarray | None = None,
    tool: ToolSpec | None = None,
) -> np.record:
    """The parameter record of a controller of ``arm`` on ``mounting``: the Zebra-Zero in
    closed form or a six-joint URDF chain (:func:`uvms.sim.params.arm_part`).

    arm_spec, vehicle_spec: the controllers' tables (defaults when None). tip_stiffness: K
    (N/m) of the force feed-forward (default: the scenario's, ``TIP_STIFFNESS``). q_star:
    (6,) rad, the vehicle controller's preferred posture (w*, R_be*, x_e_b* of 4.50 and 6.3);
    None leaves them zero. tool: the tool's mass, centre of mass and volume
    (:class:`uvms.scenarios.schema.ToolSpec`; None: none).
    """
    a = ArmSpec() if arm_spec is None else arm_spec
    v = VehicleSpec() if vehicle_spec is None else vehicle_spec
    qd = np.radians(np.resize(np.array(a.qd_max_deg_s, dtype=float), arm.n))
    cp = _chain_of(arm)
    geom, chain, arm_kind = arm_part(arm, cp)
    w_star, R_be_star, x_e_b_star = (0.0, (0.0,) * 9, (0.0,) * 3)
    if q_star is not None:
        w_star, R_be_star, x_e_b_star = posture_numbers(arm, cp, q_star)
    derived = Derived(
        tip_stiffness=float(tip_stiffness), qd_max=tuple(float(v) for v in qd),
        w_star=w_star, R_be_star=R_be_star, x_e_b_star=x_e_b_star,
        align_a=math.exp(-v.period_s / v.alignment_filter_s), arm_kind=arm_kind,
        qdd_max=qdd_max_of(a, arm.n),
    )  # fmt: skip
    return records.compose(
        {
            "arm": a, "vehicle": v, "rov": RovSpec(), "nomad": NomadSpec(),
            "sensor": SensorSpec(), "task": TaskSpec(), "surface": SurfaceSpec(),
            "stability": StabilitySpec(), "geom": geom, "mount": mounting, "d": derived,
            "chain": chain, "inject": FaultTable(), "tool": ToolSpec() if tool is None else tool,
            **platform_records(RovSpec(), ThrusterSpec()),
        }
    )  # fmt: skip
