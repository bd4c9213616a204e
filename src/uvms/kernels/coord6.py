"""Coordination in 6 DOF: the vehicle's reference from the tool task and q* (4.48)-(4.50) in
full pose, the vehicle's PID per axis with restoring feed-forward, the 4-joint arm's hybrid
position/force step, and the allocation of the vehicle's wrench to its thrusters.

How the DOF are shared (a 4-joint arm such as the Reach Alpha 5): the arm's joints E, D, C
place the tool tip (3 DOF) and B only rolls the tool about its own axis, so the arm cannot
point the tool. The task's orientation goes to the vehicle: its reference attitude is the one
that puts the tool at the task's rotation with the arm at q*, ``R_wv* = R_we^d R_ve*^T``
(4.49 in full), then levelled by default (roll and pitch 0, the heading kept): the tool's axis
then leans by the angle q* gives it in the vehicle's vertical plane. The arm's step solves
only the tip's 3 DOF; B is held.

Kernels:

- ``level_attitude(R_wv)``: the rotation with R_wv's heading (its front +y_v projected on
  the horizontal) and no roll or pitch (frames of :mod:`uvms.kernels.rov6`, z_w up).
- ``vehicle_reference6(x_e_d, R_we_d, R_ve_star, x_e_v_star, level)``: (x_v*, R_wv*) with
  ``x_v* = x_e^d - R_wv* x_e_v*`` (4.48) where x_e_v* is the tool tip in v at q*.
- ``vehicle_control6(st, g, veh, x_w, R_wv, x_d, R_d, tau_E, T)``: the wrench (6-tuple, v):
  the thesis's PID (6.6) on the position error in v and on the attitude error (the rotation
  vector of ``R_d R_wv^T`` written in v), plus g(R_wv) (the restoring forces cancelled) and
  minus the measured contact wrench tau_E (4.51) when ``g.contact_feedforward``.
- ``arm_step6(...)``: the tip's velocity from the hybrid law (5.6)/(6.1)/(6.11) in the
  control frame r, less the vehicle's own velocity at the tip, solved on the 3 x 3 block of
  the position Jacobian (E, D, C) by damped least squares, B held, within the rate and
  position limits.
- ``thrust_commands(thr, pinv, tau, f, u)``: the allocation (direction kept) and the
  normalised commands; returns the scale s (s < 1: saturated).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from uvms.kernels import records
from uvms.kernels.arm import hybrid_law, limit_rates
from uvms.kernels.jit import kernel
from uvms.kernels.linalg import add, cross, dls3, mm, mtv, mv, sub, tr
from uvms.kernels.pid import PidState, pid_step
from uvms.kernels.rotation import rotation_log
from uvms.kernels.rov6 import restoring
from uvms.kernels.thrusters import allocate, thrust_to_command

__all__ = [
    "VehicleState6",
    "init_vehicle_state6",
    "level_attitude",
    "vehicle_reference6",
    "vehicle_control6",
    "arm_step6",
    "thrust_commands",
]

_INF3 = (math.inf, math.inf, math.inf)


@dataclass(frozen=True)
class VehicleState6:
    """Declaration of the 6-DOF vehicle controller's state record: the PIDs (6.6) of the
    position (``pid_lin``) and of the attitude (``pid_ang``)."""

    pid_lin: PidState = field(default_factory=PidState)
    pid_ang: PidState = field(default_factory=PidState)


def init_vehicle_state6() -> np.record:
    """A reset 6-DOF vehicle controller state (both PIDs reset)."""
    return records.record(VehicleState6())


@kernel
def level_attitude(R_wv):
    """R_wv's heading without roll or pitch: ``y_v`` = the front projected on the horizontal,
    ``z_v = z_w``, ``x_v = y_v x z_v`` (9-tuple). A vertical front falls back to R_wv's x_v."""
    fx, fy = R_wv[1], R_wv[4]  # the front +y_v in w: column 1
    n = math.hypot(fx, fy)
    if n < 1e-9:  # front vertical: take the heading of x_v instead
        fx, fy = -R_wv[3], R_wv[0]
        n = math.hypot(fx, fy)
    fx, fy = fx / n, fy / n
    return (fy, fx, 0.0, -fx, fy, 0.0, 0.0, 0.0, 1.0)  # columns (x_v, y_v, z_v)


@kernel
def vehicle_reference6(x_e_d, R_we_d, R_ve_star, x_e_v_star, level):
    """(x_v*, R_wv*) of (4.48)-(4.50) in full pose (module docstring)."""
    R = mm(R_we_d, tr(R_ve_star))  # (4.49): the tool at R_we^d with the arm at q*
    if level:
        R = level_attitude(R)
    return sub(x_e_d, mv(R, x_e_v_star)), R  # (4.48)


@kernel
def vehicle_control6(st, g, veh, x_w, R_wv, x_d, R_d, tau_E, T):
    """The vehicle's wrench (6-tuple, N and N m, v); st.pid_lin, st.pid_ang updated.

    e_v = R_wv^T (x_d - x_w) (4.59); e_R = R_wv^T log(R_d R_wv^T) (rad, the rotation that
    brings R_wv to R_d, in v); PID (6.6) each; + g(R_wv) (3.6) cancels weight and buoyancy;
    - tau_E, the measured contact wrench in v, when g.contact_feedforward.
    """
    e_v = mtv(R_wv, sub(x_d, x_w))
    e_R = mtv(R_wv, rotation_log(mm(R_d, tr(R_wv))))
    lin = pid_step(st.pid_lin, g.lin.kp, g.lin.ki, g.lin.kd, _INF3, e_v, T)
    ang = pid_step(st.pid_ang, g.ang.kp, g.ang.ki, g.ang.kd, _INF3, e_R, T)
    r = restoring(veh, R_wv)
    c = 1.0 if g.contact_feedforward else 0.0
    return (
        lin[0] + r[0] - c * tau_E[0], lin[1] + r[1] - c * tau_E[1], lin[2] + r[2] - c * tau_E[2],
        ang[0] + r[3] - c * tau_E[3], ang[1] + r[4] - c * tau_E[4], ang[2] + r[5] - c * tau_E[5],
    )  # fmt: skip


@kernel
def arm_step6(st, arm, R_wr, R_wp, x_e_w, ref_x, ref_xd, w_p, f_d, f_d_dot, K, T, J_e, R_wb,
              v_veh_e_w, q, qd_max, q_min, q_max, u_out):  # fmt: skip
    """Joint rates u_out (4,) rad/s for one arm period T (s); returns (e_x_r, e_f_r, limited).

    v_r from :func:`uvms.kernels.arm.hybrid_law` (control frame r, R_wr), in w ``R_wr v_r``;
    less ``v_veh_e_w``, the velocity the vehicle alone gives the tip (w), on the position-
    controlled axes of r (4.31); in b that is solved on J_e's rows 0..2, columns 0..2
    (J_e: (6, 4) tool Jacobian in b) by :func:`uvms.kernels.linalg.dls3`; joint 3 (B) held.
    """
    v_r, e_x_r, e_f_r = hybrid_law(
        st, arm, R_wr, R_wp, x_e_w, ref_x, ref_xd, (w_p[0], w_p[1], w_p[2]), f_d, f_d_dot, K, T
    )
    # the vehicle's own velocity at the tip is cancelled on the position-controlled axes of r
    # only: on a force-controlled axis the force loop takes it (as a force error), so that in
    # free motion the vehicle carries the tip towards the surface at the arm's posture
    c = mtv(R_wr, v_veh_e_w)
    sg = arm.selection
    c_r = ((1.0 - sg[0]) * c[0], (1.0 - sg[1]) * c[1], (1.0 - sg[2]) * c[2])
    v_b = mtv(R_wb, mv(R_wr, sub(v_r, c_r)))
    A = (J_e[0, 0], J_e[0, 1], J_e[0, 2], J_e[1, 0], J_e[1, 1], J_e[1, 2],
         J_e[2, 0], J_e[2, 1], J_e[2, 2])  # fmt: skip
    x, _ = dls3(A, v_b, arm.dls_sigma_min, arm.dls_lambda_max)
    for j in range(3):
        st.u[j] = x[j]
    st.u[3] = 0.0
    limited = limit_rates(u_out, q, st.u, 1.0, qd_max, q_min, q_max, T)
    return e_x_r, e_f_r, limited


@kernel
def vehicle_velocity_at(R_wv, nu, x_v):
    """Velocity in w (3-tuple) of the point x_v (v, m) fixed to the vehicle: R_wv (v + w x r)."""
    return mv(R_wv, add((nu[0], nu[1], nu[2]), cross((nu[3], nu[4], nu[5]), x_v)))


@kernel
def thrust_commands(thr, pinv, tau, f, u):
    """Thrusts f (n,) N by :func:`uvms.kernels.thrusters.allocate` and their normalised
    commands u (n,) in [-1, 1]; returns the allocation's scale s (s < 1: saturated)."""
    s = allocate(thr, pinv, tau, f)
    for i in range(f.shape[0]):
        u[i] = thrust_to_command(thr, f[i])
    return s
