"""The vehicle node, the thesis's lower computer: the vehicle controller every vehicle period
(140 ms) and, for the Nomad (``rov.actuation = "nomad"``), the ROV emulation (fig. 3.5),
sending the body velocity nu to the Nomad; for ``"thrusters"`` the controller's tau allocated
to the eight thrusters (:func:`uvms.kernels.vehicle.allocate_thrusters`, in the same compiled
call), sent as :class:`~uvms.runtime.messages.ThrusterCommand`; for ``"wrench"`` tau (6,) as
:class:`~uvms.runtime.messages.WrenchCommand`. The plant steps the vehicle on them (the
simulator's :func:`uvms.kernels.plant.plant_step`). Every state is computed on the full
measured pose of the Odometry (x_w, R_wv: :func:`uvms.control.ticks.kinematics_pose`,
:func:`~uvms.control.ticks.vehicle_pose_tick`), the planar platform's included.

Both run the kernels the simulator runs, on the same parameter record, through the compiled
entry points of :mod:`uvms.control.ticks`: :func:`uvms.kernels.vehicle.vehicle_step` (state
held by the node) and the emulation, which integrates ``M nu_dot + C nu + D nu = tau + tau_E``
(3.8) with RK4 at the plant tick (:func:`uvms.kernels.rov6.rk4_nu6`, the model restricted to
the plane), one arm period ahead of each state received: tau held from the last controller
update, tau_E the measured wrench of that state carried to the vehicle (4.51). It sends the
mean nu over that period (the zero-order hold that moves the Nomad as far as the per-tick nu
would), stamped with the state's tick.

Under the contact coordination (``arm.coordination = "contact"``, docs/contact.md) the
controller's reference is, as in :func:`uvms.kernels.loop.controller_tick`, (4.48) from the
measured contact (:func:`uvms.control.ticks.vehicle_contact_tick`): the coordination's x_ref,
estimated normal and R_ref come from the arm node (:class:`uvms.runtime.messages.
ContactReference`, topic ``contact``). At the vehicle tick k the node takes the newest one of
a state before k: the simulator's vehicle tick runs before the arm's at k, on the
coordination after the arm tick k - n_arm. None yet, or the coordination in free motion: the
task's reference.
"""

from __future__ import annotations

import math

import numpy as np

from uvms.control import ticks
from uvms.kernels import records
from uvms.kernels.kinematics import Kinematics
from uvms.kernels.vehicle import init_vehicle_state
from uvms.runtime.clock import ComputeStats, LoopStats
from uvms.runtime.controller_node import ControllerNode
from uvms.runtime.messages import (
    NODE_IDS,
    BodyVelocityCommand,
    MsgType,
    ThrusterCommand,
    WrenchCommand,
)
from uvms.runtime.recorder import RowWriter

__all__ = ["VehicleNode", "VEHICLE_COLUMNS"]

_ARM = NODE_IDS["arm"]

VEHICLE_COLUMNS = (
    "tick", "veh_ref_x", "veh_ref_y", "veh_ref_yaw", "veh_tau_x", "veh_tau_y", "veh_tau_yaw",
    "heading_offset", "vehicle_moving", "veh_ref_z", "veh_tau_z", "veh_tau_roll",
    "veh_tau_pitch", "tau_limited", *(f"thr_{i}" for i in range(1, 9)), "thr_saturated",
    "thr_alive",
)  # fmt: skip


class VehicleNode(ControllerNode):
    name = "vehicle"
    peers = ("plant", "arm")
    max_catch_up_periods = 10

    def __init__(self, cfg, setup, transport, clock=None, out_dir=None) -> None:
        super().__init__(cfg, setup, transport, clock, out_dir)
        self.p = records.one(setup.params.p)  # the run's parameters, as the simulator's
        self.vst = records.one(init_vehicle_state(setup.scenario.vehicle.hysteresis))
        self.kin = records.one(records.record(Kinematics()))  # this tick's kinematics
        self.ref = np.zeros(ticks.REF_SIZE)
        self.nu = np.zeros(3)
        self.tau = np.zeros(3)
        self.k_int: int | None = None
        self.last_ctl_tick = -1
        self.ctl_stats = LoopStats(setup.n_veh * setup.dt)
        self.ctl_compute = ComputeStats()  # the controller's step alone
        self.rows = None if out_dir is None else RowWriter(out_dir, "rows", VEHICLE_COLUMNS)
        self.contact = setup.scenario.arm.coordination == "contact"
        self.contact_refs: list = []  # the arm's newest ContactReferences, (tick, message)
        self.actuation = setup.scenario.rov.actuation  # what the plant takes: nu, thr_u, tau
        self._warm_up()

    def on_message(self, h, msg) -> None:
        if h.type == MsgType.CONTACT:
            if h.node == _ARM:  # the arm's: nobody else speaks for the coordination
                self.contact_refs = [*self.contact_refs[-3:], (h.tick, msg)]
        else:
            super().on_message(h, msg)

    def _contact_ref(self, k: int):
        """The newest ContactReference of a state before tick k (module docstring), or None."""
        got = [(tick, m) for tick, m in self.contact_refs if tick < k]
        return max(got, key=lambda x: x[0])[1] if got else None

    def _warm_up(self) -> None:
        """Load the compiled entry points now, on scratch copies (see ArmNode._warm_up)."""
        kin, z3, R = self.kin.copy(), np.zeros(3), np.eye(3).ravel()
        ticks.kinematics_pose(kin, self.p, np.ascontiguousarray(self.setup.q0), z3, R)
        ticks.reference_at(self.p, 0.0, self.ref.copy())
        ticks.vehicle_pose_tick(self.vst.copy(), self.p, kin, z3, R, np.zeros(6), self.ref.copy(),
                                0.0, 0.0)  # fmt: skip
        ticks.vehicle_contact_pose_tick(self.vst.copy(), self.p, kin, z3, R, np.zeros(6),
                                        z3.copy(), z3.copy(), np.zeros(9), 0.0, 0.0)  # fmt: skip
        ticks.rov_emulation(self.p, kin, z3.copy(), z3, np.zeros(6), 1, 1, self.setup.dt,
                            np.zeros(3))  # fmt: skip

    def compute(self, k: int, js, odom, wrench) -> None:
        t0 = self.compute_stats.start()  # the tick's compute: controller (when due), emulation
        st = self.setup
        q = np.ascontiguousarray(js.position, dtype=float)
        x_w = np.ascontiguousarray(odom[1].x_w, dtype=float)
        R_wv = np.ascontiguousarray(odom[1].R_wv, dtype=float)
        w = np.ascontiguousarray(wrench[1].wrench, dtype=float)
        if not np.all(np.isfinite(w)):
            w = np.zeros(6)  # the arm node reports the bad sample; keep it out of the ROV
        ticks.kinematics_pose(self.kin, self.p, q, x_w, R_wv)  # once this tick
        logged = None
        if self.last_ctl_tick < 0 or k // st.n_veh > self.last_ctl_tick // st.n_veh:
            self.ctl_stats.record(self.epoch_ns + k * self.dt_ns, self.clock.now_ns())
            t0_ctl = self.ctl_compute.start()
            ticks.reference_at(self.p, k * st.dt, self.ref)
            t_nav = odom[1].t_nav  # the pose's own time (the message's tick when not known)
            t_nav = t_nav if math.isfinite(t_nav) else odom[0] * st.dt
            c = self._contact_ref(k) if self.contact else None
            if c is not None and c.active:  # (4.48) from the measured contact
                ticks.vehicle_contact_pose_tick(self.vst, self.p, self.kin, x_w, R_wv, w,
                                                c.x_ref, c.normal, c.R_ref, t_nav,
                                                k * st.dt)  # fmt: skip
            else:
                ticks.vehicle_pose_tick(self.vst, self.p, self.kin, x_w, R_wv, w, self.ref,
                                        t_nav, k * st.dt)  # fmt: skip
            self.ctl_compute.stop(t0_ctl)
            v = self.vst[0]
            now = self.clock.now_ns()
            if v["nav_invalid"]:  # not finite or stale: tau = 0, integrators frozen
                self.faults.raise_("NAV_INVALID", "navigation not finite or stale: the "
                                   "vehicle holds", k * st.dt, now)  # fmt: skip
            elif "NAV_INVALID" in self.faults.active:
                self.faults.clear("NAV_INVALID", "navigation good again", k * st.dt, now)
            self.tau, self.last_ctl_tick = np.array(v["tau"])[[0, 1, 5]], k  # X, Y, N
            logged = (np.array(v["eta_ref"]), float(v["mu"]), float(v["moving"]), v)
        if self.actuation != "nomad":  # the plant steps the vehicle on the held command
            self.compute_stats.stop(t0)
            v = self.vst[0]
            if self.actuation == "thrusters":
                self.send(ThrusterCommand(np.array(v["thr_u"])), k)
            else:
                self.send(WrenchCommand(np.array(v["tau"])), k)
            self._row(k, logged)
            return
        n = st.n_arm
        target = k + n
        if self.k_int is None or self.k_int < k - self.max_catch_up_periods * n:
            self.k_int = k
        steps = max(0, target - self.k_int)
        n_mean = min(n, steps)
        nu_sum = np.zeros(3)
        ticks.rov_emulation(self.p, self.kin, self.nu, self.tau, w, steps, n_mean, st.dt, nu_sum)
        self.k_int = max(self.k_int, target)
        cmd = nu_sum / n_mean if n_mean else self.nu.copy()
        self.compute_stats.stop(t0)
        self.send(BodyVelocityCommand(cmd), k)
        self._row(k, logged)

    def _row(self, k: int, logged) -> None:
        """The controller's row at an update (``logged``: eta_ref, mu, moving, the state
        record), the columns of :func:`uvms.kernels.loop.log_row` it computes."""
        if logged is None or self.rows is None:
            return
        R, v = self.rows, logged[3]
        tau = np.array(v["tau"])
        thr = self.actuation == "thrusters"
        R.set("tick", k)
        R.set("veh_ref_x", logged[0])
        R.set("veh_tau_x", tau[[0, 1, 5]])
        R.set("heading_offset", logged[1])
        R.set("vehicle_moving", logged[2])
        R.set("veh_ref_z", v["z_ref"])
        R.set("veh_tau_z", tau[2:5])
        R.set("tau_limited", v["tau_limited"])
        R.set("thr_1", np.array(v["thr_u"]) if thr else np.zeros(8))
        R.set("thr_saturated", float(thr and v["thr_scale"] < 1.0))
        R.set("thr_alive", float(np.sum(v["thr_alive"])) if thr else 0.0)
        R.commit()

    def close_rows(self) -> None:
        if self.rows is not None:
            self.rows.close()

    def timing(self) -> dict:
        d = super().timing()
        d["controller"] = {**self.ctl_stats.summary(), **self.ctl_compute.summary()}
        return d

    def tick_arrays(self) -> dict:
        """As the base's, and the controller's own, prefixed ``controller_``."""
        return {**super().tick_arrays(), **self.ctl_stats.arrays("controller_"),
                **self.ctl_compute.arrays("controller_")}  # fmt: skip
