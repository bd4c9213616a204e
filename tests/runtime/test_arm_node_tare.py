"""`uvms up` tares the sensor as `uvms run` does (``tool.tare_at_start``): the arm node takes
the offset on its first good state, at the pose then, through the entry the simulator's
kernel uses (:func:`uvms.kernels.tool.tare`), so that its law sees the contact wrench the
simulator's controller sees at the same state. The reference is the simulator itself: its
compiled loop started (``loop.run_ticks`` up to tick 0 runs ``start``, which tares) on the
same parameters, and its first arm command; and the scenario's bias, since the tool starts
in free water with a noiseless sensor."""

from __future__ import annotations

import numpy as np
import pytest
from runtime_support import Peer

from uvms.control import ticks
from uvms.kernels import loop, records
from uvms.kernels.rotation import heading
from uvms.runtime.arm_node import ArmNode
from uvms.runtime.clock import FakeClock
from uvms.runtime.messages import FaultReset, JointState, MsgType, Odometry, WrenchStamped
from uvms.runtime.setup import build_setup
from uvms.runtime.transport import MemoryBus
from uvms.scenarios import load_scenario_with_overrides
from uvms.signals import SIGNALS
from uvms.sim.simulate import _one

BIAS = (1.5, -2.0, 3.0, 0.05, -0.04, 0.03)  # N, N m: the sensor's offset
SCENARIO = (
    "tool.mass_kg=2", "tool.volume_m3=0.0005", "tool.com_m=[0.01,0,0.05]",
    f"sensor.bias=[{','.join(map(str, BIAS))}]", "arm.force_limit_n=150",
)  # fmt: skip


def _simulator_at_start(setup):
    """The simulator's state after its start (t = 0: measured, tared) and after tick 0 (its
    first arm command), on the parameters of the runtime's setup."""
    k = setup.params
    st_a = _one(loop.init_sim_state(setup.arm.n, setup.scenario.vehicle.hysteresis))
    p_a = _one(k.p)
    log = np.full((k.rows, len(SIGNALS)), np.nan)
    loop.run_ticks(st_a, p_a, k.pushes, k.noise, log, 0)  # start only
    start = st_a.copy()
    loop.run_ticks(st_a, p_a, k.pushes, k.noise, log, 1)  # tick 0: the controllers' step
    return start[0], np.array(st_a[0].arm.u)


def _seen(arm_state, setup, kin, w):
    """What a law with this arm state sees of the reading w at the kinematics kin."""
    out = np.zeros(6)
    ticks.contact_wrench_tick(records.one(arm_state), records.one(setup.params.p), kin,
                              np.ascontiguousarray(w, dtype=float), out)  # fmt: skip
    return out


def _node_first_tick(setup, cfg, sim):
    """The arm node's first tick on the simulator's measured state at t = 0."""
    clock, bus = FakeClock(10**9), MemoryBus()
    node = ArmNode(cfg, setup, bus.transport("arm"), clock)
    plant = Peer(bus, "plant", clock)
    ps = sim.plant
    w = np.array(ps.w_meas)
    js = JointState(np.array(ps.q_meas), np.array(ps.q_dot))
    odom = Odometry(_planar(ps), _planar_rate(ps), 0.0)
    node.compute(0, js, (0, odom), (0, WrenchStamped(w[:3], w[3:], 0, 0, 0.0)))
    (u,) = [m.velocity for h, m in plant.received() if h.type == MsgType.ARM_CMD]
    return node, w, np.asarray(u)


def _setup(*overrides):
    """line-approach: the tool starts in free water, 20 mm off the plane (only the tool and
    the bias load the sensor at t = 0)."""
    s = load_scenario_with_overrides("line-approach", ["duration_s=1", *SCENARIO, *overrides])
    return build_setup(s)


@pytest.fixture(scope="module")
def setups():
    return _setup("tool.tare_at_start=true"), _setup()


def test_the_arm_node_tares_as_the_simulator_does(cfg, setups):
    tared, _ = setups
    sim, u_sim = _simulator_at_start(tared)
    assert np.any(np.array(sim.arm.tare) != 0.0)  # the simulator tared
    node, w, u = _node_first_tick(tared, cfg, sim)
    np.testing.assert_allclose(node.st[0]["tare"], sim.arm.tare, rtol=0, atol=1e-9)
    np.testing.assert_allclose(node.st[0]["tare"], BIAS, rtol=0, atol=1e-9)  # free water
    # what the law sees now, and at another reading, is what the simulator's law sees
    kin = node.kin
    for reading in (w, w + np.array([0.0, 0.0, -20.0, 0.0, 0.1, 0.0])):
        np.testing.assert_allclose(
            _seen(node.st[0], tared, kin, reading),
            _seen(sim.arm, tared, kin, reading),
            rtol=0,
            atol=1e-9,
        )
    np.testing.assert_allclose(u, u_sim, rtol=0, atol=1e-9)  # the same first command
    assert not node.tare_due  # taken once: later ticks do not tare again


def test_without_the_tare_the_law_sees_the_bias(cfg, setups):
    tared, plain = setups
    sim_t, _ = _simulator_at_start(tared)
    sim_p, u_sim = _simulator_at_start(plain)
    node, w, u = _node_first_tick(plain, cfg, sim_p)
    assert np.all(node.st[0]["tare"] == 0.0)
    seen = _seen(node.st[0], plain, node.kin, w)
    seen_tared = _seen(sim_t.arm, tared, node.kin, w)
    # at rest in free water only the tool loads the sensor: the difference is the bias
    np.testing.assert_allclose(seen - seen_tared, BIAS, rtol=0, atol=1e-9)
    np.testing.assert_allclose(u, u_sim, rtol=0, atol=1e-9)  # as the untared simulator


def test_a_reset_keeps_the_tare(cfg, setups):
    tared, _ = setups
    sim, _ = _simulator_at_start(tared)
    node, _, _ = _node_first_tick(tared, cfg, sim)
    before = node.st[0]["tare"].copy()
    assert np.any(before != 0.0)
    node.st[0]["fault"] = 1  # a latched stop whose cause is gone
    node.on_reset(FaultReset(""))
    assert node.st[0]["fault"] == 0
    np.testing.assert_array_equal(node.st[0]["tare"], before)


def test_the_tare_is_warmed_up_with_the_ticks_argument_types(cfg, setups, monkeypatch):
    """``_warm_up`` loads the tick's entry (which tares, ``arm_node_tick``) with the argument
    types of the first tick's call, the tare's included, so that call compiles nothing
    (recorded in this process: what numba types each call with; test_warm_up.py checks the
    compiled signatures themselves)."""
    import numba

    tared, _ = setups
    sim, _ = _simulator_at_start(tared)
    calls, tick = [], ticks.arm_node_tick

    def recorded(*args):
        calls.append(tuple(numba.typeof(a) for a in args))
        return tick(*args)

    monkeypatch.setattr(ticks, "arm_node_tick", recorded)
    clock, bus = FakeClock(10**9), MemoryBus()
    node = ArmNode(cfg, tared, bus.transport("arm"), clock)  # warms up in __init__
    assert len(calls) == 1
    Peer(bus, "plant", clock)
    ps = sim.plant
    w = np.array(ps.w_meas)
    js = JointState(np.array(ps.q_meas), np.array(ps.q_dot))
    odom = Odometry(_planar(ps), _planar_rate(ps), 0.0)
    node.compute(0, js, (0, odom), (0, WrenchStamped(w[:3], w[3:], 0, 0, 0.0)))
    assert not node.tare_due  # the first tick tared
    node.compute(1, js, (0, odom), (0, WrenchStamped(w[:3], w[3:], 1, 0, 0.0)))
    assert len(calls) == 3  # one call a tick
    assert calls[1] == calls[0] and calls[2] == calls[0]


def test_a_bad_first_sample_is_not_taken_for_the_tare(cfg, setups):
    """A non-finite first sample leaves the tare due; the first good one is taken (the pose
    barely moves in one arm period at rest, so the offset is still the bias)."""
    tared, _ = setups
    sim, _ = _simulator_at_start(tared)
    clock, bus = FakeClock(10**9), MemoryBus()
    node = ArmNode(cfg, tared, bus.transport("arm"), clock)
    Peer(bus, "plant", clock)
    ps = sim.plant
    w = np.array(ps.w_meas)
    js = JointState(np.array(ps.q_meas), np.array(ps.q_dot))
    odom = Odometry(_planar(ps), _planar_rate(ps), 0.0)
    nan = np.full(3, np.nan)
    node.compute(0, js, (0, odom), (0, WrenchStamped(nan, w[3:], 0, 0, 0.0)))
    assert node.tare_due and np.all(node.st[0]["tare"] == 0.0)
    k = tared.n_arm
    node.compute(k, js, (k, odom), (k, WrenchStamped(w[:3], w[3:], 0, 1, k * tared.dt)))
    assert not node.tare_due
    np.testing.assert_allclose(node.st[0]["tare"], BIAS, rtol=0, atol=1e-9)


def _planar(ps) -> np.ndarray:
    """The planar pose (x, y, heading of D.1) of the plant record's measured navigation."""
    R = ps.R_wv_meas
    return np.array([ps.x_w_meas[0], ps.x_w_meas[1], heading(tuple(R))])


def _planar_rate(ps) -> np.ndarray:
    """(x_dot, y_dot, yaw rate) of the plant record's measured navigation."""
    return np.array([ps.v_w_meas[0], ps.v_w_meas[1], ps.omega_w_meas[2]])
