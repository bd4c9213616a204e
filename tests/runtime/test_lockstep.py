"""The three nodes on one in-memory bus and one fake clock, stepped in lock step: the same
computation as :func:`uvms.sim.simulate`, split across nodes, with the commands used
``command_delay_ticks`` later and the ROV emulation's nu held over an arm period. So the run
follows the in-process one closely: compared over 1 s of line-contact (force onset and
settling included); the decisions on lying measurements (the health kernel's hold and its
reason, the navigation's hold) are the in-process run's tick for tick; and the contact
coordination (unknown-plane: approach, touch-down, contact on a plane the task does not
know, the vehicle on (4.48) from the contact) runs as in-process."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from runtime_support import rt_config

from uvms.runtime.arm_node import ArmNode
from uvms.runtime.clock import FakeClock
from uvms.runtime.merge import merge_rows
from uvms.runtime.plant_node import PlantNode
from uvms.runtime.setup import build_setup
from uvms.runtime.transport import MemoryBus
from uvms.runtime.vehicle_node import VehicleNode
from uvms.scenarios import load_scenario_with_overrides
from uvms.sim import SIGNALS, simulate


def _lockstep(setup, cfg, out):
    """The three nodes of ``setup`` on one bus and one fake clock, stepped to the plant's
    end; the nodes (their files under ``out``)."""
    clock, bus = FakeClock(10**9), MemoryBus()
    nodes = {
        n: cls(cfg, setup, bus.transport(n), clock, out / n)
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
    return nodes


def test_lockstep_nodes_follow_the_in_process_run(setup_1s, tmp_path):
    cfg = rt_config()
    nodes = _lockstep(setup_1s, cfg, tmp_path)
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


FAULTS = (  # [[faults]] of line-contact: each hold ends before arm.sensor_hold_s (0.5 s)
    ("sensor_nan", 0.2, 0.015, ""),  # 2 non-finite frames: hold, no stop
    ("sensor_saturate", 0.35, 0.05, "level_n=3"),  # the force channels clipped at 3 N
    ("sensor_slow", 0.5, 0.1, "rate_hz=50"),  # a sample every 20 ms: older than 2 periods
    ("sensor_freeze", 0.7, 0.1, ""),  # the noisy reading repeated: frozen after 10
    ("nav_freeze", 0.2, 0.6, ""),  # stale from 0.62 s: the vehicle tick at 0.7 s holds
)


def _with_faults(duration_s):
    sets = [f"duration_s={duration_s}"]
    for i, (kind, start, dur, extra) in enumerate(FAULTS):
        sets += [f'faults.{i}.kind="{kind}"', f"faults.{i}.start_s={start}",
                 f"faults.{i}.duration_s={dur}"]  # fmt: skip
        if extra:
            key, value = extra.split("=")
            sets.append(f"faults.{i}.{key}={value}")
    return build_setup(load_scenario_with_overrides("line-contact", sets))


def test_lockstep_decisions_on_lying_measurements_are_the_simulators(tmp_path):
    """The same [[faults]] in-process and through the nodes: the arm's hold, its reason
    (sensor_health: non-finite, saturated, stale, frozen), the held frame and the
    navigation's hold (force_hold with sensor_health 0) on the same ticks, row for row; the
    commands act 4 ms later, which changes no decision."""
    setup = _with_faults(1.0)
    nodes = _lockstep(setup, rt_config(), tmp_path)
    got = merge_rows(tmp_path, setup, True, "")
    ref = simulate(setup.scenario)
    assert ref.complete and not [e for e in nodes["arm"].faults.events
                                 if e["active"] and e["code"].startswith("ARM_")]  # fmt: skip
    for name in ("force_hold", "sensor_health", "wrench_held"):
        assert np.array_equal(got[name], ref[name]), name
    health = set(ref["sensor_health"].astype(int))
    assert {0, 2, 8, 9, 10} <= health  # SENSOR, SENSOR_STALE, _FROZEN, _SATURATED
    nav_hold = (ref["force_hold"] == 1) & (ref["sensor_health"] == 0) & (ref.t > 0.69)
    assert nav_hold.any()  # held by the navigation's verdict
    # each reason was named by the runtime, and every hold ended
    raised = {e["code"] for e in nodes["arm"].faults.events if e["active"]}
    assert {"FORCE_NAN", "FORCE_SATURATED", "FORCE_STALE", "FORCE_FROZEN"} <= raised
    assert not [c for c in nodes["arm"].faults.active if c.startswith("FORCE_")]


@pytest.fixture(scope="module")
def unknown_plane():
    return build_setup(load_scenario_with_overrides("unknown-plane", ["duration_s=3"]))


def test_lockstep_contact_coordination_follows_the_in_process_run(unknown_plane, tmp_path):
    """unknown-plane (arm.coordination = "contact", the schema's default) through the nodes:
    the contact states change on the same ticks as in-process (approach, touch-down at
    0.8 s, contact at 1.3 s), the surface estimate and the force follow it, and the vehicle
    takes (4.48) from the measured contact (the arm's ContactReference): its reference is
    the in-process one, not the task's."""
    setup = unknown_plane
    nodes = _lockstep(setup, rt_config(), tmp_path)
    got = merge_rows(tmp_path, setup, True, "")
    ref = simulate(setup.scenario)
    assert ref.complete and not [e for e in nodes["arm"].faults.events if e["active"]]
    assert np.array_equal(got["contact_state"], ref["contact_state"])
    assert set(ref["contact_state"]) == {1.0, 2.0, 3.0}
    est = got.columns("normal_est_x", "normal_est_y", "normal_est_z")
    np.testing.assert_allclose(est, ref.columns("normal_est_x", "normal_est_y",
                                                "normal_est_z"), atol=1e-4)  # fmt: skip
    np.testing.assert_allclose(got["force_z"], ref["force_z"], atol=0.3)
    late = got.t >= 2.0
    assert abs(got["force_z"][late].mean() + 10.0) < 0.1  # 10 N held on the plane
    # the touch-down's ramp starts from the |f| measured then, 4 ms of command delay apart
    assert np.max(np.abs(got["force_ref_z"] - ref["force_ref_z"])) < 0.1
    veh = ("veh_ref_x", "veh_ref_y")
    np.testing.assert_allclose(got.columns(*veh), ref.columns(*veh), atol=5e-4)
    thesis = simulate(dataclasses.replace(setup.scenario, arm=dataclasses.replace(
        setup.scenario.arm, coordination="thesis")))  # fmt: skip
    assert np.max(np.abs(thesis.columns(*veh) - ref.columns(*veh))) > 1e-2
    assert nodes["vehicle"].contact_refs  # it heard the arm's coordination
