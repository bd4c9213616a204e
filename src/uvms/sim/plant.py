"""The plant for Python callers: arm joints, the emulated ROV driving the Nomad, the tip's
contact, the sensor, on the kernels of :mod:`uvms.kernels.plant`.

One :meth:`Plant.step` advances every part by the plant period dt with the controllers'
outputs held (zero-order hold), by :func:`uvms.kernels.plant.plant_step`, where the models are
written: the joints (4.22) or a first-order inner loop (fig. 4.2), clamped to the joint
limits; the ROV emulation (fig. 3.5) ``M nu_dot + C nu + D nu = tau + tau_E`` (3.8) by RK4,
the Nomad following ``R_wv nu`` through its own loop (fig. 3.4); the compliant tip on the
surface (D.3) plus the pushes; the wrench at the wrist through the sensor model (6.2); tau_E,
the reading carried to the vehicle (4.51). :meth:`Plant.step_commanded` is the same step with
the Nomad following a commanded body velocity (the runtime's plant, whose ROV emulation runs in
the vehicle node).

State is explicit: ``st = plant.initial_state(q0, eta0)``, ``st = plant.step(st, u, tau,
t_next)``; the state given is never changed. A :class:`PlantState` holds the kernel's plant
record and the kinematics of its pose (structured arrays of one element) and reads them by
name (``st.q``, ``st.eta``, ``st.reading_wrench`` ...).

The entry points (``plant_init``, ``plant_tick``, ``plant_tick_commanded``) are compiled
calls (:func:`uvms.kernels.jit.entry`) that take the records as structured arrays of one
element (see :mod:`uvms.control.ticks` for why); they only call the kernels in order.
"""

from __future__ import annotations

import numpy as np

from uvms.kernels import kinematics as kin_kernels
from uvms.kernels import records
from uvms.kernels.inject import measure_faults
from uvms.kernels.jit import entry
from uvms.kernels.plant import init_plant_state, plant_start, plant_step, plant_step_commanded
from uvms.kernels.records import one
from uvms.scenarios.schema import N_THRUSTERS

__all__ = [
    "PlantState", "Plant", "plant_init", "plant_tick", "plant_tick_held", "plant_tick_commanded",
    "plant_measurements",
]  # fmt: skip


@entry
def plant_init(ps_a, kin_a, p_a, pushes, noise, q0, eta0):
    """At rest at q0 (n,) rad and eta0 (3,) (m, m, rad) at the scenario's start height, the
    sensor settled at t = 0 (:func:`uvms.kernels.plant.plant_start`)."""
    ps, p = ps_a[0], p_a[0]
    plant_start(ps, kin_a[0], p, pushes, noise, q0, eta0, p.d.z0)
    measure_faults(ps, p.inject, 0.0)


@entry
def plant_tick(ps_a, kin_a, p_a, pushes, noise, u, tau, thr_u, t_next):
    """:func:`uvms.kernels.plant.plant_step` with joint rates u (n,), the vehicle's control
    tau (6,) (v) and thruster commands thr_u (8,)."""
    plant_step(ps_a[0], kin_a[0], p_a[0], pushes, noise, u, tau, thr_u, t_next)
    measure_faults(ps_a[0], p_a[0].inject, t_next)


@entry
def plant_tick_held(ps_a, kin_a, p_a, pushes, noise, u, tau, thr_u, t_next):
    """:func:`uvms.kernels.plant.plant_step` as :func:`plant_tick`, the measurements the
    controllers read left to :func:`plant_measurements` when one reads them (as the loop
    takes them at its controller ticks only; the runtime's plant node, when it publishes)."""
    plant_step(ps_a[0], kin_a[0], p_a[0], pushes, noise, u, tau, thr_u, t_next)


@entry
def plant_tick_commanded(ps_a, kin_a, p_a, pushes, noise, u, nu, t_next):
    """:func:`uvms.kernels.plant.plant_step_commanded`: one plant step with the Nomad
    following the commanded body velocity nu (3,) (v)."""
    plant_step_commanded(ps_a[0], kin_a[0], p_a[0], pushes, noise, u, nu, t_next)


@entry
def plant_measurements(ps_a, p_a, t):
    """:func:`uvms.kernels.inject.measure_faults`: what the controllers read at time t (s),
    with the scenario's injected faults (the runtime's plant node, when it publishes)."""
    measure_faults(ps_a[0], p_a[0].inject, t)


def _planar(x_w: np.ndarray, R: np.ndarray) -> np.ndarray:
    """(x, y, heading of D.1) (3,) of a pose x_w (3,), R_wv (9,) row-major."""
    return np.array([x_w[0], x_w[1], np.arctan2(R[4], R[1])])


class PlantState:
    """The plant's state: ``ps`` the :class:`uvms.kernels.plant.PlantState` record and
    ``kin`` the kinematics at its pose (structured arrays of one element). Read by name
    (SI units, world frame unless named): q, q_dot (n,) rad, rad/s; eta, eta_dot (3,) the
    planar pose (the Nomad's) and world velocity; x_w (3,), R_wv (3, 3) the vehicle's pose; nu (6,)
    its body velocity [u, v, w; p, q, r] (v); reading_wrench (6,)
    the sensor's reading [f; m] (wrist frame p), reading_saturated (6,) bool; tau_E6 (6,) the
    reading carried to v (4.51), tau_E (3,) its planar part (f_x, f_y, m_z); x_rigid_w,
    x_tip_w (3,) the rigid tool point and the deformed tip; delta the penetration (m);
    push_w (3,) the push on the tool (N); joint_limited: a joint hit a limit this step.
    What the controllers read, with the scenario's injected faults: meas_wrench (6,),
    meas_saturated (6,) bool, sample_count, sample_t (s), meas_q (n,), meas_eta (3,) the planar
    pose (x, y, the heading of D.1 in (-pi, pi]), meas_eta_dot (3,) (x_dot, y_dot, yaw rate),
    the full pose meas_x_w (3,) m, meas_R_wv (9,) row-major, meas_v_w (3,) m/s, meas_omega_w
    (3,) rad/s (w), nav_t (s); without faults they are the clean values.
    """

    __slots__ = ("ps", "kin")

    def __init__(self, ps: np.ndarray, kin: np.ndarray) -> None:
        self.ps, self.kin = ps, kin

    def copy(self) -> PlantState:
        return PlantState(self.ps.copy(), self.kin.copy())

    def _f(self, name: str) -> np.ndarray:
        return np.array(self.ps[0][name])

    q = property(lambda self: self._f("q"))
    q_dot = property(lambda self: self._f("q_dot"))
    eta = property(lambda self: self._f("eta"))
    eta_dot = property(lambda self: self._f("eta_dot"))
    nu = property(lambda self: self._f("nu"))
    tau_E6 = property(lambda self: self._f("tau_e6"))
    tau_E = property(lambda self: self._f("tau_e6")[[0, 1, 5]])
    x_rigid_w = property(lambda self: self._f("x_rigid_w"))
    x_tip_w = property(lambda self: self._f("x_tip_w"))
    push_w = property(lambda self: self._f("push_w"))
    delta = property(lambda self: float(self.ps[0]["delta"]))
    joint_limited = property(lambda self: bool(self.ps[0]["joint_limited"]))
    reading_wrench = property(lambda self: np.array(self.ps[0]["sensor"]["out"]))
    reading_saturated = property(lambda self: np.array(self.ps[0]["sensor"]["saturated"]) != 0.0)
    # what the controllers read, with the injected faults (uvms.kernels.inject)
    meas_wrench = property(lambda self: self._f("w_meas"))
    meas_saturated = property(lambda self: self._f("sat_meas") != 0.0)
    sample_count = property(lambda self: int(self.ps[0]["count_meas"]))
    sample_t = property(lambda self: float(self.ps[0]["t_sample_meas"]))
    meas_q = property(lambda self: self._f("q_meas"))
    x_w = property(lambda self: self._f("x_w"))
    R_wv = property(lambda self: self._f("R_wv").reshape(3, 3))
    meas_eta = property(lambda self: _planar(self.ps[0]["x_w_meas"], self.ps[0]["R_wv_meas"]))
    meas_eta_dot = property(
        lambda self: np.array([*self.ps[0]["v_w_meas"][:2], self.ps[0]["omega_w_meas"][2]])
    )
    nav_t = property(lambda self: float(self.ps[0]["nav_t"]))
    meas_x_w = property(lambda self: self._f("x_w_meas"))
    meas_R_wv = property(lambda self: self._f("R_wv_meas"))  # (9,) row-major
    meas_v_w = property(lambda self: self._f("v_w_meas"))
    meas_omega_w = property(lambda self: self._f("omega_w_meas"))


class Plant:
    """The ZENOM's physics for Python callers, from a run's parameters.

    params: what :func:`uvms.sim.params.build_params` returns for a scenario (the parameter
    record, the pushes, the sensor's noise table); build one with
    :func:`uvms.sim.params.build_plant`. ``dt`` is the plant period (s), ``n`` the joints.
    """

    def __init__(self, params) -> None:
        self.p = one(params.p)
        self.pushes = params.pushes
        self.noise = params.noise
        self.dt = float(params.p.d.dt)
        self.n = int(params.p.d.q0.shape[0])
        self._ps0 = one(init_plant_state(self.n))
        self._kin0 = one(kin_kernels.init_kinematics())
        self._kin_dtype = records.dtype_of(kin_kernels.Kinematics())

    def initial_state(self, q0: np.ndarray, eta0: np.ndarray) -> PlantState:
        """At rest at q0 (n,) rad and eta0 (3,) (m, m, rad), sensor settled on the contact."""
        st = PlantState(self._ps0.copy(), self._kin0.copy())
        q0, eta0 = np.ascontiguousarray(q0, dtype=float), np.ascontiguousarray(eta0, dtype=float)
        plant_init(st.ps, st.kin, self.p, self.pushes, self.noise, q0, eta0)
        return st

    def step(
        self, st: PlantState, u: np.ndarray, tau: np.ndarray, t_next: float,
        thr_u: np.ndarray | None = None,
    ) -> PlantState:  # fmt: skip
        """The state after dt, at time ``t_next`` (s), with joint command u (n,) rad/s and the
        vehicle's control tau (N, N m, frame v): (3,) (X, Y, N) of a planar vehicle or (6,)
        [X, Y, Z; K, M, N]; thr_u (8,) the thrusters' commands in [-1, 1] (``rov.actuation =
        "thrusters"``; default zero). ``st`` is not changed."""
        tau = np.asarray(tau, dtype=float)
        if tau.shape == (3,):
            tau = np.array([tau[0], tau[1], 0.0, 0.0, 0.0, tau[2]])
        thr = np.zeros(N_THRUSTERS) if thr_u is None else np.asarray(thr_u, dtype=float)
        new = st.copy()
        plant_tick(new.ps, new.kin, self.p, self.pushes, self.noise,
                   np.ascontiguousarray(u, dtype=float), np.ascontiguousarray(tau),
                   np.ascontiguousarray(thr), float(t_next))  # fmt: skip
        return new

    def step_commanded(
        self, st: PlantState, u: np.ndarray, nu: np.ndarray, t_next: float
    ) -> PlantState:
        """:meth:`step` with the Nomad following the commanded body velocity nu (3,) in v
        (m/s, m/s, rad/s) instead of the ROV model (the runtime's plant); ``st`` unchanged."""
        new = st.copy()
        plant_tick_commanded(new.ps, new.kin, self.p, self.pushes, self.noise,
                             np.ascontiguousarray(u, dtype=float),
                             np.ascontiguousarray(nu, dtype=float), float(t_next))  # fmt: skip
        plant_measurements(new.ps, self.p, float(t_next))
        return new
