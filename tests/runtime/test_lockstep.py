"""The three nodes on one in-memory bus and one fake clock, stepped in lock step: the same
computation as :func:`uvms.sim.simulate`, split across nodes, with the commands used
``command_delay_ticks`` later and the ROV emulation's nu held over an arm period. So the run
follows the in-process one closely: compared over 1 s of line-contact (force onset and
settling included)."""

from __future__ import annotations

import numpy as np
from runtime_support import rt_config

from uvms.runtime.arm_node import ArmNode
from uvms.runtime.clock import FakeClock
from uvms.runtime.merge import merge_rows
from uvms.runtime.plant_node import PlantNode
from uvms.runtime.transport import MemoryBus
from uvms.runtime.vehicle_node import VehicleNode
from uvms.sim import SIGNALS, simulate


def test_lockstep_nodes_follow_the_in_process_run(setup_1s, tmp_path):
    cfg = rt_config()
    clock, bus = FakeClock(10**9), MemoryBus()
    nodes = {
        n: cls(cfg, setup_1s, bus.transport(n), clock, tmp_path / n)
        for n, cls in (("plant", PlantNode), ("arm", ArmNode), ("vehicle", VehicleNode))
    }
    for n in ("plant", "arm", "vehicle"):
        nodes[n].heartbeat(clock.now_ns())
    nodes["arm"].start()  # each controller has heard its peers, and says RUNNING
    nodes["vehicle"].start()
    nodes["plant"].start()  # the barrier: both run
    while not nodes["plant"].finished:
        nodes["plant"].iterate()
        nodes["arm"].iterate(0.0)
        nodes["vehicle"].iterate(0.0)
    nodes["plant"].end()
    for n in ("arm", "vehicle"):
        nodes[n].iterate(0.0)  # hears FINISHED
        assert nodes[n].stop and nodes[n].finished
        nodes[n].end()
    assert nodes["plant"].late_commands == 0
    for n, node in nodes.items():  # ticks.npz: what timing.json summarises, tick by tick
        z = np.load(tmp_path / n / "ticks.npz")
        summary = node.timing()
        assert z["start_ns"].size == z["lateness_ns"].size == summary["iterations"] > 0
        assert np.array_equal(z["start_ns"], np.frombuffer(node.stats.starts, dtype=np.int64))
        assert z["compute_ns"].size == summary["compute_samples"] > 0
        assert np.percentile(np.abs(z["lateness_ns"]), 99) * 1e-9 == summary["jitter_p99_s"]
    z = np.load(tmp_path / "vehicle" / "ticks.npz")
    assert z["controller_start_ns"].size == nodes["vehicle"].timing()["controller"]["iterations"]
    assert not [e for e in nodes["plant"].faults.events if e["active"]]
    got = merge_rows(tmp_path, setup_1s, True, "")
    ref = simulate(setup_1s.scenario)
    assert got.names == tuple(SIGNALS) == ref.names
    assert got.data.shape == ref.data.shape
    assert np.array_equal(got.t, ref.t)
    assert np.isnan(got["u1"]).sum() == 0
    # the first command (large: the tip starts compressed) acts D ticks later than in-process:
    # the joints lag by at most what it would have moved them in those ticks, then converge
    D, dt = cfg.command_delay_ticks, setup_1s.dt
    dq = np.abs(got.columns("q1", "q2", "q3") - ref.columns("q1", "q2", "q3"))
    u0 = np.abs(ref.columns("u1", "u2", "u3")[0])
    assert np.all(dq.max(axis=0) <= u0 * D * dt * 1.05 + 1e-4)
    # later the two runs answer the same sensor noise (0.5 N) 4 ms apart: 1e-3 rad is 0.3 mm
    assert dq[got.t >= 0.5].max() < 1e-3
    assert np.max(np.abs(got["ee_x"] - ref["ee_x"])) < 1e-4
    late = got.t >= 0.5
    assert abs(got["force_z"][late].mean() - ref["force_z"][late].mean()) < 0.1
    assert np.max(np.abs(got.columns("veh_x", "veh_y") - ref.columns("veh_x", "veh_y"))) < 1e-4
    # the vehicle's columns are held between its updates, as in-process
    assert np.allclose(got["veh_ref_x"], ref["veh_ref_x"], atol=1e-6)
