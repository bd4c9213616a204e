"""Both transports on loopback: what a node publishes reaches exactly its subscribers."""

from __future__ import annotations

import time

import pytest
from runtime_support import KEY, rt_config

from uvms.runtime.config import RuntimeConfig, config_to_toml, load_config
from uvms.runtime.supervisor import free_ports
from uvms.runtime.topics import SUBSCRIPTIONS
from uvms.runtime.transport import make_transport


def _recv_all(tr, timeout_s=2.0, n=1):
    got, t_end = [], time.monotonic() + timeout_s
    while len(got) < n and time.monotonic() < t_end:
        d = tr.recv(0.05)
        if d is not None:
            got.append(d)
    return got


@pytest.mark.parametrize("kind", ["udp", "zenoh"])
def test_publish_reaches_the_subscribers_only(kind):
    ports = free_ports(3)
    eps = {n: ("127.0.0.1", p) for n, p in zip(("plant", "arm", "vehicle"), ports, strict=True)}
    trs = {n: make_transport(kind, n, eps) for n in eps}
    try:
        if kind == "zenoh":  # sessions find each other on the listed endpoints
            t_end = time.monotonic() + 10
            while time.monotonic() < t_end:
                trs["plant"].send("heartbeat", b"ping")
                if _recv_all(trs["arm"], 0.1) and _recv_all(trs["vehicle"], 0.1):
                    break
        for tr in trs.values():
            while tr.recv(0.05) is not None:
                pass
        trs["plant"].send("joint_state", b"state-1")
        assert _recv_all(trs["arm"]) == [b"state-1"]
        assert _recv_all(trs["vehicle"]) == [b"state-1"]
        trs["arm"].send("arm_cmd", b"cmd-1")
        assert _recv_all(trs["plant"]) == [b"cmd-1"]
        assert _recv_all(trs["vehicle"], 0.3) == []  # not subscribed to arm_cmd
        assert "arm_cmd" not in SUBSCRIPTIONS["vehicle"]
    finally:
        for tr in trs.values():
            tr.close()


def test_unknown_transport_is_refused():
    with pytest.raises(ValueError, match="transport"):
        make_transport("carrier-pigeon", "arm", {})


def test_config_round_trip_and_errors(tmp_path):
    eps = {"plant": "127.0.0.1:7000", "arm": "10.0.0.2:7001", "vehicle": "10.0.0.3:7002"}
    c = RuntimeConfig(scenario="sc.toml", transport="udp", endpoints=eps, command_delay_ticks=5)
    p = tmp_path / "rt.toml"
    p.write_text(config_to_toml(c))
    back = load_config(p)
    assert back.endpoints["arm"] == ("10.0.0.2", 7001)
    assert back.command_delay_ticks == 5 and back.transport == "udp"
    assert back.scenario == str(tmp_path / "sc.toml")  # relative to the file
    for text, field in [
        ('[runtime]\nscenario = "s"\ntransport = "tcp"\n', "runtime.transport"),
        ('[runtime]\nscenario = "s"\nbogus = 1\n', "runtime.bogus"),
        ('[runtime]\nscenario = "s"\n[runtime.endpoints]\nplant = "x"\n', "endpoints.plant"),
        (
            '[runtime]\nscenario = "s"\n[runtime.endpoints]\nplant = "h:1"\narm = "h:2"\n',
            "endpoints.vehicle",
        ),
        ("[runtime]\n", "runtime.scenario"),
    ]:
        p.write_text(text)
        with pytest.raises(ValueError, match=field):
            load_config(p)


def test_send_reset_reaches_the_nodes_as_the_tool():
    from uvms.runtime.messages import NODE_IDS, Decoder, FaultReset
    from uvms.runtime.tool import send_reset

    ports = free_ports(3)
    eps = {n: f"127.0.0.1:{p}" for n, p in zip(("plant", "arm", "vehicle"), ports, strict=True)}
    cfg = rt_config(scenario="s", transport="udp", endpoints=eps)
    plant = make_transport("udp", "plant", cfg.endpoints)
    try:
        send_reset(cfg, "ARM_CMD_LATCHED", repeat=2, gap_s=0.0)
        got = [Decoder(KEY, cfg.session_id).decode(d) for d in _recv_all(plant, n=2)]
    finally:
        plant.close()
    assert len(got) == 2
    h, msg = got[0]
    assert h.node == NODE_IDS["tool"] and msg == FaultReset("ARM_CMD_LATCHED")
