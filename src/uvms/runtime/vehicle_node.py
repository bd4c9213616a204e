"""The vehicle node, the thesis's lower computer: :class:`VehicleController` every vehicle
period (140 ms) and the ROV emulation (fig. 3.5), sending the body velocity nu to the Nomad.

The emulation integrates ``M nu_dot + C nu + D nu = tau + tau_E`` (3.8) with RK4 at the plant
tick, as :class:`uvms.sim.plant.Plant` does, one arm period ahead of each state received:
tau held from the last controller update, tau_E the measured wrench of that state carried to
the vehicle (4.51). It sends the mean nu over that period (the zero-order hold that moves the
Nomad as far as the per-tick nu would), stamped with the state's tick.
"""

from __future__ import annotations

import numpy as np

from uvms.contact.reaction import planar_wrench, wrench_on_vehicle
from uvms.control.vehicle import VehicleInputs
from uvms.runtime.clock import LoopStats
from uvms.runtime.controller_node import ControllerNode
from uvms.runtime.messages import BodyVelocityCommand
from uvms.runtime.recorder import RowWriter
from uvms.vehicles import Rov3Params, rk4_step, rov3

__all__ = ["VehicleNode", "VEHICLE_COLUMNS"]

VEHICLE_COLUMNS = (
    "tick", "veh_ref_x", "veh_ref_y", "veh_ref_yaw", "veh_tau_x", "veh_tau_y", "veh_tau_yaw",
    "heading_offset", "vehicle_moving",
)  # fmt: skip


class VehicleNode(ControllerNode):
    name = "vehicle"
    peers = ("plant", "arm")
    max_catch_up_periods = 10

    def __init__(self, cfg, setup, transport, clock=None, out_dir=None) -> None:
        super().__init__(cfg, setup, transport, clock, out_dir)
        r = setup.scenario.rov
        self.rov = Rov3Params(r.m, r.d_lin, r.d_quad)
        self.ctl = setup.vehicle_controller()
        self.ctl.reset()
        self.nu = np.zeros(3)
        self.tau = np.zeros(3)
        self.k_int: int | None = None
        self.last_ctl_tick = -1
        self.ctl_stats = LoopStats(setup.n_veh * setup.dt)
        self.rows = None if out_dir is None else RowWriter(out_dir, "rows", VEHICLE_COLUMNS)

    def compute(self, k: int, js, odom, wrench) -> None:
        st = self.setup
        q, eta = js.position, odom[1].eta
        w = wrench[1].wrench
        if not np.all(np.isfinite(w)):
            w = np.zeros(6)  # the arm node reports the bad sample; keep it out of the ROV
        if self.last_ctl_tick < 0 or k // st.n_veh > self.last_ctl_tick // st.n_veh:
            self.ctl_stats.record(self.epoch_ns + k * self.dt_ns, self.clock.now_ns())
            out = self.ctl.step(VehicleInputs(eta, q, w, st.task(k * st.dt)))
            self.tau, self.last_ctl_tick = out.tau, k
            if self.rows is not None:
                R = self.rows
                R.set("tick", k)
                R.set("veh_ref_x", out.eta_ref)
                R.set("veh_tau_x", out.tau)
                R.set("heading_offset", out.mu)
                R.set("vehicle_moving", float(out.moving))
                R.commit()
        T_bp = st.arm.fk_wrist(q)
        M = st.mounting
        tau_E = planar_wrench(wrench_on_vehicle(
            M.R_vb @ T_bp[:3, :3], M.x_b_v + M.R_vb @ T_bp[:3, 3], w[:3], w[3:]))  # fmt: skip
        n = st.n_arm
        target = k + n
        if self.k_int is None or self.k_int < k - self.max_catch_up_periods * n:
            self.k_int = k
        tau_total = self.tau + tau_E
        nus = []
        for _ in range(max(0, target - self.k_int)):
            self.nu = rk4_step(lambda x: rov3.nu_dot(self.rov, x, tau_total), self.nu, st.dt)
            nus.append(self.nu)
        self.k_int = max(self.k_int, target)
        cmd = np.mean(nus[-n:], axis=0) if nus else self.nu
        self.send(BodyVelocityCommand(cmd), k)

    def close_rows(self) -> None:
        if self.rows is not None:
            self.rows.close()

    def timing(self) -> dict:
        d = super().timing()
        d["controller"] = self.ctl_stats.summary()
        return d
