"""The arm controller of the upper computer: kinematic laws of chapters 4-6, every 7 ms.

The joints have a fast inner velocity loop, so the command u is taken as q_dot (4.22). One
step, for the decoupled law of a spherical-wrist arm (the Zebra-Zero):

1. orientation: closed loop (4.43), ``omega_cmd = omega_d + u_phi`` (world), with the RPY error
   (4.44) through ``J_R^-1`` or the quaternion error; the wrist angular velocity relative to
   the base is ``b_omega_p = R_bw (omega_cmd - w_omega_v)`` (4.16). Or open loop (6.4.1): the
   wrist joints are sent to the spherical-wrist inverse kinematics of ``R_bp^d``.
2. position and force, hybrid in a constraint frame r (5.6), (6.1), (6.11):
   ``v_r = Sigma (u_f + f_dot_ff) + (I - Sigma)(u_x + x_dot_d)`` with the PIDs (6.8), (6.9);
   the tool velocity wanted in w is ``R_wr v_r - x_dot_ffv`` (4.31).
3. joints: ``u_p`` from the wrist position Jacobian J11 with the wrist-rotation feed-forward
   ``x_dot_ffe = (R_wb b_omega_p) x (R_wp p_x_e)`` (4.32); ``u_o = J22^-1 (b_omega_p - J21 u_p)``
   (4.43, 4.37). Damped least squares near singular J11 or J22.

The coupled law (4.23) solves all six joints with the tool Jacobian, for any arm. Sign of the
force: the sensor's force on the tool is negative in compression; the force axis of r points
into the surface, so pressing f means ``f^d = (0, 0, -f)`` and, with the tip's stiffness K,
the force feed-forward velocity is ``-f_dot^d / K`` (the printed (5.6) adds f_dot^d itself, see
docs/errata.md).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from uvms.arms.base import Arm
from uvms.control.kinematic import (
    dls_solve,
    quaternion_error,
    rotation_angle,
    rpy_error,
    rpy_to_omega,
    tangent_frame,
)
from uvms.control.pid import Pid, PidGains
from uvms.frames import Mounting, R_wv
from uvms.scenarios.schema import ArmSpec
from uvms.spatial import rpy_rate_jacobian, skew
from uvms.tasks import Reference

__all__ = ["ArmInputs", "ArmOutput", "ArmController"]


class ArmInputs(NamedTuple):
    """What the arm controller reads at a tick.

    q: (n,) joints (rad). eta: (3,) vehicle pose (x, y, phi) of D.1 (m, m, rad).
    eta_dot: (3,) its world velocity (m/s, m/s, rad/s). wrench_p: (6,) measured [f; m] on
    the tool, wrist frame p (N, N m). ref: the tool reference. f_d: desired pressing force
    (N, >= 0) and f_d_dot its rate (N/s). surface_normal_w: (3,) outward unit normal of the
    surface near the tool (for frame = "surface"), or None.
    """

    q: np.ndarray
    eta: np.ndarray
    eta_dot: np.ndarray
    wrench_p: np.ndarray
    ref: Reference
    f_d: float = 0.0
    f_d_dot: float = 0.0
    surface_normal_w: np.ndarray | None = None


class ArmOutput(NamedTuple):
    """u: (n,) joint velocity command (rad/s), limits applied. e_x_r: (3,) position error in
    the control frame (m). e_f_r: (3,) force error in r (N). R_wr: (3, 3) control frame.
    x_e_w, R_we: rigid tool pose used (m). ori_err: angle to R_we^d (rad). dls: damped least
    squares was used. limited: a joint command was cut by a limit."""

    u: np.ndarray
    e_x_r: np.ndarray
    e_f_r: np.ndarray
    R_wr: np.ndarray
    x_e_w: np.ndarray
    R_we: np.ndarray
    ori_err: float
    dls: bool
    limited: bool


class ArmController:
    """Decoupled (4.32)+(4.43) or coupled (4.23) kinematic control with hybrid force (6.11).

    arm: the arm (for ``law = "decoupled"`` with ``orientation = "open_loop"`` it needs a
    ``wrist_ik`` method, as the Zebra-Zero has). mounting: T_vb (D.2). spec: the gains and
    options (:class:`uvms.scenarios.ArmSpec`). tip_stiffness: K of the compliant tip (N/m),
    for the force feed-forward. Call :meth:`reset` before a run, :meth:`step` every period.
    """

    def __init__(self, arm: Arm, mounting: Mounting, spec: ArmSpec, tip_stiffness: float) -> None:
        if spec.law == "decoupled" and arm.n != 6:
            raise ValueError(f"arm.law: the decoupled law needs a 6-joint arm, got {arm.n}")
        if spec.orientation == "open_loop" and not hasattr(arm, "wrist_ik"):
            raise ValueError('arm.orientation: "open_loop" needs an arm with wrist_ik')
        self.arm, self.mounting, self.spec = arm, mounting, spec
        self.K = float(tip_stiffness)
        T = spec.period_s
        self.sigma = np.diag(spec.selection)
        self.pid_x = Pid(PidGains.of(spec.position.kp, spec.position.ki, spec.position.kd), T)
        self.pid_f = Pid(PidGains.of(spec.force.kp, spec.force.ki, spec.force.kd), T)
        g = spec.orientation_gains
        self.pid_o = Pid(PidGains.of(g.kp, g.ki, g.kd), T)
        self.qd_max = np.radians(np.resize(np.array(spec.qd_max_deg_s), arm.n))
        self.R_vb = mounting.R_vb
        self.x_b_v = mounting.x_b_v

    def reset(self) -> None:
        """Zero every integrator (a new run)."""
        for pid in (self.pid_x, self.pid_f, self.pid_o):
            pid.reset()

    # -- pieces ---------------------------------------------------------------------------
    def _frame(self, R_wp: np.ndarray, normal_w: np.ndarray | None) -> np.ndarray:
        if self.spec.frame == "wrist":
            return R_wp
        if self.spec.frame == "world":
            return np.eye(3)
        if normal_w is None:  # no surface near: keep the last frame, or the wrist's
            return getattr(self, "_R_wr_last", R_wp)
        R = tangent_frame(-np.asarray(normal_w))
        self._R_wr_last = R
        return R

    def _omega_cmd(self, R_we: np.ndarray, ref: Reference) -> tuple[np.ndarray, bool]:
        """World angular velocity wanted for the tool (4.43): feed-forward plus PID (6.10)."""
        s = self.spec
        if s.orientation == "quaternion":
            return ref.omega_w + self.pid_o.step(quaternion_error(R_we, ref.R_we)), False
        e_phi, phi, phi_d = rpy_error(R_we, ref.R_we)
        u_phi = self.pid_o.step(e_phi)
        J_R_d = _rpy_jacobian_or_none(phi_d)
        if J_R_d is None:  # desired pitch at +-90 deg: feed omega_d forward as it is
            return ref.omega_w + rpy_to_omega(phi) @ u_phi, True
        # J_R(phi)^-1 of (4.43) is the bounded map from RPY rates to omega (2.20)
        return rpy_to_omega(phi) @ (J_R_d @ ref.omega_w + u_phi), False

    def _wrist_command(
        self, R_bp_d: np.ndarray, q_p: np.ndarray, q: np.ndarray, J22: np.ndarray, R_bp: np.ndarray
    ) -> tuple[np.ndarray, bool]:
        """Open-loop wrist (6.4.1): joint rates reaching the IK of R_bp^d in one period.

        When no wrist solution lies within the limits, turn the wrist towards R_bp^d by the
        quaternion error instead (deadbeat rate, clipped by the limits later) and report it.
        """
        T = self.spec.period_s
        try:
            q_o_d = self.arm.wrist_ik(R_bp_d, q_p, q[3:])  # type: ignore[attr-defined]
        except ValueError:
            omega_b = quaternion_error(R_bp, R_bp_d) / T
            u_o, _ = dls_solve(
                J22, omega_b, self.spec.dls_wrist_sigma_min, self.spec.dls_wrist_lambda_max
            )
            return u_o, False
        return (q_o_d - q[3:]) / T, True

    def _limit(self, q: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, bool]:
        """Scale u to the speed limits (direction kept), then stop joints at a position limit."""
        scale = float(
            np.min(np.where(np.abs(u) > 0, self.qd_max / np.maximum(np.abs(u), 1e-300), np.inf))
        )
        limited = scale < 1.0
        if limited:
            u = u * scale
        T = self.spec.period_s
        q_next = q + u * T
        hi, lo = q_next > self.arm.q_max, q_next < self.arm.q_min
        if np.any(hi | lo):
            limited = True
            u = np.where(hi, np.maximum(0.0, (self.arm.q_max - q) / T), u)
            u = np.where(lo, np.minimum(0.0, (self.arm.q_min - q) / T), u)
        return u, limited

    # -- the law --------------------------------------------------------------------------
    def step(self, inp: ArmInputs) -> ArmOutput:
        """Joint velocity command for this tick (Eqs. 4.31, 4.32, 4.43, 6.1, 6.11, 4.23)."""
        s, arm = self.spec, self.arm
        q = np.asarray(inp.q, dtype=float)
        x, y, phi = (float(v) for v in inp.eta)
        R_wv_ = R_wv(phi)
        R_wb = R_wv_ @ self.R_vb
        x_v_w = np.array([x, y, 0.0])
        T_bp, T_be = arm.fk_wrist(q), arm.fk(q)
        R_bp, R_be = T_bp[:3, :3], T_be[:3, :3]
        x_e_w = x_v_w + R_wv_ @ (self.x_b_v + self.R_vb @ T_be[:3, 3])
        R_we, R_wp = R_wb @ R_be, R_wb @ R_bp
        ref = inp.ref
        omega_v = np.array([0.0, 0.0, float(inp.eta_dot[2])])
        x_dot_ffv = np.array([inp.eta_dot[0], inp.eta_dot[1], 0.0]) + np.cross(
            omega_v, x_e_w - x_v_w
        )  # (4.31)

        # hybrid position/force in the constraint frame r (5.6), (6.1), (6.11)
        R_wr = self._frame(R_wp, inp.surface_normal_w)
        R_rw = R_wr.T
        e_x_r = R_rw @ (ref.x_w - x_e_w)
        f_r = R_rw @ (R_wp @ np.asarray(inp.wrench_p[:3], dtype=float))
        e_f_r = np.array([0.0, 0.0, -inp.f_d]) - f_r
        v_x = self.pid_x.step(e_x_r)
        v_f = self.pid_f.step(e_f_r)
        if s.velocity_feedforward:
            v_x = v_x + R_rw @ ref.x_dot_w
            v_f = v_f + np.array([0.0, 0.0, inp.f_d_dot / self.K])
        I = np.eye(3)
        v_r = self.sigma @ v_f + (I - self.sigma) @ v_x
        v_e_b = R_wb.T @ (R_wr @ v_r - x_dot_ffv)  # tool velocity wanted, base frame

        J = arm.jacobian(q, point="wrist")  # base frame, [linear; angular] of the wrist
        r_b = T_be[:3, 3] - T_bp[:3, 3]  # b_(R_bp p_x_e): wrist centre to tool, base frame
        dls, wrist_limited = False, False
        if not np.all(np.isfinite(v_e_b)):  # a diverging loop: let the caller stop the run
            nan = np.full(arm.n, np.nan)
            return ArmOutput(nan, e_x_r, e_f_r, R_wr, x_e_w, R_we, np.nan, False, False)
        if s.law == "coupled" or s.orientation != "open_loop":
            omega_cmd, dls_o = self._omega_cmd(R_we, ref)
            dls |= dls_o
            omega_p_b = R_wb.T @ (omega_cmd - omega_v)  # (4.16)
        if s.law == "coupled":  # (4.23): the tool Jacobian, all joints at once
            Jt = arm.jacobian(q, point="tool")
            u, d = dls_solve(
                Jt, np.concatenate((v_e_b, omega_p_b)), s.dls_sigma_min, s.dls_lambda_max
            )
            dls |= d
        else:
            J11, J21, J22 = J[:3, :3], J[3:, :3], J[3:, 3:]
            if s.orientation == "open_loop":  # (6.4.1): wrist joints to the IK of R_bp^d
                R_bp_d = R_wb.T @ ref.R_we @ (R_be.T @ R_bp)
                S_r = skew(r_b)
                q_p_next = q[:3]
                for _ in range(2):  # IK at the arm joints expected at the next tick
                    u_o, reachable = self._wrist_command(R_bp_d, q_p_next, q, J22, R_bp)
                    wrist_limited |= not reachable
                    # tool velocity J11 u_p + (J21 u_p + J22 u_o) x r_b = v_e_b, for u_p
                    u_p, d = dls_solve(
                        J11 - S_r @ J21,
                        v_e_b + S_r @ J22 @ u_o,
                        s.dls_sigma_min,
                        s.dls_lambda_max,
                    )
                    q_p_next = q[:3] + u_p * s.period_s
            else:  # (4.32) with x_dot_ffe, then (4.43)
                u_p, d = dls_solve(
                    J11, v_e_b - np.cross(omega_p_b, r_b), s.dls_sigma_min, s.dls_lambda_max
                )
                u_o, d_o = dls_solve(
                    J22, omega_p_b - J21 @ u_p, s.dls_wrist_sigma_min, s.dls_wrist_lambda_max
                )
                d |= d_o
            dls |= d
            u = np.concatenate((u_p, u_o))
        u, limited = self._limit(q, u)
        limited |= wrist_limited
        return ArmOutput(
            u, e_x_r, e_f_r, R_wr, x_e_w, R_we, rotation_angle(R_we, ref.R_we), dls, limited
        )


def _rpy_jacobian_or_none(phi: np.ndarray) -> np.ndarray | None:
    try:
        return rpy_rate_jacobian(phi)
    except ValueError:  # cos(theta) = 0: the RPY rates are not defined there
        return None
