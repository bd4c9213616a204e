"""The arm node's decisions on the force samples are the kernels' (issue 22): the hold, its
reason, the trusted channels, the escalation and the command equal those of
:func:`uvms.kernels.health.arm_health` and :func:`uvms.kernels.arm.arm_step_full` run directly
on the same sample sequence; the thresholds are the scenario's (``arm.sensor_*``: stale after
2 periods, saturated after 2 samples), not the runtime's own. Driven directly with the plant's
messages built from a real plant state.

Before issue 22 the node had its own rules and hold law (``check_force`` and a second,
all-position ArmSpec): stale after 3 periods, saturated at the first sample, the tool driven
back to where the fault came. The tests that pinned those rules now pin the kernel's."""

from __future__ import annotations

import numpy as np
import pytest
from runtime_support import Peer, make_setup

from uvms.control import ticks
from uvms.faults import Fault
from uvms.frames import R_wv, pose_in_world
from uvms.kernels import records
from uvms.kernels.arm import init_arm_state
from uvms.kernels.health import arm_health
from uvms.kernels.kinematics import Kinematics
from uvms.runtime.arm_node import HOLD_CODES, ArmNode
from uvms.runtime.clock import FakeClock
from uvms.runtime.messages import JointState, MsgType, Odometry, WrenchStamped
from uvms.runtime.transport import MemoryBus

SAT = "sensor.saturation=[15,15,15,0,0,0]"


@pytest.fixture(scope="module")
def sat_setup():
    return make_setup(SAT)


def _node(setup, cfg):
    clock, bus = FakeClock(10**9), MemoryBus()
    node = ArmNode(cfg, setup, bus.transport("arm"), clock)
    return node, Peer(bus, "plant", clock)


def _state(setup):
    st = setup.plant().initial_state(setup.q0, setup.eta0)
    return (JointState(st.q, st.q_dot), Odometry(st.eta, st.eta_dot),
            np.asarray(st.reading_wrench))  # fmt: skip


def _tool_velocity_along_force_axis(setup, q, eta, u):
    """v (m/s) of the tool along the wrist z (the force axis) for joint rates u, in w."""
    R_wb = R_wv(eta[2]) @ setup.mounting.R_vb
    J = setup.arm.jacobian(q, point="tool")
    v_w = R_wb @ (J[:3] @ u)
    R_wp = R_wb @ setup.arm.fk_wrist(q)[:3, :3]
    return float(R_wp[:, 2] @ v_w)


def _command(node, plant, js, odom, w, k, sat=0, count=-1, t_sample=np.nan, k_w=None):
    """The node's command on the state of tick k with the sample w (6,) (its flags, counter
    and time; by default unknown: the message's tick dates it)."""
    msg = WrenchStamped(w[:3], w[3:], sat, count, t_sample)
    node.compute(k, js, (k, odom), (k if k_w is None else k_w, msg))
    got = [m for h, m in plant.received() if h.type == MsgType.ARM_CMD]
    return got[-1].velocity if got else None


def _noisy(rng, base=None):
    """A live sample: noise on every channel (as the sensor's, so never frozen)."""
    w = np.zeros(6) if base is None else np.array(base, dtype=float)
    return w + rng.normal(0.0, [0.5, 0.5, 0.5, 0.02, 0.02, 0.02])


def _script(n):
    """The sample sequence of the test below: (k, what) per arm tick, n plant ticks a period.
    good; nan; sat (the z channel flagged); old (the last good sample again: counter and
    timestamp unchanged); stuck (the counter stopped, the timestamp on); same (the reading
    bit for bit, counter and timestamp on); a time gap of 4 periods; nan to the stop."""
    what = (["good"] * 5 + ["nan"] + ["good"] * 4
            + ["sat"] + ["good"] + ["sat"] * 2 + ["good"] + ["sat"] * 4 + ["good"] * 5
            + ["old"] * 4 + ["good"] * 4 + ["stuck"] + ["good"] * 4
            + ["same"] * 11 + ["good"] * 4 + ["gap"] + ["good"] * 4 + ["nan"] * 5)  # fmt: skip
    k, out = 0, []
    for w in what:
        k += 4 * n if w == "gap" else (n if out else 0)
        out.append((k, w))
    return out


def test_the_nodes_health_and_hold_are_the_kernels(sat_setup, cfg):
    """Tick for tick: the node's hold, reason, trusted channels, fault and command equal those
    of arm_health then the arm tick (ticks.arm_tick: arm_step_full) run on their own state,
    and the node names each hold by the kernel's reason (FORCE_*), clears it when the hold
    ends and raises the escalated stop as ARM_<NAME>."""
    setup = sat_setup
    node, plant = _node(setup, cfg)
    js, odom, _ = _state(setup)
    n, dt, T = setup.n_arm, setup.dt, setup.scenario.arm.period_s
    q = np.ascontiguousarray(js.position, dtype=float)
    p = records.one(setup.params.p)
    ref_st = records.one(init_arm_state(setup.arm.n))
    kin = records.one(records.record(Kinematics()))
    ticks.kinematics(kin, p, q, np.ascontiguousarray(odom.eta, dtype=float))
    ref, out, R = np.zeros(ticks.REF_SIZE), np.zeros(ticks.ARM_OUT_SIZE), np.zeros(9)
    rng = np.random.default_rng(7)
    last = None  # the last fresh sample: (w, count, t_sample)
    seen = []
    for k, what in _script(n):
        t = k * dt
        w, count, t_s, bits = _noisy(rng), 8 * k, t - 1e-4, 0
        if what == "nan":
            w[2] = np.nan
        elif what == "sat":
            w[2], bits = -15.0, 0b100
        elif what == "old":
            w, count, t_s = last
        elif what == "stuck":
            count = last[1]
        elif what == "same":
            w = last[0].copy()
        if what not in ("old", "same"):
            last = (w, count, t_s)
        sat = np.array([float((bits >> i) & 1) for i in range(6)])
        nav = Odometry(odom.eta, odom.eta_dot, t)
        u = _command(node, plant, js, nav, w, k, bits, count, t_s)
        # the kernels themselves, on their own state
        arm_health(ref_st[0], p[0], tuple(w.tolist()), sat, float(count), t_s, t)
        ticks.reference_at(p, t, ref)
        ticks.arm_tick(ref_st, p, kin, q, np.zeros(3), w, ref, np.zeros(3), False, out, R)
        a, b = node.st[0], ref_st[0]
        for name in ("hold", "health", "fault", "fault_value", "n_bad", "held"):
            assert a[name] == b[name], (k, what, name)
        assert np.array_equal(a["trusted"], b["trusted"]), (k, what)
        assert np.array_equal(u, b["u"]) and np.array_equal(a["u"], b["u"]), (k, what)
        active = {c for c in node.faults.active if c in HOLD_CODES.values()}
        if b["hold"] and int(b["health"]) in HOLD_CODES:
            assert HOLD_CODES[int(b["health"])] in active, (k, what)
        if not b["hold"]:
            assert not active, (k, what)
        seen.append((what, bool(b["hold"]), int(b["health"])))
    # the kernel's thresholds, not the runtime's old ones: the first two saturated samples do
    # not hold, the third does (old: the first); a sample more than 2 periods old is stale
    # (old: 3), here 2 periods and 0.1 ms
    sat_holds = [h for w, h, _ in seen if w == "sat"]
    assert sat_holds == [False, False, False, False, False, True, True], sat_holds
    old = [(h, c) for w, h, c in seen if w == "old"]
    assert old == [(False, 0)] + [(True, int(Fault.SENSOR_STALE))] * 3
    assert T == 7 * dt and setup.scenario.arm.sensor_stale_periods == 2
    reasons = {c for _, _, c in seen}
    assert {int(Fault.SENSOR), int(Fault.SENSOR_SATURATED), int(Fault.SENSOR_STALE),
            int(Fault.SENSOR_FROZEN), int(Fault.TIME_GAP)} <= reasons  # fmt: skip
    # the end: more than arm.sensor_max_bad_frames (3) non-finite frames, a latched stop
    assert node.st[0]["fault"] == int(Fault.SENSOR) and "ARM_SENSOR" in node.faults.active
    assert np.all(node.u == 0.0)


@pytest.mark.parametrize(
    "case, code",
    [("nan", "FORCE_NAN"), ("saturated", "FORCE_SATURATED"), ("stale", "FORCE_STALE")],
)
def test_bad_force_samples_hold_the_force_axes(sat_setup, cfg, case, code):
    """A bad sample holds the force axes (no motion along the force axis), by the kernel's
    rule: a NaN at once, a saturated channel from its third sample, a sample older than
    arm.sensor_stale_periods (2) periods; arm.sensor_recover_samples (3) good new samples
    end the hold and force control resumes."""
    setup = sat_setup
    node, plant = _node(setup, cfg)
    js, odom, _ = _state(setup)
    rng = np.random.default_rng(1)
    n = setup.n_arm
    # no measured force while 10 N is wanted: force control drives the tool along z
    u = _command(node, plant, js, odom, _noisy(rng), 0)
    v_force = _tool_velocity_along_force_axis(setup, js.position, odom.eta, u)
    assert abs(v_force) > 1e-3
    k = n
    if case == "nan":
        bad = _noisy(rng)
        bad[2] = np.nan
        u = _command(node, plant, js, odom, bad, k)
    elif case == "saturated":
        for i in range(3):
            bad = _noisy(rng, [0, 0, -15.0, 0, 0, 0])
            u = _command(node, plant, js, odom, bad, k, sat=0b100)
            assert node.holding == (i == 2)  # more than arm.sensor_saturated_samples (2)
            k += n
        k -= n
    else:  # the sample of tick 0 again (counter 0, t_sample 0) while the states go on
        w0 = _noisy(rng)
        for periods in (1, 2, 3):
            u = _command(node, plant, js, odom, w0, k, count=0, t_sample=0.0)
            assert node.holding == (periods == 3)  # older than 2 periods
            k += n
        k -= n
    assert code in node.faults.active and node.holding
    assert u is not None and np.all(np.isfinite(u))
    v_hold = _tool_velocity_along_force_axis(setup, js.position, odom.eta, u)
    assert abs(v_hold) < 1e-9  # the force axis stands still
    for i in range(setup.scenario.arm.sensor_recover_samples):
        k += n
        u = _command(node, plant, js, odom, _noisy(rng), k)
        assert node.holding == (i < setup.scenario.arm.sensor_recover_samples - 1)
    assert code not in node.faults.active
    cleared = [e for e in node.faults.events if e["code"] == code and not e["active"]]
    assert len(cleared) == 1
    v_back = _tool_velocity_along_force_axis(setup, js.position, odom.eta, u)
    assert abs(v_back) > 1e-3


def test_while_holding_the_force_axis_stands_still(setup_1s, cfg):
    """The kernel's hold (hybrid_law): the force PID is not stepped and its integrator stays
    frozen, so the tool does not move along the force axis, even displaced along it (the
    removed all-position hold law drove it back to where the fault came); the other axes
    keep their position control."""
    setup = setup_1s
    node, plant = _node(setup, cfg)
    js, odom, w = _state(setup)
    rng = np.random.default_rng(3)
    nan = np.full(6, np.nan)
    _command(node, plant, js, odom, _noisy(rng, w), 0)
    _command(node, plant, js, odom, nan, 7)
    integral = node.st[0]["pid_f"]["integral"].copy()
    q2 = js.position.copy()
    q2[1] += 0.01  # moves the tool, along the force axis too
    js2 = JointState(q2, js.velocity)
    x0 = pose_in_world(setup.arm.fk(js.position), odom.eta, setup.mounting)[:3, 3]
    x2 = pose_in_world(setup.arm.fk(q2), odom.eta, setup.mounting)[:3, 3]
    R_wb = R_wv(odom.eta[2]) @ setup.mounting.R_vb
    z = R_wb @ setup.arm.fk_wrist(q2)[:3, :3][:, 2]
    assert abs(z @ (x2 - x0)) > 1e-4
    u = _command(node, plant, js2, odom, nan, 14)
    assert node.holding and "FORCE_NAN" in node.faults.active
    assert abs(_tool_velocity_along_force_axis(setup, q2, odom.eta, u)) < 1e-9
    assert np.array_equal(node.st[0]["pid_f"]["integral"], integral)  # frozen
    assert np.linalg.norm(u) > 1e-3  # the position axes still act


def test_a_force_over_the_limit_is_a_protective_stop_fault(cfg):
    setup = make_setup("arm.force_limit_n=50")
    node, plant = _node(setup, cfg)
    js, odom, _ = _state(setup)
    u = _command(node, plant, js, odom, np.zeros(6), 0)
    assert np.any(u != 0.0) and not node.faults.active
    w = np.zeros(6)
    w[2] = -80.0  # 80 N > 50 N: below the sensor's saturation, so not a FORCE_* fault
    u = _command(node, plant, js, odom, w, setup.n_arm)
    assert "ARM_FORCE_LIMIT" in node.faults.active  # the law's typed fault, by its name
    assert "protective stop" in node.faults.active["ARM_FORCE_LIMIT"]
    assert "80.0 N > arm.force_limit_n = 50 N" in node.faults.active["ARM_FORCE_LIMIT"]
    assert u is not None and np.all(u == 0.0)
    # latched: a good sample afterwards still commands nothing
    u = _command(node, plant, js, odom, np.zeros(6), 2 * setup.n_arm)
    assert np.all(u == 0.0)
