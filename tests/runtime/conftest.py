"""Helpers for the runtime's tests: a short line-contact, nodes on an in-memory bus with a
fake clock, and a stand-in peer that frames messages as another node would."""

from __future__ import annotations

import numpy as np
import pytest

from uvms.runtime.clock import FakeClock
from uvms.runtime.config import RuntimeConfig
from uvms.runtime.messages import Decoder, Encoder, Heartbeat
from uvms.runtime.setup import build_setup
from uvms.runtime.transport import MemoryBus
from uvms.scenarios import load_scenario_with_overrides

ENDPOINTS = {"plant": "127.0.0.1:1", "arm": "127.0.0.1:2", "vehicle": "127.0.0.1:3"}


class Peer:
    """Sends as ``node`` on the bus and reads what arrives for ``node``."""

    def __init__(self, bus: MemoryBus, node: str, clock: FakeClock) -> None:
        self.tr, self.enc, self.dec = bus.transport(node), Encoder(node), Decoder()
        self.clock = clock

    def send(self, topic: str, msg, tick: int = 0) -> bytes:
        data = self.enc.encode(msg, tick, self.clock.now_ns())
        self.tr.send(topic, data)
        return data

    def received(self) -> list:
        out = []
        while (d := self.tr.recv(0)) is not None:
            got = self.dec.decode(d)
            if got is not None:
                out.append(got)
        return out


def make_setup(*overrides: str):
    return build_setup(load_scenario_with_overrides("line-contact", ["duration_s=1", *overrides]))


@pytest.fixture(scope="session")
def setup_1s():
    return make_setup()


@pytest.fixture
def cfg():
    return RuntimeConfig(scenario="unused", endpoints=ENDPOINTS)


def started_plant(setup, cfg, cls=None):
    """A PlantNode on a bus with peers 'arm' and 'vehicle' already heard, started at t = 0."""
    from uvms.runtime.plant_node import PlantNode

    clock, bus = FakeClock(10**9), MemoryBus()
    node = (cls or PlantNode)(cfg, setup, bus.transport("plant"), clock)
    arm, veh = Peer(bus, "arm", clock), Peer(bus, "vehicle", clock)
    arm.send("heartbeat", Heartbeat(Heartbeat.WAITING))
    veh.send("heartbeat", Heartbeat(Heartbeat.WAITING))
    node.start()
    return node, clock, arm, veh


def zeros(n):
    return np.zeros(n)
