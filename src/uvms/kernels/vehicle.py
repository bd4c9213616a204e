"""The vehicle controller (4.3, 6.4.3, 6.6): the reference (4.48)-(4.50), hysteresis (6.5),
force alignment (4.51)-(4.57) and the PID (6.7) on the error in v (4.59).

State: :class:`VehicleState` (record via :func:`init_vehicle_state`): ``tau`` (3,) the held
control (N, N, N m, frame v); ``eta_ref`` (3,) the reference (4.58) (m, m, rad, w); ``mu``
the filtered heading offset (4.52) (rad); ``moving`` the hysteresis switch Gamma (6.5);
``phi_prev`` / ``phi_set`` the last heading reference (for unwrapping); ``pid`` (PidState);
``nav_stale`` 1 when :func:`nav_check` found the navigation too old; ``nav_invalid`` 1 when
this tick held (navigation not finite or stale: tau = 0, integrators and filter frozen,
docs/safety.md); ``tau_limited`` 1 when ``vehicle.tau_max`` cut tau this tick.

Kernels:

- ``heading_reference(ref_R, R_be_star, R_vb, phi_prev, phi_set)``: phi* of (4.49) from the
  tool's desired rotation (9-tuples), unwrapped next to phi_prev (rad).
- ``vehicle_step(st, p, kin, eta, w, ref_x, ref_R)``: one vehicle tick; writes st.tau,
  st.eta_ref, st.mu, st.moving. eta (3,) the vehicle pose; w the sensor reading (frame p,
  first three entries the force); kin the tick's Kinematics (R_vp and the manipulability w
  at the same q). p: the run's parameter record (vehicle spec, mounting, derived w*, R_be*,
  x_e_b*, the alignment filter factor exp(-T / T_filter)).
- ``contact_reference(ref_x, x_e_w, normal_w)``: the tool point (4.48) takes under the
  contact coordination (docs/contact.md): ref_x with its component along the estimated
  normal replaced by the measured tool point's (w, m), so the vehicle follows a receding or
  advancing surface and the arm stays near q*.
  x_e_b*, the alignment filter factor exp(-T / T_filter)). Navigation that is not finite (or
  found stale by ``nav_check``) holds: tau = 0, nothing integrated; good data resumes with
  no derivative kick. tau is bounded by ``vehicle.tau_max`` (clamping anti-windup).
- ``nav_check(st, p, nav_t, t)``: whether navigation of time nav_t (s) is too old at t (s):
  more than ``vehicle.nav_stale_periods`` periods; sets st.nav_stale.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from uvms.kernels import records
from uvms.kernels.jit import kernel
from uvms.kernels.kinematics import mat9, mat33, vec3
from uvms.kernels.linalg import add, dot, mm, mtv, mv, sub, tr
from uvms.kernels.orientation import wrap_angle
from uvms.kernels.pid import PidState, pid_step
from uvms.kernels.rotation import R_wv

__all__ = [
    "VehicleState", "init_vehicle_state", "heading_reference", "vehicle_step", "nav_check",
    "contact_reference",
]  # fmt: skip

_INF3 = (math.inf, math.inf, math.inf)


@dataclass(frozen=True)
class VehicleState:
    """Declaration of the vehicle controller's state record."""

    tau: tuple[float, float, float] = (0.0, 0.0, 0.0)
    eta_ref: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mu: float = 0.0
    moving: float = 1.0
    phi_prev: float = 0.0
    phi_set: float = 0.0
    pid: PidState = field(default_factory=PidState)
    nav_stale: float = 0.0
    nav_invalid: float = 0.0
    tau_limited: float = 0.0


def init_vehicle_state(hysteresis: bool = False) -> np.record:
    """A reset vehicle controller state; with hysteresis (6.5) it starts not moving."""
    return records.record(VehicleState(moving=0.0 if hysteresis else 1.0))


@kernel
def heading_reference(ref_R, R_be_star, R_vb, phi_prev, phi_set):
    """phi* (rad) of (4.49): the heading that puts the tool's rotation at R_be*."""
    Rs = mm(mm(ref_R, tr(R_be_star)), tr(R_vb))  # R_wv* = R_we^d R_be*^T R_vb^T
    phi = wrap_angle(math.atan2(Rs[3], Rs[0]) + math.pi / 2)
    if phi_set != 0.0:
        phi = phi_prev + wrap_angle(phi - phi_prev)
    return phi


@kernel
def vehicle_step(st, p, kin, eta, w, ref_x, ref_R):
    """One vehicle tick (see the module docstring)."""
    v = p.vehicle
    eta0, eta1, eta2 = eta[0], eta[1], eta[2]
    if not (math.isfinite(eta0) and math.isfinite(eta1) and math.isfinite(eta2)) or (
        st.nav_stale != 0.0
    ):  # invalid navigation: hold (docs/safety.md)
        st.nav_invalid = 1.0
        st.tau[0], st.tau[1], st.tau[2] = 0.0, 0.0, 0.0
        st.pid.started = 0.0  # good data resumes without a derivative kick
        return
    st.nav_invalid = 0.0
    if st.phi_set == 0.0:
        st.phi_prev = eta2
        st.phi_set = 1.0
    R_vb = mat33(p.mount.R_vb)
    phi = heading_reference(ref_R, mat9(p.d.R_be_star), R_vb, st.phi_prev, 1.0)
    st.phi_prev = phi
    off = add(vec3(p.mount.x_b_v), mv(R_vb, vec3(p.d.x_e_b_star)))
    xv = sub(ref_x, mv(R_wv(phi), off))  # (4.47)/(4.48) (docs/errata.md item 14)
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
            xr0, xr1 = eta0, eta1
    f_v = mv(mat9(kin.R_vp), (w[0], w[1], w[2]))  # (4.51)
    mu_raw = 0.0
    if v.alignment and math.hypot(f_v[0], f_v[1]) >= v.alignment_threshold_n:  # (4.54)
        phi_f = math.atan2(f_v[0], -f_v[1])  # the force's source, from the front +y_v
        # the source's angle in w relative to phi*: (4.52) at the instant the force appears,
        # and it settles facing the force, not half-way (docs/errata.md item 8)
        mu_raw = wrap_angle(eta2 + phi_f - phi)
    if v.alignment:
        a = p.d.align_a
        st.mu = a * st.mu + (1.0 - a) * mu_raw  # H(s) (4.52), exact ZOH
    ref2 = phi + st.mu  # (4.57)
    st.eta_ref[0], st.eta_ref[1], st.eta_ref[2] = xr0, xr1, ref2  # (4.58)
    e0, e1, e2 = xr0 - eta0, xr1 - eta1, wrap_angle(ref2 - eta2)
    e_v = mtv(R_wv(eta2), (e0, e1, e2))  # (4.59): R_wv^T e
    g = v.gains
    tm = v.tau_max  # the thrusters' bound, 0: none
    lim = (
        tm[0] if tm[0] > 0.0 else math.inf,
        tm[1] if tm[1] > 0.0 else math.inf,
        tm[2] if tm[2] > 0.0 else math.inf,
    )
    tau = pid_step(st.pid, g.kp, g.ki, g.kd, lim, e_v, v.period_s)  # (6.7), anti-windup
    st.tau[0], st.tau[1], st.tau[2] = tau
    s = st.pid.saturated
    st.tau_limited = 1.0 if s[0] != 0.0 or s[1] != 0.0 or s[2] != 0.0 else 0.0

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
