"""The arm node: the arm law every arm period (7 ms), on the plant's state, sending joint
velocity commands. It runs the kernels the simulator runs (:func:`uvms.kernels.arm.arm_step`
through :mod:`uvms.control.ticks`: one compiled call for the sample's health, the reference
and the kinematics, one for the law), on the same parameter record, with its state held by
the node.

Force samples are checked first (:func:`uvms.runtime.watchdog.check_force`): a sample that is
not finite, at the sensor's limit, or older than ``force_stale_periods`` periods (relative to
the joint state) raises FORCE_NAN, FORCE_SATURATED or FORCE_STALE and switches to a second
law whose selection is all-position (``dataclasses.replace`` on the ArmSpec, its own state):
the force axes then hold the tool point where it was when the fault came (gains of the
position axes), the other axes keep following the task. The position integrators are carried
over both ways (bumpless). After ``force_recover_periods`` good samples in a row the faults
clear and force control resumes. The sample's age is that of the sample itself (its
timestamp in WrenchStamped), and every tick the health kernel
(:func:`uvms.kernels.health.arm_health`, as in the simulator) judges its counter, timestamp
and flags: a hold longer than ``arm.sensor_hold_s`` is escalated to a protective stop
(ARM_SENSOR_STALE, ARM_SENSOR_FROZEN, ARM_SENSOR_SATURATED; non-finite frames to ARM_SENSOR
after ``arm.sensor_max_bad_frames``), and the force limit applies to every trusted channel
while held too.

A fault of the law (:class:`uvms.faults.Fault`, latched: u is zero) is raised as
``ARM_<NAME>`` (e.g. ARM_FORCE_LIMIT, ARM_COND_STOP) with the text of
:func:`uvms.faults.message`. An authenticated reset (FaultReset, code "" or that code) clears
it once its cause is gone: the law is run once, on a fresh state, on the newest state
received; if it stops again the fault stays (RESET_REFUSED noted), else the law goes on from
that fresh state (integrators zero) and the plant ramps its first command in.

With ``tool.tare_at_start`` the sensor is tared as the simulator tares it
(:func:`uvms.kernels.loop.start_controllers`): on the first computed state whose force
sample passes the checks (at t = 0 when it is good), before the first law call, the reading
less the tool's wrench at the wrist orientation then is the offset (``ticks.tare_tick``),
in both laws' states and kept across a reset; later ticks do no more work for it.

A JointState with its io_fault flag (the plant's arm driver failed, ARM_IO_FAULT) is not
computed on: the node sends zero and logs a row with zero command.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from uvms.control import ticks
from uvms.faults import Fault, message
from uvms.kernels import records
from uvms.kernels.arm import init_arm_state
from uvms.kernels.kinematics import Kinematics
from uvms.runtime.controller_node import ControllerNode
from uvms.runtime.messages import JointVelocityCommand
from uvms.runtime.recorder import RowWriter
from uvms.runtime.watchdog import check_force
from uvms.scenarios.schema import Gains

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
        n = setup.arm.n
        self.p = records.one(setup.params.p)  # the run's parameters, as the simulator's
        self.hold_p = self.p.copy()
        self.hold_p[0]["arm"] = records.record(hold_spec(s.arm))
        self.st = records.one(init_arm_state(n))  # the law's state (force control)
        self.hold_st = records.one(init_arm_state(n))  # the all-position law's state
        self.kin = records.one(records.record(Kinematics()))  # this tick's kinematics
        self.ref = np.zeros(ticks.REF_SIZE)
        self.res = np.zeros(ticks.ARM_OUT_SIZE)
        self.R_wr_out = np.zeros(9)
        self.zero_w = np.zeros(6)
        self.zero3 = np.zeros(3)
        self.surface_frame = setup.surface is not None and s.arm.frame == "surface"
        self.force_axes = np.array(s.arm.selection) > 0.5
        self.sat_limits = [math.inf if v == 0 else float(v) for v in s.sensor.saturation]
        self.sat_flags = np.zeros(6)
        self.eta_good = np.asarray(setup.eta0, dtype=float)
        self.holding = False
        self.good_streak = 0
        self.x_hold_w = None
        self.R_wr = None
        self.rows = None if out_dir is None else RowWriter(out_dir, "rows", ARM_COLUMNS)
        self.u = np.zeros(n)
        self.last_in = None  # the newest law inputs (for the check of a reset)
        self.tare_due = bool(s.tool.tare_at_start)  # tare on the first good sample
        self._warm = (self.st.copy(), self.kin.copy(), self.ref.copy(), self.res.copy(),
                      self.R_wr_out.copy())  # scratch for prewarm  # fmt: skip
        self._warm_up()

    def _warm_up(self) -> None:
        """Load the compiled entry points now (from numba's cache, tens of ms each the first
        time), on scratch copies, so the first tick of the run does not wait for them."""
        st, kin, q = self.st.copy(), self.kin.copy(), np.ascontiguousarray(self.setup.q0)
        ticks.reference_at(self.p, 0.0, self.ref.copy())
        ticks.kinematics(kin, self.p, q, np.zeros(3))
        ticks.arm_tick(st, self.p, kin, q, np.zeros(3), np.zeros(6), self.ref.copy(),
                       np.zeros(3), False, self.res.copy(), self.R_wr_out.copy())  # fmt: skip
        ticks.arm_inputs(st, self.p, kin, q, np.zeros(3), np.zeros(6), np.zeros(6), 0.0, 0.0,
                         0.0, self.ref.copy())  # fmt: skip
        ticks.tare_tick(st, self.p, kin, np.zeros(6))

    def prewarm(self) -> None:
        """The tick's kernels once on scratch copies of the state and the newest inputs, just
        before the next state is due: after a period asleep while other processes ran, the
        code and data are out of the caches, and the real tick would pay for it (measured
        in one process: compute p50 14 us hot, 45 us after a 7 ms sleep, 28 us after the
        sleep and this)."""
        if self.last_in is None:
            return
        k, q, eta, eta_dot, w, normal, has_normal = self.last_in
        ws = self._warm
        ws[0][:] = self.st
        ws[1][:] = self.kin
        t_next = (k + self.setup.n_arm) * self.setup.dt
        ticks.arm_inputs(ws[0], self.p, ws[1], q, eta, w, self.sat_flags, 0.0, t_next, t_next,
                         ws[2])  # fmt: skip
        check_force(w.tolist(), 0, self.sat_limits, 0, 1)
        ticks.arm_tick(ws[0], self.p, ws[1], q, eta_dot, w, ws[2], normal, has_normal, ws[3],
                       ws[4])  # fmt: skip

    def _tare(self, w: np.ndarray) -> None:
        """The sensor's offset at this tick's pose (the reading w (6,) in p, N and N m, less
        the tool's wrench), as the simulator takes it at t = 0, into both laws' states."""
        ticks.tare_tick(self.st, self.p, self.kin, w)
        self.hold_st[0]["tare"] = self.st[0]["tare"]
        self.tare_due = False

    def _switch(self, to_hold: bool) -> None:
        """Carry the position integrators between the two laws' states (bumpless)."""
        a, b = (self.st, self.hold_st) if to_hold else (self.hold_st, self.st)
        ia, ib = a[0]["pid_x"]["integral"], b[0]["pid_x"]["integral"]
        keep = ~self.force_axes if not to_hold else np.ones(3, dtype=bool)
        integral = np.array(ib)
        integral[keep] = ia[keep]
        if to_hold:
            integral[self.force_axes] = 0.0
        b[0]["pid_x"]["integral"] = integral
        b[0]["pid_x"]["started"] = 0.0  # no derivative kick on the first step
        self.holding = to_hold

    def on_reset(self, msg) -> None:
        fault = Fault(int(self.st[0]["fault"]))
        code = f"ARM_{fault.name}"
        if not fault or msg.code not in ("", code) or self.last_in is None:
            return
        now = self.clock.now_ns()
        fresh = records.one(init_arm_state(self.setup.arm.n))
        fresh[0]["tare"] = self.st[0]["tare"]  # the sensor's offset stays
        k, q, eta, eta_dot, w, normal, has_normal = self.last_in
        kin, ref = self.kin.copy(), self.ref.copy()
        ticks.reference_at(self.p, k * self.setup.dt, ref)
        ticks.kinematics(kin, self.p, q, eta)
        trial = fresh.copy()
        ticks.arm_tick(trial, self.p, kin, q, eta_dot, w, ref, normal, has_normal,
                       self.res.copy(), self.R_wr_out.copy())  # fmt: skip
        again = Fault(int(trial[0]["fault"]))
        if again:
            why = message(again, self.t_s, float(trial[0]["fault_value"]),
                          arm=self.setup.scenario.arm)  # fmt: skip
            self.faults.note("RESET_REFUSED", f"{code} stays: {why}", self.t_s, now)
            return
        self.st = fresh
        self.faults.clear(code, "reset: the cause is gone", self.t_s, now)

    def compute(self, k: int, js, odom, wrench) -> None:
        if js.io_fault:  # the arm's driver failed (the plant raised ARM_IO_FAULT)
            self.u = np.zeros(self.setup.arm.n)
            self.send(JointVelocityCommand(self.u), k)
            if self.rows is not None:
                self.rows.set("tick", k)
                self.rows.set("u1", self.u)
                self.rows.commit()
            return
        t0 = self.compute_stats.start()  # the tick's compute: reference, checks and law
        s, st = self.setup.scenario, self.setup
        t = k * st.dt
        now = self.clock.now_ns()
        q = np.ascontiguousarray(js.position, dtype=float)
        eta = np.ascontiguousarray(odom[1].eta, dtype=float)
        eta_dot = np.ascontiguousarray(odom[1].eta_dot, dtype=float)
        t_nav = odom[1].t_nav if math.isfinite(odom[1].t_nav) else odom[0] * st.dt
        v = s.vehicle
        # checks on lists: plain Python is quicker than NumPy on 3 or 6 numbers
        if all(map(math.isfinite, eta.tolist())) \
                and t - t_nav <= v.nav_stale_periods * v.period_s + 1e-9:  # fmt: skip
            self.eta_good = eta
        else:  # invalid navigation: the last good pose; a NaN eta_dot makes the law hold
            eta, eta_dot = self.eta_good, np.full(3, np.nan)
        w = np.ascontiguousarray(wrench[1].wrench, dtype=float)
        wl, bits = w.tolist(), wrench[1].saturated
        t_sample = wrench[1].t_sample  # the sample's own time (the message's tick if unknown)
        t_sample = t_sample if math.isfinite(t_sample) else wrench[0] * st.dt
        sat = self.sat_flags
        sat[:] = [float((bits >> i) & 1 or abs(wl[i]) >= lim)
                  for i, lim in enumerate(self.sat_limits)]  # fmt: skip
        # the sample's health (uvms.kernels.health: hold, escalation, trusted channels), the
        # task and force references at t, the poses and Jacobians (once this tick)
        ref = self.ref
        ticks.arm_inputs(self.st, self.p, self.kin, q, eta, w, sat, float(wrench[1].count),
                         t_sample, t, ref)  # fmt: skip
        if self.st[0]["health"] == int(Fault.TIME_GAP):  # not one long step (health kernel)
            self.faults.note("TIME_GAP", "more than arm.max_gap_periods since the last state: "
                             "derivatives restarted, force axes held", t, now)  # fmt: skip
        self.hold_st[0]["trusted"] = self.st[0]["trusted"]
        f_d = float(ref[18])
        age = k - round(t_sample / st.dt)  # ticks since the sample was taken
        bad = check_force(wl, bits, self.sat_limits, age,
                          self.cfg.force_stale_periods * st.n_arm)  # fmt: skip
        if self.tare_due and bad is None:  # once: the start's tare (module docstring)
            self._tare(w)
        if bad is not None:
            self.good_streak = 0
            self.faults.raise_(bad, "force axes hold position", t, now)
            if not self.holding:
                self.x_hold_w = np.array(self.kin[0]["x_e_w"])  # the rigid tool point now
                self._switch(True)
        elif self.holding:
            self.good_streak += 1
            if self.good_streak >= self.cfg.force_recover_periods:
                for code in ("FORCE_NAN", "FORCE_SATURATED", "FORCE_STALE"):
                    self.faults.clear(code, "force samples good again", t, now)
                self._switch(False)
        normal, has_normal = self.zero3, False
        if self.surface_frame:  # the surface's outward normal near the rigid tool point
            surface, x_rigid = self.setup.surface, np.array(self.kin[0]["x_e_w"])
            normal, has_normal = surface.normal(surface.closest_point(x_rigid)), True
        if self.holding:  # the force axes of r hold the point where the fault came
            R = self.R_wr if self.R_wr is not None else np.eye(3)
            sigma = np.diag(self.force_axes.astype(float))
            x_ref = ref[0:3].copy()
            ref[0:3] = x_ref + R @ sigma @ R.T @ (self.x_hold_w - x_ref)
            ref[18] = ref[19] = 0.0
            law_st, law_p, w_law = self.hold_st, self.hold_p, w  # (the limit sees w)
        else:
            law_st, law_p, w_law = self.st, self.p, w
        ticks.arm_tick(law_st, law_p, self.kin, q, eta_dot, w_law, ref, normal, has_normal,
                       self.res, self.R_wr_out)  # fmt: skip
        u = law_st[0]["u"].copy()
        self.compute_stats.stop(t0)
        if not self.holding:  # fresh arrays each tick: kept by reference, no copy
            self.last_in = (k, q, eta, eta_dot, w, normal, has_normal)
        res = self.res
        self.R_wr = self.R_wr_out.reshape(3, 3).copy()
        code, f_st = int(law_st[0]["fault"]), law_st
        if not code and self.st[0]["fault"]:  # the health check escalated a hold
            code, f_st = int(self.st[0]["fault"]), self.st
            u = np.zeros_like(u)
        if code:  # the law's latched stop (force limit, sensor, singularity): u is zero
            fault = Fault(code)
            text = message(fault, t, float(f_st[0]["fault_value"]), arm=s.arm)
            self.faults.raise_(f"ARM_{fault.name}", text, t, now)
        if all(map(math.isfinite, u.tolist())):
            self.u = u
            self.send(JointVelocityCommand(u), k)
        else:  # never send it: the plant's watchdog stops the arm
            self.faults.raise_("ARM_NONFINITE", "the arm law gave a non-finite command", t, now)
        if self.rows is not None:
            R = self.rows
            R.set("tick", k)
            R.set("ee_ref_x", ref[0:3])
            R.set("force_ref_z", -f_d)
            R.set("ep_x", res[0:3])
            R.set("ef_z", res[3] if not self.holding else np.nan)
            R.set("ori_err", res[4])
            R.set("u1", u)
            R.set("dls_active", res[5])
            R.set("arm_limited", res[6])
            R.set("force_hold", float(self.holding))
            R.commit()

    def close_rows(self) -> None:
        if self.rows is not None:
            self.rows.close()
