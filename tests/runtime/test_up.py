"""``uvms up line-contact`` over each transport: three processes in real time on loopback
reproduce the in-process run (force settles at 10 N, x error 10 mm, thesis 7.1.1), with the
columns of ``uvms run``, timing figures per node and a faults log. ~30 s each."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from uvms.runtime.supervisor import run_up
from uvms.scenarios import load_scenario
from uvms.sim import SIGNALS, simulate

pytestmark = pytest.mark.live  # `uvms up`: three node processes per test


@pytest.fixture(scope="module")
def in_process():
    return simulate(load_scenario("line-contact"))


def _settled(r, name, t0=21.0):
    return float(np.nanmean(r[name][r.t >= t0]))


@pytest.mark.parametrize("transport", ["zenoh", "udp"])
def test_up_line_contact_reproduces_the_in_process_run(tmp_path, in_process, transport):
    up = run_up(load_scenario("line-contact"), tmp_path, transport)
    r = up.result
    assert r.complete, r.stop_reason
    assert up.exits == {"plant": 0, "arm": 0, "vehicle": 0}
    # signals.csv: the columns of `uvms run`, one row per arm tick of the whole run
    with (tmp_path / "signals.csv").open() as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == tuple(SIGNALS) == in_process.names
    assert len(rows) - 1 == len(in_process.data)
    assert np.array_equal(r.t, in_process.t)
    # the thesis's claims, as the in-process run shows them (force -10 N: compression)
    f_up, f_in = _settled(r, "force_z"), _settled(in_process, "force_z")
    assert abs(f_in + 10.0) < 0.05
    assert abs(f_up - f_in) < 0.1
    xe_up = float(np.nanmean((r["ee_ref_x"] - r["ee_x"])[r.t >= 21]))
    xe_in = float(np.nanmean((in_process["ee_ref_x"] - in_process["ee_x"])[in_process.t >= 21]))
    assert abs(xe_in - 0.010) < 2e-4
    assert abs(xe_up - xe_in) < 2e-4
    # the path was followed: the tool at the end of its 500 mm along -y
    assert abs(r["ee_y"][-1] - in_process["ee_y"][-1]) < 2e-3
    # the arm answered most states (the rest: states it skipped when it was late)
    assert np.isfinite(r["u1"]).mean() > 0.5
    # timing.json: per node pid, mean period, jitter percentiles, overruns
    timing = json.loads((tmp_path / "timing.json").read_text())
    pids = json.loads((tmp_path / "pids.json").read_text())
    assert set(timing) == {"plant", "arm", "vehicle"}
    for node, d in timing.items():
        assert d["pid"] == pids[node] and d["transport"] == transport
        for key in ("period_mean_s", "jitter_p50_s", "jitter_p99_s"):
            assert isinstance(d[key], float) and d[key] >= 0, (node, key)
        assert isinstance(d["overruns"], int)
        # the compute of each tick (the law or plant step alone), one sample per tick
        assert 0 < d["compute_p50_s"] <= d["compute_p99_s"] <= d["compute_max_s"], node
        assert d["compute_samples"] > 0
    assert timing["plant"]["compute_samples"] == timing["plant"]["ticks"]
    assert 0 < timing["vehicle"]["controller"]["compute_p99_s"]
    text = (tmp_path / "timing.json").read_text()
    json.loads(text, parse_constant=lambda c: pytest.fail(f"not strict JSON: {c}"))
    for line in (tmp_path / "faults.jsonl").read_text().splitlines():
        e = json.loads(line)
        assert {"wall_ns", "t_s", "node", "code", "active", "text"} <= set(e)
    print(
        f"\n{transport}: force {f_up:.4f} N (in-process {f_in:.4f}), x error "
        f"{xe_up * 1e3:.4f} mm (in-process {xe_in * 1e3:.4f})"
    )
    for node, d in timing.items():
        print(
            f"  {node}: period {d['period_mean_s'] * 1e3:.3f} ms, jitter p50 "
            f"{d['jitter_p50_s'] * 1e3:.3f} ms p99 {d['jitter_p99_s'] * 1e3:.3f} ms, "
            f"overruns {d['overruns']}"
        )
