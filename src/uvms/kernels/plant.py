"""The plant of one run: the joints, the vehicle (3.1), its actuation (the Nomad of fig. 3.4,
a wrench, or thrusters), the compliant tip on the surface (D.3), the pushes, the sensor (6.2)
and tau_E (4.51).

State: :class:`PlantState` (record via :func:`init_plant_state`): ``q``, ``q_dot`` (n,)
rad, rad/s; the vehicle's pose ``x_w`` (3,) m and ``R_wv`` (9,) row-major (v into w),
its body velocity ``nu`` (6,) [u, v, w; p, q, r] in v (m/s, rad/s), the velocity of its
origin ``v_w`` and its angular velocity ``omega_w`` (3,) in w; ``eta`` (3,) the planar pose
(x, y, the heading phi of D.1, unwrapped): the Nomad's own state with ``eta_dot`` (3,) its
world velocity (m/s, rad/s), or the 6-DOF pose's projection (``eta_dot`` unused); the
thrusters' ``thr_f``, ``thr_f_cmd`` (8,) thrust and commanded thrust (N) and ``thr_alive``
(8,) 1/0; ``sensor`` (SensorState); ``tau_e6`` (6,) the reading carried to v (4.51)
[f_v; m_v]; ``x_rigid_w``, ``x_tip_w`` (3,) the rigid tool point and the deformed tip (w);
``delta`` the penetration (m); ``push_w``, ``f_w`` (3,) the push and the contact force on the
tool (w, N); ``joint_limited`` 1 when a joint hit a position limit in the last step; what
the controllers read, with the injected faults of ``p.inject`` (written by
:func:`uvms.kernels.inject.measure_faults` when a controller reads them: the loop at each
controller tick, the runtime's plant node when it publishes): ``w_meas``, ``sat_meas`` (6,),
``count_meas``, ``t_sample_meas``, ``q_meas`` (n,), ``x_w_meas``, ``R_wv_meas``,
``v_w_meas``, ``omega_w_meas``, ``nav_t``; ``k_slow`` the slow sensor's last sample index.

The vehicle is one model, (3.1) with restoring forces (:mod:`uvms.kernels.rov6`, record
``p.rov_model``); the thesis's reduced model is it restricted to surge, sway and yaw
(diagonal M, no restoring forces, tau on X, Y, N only: a planar motion stays planar).
``p.rov.actuation`` says what moves it: "nomad" (the thesis: the model's velocity is the
Nomad's command, fig. 3.5, and the Nomad's lagged loop moves the vehicle), "wrench" (the
controller's tau) or "thrusters" (their commands through the curve, the lag and B f,
:mod:`uvms.kernels.thrusters`, a failed one giving none).

Kernels (p: the run's parameter record, :func:`uvms.sim.params.build_params`; kin: the
:class:`uvms.kernels.kinematics.Kinematics` record this plant keeps up to date; pushes: the
record array of PushSpec; noise: (m, 6) standard normals, one row per sensor sample):

- ``joints_step(q, q_dot, u, dt, first_order, a, q_min, q_max)``: the joint loop over dt:
  ideal (q_dot = u, 4.22) or first order (q_dot -> u with a = exp(-dt / T_j)); position
  limits stop the joint. In place; returns whether a joint was limited.
- ``measure(ps, kin, p, pushes, noise, t, first)``: at the state's q and pose, time t: the
  kinematics' poses, contact, pushes, the wrench at the wrist (with the tool's weight and
  buoyancy, :mod:`uvms.kernels.tool`), the sensor (``first``: settle
  it at rest instead of sampling), tau_E.
- ``plant_start(ps, kin, p, pushes, noise, q0, eta0, z0)``: at rest at q0 and the level
  pose (eta0, z0), the sensor settled (t = 0).
- ``plant_step(ps, kin, p, pushes, noise, u, tau, thr_u, t_next)``: one plant step of dt
  with the held joint command u (n,) rad/s, the vehicle's control tau (6,) (v) and thruster
  commands thr_u (8,) in [-1, 1]: joints, the vehicle by RK4 under its actuation plus tau_E,
  then ``measure`` at t_next.
- ``plant_step_commanded(ps, kin, p, pushes, noise, u, nu, t_next)``: the Nomad following a
  commanded body velocity (the runtime's plant node).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from uvms.kernels import records
from uvms.kernels.contact import contact, push_force, wrench_wrist
from uvms.kernels.inject import thrusters_alive
from uvms.kernels.jit import kernel
from uvms.kernels.kinematics import arm_pose, mat9, put3, put9, vec3
from uvms.kernels.linalg import add, mv
from uvms.kernels.nomad import nomad_step
from uvms.kernels.orientation import wrap_angle
from uvms.kernels.reaction import tau_e
from uvms.kernels.records import codes
from uvms.kernels.rotation import R_wv as R_wv_of
from uvms.kernels.rotation import heading
from uvms.kernels.rov6 import pose_step, rk4_nu6
from uvms.kernels.sensor import SensorState, sensor_init, sensor_step
from uvms.kernels.thrusters import command_to_thrust, thrust_lag, thrust_wrench
from uvms.kernels.tool import tool_wrench
from uvms.scenarios.schema import N_THRUSTERS, ArmSpec, RovSpec

__all__ = [
    "PlantState", "init_plant_state", "joints_step", "measure", "joints_tick",
    "set_planar_pose", "plant_start", "follow_and_measure", "planar_rov_step", "plant_step",
    "plant_step_commanded",
    "ACT_NOMAD", "ACT_WRENCH", "ACT_THRUSTERS",
]  # fmt: skip

JOINT_IDEAL, JOINT_FIRST_ORDER = codes(ArmSpec, "joint_model", "ideal", "first_order")
ACT_NOMAD, ACT_WRENCH, ACT_THRUSTERS = codes(RovSpec, "actuation", "nomad", "wrench", "thrusters")

_Z3 = (0.0, 0.0, 0.0)
_Z9 = (0.0,) * 9
_ZT = (0.0,) * N_THRUSTERS


@dataclass(frozen=True)
class PlantState:
    """Declaration of the plant's state record (fields in the module docstring)."""

    q: tuple[float, ...] = (0.0,) * 6
    q_dot: tuple[float, ...] = (0.0,) * 6
    x_w: tuple[float, float, float] = _Z3
    R_wv: tuple[float, ...] = _Z9
    nu: tuple[float, ...] = (0.0,) * 6
    v_w: tuple[float, float, float] = _Z3
    omega_w: tuple[float, float, float] = _Z3
    eta: tuple[float, float, float] = _Z3
    eta_dot: tuple[float, float, float] = _Z3
    thr_f: tuple[float, ...] = _ZT
    thr_f_cmd: tuple[float, ...] = _ZT
    thr_alive: tuple[float, ...] = _ZT
    sensor: SensorState = field(default_factory=SensorState)
    tau_e6: tuple[float, ...] = (0.0,) * 6
    x_rigid_w: tuple[float, float, float] = _Z3
    x_tip_w: tuple[float, float, float] = _Z3
    delta: float = 0.0
    push_w: tuple[float, float, float] = _Z3
    f_w: tuple[float, float, float] = _Z3
    joint_limited: float = 0.0
    w_meas: tuple[float, ...] = (0.0,) * 6
    sat_meas: tuple[float, ...] = (0.0,) * 6
    count_meas: float = 0.0
    t_sample_meas: float = 0.0
    q_meas: tuple[float, ...] = (0.0,) * 6
    x_w_meas: tuple[float, float, float] = _Z3
    R_wv_meas: tuple[float, ...] = _Z9
    v_w_meas: tuple[float, float, float] = _Z3
    omega_w_meas: tuple[float, float, float] = _Z3
    nav_t: float = 0.0
    k_slow: float = -1.0


def init_plant_state(n: int = 6) -> np.record:
    """A zero plant state for n joints (set q, eta, then :func:`measure` with first=True)."""
    z = (0.0,) * n
    return records.record(PlantState(q=z, q_dot=z, q_meas=z))


@kernel
def joints_step(q, q_dot, u, dt, first_order, a, q_min, q_max):
    """The joints over dt (in place); True when a position limit stopped one."""
    limited = False
    for j in range(q.shape[0]):
        uj = u[j]
        qd = uj + (q_dot[j] - uj) * a if first_order else uj
        qn = q[j] + qd * dt
        qc = min(max(qn, q_min[j]), q_max[j])
        if qc != qn:
            limited = True
            qd = 0.0
        q[j] = qc
        q_dot[j] = qd
    return limited


@kernel(inline=True)
def measure(ps, kin, p, pushes, noise, t, first):
    """Kinematics, contact, push, sensor and tau_E at the plant state, time t."""
    d = p.d
    arm_pose(kin, p, ps.q, vec3(ps.x_w), mat9(ps.R_wv))  # closed form or chain (p.d.arm_kind)
    x_rigid = vec3(kin.x_e_w)
    put3(ps.x_rigid_w, x_rigid)
    delta, x_c, force_w = contact(
        p.surface.kind, vec3(d.surface_point), vec3(d.surface_normal), d.surface_radius,
        vec3(d.surface_fallback), d.tip_stiffness, x_rigid,
    )  # fmt: skip
    ps.delta = delta
    put3(ps.x_tip_w, x_c)
    put3(ps.f_w, force_w)
    push_w = push_force(pushes, t)
    put3(ps.push_w, push_w)
    w = wrench_wrist(mat9(kin.R_wp), vec3(kin.x_p_w), x_c, add(force_w, push_w))
    if p.tool.mass_kg != 0.0 or p.tool.volume_m3 != 0.0:  # the tool's weight and buoyancy
        tw = tool_wrench(p.tool, mat9(kin.R_wp))
        w = (w[0] + tw[0], w[1] + tw[1], w[2] + tw[2], w[3] + tw[3], w[4] + tw[4], w[5] + tw[5])
    sense(ps, kin, p, w, noise, t, first)


@kernel(inline=True)
def sense(ps, kin, p, w, noise, t, first):
    """The F/T sensor's reading of the wrist wrench w (6-tuple, frame p, N and N m about the
    wrist centre) at time t into ps.sensor (:mod:`uvms.kernels.sensor`; ``first``: settled at
    rest under w), and tau_E of that reading carried to the vehicle (4.51) into ps.tau_e6
    (frame v, N and N m). Every plant's measurement ends here (the internal one's
    :func:`measure`, MuJoCo's :func:`uvms.mujoco.plant.measure`)."""
    d = p.d
    ss = ps.sensor
    if first:  # at rest under the initial wrench
        sensor_init(ss, p.sensor, d.sensor_limit, w, t)
    sensor_step(ss, p.sensor, d.sensor_limit, d.sensor_a, w, t, noise)
    o = ss.out
    f_v, m_v = tau_e(mat9(kin.R_vp), vec3(kin.x_p_v), (o[0], o[1], o[2], o[3], o[4], o[5]))
    e = ps.tau_e6
    e[0], e[1], e[2] = f_v
    e[3], e[4], e[5] = m_v


@kernel(inline=True)
def joints_tick(ps, p, u):
    """The joints over one plant step under the held rates u (n,) (4.22 or fig. 4.2)."""
    dt = p.d.dt
    first_order = p.arm.joint_model == JOINT_FIRST_ORDER  # fig. 4.2, else q_dot = u (4.22)
    a = math.exp(-dt / p.arm.joint_time_constant_s) if first_order else 0.0
    limited = joints_step(ps.q, ps.q_dot, u, dt, first_order, a, p.geom.q_min, p.geom.q_max)
    ps.joint_limited = 1.0 if limited else 0.0


@kernel(inline=True)
def set_planar_pose(ps):
    """The pose x_w, R_wv (D.1) and velocities v_w, omega_w of the planar pose eta and its
    world velocity eta_dot (the Nomad's), z = 0."""
    e, ed = ps.eta, ps.eta_dot
    put3(ps.x_w, (e[0], e[1], 0.0))
    put9(ps.R_wv, R_wv_of(e[2]))
    put3(ps.v_w, (ed[0], ed[1], 0.0))
    put3(ps.omega_w, (0.0, 0.0, ed[2]))


@kernel
def plant_start(ps, kin, p, pushes, noise, q0, eta0, z0):
    """At rest at q0 (n,) rad and the level pose of eta0 (3,) (m, m, heading rad of D.1) at
    height z0 (m), every thruster alive, the sensor settled under the initial wrench (t = 0)."""
    for j in range(ps.q.shape[0]):
        ps.q[j] = q0[j]
        ps.q_dot[j] = 0.0
    for j in range(3):
        ps.eta[j] = eta0[j]
        ps.eta_dot[j] = 0.0
    for j in range(6):
        ps.nu[j] = 0.0
    set_planar_pose(ps)
    ps.x_w[2] = z0
    for j in range(ps.thr_alive.shape[0]):
        ps.thr_alive[j] = 1.0
        ps.thr_f[j] = 0.0
    ps.sensor.noise_i = 0.0
    ps.sensor.m_last = -1.0
    measure(ps, kin, p, pushes, noise, 0.0, True)
    ps.joint_limited = 0.0


@kernel(inline=True)
def follow_and_measure(ps, kin, p, pushes, noise, nu, t_next):
    """The Nomad following the body velocity nu (3-tuple (u, v, r), v) through its own loop,
    then :func:`measure` at t_next: ``cmd = R_wv nu`` (fig. 3.5) at the heading of the last
    step."""
    d = p.d
    cmd = mv(mat9(ps.R_wv), nu)  # fig. 3.5, R_wv of the heading now (D.1)
    nomad_step(p.nomad, ps.eta, ps.eta_dot, cmd, d.dt, d.nomad_exp, d.nomad_expm1)
    set_planar_pose(ps)
    measure(ps, kin, p, pushes, noise, t_next, False)


@kernel(inline=True)
def _thruster_wrench(ps, p, thr_u, t):
    """The thrusters' wrench B f (6-tuple, v) over the step from t (s): each command through
    the thrust curve, the failed ones (``thruster_fail`` active at t) dead, the lag."""
    thrusters_alive(p.inject, t, ps.thr_alive)
    for i in range(ps.thr_f_cmd.shape[0]):
        ps.thr_f_cmd[i] = command_to_thrust(p.thr, thr_u[i])
    thrust_lag(p.thr, ps.thr_f, ps.thr_f_cmd, ps.thr_alive, p.d.dt)
    return thrust_wrench(p.thr, ps.thr_f)


@kernel(inline=True)
def _move_vehicle(ps, p, tau_all, current):
    """The vehicle's body velocity after dt by RK4 of (3.1) under tau_all (6-tuple, v) in the
    current (3-tuple, w), then its pose by the exact exponential at the new velocity
    (:func:`uvms.kernels.rov6.pose_step`); v_w, omega_w and the planar pose eta (the heading
    unwrapped) follow."""
    dt = p.d.dt
    R = mat9(ps.R_wv)
    n = ps.nu
    nu = rk4_nu6(p.rov_model, (n[0], n[1], n[2], n[3], n[4], n[5]), tau_all, R, current, dt)
    x_n, R_n = pose_step(vec3(ps.x_w), R, nu, dt)
    for i in range(6):
        n[i] = nu[i]
    put3(ps.x_w, x_n)
    put9(ps.R_wv, R_n)
    put3(ps.v_w, mv(R_n, (nu[0], nu[1], nu[2])))
    put3(ps.omega_w, mv(R_n, (nu[3], nu[4], nu[5])))
    ps.eta[0], ps.eta[1] = x_n[0], x_n[1]
    ps.eta[2] += wrap_angle(heading(R_n) - ps.eta[2])  # the heading of D.1, unwrapped


@kernel(inline=True)
def planar_rov_step(p, nu, tau, R_wv, dt):
    """The emulated ROV of the Nomad (fig. 3.5): one RK4 step over dt (s) of the vehicle model
    (3.1) restricted to the plane, (3.8) with (3.12)-(3.14): nu (u, v, r) in v (m/s, rad/s)
    under tau (X, Y, N) in v (N, N m, control plus tau_E), R_wv the heading's rotation (D.1,
    9-tuple), in ``rov.current_w``. Returns the new (u, v, r); heave, roll and pitch, 0 on
    entry, stay 0 (diagonal M). The plant's step and the runtime's vehicle node call it."""
    nu6 = (nu[0], nu[1], 0.0, 0.0, 0.0, nu[2])
    tau6 = (tau[0], tau[1], 0.0, 0.0, 0.0, tau[2])
    v = rk4_nu6(p.rov_model, nu6, tau6, R_wv, vec3(p.rov.current_w), dt)
    return (v[0], v[1], v[5])


@kernel(inline=True)
def plant_step(ps, kin, p, pushes, noise, u, tau, thr_u, t_next):
    """One plant step of p.d.dt under the held u (n,), tau (6,) and thr_u (8,), ending with
    :func:`measure` (module docstring)."""
    joints_tick(ps, p, u)
    e = ps.tau_e6
    act = p.rov.actuation
    if act == ACT_NOMAD:  # (3.8) on X, Y, N plus tau_E; the Nomad follows (fig. 3.5)
        n = ps.nu
        nu = planar_rov_step(p, (n[0], n[1], n[5]), (tau[0] + e[0], tau[1] + e[1],
                             tau[5] + e[5]), mat9(ps.R_wv), p.d.dt)  # fmt: skip
        n[0], n[1], n[2], n[3], n[4], n[5] = nu[0], nu[1], 0.0, 0.0, 0.0, nu[2]
        follow_and_measure(ps, kin, p, pushes, noise, nu, t_next)
        return
    if act == ACT_THRUSTERS:
        w = _thruster_wrench(ps, p, thr_u, t_next - p.d.dt)
    else:
        w = (tau[0], tau[1], tau[2], tau[3], tau[4], tau[5])
    tau_all = (w[0] + e[0], w[1] + e[1], w[2] + e[2], w[3] + e[3], w[4] + e[4], w[5] + e[5])
    _move_vehicle(ps, p, tau_all, vec3(p.rov.current_w))  # (3.1) with tau_E (3.8)
    measure(ps, kin, p, pushes, noise, t_next, False)


@kernel
def plant_step_commanded(ps, kin, p, pushes, noise, u, nu, t_next):
    """One plant step with the Nomad following a commanded body velocity nu (3,) (u, v, r in
    v), as in the runtime, where the ROV emulation runs in the vehicle node: the joints, then
    the Nomad under ``R_wv nu`` (fig. 3.5), then :func:`measure` at t_next."""
    joints_tick(ps, p, u)
    n = ps.nu
    n[0], n[1], n[2], n[3], n[4], n[5] = nu[0], nu[1], 0.0, 0.0, 0.0, nu[2]
    follow_and_measure(ps, kin, p, pushes, noise, (nu[0], nu[1], nu[2]), t_next)
