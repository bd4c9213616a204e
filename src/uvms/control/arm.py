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

Protections (docs/safety.md), in this order: a non-finite sensor frame is replaced by the last
good one (a fault after more than ``sensor_max_bad_frames`` in a row); a measured force above
``force_limit_n`` is a protective stop; above the condition number ``cond_slow`` of the inverted
Jacobians the command is slowed, and stopped at ``cond_stop``; a non-finite command is a fault;
the command is then saturated to the speed limits and stopped at the position limits
(:func:`limit_joint_rates`). A fault is latched: from it on every command is zero, until
:meth:`ArmController.reset`.

The coupled law (4.23) solves all six joints with the tool Jacobian, for any arm. Sign of the
force: the sensor's force on the tool is negative in compression; the force axis of r points
into the surface, so pressing f means ``f^d = (0, 0, -f)`` and, with the tip's stiffness K,
the force feed-forward velocity is ``-f_dot^d / K`` (the printed (5.6) adds f_dot^d itself, see
docs/errata.md).
"""

from __future__ import annotations

import math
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

__all__ = ["ArmInputs", "ArmOutput", "ArmController", "limit_joint_rates", "condition_scale"]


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
    squares was used. limited: a joint command was cut by a limit. fault: "" or
    ``"KIND: what"`` (KIND one of "protective stop", "sensor fault", "singularity",
    "unstable"), latched: u is zero. cond: condition number of the inverted Jacobians (1).
    speed_scale: the factor (0..1) the command was slowed by near a singularity. wrench_held:
    the sensor frame was not finite and the last good one was used."""

    u: np.ndarray
    e_x_r: np.ndarray
    e_f_r: np.ndarray
    R_wr: np.ndarray
    x_e_w: np.ndarray
    R_we: np.ndarray
    ori_err: float
    dls: bool
    limited: bool
    fault: str = ""
    cond: float = 1.0
    speed_scale: float = 1.0
    wrench_held: bool = False


def limit_joint_rates(
    q: np.ndarray,
    u: np.ndarray,
    qd_max: np.ndarray,
    q_min: np.ndarray,
    q_max: np.ndarray,
    T: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Joint rates within the speed and position limits; any leading batch shape ``(..., n)``.

    q: joints (rad), u: wanted rates (rad/s), qd_max: (n,) speed limits > 0 (rad/s), q_min,
    q_max: (n,) position limits (rad, table D.1 for the Zebra-Zero), T: the period (s) over
    which u is held. Speed: u is scaled down as a whole (its direction kept) until every
    ``|u_i| <= qd_max_i``; an infinite entry saturates (the finite ones, infinitely smaller,
    become 0); a NaN anywhere stops the whole command (zero). Position: a joint that would pass
    a limit within T gets the rate that just reaches it (zero if it is there or beyond), so
    ``q + u T`` stays in [q_min, q_max] up to floating-point rounding. Returns
    ``(u_limited, limited)`` with ``limited`` (...) true where anything was cut. Pure.
    """
    q = np.asarray(q, dtype=float)
    u = np.array(u, dtype=float)
    nan = np.any(np.isnan(u), axis=-1, keepdims=True)
    inf = np.isinf(u)
    any_inf = np.any(inf, axis=-1, keepdims=True)
    u = np.where(nan, 0.0, np.where(any_inf, np.where(inf, np.sign(u) * qd_max, 0.0), u))
    speed = np.abs(u)
    scale = np.min(
        np.where(speed > 0, qd_max / np.maximum(speed, 1e-300), np.inf), axis=-1, keepdims=True
    )
    over = scale < 1.0
    u = np.where(over, u * np.where(over, scale, 1.0), u)
    u = np.clip(u, -qd_max, qd_max)  # the product may leave one ulp over
    hi, lo = q + u * T > q_max, q + u * T < q_min
    u = np.where(hi, np.maximum(0.0, (q_max - q) / T), u)
    u = np.where(lo, np.minimum(0.0, (q_min - q) / T), u)
    limited = np.any(hi | lo, axis=-1) | (nan | any_inf | over)[..., 0]
    return u, limited


def condition_scale(
    cond: float, cond_slow: float, cond_stop: float, min_scale: float = 0.1
) -> float:
    """Speed factor near a singularity from the condition number ``cond`` (>= 1).

    1 up to ``cond_slow``; from there linear down to ``min_scale`` at ``cond_stop``; 0 at and
    above ``cond_stop`` (and for inf or NaN), where the controller stops with a fault. The
    floor ``min_scale`` lets a motion that goes on towards the singularity reach the stop in
    finite time instead of creeping towards it for ever.
    """
    if cond <= cond_slow:
        return 1.0
    if not cond < cond_stop:
        return 0.0
    return 1.0 - (1.0 - min_scale) * (cond - cond_slow) / (cond_stop - cond_slow)


def _svd(A: np.ndarray) -> tuple[np.ndarray, float]:
    """A's singular values (descending) and its condition number (inf when singular)."""
    s = np.linalg.svd(A, compute_uv=False)
    return s, float(s[0] / s[-1]) if s[-1] > 0 else math.inf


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
        if len(spec.qd_max_deg_s) not in (1, arm.n):
            raise ValueError(
                f"arm.qd_max_deg_s: expected 1 or {arm.n} speeds, got {len(spec.qd_max_deg_s)}"
            )
        self.qd_max = np.radians(np.resize(np.array(spec.qd_max_deg_s), arm.n))
        self.R_vb = mounting.R_vb
        self.x_b_v = mounting.x_b_v
        self.reset()

    def reset(self) -> None:
        """Zero every integrator and clear a latched fault (a new run)."""
        for pid in (self.pid_x, self.pid_f, self.pid_o):
            pid.reset()
        self._wrench_good = np.zeros(6)  # the last finite sensor frame (none yet: no force)
        self._n_bad = 0  # non-finite frames in a row
        self._fault = ""

    def _gate_wrench(self, wrench_p: np.ndarray) -> tuple[np.ndarray, bool]:
        """The frame if finite, else the last good one; a fault after too many in a row."""
        w = np.asarray(wrench_p, dtype=float)
        if w.shape == (6,) and np.all(np.isfinite(w)):
            self._n_bad = 0
            self._wrench_good = w.copy()
            return w, False
        self._n_bad += 1
        if self._n_bad > self.spec.sensor_max_bad_frames and not self._fault:
            self._fault = (
                f"sensor fault: {self._n_bad} non-finite force/torque frames in a row "
                f"(arm.sensor_max_bad_frames = {self.spec.sensor_max_bad_frames})"
            )
        return self._wrench_good, True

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
        self,
        R_bp_d: np.ndarray,
        q_p: np.ndarray,
        q: np.ndarray,
        J22: np.ndarray,
        R_bp: np.ndarray,
        sv_22: np.ndarray,
    ) -> tuple[np.ndarray, bool]:
        """Open-loop wrist (6.4.1): joint rates reaching the IK of R_bp^d in one period.

        sv_22: the singular values of J22 (for the damped fallback).

        When no wrist solution lies within the limits, turn the wrist towards R_bp^d by the
        quaternion error instead (deadbeat rate, clipped by the limits later) and report it.
        """
        T = self.spec.period_s
        try:
            q_o_d = self.arm.wrist_ik(R_bp_d, q_p, q[3:])  # type: ignore[attr-defined]
        except ValueError:
            omega_b = quaternion_error(R_bp, R_bp_d) / T
            u_o, _ = dls_solve(
                J22, omega_b, self.spec.dls_wrist_sigma_min, self.spec.dls_wrist_lambda_max, sv_22
            )
            return u_o, False
        return (q_o_d - q[3:]) / T, True

    def _limit(self, q: np.ndarray, u: np.ndarray, scale: float) -> tuple[np.ndarray, bool]:
        """Slow u by ``scale`` (0 < scale <= 1) and scale it to the speed limits, slowed alike
        (direction kept), then stop joints at a position limit."""
        u, limited = limit_joint_rates(
            q, u * scale, self.qd_max * scale, self.arm.q_min, self.arm.q_max, self.spec.period_s
        )
        return u, bool(limited)

    # -- the law --------------------------------------------------------------------------
    def step(self, inp: ArmInputs) -> ArmOutput:
        """Joint velocity command for this tick (Eqs. 4.31, 4.32, 4.43, 6.1, 6.11, 4.23).

        Overflows of absurd inputs are not warned about: they are caught as non-finite
        values and answered with a fault (zero command).
        """
        with np.errstate(over="ignore", invalid="ignore"):
            return self._step(inp)

    def _step(self, inp: ArmInputs) -> ArmOutput:
        s, arm = self.spec, self.arm
        wrench_p, held = self._gate_wrench(inp.wrench_p)
        f_norm = float(np.linalg.norm(wrench_p[:3]))
        if f_norm > s.force_limit_n and not self._fault:
            self._fault = (
                f"protective stop: measured force {f_norm:.1f} N > arm.force_limit_n "
                f"= {s.force_limit_n:g} N"
            )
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
        f_r = R_rw @ (R_wp @ wrench_p[:3])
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
        if not np.all(np.isfinite(v_e_b)):  # a diverging loop (or state): stop, say so
            return self._stopped(
                "unstable: the arm's task velocity is not finite (the control law diverged)",
                (e_x_r, e_f_r, R_wr, x_e_w, R_we, math.nan, False, False),
                held,
            )
        try:
            if s.law == "coupled" or s.orientation != "open_loop":
                omega_cmd, dls_o = self._omega_cmd(R_we, ref)
                dls |= dls_o
                omega_p_b = R_wb.T @ (omega_cmd - omega_v)  # (4.16)
            if s.law == "coupled":  # (4.23): the tool Jacobian, all joints at once
                Jt = arm.jacobian(q, point="tool")
                sv_t, cond = _svd(Jt)
                u, d = dls_solve(
                    Jt, np.concatenate((v_e_b, omega_p_b)), s.dls_sigma_min, s.dls_lambda_max,
                    sv_t,
                )  # fmt: skip
                dls |= d
            else:
                J11, J21, J22 = J[:3, :3], J[3:, :3], J[3:, 3:]
                if s.orientation == "open_loop":  # (6.4.1): wrist joints to the IK of R_bp^d
                    R_bp_d = R_wb.T @ ref.R_we @ (R_be.T @ R_bp)
                    S_r = skew(r_b)
                    A = J11 - S_r @ J21  # the arm joints' map to the tool velocity
                    (sv_a, cond_a), (sv_22, cond_22) = _svd(A), _svd(J22)
                    cond = max(cond_a, cond_22)
                    q_p_next = q[:3]
                    for _ in range(2):  # IK at the arm joints expected at the next tick
                        u_o, reachable = self._wrist_command(R_bp_d, q_p_next, q, J22, R_bp, sv_22)
                        wrist_limited |= not reachable
                        # tool velocity J11 u_p + (J21 u_p + J22 u_o) x r_b = v_e_b, for u_p
                        u_p, d = dls_solve(
                            A, v_e_b + S_r @ J22 @ u_o, s.dls_sigma_min, s.dls_lambda_max, sv_a
                        )
                        q_p_next = q[:3] + u_p * s.period_s
                else:  # (4.32) with x_dot_ffe, then (4.43)
                    (sv_11, cond_11), (sv_22, cond_22) = _svd(J11), _svd(J22)
                    cond = max(cond_11, cond_22)
                    u_p, d = dls_solve(
                        J11, v_e_b - np.cross(omega_p_b, r_b), s.dls_sigma_min, s.dls_lambda_max,
                        sv_11,
                    )  # fmt: skip
                    u_o, d_o = dls_solve(
                        J22, omega_p_b - J21 @ u_p, s.dls_wrist_sigma_min, s.dls_wrist_lambda_max,
                        sv_22,
                    )  # fmt: skip
                    d |= d_o
                dls |= d
                u = np.concatenate((u_p, u_o))
        except np.linalg.LinAlgError:  # an exactly singular Jacobian with no damping
            return self._stopped(
                "singularity: the arm's Jacobian is singular",
                (e_x_r, e_f_r, R_wr, x_e_w, R_we, rotation_angle(R_we, ref.R_we), dls, True),
                held,
                math.inf,
            )
        rest = (e_x_r, e_f_r, R_wr, x_e_w, R_we, rotation_angle(R_we, ref.R_we), dls)
        if not np.all(np.isfinite(u)):
            return self._stopped(
                "unstable: the joint command u is not finite", (*rest, False), held, cond
            )
        scale = condition_scale(cond, s.cond_slow, s.cond_stop)
        if scale == 0.0 and not self._fault:
            self._fault = (
                f"singularity: condition number {cond:.3g} of the arm's Jacobian >= "
                f"arm.cond_stop = {s.cond_stop:g}"
            )
        if self._fault:
            return self._stopped(self._fault, (*rest, True), held, cond, scale)
        u, limited = self._limit(q, u, scale)
        limited |= wrist_limited
        return ArmOutput(u, *rest, limited, "", cond, scale, held)

    def _stopped(
        self, fault: str, rest: tuple, held: bool, cond: float = math.nan, scale: float = 0.0
    ) -> ArmOutput:
        """Latch ``fault`` (the first one is kept) and command zero rates."""
        self._fault = self._fault or fault
        return ArmOutput(np.zeros(self.arm.n), *rest, self._fault, cond, scale, held)


def _rpy_jacobian_or_none(phi: np.ndarray) -> np.ndarray | None:
    try:
        return rpy_rate_jacobian(phi)
    except ValueError:  # cos(theta) = 0: the RPY rates are not defined there
        return None
