"""A run's parameters as one record for the kernels, derived from the scenario's declarations.

:func:`build_params` turns a :class:`uvms.scenarios.schema.Scenario` (plus the arm and its
mounting) into what :func:`uvms.kernels.loop.run_ticks` takes: ``p`` one record whose fields
are the records of the scenario's tables (``p.arm``, ``p.vehicle``, ``p.rov``, ``p.nomad``,
``p.sensor``, ``p.task``, ``p.surface``, ``p.stability``, ``p.thrusters``; dtypes by
:mod:`uvms.kernels.records`, so ``p.arm.position.kp``, ``p.task.timing.profile`` (an index)),
the arm's geometry ``p.geom`` (:class:`ArmGeom`: L1, L2, L3, q_min, q_max; for a
URDF arm its limits), its serial chain ``p.chain`` (:func:`uvms.arms.chain_params
.chain_record_dtype`, zero for the closed-form Zebra-Zero; ``p.d.arm_kind`` says which), the
mounting ``p.mount`` (R_vb (3, 3), x_b_v) and the numbers derived from them ``p.d``
(:class:`Derived`); the pushes as a record array of PushSpec; the sensor's noise table.

Also the public pieces of a run's start shared with the runtime: :func:`build_surface`,
:func:`sensor_params`, :func:`preferred_posture`, :func:`run_start`, :func:`build_plant`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from uvms.arms import optimize_posture
from uvms.arms.base import Arm
from uvms.arms.chain_params import ChainParams, chain_record_dtype
from uvms.arms.select import check_fits
from uvms.arms.urdf import UrdfArm
from uvms.arms.zebra_zero import ZebraZero
from uvms.contact import Cylinder, Plane, filter_factor
from uvms.faults import state_bounds
from uvms.frames import Mounting, pose_in_world
from uvms.kernels import chain, linalg, records, zebra
from uvms.kernels.inject import fault_table
from uvms.kernels.kinematics import ARM_CHAIN, ARM_CLOSED_FORM
from uvms.kernels.records import floats
from uvms.scenarios.schema import (
    Q_STAR_DEG,
    TIP_STIFFNESS,
    PushSpec,
    RovSpec,
    Scenario,
    SensorSpec,
    SurfaceSpec,
    ThrusterSpec,
)
from uvms.tasks import task_from_spec
from uvms.vehicles.model import vehicle_model
from uvms.vehicles.thrusters import ThrusterParams, allocation_pinv, bluerov2_heavy_thrusters

__all__ = [
    "Derived",
    "Params",
    "LOOP_JOINTS",
    "arm_part",
    "posture_numbers",
    "build_params",
    "build_surface",
    "sensor_params",
    "preferred_posture",
    "RunStart",
    "run_start",
    "build_plant",
    "qdd_max_of",
    "ArmGeom",
    "check_thruster_faults",
    "platform_records",
]

def check_thruster_faults(s: Scenario, layout: ThrusterParams) -> None:
    """Raise ``ValueError`` naming ``faults`` when the thrusters of ``s``'s ``thruster_fail``
    faults that are failed together (at some fault's start) leave a wrench the others cannot
    produce (the allocation's B W B^T singular, :func:`uvms.vehicles.thrusters.allocation_pinv`)."""
    thr = [f for f in s.faults if f.kind == "thruster_fail"]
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


def platform_records(rov: RovSpec, thrusters: ThrusterSpec) -> dict[str, object]:
    """The vehicle's part of the parameter record: ``rov_model`` (:func:`vehicle_model`),
    ``thr`` the thrusters of ``[thrusters]`` (present, and unused, on every platform: one
    record layout)."""
    return {
        "rov_model": vehicle_model(rov).record,
        "thr": bluerov2_heavy_thrusters(time_constant_s=thrusters.time_constant_s).record,
    }


@dataclass(frozen=True)
class ArmGeom:
    """The arm's numbers in the parameter record (``p.geom``): the Zebra-Zero's lengths L1,
    L2, L3 (m; zero for a chain, which ``p.chain`` describes) and the joint limits q_min,
    q_max (n,) rad."""

    L1: float = 0.0
    L2: float = 0.0
    L3: float = 0.0
    q_min: tuple[float, ...] = ()
    q_max: tuple[float, ...] = ()


def build_surface(spec: SurfaceSpec) -> Plane | Cylinder | None:
    """The surface object of a scenario's [surface] table (None for kind "none")."""
    if spec.kind == "plane":
        return Plane(spec.point, spec.normal)
    if spec.kind == "cylinder":
        return Cylinder(spec.point, spec.axis, spec.radius)
    return None


def sensor_params(s: Scenario) -> SensorSpec:
    """The sensor of the scenario: its [sensor] table itself, as :func:`uvms.contact.sensor_step`
    takes it (saturation 0: no limit; the kernels' +inf is :attr:`SensorSpec.limit`)."""
    return s.sensor


def preferred_posture(arm: Arm, posture: str, q0: np.ndarray | None = None) -> np.ndarray:
    """q* (n,) rad: the thesis's (6.4), or the maximum of |det J_p| with q1 = 0 (6.2, 6.3).

    "thesis" is the Zebra-Zero's posture (6.4): another arm takes it only when it lies within
    the arm's limits (else ValueError naming ``vehicle.posture``). "optimal" starts from it
    when it does, else from q0 ((n,) rad, the run's start; the wrist joints, which |det J_p|
    does not see, stay there).
    """
    if arm.n < 6:  # the tool point's arm (the Reach Alpha 5): max |det J11| over q2, q3
        if posture == "thesis":
            raise ValueError(
                f'vehicle.posture: "thesis" is the Zebra-Zero\'s q* (6.4); this arm has {arm.n} '
                'joints: use "optimal"'
            )
        q_opt, _ = optimize_posture(arm, free_joints=[1, 2], q0=q0, columns=[0, 1, 2])
        return np.asarray(q_opt)
    q_thesis = np.radians(Q_STAR_DEG)
    fits = q_thesis.shape == (arm.n,) and (
        isinstance(arm, ZebraZero) or arm.within_limits(q_thesis)
    )
    if posture == "thesis":
        if not fits:
            raise ValueError(
                f'vehicle.posture: "thesis" is the Zebra-Zero\'s q* = {list(Q_STAR_DEG)} deg '
                '(6.4), outside this arm\'s joints or limits; use "optimal"'
            )
        return q_thesis
    start = q_thesis if fits else (None if q0 is None else np.asarray(q0, dtype=float))
    q_opt, _ = optimize_posture(arm, free_joints=(1, 2), fixed={0: 0.0}, q0=start)
    return np.asarray(q_opt)


class RunStart(NamedTuple):
    """A run's start: q0 (n,) rad, eta0 (3,) (m, m, rad), T_we0 (4, 4) the tool's pose in w,
    the task (t -> Reference) anchored there, q_star (n,) rad the preferred posture."""

    q0: np.ndarray
    eta0: np.ndarray
    T_we0: np.ndarray
    task: Callable
    q_star: np.ndarray


def run_start(s: Scenario, arm: Arm, mounting: Mounting) -> RunStart:
    """Check q0 against the arm (ValueError naming ``q0_deg``) and build the run's start."""
    q0 = np.radians(np.array(s.q0_deg))
    if q0.shape != (arm.n,):
        raise ValueError(f"q0_deg: expected {arm.n} joints, got {q0.size}")
    if not arm.within_limits(q0):
        raise ValueError(f"q0_deg: {list(s.q0_deg)} is outside the joint limits")
    eta0 = np.array([s.vehicle0[0], s.vehicle0[1], math.radians(s.vehicle0[2])])
    T_we0 = pose_in_world(arm.fk(q0), eta0, mounting)
    T_we0[2, 3] += s.vehicle0_z
    axis = (None, None) if s.surface.kind != "cylinder" else (s.surface.point, s.surface.axis)
    task = task_from_spec(s.task, T_we0[:3, 3], T_we0[:3, :3], *axis)
    return RunStart(q0, eta0, T_we0, task, preferred_posture(arm, s.vehicle.posture, q0))


def build_plant(s: Scenario, arm: Arm, mounting: Mounting, surface: object = None):  # noqa: ANN201
    """The scenario's :class:`uvms.sim.plant.Plant` on the kernels (``surface`` is unused:
    the scenario's [surface] table is in the parameters)."""
    from uvms.sim.plant import Plant

    return Plant(build_params(s, arm, mounting))


_Z3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Derived:
    """The numbers the kernels need that are not a scenario field as written (record ``p.d``).

    dt plant step (s); n_arm, n_veh, n_ticks the periods and the run in plant ticks;
    tip_stiffness K (N/m); q0 (n,) rad, eta0 (3,) (m, m, rad) the start; surface_point,
    surface_normal (the plane's unit normal or the cylinder's unit axis), surface_radius,
    surface_fallback (the cylinder's normal on its axis), w; sensor_limit (6,) saturation
    (inf: none), sensor_a = exp(-1 / (rate T)) (0 without filter); nomad_exp, nomad_expm1 =
    exp, expm1 of -dt / tau_s; x0, R0 (row-major 9) the tool's start pose in w; circle_point,
    circle_axis, circle_angle (rad, signed) of a circle task; qd_max (n,) rad/s; w_star
    |det J_p(q*)| (m^3), R_be_star (9), x_e_b_star (3) the tool at q* in b (4.50); align_a =
    exp(-T_v / T_filter) of (4.52); bounds (12,) of :data:`uvms.faults.CHECKED`; arm_kind
    :data:`~uvms.kernels.kinematics.ARM_CLOSED_FORM` (the Zebra-Zero of ``p.geom``) or
    :data:`~uvms.kernels.kinematics.ARM_CHAIN` (the serial chain of ``p.chain``).
    """

    dt: float = 0.001
    n_arm: int = 7
    n_veh: int = 140
    n_ticks: int = 0
    tip_stiffness: float = TIP_STIFFNESS
    q0: tuple[float, ...] = (0.0,) * 6
    eta0: tuple[float, float, float] = _Z3
    surface_point: tuple[float, float, float] = _Z3
    surface_normal: tuple[float, float, float] = _Z3
    surface_radius: float = 0.0
    surface_fallback: tuple[float, float, float] = _Z3
    sensor_limit: tuple[float, ...] = (math.inf,) * 6
    sensor_a: float = 0.0
    nomad_exp: float = 0.0
    nomad_expm1: float = 0.0
    x0: tuple[float, float, float] = _Z3
    R0: tuple[float, ...] = (0.0,) * 9
    circle_point: tuple[float, float, float] = _Z3
    circle_axis: tuple[float, float, float] = _Z3
    circle_angle: float = 0.0
    qd_max: tuple[float, ...] = (0.0,) * 6
    w_star: float = 0.0
    R_be_star: tuple[float, ...] = (0.0,) * 9
    x_e_b_star: tuple[float, float, float] = _Z3
    align_a: float = 0.0
    bounds: tuple[float, ...] = (0.0,) * 12
    arm_kind: int = ARM_CLOSED_FORM
    qdd_max: tuple[float, ...] = (0.0,) * 6
    z0: float = 0.0


def qdd_max_of(spec, n: int) -> tuple[float, ...]:  # noqa: ANN001
    """``arm.qdd_max_deg_s2`` (one value or one per joint) as (n,) rad/s^2 (0: no limit)."""
    return floats(np.radians(np.resize(np.array(spec.qdd_max_deg_s2, dtype=float), n)))


class Params(NamedTuple):
    """What the loop kernel takes, and the start numbers the Result's meta reports."""

    p: np.record
    pushes: np.ndarray
    noise: np.ndarray
    rows: int
    q_star: np.ndarray
    x_e0_w: np.ndarray
    w_star: float


LOOP_JOINTS = 6  # the loop's arm: at most six joints (the log's q1..q6, u1..u6)
MIN_JOINTS = 3  # the tool point needs three


def _chain_of(s: Scenario, arm: Arm) -> ChainParams | None:
    """The checked chain of a :class:`UrdfArm` (three to six joints, fitting ``s``), None for
    the closed-form Zebra-Zero; ValueError naming ``arm`` or the ``arm.*`` key otherwise."""
    if isinstance(arm, ZebraZero):
        return None
    if not isinstance(arm, UrdfArm):
        raise ValueError(f"arm: expected a ZebraZero or a UrdfArm, got {type(arm).__name__}")
    if not MIN_JOINTS <= arm.n <= LOOP_JOINTS:
        raise ValueError(
            f"arm.urdf: the chain in {arm.path} has {arm.n} joints; the loop runs arms of "
            f"{MIN_JOINTS} to {LOOP_JOINTS} joints (fewer than six: the tool point only)"
        )
    return check_fits(s, arm)  # (uvms.arms.select: joint counts, law, orientation)


def arm_part(arm: Arm, cp: ChainParams | None):  # noqa: ANN201
    """(geom, chain record, arm_kind): the arm's part of the parameter record.

    The Zebra-Zero (cp None): its lengths and limits as :class:`ArmGeom`, a zero chain
    record. A :class:`UrdfArm`: its chain ``cp`` in ``p.chain``, its limits in ``p.geom``.
    """
    lo, hi = floats(arm.q_min), floats(arm.q_max)
    if cp is None:
        P = arm.params
        geom = ArmGeom(P.L1, P.L2, P.L3, lo, hi)
        return geom, records.zeros(chain_record_dtype(LOOP_JOINTS)), ARM_CLOSED_FORM
    return ArmGeom(q_min=lo, q_max=hi), cp.record(), ARM_CHAIN


def posture_numbers(arm: Arm, cp: ChainParams | None, q_star: np.ndarray):  # noqa: ANN201
    """(w*, R_be* 9-tuple, x_e_b* 3-tuple m) at the preferred posture q* (6,) rad (4.50, 6.3).

    w* = |det J11(q*)| (m^3), J11 the wrist point's Jacobian on the first three joints, from
    the closed form (cp None, :func:`uvms.kernels.zebra.jacobian_wrist`) or the chain ``cp``
    (:func:`uvms.kernels.chain.chain_jacobian`); R_be*, x_e_b* the tool's pose in b. The
    kernels are called through their modules, so that ``jit_disabled`` reaches them.
    """
    q = np.ascontiguousarray(q_star, dtype=float)
    if cp is None:
        J11 = zebra.jacobian_wrist(q, arm.params.L1, arm.params.L2)[0]
    else:
        J_p, J_e = np.zeros((6, 6)), np.zeros((6, 6))  # as the Kinematics record's
        chain.chain_jacobian(q, *cp.kernel_args(), J_p, J_e)
        J11 = chain.wrist_blocks(J_p)[0]
    T = arm.fk(q)
    return float(abs(linalg.det3(J11))), floats(T[:3, :3]), floats(T[:3, 3])


def build_params(s: Scenario, arm: Arm, mounting: Mounting) -> Params:
    """The kernel parameters of scenario ``s`` on ``arm`` mounted by ``mounting``.

    arm: the Zebra-Zero (closed form) or a :class:`uvms.arms.UrdfArm` of three to six joints
    (the serial chain). Raises ValueError naming ``q0_deg`` when q0 does not fit the arm (as
    :func:`run_start`), naming the scenario key a URDF chain does not fit.
    """
    dt = s.plant_dt_s
    n_arm, n_veh = round(s.arm.period_s / dt), round(s.vehicle.period_s / dt)
    n_ticks = round(s.duration_s / dt)
    cp = _chain_of(s, arm)  # the named errors first (joint counts, law, orientation)
    check_thruster_faults(s, bluerov2_heavy_thrusters(time_constant_s=s.thrusters.time_constant_s))
    q0, eta0, T_we0, _, q_star = run_start(s, arm, mounting)
    surface = build_surface(s.surface)
    sensor = sensor_params(s)
    P, chain_record, arm_kind = arm_part(arm, cp)
    w_star, R_be_star, x_e_b_star = posture_numbers(arm, cp, q_star)
    point = normal = fallback = _Z3
    radius = 0.0
    if isinstance(surface, Plane):
        point, normal = floats(surface.point), floats(surface.normal_w)
    elif isinstance(surface, Cylinder):
        point, normal, radius = floats(surface.point), floats(surface.axis), float(surface.radius)
        fallback = floats(surface.fallback_normal)
    t = s.task
    derived = Derived(
        dt=dt, n_arm=n_arm, n_veh=n_veh, n_ticks=n_ticks, tip_stiffness=s.tip_stiffness,
        q0=floats(q0), eta0=floats(eta0),
        surface_point=point, surface_normal=normal, surface_radius=radius,
        surface_fallback=fallback,
        sensor_limit=sensor.limit, sensor_a=filter_factor(sensor),
        nomad_exp=math.exp(-dt / s.nomad.tau_s), nomad_expm1=math.expm1(-dt / s.nomad.tau_s),
        x0=floats(T_we0[:3, 3]), R0=floats(T_we0[:3, :3]),
        circle_point=point if isinstance(surface, Cylinder) else _Z3,
        circle_axis=normal if isinstance(surface, Cylinder) else _Z3,
        circle_angle=(1.0 if t.direction == "ccw" else -1.0) * 2 * math.pi * t.turns,
        qd_max=floats(np.radians(np.resize(np.array(s.arm.qd_max_deg_s, dtype=float), arm.n))),
        w_star=w_star, R_be_star=R_be_star, x_e_b_star=x_e_b_star,
        align_a=math.exp(-s.vehicle.period_s / s.vehicle.alignment_filter_s),
        bounds=state_bounds(s.stability), arm_kind=arm_kind, qdd_max=qdd_max_of(s.arm, arm.n),
        z0=s.vehicle0_z,
    )  # fmt: skip
    p = records.compose(
        {
            "arm": s.arm, "vehicle": s.vehicle, "rov": s.rov, "nomad": s.nomad,
            "sensor": s.sensor, "task": s.task, "surface": s.surface, "stability": s.stability,
            "geom": P, "mount": mounting, "d": derived, "chain": chain_record,
            "inject": fault_table(s.faults), "tool": s.tool,
            **platform_records(s.rov, s.thrusters),
        }
    )  # fmt: skip
    pushes = records.array_of(s.pushes, PushSpec())
    # the sensor draws 6 standard normals per sample from PCG64(seed), in sequence; at most
    # one sample per plant step, plus the one at t = 0
    gen = np.random.Generator(np.random.PCG64(sensor.seed))
    noise = gen.standard_normal((n_ticks + 2, 6))
    return Params(p, pushes, noise, n_ticks // n_arm + 1, q_star, T_we0[:3, 3], w_star)
