"""Faults with real processes on loopback (short runs): a node killed, SIGINT/SIGTERM, and
a bounded flood of junk at a node's port over each transport."""

from __future__ import annotations

import csv
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from uvms.runtime.plant_node import PLANT_COLUMNS
from uvms.runtime.recorder import read_rows
from uvms.runtime.supervisor import run_up
from uvms.scenarios import load_scenario_with_overrides
from uvms.sim import SIGNALS

pytestmark = pytest.mark.live  # every test here starts the nodes as processes


def _wait_rows(out: Path, n_rows: int, timeout_s: float = 60.0) -> bool:
    """Wait until the plant has written n_rows rows (the run is going)."""
    path = out / "nodes" / "plant" / "rows.f64"
    t_end = time.monotonic() + timeout_s
    while time.monotonic() < t_end:
        if path.exists() and path.stat().st_size >= n_rows * len(PLANT_COLUMNS) * 8:
            return True
        time.sleep(0.02)
    return False


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def _events(faults, node, code):
    return [e for e in faults if e["node"] == node and e["code"] == code]


def _lost_for_good(faults, node, code, since_ns):
    """The node's last `code` event is a raise (never cleared) that came after since_ns
    (minus 3 periods: silence up to the kill counts). A spurious loss earlier, when the
    shared machine starved a process, is allowed if it was cleared."""
    ev = _events(faults, node, code)
    return bool(ev) and ev[-1]["active"] and ev[-1]["wall_ns"] > since_ns - 21_000_000


def test_a_killed_arm_is_noticed_and_the_plant_stops_it(tmp_path):
    killed = {}

    def killer(pids):
        def go():
            if _wait_rows(tmp_path, 100):  # 0.7 s into the run
                killed["ns"] = time.monotonic_ns()
                os.kill(pids["arm"], signal.SIGKILL)

        threading.Thread(target=go, daemon=True).start()

    s = load_scenario_with_overrides("line-contact", ["duration_s=2.5"])
    up = run_up(s, tmp_path, "udp", on_start=killer)
    assert "ns" in killed
    assert up.result.complete  # the plant ran to the end without the arm
    # ... but the run is not to be trusted whole: the arm was killed, its peer lost, latched
    assert not up.complete and "node exits arm -9" in up.reason
    assert "ARM_CMD_LATCHED (plant)" in up.reason and "PEER_LOST_ARM" in up.reason
    assert up.exits["arm"] == -signal.SIGKILL and up.exits["plant"] == 0
    f = up.faults
    for node in ("plant", "vehicle"):
        assert _lost_for_good(f, node, "PEER_LOST_ARM", killed["ns"]), node
    timeout = [e for e in _events(f, "plant", "ARM_CMD_TIMEOUT") if e["active"]]
    latch = [e for e in _events(f, "plant", "ARM_CMD_LATCHED") if e["active"]]
    assert timeout and latch and timeout[-1]["wall_ns"] < latch[-1]["wall_ns"]
    # from the 4th missing period to the latch: 16 arm periods of plant time
    assert abs(latch[-1]["t_s"] - timeout[-1]["t_s"] - 16 * 0.007) < 0.0075
    # the log: the arm's rows stop at the kill (NaN after), the plant's applied command is
    # ramped to zero and stays there once latched
    r = up.result
    u = r["u1"]
    last_arm = int(np.flatnonzero(np.isfinite(u))[-1])
    assert last_arm > 50 and np.all(np.isnan(u[last_arm + 1 :]))
    names, rows = read_rows(tmp_path / "nodes" / "plant", "rows")
    applied = rows[:, names.index("arm_u_applied_norm")]
    t = rows[:, names.index("tick")] * 0.001
    assert np.all(applied[t > latch[-1]["t_s"]] == 0.0)
    assert applied[: last_arm // 2].max() > 0.0
    print(
        f"\nkill -> PEER_LOST_ARM at the plant after "
        f"{(_events(f, 'plant', 'PEER_LOST_ARM')[-1]['wall_ns'] - killed['ns']) * 1e-6:.1f} ms, "
        f"at the vehicle after "
        f"{(_events(f, 'vehicle', 'PEER_LOST_ARM')[-1]['wall_ns'] - killed['ns']) * 1e-6:.1f} ms"
    )


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_stops_everything_cleanly_with_complete_files(tmp_path, sig):
    cmd = [
        sys.executable,
        "-m",
        "uvms",
        "up",
        "line-contact",
        "--out",
        str(tmp_path),
        "--transport",
        "udp",
        "--set",
        "duration_s=30",
    ]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert _wait_rows(tmp_path, 100)
        pids = json.loads((tmp_path / "pids.json").read_text())
        t_sig = time.monotonic_ns()
        p.send_signal(sig)
        out, err = p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert p.returncode == 1
    assert "stopped by signal" in err and "Traceback" not in err
    for pid in pids.values():
        assert not _alive(pid)
    with (tmp_path / "signals.csv").open() as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == tuple(SIGNALS)
    assert len(rows) - 1 >= 100
    assert all(len(row) == len(SIGNALS) for row in rows)
    t = np.array([float(row[0]) for row in rows[1:]])
    assert np.all(np.diff(t) > 0) and t[-1] < 30.0
    timing = json.loads((tmp_path / "timing.json").read_text())
    for node in ("plant", "arm", "vehicle"):
        assert timing[node]["exit"] == 0 and isinstance(timing[node]["period_mean_s"], float)
    faults = [json.loads(line) for line in (tmp_path / "faults.jsonl").read_text().splitlines()]
    assert _events(faults, "plant", "STOPPED")
    # the plant said it was stopping: not taken for lost
    assert not [e for e in _events(faults, "arm", "PEER_LOST_PLANT") if e["wall_ns"] > t_sig]


def _flood_udp(port: int, stop: threading.Event, sent: list, n_max: int, t_max: float):
    rng = np.random.default_rng(5)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    t_end = time.monotonic() + t_max
    try:
        while len(sent) < n_max and time.monotonic() < t_end and not stop.is_set():
            junk = rng.integers(0, 256, int(rng.integers(0, 1400)), dtype=np.uint8).tobytes()
            if len(sent) % 3 == 0:
                junk = b"UV\x01\x01" + junk  # a plausible header start
            try:
                s.sendto(junk, ("127.0.0.1", port))
            except OSError:
                pass
            sent.append(len(junk))
            if len(sent) % 200 == 0:
                time.sleep(0.005)  # bounded rate: about 30 000 packets/s at most
    finally:
        s.close()


def _flood_zenoh(port: int, stop: threading.Event, sent: list, n_max: int, t_max: float,
                 tls_dir=None):  # fmt: skip
    """Junk over Zenoh; with the run's TLS folder it connects with the plant's certificate (a
    stolen certificate, no HMAC key): Zenoh lets it put states, the nodes' frames check
    drops them."""
    import zenoh

    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("scouting/gossip/enabled", "false")
    conf.insert_json5("listen/endpoints", "[]")
    proto = "tcp"
    if tls_dir is not None:
        from uvms.runtime.zenoh_tls import tls_inserts

        for key, value in tls_inserts("plant", tls_dir).items():
            conf.insert_json5(key, value)
        proto = "tls"
    conf.insert_json5("connect/endpoints", json.dumps([f"{proto}/127.0.0.1:{port}"]))
    session = zenoh.open(conf)
    rng = np.random.default_rng(6)
    pubs = [session.declare_publisher(f"uvms/{t}") for t in ("joint_state", "wrench", "odom")]
    t_end = time.monotonic() + t_max
    try:
        while len(sent) < n_max and time.monotonic() < t_end and not stop.is_set():
            junk = rng.integers(0, 256, int(rng.integers(0, 1400)), dtype=np.uint8).tobytes()
            pubs[len(sent) % 3].put(junk)
            sent.append(len(junk))
            if len(sent) % 200 == 0:
                time.sleep(0.005)
    finally:
        session.close()


@pytest.mark.parametrize("transport", ["udp", "zenoh"])
def test_a_junk_flood_does_not_crash_a_node(tmp_path, transport):
    sent: list = []
    stop = threading.Event()
    flood = _flood_udp if transport == "udp" else _flood_zenoh

    def start(pids):
        def go():
            if _wait_rows(tmp_path, 20):
                cfg = (tmp_path / "runtime.toml").read_text()
                port = int(cfg.split('arm = "127.0.0.1:')[1].split('"')[0])
                tls = tmp_path / "tls"
                if transport == "zenoh" and tls.exists():
                    flood(port, stop, sent, 40_000, 1.5, tls)
                else:
                    flood(port, stop, sent, 40_000, 1.5)

        threading.Thread(target=go, daemon=True).start()

    s = load_scenario_with_overrides("line-contact", ["duration_s=2.5"])
    try:
        up = run_up(s, tmp_path, transport, on_start=start)
    finally:
        stop.set()
    assert len(sent) > 1000
    assert up.result.complete and up.exits == {"plant": 0, "arm": 0, "vehicle": 0}
    arm = up.timing["arm"]
    dropped = sum(arm["packets_dropped"].values())
    assert dropped > 0.5 * len(sent) if transport == "zenoh" else dropped > 100
    assert dropped <= len(sent)
    assert isinstance(arm["overruns"], int)  # reported
    # bounded: the arm still answered most states, and nothing junk was ever applied
    assert np.isfinite(up.result["u1"]).mean() > 0.5
    # no junk was ever taken for a force sample (FORCE_STALE may come: the flood can crowd
    # real samples out of the queues, and then the arm holds, as it should)
    assert not [e for e in up.faults if e["code"] in ("FORCE_NAN", "FORCE_SATURATED")]
    print(
        f"\n{transport} flood: {len(sent)} sent, {dropped} dropped by the arm "
        f"({arm['packets_dropped']}), arm overruns {arm['overruns']}, "
        f"answered {np.isfinite(up.result['u1']).mean():.1%}"
    )


def _kill_when_running(out: Path, name: str, killed: dict):
    def on_start(pids):
        def go():
            if _wait_rows(out, 100):
                killed["ns"] = time.monotonic_ns()
                os.kill(pids[name], signal.SIGKILL)

        threading.Thread(target=go, daemon=True).start()

    return on_start


def test_a_killed_vehicle_stops_the_nomad(tmp_path):
    killed: dict = {}
    s = load_scenario_with_overrides("line-contact", ["duration_s=2.5"])
    up = run_up(s, tmp_path, "udp", on_start=_kill_when_running(tmp_path, "vehicle", killed))
    assert up.result.complete and up.exits["vehicle"] == -signal.SIGKILL
    assert not up.complete and "node exits vehicle -9" in up.reason
    for node in ("plant", "arm"):
        assert _lost_for_good(up.faults, node, "PEER_LOST_VEHICLE", killed["ns"]), node
    stop = [e for e in _events(up.faults, "plant", "VEH_CMD_TIMEOUT") if e["active"]]
    assert stop and stop[-1]["wall_ns"] > killed["ns"]
    r = up.result
    after = r.t > stop[-1]["t_s"]
    assert np.all(r.columns("veh_u", "veh_v", "veh_r")[after] == 0.0)  # commanded to stop
    assert np.abs(r.columns("veh_u", "veh_v")[~after]).max() > 0.0  # it was moving before
    assert np.isfinite(r["u1"][after]).mean() > 0.5  # the arm carried on


def test_a_killed_plant_is_noticed_and_the_others_end(tmp_path):
    killed: dict = {}
    s = load_scenario_with_overrides("line-contact", ["duration_s=5"])
    up = run_up(s, tmp_path, "udp", on_start=_kill_when_running(tmp_path, "plant", killed))
    assert up.exits["plant"] == -signal.SIGKILL
    assert not up.result.complete and up.result.stop_reason == "the plant ended early"
    for node in ("arm", "vehicle"):
        assert _lost_for_good(up.faults, node, "PEER_LOST_PLANT", killed["ns"]), node
        assert up.exits[node] == 0  # they ended on their own, files written
        assert up.timing[node]["finished"] is False
    assert len(up.result.data) >= 100 and (tmp_path / "signals.csv").exists()
