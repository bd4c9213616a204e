"""The vehicle controller of the lower computer (sections 4.3, 6.4.3, 6.6), every 140 ms, on the
kernels.

:class:`VehicleController` is a thin wrapper: it builds the kernels' parameter record once
(:func:`uvms.control.params.controller_params`: the spec, the mounting and the preferred
posture's numbers w*, R_be*, x_e_b* of (4.50), (6.3)) and each :meth:`step` copies the state,
computes the kinematics at the joints once and calls :func:`uvms.kernels.vehicle.vehicle_step`
(through :mod:`uvms.control.ticks`), where the laws are written: the reference (4.48)-(4.50)
from the tool task and q*, unwrapped in time; the hysteresis (6.5); the force alignment
(4.51)-(4.57) with its filter H(s) = 1/(1+Ts) (6.6); the PID (6.7) on the error in v (4.59).

On mu (the kernel's choice): (4.52) adds the force's angle in the vehicle frame, ``v_phi_f``,
to phi*. As the vehicle turns towards a force fixed in w, v_phi_f shrinks by the same angle,
and the loop would settle half-way; here mu is the angle of the force's source in w relative
to phi*, ``mu = wrap(phi + v_phi_f - phi*)``, which equals (4.52) at the instant the force
appears and settles with the vehicle facing the force, as the thesis intends.

State is explicit: ``state = ctl.init_state()``, ``state, out = ctl.step(state, inputs)``.
The arm: the Zebra-Zero (closed form) or a six-joint URDF chain; another is a ValueError.
"""

from __future__ import annotations

import numpy as np

from uvms.arms.base import Arm
from uvms.control import ticks
from uvms.control.arm import kernel_unsupported
from uvms.control.params import controller_params
from uvms.control.vehicle_io import VehicleInputs, VehicleOutput, heading_of
from uvms.frames import Mounting
from uvms.kernels import kinematics as kin_kernels
from uvms.kernels import records
from uvms.kernels.reaction import tau_e
from uvms.kernels.vehicle import init_vehicle_state
from uvms.scenarios.schema import VehicleSpec

__all__ = ["VehicleInputs", "VehicleOutput", "VehicleController", "heading_of"]


class VehicleController:
    """Coordinated vehicle control (4.48)-(4.59), (6.5), (6.7).

    arm, mounting: the arm and T_vb (D.2). spec: gains and options. q_star: (n,) preferred
    posture (rad, 6.4 or the optimum). ``state = init_state()``, then ``state, out =
    step(state, inputs)`` every period. ``w_star``: |det J_p(q*)| (m^3).
    """

    def __init__(self, arm: Arm, mounting: Mounting, spec: VehicleSpec, q_star: np.ndarray) -> None:
        self.arm, self.mounting, self.spec = arm, mounting, spec
        self.q_star = np.array(q_star, dtype=float)
        why = kernel_unsupported(arm, mounting, None)
        if why is not None:
            raise ValueError(why)
        self.p = records.one(
            controller_params(arm, mounting, vehicle_spec=spec, q_star=self.q_star)
        )
        self.w_star = float(self.p[0]["d"]["w_star"])
        self._kin_dtype = records.dtype_of(kin_kernels.Kinematics())

    def _kinematics(self, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        kin = np.zeros(1, self._kin_dtype)
        ticks.kinematics(kin, self.p, np.ascontiguousarray(q, dtype=float),
                         np.ascontiguousarray(eta, dtype=float))  # fmt: skip
        return kin

    def manipulability(self, q: np.ndarray) -> float:
        """|det J_p| of the arm joints at q (6.3): w of the wrist position Jacobian (m^3)."""
        return float(self._kinematics(q, np.zeros(3))[0]["w"])

    def init_state(self):
        """A new run's state: integrator, filter and heading unwrap reset; the hysteresis
        switch off (not moving) when hysteresis is on: a structured array of one element, the
        :class:`uvms.kernels.vehicle.VehicleState` record (fields by name)."""
        return records.one(init_vehicle_state(self.spec.hysteresis))

    def step(self, state, inp: VehicleInputs):
        """``(new_state, out)``: the control tau for this period (Eqs. 4.48-4.59, 6.5, 6.7);
        ``state`` is not changed."""
        new = state.copy()
        eta = np.ascontiguousarray(inp.eta, dtype=float)
        kin = self._kinematics(inp.q, eta)
        r = inp.ref
        ref = np.zeros(ticks.REF_SIZE)
        ref[0:3], ref[3:6], ref[6:15], ref[15:18] = r.x_w, r.x_dot_w, np.ravel(r.R_we), r.omega_w
        w = np.ascontiguousarray(inp.wrench_p, dtype=float)
        t_nav = (0.0, 0.0) if inp.t is None or inp.nav_t is None else (inp.nav_t, inp.t)
        ticks.vehicle_tick(new, self.p, kin, eta, w, ref, float(t_nav[0]), float(t_nav[1]))
        k = kin[0]
        f_v, _ = tau_e(kin_kernels.mat9(k["R_vp"]), kin_kernels.vec3(k["x_p_v"]),
                       tuple(float(x) for x in w))  # (4.51): the measured force in v  # fmt: skip
        v = new[0]
        out = VehicleOutput(np.array(v["tau"])[[0, 1, 5]], np.array(v["eta_ref"]), float(v["mu"]),
                            bool(v["moving"]), np.array(f_v), bool(v["nav_invalid"]),
                            bool(v["tau_limited"]))  # fmt: skip
        return new, out
