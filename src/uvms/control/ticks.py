"""One compiled call per controller tick for Python callers: the runtime nodes and the public
controller classes. No law is written here: each entry point only calls, in order, the kernels
of :mod:`uvms.kernels` that hold the laws.

Why: a numba call from Python that passes a record (``np.record``) spends about 17 us typing
it, one that passes a structured array about 0.5 us. So the records (parameters ``p``,
states, the tick's :class:`uvms.kernels.kinematics.Kinematics`) travel here as structured
arrays of one element, ``a[0]`` the record (see :func:`uvms.kernels.records.one`), and the
kernels get the record.

The entry points are compiled by :func:`uvms.kernels.jit.entry`: as the kernels (numba,
cached on disk), but holding the GIL. In a runtime node the transport's threads wait for the
GIL; a call that released it would hand it to them and wait to get it back (in ``uvms up``
line-contact on a 2-core machine this doubled the arm's compute p99). The kernels they call
are compiled into them, so nothing else changes; :func:`uvms.kernels.jit.jit_disabled` runs
them as Python too.

Entry points (arrays float64; ``p``: the run's parameters, from
:func:`uvms.sim.params.build_params` or :func:`uvms.control.params.controller_params`):

- ``reference_at(p, t, out)``: the task's reference and the force reference at t (s):
  ``out`` (20,) gets x_w (3, m), x_dot_w (3, m/s), R_we (9, row-major), omega_w (3, rad/s),
  f_d (N), f_d_dot (N/s), all in w (:func:`uvms.kernels.tasks.task_reference`,
  :func:`~uvms.kernels.tasks.force_reference`).
- ``kinematics(kin, p, q, eta)``: the tick's poses and Jacobians at q (n,) rad, eta (3,) the
  planar vehicle's pose (x, y m, heading rad of D.1; the runtime runs the planar platform)
  (:func:`~uvms.kernels.kinematics.arm_pose`, :func:`~uvms.kernels.kinematics.arm_jacobians`).
- ``arm_tick(st, p, kin, q, eta_dot, w, ref, normal_w, has_normal, out, R_wr)``:
  :func:`uvms.kernels.arm.arm_step_full` on the ArmState ``st`` (in place) at the kinematics
  ``kin`` (of ``kinematics`` at the same q), with the reference ``ref`` (20,) as
  ``reference_at`` writes it; w (6,) the sensor frame (p); normal_w (3,) the surface's outward
  normal near the tool (w) when has_normal (for ``arm.frame = "surface"``). ``out`` (10,)
  gets e_x_r (3, m, frame r), e_f_z (N), ori_err (rad), dls, limited (0/1), cond,
  speed_scale; the control frame used goes to ``R_wr`` (9,).
- ``vehicle_tick(st, p, kin, eta, w, ref, nav_t=0, t=0)``:
  :func:`uvms.kernels.vehicle.nav_check` (navigation stamped nav_t at t, s) then
  :func:`uvms.kernels.vehicle.vehicle_step` on the VehicleState ``st`` (in place), at the
  tick's kinematics (``kinematics``: R_vp and the manipulability w at the joints).
- ``health_tick(st, p, w, saturated, count, t_sample, t)``: the measurements' health
  (:func:`uvms.kernels.health.arm_health`) on the ArmState ``st`` before ``arm_tick``: w (6,)
  the sample, saturated (6,) its flags, count its counter, t_sample its time, t the tick's
  time (s).
- ``arm_inputs(st, p, kin, q, eta, w, saturated, count, t_sample, t, ref)``: what the arm
  node computes before its checks and the law, in one call: ``health_tick``, then
  ``reference_at`` at t into ref, then ``kinematics`` at q, eta (a call each costs the
  runtime's 7 ms loop about 1 us of typing its arguments).
- ``tare_tick(st, p, kin, w, out)``: the sensor's tare at the kinematics' pose
  (:func:`uvms.kernels.tool.tare`, into st.tare); ``contact_wrench_tick(st, p, kin, w, out)``:
  the reading w (6,) less the tool's weight and buoyancy and the tare, into out (6,).
  ``arm_tick`` applies the same before the law.
- ``rov_emulation(p, kin, nu, tau, w, steps, n_mean, dt, nu_sum)``: the emulated ROV of the
  vehicle node (fig. 3.5): ``steps`` RK4 steps of dt of (3.8), the model (3.1) restricted to
  the plane (:func:`uvms.kernels.rov6.rk4_nu6`), under ``tau`` (3,) (X, Y, N) plus the reading w
  (6,) carried to the vehicle (4.51, :func:`uvms.kernels.reaction.tau_e`, at the kinematics
  ``kin``); nu (3,) in place, the nu after each of the last ``n_mean`` steps added into nu_sum (3,).
"""

from __future__ import annotations

from uvms.kernels.arm import arm_step_full
from uvms.kernels.health import arm_health
from uvms.kernels.jit import entry
from uvms.kernels.kinematics import arm_jacobians, arm_pose, mat9, vec3
from uvms.kernels.reaction import tau_e
from uvms.kernels.rotation import R_wv
from uvms.kernels.rov6 import rk4_nu6
from uvms.kernels.tasks import force_reference, task_reference
from uvms.kernels.tool import contact_wrench, tare
from uvms.kernels.vehicle import nav_check, vehicle_step

__all__ = [
    "REF_SIZE",
    "ARM_OUT_SIZE",
    "reference_at",
    "kinematics",
    "arm_tick",
    "vehicle_tick",
    "rov_emulation",
    "health_tick",
    "arm_inputs",
    "tare_tick",
    "contact_wrench_tick",
]

REF_SIZE = 20
ARM_OUT_SIZE = 10


@entry
def reference_at(p_a, t, out):
    """The task's and the force's reference at t, into out (see the module docstring)."""
    p = p_a[0]
    d = p.d
    x, x_dot, R, omega = task_reference(
        p.task, vec3(d.x0), mat9(d.R0), vec3(d.circle_point), vec3(d.circle_axis),
        d.circle_angle, t,
    )  # fmt: skip
    f_d, f_d_dot = force_reference(p.task.force_n, p.task.force_ramp_s, t)
    for i in range(3):
        out[i] = x[i]
        out[3 + i] = x_dot[i]
        out[15 + i] = omega[i]
    for i in range(9):
        out[6 + i] = R[i]
    out[18] = f_d
    out[19] = f_d_dot


@entry
def kinematics(kin_a, p_a, q, eta):
    """The tick's kinematics at q, eta into kin_a[0] (poses, then the Jacobians), for the arm
    of p (the Zebra-Zero in closed form or a serial chain, by ``p.d.arm_kind``)."""
    p = p_a[0]
    kin = kin_a[0]
    arm_pose(kin, p, q, (eta[0], eta[1], 0.0), R_wv(eta[2]))  # a planar vehicle (D.1)
    arm_jacobians(kin, p, q)


@entry
def arm_tick(st_a, p_a, kin_a, q, eta_dot, w, ref, normal_w, has_normal, out, R_wr_out):
    """:func:`uvms.kernels.arm.arm_step_full` on st_a[0] (see the module docstring)."""
    w_c = contact_wrench(st_a[0], p_a[0].tool, mat9(kin_a[0].R_wp),
                         (w[0], w[1], w[2], w[3], w[4], w[5]))  # less tool and tare  # fmt: skip
    e_x_r, e_f_z, ori, dls, limited, cond, scale, R_wr = arm_step_full(
        st_a[0], p_a[0], kin_a[0], q, (eta_dot[0], eta_dot[1], 0.0), (0.0, 0.0, eta_dot[2]),
        w_c, (ref[0], ref[1], ref[2]),
        (ref[3], ref[4], ref[5]), mat9(ref[6:15]), (ref[15], ref[16], ref[17]), ref[18],
        ref[19], (normal_w[0], normal_w[1], normal_w[2]), has_normal,
    )  # fmt: skip
    for i in range(3):
        out[i] = e_x_r[i]
    out[3] = e_f_z
    out[4] = ori
    out[5] = 1.0 if dls else 0.0
    out[6] = 1.0 if limited else 0.0
    out[7] = cond
    out[8] = scale
    out[9] = 0.0
    for i in range(9):
        R_wr_out[i] = R_wr[i]


@entry
def vehicle_tick(st_a, p_a, kin_a, eta, w, ref, nav_t=0.0, t=0.0):
    """:func:`uvms.kernels.vehicle.vehicle_step` on st_a[0] at the kinematics kin_a[0], after
    :func:`~uvms.kernels.vehicle.nav_check` of the navigation's time nav_t at t (s)."""
    nav_check(st_a[0], p_a[0], nav_t, t)
    vehicle_step(st_a[0], p_a[0], kin_a[0], (eta[0], eta[1], 0.0), R_wv(eta[2]),
                 (w[0], w[1], w[2], w[3], w[4], w[5]), (ref[0], ref[1], ref[2]),
                 mat9(ref[6:15]))  # fmt: skip


@entry
def rov_emulation(p_a, kin_a, nu, tau, w, steps, n_mean, dt, nu_sum):
    """``steps`` RK4 steps of the emulated ROV under tau + tau_E (see the module docstring);
    the nu of the last ``n_mean`` steps summed into nu_sum."""
    p = p_a[0]
    kin = kin_a[0]
    f_v, m_v = tau_e(mat9(kin.R_vp), vec3(kin.x_p_v), (w[0], w[1], w[2], w[3], w[4], w[5]))
    # control + contact (4.51) on X, Y, N: (3.1) restricted to the plane (kernels/plant.py)
    tau_all = (tau[0] + f_v[0], tau[1] + f_v[1], 0.0, 0.0, 0.0, tau[2] + m_v[2])
    R = mat9(kin.R_wv)
    v = (nu[0], nu[1], 0.0, 0.0, 0.0, nu[2])
    for i in range(steps):
        v = rk4_nu6(p.rov_model, v, tau_all, R, vec3(p.rov.current_w), dt)
        if i >= steps - n_mean:
            nu_sum[0] += v[0]
            nu_sum[1] += v[1]
            nu_sum[2] += v[5]
    nu[0], nu[1], nu[2] = v[0], v[1], v[5]


@entry
def health_tick(st_a, p_a, w, saturated, count, t_sample, t):
    """:func:`uvms.kernels.health.arm_health` on st_a[0] (see the module docstring)."""
    arm_health(st_a[0], p_a[0], (w[0], w[1], w[2], w[3], w[4], w[5]), saturated, count,
               t_sample, t)  # fmt: skip


@entry
def arm_inputs(st_a, p_a, kin_a, q, eta, w, saturated, count, t_sample, t, ref):
    """``health_tick``, ``reference_at`` and ``kinematics`` in that order (module docstring)."""
    health_tick(st_a, p_a, w, saturated, count, t_sample, t)
    reference_at(p_a, t, ref)
    kinematics(kin_a, p_a, q, eta)


@entry
def tare_tick(st_a, p_a, kin_a, w):
    """:func:`uvms.kernels.tool.tare` on st_a[0] at the wrist orientation of kin_a[0]."""
    tare(st_a[0], p_a[0].tool, mat9(kin_a[0].R_wp), (w[0], w[1], w[2], w[3], w[4], w[5]))


@entry
def contact_wrench_tick(st_a, p_a, kin_a, w, out):
    """:func:`uvms.kernels.tool.contact_wrench` of w into out (6,)."""
    c = contact_wrench(st_a[0], p_a[0].tool, mat9(kin_a[0].R_wp),
                       (w[0], w[1], w[2], w[3], w[4], w[5]))  # fmt: skip
    for i in range(6):
        out[i] = c[i]
