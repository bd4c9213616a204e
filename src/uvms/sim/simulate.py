"""Run a scenario: build the plant and controllers, step them on integer ticks, log.

The scheduler counts plant ticks k (t = k dt, no float drift). The vehicle controller runs
when k is a multiple of its period in ticks (140 ms), the arm controller when k is a multiple
of its own (7 ms), in that order, and each holds its output until its next update (Drake's
periodic events). One log row is written at every arm tick, before the plant moves on.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from uvms.arms import optimize_posture, zebra_zero
from uvms.arms.base import Arm
from uvms.contact import CompliantTip, Cylinder, ForceSensorParams, Plane, Push, Surface
from uvms.control.arm import ArmController, ArmInputs
from uvms.control.vehicle import VehicleController, VehicleInputs
from uvms.frames import Mounting, pose_in_world, zenom_mounting
from uvms.scenarios.schema import Q_STAR_DEG, Scenario, StabilitySpec, SurfaceSpec
from uvms.sim.plant import Plant
from uvms.sim.result import Log, Result
from uvms.tasks import force_reference, task_from_spec
from uvms.vehicles import NomadParams, Rov3Params

__all__ = ["simulate", "build_plant", "build_surface", "preferred_posture", "run_start"]


def build_surface(spec: SurfaceSpec) -> Plane | Cylinder | None:
    """The surface object of a scenario's [surface] table (None for kind "none")."""
    if spec.kind == "plane":
        return Plane(spec.point, spec.normal)
    if spec.kind == "cylinder":
        return Cylinder(spec.point, spec.axis, spec.radius)
    return None


def preferred_posture(arm: Arm, posture: str) -> np.ndarray:
    """q* (6,) rad: the thesis's (6.4), or the maximum of |det J_p| with q1 = 0 (6.2, 6.3)."""
    q_thesis = np.radians(Q_STAR_DEG)
    if posture == "thesis":
        return q_thesis
    q_opt, _ = optimize_posture(arm, free_joints=(1, 2), fixed={0: 0.0}, q0=q_thesis)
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
    axis = (None, None) if s.surface.kind != "cylinder" else (s.surface.point, s.surface.axis)
    task = task_from_spec(s.task, T_we0[:3, 3], T_we0[:3, :3], *axis)
    return RunStart(q0, eta0, T_we0, task, preferred_posture(arm, s.vehicle.posture))


def build_plant(s: Scenario, arm: Arm, mounting: Mounting, surface: Surface | None) -> Plant:
    """The scenario's :class:`Plant` (joints, ROV emulation, Nomad, tip, sensor, pushes)."""
    pushes = tuple(Push(p.t_start_s, p.duration_s, p.force_n, p.rise_s) for p in s.pushes)
    return Plant(
        arm, mounting, surface, CompliantTip(s.tip_stiffness), _sensor_params(s),
        Rov3Params(s.rov.m, s.rov.d_lin, s.rov.d_quad),
        NomadParams(s.nomad.tau_s, s.nomad.v_max, s.nomad.omega_max, s.nomad.a_max,
                    s.nomad.alpha_max),
        pushes, s.plant_dt_s,
        s.arm.joint_time_constant_s if s.arm.joint_model == "first_order" else None,
    )  # fmt: skip


def _sensor_params(s: Scenario) -> ForceSensorParams:
    sp = s.sensor
    sat = [math.inf if v == 0 else v for v in sp.saturation]
    return ForceSensorParams(
        np.array(sp.bias), np.array(sp.noise_std), sp.time_constant_s, np.array(sat),
        sp.sample_rate_hz, sp.seed,
    )  # fmt: skip


def simulate(
    scenario: Scenario,
    progress: Callable[[float], None] | None = None,
    arm: Arm | None = None,
    mounting: Mounting | None = None,
    engine: str = "auto",
) -> Result:
    """Run ``scenario`` and return its :class:`Result` (one row per arm tick).

    engine: "python" (this loop, the readable reference), "compiled" (the same loop in numba,
    :mod:`uvms.sim.compiled`; ValueError naming the option it lacks) or "auto" (compiled
    whenever :func:`uvms.sim.compiled.unsupported_option` finds nothing, else python).

    progress: called with the fraction done (0..1) about every 1 % of the run.
    arm, mounting: default the Zebra-Zero on the ZENOM (appendix D). The state is checked
    after every plant step: a non-finite or absurd value (past ``scenario.stability``) stops
    the run, ``stop_reason = "unstable at t = ... s: <the quantity>"``; a fault of the arm
    controller (force limit, sensor, singularity, diverged law) stops it at that arm tick,
    after logging it with u = 0. A stopped run's result is marked ``complete=False``.
    """
    from uvms.sim.compiled import resolve_engine, simulate_compiled

    if resolve_engine(engine, scenario, arm, mounting) == "compiled":
        return simulate_compiled(scenario, progress, arm, mounting)  # type: ignore[arg-type]
    s = scenario
    arm = zebra_zero() if arm is None else arm
    mounting = zenom_mounting() if mounting is None else mounting
    dt = s.plant_dt_s
    n_arm = round(s.arm.period_s / dt)
    n_veh = round(s.vehicle.period_s / dt)
    n_ticks = round(s.duration_s / dt)
    surface = build_surface(s.surface)
    q0, eta0, T_we0, task, q_star = run_start(s, arm, mounting)
    plant = build_plant(s, arm, mounting, surface)
    arm_ctl = ArmController(arm, mounting, s.arm, s.tip_stiffness)
    veh_ctl = VehicleController(arm, mounting, s.vehicle, q_star)
    arm_ctl.reset()
    veh_ctl.reset()

    st = plant.initial_state(q0, eta0)
    log = Log(n_ticks // n_arm + 1)
    u = np.zeros(arm.n)
    veh = None
    counts = {"dls_ticks": 0, "joint_limited_ticks": 0, "sensor_saturated_ticks": 0}
    limited_since_log = False
    stop_reason = ""
    every = max(1, n_ticks // 100)
    bounds = _state_bounds(s.stability)
    wall0 = time.perf_counter()
    for k in range(n_ticks + 1):
        t = k * dt
        limited_since_log |= st.joint_limited
        if k % n_veh == 0 or k % n_arm == 0:
            ref = task(t)
            wrench = np.asarray(st.reading.wrench)
        if k % n_veh == 0:
            veh = veh_ctl.step(VehicleInputs(st.nomad.eta, st.q, wrench, ref))
        if k % n_arm == 0:
            f_d, f_d_dot = force_reference(s.task.force_n, s.task.force_ramp_s, t)
            normal = None
            if surface is not None and s.arm.frame == "surface":
                normal = surface.normal(surface.closest_point(st.x_rigid_w))
            out = arm_ctl.step(
                ArmInputs(st.q, st.nomad.eta, st.nomad.eta_dot, wrench, ref, f_d, f_d_dot, normal)
            )
            u = out.u
            limited = out.limited or limited_since_log
            limited_since_log = False
            sat = bool(np.any(st.reading.saturated))
            counts["dls_ticks"] += out.dls
            counts["joint_limited_ticks"] += limited
            counts["sensor_saturated_ticks"] += sat
            _log_row(log, t, st, ref, out, veh, f_d, veh_ctl, sat, limited)
            if out.fault:  # latched by the controller, which commanded u = 0
                kind, _, what = out.fault.partition(": ")
                stop_reason = f"{kind} at t = {t:.3f} s: {what}"
                break
        if k == n_ticks:
            break
        st = plant.step(st, u, veh.tau, (k + 1) * dt)
        what = _diverged(st, veh.tau, bounds)
        if what:
            stop_reason = f"unstable at t = {(k + 1) * dt:.3f} s: {what}"
            break
        if progress is not None and (k + 1) % every == 0:
            progress((k + 1) / n_ticks)
    meta = {
        "q_star_deg": np.degrees(q_star).tolist(),
        "x_e0_w": T_we0[:3, 3].tolist(),
        "w_star": veh_ctl.w_star,
        "wall_time_s": time.perf_counter() - wall0,
        "plant_ticks": n_ticks,
        **counts,
    }
    data = log.data[: log.n]
    return Result(s, data, log.names, meta, complete=not stop_reason, stop_reason=stop_reason)


# the state checked every plant step: (what, unit, attribute of StabilitySpec or a bound)
_CHECKED = (
    ("joint angles q", "rad", 1e6),
    ("joint rates q_dot", "rad/s", "max_speed"),
    ("vehicle position (eta x, y)", "m", "max_distance_m"),
    ("vehicle heading (eta yaw)", "rad", 1e6),
    ("vehicle velocity eta_dot", "m/s, rad/s", "max_speed"),
    ("emulated ROV velocity nu", "m/s, rad/s", "max_speed"),
    ("tool position", "m", "max_distance_m"),
    ("measured wrench", "N, N m", "max_force_n"),
    ("contact wrench on the vehicle tau_E", "N, N m", "max_force_n"),
    ("vehicle control tau", "N, N m", "max_force_n"),
    ("contact force", "N", "max_force_n"),
    ("push force", "N", "max_force_n"),
)


def _state_bounds(lim: StabilitySpec) -> tuple[float, ...]:
    """The bound of each entry of :data:`_CHECKED`."""
    return tuple(b if not isinstance(b, str) else getattr(lim, b) for _, _, b in _CHECKED)


def _diverged(st, tau, bounds: tuple[float, ...]) -> str:
    """Empty while every checked quantity is finite and within its bound, else which is not."""
    eta = st.nomad.eta
    force = np.zeros(3) if st.tip is None else st.tip.force_w
    values = (
        st.q, st.q_dot, eta[:2], eta[2:], st.nomad.eta_dot, st.nu, st.x_rigid_w,
        st.reading.wrench, st.tau_E6, tau, force, st.push_w,
    )  # fmt: skip
    sizes = [np.size(v) for v in values]
    if np.all(np.abs(np.concatenate(values)) <= np.repeat(bounds, sizes)):  # False for NaN
        return ""
    peaks = [float(np.max(np.abs(v))) for v in values]
    for (what, unit, key), peak, bound in zip(_CHECKED, peaks, bounds, strict=True):
        if not math.isfinite(peak):
            return f"{what} is not finite ({peak})"
        if peak > bound:
            limit = f"stability.{key}" if isinstance(key, str) else "the bound"
            return f"{what} reached {peak:.3g} {unit} > {limit} = {bound:g}"
    return ""


def _log_row(log, t, st, ref, out, veh, f_d, veh_ctl, sat, limited) -> None:
    tip = st.tip
    ee = st.x_rigid_w if tip is None else tip.x_tip_w
    wrench = st.reading.wrench
    log.append(
        {
            "t": t,
            "ee_x": ee,
            "ee_ref_x": ref.x_w,
            "force_x": wrench[:3],
            "veh_x": st.nomad.eta,
            "veh_ref_x": veh.eta_ref,
            "q1": st.q,
            "veh_force_x": st.tau_E6[:2],
            "torque_x": wrench[3:],
            "force_ref_z": -f_d,
            "ep_x": out.e_x_r,
            "ef_z": out.e_f_r[2],
            "ori_err": out.ori_err,
            "ee_rigid_x": st.x_rigid_w,
            "penetration": 0.0 if tip is None else tip.delta,
            "u1": out.u,
            "veh_u": st.nu,
            "veh_tau_x": veh.tau,
            "veh_moment_z": st.tau_E6[5],
            "push_x": st.push_w,
            "manipulability": veh_ctl.manipulability(st.q),
            "heading_offset": veh.mu,
            "vehicle_moving": float(veh.moving),
            "dls_active": float(out.dls),
            "joint_limited": float(limited),
            "sensor_saturated": float(sat),
            "arm_cond": out.cond,
            "speed_scale": out.speed_scale,
            "wrench_held": float(out.wrench_held),
        }
    )
