"""The vehicle controller (4.3, 6.4.3, 6.6): the reference (4.48)-(4.50), hysteresis (6.5),
force alignment (4.51)-(4.57) and the PID (6.7) on the error in v (4.59), for a planar or a
6-DOF vehicle, and the allocation of its wrench to thrusters.

The vehicle's pose is its origin x_w (m, w) and R_wv (row-major 9-tuple); a planar vehicle's
R_wv is (D.1) of its heading. The reference is level (no roll or pitch) at the heading
phi* of (4.49) plus the alignment's offset mu (4.57), at the point (4.48); the error is taken
in v (4.59): the position's ``R_wv^T (x* - x_w)`` and the attitude's rotation vector of
``R_wv^T R_wv*`` (rad, about x_v, y_v, z_v). The PID (6.7) acts on (x_v, y_v, yaw) with
``vehicle.gains`` (the thesis's) and on (z_v, roll about x_v, pitch about y_v) with
``vehicle.heave_roll_pitch_gains`` (0 for the planar thesis, whose other axes do not move);
roll is about the front y_v, pitch about the starboard x_v (the thesis's vehicle frame).

State: :class:`VehicleState` (record via :func:`init_vehicle_state`): ``tau`` (6,) the held
control [X, Y, Z; K, M, N] (N, N m, frame v); ``eta_ref`` (3,) the planar reference (4.58)
(m, m, rad, w) and ``z_ref`` its height (m); ``mu`` the filtered heading offset (4.52) (rad);
``moving`` the hysteresis switch Gamma (6.5); ``phi_prev`` / ``phi_set`` the last heading
reference (for unwrapping); ``pid`` (PidState of x_v, y_v, yaw), ``pid_zrp`` (of z_v, roll,
pitch); ``nav_stale`` 1 when :func:`nav_check` found the navigation too old; ``nav_invalid``
1 when this tick held (navigation not finite or stale: tau = 0, integrators and filter
frozen, docs/safety.md); ``tau_limited`` 1 when ``vehicle.tau_max`` cut tau this tick; the
thrusters' commands ``thr_u`` (8,) in [-1, 1], the allocation's scale ``thr_scale`` (< 1:
saturated), the thrusters it allocates over ``thr_alive`` (8,) and its ``pinv`` (8, 6).

Kernels:

- ``heading_reference(ref_R, R_be_star, R_vb, phi_prev, phi_set)``: phi* of (4.49) from the
  tool's desired rotation (9-tuples), unwrapped next to phi_prev (rad).
- ``vehicle_step(st, p, kin, x_w, R_wv, w, ref_x, ref_R)``: one vehicle tick; writes
  st.tau, st.eta_ref, st.mu, st.moving. x_w, R_wv: the measured pose (arrays); w the contact
  wrench read (6-tuple [f; m], frame p, about the wrist centre; carried to v by (4.51) for
  ``contact_feedforward``, when finite); kin the tick's Kinematics (R_vp and the
  manipulability w at the same q). p: the run's parameter record (vehicle spec, mounting,
  derived w*, R_be*, x_e_b*, the alignment filter factor exp(-T / T_filter)). Navigation
  that is not finite (or found stale by ``nav_check``) holds: tau = 0, nothing integrated;
  good data resumes with no derivative kick. tau is bounded by ``vehicle.tau_max``
  (clamping anti-windup).
- ``allocate_thrusters(st, p, t)``: tau to the thrusters' commands (direction kept on
  saturation), re-allocated over the living ones when a ``thruster_fail`` starts or ends.
- ``contact_reference(ref_x, x_e_w, normal_w)``: the tool point (4.48) takes under the
  contact coordination (docs/contact.md): ref_x with its component along the estimated
  normal replaced by the measured tool point's (w, m), so the vehicle follows a receding or
  advancing surface and the arm stays near q*.
- ``nav_check(st, p, nav_t, t)``: whether navigation of time nav_t (s) is too old at t (s):
  more than ``vehicle.nav_stale_periods`` periods; sets st.nav_stale.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from uvms.kernels import records
from uvms.kernels.inject import thrusters_alive
from uvms.kernels.jit import kernel
from uvms.kernels.kinematics import mat9, mat33, vec3
from uvms.kernels.linalg import add, dot, mm, mtm, mtv, mv, sub, tr
from uvms.kernels.orientation import wrap_angle
from uvms.kernels.pid import PidState, pid_step
from uvms.kernels.reaction import tau_e
from uvms.kernels.rotation import R_wv as R_heading
from uvms.kernels.rotation import heading, rotation_log
from uvms.kernels.rov6 import restoring
from uvms.kernels.thrusters import allocate, allocation_pinv, thrust_to_command
from uvms.scenarios.schema import N_THRUSTERS

__all__ = [
    "VehicleState", "init_vehicle_state", "heading_reference", "vehicle_step", "nav_check",
    "contact_reference", "allocate_thrusters",
]  # fmt: skip

_INF3 = (math.inf, math.inf, math.inf)


_ZT = (0.0,) * N_THRUSTERS


@dataclass(frozen=True)
class VehicleState:
    """Declaration of the vehicle controller's state record (fields in the module docstring)."""

    tau: tuple[float, ...] = (0.0,) * 6
    eta_ref: tuple[float, float, float] = (0.0, 0.0, 0.0)
    z_ref: float = 0.0
    mu: float = 0.0
    moving: float = 1.0
    phi_prev: float = 0.0
    phi_set: float = 0.0
    pid: PidState = field(default_factory=PidState)
    pid_zrp: PidState = field(default_factory=PidState)
    nav_stale: float = 0.0
    nav_invalid: float = 0.0
    tau_limited: float = 0.0
    thr_u: tuple[float, ...] = _ZT
    thr_f: tuple[float, ...] = _ZT
    thr_scale: float = 1.0
    thr_alive: tuple[float, ...] = _ZT
    pinv: tuple[tuple[float, ...], ...] = ((0.0,) * 6,) * N_THRUSTERS
    work: tuple[tuple[float, ...], ...] = ((0.0,) * 12,) * 6


def init_vehicle_state(hysteresis: bool = False) -> np.record:
    """A reset vehicle controller state; with hysteresis (6.5) it starts not moving."""
    return records.record(VehicleState(moving=0.0 if hysteresis else 1.0))


@kernel
def heading_reference(ref_R, R_be_star, R_vb, phi_prev, phi_set):
    """phi* (rad) of (4.49): the heading that puts the tool's rotation at R_be*."""
    Rs = mm(mm(ref_R, tr(R_be_star)), tr(R_vb))  # R_wv* = R_we^d R_be*^T R_vb^T
    phi = wrap_angle(heading(Rs))
    if phi_set != 0.0:
        phi = phi_prev + wrap_angle(phi - phi_prev)
    return phi


@kernel
def _finite(a):
    """All entries of a (an array or a tuple of floats) finite."""
    ok = True
    for i in range(len(a)):
        ok &= math.isfinite(a[i])
    return ok


@kernel
def vehicle_step(st, p, kin, x_w, R_wv, w, ref_x, ref_R):
    """One vehicle tick (see the module docstring)."""
    v = p.vehicle
    if not (_finite(x_w) and _finite(R_wv)) or st.nav_stale != 0.0:
        st.nav_invalid = 1.0  # invalid navigation: hold (docs/safety.md)
        for i in range(6):
            st.tau[i] = 0.0
        st.pid.started = 0.0  # good data resumes without a derivative kick
        st.pid_zrp.started = 0.0
        return
    st.nav_invalid = 0.0
    R = mat9(R_wv)
    x0, x1, x2 = x_w[0], x_w[1], x_w[2]
    phi_v = wrap_angle(heading(R))  # phi of D.1
    if st.phi_set == 0.0:
        st.phi_prev = phi_v
        st.phi_set = 1.0
    R_vb = mat33(p.mount.R_vb)
    phi = heading_reference(ref_R, mat9(p.d.R_be_star), R_vb, st.phi_prev, 1.0)
    st.phi_prev = phi
    off = add(vec3(p.mount.x_b_v), mv(R_vb, vec3(p.d.x_e_b_star)))
    xv = sub(ref_x, mv(R_heading(phi), off))  # (4.47)/(4.48) (docs/errata.md item 14)
    xr0, xr1 = xv[0], xv[1]
    if v.hysteresis:  # (6.5)
        wq = kin.w
        moving = st.moving != 0.0
        if moving and wq > v.w_high_ratio * p.d.w_star:
            moving = False
        elif not moving and wq < v.w_low_ratio * p.d.w_star:
            moving = True
        st.moving = 1.0 if moving else 0.0
        if not moving:
            xr0, xr1 = x0, x1
    f_v = mv(mat9(kin.R_vp), (w[0], w[1], w[2]))  # (4.51)
    mu_raw = 0.0
    if v.alignment and math.hypot(f_v[0], f_v[1]) >= v.alignment_threshold_n:  # (4.54)
        phi_f = math.atan2(f_v[0], -f_v[1])  # the force's source, from the front +y_v
        # the source's angle in w relative to phi*: (4.52) at the instant the force appears,
        # and it settles facing the force, not half-way (docs/errata.md item 8)
        mu_raw = wrap_angle(phi_v + phi_f - phi)
    if v.alignment:
        a = p.d.align_a
        st.mu = a * st.mu + (1.0 - a) * mu_raw  # H(s) (4.52), exact ZOH
    ref2 = phi + st.mu  # (4.57)
    st.eta_ref[0], st.eta_ref[1], st.eta_ref[2] = xr0, xr1, ref2  # (4.58)
    st.z_ref = xv[2]
    e_x = mtv(R, (xr0 - x0, xr1 - x1, xv[2] - x2))  # (4.59): R_wv^T e
    e_R = rotation_log(mtm(R, R_heading(ref2)))  # the attitude error, in v
    g = v.gains
    tm = v.tau_max  # the thrusters' bound, 0: none
    lim = (
        tm[0] if tm[0] > 0.0 else math.inf,
        tm[1] if tm[1] > 0.0 else math.inf,
        tm[2] if tm[2] > 0.0 else math.inf,
    )
    T = v.period_s
    tau = pid_step(st.pid, g.kp, g.ki, g.kd, lim, (e_x[0], e_x[1], e_R[2]), T)  # (6.7)
    g = v.heave_roll_pitch_gains  # roll about the front y_v, pitch about the starboard x_v
    tz = pid_step(st.pid_zrp, g.kp, g.ki, g.kd, _INF3, (e_x[2], e_R[1], e_R[0]), T)
    t6 = (tau[0], tau[1], tz[0], tz[2], tz[1], tau[2])  # [X, Y, Z; K (x_v), M (y_v), N]
    if v.restoring_feedforward:  # g(R_wv) of (3.1): weight and buoyancy cancelled
        r = restoring(p.rov_model, R)
        t6 = (t6[0] + r[0], t6[1] + r[1], t6[2] + r[2], t6[3] + r[3], t6[4] + r[4],
              t6[5] + r[5])  # fmt: skip
    if v.contact_feedforward and _finite(w):  # the measured contact wrench (4.51), held
        # against; a reading that is not finite is not fed forward (the arm's gate holds it)
        f_e, m_e = tau_e(mat9(kin.R_vp), vec3(kin.x_p_v), w)
        tau_E = (f_e[0], f_e[1], f_e[2], m_e[0], m_e[1], m_e[2])
        t6 = (t6[0] - tau_E[0], t6[1] - tau_E[1], t6[2] - tau_E[2], t6[3] - tau_E[3],
              t6[4] - tau_E[4], t6[5] - tau_E[5])  # fmt: skip
    for i in range(6):
        st.tau[i] = t6[i]
    s = st.pid.saturated
    st.tau_limited = 1.0 if s[0] != 0.0 or s[1] != 0.0 or s[2] != 0.0 else 0.0


@kernel
def allocate_thrusters(st, p, t):
    """st.tau (v) to the thrusters' normalised commands st.thr_u at time t (s): the minimum-
    norm allocation over the living thrusters (recomputed when a ``thruster_fail`` fault
    starts or ends, :func:`uvms.kernels.inject.thrusters_alive`), scaled as a whole when a
    thrust would exceed its range so the wrench keeps its direction (st.thr_scale < 1)."""
    if thrusters_alive(p.inject, t, st.thr_alive):  # (the first call: all come alive)
        allocation_pinv(p.thr, st.thr_alive, st.pinv, st.work)
    tau = st.tau
    st.thr_scale = allocate(p.thr, st.pinv, (tau[0], tau[1], tau[2], tau[3], tau[4], tau[5]),
                            st.thr_f)  # fmt: skip
    for i in range(st.thr_f.shape[0]):
        st.thr_u[i] = thrust_to_command(p.thr, st.thr_f[i])


@kernel
def contact_reference(ref_x, x_e_w, normal_w):
    """ref_x moved along the unit normal normal_w to the measured tool point x_e_w (w, m)."""
    d = dot(sub(x_e_w, ref_x), normal_w)
    return (ref_x[0] + d * normal_w[0], ref_x[1] + d * normal_w[1], ref_x[2] + d * normal_w[2])



@kernel
def nav_check(st, p, nav_t, t):
    """Whether navigation stamped nav_t (s) is stale at t (s): older than
    ``vehicle.nav_stale_periods`` vehicle periods (or not finite); sets st.nav_stale."""
    v = p.vehicle
    stale = not (t - nav_t <= v.nav_stale_periods * v.period_s * (1.0 + 1e-9))
    st.nav_stale = 1.0 if stale else 0.0
    return stale
