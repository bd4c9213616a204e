"""The plant node on a fake clock: its step is Plant.step's, its watchdogs act on the tick
the rules say, bad packets are never applied, peers are noticed lost, the loop keeps its
deadlines and re-phases without a burst."""

from __future__ import annotations

import numpy as np
import pytest
from runtime_support import Peer, started_plant, with_

from oracles import rk4_step
from uvms.runtime.clock import FakeClock
from uvms.runtime.messages import (
    MAX_DATAGRAM,
    MAX_FRAMES,
    BodyVelocityCommand,
    FaultReset,
    Heartbeat,
    JointVelocityCommand,
    MsgType,
)
from uvms.runtime.transport import MemoryBus
from uvms.vehicles import Rov3Params, rov3


def test_step_commanded_is_plant_step_with_the_nu_it_would_integrate(setup_1s):
    """The runtime's plant step (the Nomad following a commanded nu) is the simulator's plant
    step when the command is the nu the ROV model would have reached."""
    plant = setup_1s.plant()
    st = plant.initial_state(setup_1s.q0, setup_1s.eta0)
    rng = np.random.default_rng(3)
    for j in range(30):  # move it about first so the state is not trivial
        st = plant.step(st, rng.normal(0, 0.05, 6), rng.normal(0, 20, 3), (j + 1) * 0.001)
    u, tau = rng.normal(0, 0.05, 6), rng.normal(0, 20, 3)
    tau_total = tau + st.tau_E
    r = setup_1s.scenario.rov
    rov = Rov3Params(r.m, r.d_lin, r.d_quad)
    nu = rk4_step(lambda x: rov3.nu_dot(rov, x, tau_total), st.nu[[0, 1, 5]], plant.dt)
    a = plant.step(st, u, tau, 0.031)
    b = plant.step_commanded(st, u, nu, 0.031)
    for name in ("q", "q_dot", "nu", "x_rigid_w", "tau_E6", "push_w", "eta", "eta_dot"):
        assert np.allclose(getattr(a, name), getattr(b, name), atol=1e-13, rtol=0), name
    assert np.allclose(a.reading_wrench, b.reading_wrench, atol=1e-12)
    assert not np.allclose(a.q, st.q)  # it moved (and st itself was not changed)


def run_ticks(node, n):
    """Wake the node until it has stepped n more ticks."""
    k = node.k + n
    while node.k < k:
        node.iterate()


def test_arm_commands_held_then_ramped_then_latched_until_reset(setup_1s, cfg):
    node, clock, arm, veh = started_plant(setup_1s, cfg)
    D, n = cfg.command_delay_ticks, setup_1s.n_arm
    u = np.full(6, 0.01)
    applied = {}
    for k in (0, n, 2 * n):  # three commands, then silence
        while node.k < k:
            node.iterate()
            applied[node.k - 1] = node.u.copy()
        arm.send("arm_cmd", JointVelocityCommand(u), k)
    last = 2 * n + D  # the tick the last command is applied at
    while node.k < last + 25 * n:
        node.iterate()
        applied[node.k - 1] = node.u.copy()
    assert not applied[D - 1].any() and np.array_equal(applied[D], u)  # used from k + D
    for j in range(last, last + 4 * n):  # up to 3 periods missing: held
        assert np.array_equal(applied[j], u), j
    events = [(e["code"], e["active"]) for e in node.faults.events]
    assert ("ARM_CMD_TIMEOUT", True) in events
    # the 4th period: ramped to zero within that one period (not three)
    ramp = [applied[j][0] for j in range(last + 4 * n, last + 5 * n)]
    assert ramp[0] < u[0] and all(b < a for a, b in zip(ramp, ramp[1:], strict=False))
    assert ramp[-1] == 0.0 and ramp[-2] > 0.0
    assert not applied[last + 5 * n].any()
    t_timeout = next(e for e in node.faults.events if e["code"] == "ARM_CMD_TIMEOUT")["t_s"]
    t_latch = next(e for e in node.faults.events if e["code"] == "ARM_CMD_LATCHED")["t_s"]
    assert round((t_latch - t_timeout) / setup_1s.dt) == 16 * n  # the 4th -> the 20th
    # latched: a fresh command is refused ...
    k = node.k - node.k % n
    arm.send("arm_cmd", JointVelocityCommand(u), k)
    run_ticks(node, 2 * n)
    assert not node.u.any() and node.arm_wd.refused == 1
    # ... until an explicit reset
    arm.send("reset", FaultReset("ARM_CMD_LATCHED"), k)
    run_ticks(node, 1)
    assert ("ARM_CMD_LATCHED", False) in [(e["code"], e["active"]) for e in node.faults.events]
    # after it, a command far from the hold state (0.5 rad/s) is refused ...
    k = node.k - node.k % n + n
    run_ticks(node, k - node.k)
    arm.send("arm_cmd", JointVelocityCommand(np.full(6, 0.5)), k)
    run_ticks(node, D + 1)
    assert not node.u.any() and node.arm_wd.refused_after_reset == 1
    # ... one near it (0.01 rad/s, limit 0.02) is accepted and ramped in over one period
    k = node.k - node.k % n + n
    run_ticks(node, k - node.k)
    arm.send("arm_cmd", JointVelocityCommand(u), k)
    run_ticks(node, D)
    ramp_in = []
    for _ in range(n + 1):
        run_ticks(node, 1)
        ramp_in.append(node.u[0])
    assert 0 < ramp_in[0] < ramp_in[1] < u[0] and ramp_in[n - 1] == u[0] == ramp_in[n]
    assert np.allclose(np.diff(ramp_in[:n]), u[0] / n)


def test_vehicle_commands_missing_stop_the_nomad(setup_1s, cfg):
    node, clock, arm, veh = started_plant(setup_1s, cfg)
    n = setup_1s.n_arm
    nu = np.array([0.05, 0.0, 0.0])
    for k in range(0, 20 * n, n):
        run_ticks(node, k - node.k)
        veh.send("vehicle_cmd", BodyVelocityCommand(nu), k)
        arm.send("heartbeat", Heartbeat(1), k)
    run_ticks(node, 5)
    moving = float(np.hypot(*node.st.eta_dot[:2]))
    assert moving > 0.01
    assert "VEH_CMD_TIMEOUT" not in node.faults.active
    run_ticks(node, 4 * n)
    assert "VEH_CMD_TIMEOUT" in node.faults.active
    assert not node.st.nu.any()  # the Nomad is commanded to stop ...
    run_ticks(node, 100 * n)  # ... and its own loop (tau 0.08 s) brings it to rest
    assert float(np.hypot(*node.st.eta_dot[:2])) < 1e-3 * moving


def test_bad_packets_are_counted_and_never_applied(setup_1s, cfg):
    node, clock, arm, veh = started_plant(setup_1s, cfg)
    huge = JointVelocityCommand(np.full(6, 5.0))
    good = arm.enc.encode(huge, 0, 0)
    bad = [
        good[:-3],  # truncated
        good[:-1] + bytes([good[-1] ^ 0xFF]),  # MAC
        good + b"\x00" * (MAX_FRAMES * MAX_DATAGRAM),  # oversized
        good + b"\x00" * 100,  # a good frame, then junk: refused whole (malformed)
        b"\x00" * 100,  # junk
        good[:2] + b"\x09" + good[3:],  # version 9 (MAC wrong too: counted at the version)
    ]
    for b in bad:
        arm.tr.send("arm_cmd", b)
    run_ticks(node, 3 * cfg.command_delay_ticks)
    assert not node.u.any()
    d = node.dec.drops
    assert (d["truncated"], d["malformed"], d["oversized"], d["wrong_version"],
            d["unauthenticated"]) == (1, 2, 1, 1, 1)
    # an older packet after a newer one is refused: replay the intact first command
    arm.send("arm_cmd", JointVelocityCommand(np.full(6, 0.01)), 7)  # numbered after `good`
    arm.tr.send("arm_cmd", good)
    run_ticks(node, 2)
    assert np.allclose(node.u, 0.01) and node.dec.drops["out_of_order"] == 1


def test_a_silent_peer_is_lost_after_three_periods(setup_1s, cfg):
    node, clock, arm, veh = started_plant(setup_1s, cfg)
    T = setup_1s.n_arm * setup_1s.dt
    t0 = clock.now_ns()
    for _ in range(100):  # the vehicle keeps talking, the arm is gone
        veh.send("heartbeat", Heartbeat(1))
        node.iterate()
    assert "PEER_LOST_VEHICLE" not in node.faults.active
    lost = [e for e in node.faults.events if e["code"] == "PEER_LOST_ARM"]
    assert len(lost) == 1
    silence = (lost[0]["wall_ns"] - t0) * 1e-9
    assert 3 * T < silence <= 3 * T + setup_1s.dt + 1e-9  # noticed at the first wake after 3T
    arm.send("heartbeat", Heartbeat(1))
    node.iterate()
    assert "PEER_LOST_ARM" not in node.faults.active  # heard again: cleared


def test_deadlines_do_not_drift_and_a_stall_re_phases_without_a_burst(setup_1s, cfg):
    node, clock, arm, veh = started_plant(setup_1s, cfg)
    run_ticks(node, 200)
    s = node.stats.summary()
    assert s["iterations"] == 200 and s["jitter_p99_s"] == 0.0
    assert s["period_mean_s"] == setup_1s.dt  # exactly: absolute deadlines on integer ns
    assert clock.now_ns() - node.epoch_ns == (node.k + 1) * node.dt_ns  # asleep to the next
    clock.advance(0.5)  # a half-second stall
    k = node.k
    node.iterate()
    assert node.k == k + 1  # one tick, not 500 at once
    assert node.stats.rephases == 1
    assert any(e["code"] == "DEADLINE_OVERRUN" for e in node.faults.events)
    k = node.k
    run_ticks(node, 10)
    assert node.k == k + 10  # back to one tick per period
    clock.advance(0.02)  # 20 ms late (within max_lag): the due ticks in one batch
    k = node.k
    node.iterate()
    assert node.k == k + 21 and node.stats.rephases == 1
    # tick k + i was (21 - i) ms late: those more than an arm period (7 ms) late are overruns
    assert node.stats.overruns == 13


class _TickingClock(FakeClock):
    """A fake clock that moves 1 ms each time it is read (a wait loop on it ends)."""

    def now_ns(self) -> int:
        self.t_ns += 1_000_000
        return self.t_ns


def test_the_plant_starts_only_once_every_peer_runs(setup_1s, cfg):
    """The start barrier: a peer heard but still connecting to its own peers (heartbeat
    WAITING) holds the plant's epoch back, and the error names that peer; once both say
    RUNNING, the plant starts."""
    from uvms.runtime.plant_node import PlantNode

    clock, bus = _TickingClock(10**9), MemoryBus()
    node = PlantNode(with_(cfg, wait_peers_s=0.05), setup_1s, bus.transport("plant"), clock)
    arm, veh = Peer(bus, "arm", clock), Peer(bus, "vehicle", clock)
    arm.send("heartbeat", Heartbeat(Heartbeat.RUNNING))
    veh.send("heartbeat", Heartbeat(Heartbeat.WAITING))
    with pytest.raises(RuntimeError, match=r"^plant: vehicle not running in 0.05 s$"):
        node.start()
    assert node.epoch_ns is None
    veh.send("heartbeat", Heartbeat(Heartbeat.RUNNING))
    node.start()
    assert node.epoch_ns is not None
    assert {h.type for h, _ in arm.received()} >= {MsgType.JOINT_STATE}  # tick 0 went out
