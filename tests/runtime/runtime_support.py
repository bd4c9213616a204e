"""Helpers for the runtime's tests: a short line-contact, nodes on an in-memory bus with a
fake clock, and a stand-in peer that frames messages as another node would."""

from __future__ import annotations

import os
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from uvms.runtime.auth import write_key
from uvms.runtime.clock import FakeClock
from uvms.runtime.config import RuntimeConfig
from uvms.runtime.messages import Decoder, Encoder, Heartbeat
from uvms.runtime.setup import build_setup
from uvms.runtime.transport import MemoryBus
from uvms.scenarios import load_scenario_with_overrides

ENDPOINTS = {"plant": "127.0.0.1:1", "arm": "127.0.0.1:2", "vehicle": "127.0.0.1:3"}
SESSION = "00c0ffee00c0ffee"
_KEY_DIR = Path(tempfile.mkdtemp(prefix="uvms-test-key-"))
KEY_FILE = str(_KEY_DIR / "run.key")
KEY = write_key(Path(KEY_FILE), os.urandom(32))


def rt_config(**kw) -> RuntimeConfig:
    """A RuntimeConfig with the tests' key and session (and ENDPOINTS unless given)."""
    kw.setdefault("scenario", "unused")
    kw.setdefault("endpoints", ENDPOINTS)
    return RuntimeConfig(key_file=KEY_FILE, session=SESSION, **kw)


def with_(cfg: RuntimeConfig, **kw) -> RuntimeConfig:
    return replace(cfg, **kw)


class Peer:
    """Sends as ``node`` on the bus and reads what arrives for ``node``."""

    def __init__(self, bus: MemoryBus, node: str, clock: FakeClock, key: bytes = KEY,
                 session: int = int(SESSION, 16)) -> None:  # fmt: skip
        self.tr = bus.transport(node)
        self.enc, self.dec = Encoder(node, key, session), Decoder(KEY, int(SESSION, 16))
        self.clock = clock

    def send(self, topic: str, msg, tick: int = 0) -> bytes:
        data = self.enc.encode(msg, tick, self.clock.now_ns())
        self.tr.send(topic, data)
        return data

    def received(self) -> list:
        out = []
        while (d := self.tr.recv(0)) is not None:
            out += self.dec.decode_all(d)  # a datagram may hold several frames (the state)
        return out


def make_setup(*overrides: str):
    return build_setup(load_scenario_with_overrides("line-contact", ["duration_s=1", *overrides]))


@pytest.fixture(scope="session")
def setup_1s():
    return make_setup()


@pytest.fixture
def cfg():
    return rt_config()


def started_plant(setup, cfg, cls=None):
    """A PlantNode on a bus with peers 'arm' and 'vehicle' heard and running (the start
    barrier), started at t = 0."""
    from uvms.runtime.plant_node import PlantNode

    clock, bus = FakeClock(10**9), MemoryBus()
    node = (cls or PlantNode)(cfg, setup, bus.transport("plant"), clock)
    arm, veh = Peer(bus, "arm", clock), Peer(bus, "vehicle", clock)
    arm.send("heartbeat", Heartbeat(Heartbeat.RUNNING))
    veh.send("heartbeat", Heartbeat(Heartbeat.RUNNING))
    node.start()
    return node, clock, arm, veh


def zeros(n):
    return np.zeros(n)
