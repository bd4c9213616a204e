"""The arm node: the arm law every arm period (7 ms), on the plant's state, sending joint
velocity commands. Each tick is one compiled call, :func:`uvms.control.ticks.arm_node_tick`:
the arm part of the simulator's :func:`uvms.kernels.loop.controller_tick`, kernel for kernel
and in its order, on the same parameter record, with the states held by the node (ArmState,
ContactState, and a VehicleState for the navigation verdict). So every decision on the
measurements is the kernels':

- the sample's health (:func:`uvms.kernels.health.arm_health`): stale (older than
  ``arm.sensor_stale_periods`` periods, by its own timestamp), frozen, saturated (for more
  than ``arm.sensor_saturated_samples`` ticks), not finite, a time gap; the hold it puts the
  force axes in (``ArmState.hold``: the force PID not stepped, its integrator frozen, no force
  feed-forward, :func:`uvms.kernels.arm.hybrid_law`), its end after
  ``arm.sensor_recover_samples`` good new samples, its escalation to a protective stop after
  ``arm.sensor_hold_s``;
- the frame gate, the force limit on the trusted channels and the latch
  (:func:`uvms.kernels.arm.arm_step_full`);
- the navigation: the force axes hold while the vehicle controller's kernels
  (:func:`uvms.kernels.vehicle.nav_check`, ``vehicle_step``) find the navigation invalid at a
  vehicle tick, as ``controller_tick`` reads ``st.veh.nav_invalid``;
- the contact coordination (``arm.coordination = "contact"``, docs/contact.md):
  :func:`uvms.kernels.contact_state.coordinate` each tick on the node's ContactState; its
  reference for the vehicle goes out each tick as a
  :class:`~uvms.runtime.messages.ContactReference`.

What the node adds is transport only: the flags of WrenchStamped unpacked per channel; a
sample's or a pose's time that the message does not carry taken as the message's tick; a pose
that is not finite replaced, for the kinematics only, by the last finite one (the verdict on
it is the kernels'); a command that is not finite never sent (ARM_NONFINITE).

What the kernels decide is reported: a hold as FORCE_NAN, FORCE_STALE, FORCE_FROZEN or
FORCE_SATURATED (the health kernel's reason, :data:`HOLD_CODES`; cleared when the hold
ends), a time gap noted as TIME_GAP, and a latched fault of the law
(:class:`uvms.faults.Fault`, u zero) as ``ARM_<NAME>`` (e.g. ARM_FORCE_LIMIT,
ARM_SENSOR_STALE, ARM_NO_CONTACT) with the text of :func:`uvms.faults.message`. An
authenticated reset (FaultReset, code "" or that code) clears it once its cause is gone: the
tick is run once on fresh states (the arm's, its tare kept; the contact coordination started
anew) on the newest state received; if it stops again the fault stays (RESET_REFUSED noted),
else the node goes on from those fresh states and the plant ramps its first command in.

The controllers' start (:func:`uvms.kernels.loop.start_controllers`) is taken in the first
tick: with ``tool.tare_at_start`` on the first sample the health kernel finds good (t = 0
unless that sample is bad), the tare at the pose then (:func:`uvms.kernels.tool.tare`), then
the contact coordination's start; later ticks do no more work for it.

A JointState with its io_fault flag (the plant's arm driver failed, ARM_IO_FAULT) is not
computed on: the node sends zero and logs a row with zero command.
"""

from __future__ import annotations

import math

import numpy as np

from uvms.control import ticks
from uvms.faults import Fault, message
from uvms.kernels import records
from uvms.kernels.arm import init_arm_state
from uvms.kernels.contact_state import init_contact_state
from uvms.kernels.kinematics import Kinematics
from uvms.kernels.vehicle import init_vehicle_state
from uvms.runtime.controller_node import ControllerNode
from uvms.runtime.faults import FAULT_CODES
from uvms.runtime.messages import ContactReference, JointVelocityCommand, Odometry
from uvms.runtime.recorder import RowWriter, six_joints

__all__ = ["ArmNode", "ARM_COLUMNS", "HOLD_CODES"]

ARM_COLUMNS = (
    "tick", "ee_ref_x", "ee_ref_y", "ee_ref_z", "force_ref_z", "ep_x", "ep_y", "ep_z", "ef_z",
    "ori_err", "u1", "u2", "u3", "u4", "u5", "u6", "dls_active", "arm_limited", "force_hold",
    "sensor_health", "wrench_held", "arm_cond", "speed_scale", "qdd_limited", "contact_state",
    "normal_est_x", "normal_est_y", "normal_est_z", "normal_est_std", "surface_curvature",
)  # fmt: skip

# the runtime's name of a hold, by the health kernel's reason (ArmState.health)
HOLD_CODES = {
    int(Fault.SENSOR): "FORCE_NAN",
    int(Fault.SENSOR_STALE): "FORCE_STALE",
    int(Fault.SENSOR_FROZEN): "FORCE_FROZEN",
    int(Fault.SENSOR_SATURATED): "FORCE_SATURATED",
}
_GAP = int(Fault.TIME_GAP)
_SAT = 11  # the saturation flags' place in a tick's inputs (ArmNode._tick)
_CONTACT = "contact"


class ArmNode(ControllerNode):
    name = "arm"
    peers = ("plant", "vehicle")

    def __init__(self, cfg, setup, transport, clock=None, out_dir=None) -> None:
        super().__init__(cfg, setup, transport, clock, out_dir)
        s = setup.scenario
        n = setup.arm.n
        self.p = records.one(setup.params.p)  # the run's parameters, as the simulator's
        self.st = records.one(init_arm_state(n))  # the law's state
        self.con = records.one(init_contact_state())  # the contact coordination's
        self.vst = records.one(init_vehicle_state(s.vehicle.hysteresis))  # the nav verdict's
        self.kin = records.one(records.record(Kinematics()))  # this tick's kinematics
        self.ref = np.zeros(ticks.REF_SIZE)
        self.res = np.zeros(ticks.ARM_OUT_SIZE)
        self.ref_named = ticks.named(self.ref, ticks.REF)  # views: fields by name
        self.res_named = ticks.named(self.res, ticks.ARM_OUT)
        self.R_wr_out = np.zeros(9)
        self.sat = np.zeros(6)
        self.contact = s.arm.coordination == _CONTACT
        odom0 = Odometry(setup.eta0, np.zeros(3))  # the start pose (its level, planar part)
        self.x_pose, self.R_pose = odom0.x_w.copy(), odom0.R_wv.copy()  # the last finite pose
        self.x_pose[2] = setup.params.p.d.z0
        self.last_veh_tick = -1
        self.start_due = True  # the controllers' start, in the first tick that can take it
        self.tare_due = bool(s.tool.tare_at_start)  # ... on a good sample
        self.rows = None if out_dir is None else RowWriter(out_dir, "rows", ARM_COLUMNS)
        self.u = np.zeros(n)
        self.last_in = None  # the newest tick's inputs (for prewarm and the check of a reset)
        self._warm = (self.st.copy(), self.con.copy(), self.vst.copy(), self.kin.copy(),
                      self.ref.copy(), self.res.copy(), self.R_wr_out.copy())  # fmt: skip
        self._warm_up()

    @property
    def holding(self) -> bool:
        """Whether the force axes hold (the health kernel's ``ArmState.hold``)."""
        return bool(self.st[0]["hold"])

    def _tick(self, states, inputs, veh_tick, start_due, tare_due) -> bool:
        """:func:`uvms.control.ticks.arm_node_tick` on ``states`` (arm, contact, vehicle,
        kinematics, ref, out, R_wr) with ``inputs`` (as :attr:`last_in` holds them)."""
        st, con, vst, kin, ref, res, R_wr = states
        _, t, q, x_pose, R_pose, x_meas, R_meas, v_w, omega_w, nav_t, w, sat, count, t_sample = (
            inputs
        )
        return ticks.arm_node_tick(st, con, vst, self.p, kin, q, x_pose, R_pose, x_meas, R_meas,
                                   v_w, omega_w, nav_t, w, sat, count, t_sample, t, veh_tick,
                                   start_due, tare_due, ref, res, R_wr)  # fmt: skip

    def _warm_up(self) -> None:
        """Load the compiled entry point now (from numba's cache, tens of ms the first time),
        on scratch copies and with the argument types of a tick, so that the first tick of
        the run does not wait for it."""
        q, z3 = np.ascontiguousarray(self.setup.q0, dtype=float), np.zeros(3)
        inputs = (0, 0.0, q, self.x_pose.copy(), self.R_pose.copy(), z3, self.R_pose.copy(),
                  z3.copy(), z3.copy(), 0.0, np.zeros(6), np.zeros(6), 0.0, 0.0)  # fmt: skip
        self._tick(self._scratch(), inputs, True, True, True)

    def _scratch(self) -> tuple:
        """Scratch copies of the node's states (the prewarm's; nothing of the run changes)."""
        ws = self._warm
        for a, b in zip(ws, (self.st, self.con, self.vst, self.kin, self.ref, self.res,
                             self.R_wr_out), strict=True):  # fmt: skip
            a[:] = b
        return ws

    def prewarm(self) -> None:
        """The tick's kernels once on scratch copies of the states and the newest inputs, just
        before the next state is due: after a period asleep while other processes ran, the
        code and data are out of the caches, and the real tick would pay for it (measured
        in one process: compute p50 14 us hot, 45 us after a 7 ms sleep, 28 us after the
        sleep and this)."""
        if self.last_in is None:
            return
        k, *rest = self.last_in
        t_next = (k + self.setup.n_arm) * self.setup.dt
        rest[0] = rest[-1] = t_next  # the tick's time, a fresh sample's
        self._tick(self._scratch(), (k, *rest), False, False, False)

    def on_reset(self, msg) -> None:
        fault = Fault(int(self.st[0]["fault"]))
        code = f"ARM_{fault.name}"
        if not fault or msg.code not in ("", code) or self.last_in is None:
            return
        now = self.clock.now_ns()
        fresh = records.one(init_arm_state(self.setup.arm.n))
        fresh[0]["tare"] = self.st[0]["tare"]  # the sensor's offset stays
        fresh_con = records.one(init_contact_state())
        trial = (fresh.copy(), fresh_con.copy(), self.vst.copy(), self.kin.copy(),
                 self.ref.copy(), self.res.copy(), self.R_wr_out.copy())  # fmt: skip
        self._tick(trial, self.last_in, False, True, False)
        again = Fault(int(trial[0][0]["fault"]))
        if again:
            why = message(again, self.t_s, float(trial[0][0]["fault_value"]),
                          arm=self.setup.scenario.arm)  # fmt: skip
            self.faults.note("RESET_REFUSED", f"{code} stays: {why}", self.t_s, now)
            return
        self.st, self.con = fresh, fresh_con
        self.start_due = True  # the contact coordination starts again at the next state
        self.faults.clear(code, "reset: the cause is gone", self.t_s, now)

    def compute(self, k: int, js, odom, wrench) -> None:
        if js.io_fault:  # the arm's driver failed (the plant raised ARM_IO_FAULT)
            self.u = np.zeros(self.setup.arm.n)
            self.send(JointVelocityCommand(self.u), k)
            if self.rows is not None:
                self.rows.set("tick", k)
                self.rows.set("u1", six_joints(self.u))
                self.rows.commit()
            return
        t0 = self.compute_stats.start()  # the tick's compute: the one call of the kernels
        st = self.setup
        t = k * st.dt
        q = np.ascontiguousarray(js.position, dtype=float)
        nav, ws = odom[1], wrench[1]
        x_meas = np.ascontiguousarray(nav.x_w, dtype=float)
        R_meas = np.ascontiguousarray(nav.R_wv, dtype=float)
        v_w = np.ascontiguousarray(nav.v_w, dtype=float)
        omega_w = np.ascontiguousarray(nav.omega_w, dtype=float)
        # transport: a time the message does not carry is its tick's; the kinematics need a
        # finite pose (whether the navigation is valid is the kernels' verdict, on x_meas,
        # R_meas)
        t_nav = nav.t_nav if math.isfinite(nav.t_nav) else odom[0] * st.dt
        if all(map(math.isfinite, x_meas.tolist() + R_meas.tolist())):  # plain Python
            self.x_pose, self.R_pose = x_meas, R_meas
        w = np.ascontiguousarray(ws.wrench, dtype=float)
        t_sample = ws.t_sample if math.isfinite(ws.t_sample) else wrench[0] * st.dt
        bits = ws.saturated
        sat = self.sat
        sat[:] = [float((bits >> i) & 1) for i in range(6)]  # the sensor's flags per channel
        veh_tick = self.last_veh_tick < 0 or k // st.n_veh > self.last_veh_tick // st.n_veh
        inputs = (k, t, q, self.x_pose, self.R_pose, x_meas, R_meas, v_w, omega_w, t_nav, w,
                  sat, float(ws.count), t_sample)  # fmt: skip
        states = (self.st, self.con, self.vst, self.kin, self.ref, self.res, self.R_wr_out)
        if self._tick(states, inputs, veh_tick, self.start_due, self.tare_due):
            self.start_due = self.tare_due = False
        if veh_tick:
            self.last_veh_tick = k
        a = self.st[0]
        u = a["u"].copy()
        self.compute_stats.stop(t0)
        self.last_in = (*inputs[:_SAT], sat.copy(), *inputs[_SAT + 1 :])  # fresh but sat's
        now = self.clock.now_ns()
        self._report(a, t, now)
        if all(map(math.isfinite, u.tolist())):
            self.u = u
            self.send(JointVelocityCommand(u), k)
        else:  # never send it: the plant's watchdog stops the arm
            self.faults.raise_("ARM_NONFINITE", "the arm law gave a non-finite command", t, now)
        c = self.con[0]
        if self.contact:  # the coordination's reference, for the vehicle's (4.48)
            self.send(ContactReference(int(c["state"]), c["x_ref"], c["est"]["n"],
                                       c["R_ref"]), k)  # fmt: skip
        if self.rows is not None:
            self._row(k, a, c, u)

    def _report(self, a, t: float, now: int) -> None:
        """The kernels' decisions of this tick as the runtime's faults (module docstring)."""
        health = int(a["health"])
        if health == _GAP:
            self.faults.note("TIME_GAP", "more than arm.max_gap_periods since the last state: "
                             "derivatives restarted, force axes held", t, now)  # fmt: skip
        if a["hold"]:
            code = HOLD_CODES.get(health)
            if code is not None:
                self.faults.raise_(code, FAULT_CODES[code], t, now)
        else:
            for code in HOLD_CODES.values():
                self.faults.clear(code, "force samples good again: the hold ended", t, now)
        if a["fault"]:  # the law's latched stop (force limit, sensor, singularity): u is zero
            fault = Fault(int(a["fault"]))
            text = message(fault, t, float(a["fault_value"]), arm=self.setup.scenario.arm)
            self.faults.raise_(f"ARM_{fault.name}", text, t, now)

    def _row(self, k: int, a, c, u) -> None:
        """This tick's row: the log's columns the arm computes, by name (loop.log_row's)."""
        R, ref, res = self.rows, self.ref_named, self.res_named
        R.set("tick", k)
        R.set("ee_ref_x", ref["x_w"])
        R.set("force_ref_z", -ref["f_d"])
        R.set("ep_x", res["e_x_r"])
        R.set("ef_z", res["e_f_z"])
        R.set("ori_err", res["ori_err"])
        R.set("u1", six_joints(u))
        R.set("dls_active", res["dls"])
        R.set("arm_limited", res["limited"])
        R.set("arm_cond", res["cond"])
        R.set("speed_scale", res["speed_scale"])
        R.set("force_hold", a["hold"])
        R.set("sensor_health", a["health"])
        R.set("wrench_held", a["held"])
        R.set("qdd_limited", a["qdd_limited"])
        R.set("contact_state", c["state"])
        R.set("normal_est_x", c["est"]["n"])
        R.set("normal_est_std", c["est"]["ang_std"])
        R.set("surface_curvature", c["est"]["kappa"])
        R.commit()

    def close_rows(self) -> None:
        if self.rows is not None:
            self.rows.close()
