"""The arm node: :class:`uvms.control.arm.ArmController` every arm period (7 ms), on the
plant's state, sending joint velocity commands.

Force samples are checked first (:func:`uvms.runtime.watchdog.check_force`): a sample that is
not finite, at the sensor's limit, or older than ``force_stale_periods`` periods (relative to
the joint state) raises FORCE_NAN, FORCE_SATURATED or FORCE_STALE and switches to a second
ArmController whose selection is all-position (``dataclasses.replace`` on the ArmSpec): the
force axes then hold the tool point where it was when the fault came (gains of the position
axes), the other axes keep following the task. The position integrators are carried over both
ways (bumpless). After ``force_recover_periods`` good samples in a row the faults clear and
force control resumes.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from uvms.control.arm import ArmInputs
from uvms.frames import pose_in_world
from uvms.runtime.controller_node import ControllerNode
from uvms.runtime.messages import JointVelocityCommand
from uvms.runtime.recorder import RowWriter
from uvms.runtime.watchdog import check_force
from uvms.scenarios.schema import Gains
from uvms.tasks import force_reference

__all__ = ["ArmNode", "ARM_COLUMNS", "hold_spec"]

ARM_COLUMNS = (
    "tick", "ee_ref_x", "ee_ref_y", "ee_ref_z", "force_ref_z", "ep_x", "ep_y", "ep_z", "ef_z",
    "ori_err", "u1", "u2", "u3", "u4", "u5", "u6", "dls_active", "arm_limited", "force_hold",
)  # fmt: skip


def hold_spec(spec):
    """The ArmSpec with every axis position-controlled: the force axes get the largest gains
    of the position axes (kp, ki, kd each)."""
    sel = np.array(spec.selection) > 0.5
    g = spec.position
    pos = ~sel

    def fill(v):  # noqa: E306
        v = np.array(v, dtype=float)
        v[sel] = max(v[pos]) if pos.any() else 0.0
        return tuple(v)

    return replace(spec, selection=(0.0, 0.0, 0.0),
                   position=Gains(fill(g.kp), fill(g.ki), fill(g.kd)))  # fmt: skip


class ArmNode(ControllerNode):
    name = "arm"
    peers = ("plant", "vehicle")

    def __init__(self, cfg, setup, transport, clock=None, out_dir=None) -> None:
        super().__init__(cfg, setup, transport, clock, out_dir)
        s = setup.scenario
        self.ctl = setup.arm_controller()
        self.hold_ctl = setup.arm_controller(hold_spec(s.arm))
        self.ctl.reset()
        self.hold_ctl.reset()
        self.force_axes = np.array(s.arm.selection) > 0.5
        self.sat_limits = np.array([math.inf if v == 0 else v for v in s.sensor.saturation])
        self.holding = False
        self.good_streak = 0
        self.x_hold_w = None
        self.R_wr = None
        self.rows = None if out_dir is None else RowWriter(out_dir, "rows", ARM_COLUMNS)
        self.u = np.zeros(setup.arm.n)

    def _switch(self, to_hold: bool) -> None:
        """Carry the position integrators between the two controllers (bumpless)."""
        a, b = (self.ctl, self.hold_ctl) if to_hold else (self.hold_ctl, self.ctl)
        integral = b.pid_x.integral.copy()
        keep = ~self.force_axes if not to_hold else np.ones(3, dtype=bool)
        integral[keep] = a.pid_x.integral[keep]
        if to_hold:
            integral[self.force_axes] = 0.0
        b.pid_x.reset(integral)
        self.holding = to_hold

    def compute(self, k: int, js, odom, wrench) -> None:
        s, st = self.setup.scenario, self.setup
        t = k * st.dt
        now = self.clock.now_ns()
        ref = st.task(t)
        f_d, f_d_dot = force_reference(s.task.force_n, s.task.force_ramp_s, t)
        q = js.position
        eta, eta_dot = odom[1].eta, odom[1].eta_dot
        w = wrench[1].wrench
        x_rigid = pose_in_world(st.arm.fk(q), eta, st.mounting)[:3, 3]
        bad = check_force(w, wrench[1].saturated, self.sat_limits, k - wrench[0],
                          self.cfg.force_stale_periods * st.n_arm)  # fmt: skip
        if bad is not None:
            self.good_streak = 0
            self.faults.raise_(bad, "force axes hold position", t, now)
            if not self.holding:
                self.x_hold_w = x_rigid
                self._switch(True)
        elif self.holding:
            self.good_streak += 1
            if self.good_streak >= self.cfg.force_recover_periods:
                for code in ("FORCE_NAN", "FORCE_SATURATED", "FORCE_STALE"):
                    self.faults.clear(code, "force samples good again", t, now)
                self._switch(False)
        normal = None
        if st.surface is not None and s.arm.frame == "surface":
            normal = st.surface.normal(st.surface.closest_point(x_rigid))
        if self.holding:
            R = self.R_wr if self.R_wr is not None else np.eye(3)
            sigma = np.diag(self.force_axes.astype(float))
            x_ref = ref.x_w + R @ sigma @ R.T @ (self.x_hold_w - ref.x_w)
            ref = ref._replace(x_w=x_ref)
            out = self.hold_ctl.step(ArmInputs(q, eta, eta_dot, np.zeros(6), ref, 0.0, 0.0,
                                               normal))  # fmt: skip
        else:
            out = self.ctl.step(ArmInputs(q, eta, eta_dot, w, ref, f_d, f_d_dot, normal))
        self.R_wr = out.R_wr
        if out.fault:  # the law's latched stop (force limit, sensor, singularity): u is zero
            kind = out.fault.split(":", 1)[0].upper().replace(" ", "_")
            self.faults.raise_(f"ARM_{kind}", out.fault, t, now)
        if np.all(np.isfinite(out.u)):
            self.u = out.u
            self.send(JointVelocityCommand(out.u), k)
        else:  # never send it: the plant's watchdog stops the arm
            self.faults.raise_("ARM_NONFINITE", "the arm law gave a non-finite command", t, now)
        if self.rows is not None:
            R = self.rows
            R.set("tick", k)
            R.set("ee_ref_x", ref.x_w)
            R.set("force_ref_z", -f_d)
            R.set("ep_x", out.e_x_r)
            R.set("ef_z", out.e_f_r[2] if not self.holding else np.nan)
            R.set("ori_err", out.ori_err)
            R.set("u1", out.u)
            R.set("dls_active", float(out.dls))
            R.set("arm_limited", float(out.limited))
            R.set("force_hold", float(self.holding))
            R.commit()

    def close_rows(self) -> None:
        if self.rows is not None:
            self.rows.close()
