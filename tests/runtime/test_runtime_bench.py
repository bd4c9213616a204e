"""`uvms bench --runtime`: one short case runs through `uvms up` and reports the figures the
targets are judged on (no timing is asserted: the figures are the machine's)."""

from __future__ import annotations

import pytest

from uvms.bench.runtime_bench import format_runtime_table, run_runtime_bench

pytestmark = pytest.mark.live  # three node processes


def test_one_case_reports_jitter_compute_overruns_and_what_the_os_granted(tmp_path):
    r = run_runtime_bench(1.0, tmp_path, cases=[("udp", 0.007, False)])
    (c,) = r["cases"]
    assert c["name"] == "udp-7ms-idle" and c["arm"]["iterations"] > 100
    for key in ("jitter_p50_s", "jitter_p99_s", "jitter_max_s", "compute_p99_s",
                "compute_cpu_p99_s"):  # fmt: skip
        assert c["arm"][key] > 0, key
    assert set(c["targets_met"]) == {"arm_compute_p99", "arm_jitter_p99"}
    rt = c["arm"]["realtime"]
    assert {"sched_fifo", "cpus", "mlock", "busy_wait_s", "why_not", "gc_frozen_objects"} <= set(rt)
    assert rt["gc_frozen_objects"] > 1000
    assert (rt["sched_fifo"] == 10) or "sched_fifo" in rt["why_not"]  # granted, or why not
    m = c["machine"]  # the probe beside the case: it ran the whole case, 5 ms apart
    assert m is not None and m["wakeups"] * 0.005 >= 1.0 and m["sched_fifo"] in (0, 50)
    st = c["plant_stalls"]
    assert 0 <= st["stalls_in_a_gap"] <= st["stalls"] and 0 <= st["gaps_in_a_stall"] <= m["gaps"]
    table = format_runtime_table(r)
    assert "udp-7ms-idle" in table and "granted to the arm" in table and "machine probe" in table
    assert r["sleep_penalty"]["slept_p50_s"] > 0 and "after a 7 ms sleep" in table


def test_a_bad_duration_exits_2(capsys):
    from uvms.cli import main

    assert main(["bench", "--runtime", "--runtime-duration", "0"]) == 2
    assert "--runtime-duration" in capsys.readouterr().err
