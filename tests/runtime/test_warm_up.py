"""Each node loads its compiled entry points before the run's clock starts: the first real
tick must not compile a new specialisation (in a fresh checkout that is seconds of compile
inside a 7 ms period; before this test, `health_tick` and the vehicle tick with its
navigation arguments were compiled after the epoch, and the first `uvms up` of a fresh clone
overran and latched)."""

from __future__ import annotations

import numpy as np
import pytest
from runtime_support import Peer, make_setup, started_plant

import uvms.control.ticks as ticks
import uvms.sim.plant as sim_plant
from uvms.runtime.arm_node import ArmNode
from uvms.runtime.clock import FakeClock
from uvms.runtime.messages import ContactReference, JointState, Odometry, WrenchStamped
from uvms.runtime.setup import build_setup
from uvms.runtime.transport import MemoryBus
from uvms.runtime.vehicle_node import VehicleNode
from uvms.scenarios import load_scenario_with_overrides


def _signatures() -> dict[str, int]:
    """How many specialisations each entry point of the nodes has compiled or loaded."""
    found = {}
    for module in (ticks, sim_plant):
        for name in dir(module):
            d = getattr(module, name)
            if hasattr(d, "signatures") and hasattr(d, "py_func"):
                found[f"{module.__name__}.{name}"] = len(d.signatures)
    return found


def _inputs(setup):
    st = setup.plant().initial_state(setup.q0, setup.eta0)
    w = np.asarray(st.reading_wrench)
    return (JointState(st.q, st.q_dot), (0, Odometry(st.eta, st.eta_dot, 0.0)),
            (0, WrenchStamped(w[:3], w[3:], 0, 0, 0.0)))  # fmt: skip


def _grown(before: dict[str, int]) -> list[str]:
    after = _signatures()
    return [n for n, c in after.items() if c > before.get(n, 0)]


@pytest.mark.parametrize("scenario", ["line-contact", "unknown-plane"])
@pytest.mark.parametrize("cls, role", [(ArmNode, "arm"), (VehicleNode, "vehicle")])
def test_a_controller_nodes_first_tick_compiles_nothing(cfg, cls, role, scenario):
    """Both coordinations: under unknown-plane's ("contact") the arm's tick runs the
    coordination and sends its ContactReference, and the vehicle's first tick runs on the
    arm's reference (vehicle_contact_tick), as it arrives over the bus."""
    setup = make_setup() if scenario == "line-contact" else build_setup(
        load_scenario_with_overrides(scenario, ["duration_s=1"]))  # fmt: skip
    clock, bus = FakeClock(10**9), MemoryBus()
    node = cls(cfg, setup, bus.transport(role), clock)  # warms up in __init__
    Peer(bus, "plant", clock)
    arm = Peer(bus, "arm", clock)
    node.epoch_ns = clock.now_ns()  # as start() sets it once the peers are heard
    js, odom, wrench = _inputs(setup)
    k = 0
    if role == "vehicle" and scenario == "unknown-plane":
        x = np.asarray(setup.x_e0_w, dtype=float)
        arm.send("contact", ContactReference(1, x, np.array([-1.0, 0.0, 0.0]),
                                             np.eye(3).ravel()), 0)  # fmt: skip
        node.poll(0.0)
        assert node.contact_refs
        k = setup.n_arm  # the arm's reference of the state before
    before = _signatures()
    node.compute(k, js, odom, wrench)
    assert _grown(before) == []


def test_the_plant_node_compiles_before_its_epoch(cfg, monkeypatch):
    """start() waits for the peers, then sets the epoch: what the plant's ticks need is
    loaded by then."""
    from uvms.runtime.plant_node import PlantNode

    setup = make_setup()
    at_wait = {}
    wait = PlantNode.wait_for_peers

    def wait_and_count(self, running=False):
        at_wait.update(_signatures())  # the last moment before the epoch
        return wait(self, running)

    monkeypatch.setattr(PlantNode, "wait_for_peers", wait_and_count)
    node, clock, arm, veh = started_plant(setup, cfg)
    for _ in range(2 * setup.n_arm):
        node.step_tick()
    assert at_wait and _grown(at_wait) == []
