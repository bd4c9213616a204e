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

from uvms.arms.chain_params import chain_params, chain_record_dtype
from uvms.arms.urdf import UrdfArm
from uvms.arms.zebra_zero import ZebraZero, ZebraZeroParams
from uvms.frames import Mounting
from uvms.kernels import chain as chain_kernels
from uvms.kernels import linalg, records, zebra
from uvms.kernels.kinematics import ARM_CHAIN, ARM_CLOSED_FORM
from uvms.scenarios.schema import (
    ArmSpec,
    NomadSpec,
    RovSpec,
    SensorSpec,
    StabilitySpec,
    SurfaceSpec,
    TaskSpec,
    VehicleSpec,
)
from uvms.sim.params import Derived

__all__ = ["controller_params", "posture_numbers", "arm_part", "LOOP_JOINTS"]

LOOP_JOINTS = 6  # the kernels' arm: six joints


def _t(a: object) -> tuple[float, ...]:
    return tuple(float(v) for v in np.ravel(np.asarray(a, dtype=float)))


def arm_part(arm: ZebraZero | UrdfArm) -> tuple[ZebraZeroParams, np.record, int]:
    """(geom, chain record, arm_kind) of the parameter record for ``arm``: the Zebra-Zero's
    parameters and a zero chain, or a six-joint URDF chain (its record; its limits in geom,
    whose lengths then go unread). ValueError naming ``arm`` for another arm."""
    if isinstance(arm, ZebraZero):
        return arm.params, records.zeros(chain_record_dtype(LOOP_JOINTS)), ARM_CLOSED_FORM
    if not isinstance(arm, UrdfArm) or arm.n != LOOP_JOINTS:
        raise ValueError(
            f"arm: the kernels take the Zebra-Zero or a {LOOP_JOINTS}-joint URDF chain, got "
            f"{type(arm).__name__} with {arm.n} joints"
        )
    try:
        cp = chain_params(arm)
    except ValueError as exc:
        raise ValueError(f"arm.urdf: {exc}") from None
    return ZebraZeroParams(q_min=arm.q_min, q_max=arm.q_max), cp.record(), ARM_CHAIN


def posture_numbers(arm, q_star: np.ndarray, chain=None) -> tuple[float, tuple, tuple]:
    """(w*, R_be* 9-tuple, x_e_b* 3-tuple) at the preferred posture q* (6,) rad (4.50, 6.3):
    |det J11(q*)| (m^3) of the wrist point's Jacobian on the first three joints (the closed
    form's :func:`uvms.kernels.zebra.jacobian_wrist`, or the chain's
    :func:`uvms.kernels.chain.chain_jacobian` for a chain record), the tool's pose in b."""
    q = np.ascontiguousarray(q_star, dtype=float)
    if chain is None:
        P = arm.params
        J11 = zebra.jacobian_wrist(q, P.L1, P.L2)[0]  # module attributes: jit_disabled swaps them
    else:
        J_p, J_e = np.zeros((6, q.size)), np.zeros((6, q.size))
        chain_kernels.chain_jacobian(q, chain.links, chain.offsets, chain.ends, chain.kinds,
                                     int(chain.wrist_joint), J_p, J_e)  # fmt: skip
        J11 = chain_kernels.wrist_blocks(J_p)[0]
    T = arm.fk(q)
    return float(abs(linalg.det3(J11))), _t(T[:3, :3]), _t(T[:3, 3])


def controller_params(
    arm: ZebraZero | UrdfArm,
    mounting: Mounting,
    *,
    arm_spec: ArmSpec | None = None,
    vehicle_spec: VehicleSpec | None = None,
    tip_stiffness: float = 800.0,
    q_star: np.ndarray | None = None,
) -> np.record:
    """The parameter record of a controller of ``arm`` (see :func:`arm_part`) on ``mounting``.

    arm_spec, vehicle_spec: the controllers' tables (defaults when None). tip_stiffness: K
    (N/m) of the force feed-forward. q_star: (6,) rad, the vehicle controller's preferred
    posture (w*, R_be*, x_e_b* of 4.50 and 6.3); None leaves them zero.
    """
    a = ArmSpec() if arm_spec is None else arm_spec
    v = VehicleSpec() if vehicle_spec is None else vehicle_spec
    qd = np.radians(np.resize(np.array(a.qd_max_deg_s, dtype=float), arm.n))
    geom, chain, arm_kind = arm_part(arm)
    w_star, R_be_star, x_e_b_star = (0.0, (0.0,) * 9, (0.0,) * 3)
    if q_star is not None:
        w_star, R_be_star, x_e_b_star = posture_numbers(
            arm, q_star, chain if arm_kind == ARM_CHAIN else None
        )
    derived = Derived(
        tip_stiffness=float(tip_stiffness), qd_max=_t(qd), w_star=w_star, R_be_star=R_be_star,
        x_e_b_star=x_e_b_star, align_a=math.exp(-v.period_s / v.alignment_filter_s),
        arm_kind=arm_kind,
    )  # fmt: skip
    return records.compose(
        {
            "arm": a, "vehicle": v, "rov": RovSpec(), "nomad": NomadSpec(),
            "sensor": SensorSpec(), "task": TaskSpec(), "surface": SurfaceSpec(),
            "stability": StabilitySpec(), "geom": geom, "mount": mounting, "d": derived,
            "chain": chain,
        }
    )  # fmt: skip
