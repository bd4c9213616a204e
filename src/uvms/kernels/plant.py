"""The plant of one run: the joints, the emulated ROV (3.8), the Nomad (fig. 3.4), the
compliant tip on the surface (D.3), the pushes, the sensor (6.2) and tau_E (4.51).

State: :class:`PlantState` (record via :func:`init_plant_state`): ``q``, ``q_dot`` (n,)
rad, rad/s; ``eta``, ``eta_dot`` (3,) the Nomad's pose and world velocity (m, m, rad; m/s,
rad/s); ``nu`` (3,) the emulated ROV's body velocity (v); ``sensor`` (SensorState);
``tau_e6`` (6,) the reading carried to v (4.51) [f_v; m_v]; ``x_rigid_w``, ``x_tip_w`` (3,)
the rigid tool point and the deformed tip (w); ``delta`` the penetration (m); ``push_w``,
``f_w`` (3,) the push and the contact force on the tool (w, N); ``joint_limited`` 1 when a
joint hit a position limit in the last step; what the controllers read, with the injected
faults of ``p.inject`` (written by :func:`uvms.kernels.inject.measure_faults` when a
controller reads them: the loop at each controller tick, the runtime's plant node when it
publishes): ``w_meas``, ``sat_meas`` (6,),
``count_meas``, ``t_sample_meas``, ``q_meas`` (n,), ``eta_meas``, ``eta_dot_meas`` (3,),
``nav_t``; ``k_slow`` the slow sensor's last sample index.

Kernels (p: the run's parameter record, :func:`uvms.sim.params.build_params`; kin: the
:class:`uvms.kernels.kinematics.Kinematics` record this plant keeps up to date; pushes: the
record array of PushSpec; noise: (m, 6) standard normals, one row per sensor sample):

- ``joints_step(q, q_dot, u, dt, first_order, a, q_min, q_max)``: the joint loop over dt:
  ideal (q_dot = u, 4.22) or first order (q_dot -> u with a = exp(-dt / T_j)); position
  limits stop the joint. In place; returns whether a joint was limited.
- ``measure(ps, kin, p, pushes, noise, t, first)``: at the state's q and eta, time t: the
  kinematics' poses, contact, pushes, the wrench at the wrist (with the tool's weight and
  buoyancy, :mod:`uvms.kernels.tool`), the sensor (``first``: settle
  it at rest instead of sampling), tau_E.
- ``plant_step(ps, kin, p, pushes, noise, u, tau, t_next)``: one plant step of dt with the
  held joint command u (n,) rad/s and vehicle control tau (3,) (v): joints, the ROV by RK4
  under tau + tau_E, the Nomad following R_wv nu (fig. 3.5), then ``measure`` at t_next.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from uvms.kernels import records
from uvms.kernels.contact import contact, push_force, wrench_wrist
from uvms.kernels.jit import kernel
from uvms.kernels.kinematics import arm_pose, mat9, put3, vec3
from uvms.kernels.linalg import add, mv
from uvms.kernels.nomad import nomad_step
from uvms.kernels.reaction import tau_e
from uvms.kernels.records import codes
from uvms.kernels.rov import rk4_nu
from uvms.kernels.sensor import SensorState, sensor_init, sensor_step
from uvms.kernels.tool import tool_wrench
from uvms.scenarios.schema import ArmSpec

__all__ = [
    "PlantState", "init_plant_state", "joints_step", "measure", "joints_tick",
    "follow_and_measure", "plant_step", "plant_step_commanded",
]  # fmt: skip

JOINT_IDEAL, JOINT_FIRST_ORDER = codes(ArmSpec, "joint_model", "ideal", "first_order")

_Z3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class PlantState:
    """Declaration of the plant's state record (fields in the module docstring)."""

    q: tuple[float, ...] = (0.0,) * 6
    q_dot: tuple[float, ...] = (0.0,) * 6
    eta: tuple[float, float, float] = _Z3
    eta_dot: tuple[float, float, float] = _Z3
    nu: tuple[float, float, float] = _Z3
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
    eta_meas: tuple[float, float, float] = _Z3
    eta_dot_meas: tuple[float, float, float] = _Z3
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
    arm_pose(kin, p, ps.q, ps.eta)  # closed form or the serial chain, by p.d.arm_kind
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
def follow_and_measure(ps, kin, p, pushes, noise, nu, t_next):
    """The Nomad following the body velocity nu (3-tuple, v) through its own loop, then
    :func:`measure` at t_next: ``cmd = R_wv nu`` (fig. 3.5) at the heading of the last
    measure."""
    d = p.d
    put3(ps.nu, nu)
    cmd = mv(mat9(kin.R_wv), nu)  # fig. 3.5: R_wv (D.1) of the last measure's heading
    nomad_step(p.nomad, ps.eta, ps.eta_dot, cmd, d.dt, d.nomad_exp, d.nomad_expm1)
    measure(ps, kin, p, pushes, noise, t_next, False)


@kernel(inline=True)
def plant_step(ps, kin, p, pushes, noise, u, tau, t_next):
    """One plant step of p.d.dt under the held u and tau, ending with :func:`measure`: the
    joints, the emulated ROV (3.8) under tau plus tau_E (4.51) by RK4, the Nomad following it."""
    joints_tick(ps, p, u)
    e = ps.tau_e6
    tau_all = (tau[0] + e[0], tau[1] + e[1], tau[2] + e[5])  # control + contact (4.51)
    nu = rk4_nu(p.rov, vec3(ps.nu), tau_all, p.d.dt)
    follow_and_measure(ps, kin, p, pushes, noise, nu, t_next)


@kernel
def plant_step_commanded(ps, kin, p, pushes, noise, u, nu, t_next):
    """One plant step with the Nomad following a commanded body velocity nu (3,) (v), as in
    the runtime, where the ROV emulation runs in the vehicle node: the joints, then the Nomad
    under ``R_wv nu`` (fig. 3.5), then :func:`measure` at t_next."""
    joints_tick(ps, p, u)
    follow_and_measure(ps, kin, p, pushes, noise, (nu[0], nu[1], nu[2]), t_next)
