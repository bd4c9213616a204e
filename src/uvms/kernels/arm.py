"""The arm controller (6.4.2, 6.4.4) as small kernels: the hybrid law, the decoupled solve,
the open-loop wrist, the protections and the joint-rate limits, and ``arm_step`` that chains
them for one arm tick.

Indices of the ArmSpec choices: ``law`` 0 decoupled, 1 coupled; ``frame`` 0 wrist, 1 world,
2 surface; ``orientation`` 0 open_loop, 1 rpy, 2 quaternion; ``joint_model`` 0 ideal,
1 first_order. Every combination runs here: the control frame by
:func:`uvms.kernels.frames.control_frame` (wrist, world, or fixed to the surface, keeping the
last surface frame in the state); law 0 with orientation 0 is the open-loop wrist (6.4.1)
solved by :func:`decoupled_solve`; any other (the closed-loop orientation (4.43) with the RPY
or the quaternion error, :mod:`uvms.kernels.orientation`; the coupled law (4.23) or the
decoupled law (4.32) of :mod:`uvms.kernels.coupled`) by :func:`closed_loop_solve`. The arm
is the Zebra-Zero in closed form or a 6-joint serial chain (``p.d.arm_kind``, see
:mod:`uvms.kernels.kinematics`): the tick's kinematics record holds either's Jacobian blocks,
the open-loop wrist solves the chain's IK numerically, the coupled law takes the chain's full
tool Jacobian ``kin.J_e`` (no spherical wrist needed), and the tool frame e may be rotated
against the wrist frame p (``kin.R_be``, ``kin.R_we``).

State: :class:`ArmState` (record via :func:`init_arm_state`): ``u`` (n,) the held joint-rate
command (rad/s); ``pid_x``, ``pid_f``, ``pid_o`` the position, force and orientation PIDs
(:class:`PidState`); ``R_wr_last``, ``has_last`` the last surface control frame;
``w_good`` (6,) the last finite sensor frame; ``n_bad`` non-finite frames in a row; ``held``
1 when this tick used the held frame; ``fault`` (an :class:`uvms.faults.Fault` value) and
``fault_value`` (the number its message quotes), latched: the first fault is kept. The
measurements' health (:mod:`uvms.kernels.health`, docs/safety.md): ``hold`` 1 while the
force axes hold (an untrusted force sample, or invalid navigation), ``health`` the Fault
code of the hold's reason (0: none), ``trusted`` (6,) 1 per sensor channel the force limit
may use, ``sh`` (:class:`uvms.kernels.health.HealthState`); ``qdd_limited`` 1 when
``arm.qdd_max_deg_s2`` cut this tick's command; ``tare`` (6,) the sensor's offset
(:func:`uvms.kernels.tool.tare`).
``approach`` 1 while the contact coordination approaches (docs/contact.md): z_r then moves
at ``approach_v`` (m/s, into the surface) instead of the force PID, which is held reset.

Kernels (p: the run's parameter record, see :func:`uvms.sim.params.build_params`; kin: the
tick's :class:`uvms.kernels.kinematics.Kinematics`):

- ``frame_gate(st, w, max_bad)``: keep the last finite sensor frame; a fault after more than
  max_bad non-finite frames in a row. Returns held (bool).
- ``hybrid_law(st, arm, R_wr, R_wp, x_e_w, ref_x, ref_xd, f_p, f_d, f_d_dot, K, T)``: (6.11)
  with the selection (5.6) and the feed-forward of (6.1): (v_r, e_x_r, e_f_r), the task
  velocity and both errors in the control frame r (R_wr its rotation into w).
- ``open_loop_wrist(R_bp_d, qp0, qp1, qp2, q, Jw_b, R_bp, q_min, q_max, T, sigma_min,
  lambda_max, arm_kind, chain)``: (6.4.1) wrist rates to the IK of R_bp^d at the arm joints
  qp (closed form, or the chain record's numeric IK); (u_o, reachable).
- ``decoupled_solve(kin, v_e_b, R_bp_d, q, p)``: (4.32) u_p = Je_b^+ (v_e_b + S(r) Jw_b u_o)
  (DLS below dls_sigma_min), iterated twice with the open-loop wrist; (u_p, u_o, dls,
  wrist_limited).
- ``condition_scale(cond, cond_slow, cond_stop, min_scale)``: the speed factor near a
  singularity (1, linear down to min_scale, 0 at cond_stop).
- ``limit_rates(u_out, q, u, scale, qd_max, q_min, q_max, T)``: speed limits scaled alike
  (direction kept), then the position limits over one period; writes u_out, returns limited.
- ``orientation_command(st, arm, R_we, ref_R, ref_omega, T)``: (4.43), (6.10) the tool's
  angular velocity wanted (w) and whether the RPY map was singular.
- ``closed_loop_solve(st, p, kin, v_e_b, R_wb, R_we, ref_R, ref_omega, omega_v)``: (4.23) or
  (4.32)+(4.43) with the closed-loop orientation: (u, dls, cond).
- ``position_solve(kin, v_e_b, n, s_min, l_max)``: an arm of n < 6 joints (the Reach
  Alpha 5) solves the tool point only, on its first three joints (the others held).
- ``arm_step_full(st, p, kin, q, v_w, omega_w, w, ref_x, ref_xd, ref_R, ref_omega, f_d,
  f_d_dot, normal_w, has_normal)``: one tick; writes st.u and the fault; returns (e_x_r,
  e_f_z, ori_err, dls, limited, cond, scale, R_wr).
- ``arm_step(st, p, kin, q, v_w, omega_w, w, ref_x, ref_xd, ref_R, f_d, f_d_dot)``: the same with
  ref_omega = 0 and no surface normal (the first seven outputs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from uvms.faults import Fault
from uvms.kernels import records
from uvms.kernels.chain import chain_wrist_ik
from uvms.kernels.coupled import (
    coupled_law,
    decoupled_law,
    spherical_tool_jacobian,
    wrist_angular_velocity,
)
from uvms.kernels.frames import FRAME_SURFACE, control_frame
from uvms.kernels.health import HealthState
from uvms.kernels.jit import kernel
from uvms.kernels.kinematics import ARM_CHAIN, mat9, put9, vec3
from uvms.kernels.linalg import add, cross, dls3, dls3_s, mm, mtm, mtv, mv, sub
from uvms.kernels.orientation import (
    ORIENTATION_OPEN_LOOP,
    omega_command,
    orientation_error,
)
from uvms.kernels.pid import PidState, pid_step
from uvms.kernels.records import codes
from uvms.kernels.rotation import quaternion_error, rotation_angle
from uvms.kernels.zebra import wrist_ik
from uvms.scenarios.schema import ArmSpec

__all__ = [
    "ArmState",
    "init_arm_state",
    "frame_gate",
    "hybrid_law",
    "open_loop_wrist",
    "decoupled_solve",
    "condition_scale",
    "limit_rates",
    "limit_accel",
    "orientation_command",
    "closed_loop_solve",
    "arm_step_full",
    "arm_step",
    "MIN_SCALE",
    "COORD_THESIS",
    "COORD_CONTACT",
    "coordination_frame",
    "approach_velocity",
    "position_solve",
]

MIN_SCALE = 0.1  # the speed factor at cond_stop

LAW_DECOUPLED, LAW_COUPLED = codes(ArmSpec, "law", "decoupled", "coupled")
COORD_THESIS, COORD_CONTACT = codes(ArmSpec, "coordination", "thesis", "contact")
_SENSOR = int(Fault.SENSOR)
_FORCE = int(Fault.FORCE_LIMIT)
_COND = int(Fault.COND_STOP)
_TASK_VEL = int(Fault.TASK_VELOCITY)
_COMMAND = int(Fault.COMMAND)
_SINGULAR = int(Fault.SINGULAR)
_JOINT = int(Fault.JOINT_READ)
_INF3 = (math.inf, math.inf, math.inf)
_NAN3 = (math.nan, math.nan, math.nan)
_I9 = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
_Z3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class ArmState:
    """Declaration of the arm controller's state record (fields in the module docstring)."""

    u: tuple[float, ...] = (0.0,) * 6
    pid_x: PidState = field(default_factory=PidState)
    pid_f: PidState = field(default_factory=PidState)
    pid_o: PidState = field(default_factory=PidState)
    R_wr_last: tuple[float, ...] = (0.0,) * 9
    has_last: float = 0.0
    w_good: tuple[float, ...] = (0.0,) * 6
    n_bad: float = 0.0
    held: float = 0.0
    fault: int = 0
    fault_value: float = 0.0
    approach: float = 0.0
    approach_v: float = 0.0
    hold: float = 0.0
    health: int = 0
    trusted: tuple[float, ...] = (1.0,) * 6
    sh: HealthState = field(default_factory=HealthState)
    qdd_limited: float = 0.0
    tare: tuple[float, ...] = (0.0,) * 6


def init_arm_state(n: int = 6) -> np.record:
    """A reset arm controller state for n joints: zero command, PIDs reset, no fault."""
    return records.record(ArmState(u=(0.0,) * n))


@kernel
def latch(st, code, value):
    """Latch an arm fault (the first one is kept) and command zero rates."""
    if st.fault == 0:
        st.fault = code
        st.fault_value = value
    for j in range(st.u.shape[0]):
        st.u[j] = 0.0


@kernel
def frame_gate(st, w, max_bad):
    """Keep the last finite sensor frame (6-tuple w); fault after max_bad bad ones."""
    finite = True
    for j in range(6):
        finite &= math.isfinite(w[j])
    if finite:
        st.n_bad = 0.0
        for j in range(6):
            st.w_good[j] = w[j]
    else:
        st.n_bad += 1.0
        if st.n_bad > max_bad and st.fault == 0:
            st.fault = _SENSOR
            st.fault_value = st.n_bad
    st.held = 0.0 if finite else 1.0
    return not finite


@kernel
def hybrid_law(st, arm, R_wr, R_wp, x_e_w, ref_x, ref_xd, f_p, f_d, f_d_dot, K, T):
    """(v_r, e_x_r, e_f_r) of (6.11), (5.6), (6.1) in the control frame r.

    The force feed-forward is the velocity that changes the force at the reference's rate,
    ``-f_dot^d / K`` with ``f^d = (0, 0, -f_d)`` in r, i.e. ``+f_d_dot / K`` on r_z; the printed
    (5.6) adds the force rate itself (docs/errata.md item 5). With ``velocity_feedforward``
    off this is (6.11) as printed, which drops the feed-forwards of (6.1) (item 7).
    """
    e_x_r = mtv(R_wr, sub(ref_x, x_e_w))
    f_r = mtv(R_wr, mv(R_wp, f_p))
    e_f_r = (0.0 - f_r[0], 0.0 - f_r[1], -f_d - f_r[2])  # f^d = (0, 0, -f_d) in r
    g = arm.position
    v_x = pid_step(st.pid_x, g.kp, g.ki, g.kd, _INF3, e_x_r, T)  # (6.9)
    g = arm.force
    hold = st.hold != 0.0  # an untrusted measurement: the force axes stand still
    v_f = (0.0, 0.0, 0.0)
    if not hold:  # in hold the force integrator is frozen (docs/safety.md)
        v_f = pid_step(st.pid_f, g.kp, g.ki, g.kd, _INF3, e_f_r, T)  # (6.8)
    if arm.velocity_feedforward:  # (6.1)
        v_x = add(v_x, mtv(R_wr, ref_xd))
        if not hold:
            v_f = (v_f[0] + 0.0, v_f[1] + 0.0, v_f[2] + f_d_dot / K)
    sg = arm.selection
    v_r = (  # (5.6): Sigma selects force control per axis
        sg[0] * v_f[0] + (1.0 - sg[0]) * v_x[0],
        sg[1] * v_f[1] + (1.0 - sg[1]) * v_x[1],
        sg[2] * v_f[2] + (1.0 - sg[2]) * v_x[2],
    )
    return v_r, e_x_r, e_f_r


@kernel
def open_loop_wrist(
    R_bp_d, qp0, qp1, qp2, q, Jw_b, R_bp, q_min, q_max, T, s_min, l_max, arm_kind, chain
):  # fmt: skip
    """(6.4.1): (u_o, reachable), the wrist rates to the IK of R_bp^d at arm joints qp.

    The IK is the Zebra-Zero's closed form (:func:`uvms.kernels.zebra.wrist_ik`) when
    arm_kind is :data:`~uvms.kernels.kinematics.ARM_CLOSED_FORM`, else the chain record
    ``chain``'s numeric one (:func:`uvms.kernels.chain.chain_wrist_ik`). q_min, q_max (n,)
    rad; T the arm period (s); s_min, l_max the wrist's damping when R_bp^d is unreachable.
    """
    if arm_kind == ARM_CHAIN:
        ok, a, b, c = chain_wrist_ik(
            R_bp_d, (qp0, qp1, qp2), (q[3], q[4], q[5]), q_min, q_max, chain.links,
            chain.offsets, chain.ends, chain.kinds, chain.wrist_joint,
        )  # fmt: skip
    else:
        ok, a, b, c = wrist_ik(
            R_bp_d, qp0, qp1, qp2, q[3], q[4], q[5],
            q_min[3], q_min[4], q_min[5], q_max[3], q_max[4], q_max[5],
        )  # fmt: skip
    if ok:
        return ((a - q[3]) / T, (b - q[4]) / T, (c - q[5]) / T), True
    e = quaternion_error(R_bp, R_bp_d)  # unreachable: the closest rotation by DLS
    u_o, _ = dls3(Jw_b, (e[0] / T, e[1] / T, e[2] / T), s_min, l_max)
    return u_o, False


@kernel
def decoupled_solve(kin, v_e_b, R_bp_d, q, p):
    """(4.32) with the open-loop wrist: (u_p, u_o, dls, wrist_limited).

    The wrist rates u_o are known first (6.4.1), so (4.32) is solved for u_p with the tool's
    block ``J11 - S(b_r) J21`` (docs/errata.md item 9).
    """
    arm = p.arm
    T = arm.period_s
    A = mat9(kin.Je_b)
    SJ22 = mat9(kin.SJw_b)
    J22 = mat9(kin.Jw_b)
    R_bp = mat9(kin.R_bp)
    s_lo = kin.sigma_min
    q_min, q_max = p.geom.q_min, p.geom.q_max
    qp0, qp1, qp2 = q[0], q[1], q[2]
    wrist_limited = False
    d = False
    u_p = (0.0, 0.0, 0.0)
    u_o = (0.0, 0.0, 0.0)
    for _ in range(2):  # the wrist IK at the arm joints of the next tick
        u_o, reachable = open_loop_wrist(
            R_bp_d, qp0, qp1, qp2, q, J22, R_bp, q_min, q_max, T,
            arm.dls_wrist_sigma_min, arm.dls_wrist_lambda_max, p.d.arm_kind, p.chain,
        )  # fmt: skip
        wrist_limited |= not reachable
        u_p, d = dls3_s(A, add(v_e_b, mv(SJ22, u_o)), s_lo, arm.dls_sigma_min, arm.dls_lambda_max)
        qp0, qp1, qp2 = q[0] + u_p[0] * T, q[1] + u_p[1] * T, q[2] + u_p[2] * T
    return u_p, u_o, d, wrist_limited


@kernel
def condition_scale(cond, cond_slow, cond_stop, min_scale):
    """1 up to cond_slow, linear down to min_scale at cond_stop, 0 at or above (and NaN)."""
    if cond <= cond_slow:
        return 1.0
    if not cond < cond_stop:
        return 0.0
    return 1.0 - (1.0 - min_scale) * (cond - cond_slow) / (cond_stop - cond_slow)


@kernel
def limit_rates(u_out, q, u, scale, qd_max, q_min, q_max, T):
    """u * scale within the speed limits qd_max * scale (direction kept), then within the
    position limits after one period T; written to u_out. Returns whether any limit cut.
    A period T that is not > 0 (or not finite) is refused: u_out is zero and it returns True
    (no step of that length can be checked against the position limits)."""
    n = u_out.shape[0]
    if not (T > 0.0 and T < math.inf):
        for j in range(n):
            u_out[j] = 0.0
        return True
    sp = math.inf
    for j in range(n):
        a = abs(u[j] * scale)
        if a > 0:
            sp = min(sp, qd_max[j] * scale / max(a, 1e-300))
    limited = sp < 1.0
    for j in range(n):
        uj = u[j] * scale
        if limited:
            uj = uj * sp
        lim = qd_max[j] * scale
        uj = min(max(uj, -lim), lim)
        qn = q[j] + uj * T
        if qn > q_max[j]:
            limited = True
            uj = max(0.0, (q_max[j] - q[j]) / T)
        elif qn < q_min[j]:
            limited = True
            uj = min(0.0, (q_min[j] - q[j]) / T)
        u_out[j] = uj
    return limited


@kernel
def limit_accel(u_out, u_prev, q, qdd_max, q_min, q_max, T):
    """Each u_out[j] within u_prev[j] +- qdd_max[j] T (rad/s; qdd_max (n,) rad/s^2, 0: no
    limit), in place: the command changes by at most qdd_max T per tick. The position limits
    over one period T still win (as in :func:`limit_rates`). Returns whether any joint was
    cut by the acceleration bound."""
    cut = False
    for j in range(u_out.shape[0]):
        a = qdd_max[j]
        if a > 0.0:
            lo, hi = u_prev[j] - a * T, u_prev[j] + a * T
            v = u_out[j]
            if v > hi or v < lo:
                v = min(max(v, lo), hi)
                cut = True
                qn = q[j] + v * T
                if qn > q_max[j]:
                    v = max(0.0, (q_max[j] - q[j]) / T)
                elif qn < q_min[j]:
                    v = min(0.0, (q_min[j] - q[j]) / T)
                u_out[j] = v
    return cut


@kernel
def orientation_command(st, arm, R_we, ref_R, ref_omega, T):
    """(4.43), (6.10): the tool's world angular velocity wanted (rad/s) and whether the RPY
    map was singular there (then omega_d is fed forward as it is)."""
    e, phi, phi_d = orientation_error(arm.orientation, R_we, ref_R)
    g = arm.orientation_gains
    u_phi = pid_step(st.pid_o, g.kp, g.ki, g.kd, _INF3, e, T)  # (6.10)
    return omega_command(arm.orientation, ref_omega, u_phi, phi, phi_d)


@kernel
def closed_loop_solve(st, p, kin, v_e_b, R_wb, R_we, ref_R, ref_omega, omega_v):
    """(4.43) then (4.23) or (4.32): (u (6-tuple), dls, cond) with the closed-loop
    orientation, for ``arm.law`` coupled or ``arm.orientation`` rpy / quaternion."""
    arm = p.arm
    omega_cmd, dls_o = orientation_command(st, arm, R_we, ref_R, ref_omega, arm.period_s)
    omega_p_b = wrist_angular_velocity(R_wb, omega_cmd, omega_v)  # (4.16)
    J11, J21, J22 = mat9(kin.Jp_b), mat9(kin.Jo_b), mat9(kin.Jw_b)
    r_b = sub(vec3(kin.x_be), vec3(kin.x_bp))
    if arm.law == LAW_COUPLED and p.d.arm_kind == ARM_CHAIN:  # (4.23), the chain's J_e
        u_a, d, cond = coupled_law(
            kin.J_e, v_e_b, omega_p_b, arm.dls_sigma_min, arm.dls_lambda_max
        )
        u = (u_a[0], u_a[1], u_a[2], u_a[3], u_a[4], u_a[5])
        return u, d or dls_o, cond
    if arm.law == LAW_COUPLED:  # (4.23): the tool Jacobian, all joints at once
        J = spherical_tool_jacobian(np.empty((6, 6)), J11, J21, J22, r_b)
        u_a, d, cond = coupled_law(J, v_e_b, omega_p_b, arm.dls_sigma_min, arm.dls_lambda_max)
        u = (u_a[0], u_a[1], u_a[2], u_a[3], u_a[4], u_a[5])
        return u, d or dls_o, cond
    u_p, u_o, d, cond = decoupled_law(
        J11, J21, J22, v_e_b, omega_p_b, r_b, arm.dls_sigma_min, arm.dls_lambda_max,
        arm.dls_wrist_sigma_min, arm.dls_wrist_lambda_max,
    )  # fmt: skip  # (4.32) with x_dot_ffe, then (4.43)
    return (u_p[0], u_p[1], u_p[2], u_o[0], u_o[1], u_o[2]), d or dls_o, cond


@kernel
def _finite3(a):
    return math.isfinite(a[0]) and math.isfinite(a[1]) and math.isfinite(a[2])


@kernel
def _pad6(a):
    """The first six entries of the array a as a 6-tuple, 0 past its end."""
    n = a.shape[0]
    return (a[0] if n > 0 else 0.0, a[1] if n > 1 else 0.0, a[2] if n > 2 else 0.0,
            a[3] if n > 3 else 0.0, a[4] if n > 4 else 0.0, a[5] if n > 5 else 0.0)  # fmt: skip


@kernel
def position_solve(kin, v_e_b, n, s_min, l_max):
    """The tool point's velocity v_e_b (b, m/s) by the first three joints of an arm of n < 6
    joints, the others held: ``u = Je_b^+ v_e_b`` (Je_b = J11 - S(r) J21, 2.18), damped least
    squares below s_min (:func:`uvms.kernels.linalg.dls3_s`). (u 6-tuple, dls, cond of Je_b)."""
    u3, d = dls3_s(mat9(kin.Je_b), v_e_b, kin.sigma_min, s_min, l_max)
    return (u3[0], u3[1], u3[2], 0.0, 0.0, 0.0), d, kin.cond


@kernel
def coordination_frame(arm, has_normal):
    """The control frame's code: the surface frame on the estimated normal under the contact
    coordination (docs/contact.md) when one is given, else ``arm.frame``."""
    if arm.coordination == COORD_CONTACT and has_normal:
        return FRAME_SURFACE
    return arm.frame


@kernel
def approach_velocity(st, v_r):
    """v_r (control frame r) with z_r at the approach speed ``st.approach_v`` (m/s) instead
    of the force PID's output; the force PID is held reset (a bumpless touch-down)."""
    for j in range(3):
        st.pid_f.integral[j] = 0.0
        st.pid_f.e_prev[j] = 0.0
    st.pid_f.started = 0.0
    return (v_r[0], v_r[1], st.approach_v)


@kernel
def arm_step_full(
    st, p, kin, q, v_w, omega_w, w, ref_x, ref_xd, ref_R, ref_omega, f_d, f_d_dot, normal_w,
    has_normal,
):  # fmt: skip
    """One arm tick: (e_x_r, e_f_z, ori_err, dls, limited, cond, speed_scale, R_wr).

    q (n,) rad, v_w, omega_w (3,) the vehicle's measured velocity in w (of its origin, m/s;
    angular, rad/s), w the sensor reading (6-tuple, frame p), the task reference (ref_x w m, ref_xd
    w m/s, ref_R 9-tuple R_we^d, ref_omega w rad/s) and the force reference (f_d N, f_d_dot N/s);
    normal_w the surface's outward normal near the tool (w) when has_normal (for ``arm.frame =
    "surface"``). R_wr: the control frame used (9-tuple). Faults (latched, u = 0): the sensor gate,
    a force above force_limit_n, a non-finite task velocity or command, an exactly singular
    Jacobian, cond >= cond_stop.
    """
    arm = p.arm
    for j in range(q.shape[0]):  # a joint reading that is not finite: stop, do not solve
        if not math.isfinite(q[j]):
            latch(st, _JOINT, j + 1.0)
            return _NAN3, math.nan, math.nan, False, False, math.nan, 0.0, _I9
    frame_gate(st, w, arm.sensor_max_bad_frames)
    o = st.w_good
    f_norm = 0.0  # every finite channel of this frame that can be trusted (health.arm_health
    for j in range(3):  # marks the saturated ones), even when another channel is bad
        v = w[j] if math.isfinite(w[j]) else o[j]
        if st.trusted[j] != 0.0:
            f_norm += v * v
    f_norm = math.sqrt(f_norm)
    if f_norm > arm.force_limit_n and st.fault == 0:  # protective stop
        st.fault = _FORCE
        st.fault_value = f_norm
    R_wb = mat9(kin.R_wb)
    R_wp = mat9(kin.R_wp)
    R_we = mat9(kin.R_we)  # the Zebra-Zero's tool axes are the wrist's; a chain's need not be
    x_e_w = vec3(kin.x_e_w)
    x_v_w = vec3(kin.x_v_w)
    v_v = (v_w[0], v_w[1], v_w[2])
    omega_v = (omega_w[0], omega_w[1], omega_w[2])
    if not (_finite3(v_v) and _finite3(omega_v)):
        v_v, omega_v = _Z3, _Z3  # invalid navigation: no feed-forward, the force axes
        st.hold = 1.0  # hold (docs/safety.md)
    x_dot_ffv = add(v_v, cross(omega_v, sub(x_e_w, x_v_w)))  # (4.31)
    R_wr, R_last, has_last = control_frame(
        coordination_frame(arm, has_normal), R_wp, normal_w, has_normal, mat9(st.R_wr_last),
        st.has_last != 0.0,
    )  # (5.2)-(5.5), (6.1)
    put9(st.R_wr_last, R_last)
    st.has_last = 1.0 if has_last else 0.0
    T = arm.period_s
    v_r, e_x_r, e_f_r = hybrid_law(
        st, arm, R_wr, R_wp, x_e_w, ref_x, ref_xd, (o[0], o[1], o[2]), f_d, f_d_dot,
        p.d.tip_stiffness, T,
    )  # fmt: skip
    if st.approach != 0.0:
        v_r = approach_velocity(st, v_r)
    v_e_b = mtv(R_wb, sub(mv(R_wr, v_r), x_dot_ffv))  # the tool velocity relative to b, in b
    if not (math.isfinite(v_e_b[0]) and math.isfinite(v_e_b[1]) and math.isfinite(v_e_b[2])):
        latch(st, _TASK_VEL, 0.0)  # a diverging loop (or state)
        return e_x_r, e_f_r[2], math.nan, False, False, math.nan, 0.0, R_wr
    wrist_limited = False
    n = q.shape[0]
    if n < 6:  # the tool point only: the vehicle's attitude points the tool
        u, dls, cond = position_solve(kin, v_e_b, n, arm.dls_sigma_min, arm.dls_lambda_max)
    elif arm.law == LAW_DECOUPLED and arm.orientation == ORIENTATION_OPEN_LOOP:
        R_bp = mat9(kin.R_bp)
        R_be = mat9(kin.R_be)
        R_bp_d = mm(mtm(R_wb, ref_R), mtm(R_be, R_bp))  # R_bp^d = R_wb^T R_we^d R_be^T R_bp
        u_p, u_o, dls, wrist_limited = decoupled_solve(kin, v_e_b, R_bp_d, q, p)
        u = (u_p[0], u_p[1], u_p[2], u_o[0], u_o[1], u_o[2])
        cond = kin.cond
    else:
        u, dls, cond = closed_loop_solve(st, p, kin, v_e_b, R_wb, R_we, ref_R, ref_omega, omega_v)
    ori = rotation_angle(R_we, ref_R)
    finite = True
    for j in range(6):
        finite &= math.isfinite(u[j])
    if not finite and cond == math.inf:  # an exactly singular Jacobian, no damping
        latch(st, _SINGULAR, 0.0)
        return e_x_r, e_f_r[2], ori, dls, True, math.inf, 0.0, R_wr
    if not finite:
        latch(st, _COMMAND, 0.0)
        return e_x_r, e_f_r[2], ori, dls, False, cond, 0.0, R_wr
    scale = condition_scale(cond, arm.cond_slow, arm.cond_stop, MIN_SCALE)
    if scale == 0.0:
        latch(st, _COND, cond)
    if st.fault != 0:
        for j in range(n):
            st.u[j] = 0.0
        return e_x_r, e_f_r[2], ori, dls, True, cond, scale, R_wr
    u_prev = _pad6(st.u)
    limited = limit_rates(st.u, q, u, scale, p.d.qd_max, p.geom.q_min, p.geom.q_max, T)
    st.qdd_limited = 1.0 if limit_accel(
        st.u, u_prev, q, p.d.qdd_max, p.geom.q_min, p.geom.q_max, T
    ) else 0.0
    limited |= wrist_limited
    return e_x_r, e_f_r[2], ori, dls, limited, cond, scale, R_wr


@kernel
def arm_step(st, p, kin, q, v_w, omega_w, w, ref_x, ref_xd, ref_R, f_d, f_d_dot):
    """:func:`arm_step_full` without the reference's angular velocity (zero) and without a
    surface normal: (e_x_r, e_f_z, ori_err, dls, limited, cond, speed_scale)."""
    z = (0.0, 0.0, 0.0)
    e_x_r, e_f_z, ori, dls, lim, cond, scale, _ = arm_step_full(
        st, p, kin, q, v_w, omega_w, w, ref_x, ref_xd, ref_R, z, f_d, f_d_dot, z, False
    )
    return e_x_r, e_f_z, ori, dls, lim, cond, scale
