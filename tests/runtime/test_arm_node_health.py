"""The runtime judges force samples by their own data, as the simulator does (issue 13,
docs/safety.md): the sample's timestamp, not the message's tick; a persistent bad sample is
escalated to a protective stop; the force limit applies to every trusted channel; and the
plant node applies the scenario's [[faults]] with the simulator's kernel."""

from __future__ import annotations

import numpy as np
import pytest
from runtime_support import Peer, make_setup, started_plant

from uvms.runtime.arm_node import ArmNode
from uvms.runtime.clock import FakeClock
from uvms.runtime.messages import JointState, MsgType, Odometry, WrenchStamped
from uvms.runtime.transport import MemoryBus


@pytest.fixture(scope="module")
def setup():
    return make_setup("sensor.saturation=[15,15,15,0,0,0]", "arm.sensor_hold_s=0.1")


def _node(setup, cfg):
    clock, bus = FakeClock(10**9), MemoryBus()
    return ArmNode(cfg, setup, bus.transport("arm"), clock), Peer(bus, "plant", clock)


def _inputs(setup):
    st = setup.plant().initial_state(setup.q0, setup.eta0)
    return JointState(st.q, st.q_dot), Odometry(st.eta, st.eta_dot)


def _tick(node, plant, js, odom, k, w, sat=0, count=None, t_sample=None):
    dt = node.setup.dt
    msg = WrenchStamped(w[:3], w[3:], sat, k if count is None else count,
                        k * dt if t_sample is None else t_sample)  # fmt: skip
    node.compute(k, js, (k, odom), (k, msg))
    got = [m for h, m in plant.received() if h.type == MsgType.ARM_CMD]
    return got[-1].velocity if got else None


def test_the_age_is_the_samples_own(setup, cfg):
    """The plant stamped each wrench with its current tick, so an old sample in a new
    message looked fresh (the issue). Here the message is current, the sample 4 periods old."""
    node, plant = _node(setup, cfg)
    js, odom = _inputs(setup)
    n = setup.n_arm
    _tick(node, plant, js, odom, 0, np.zeros(6))
    k = 4 * n
    for j in range(n, k + 1, n):
        _tick(node, plant, js, odom, j, np.zeros(6), count=0, t_sample=0.0)
    assert "FORCE_STALE" in node.faults.active and node.holding


@pytest.mark.parametrize(
    ("w", "sat", "code"),
    [
        ([0, 0, -15.0, 0, 0, 0], 0b100, "ARM_SENSOR_SATURATED"),
        ([0, 0, np.nan, 0, 0, 0], 0, "ARM_SENSOR"),
    ],
)
def test_a_persistent_bad_sample_is_escalated_to_a_stop(setup, cfg, w, sat, code):
    """FORCE_NAN stayed raised for 49 periods and counting (the issue): now a hold longer
    than arm.sensor_hold_s (0.1 s here), or more than 3 non-finite frames, stops the arm."""
    node, plant = _node(setup, cfg)
    js, odom = _inputs(setup)
    n = setup.n_arm
    _tick(node, plant, js, odom, 0, np.zeros(6))
    u, k = None, 0
    for _ in range(30):  # 30 periods: 0.21 s
        k += n
        u = _tick(node, plant, js, odom, k, np.array(w, float), sat)
        if code in node.faults.active:
            break
    assert code in node.faults.active
    assert u is not None and np.all(u == 0.0)
    assert k * setup.dt <= 0.1 + 4 * 0.007


def test_the_force_limit_applies_to_every_trusted_channel(setup, cfg):
    """400 N on f_z together with a NaN torque raised only FORCE_NAN (the issue)."""
    node, plant = _node(make_setup(), cfg)
    js, odom = _inputs(node.setup)
    _tick(node, plant, js, odom, 0, np.zeros(6))
    u = _tick(node, plant, js, odom, node.setup.n_arm, np.array([0, 0, -400.0, np.nan, 0, 0]))
    assert "FORCE_NAN" in node.faults.active
    assert "ARM_FORCE_LIMIT" in node.faults.active
    assert u is not None and np.all(u == 0.0)


def test_the_plant_node_applies_the_scenarios_faults(cfg):
    """[[faults]] in the runtime: the plant node publishes what the simulator's controllers
    read (the same kernel), with the sample's counter and timestamp."""
    s = make_setup(
        'faults.0.kind="sensor_nan"',
        "faults.0.start_s=0.02",
        "faults.0.duration_s=1",
        'faults.1.kind="nav_freeze"',
        "faults.1.start_s=0.02",
        "faults.1.duration_s=1",
    )
    node, clock, arm, veh = started_plant(s, cfg)
    for _ in range(5 * s.n_arm):
        node.step_tick()
    msgs = [(h, m) for h, m in arm.received()]
    wr = [(h.tick, m) for h, m in msgs if h.type == MsgType.WRENCH]
    od = [(h.tick, m) for h, m in msgs if h.type == MsgType.ODOMETRY]
    for tick, m in wr:
        t = tick * s.dt
        assert m.count > 0 or tick == 0
        assert m.t_sample == pytest.approx(t, abs=1.0 / 8000 + 1e-12)
        assert np.all(np.isnan(m.wrench)) == (t >= 0.02)
    for tick, m in od:
        t = tick * s.dt
        # measured when published (every arm period, as the simulator's controllers read
        # it): frozen at the last publication before 0.02 s, tick 14
        assert m.t_nav == pytest.approx(t if t < 0.02 else 0.014, abs=1e-12)


@pytest.mark.parametrize("how", ["nan", "stale"])
def test_bad_odometry_holds_the_arm_instead_of_stopping_it(setup, cfg, how):
    """A NaN pose made the arm's law diverge (a stop); stale odometry went unseen. Now the
    force axes hold (the kinematics on the last finite pose), as in the simulator: a NaN
    velocity at once (arm_step_full), navigation older than vehicle.nav_stale_periods at the
    vehicle tick that finds it so (the vehicle controller's verdict, nav_check, which
    controller_tick reads), held until the next vehicle tick. The samples are live (noisy),
    so the hold is the navigation's, not the force sensor's (sensor_health 0)."""
    node, plant = _node(make_setup(), cfg)
    s = node.setup
    js, odom = _inputs(s)
    n = s.n_arm
    rng = np.random.default_rng(5)

    def live(k):
        w = rng.normal(0.0, [0.5, 0.5, 0.5, 0.02, 0.02, 0.02])
        return WrenchStamped(w[:3], w[3:], 0, k, k * s.dt)

    node.compute(0, js, (0, odom), (0, live(0)))
    k = n
    bad = Odometry(np.full(3, np.nan), np.full(3, np.nan), 0.0)
    if how == "stale":
        bad = Odometry(odom.eta, odom.eta_dot, 0.0)  # stamped at t = 0
        k = 4 * s.n_veh  # 0.56 s later, a vehicle tick: more than 3 vehicle periods
        for j in range(n, k - n, n):  # (the joint states and wrenches go on)
            node.compute(j, js, (j, Odometry(odom.eta, odom.eta_dot, j * s.dt)), (j, live(j)))
        assert node.st[0]["hold"] == 0.0
        # stale from 0.42 s on, but the verdict is the vehicle controller's, at its ticks
        j = k - n
        node.compute(j, js, (j, bad), (j, live(j)))
        assert node.st[0]["hold"] == 0.0
    node.compute(k, js, (k, bad), (k, live(k)))
    u = [m for h, m in plant.received() if h.type == MsgType.ARM_CMD][-1].velocity
    assert "ARM_TASK_VELOCITY" not in node.faults.active
    assert np.all(np.isfinite(u)) and node.st[0]["hold"] == 1.0
    assert node.st[0]["fault"] == 0 and node.st[0]["health"] == 0
    if how == "stale":  # held between vehicle ticks, as the simulator holds st.veh.nav_invalid
        j = k + n
        node.compute(j, js, (j, Odometry(odom.eta, odom.eta_dot, j * s.dt)), (j, live(j)))
        assert node.st[0]["hold"] == 1.0


def test_the_vehicle_node_holds_on_bad_odometry_and_recovers(setup_1s, cfg):
    """NaN odometry: the vehicle node raises NAV_INVALID with tau = 0, and clears it when
    good odometry returns (tau finite again)."""
    from uvms.runtime.vehicle_node import VehicleNode

    s = setup_1s
    node = VehicleNode(cfg, s, MemoryBus().transport("vehicle"), FakeClock(10**9))
    node.epoch_ns = 10**9  # (as start() sets it, without waiting for peers)
    js, odom = _inputs(s)
    w = WrenchStamped(np.zeros(3), np.zeros(3))
    bad = Odometry(np.full(3, np.nan), np.full(3, np.nan), 0.0)
    node.compute(0, js, (0, bad), (0, w))
    assert "NAV_INVALID" in node.faults.active and np.all(node.tau == 0.0)
    k = s.n_veh
    node.compute(k, js, (k, Odometry(odom.eta, odom.eta_dot, k * s.dt)), (k, w))
    assert "NAV_INVALID" not in node.faults.active and np.all(np.isfinite(node.tau))
    assert np.all(np.isfinite(node.vst[0]["pid"]["integral"]))
