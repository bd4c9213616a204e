"""The plant node: the simulated vehicle, the arm's joints and inner loop, contact and sensor,
stepped every plant tick (1 ms) in real time, in catch-up batches on absolute deadlines.

Tick k+1 is due at ``epoch + (k+1) dt``; each wake steps every tick that is due, then sleeps to
the next point of its wake grid (``wake_s``, whole ticks, absolute). Further behind than
``max_lag_s``, the plant re-phases (moves its epoch, counts it, notes DEADLINE_OVERRUN)
instead of bursting. Every arm period it publishes WrenchStamped,
Odometry (the full measured pose: x_w, R_wv, v_w, omega_w, after
:func:`uvms.kernels.inject.measure_faults`) and JointState of the state at that tick and
writes its log row.

Commands: the arm's joint velocity computed from the state of tick k is used from tick
``k + command_delay_ticks`` (or on arrival, if it comes later), the vehicle's command
likewise, through the watchdogs of :mod:`uvms.runtime.watchdog`. The plant is the simulator's
kernels on the same parameter record, one compiled call a tick (the node holding the state).
By ``rov.actuation``: "nomad", :func:`uvms.sim.plant.plant_tick_commanded`: unlike
:meth:`Plant.step`, the ROV emulation runs in the vehicle node (as on the thesis's lower
computer), and the Nomad follows the commanded nu (fig. 3.5); "thrusters" or "wrench",
:func:`uvms.sim.plant.plant_tick_held`: the simulator's own step
(:func:`uvms.kernels.plant.plant_step`) with the last thruster commands thr_u (8,) or tau
(6,) held.

The arm is reached through an arm driver (:mod:`uvms.runtime.arm_driver`; here the simulated
one): the command is written before each tick, the joints read for each state published. A
failed read or write raises ARM_IO_FAULT: the arm's command is zero from then on (the arm side
stops), the JointState carries the last position read with zero velocity and its io_fault
flag, and the vehicle side goes on (the vehicle holds its station). An authenticated reset
clears it once a read and a write work again.

A reset (FaultReset, code "" or the fault's) re-arms the arm's command input after a latch,
an ARM_IO_FAULT or a protective stop of the arm: the next command is accepted only near the
hold state (``reset_hold_rad_s``) and ramped in over ``ramp_periods``.
"""

from __future__ import annotations

import numpy as np

from uvms.faults import Fault
from uvms.runtime.arm_driver import ArmIOError, SimulatedArm
from uvms.runtime.clock import LoopStats
from uvms.runtime.messages import (
    Heartbeat,
    JointState,
    MsgType,
    Odometry,
    WrenchStamped,
)
from uvms.runtime.node import Node
from uvms.runtime.recorder import RowWriter, six_joints
from uvms.runtime.watchdog import CommandWatchdog
from uvms.scenarios.schema import N_THRUSTERS
from uvms.sim.plant import plant_measurements, plant_tick_commanded, plant_tick_held
from uvms.spatial import rot_to_rpy

__all__ = ["PlantNode", "PLANT_COLUMNS"]

PLANT_COLUMNS = (
    "tick", "ee_x", "ee_y", "ee_z", "force_x", "force_y", "force_z", "veh_x", "veh_y",
    "veh_yaw", "q1", "q2", "q3", "q4", "q5", "q6", "veh_force_x", "veh_force_y", "torque_x",
    "torque_y", "torque_z", "ee_rigid_x", "ee_rigid_y", "ee_rigid_z", "penetration", "veh_u",
    "veh_v", "veh_r", "veh_moment_z", "push_x", "push_y", "push_z", "plant_limited",
    "sensor_saturated", "arm_u_applied_norm", "wall_s", "veh_z", "veh_w", "veh_p", "veh_q",
    "veh_roll", "veh_pitch",
)  # fmt: skip

# the vehicle's command by rov.actuation: its message type and size
_VEH_CMD = {"nomad": (MsgType.VEHICLE_CMD, 3), "thrusters": (MsgType.THRUSTER_CMD, N_THRUSTERS),
            "wrench": (MsgType.WRENCH_CMD, 6)}  # fmt: skip


_ARM_STOPS = {f"ARM_{f.name}" for f in Fault if f not in (Fault.NONE, Fault.DIVERGED)}


def _veh_value(msg) -> np.ndarray:
    """The vehicle command's values: nu (3,), thr_u (8,) or tau (6,)."""
    if msg.TYPE == MsgType.VEHICLE_CMD:
        return msg.nu
    return msg.thr_u if msg.TYPE == MsgType.THRUSTER_CMD else msg.tau


def _newest_due(cmds: list, j: int, delay: int):
    """Pop the newest (tick, value) with tick + delay <= j and everything older."""
    due = [c for c in cmds if c[0] + delay <= j]
    if not due:
        return None
    best = max(due, key=lambda c: c[0])
    cmds[:] = [c for c in cmds if c[0] > best[0]]
    return best


class PlantNode(Node):
    name = "plant"
    peers = ("arm", "vehicle")

    def __init__(self, cfg, setup, transport, clock=None, out_dir=None, driver=None) -> None:
        super().__init__(cfg, setup, transport, clock, out_dir)
        self.plant = setup.plant()
        self.st = self.plant.initial_state(setup.q0, setup.eta0)
        self.sim_arm = SimulatedArm(self.st, setup.arm.n)
        self.driver = self.sim_arm if driver is None else driver(self.sim_arm)
        self.io_fault = False
        self.q_read = np.array(setup.q0, dtype=float)
        self.arm_stopped = False  # the arm reported a protective stop since the last reset
        self.arm_applied = self.veh_applied = self.refused_io = 0
        D, n = cfg.command_delay_ticks, setup.n_arm
        self.arm_wd = CommandWatchdog(setup.arm.n, n, cfg.hold_periods, cfg.latch_periods,
                                      cfg.ramp_periods * n, start_tick=D)  # fmt: skip
        self.actuation = setup.scenario.rov.actuation
        self.veh_type, n_veh_cmd = _VEH_CMD[self.actuation]
        self.veh_wd = CommandWatchdog(n_veh_cmd, n, cfg.hold_periods, None, 0, start_tick=D)
        self.tau0, self.thr0 = np.zeros(6), np.zeros(N_THRUSTERS)  # the command not sent
        self.arm_cmds: list = []
        self.veh_cmds: list = []
        self.k = 0
        self.u = np.zeros(setup.arm.n)
        self.limited = False
        self.late_commands = 0
        self.finished = False
        self.epoch_ns: int | None = None
        self.rows = None if out_dir is None else RowWriter(out_dir, "rows", PLANT_COLUMNS)
        self.stats = LoopStats(setup.dt)  # per tick; an overrun: a tick over a period late
        if self.actuation == "nomad":  # load the tick's entry now
            self.plant.step_commanded(self.st, self.u, np.zeros(3), setup.dt)
        else:
            new = self.st.copy()
            plant_tick_held(new.ps, new.kin, self.plant.p, self.plant.pushes, self.plant.noise,
                            self.u, self.tau0, self.thr0, setup.dt)  # fmt: skip

    def on_message(self, h, msg) -> None:
        if h.type == MsgType.ARM_CMD:
            if len(msg.velocity) == self.setup.arm.n:
                self.arm_cmds.append((h.tick, msg.velocity))
            else:
                self.dec.drops["malformed"] += 1
        elif h.type in (MsgType.VEHICLE_CMD, MsgType.THRUSTER_CMD, MsgType.WRENCH_CMD):
            if h.type == self.veh_type:  # the command of this run's actuation only
                self.veh_cmds.append((h.tick, _veh_value(msg)))
            else:
                self.dec.drops["malformed"] += 1

    def on_fault(self, peer: str, msg) -> None:
        if peer == "arm" and msg.active and msg.code in _ARM_STOPS:
            self.arm_stopped = True

    def on_reset(self, msg) -> None:
        if msg.code not in ("", "ARM_CMD_LATCHED", "ARM_IO_FAULT") and msg.code not in _ARM_STOPS:
            return
        now = self.clock.now_ns()
        if self.io_fault:
            try:
                self.driver.read_joints()
                self.driver.write_velocities(np.zeros(self.setup.arm.n))
            except ArmIOError as exc:
                self.faults.note("RESET_REFUSED", f"ARM_IO_FAULT stays: {exc}", self.t_s, now)
                return
            self.io_fault = False
            self.faults.clear("ARM_IO_FAULT", "reset: the arm's driver answers again",
                              self.t_s, now)  # fmt: skip
        elif not (self.arm_wd.latched or self.arm_stopped):
            return  # nothing to re-arm: a running arm is left alone
        self.arm_stopped = False
        self._changes(self.arm_wd.reset(self.k, self.cfg.reset_hold_rad_s), "ARM",
                      "explicit reset")  # fmt: skip

    def _io(self, exc: Exception) -> None:
        """The arm's driver failed: the arm side stops (latched)."""
        self.io_fault = True
        self.sim_arm.u = np.zeros(self.setup.arm.n)  # the drives stop (the simulated arm)
        self.faults.raise_("ARM_IO_FAULT", f"{exc}: the arm stopped, the vehicle holds",
                           self.t_s, self.clock.now_ns())  # fmt: skip

    def _changes(self, changes, who: str, why: str) -> None:
        now = self.clock.now_ns()
        for kind, active in changes:
            code = f"{who}_CMD_TIMEOUT" if kind == "timeout" else f"{who}_CMD_LATCHED"
            if active:
                self.faults.raise_(code, why, self.t_s, now)
            else:
                self.faults.clear(code, why, self.t_s, now)

    # -- one tick ---------------------------------------------------------------------------
    def step_tick(self) -> None:
        """Apply the due commands through the watchdogs and advance the plant by one tick."""
        j, D, n = self.k, self.cfg.command_delay_ticks, self.setup.n_arm
        c = _newest_due(self.arm_cmds, j, D)
        if c is not None and self.io_fault:  # the arm cannot take it: refused
            self.refused_io += 1
            c = None
        if c is not None:
            self.late_commands += c[0] + D < j
            refused = self.arm_wd.refused + self.arm_wd.refused_after_reset
            self._changes(self.arm_wd.command(j, c[1]), "ARM", "arm commands again")
            self.arm_applied += refused == self.arm_wd.refused + self.arm_wd.refused_after_reset
        u, ch = self.arm_wd.output(j)
        self._changes(ch, "ARM", f"no arm command for {(j - self.arm_wd.j_last) // n} periods")
        c = _newest_due(self.veh_cmds, j, D)
        if c is not None:
            self._changes(self.veh_wd.command(j, c[1]), "VEH", "vehicle commands again")
            self.veh_applied += 1
        veh, ch = self.veh_wd.output(j)
        self._changes(ch, "VEH", "no vehicle command: the vehicle stops" if self.actuation ==
                      "nomad" else "no vehicle command: the thrusters stop")  # fmt: skip
        if not self.io_fault:
            try:
                self.driver.write_velocities(u)
            except ArmIOError as exc:
                self._io(exc)
        self.u = u = self.sim_arm.u
        t0 = self.compute_stats.start()
        st, pl = self.st, self.plant
        veh = np.ascontiguousarray(veh, dtype=float)
        t_next = (j + 1) * self.setup.dt
        if self.actuation == "nomad":  # the Nomad follows nu (fig. 3.5)
            plant_tick_commanded(st.ps, st.kin, pl.p, pl.pushes, pl.noise, u, veh, t_next)
        else:  # the simulator's step, (3.1) under the held thrusters' or tau
            thr = veh if self.actuation == "thrusters" else self.thr0
            tau = veh if self.actuation == "wrench" else self.tau0
            plant_tick_held(st.ps, st.kin, pl.p, pl.pushes, pl.noise, u, tau, thr, t_next)
        self.compute_stats.stop(t0)
        self.limited |= bool(st.ps[0]["joint_limited"])
        self.k += 1
        if self.k % n == 0:
            self.publish()

    def publish(self) -> None:
        """Send the state of tick k (wrench, odometry, joints, in that order) and log a row."""
        st, k = self.st, self.k
        self.tick = k
        plant_measurements(st.ps, self.plant.p, k * self.setup.dt)  # [[faults]], as the sim
        w = st.meas_wrench  # what a controller reads (the scenario's [[faults]] applied)
        sat = int(sum(1 << i for i, s in enumerate(st.meas_saturated) if s))
        wrench = WrenchStamped(w[:3], w[3:], sat, st.sample_count, st.sample_t)
        eta = st.eta
        odom = Odometry(st.meas_eta, st.meas_eta_dot, st.nav_t, st.meas_x_w, st.meas_R_wv,
                        st.meas_v_w, st.meas_omega_w)  # fmt: skip
        q_dot, io = np.zeros(self.setup.arm.n), self.io_fault
        if not io:
            try:
                q, q_dot, _ = self.driver.read_joints()
                self.q_read = np.array(q)
            except ArmIOError as exc:
                self._io(exc)
                q_dot, io = np.zeros(self.setup.arm.n), True
        self.send_state((wrench, odom, JointState(self.q_read, q_dot, self.limited, io)), k)
        if self.rows is not None:
            R = self.rows
            R.set("tick", k)
            tau_E6 = st.tau_E6
            R.set("ee_x", st.x_tip_w)  # the deformed tip (the rigid point when free)
            R.set("force_x", w)
            R.set("veh_x", eta)
            R.set("q1", six_joints(st.q))
            R.set("veh_force_x", tau_E6[:2])
            R.set("ee_rigid_x", st.x_rigid_w)
            R.set("penetration", st.delta)
            nu = st.nu
            R.set("veh_u", nu[[0, 1, 5]])
            R.set("veh_w", nu[2:5])
            R.set("veh_z", st.x_w[2])
            att = rot_to_rpy(st.R_wv)  # about x_v (pitch), y_v (roll), z_v (B.3), as log_row
            R.set("veh_roll", att[1])
            R.set("veh_pitch", att[0])
            R.set("veh_moment_z", tau_E6[5])
            R.set("push_x", st.push_w)
            R.set("plant_limited", float(self.limited))
            R.set("sensor_saturated", float(sat != 0))
            R.set("arm_u_applied_norm", float(np.linalg.norm(self.u)))
            R.set("wall_s", self.clock.now_ns() * 1e-9)
            R.commit()
        self.limited = False

    # -- the real-time loop -----------------------------------------------------------------
    def start(self) -> None:
        """Wait until the peers run, then set the epoch and publish the state at tick 0."""
        self.wait_for_peers(running=True)
        now = self.clock.now_ns()
        self.epoch_ns = self.watch_from_ns = now
        self.hb_state = Heartbeat.RUNNING
        self.publish()

    def iterate(self) -> None:
        """One wake: step the due ticks (re-phasing when too far behind), then sleep."""
        s, dt_ns = self.setup, self.dt_ns
        now = self.clock.now_ns()
        due = (now - self.epoch_ns) // dt_ns
        max_lag = max(1, round(self.cfg.max_lag_s * 1e9 / dt_ns))
        if due - self.k > max_lag:
            slip = due - self.k - 1
            self.epoch_ns += slip * dt_ns
            self.stats.rephases += 1
            self.faults.note("DEADLINE_OVERRUN", f"plant {slip} ticks behind: re-phased",
                             self.t_s, now)  # fmt: skip
            due = self.k + 1
        while self.k < min(due, s.n_ticks):
            self.poll(0.0)
            deadline = self.epoch_ns + (self.k + 1) * dt_ns
            start = self.clock.now_ns()
            self.stats.record(deadline, start)
            self.stats.overruns += start - deadline > self.T_ns
            self.step_tick()
        now = self.clock.now_ns()
        self.poll(0.0)
        self.check_peers(now)
        self.heartbeat(now)
        if self.k >= s.n_ticks:
            self.finished = True
            return
        # wake on an absolute grid of wake_s (whole ticks): no drift, no forced minimum sleep
        w = max(1, round(self.cfg.wake_s / s.dt))
        self.clock.sleep_until(self.epoch_ns + (self.k // w + 1) * w * dt_ns)

    def run(self) -> None:
        try:
            self.start()
            while not self.finished and not self.stop:
                self.iterate()
        finally:
            self.end()

    def end(self) -> None:
        if self.stop and not self.finished:
            self.faults.note("STOPPED", f"plant stopped by a signal at tick {self.k}",
                             self.t_s, self.clock.now_ns())  # fmt: skip
        self.announce(Heartbeat.FINISHED if self.finished else Heartbeat.STOPPING)
        if self.rows is not None:
            self.rows.close()
        self.close()

    def timing(self) -> dict:
        d = super().timing()
        d.update(finished=self.finished, ticks=self.k, late_commands=self.late_commands,
                 refused_while_latched=self.arm_wd.refused,
                 refused_after_reset=self.arm_wd.refused_after_reset,
                 refused_io_fault=self.refused_io,
                 arm_commands_applied=self.arm_applied,
                 vehicle_commands_applied=self.veh_applied)  # fmt: skip
        return d
