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

The flat float64 arrays the entries exchange are records declared once, here:
:class:`TickReference` (``ref``, :data:`REF_SIZE` floats) and :class:`ArmTickOutput` (``out``,
:data:`ARM_OUT_SIZE`); the kernels index them through the offsets derived from those
declarations (:data:`REF_X`, :data:`OUT_E_F_Z`, ...), and Python reads them by name through
:func:`named` (``named(ref, REF)["f_d"]``, a view: no copy).

- ``reference_at(p, t, out)``: the task's reference and the force reference at t (s) into
  ``out`` (a :class:`TickReference`: x_w, x_dot_w, R_we, omega_w, f_d, f_d_dot, all in w;
  :func:`uvms.kernels.tasks.task_reference`, :func:`~uvms.kernels.tasks.force_reference`).
- ``kinematics(kin, p, q, eta)``: the tick's poses and Jacobians at q (n,) rad, eta (3,) the
  planar vehicle's pose (x, y m, heading rad of D.1)
  (:func:`~uvms.kernels.kinematics.arm_pose`, :func:`~uvms.kernels.kinematics.arm_jacobians`);
  ``kinematics_pose(kin, p, q, x_w, R_wv)`` the same at the full pose x_w (3,) m, R_wv (9,)
  row-major (any platform: the runtime's nodes).
- ``arm_tick(st, p, kin, q, eta_dot, w, ref, normal_w, has_normal, out, R_wr)``:
  :func:`uvms.kernels.arm.arm_step_full` on the ArmState ``st`` (in place) at the kinematics
  ``kin`` (of ``kinematics`` at the same q), with the reference ``ref`` as ``reference_at``
  writes it; w (6,) the sensor frame (p); normal_w (3,) the surface's outward normal near the
  tool (w) when has_normal (for ``arm.frame = "surface"``). ``out`` (an
  :class:`ArmTickOutput`) gets e_x_r (3, m, frame r), e_f_z (N), ori_err (rad), dls,
  limited (0/1), cond, speed_scale; the control frame used goes to ``R_wr`` (9,).
- ``vehicle_tick(st, p, kin, eta, w, ref, nav_t=0, t=0)``:
  :func:`uvms.kernels.vehicle.nav_check` (navigation stamped nav_t at t, s) then
  :func:`uvms.kernels.vehicle.vehicle_step` on the VehicleState ``st`` (in place), at the
  tick's kinematics (``kinematics``: R_vp and the manipulability w at the joints); then, for
  ``rov.actuation = "thrusters"``, :func:`uvms.kernels.vehicle.allocate_thrusters` (st.tau
  to st.thr_u), as ``controller_tick``. ``vehicle_pose_tick(st, p, kin, x_w, R_wv, w, ref,
  nav_t, t)``: the same at the full measured pose x_w (3,) m, R_wv (9,) row-major.
- ``health_tick(st, p, w, saturated, count, t_sample, t)``: the measurements' health
  (:func:`uvms.kernels.health.arm_health`) on the ArmState ``st`` before ``arm_tick``: w (6,)
  the sample, saturated (6,) its flags, count its counter, t_sample its time, t the tick's
  time (s).
- ``arm_node_tick(st, con, vst, p, kin, q, x_pose, R_pose, x_meas, R_meas, v_w, omega_w,
  nav_t, w, saturated, count, t_sample, t, veh_tick, start_due, tare_due, ref, out, R_wr)``:
  the runtime arm node's whole tick in one call (each call costs the 7 ms loop about 1 us of
  typing its arguments): the arm part of :func:`uvms.kernels.loop.controller_tick`, kernel for
  kernel and in its order (see the entry's docstring), with the controllers' start of
  :func:`uvms.kernels.loop.start_controllers` on the first good sample. Returns whether that
  start was taken this tick.
- ``vehicle_contact_tick(st, p, kin, eta, w, x_ref, normal_w, R_ref, nav_t, t)``: the vehicle
  tick under the contact coordination, as ``controller_tick`` makes it: ``nav_check``, then
  ``vehicle_step`` on the reference (4.48) from the measured contact
  (:func:`uvms.kernels.vehicle.contact_reference` of the coordination's x_ref, estimated
  outward normal normal_w (w) and R_ref (9,), row-major R_we^d);
  ``vehicle_contact_pose_tick(st, p, kin, x_w, R_wv, w, x_ref, normal_w, R_ref, nav_t, t)``
  the same at the full measured pose.
- ``tare_tick(st, p, kin, w, out)``: the sensor's tare at the kinematics' pose
  (:func:`uvms.kernels.tool.tare`, into st.tare); ``contact_wrench_tick(st, p, kin, w, out)``:
  the reading w (6,) less the tool's weight and buoyancy and the tare, into out (6,).
  ``arm_tick`` applies the same before the law.
- ``rov_emulation(p, kin, nu, tau, w, steps, n_mean, dt, nu_sum)``: the emulated ROV of the
  vehicle node (fig. 3.5): ``steps`` RK4 steps of dt of (3.8), the model (3.1) restricted to
  the plane (:func:`uvms.kernels.plant.planar_rov_step`, the plant's own), under ``tau``
  (3,) (X, Y, N) plus the reading w (6,) carried to the vehicle (4.51,
  :func:`uvms.kernels.reaction.tau_e`, at the kinematics ``kin``); nu (3,) in place, the nu
  after each of the last ``n_mean`` steps added into nu_sum (3,).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uvms.faults import Fault
from uvms.kernels import records
from uvms.kernels.arm import COORD_CONTACT, arm_step_full, latch
from uvms.kernels.contact import surface_normal
from uvms.kernels.contact_state import FREE, contact_start, coordinate, force_w
from uvms.kernels.frames import FRAME_SURFACE
from uvms.kernels.health import arm_health
from uvms.kernels.jit import entry, kernel
from uvms.kernels.kinematics import arm_jacobians, arm_pose, mat9, vec3
from uvms.kernels.plant import ACT_THRUSTERS, planar_rov_step
from uvms.kernels.reaction import tau_e
from uvms.kernels.rotation import R_wv
from uvms.kernels.tasks import force_reference, task_reference
from uvms.kernels.tool import contact_wrench, tare
from uvms.kernels.vehicle import allocate_thrusters, contact_reference, nav_check, vehicle_step

__all__ = [
    "TickReference",
    "ArmTickOutput",
    "REF",
    "ARM_OUT",
    "REF_SIZE",
    "ARM_OUT_SIZE",
    "named",
    "reference_at",
    "kinematics",
    "kinematics_pose",
    "arm_tick",
    "vehicle_tick",
    "vehicle_pose_tick",
    "vehicle_contact_pose_tick",
    "rov_emulation",
    "health_tick",
    "arm_node_tick",
    "vehicle_contact_tick",
    "tare_tick",
    "contact_wrench_tick",
]

_NO_CONTACT = int(Fault.NO_CONTACT)


@dataclass(frozen=True)
class TickReference:
    """Declaration of a tick's reference (all in w): the tool point x_w (m), its velocity
    x_dot_w (m/s), the tool's rotation R_we (R_we^d, row-major 9), its angular velocity
    omega_w (rad/s); the force reference f_d (N, pressing) and its rate f_d_dot (N/s)."""

    x_w: tuple[float, float, float] = (0.0, 0.0, 0.0)
    x_dot_w: tuple[float, float, float] = (0.0, 0.0, 0.0)
    R_we: tuple[float, ...] = (0.0,) * 9
    omega_w: tuple[float, float, float] = (0.0, 0.0, 0.0)
    f_d: float = 0.0
    f_d_dot: float = 0.0


@dataclass(frozen=True)
class ArmTickOutput:
    """Declaration of what an arm tick returns besides its state: the position error e_x_r
    (m, frame r), the force error e_f_z (N, along z_r), the orientation error ori_err (rad),
    dls and limited (0/1: damped least squares active, a rate or position limit cut), the
    condition number cond of the inverted Jacobians and the speed_scale it gave."""

    e_x_r: tuple[float, float, float] = (0.0, 0.0, 0.0)
    e_f_z: float = 0.0
    ori_err: float = 0.0
    dls: float = 0.0
    limited: float = 0.0
    cond: float = 0.0
    speed_scale: float = 0.0


REF = records.dtype_of(TickReference())
ARM_OUT = records.dtype_of(ArmTickOutput())


def _offsets(dtype: np.dtype) -> dict[str, int]:
    """Each field's first float in the flat float64 array of a record of ``dtype``."""
    return {name: dtype.fields[name][1] // 8 for name in dtype.names}


REF_SIZE = REF.itemsize // 8
ARM_OUT_SIZE = ARM_OUT.itemsize // 8
_R, _O = _offsets(REF), _offsets(ARM_OUT)  # the kernels' indices, by field name
REF_X, REF_XD, REF_R, REF_OMEGA = _R["x_w"], _R["x_dot_w"], _R["R_we"], _R["omega_w"]
REF_F_D, REF_F_D_DOT = _R["f_d"], _R["f_d_dot"]
OUT_E_X_R, OUT_E_F_Z, OUT_ORI, OUT_DLS = _O["e_x_r"], _O["e_f_z"], _O["ori_err"], _O["dls"]
OUT_LIMITED, OUT_COND, OUT_SCALE = _O["limited"], _O["cond"], _O["speed_scale"]


def named(flat: np.ndarray, dtype: np.dtype) -> np.void:
    """The record ``dtype`` (:data:`REF`, :data:`ARM_OUT`) over the flat float64 array
    ``flat`` of an entry point, fields by name; a view (it shows what the entry wrote)."""
    return flat.view(dtype)[0]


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
    _put_reference(out, x, x_dot, R, omega, f_d, f_d_dot)


@kernel
def _put_reference(out, x, x_dot, R, omega, f_d, f_d_dot):
    """A :class:`TickReference` into the flat array out (fields by their offsets)."""
    for i in range(3):
        out[REF_X + i] = x[i]
        out[REF_XD + i] = x_dot[i]
        out[REF_OMEGA + i] = omega[i]
    for i in range(9):
        out[REF_R + i] = R[i]
    out[REF_F_D] = f_d
    out[REF_F_D_DOT] = f_d_dot


@kernel
def _put_output(out, e_x_r, e_f_z, ori, dls, limited, cond, scale):
    """An :class:`ArmTickOutput` into the flat array out (fields by their offsets)."""
    for i in range(3):
        out[OUT_E_X_R + i] = e_x_r[i]
    out[OUT_E_F_Z] = e_f_z
    out[OUT_ORI] = ori
    out[OUT_DLS] = 1.0 if dls else 0.0
    out[OUT_LIMITED] = 1.0 if limited else 0.0
    out[OUT_COND] = cond
    out[OUT_SCALE] = scale


@entry
def kinematics(kin_a, p_a, q, eta):
    """The tick's kinematics at q, eta into kin_a[0] (poses, then the Jacobians), for the arm
    of p (the Zebra-Zero in closed form or a serial chain, by ``p.d.arm_kind``)."""
    _kinematics(kin_a[0], p_a[0], q, (eta[0], eta[1], 0.0), R_wv(eta[2]))  # planar (D.1)


@entry
def kinematics_pose(kin_a, p_a, q, x_w, R_wv_a):
    """The tick's kinematics at q (n,) rad and the vehicle pose x_w (3,) m, R_wv_a (9,)
    row-major (v into w) into kin_a[0], as :func:`kinematics` (any platform)."""
    _kinematics(kin_a[0], p_a[0], q, vec3(x_w), mat9(R_wv_a))


@kernel
def _kinematics(kin, p, q, x_w, R):
    """:func:`~uvms.kernels.kinematics.arm_pose` at the pose x_w, R (tuples), then
    :func:`~uvms.kernels.kinematics.arm_jacobians` at q."""
    arm_pose(kin, p, q, x_w, R)
    arm_jacobians(kin, p, q)


@entry
def arm_tick(st_a, p_a, kin_a, q, eta_dot, w, ref, normal_w, has_normal, out, R_wr_out):
    """:func:`uvms.kernels.arm.arm_step_full` on st_a[0] (see the module docstring)."""
    w_c = contact_wrench(st_a[0], p_a[0].tool, mat9(kin_a[0].R_wp),
                         (w[0], w[1], w[2], w[3], w[4], w[5]))  # less tool and tare  # fmt: skip
    e_x_r, e_f_z, ori, dls, limited, cond, scale, R_wr = arm_step_full(
        st_a[0], p_a[0], kin_a[0], q, (eta_dot[0], eta_dot[1], 0.0), (0.0, 0.0, eta_dot[2]),
        w_c, vec3(ref[REF_X:]), vec3(ref[REF_XD:]), mat9(ref[REF_R:]), vec3(ref[REF_OMEGA:]),
        ref[REF_F_D], ref[REF_F_D_DOT], (normal_w[0], normal_w[1], normal_w[2]), has_normal,
    )  # fmt: skip
    _put_output(out, e_x_r, e_f_z, ori, dls, limited, cond, scale)
    for i in range(9):
        R_wr_out[i] = R_wr[i]


@kernel
def _vehicle_control(st, p, kin, x_w, R, w, x_v, R_ref, nav_t, t):
    """A vehicle tick of :func:`uvms.kernels.loop.controller_tick`, in its order:
    :func:`~uvms.kernels.vehicle.nav_check` of the navigation's time nav_t at t (s),
    :func:`~uvms.kernels.vehicle.vehicle_step` at the measured pose x_w, R (tuples) on the
    reference x_v, R_ref, then (``rov.actuation = "thrusters"``)
    :func:`~uvms.kernels.vehicle.allocate_thrusters` (st.tau to st.thr_u)."""
    nav_check(st, p, nav_t, t)
    vehicle_step(st, p, kin, x_w, R, (w[0], w[1], w[2], w[3], w[4], w[5]), x_v, R_ref)
    if p.rov.actuation == ACT_THRUSTERS:
        allocate_thrusters(st, p, t)


@entry
def vehicle_tick(st_a, p_a, kin_a, eta, w, ref, nav_t=0.0, t=0.0):
    """:func:`uvms.kernels.vehicle.vehicle_step` on st_a[0] at the kinematics kin_a[0], after
    :func:`~uvms.kernels.vehicle.nav_check` of the navigation's time nav_t at t (s), at the
    planar pose eta (3,) (D.1); see :func:`vehicle_pose_tick`."""
    _vehicle_control(st_a[0], p_a[0], kin_a[0], (eta[0], eta[1], 0.0), R_wv(eta[2]), w,
                     vec3(ref[REF_X:]), mat9(ref[REF_R:]), nav_t, t)  # fmt: skip


@entry
def vehicle_pose_tick(st_a, p_a, kin_a, x_w, R_wv_a, w, ref, nav_t, t):
    """The vehicle tick on the task's reference ``ref`` at the measured pose x_w (3,) m,
    R_wv_a (9,) row-major: ``nav_check``, ``vehicle_step``, for thrusters
    ``allocate_thrusters`` (st_a[0].thr_u), as :func:`uvms.kernels.loop.controller_tick`."""
    _vehicle_control(st_a[0], p_a[0], kin_a[0], vec3(x_w), mat9(R_wv_a), w,
                     vec3(ref[REF_X:]), mat9(ref[REF_R:]), nav_t, t)  # fmt: skip


@entry
def vehicle_contact_tick(st_a, p_a, kin_a, eta, w, x_ref, normal_w, R_ref, nav_t=0.0, t=0.0):
    """The vehicle tick under the contact coordination (module docstring), as
    :func:`uvms.kernels.loop.controller_tick` makes it, at the planar pose eta (3,)."""
    x_v = contact_reference(vec3(x_ref), vec3(kin_a[0].x_e_w), vec3(normal_w))  # (4.48)
    _vehicle_control(st_a[0], p_a[0], kin_a[0], (eta[0], eta[1], 0.0), R_wv(eta[2]), w, x_v,
                     mat9(R_ref), nav_t, t)  # fmt: skip


@entry
def vehicle_contact_pose_tick(st_a, p_a, kin_a, x_w, R_wv_a, w, x_ref, normal_w, R_ref, nav_t,
                              t):  # fmt: skip
    """:func:`vehicle_contact_tick` at the measured pose x_w (3,) m, R_wv_a (9,) row-major."""
    x_v = contact_reference(vec3(x_ref), vec3(kin_a[0].x_e_w), vec3(normal_w))  # (4.48)
    _vehicle_control(st_a[0], p_a[0], kin_a[0], vec3(x_w), mat9(R_wv_a), w, x_v, mat9(R_ref),
                     nav_t, t)  # fmt: skip


@entry
def rov_emulation(p_a, kin_a, nu, tau, w, steps, n_mean, dt, nu_sum):
    """``steps`` RK4 steps of the emulated ROV under tau + tau_E (see the module docstring);
    the nu of the last ``n_mean`` steps summed into nu_sum."""
    p = p_a[0]
    kin = kin_a[0]
    f_v, m_v = tau_e(mat9(kin.R_vp), vec3(kin.x_p_v), (w[0], w[1], w[2], w[3], w[4], w[5]))
    tau_all = (tau[0] + f_v[0], tau[1] + f_v[1], tau[2] + m_v[2])  # control + contact (4.51)
    R = mat9(kin.R_wv)
    v = (nu[0], nu[1], nu[2])
    for i in range(steps):
        v = planar_rov_step(p, v, tau_all, R, dt)  # the plant's emulation (kernels/plant)
        if i >= steps - n_mean:
            nu_sum[0] += v[0]
            nu_sum[1] += v[1]
            nu_sum[2] += v[2]
    nu[0], nu[1], nu[2] = v


@entry
def health_tick(st_a, p_a, w, saturated, count, t_sample, t):
    """:func:`uvms.kernels.health.arm_health` on st_a[0] (see the module docstring)."""
    arm_health(st_a[0], p_a[0], (w[0], w[1], w[2], w[3], w[4], w[5]), saturated, count,
               t_sample, t)  # fmt: skip


@kernel
def _good_sample(st):
    """Whether the health kernel found this tick's sample healthy and every channel trusted
    (``st.health`` 0, ``st.trusted`` all 1): one the start's tare may take."""
    ok = st.health == 0
    for j in range(6):
        ok &= st.trusted[j] != 0.0
    return ok


@entry
def arm_node_tick(st_a, con_a, vst_a, p_a, kin_a, q, x_pose, R_pose, x_meas, R_meas, v_w,
                  omega_w, nav_t, w, saturated, count, t_sample, t, veh_tick, start_due,
                  tare_due, ref, out, R_wr_out):  # fmt: skip
    """One arm tick of the runtime's arm node at t (s): what
    :func:`uvms.kernels.loop.controller_tick` does at an arm tick, on the node's records
    (ArmState st_a[0], ContactState con_a[0], VehicleState vst_a[0]).

    Inputs: q (n,) rad; x_pose (3,) m, R_pose (9,) row-major the vehicle's pose for the
    kinematics (the last finite one); x_meas (3,), R_meas (9,) the pose as measured, stamped
    nav_t (s), with its velocities v_w (3,) m/s and omega_w (3,) rad/s (w); w (6,) the
    sensor's sample (p) with its flags saturated (6,), counter count and time t_sample (s).
    In the order of ``controller_tick``:

    1. the task's and the force's reference at t into ``ref``, the kinematics at q and
       x_pose, R_pose;
    2. when ``start_due``, the controllers' start (:func:`~uvms.kernels.loop.start_controllers`):
       with ``tare_due`` only on a sample the health kernel finds good (the tare,
       :func:`uvms.kernels.tool.tare`), then the contact coordination's
       :func:`~uvms.kernels.contact_state.contact_start`;
    3. when ``veh_tick``, the vehicle controller's navigation verdict (``nav_check``,
       ``vehicle_step`` on vst_a[0], on the reference the vehicle takes: (4.48) from the
       contact while the coordination holds it): only its ``nav_invalid`` is used here (the
       vehicle node's own state is the one that commands);
    4. the contact coordination (:func:`~uvms.kernels.contact_state.coordinate`: the
       reference, the estimated normal, the approach; NO_CONTACT latched) while it is not in
       free motion, else the surface's normal for ``arm.frame = "surface"``;
    5. the sample's health (:func:`uvms.kernels.health.arm_health`: hold, escalation, trusted
       channels), the force axes held while the navigation is invalid;
    6. :func:`uvms.kernels.arm.arm_step_full` (frame gate, force limit, the law, the limits)
       on the reading less the tool's load and the tare.

    ``ref`` gets the reference the law used (the task's or the coordination's), ``out`` the
    :class:`ArmTickOutput`, ``R_wr_out`` (9,) the control frame. Returns whether the start
    (2) was taken this tick."""
    st, cs, vs, p, kin = st_a[0], con_a[0], vst_a[0], p_a[0], kin_a[0]
    reference_at(p_a, t, ref)
    kinematics_pose(kin_a, p_a, q, x_pose, R_pose)
    w_raw = (w[0], w[1], w[2], w[3], w[4], w[5])
    R_wp = mat9(kin.R_wp)
    judged = False
    started = False
    if start_due:
        ok = True
        if tare_due:  # the offset from a sample the health kernel trusts
            arm_health(st, p, w_raw, saturated, count, t_sample, t)
            judged = True
            ok = _good_sample(st)
            if ok:
                tare(st, p.tool, R_wp, w_raw)
        if ok:
            if p.arm.coordination == COORD_CONTACT:
                contact_start(cs, p, kin, force_w(kin, contact_wrench(st, p.tool, R_wp, w_raw)))
            started = True
    w_c = contact_wrench(st, p.tool, R_wp, w_raw)  # less the tool's load and the tare
    coord = p.arm.coordination == COORD_CONTACT and cs.state != FREE
    if veh_tick:  # the vehicle controller's verdict on the navigation
        nav_check(vs, p, nav_t, t)
        x_m, R_m = vec3(x_meas), mat9(R_meas)
        if coord:  # (4.48) from the measured contact
            x_v = contact_reference(vec3(cs.x_ref), vec3(kin.x_e_w), vec3(cs.est.n))
            vehicle_step(vs, p, kin, x_m, R_m, w_c, x_v, mat9(cs.R_ref))
        else:
            vehicle_step(vs, p, kin, x_m, R_m, w_c, vec3(ref[REF_X:]), mat9(ref[REF_R:]))
    ref_x, ref_xd = vec3(ref[REF_X:]), vec3(ref[REF_XD:])
    ref_R, ref_omega = mat9(ref[REF_R:]), vec3(ref[REF_OMEGA:])
    f_d, f_d_dot = ref[REF_F_D], ref[REF_F_D_DOT]
    normal, has_normal = (0.0, 0.0, 0.0), False
    if coord:  # the surface estimated, never read from p.surface
        ref_x, ref_xd, ref_R, ref_omega, f_d, f_d_dot, normal, app, app_v, lost = coordinate(
            cs, p, kin, force_w(kin, w_c)
        )
        has_normal = True
        st.approach = 1.0 if app else 0.0
        st.approach_v = app_v
        if lost:
            latch(st, _NO_CONTACT, cs.travel)
        _put_reference(ref, ref_x, ref_xd, ref_R, ref_omega, f_d, f_d_dot)
    elif p.arm.frame == FRAME_SURFACE:  # the normal at the rigid tool point
        d = p.d
        normal, has_normal = surface_normal(
            p.surface.kind, vec3(d.surface_point), vec3(d.surface_normal), d.surface_radius,
            vec3(d.surface_fallback), vec3(kin.x_e_w),
        )  # fmt: skip
    if not judged:
        arm_health(st, p, w_raw, saturated, count, t_sample, t)
    if vs.nav_invalid != 0.0:  # invalid navigation: the force axes hold
        st.hold = 1.0
    e_x_r, e_f_z, ori, dls, limited, cond, scale, R_wr = arm_step_full(
        st, p, kin, q, vec3(v_w), vec3(omega_w), w_c, ref_x, ref_xd, ref_R, ref_omega, f_d,
        f_d_dot, normal, has_normal,
    )  # fmt: skip
    _put_output(out, e_x_r, e_f_z, ori, dls, limited, cond, scale)
    for i in range(9):
        R_wr_out[i] = R_wr[i]
    return started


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
