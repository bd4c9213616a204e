"""The arm controller of the upper computer (chapters 4-6), every 7 ms, on the kernels.

:class:`ArmController` is a thin wrapper: it builds the kernels' parameter record from its
arguments once (:func:`uvms.control.params.controller_params`), and each :meth:`step` copies
the state, computes the tick's kinematics once (:func:`uvms.kernels.kinematics.kin_pose`,
:func:`~uvms.kernels.kinematics.kin_jacobians`) and calls
:func:`uvms.kernels.arm.arm_step_full` (through :mod:`uvms.control.ticks`), where the laws
are written: the hybrid position/force law (5.6), (6.1), (6.11) in the constraint frame
(wrist, world or surface), the decoupled law (4.32) with the open-loop wrist (6.4.1) or the
closed-loop orientation (4.43) (RPY or quaternion error), the coupled law (4.23), and the
protections (docs/safety.md): a non-finite sensor frame replaced by the last good one (a
fault after ``sensor_max_bad_frames`` in a row), the force limit, the slow-down above
``cond_slow`` and the stop at ``cond_stop``, a non-finite command, the speed and position
limits. A fault is latched in the state: from it on every command is zero, until a new state
(:meth:`ArmController.init_state`).

State is explicit: ``state = ctl.init_state()`` and ``state, out = ctl.step(state, inputs)``;
the state given is never changed. Faults are :class:`uvms.faults.Fault` values with the number
their message quotes (:func:`uvms.faults.message` renders it).

Every option of the ArmSpec runs on the kernels, for the Zebra-Zero (closed form) or a
six-joint serial chain from URDF (:mod:`uvms.kernels.chain`); another arm is a ValueError.

Sign of the force: the sensor's force on the tool is negative in compression; the force axis
of r points into the surface, so pressing f means ``f^d = (0, 0, -f)`` and, with the tip's
stiffness K, the force feed-forward velocity is ``-f_dot^d / K`` (docs/errata.md).
"""

from __future__ import annotations

import numpy as np

from uvms.arms.base import Arm
from uvms.arms.select import check_fits
from uvms.arms.urdf import UrdfArm
from uvms.arms.zebra_zero import ZebraZero
from uvms.control import ticks
from uvms.control.arm_io import ArmInputs, ArmOutput
from uvms.control.params import LOOP_JOINTS, controller_params
from uvms.faults import Fault
from uvms.frames import Mounting
from uvms.kernels import arm as arm_kernels
from uvms.kernels import kinematics as kin_kernels
from uvms.kernels import records
from uvms.scenarios.schema import ArmSpec, ToolSpec

__all__ = ["ArmInputs", "ArmOutput", "ArmController", "kernel_unsupported"]


def kernel_unsupported(arm: Arm, mounting: Mounting, spec: ArmSpec | None = None) -> str | None:
    """Why the kernels cannot run this controller (the arm or the mounting), or None."""
    if type(mounting) is not Mounting:
        return f"mounting: expected a uvms.frames.Mounting, got {type(mounting).__name__}"
    if not isinstance(arm, ZebraZero | UrdfArm) or arm.n != LOOP_JOINTS:
        return (f"arm: the kernels take the Zebra-Zero or a {LOOP_JOINTS}-joint URDF chain, "
                f"got {type(arm).__name__} with {arm.n} joints")  # fmt: skip
    return None


class ArmController:
    """Decoupled (4.32)+(4.43) or coupled (4.23) kinematic control with hybrid force (6.11).

    arm: the arm (for ``law = "decoupled"`` with ``orientation = "open_loop"`` it needs a
    ``wrist_ik`` method, as the Zebra-Zero has). mounting: T_vb (D.2). spec: the gains and
    options (:class:`uvms.scenarios.ArmSpec`). tip_stiffness: K of the compliant tip (N/m),
    for the force feed-forward. tool: the tool's mass, centre of mass and displaced volume
    (:class:`uvms.scenarios.schema.ToolSpec`), removed from the reading at each wrist
    orientation, with the offset of :meth:`tare`. ``state = init_state()``, then
    ``state, out = step(state, inputs)`` every period.
    """

    def __init__(self, arm: Arm, mounting: Mounting, spec: ArmSpec, tip_stiffness: float,
                 tool: ToolSpec | None = None) -> None:  # fmt: skip
        if spec.law == "decoupled" and arm.n != 6:
            raise ValueError(f"arm.law: the decoupled law needs a 6-joint arm, got {arm.n}")
        if spec.orientation == "open_loop" and not hasattr(arm, "wrist_ik"):
            raise ValueError('arm.orientation: "open_loop" needs an arm with wrist_ik')
        if len(spec.qd_max_deg_s) not in (1, arm.n):
            raise ValueError(
                f"arm.qd_max_deg_s: expected 1 or {arm.n} speeds, got {len(spec.qd_max_deg_s)}"
            )
        why = kernel_unsupported(arm, mounting, spec)
        if why is not None:
            raise ValueError(why)
        if isinstance(arm, UrdfArm):
            check_fits(spec, arm)  # the law and orientation the chain allows (named errors)
        self.arm, self.mounting, self.spec = arm, mounting, spec
        self.K = float(tip_stiffness)
        self._kin_dtype = records.dtype_of(kin_kernels.Kinematics())
        self.p = records.one(
            controller_params(arm, mounting, arm_spec=spec, tip_stiffness=tip_stiffness,
                              tool=tool)  # fmt: skip
        )

    # -- state ----------------------------------------------------------------------------
    def init_state(self):
        """A new run's state: zero command, integrators zero, no fault, no held frame.

        For the kernels' options, a structured array of one element, the
        :class:`uvms.kernels.arm.ArmState` record (fields by name: ``state["u"][0]``,
        ``state["fault"][0]``)."""
        return records.one(arm_kernels.init_arm_state(self.arm.n))

    def kinematics(self, q: np.ndarray, eta: np.ndarray):
        """The tick's :class:`uvms.kernels.kinematics.Kinematics` at joints q (6,) rad and
        vehicle pose eta (3,) (m, m, rad), computed once (poses and Jacobians): a structured
        array of one element (``kin["x_e_w"][0]`` the rigid tool point, world frame); pass it
        to :meth:`step`."""
        kin = np.zeros(1, self._kin_dtype)
        ticks.kinematics(kin, self.p, np.ascontiguousarray(q, dtype=float),
                         np.ascontiguousarray(eta, dtype=float))  # fmt: skip
        return kin

    # -- the sensor's tare and the tool's load (uvms.kernels.tool) -------------------------
    def tare(self, state, wrench_p: np.ndarray, q: np.ndarray, eta: np.ndarray):
        """A new state whose sensor offset is the reading ``wrench_p`` (6,) [f; m] (p) taken
        at the known pose q (6,), eta (3,), where only the tool loads the sensor, less the
        tool's weight and buoyancy there; ``state`` is not changed."""
        new = state.copy()
        kin = self.kinematics(q, eta)
        ticks.tare_tick(new, self.p, kin, np.ascontiguousarray(wrench_p, dtype=float))
        return new

    def contact_wrench(self, state, wrench_p: np.ndarray, q: np.ndarray, eta: np.ndarray):
        """(6,) what the law sees of the reading ``wrench_p`` at q, eta: less the tool's
        weight and buoyancy at this wrist orientation and the tare offset of ``state``."""
        out = np.empty(6)
        ticks.contact_wrench_tick(state, self.p, self.kinematics(q, eta),
                                  np.ascontiguousarray(wrench_p, dtype=float), out)  # fmt: skip
        return out

    # -- the law --------------------------------------------------------------------------
    def step(self, state, inp: ArmInputs, kin=None):
        """``(new_state, out)``: the joint velocity command for this tick (Eqs. 4.31, 4.32,
        4.43, 6.1, 6.11, 4.23) and the new state; ``state`` is not changed. kin: this tick's
        :meth:`kinematics` at ``inp.q``, ``inp.eta`` when the caller has it (else computed)."""
        new = state.copy()
        q = np.ascontiguousarray(inp.q, dtype=float)
        if kin is None:
            kin = self.kinematics(q, inp.eta)
        r = inp.ref
        ref = np.empty(ticks.REF_SIZE)
        ref[0:3], ref[3:6], ref[6:15] = r.x_w, r.x_dot_w, np.ravel(r.R_we)
        ref[15:18], ref[18], ref[19] = r.omega_w, inp.f_d, inp.f_d_dot
        w = np.asarray(inp.wrench_p, dtype=float)
        if w.shape != (6,):
            w = np.full(6, np.nan)  # not a frame: the gate holds the last good one
        res, R_wr = np.empty(ticks.ARM_OUT_SIZE), np.empty(9)
        if inp.t is None:
            new[0]["hold"] = 0.0  # no health data: only this tick's navigation decides
        else:  # the sample's own counter, timestamp and flags (uvms.kernels.health)
            sat = np.zeros(6) if inp.saturated is None else np.asarray(inp.saturated, float)
            t_s = float(inp.t if inp.sample_t is None else inp.sample_t)
            ticks.health_tick(new, self.p, np.ascontiguousarray(w), np.ascontiguousarray(sat),
                              float(inp.sample_count), t_s, float(inp.t))  # fmt: skip
        has_normal = inp.surface_normal_w is not None
        normal = np.zeros(3) if not has_normal else np.asarray(inp.surface_normal_w, float)
        ticks.arm_tick(new, self.p, kin, q, np.ascontiguousarray(inp.eta_dot, dtype=float),
                       np.ascontiguousarray(w), ref, np.ascontiguousarray(normal), has_normal,
                       res, R_wr)  # fmt: skip
        k, st = kin[0], new[0]
        out = ArmOutput(
            np.array(st["u"]), res[0:3].copy(), np.array([np.nan, np.nan, res[3]]),
            R_wr.reshape(3, 3), np.array(k["x_e_w"]), np.array(k["R_wp"]).reshape(3, 3),
            float(res[4]), bool(res[5]), bool(res[6]), Fault(int(st["fault"])),
            float(res[7]), float(res[8]), bool(st["held"]), float(st["fault_value"]),
            bool(st["hold"]), Fault(int(st["health"])), bool(st["qdd_limited"]),
        )  # fmt: skip
        return new, out
