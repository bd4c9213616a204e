"""The closed loop of a run: plant ticks, the controllers on their periods, the log.

Schedule: plant ticks k (t = k dt, no float drift). The vehicle controller runs when k is a
multiple of its period in ticks, then the arm controller when k is a multiple of its own,
each holding its output; the kinematics' Jacobians are computed once at such a tick and
shared by both controllers and the log. One log row per arm tick, before the plant moves on.
The run stops after the row of an arm fault, or after the plant step where a checked
quantity of the state (:data:`uvms.faults.CHECKED`) leaves its bound.

State: :class:`SimState` (record via :func:`init_sim_state`) nests ``plant``
(PlantState), ``kin`` (Kinematics), ``arm`` (ArmState), ``veh`` (VehicleState) and ``run``
(:class:`RunState`: ``k`` the next plant tick, ``row`` log rows written, ``stop`` 0 running /
1 arm fault / 2 diverged, ``fault``/``fault_value``/``detail`` the stop, ``t_stop``,
``limited_since_log``, the counts ``n_dls``, ``n_limited``, ``n_saturated``, ``started``)
and ``con`` (:class:`uvms.kernels.contact_state.ContactState`: the contact coordination's
state and surface estimate, used when ``arm.coordination = "contact"``, docs/contact.md).

Kernels:

- ``start(st, p, pushes, noise)``: the run's initial state (at rest at q0, eta0, sensor
  settled, controllers reset).
- ``log_row(row, st, p, t, ref_x, e_x_r, e_f_z, ori, f_d, dls, limited, sat, cond, scale)``:
  one row of the log; columns from the names of :data:`uvms.signals.SIGNALS`.
- ``start_controllers(st, p)``: the controllers' part of the start, on any plant's measured
  state (the MuJoCo plant's too, :mod:`uvms.sim.mujoco_run`).
- ``diverged(st, bounds)``: whether a checked quantity left its bound (records which).
- ``controller_tick(st, p, t, arm_tick, veh_tick, log)``: the controllers of one tick and the
  log row of an arm tick; True when an arm fault stopped the run.
- ``control_tick(st, p, k, log)``: plant tick k's schedule around :func:`controller_tick`;
  True when the run is over at k. ``check_step(st, p, k)``: after the plant's step to k,
  the bounds; True when the run diverged. Both plants' loops are these two kernels around
  their plant's step (the internal one: :func:`run_ticks`; MuJoCo:
  :mod:`uvms.sim.mujoco_run`).
- ``run_ticks(st_a, p_a, pushes, noise, log, k_stop)``: run up to tick k_stop (or the end);
  True when the run is over. st_a, p_a: the state and parameter records as structured arrays
  of one element (``a = np.zeros(1, rec.dtype); a[0] = rec``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from uvms.faults import Fault
from uvms.kernels import records
from uvms.kernels.arm import COORD_CONTACT, ArmState, arm_step_full, latch
from uvms.kernels.contact import surface_normal
from uvms.kernels.contact_state import FREE, ContactState, contact_start, coordinate, force_w
from uvms.kernels.frames import FRAME_SURFACE
from uvms.kernels.health import arm_health
from uvms.kernels.inject import measure_faults
from uvms.kernels.jit import kernel
from uvms.kernels.kinematics import Kinematics, arm_jacobians, mat9, vec3
from uvms.kernels.plant import ACT_THRUSTERS, PlantState, plant_start, plant_step
from uvms.kernels.rotation import rot_to_rpy
from uvms.kernels.tasks import force_reference, task_reference
from uvms.kernels.tool import contact_wrench, tare
from uvms.kernels.vehicle import (
    VehicleState,
    allocate_thrusters,
    contact_reference,
    nav_check,
    vehicle_step,
)
from uvms.signals import index_of

__all__ = [
    "RunState", "SimState", "init_sim_state", "start", "start_controllers", "log_row",
    "diverged", "controller_tick", "control_tick", "check_step", "run_ticks",
]

_DIVERGED = int(Fault.DIVERGED)
_NO_CONTACT = int(Fault.NO_CONTACT)

# the log's columns, by name (a vector's first column; index_of checks they are consecutive)
C_T = index_of("t")
C_EE = index_of("ee_x", "ee_y", "ee_z")
C_EE_REF = index_of("ee_ref_x", "ee_ref_y", "ee_ref_z")
C_FORCE = index_of("force_x", "force_y", "force_z")
C_TORQUE = index_of("torque_x", "torque_y", "torque_z")
C_VEH = index_of("veh_x", "veh_y", "veh_yaw")
C_VEH_REF = index_of("veh_ref_x", "veh_ref_y", "veh_ref_yaw")
C_Q = index_of("q1", "q2", "q3", "q4", "q5", "q6")
C_U = index_of("u1", "u2", "u3", "u4", "u5", "u6")
C_VEH_FORCE = index_of("veh_force_x", "veh_force_y")
C_VEH_MOMENT = index_of("veh_moment_z")
C_FORCE_REF = index_of("force_ref_z")
C_EP = index_of("ep_x", "ep_y", "ep_z")
C_EF = index_of("ef_z")
C_ORI = index_of("ori_err")
C_RIGID = index_of("ee_rigid_x", "ee_rigid_y", "ee_rigid_z")
C_DELTA = index_of("penetration")
C_NU = index_of("veh_u", "veh_v", "veh_r")
C_TAU = index_of("veh_tau_x", "veh_tau_y", "veh_tau_yaw")
C_PUSH = index_of("push_x", "push_y", "push_z")
C_MANIP = index_of("manipulability")
C_MU = index_of("heading_offset")
C_MOVING = index_of("vehicle_moving")
C_DLS = index_of("dls_active")
C_LIMITED = index_of("joint_limited")
C_SAT = index_of("sensor_saturated")
C_COND = index_of("arm_cond")
C_SCALE = index_of("speed_scale")
C_HELD = index_of("wrench_held")
C_CSTATE = index_of("contact_state")
C_NEST = index_of("normal_est_x", "normal_est_y", "normal_est_z")
C_NSTD = index_of("normal_est_std")
C_KAPPA = index_of("surface_curvature")
C_HEALTH = index_of("sensor_health")
C_HOLD = index_of("force_hold")
C_NAV = index_of("nav_invalid")
C_TAU_LIM = index_of("tau_limited")
C_QDD_LIM = index_of("qdd_limited")
C_VEH_Z = index_of("veh_z")
C_ATT = index_of("veh_roll", "veh_pitch")
C_VEH_REF_Z = index_of("veh_ref_z")
C_NU_ZRP = index_of("veh_w", "veh_p", "veh_q")
C_TAU_ZRP = index_of("veh_tau_z", "veh_tau_roll", "veh_tau_pitch")
C_THR = index_of(*(f"thr_{i}" for i in range(1, 9)))
C_THR_SAT = index_of("thr_saturated")
C_THR_ALIVE = index_of("thr_alive")


@dataclass(frozen=True)
class RunState:
    """Declaration of the run's bookkeeping record (fields in the module docstring)."""

    k: float = 0.0
    row: float = 0.0
    stop: float = 0.0
    fault: int = 0
    fault_value: float = 0.0
    detail: int = 0
    t_stop: float = 0.0
    limited_since_log: float = 0.0
    n_dls: float = 0.0
    n_limited: float = 0.0
    n_saturated: float = 0.0
    started: float = 0.0


@dataclass(frozen=True)
class SimState:
    """Declaration of the whole loop's state: one record nesting each part's."""

    plant: PlantState = field(default_factory=PlantState)
    kin: Kinematics = field(default_factory=Kinematics)
    arm: ArmState = field(default_factory=ArmState)
    veh: VehicleState = field(default_factory=VehicleState)
    run: RunState = field(default_factory=RunState)
    con: ContactState = field(default_factory=ContactState)


def init_sim_state(n: int = 6, hysteresis: bool = False) -> np.record:
    """A fresh loop state for an n-joint arm; :func:`start` sets the run's initial values."""
    template = _sim_state_template(n, bool(hysteresis))
    a = np.zeros(1, template.dtype).view(np.recarray)
    a[0] = template
    return a[0]


@functools.lru_cache(maxsize=16)
def _sim_state_template(n: int, hysteresis: bool) -> np.record:
    zeros = (0.0,) * n
    return records.record(
        SimState(
            plant=PlantState(q=zeros, q_dot=zeros, q_meas=zeros),
            arm=ArmState(u=zeros),
            veh=VehicleState(moving=0.0 if hysteresis else 1.0),
        )
    )


@kernel
def start(st, p, pushes, noise):
    """The plant at rest at q0 and the start pose (:func:`uvms.kernels.plant.plant_start`),
    the controllers started on it (t = 0)."""
    d = p.d
    plant_start(st.plant, st.kin, p, pushes, noise, d.q0, d.eta0, d.z0)
    for j in range(st.arm.u.shape[0]):
        st.arm.u[j] = 0.0
    start_controllers(st, p)


@kernel
def start_controllers(st, p):
    """The controllers' start on the measured plant state st.plant at t = 0 (any plant's):
    the measurements they read (kernels/inject), the tool's tare, the contact coordination's
    initial state; marks the run started."""
    ps = st.plant
    measure_faults(ps, p.inject, 0.0)
    o = ps.w_meas
    w_raw = (o[0], o[1], o[2], o[3], o[4], o[5])
    if p.tool.tare_at_start:  # the offset at the start pose, where only the tool loads it
        tare(st.arm, p.tool, mat9(st.kin.R_wp), w_raw)
    if p.arm.coordination == COORD_CONTACT:  # what the laws see: less the tool and the tare
        contact_start(st.con, p, st.kin, force_w(st.kin, contact_wrench(
            st.arm, p.tool, mat9(st.kin.R_wp), w_raw)))
    st.run.started = 1.0


@kernel
def log_row(row, st, p, t, ref_x, e_x_r, e_f_z, ori, f_d, dls, limited, sat, cond, scale):
    """Write one log row (columns by signal name)."""
    ps = st.plant
    o = ps.w_meas  # what the controllers read (with injected faults)
    vs = st.veh
    row[C_T] = t
    for j in range(3):
        row[C_EE + j] = ps.x_tip_w[j]  # the deformed tip (the rigid point when free)
        row[C_EE_REF + j] = ref_x[j]
        row[C_FORCE + j] = o[j]
        row[C_VEH + j] = ps.eta[j]
        row[C_VEH_REF + j] = vs.eta_ref[j]
        row[C_TORQUE + j] = o[3 + j]
        row[C_EP + j] = e_x_r[j]
        row[C_RIGID + j] = ps.x_rigid_w[j]
        row[C_PUSH + j] = ps.push_w[j]
        row[C_NU_ZRP + j] = ps.nu[2 + j]
    row[C_NU], row[C_NU + 1], row[C_NU + 2] = ps.nu[0], ps.nu[1], ps.nu[5]
    row[C_TAU], row[C_TAU + 1], row[C_TAU + 2] = vs.tau[0], vs.tau[1], vs.tau[5]
    z = C_TAU_ZRP  # veh_tau_z, veh_tau_roll (about y_v: M), veh_tau_pitch (about x_v: K)
    row[z], row[z + 1], row[z + 2] = vs.tau[2], vs.tau[4], vs.tau[3]
    n = ps.q.shape[0]
    for j in range(6):  # an arm of fewer joints logs the others as 0
        row[C_Q + j] = ps.q[j] if j < n else 0.0
        row[C_U + j] = st.arm.u[j] if j < n else 0.0
    row[C_VEH_FORCE] = ps.tau_e6[0]
    row[C_VEH_FORCE + 1] = ps.tau_e6[1]
    row[C_FORCE_REF] = -f_d
    row[C_EF] = e_f_z
    row[C_ORI] = ori
    row[C_DELTA] = ps.delta
    row[C_VEH_MOMENT] = ps.tau_e6[5]
    row[C_MANIP] = st.kin.w  # |det J_p| at this tick's q (6.3)
    row[C_MU] = vs.mu
    row[C_MOVING] = vs.moving
    row[C_DLS] = 1.0 if dls else 0.0
    row[C_LIMITED] = 1.0 if limited else 0.0
    row[C_SAT] = 1.0 if sat else 0.0
    row[C_COND] = cond
    row[C_SCALE] = scale
    row[C_HELD] = st.arm.held
    cs = st.con
    row[C_CSTATE] = cs.state
    for j in range(3):
        row[C_NEST + j] = cs.est.n[j]
    row[C_NSTD] = cs.est.ang_std
    row[C_KAPPA] = cs.est.kappa
    row[C_HEALTH] = st.arm.health
    row[C_HOLD] = st.arm.hold
    row[C_NAV] = vs.nav_invalid
    row[C_TAU_LIM] = vs.tau_limited
    row[C_QDD_LIM] = st.arm.qdd_limited
    row[C_VEH_Z] = ps.x_w[2]
    att = rot_to_rpy(mat9(ps.R_wv), 0)  # about x_v (pitch), y_v (roll), z_v: (B.3)
    row[C_ATT] = att[1]
    row[C_ATT + 1] = att[0]
    row[C_VEH_REF_Z] = vs.z_ref
    thr = p.rov.actuation == ACT_THRUSTERS
    alive = 0.0
    for j in range(vs.thr_u.shape[0]):
        row[C_THR + j] = vs.thr_u[j] if thr else 0.0
        alive += vs.thr_alive[j] if thr else 0.0
    row[C_THR_SAT] = 1.0 if thr and vs.thr_scale < 1.0 else 0.0
    row[C_THR_ALIVE] = alive


@kernel
def _peak(a, o, n):
    """max |a[o:o+n]|, NaN when any entry is NaN (as np.max)."""
    pk = 0.0
    for j in range(n):
        v = abs(a[o + j])
        if v != v:
            return v
        pk = max(pk, v)
    return pk


@kernel
def _check(run, i, a, o, n, bound):
    """True (and the run's detail/fault_value set) when a[o:o+n] leaves bound."""
    pk = _peak(a, o, n)
    if not pk <= bound:  # also NaN
        run.detail = i
        run.fault_value = pk
        return True
    return False


@kernel
def _within(a, o, n, bound):
    """All of |a[o:o+n]| <= bound (False for NaN)."""
    ok = True
    for j in range(n):
        ok &= abs(a[o + j]) <= bound
    return ok


@kernel
def diverged(st, bounds):
    """Whether a quantity of :data:`uvms.faults.CHECKED` left its bound (first one recorded)."""
    ps, r = st.plant, st.run
    if (
        _within(ps.q, 0, ps.q.shape[0], bounds[0])
        and _within(ps.q_dot, 0, ps.q_dot.shape[0], bounds[1])
        and _within(ps.x_w, 0, 3, bounds[2])
        and _within(ps.eta, 2, 1, bounds[3])
        and _within(ps.eta_dot, 0, 3, bounds[4])
        and _within(ps.nu, 0, 6, bounds[5])
        and _within(ps.x_rigid_w, 0, 3, bounds[6])
        and _within(ps.sensor.out, 0, 6, bounds[7])
        and _within(ps.tau_e6, 0, 6, bounds[8])
        and _within(st.veh.tau, 0, 6, bounds[9])
        and _within(ps.f_w, 0, 3, bounds[10])
        and _within(ps.push_w, 0, 3, bounds[11])
    ):
        return False
    return (  # which one, and its peak
        _check(r, 0, ps.q, 0, ps.q.shape[0], bounds[0])
        or _check(r, 1, ps.q_dot, 0, ps.q_dot.shape[0], bounds[1])
        or _check(r, 2, ps.x_w, 0, 3, bounds[2])
        or _check(r, 3, ps.eta, 2, 1, bounds[3])
        or _check(r, 4, ps.eta_dot, 0, 3, bounds[4])
        or _check(r, 5, ps.nu, 0, 6, bounds[5])
        or _check(r, 6, ps.x_rigid_w, 0, 3, bounds[6])
        or _check(r, 7, ps.sensor.out, 0, 6, bounds[7])
        or _check(r, 8, ps.tau_e6, 0, 6, bounds[8])
        or _check(r, 9, st.veh.tau, 0, 6, bounds[9])
        or _check(r, 10, ps.f_w, 0, 3, bounds[10])
        or _check(r, 11, ps.push_w, 0, 3, bounds[11])
    )


@kernel
def controller_tick(st, p, t, arm_tick, veh_tick, log):
    """The controllers of one tick at time t (s) on the measured plant state st.plant (any
    plant's: the internal one's :func:`uvms.kernels.plant.measure`, or MuJoCo's): the task's
    reference, the Jacobians (once, for both controllers and the log), the measurements with
    the injected faults (kernels/inject), the tool's compensation (kernels/tool); when
    veh_tick the navigation check and the vehicle controller (on the contact coordination's
    reference (4.48) while it holds contact); when arm_tick the force reference, the surface
    normal (the coordination's estimate, or the frame's), the sensor health, the arm
    controller, the counts and the log row log[st.run.row]. True when the run stopped (an
    arm fault latched by the controller, which commanded u = 0; logged)."""
    d = p.d
    ps, kin, run = st.plant, st.kin, st.run
    ref_x, ref_xd, ref_R, ref_omega = task_reference(
        p.task, vec3(d.x0), mat9(d.R0), vec3(d.circle_point), vec3(d.circle_axis),
        d.circle_angle, t,
    )  # fmt: skip
    arm_jacobians(kin, p, ps.q)  # once, for both controllers and the log
    measure_faults(ps, p.inject, t)  # what they read (kernels/inject)
    o = ps.w_meas  # the measurements, with the injected faults (kernels/inject)
    w_raw = (o[0], o[1], o[2], o[3], o[4], o[5])
    w = contact_wrench(st.arm, p.tool, mat9(kin.R_wp), w_raw)  # less tool and tare
    coord = p.arm.coordination == COORD_CONTACT and st.con.state != FREE
    if veh_tick:
        nav_check(st.veh, p, ps.nav_t, t)
        if coord:  # (4.48) from the measured contact
            cs = st.con
            x_v = contact_reference(vec3(cs.x_ref), vec3(kin.x_e_w), vec3(cs.est.n))
            vehicle_step(st.veh, p, kin, ps.x_w_meas, ps.R_wv_meas, w, x_v, mat9(cs.R_ref))
        else:
            vehicle_step(st.veh, p, kin, ps.x_w_meas, ps.R_wv_meas, w, ref_x, ref_R)
        if p.rov.actuation == ACT_THRUSTERS:
            allocate_thrusters(st.veh, p, t)
    if arm_tick:
        f_d, f_d_dot = force_reference(p.task.force_n, p.task.force_ramp_s, t)
        normal, has_normal = (0.0, 0.0, 0.0), False
        if coord:  # the surface estimated, never read from p.surface
            ref_x, ref_xd, ref_R, ref_omega, f_d, f_d_dot, normal, app, app_v, lost = (
                coordinate(st.con, p, kin, force_w(kin, w))
            )
            has_normal = True
            st.arm.approach = 1.0 if app else 0.0
            st.arm.approach_v = app_v
            if lost:
                latch(st.arm, _NO_CONTACT, st.con.travel)
        elif p.arm.frame == FRAME_SURFACE:  # the normal at the rigid tool point
            normal, has_normal = surface_normal(
                p.surface.kind, vec3(d.surface_point), vec3(d.surface_normal),
                d.surface_radius, vec3(d.surface_fallback), vec3(ps.x_rigid_w),
            )  # fmt: skip
        arm_health(st.arm, p, w_raw, ps.sat_meas, ps.count_meas, ps.t_sample_meas, t)
        if st.veh.nav_invalid != 0.0:  # invalid navigation: the force axes hold
            st.arm.hold = 1.0
        e_x_r, e_f_z, ori, dls, lim, cond, scale, _ = arm_step_full(
            st.arm, p, kin, ps.q_meas, ps.v_w_meas, ps.omega_w_meas, w, ref_x, ref_xd, ref_R,
            ref_omega, f_d, f_d_dot, normal, has_normal,
        )  # fmt: skip
        limited = lim or run.limited_since_log != 0.0
        run.limited_since_log = 0.0
        sat = False
        for j in range(6):
            sat |= ps.sat_meas[j] != 0.0
        run.n_dls += 1.0 if dls else 0.0
        run.n_limited += 1.0 if limited else 0.0
        run.n_saturated += 1.0 if sat else 0.0
        r = int(run.row)
        log_row(log[r], st, p, t, ref_x, e_x_r, e_f_z, ori, f_d, dls, limited, sat, cond,
                scale)  # fmt: skip
        run.row = r + 1
        if st.arm.fault != 0:  # latched by the controller, which commanded u = 0
            run.stop = 1.0
            run.fault = st.arm.fault
            run.fault_value = st.arm.fault_value
            run.t_stop = t
            run.k = d.n_ticks + 1
            return True
    return False


@kernel
def control_tick(st, p, k, log):
    """Plant tick k (t = k dt) before the plant moves on (any plant's): the controllers
    whose period it is (:func:`controller_tick`), a joint limit met since the last row
    carried to the next; True when the run is over at k (an arm fault, or the last tick)."""
    d = p.d
    run = st.run
    if st.plant.joint_limited != 0.0:
        run.limited_since_log = 1.0
    arm_tick = k % d.n_arm == 0
    veh_tick = k % d.n_veh == 0
    if (arm_tick or veh_tick) and controller_tick(st, p, k * d.dt, arm_tick, veh_tick, log):
        return True
    if k == d.n_ticks:
        run.k = d.n_ticks + 1
        return True
    return False


@kernel
def check_step(st, p, k):
    """After the plant's step to tick k (any plant's): the run's next tick is k; True (the
    run stopped, DIVERGED) when a checked quantity left its bound (:func:`diverged`)."""
    run = st.run
    run.k = k
    if diverged(st, p.d.bounds):
        run.stop = 2.0
        run.fault = _DIVERGED
        run.t_stop = k * p.d.dt
        run.k = p.d.n_ticks + 1
        return True
    return False


@kernel
def run_ticks(st_a, p_a, pushes, noise, log, k_stop):
    """Run plant ticks from st.run.k up to (not including) k_stop, or to the end of the run.

    st_a: the SimState record as a structured array of one element (:func:`start` is run
    first when not started); p_a: the parameter record, likewise (numba types an array of
    records in about 0.5 us, a record in about 17 us); pushes: PushSpec records; noise:
    (m, 6) standard normals; log: (rows, len(SIGNALS)) output. Returns True when the run is
    over (end reached or stopped).
    """
    st = st_a[0]
    p = p_a[0]
    if st.run.started == 0.0:
        start(st, p, pushes, noise)
    d = p.d
    dt = d.dt
    n_ticks = d.n_ticks
    ps, kin = st.plant, st.kin
    k = int(st.run.k)
    k_end = min(k_stop, n_ticks + 1)
    while k < k_end:
        if control_tick(st, p, k, log):
            return True
        plant_step(ps, kin, p, pushes, noise, st.arm.u, st.veh.tau, st.veh.thr_u, (k + 1) * dt)
        k += 1
        if check_step(st, p, k):
            return True
    return k > n_ticks
