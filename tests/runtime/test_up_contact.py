"""``uvms up unknown-plane``: the contact coordination (the schema's default) as three
processes over UDP, 4 s: the arm approaches the plane the task does not know, touches down
and holds 10 N on it, as the in-process run does (touch-down at 0.8 s, contact at 1.3 s).
Before issue 22 `uvms up` refused the contact coordination (exit 2). ~15 s."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from uvms.scenarios import load_scenario_with_overrides
from uvms.sim import simulate

pytestmark = pytest.mark.live  # `uvms up`: three node processes

SET = ("--set", "duration_s=4")


def test_up_unknown_plane_holds_the_force_on_the_plane(tmp_path):
    # the nodes run `python -I -m uvms` of this interpreter, as the command does
    p = subprocess.run([sys.executable, "-m", "uvms", "up", "unknown-plane", "--out", "out",
                        "--transport", "udp", *SET],
                       cwd=tmp_path, capture_output=True, text=True, timeout=180)  # fmt: skip
    assert "Traceback" not in p.stderr
    assert p.returncode == 0, p.stdout + p.stderr
    out = tmp_path / "out"
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["complete"] and not (out / "INCOMPLETE").exists()
    r = np.genfromtxt(out / "signals.csv", delimiter=",", names=True)
    ref = simulate(load_scenario_with_overrides("unknown-plane", ["duration_s=4"]))
    assert len(r) == len(ref.t) and np.isfinite(r["u1"]).mean() > 0.99
    # the contact states: approach, touch-down, contact, on the in-process run's ticks
    # (within 2 arm periods: the nodes answer the real-time plant)
    for state in (2.0, 3.0):
        t_up = r["t"][np.argmax(r["contact_state"] == state)]
        t_in = ref.t[np.argmax(ref["contact_state"] == state)]
        assert abs(t_up - t_in) <= 0.014 + 1e-9, (state, t_up, t_in)
    assert r["contact_state"][-1] == 3.0  # in contact to the end
    late = r["t"] >= 2.0
    assert abs(r["force_z"][late].mean() + 10.0) < 0.15  # 10 N (compression) held
    assert abs(r["force_ref_z"][-1] + 10.0) < 1e-9
    for name in ("force_hold", "sensor_health"):  # no sample judged bad (rows answered)
        assert np.all(r[name][np.isfinite(r[name])] == 0.0), name
    faults = (out / "faults.jsonl").read_text().splitlines()
    assert not [e for e in map(json.loads, faults) if e["active"]]
