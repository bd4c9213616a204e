"""The machine probe beside `uvms bench --runtime`: its summary counts what its file holds,
the process records until SIGTERM and then writes its file whole; the sleep penalty
reports what it measured, in both clocks."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from uvms.bench.latency_probe import GAP_S, main, summarise


def test_the_summary_counts_the_gaps_and_dates_them_from_the_probe_start(tmp_path):
    f = tmp_path / "p.npz"
    late = np.array([10_000, 20_000, 6_000_000, 30_000, 40_000_000, 4_999_999])
    start = 10**12 + np.arange(late.size) * 5_000_000 + late
    np.savez(f, start_ns=start, lateness_ns=late, sched_fifo=np.int64(50))
    s = summarise(f)
    assert s["wakeups"] == 6 and s["sched_fifo"] == 50
    assert s["gaps"] == int((late >= GAP_S * 1e9).sum()) == 2
    assert s["lateness_max_s"] == 0.04
    assert s["lateness_p99_s"] == pytest.approx(np.percentile(late, 99) * 1e-9, rel=1e-12)
    # each gap began at its deadline: start less lateness, from the first wake-up
    assert s["gap_times_s"] == [round((start[i] - late[i] - start[0]) * 1e-9, 3) for i in (2, 4)]


def test_bad_arguments_exit_2(capsys):
    assert main([]) == 2
    assert "usage" in capsys.readouterr().err


@pytest.mark.live
def test_the_probe_runs_until_sigterm_then_writes_its_file(tmp_path):
    f = tmp_path / "probe.npz"
    p = subprocess.Popen([sys.executable, "-I", "-m", "uvms.bench.latency_probe", str(f), "0.002"])
    time.sleep(1.0)
    assert not f.exists()  # nothing half-written while it runs
    p.send_signal(signal.SIGTERM)
    assert p.wait(timeout=10) == 0
    z = np.load(f)
    assert z["start_ns"].size >= 100  # 2 ms apart over most of a second
    assert np.all(np.diff(z["start_ns"]) > 0)
    assert int(z["sched_fifo"]) in (0, 50)
    assert not (tmp_path / "probe.npz.part").exists()


def test_the_sleep_penalty_reports_both_clocks_and_its_ratios():
    from uvms.bench.sleep_penalty import measure

    r = measure(sleep_s=0.001, n=20)
    for k in ("hot", "slept", "hot_cpu", "slept_cpu"):
        assert 0 < r[f"{k}_p50_s"] <= r[f"{k}_p99_s"], k
    assert r["ratio_p50"] == r["slept_p50_s"] / r["hot_p50_s"]
    assert r["ratio_p99"] == r["slept_p99_s"] / r["hot_p99_s"]
    with pytest.raises(ValueError, match="sleep_penalty"):
        measure(n=3)


def _file(path, start, late):
    np.savez(path, start_ns=np.asarray(start, np.int64), lateness_ns=np.asarray(late, np.int64),
             sched_fifo=np.int64(50))
    return path


def test_stalls_and_gaps_are_matched_by_overlap_in_time(tmp_path):
    from uvms.bench.latency_probe import coincidences

    ms = 1_000_000
    # the node: 1 ms ticks from t = 0 to 200 ms; a stall of 30 ms from 50 ms (the ticks due
    # over it start at 80 ms: one run of late ticks), and one of 8 ms from 150 ms
    due = np.arange(200) * ms
    start = due.copy()
    start[50:80] = 80 * ms
    start[150:158] = 158 * ms
    ticks = _file(tmp_path / "t.npz", start, start - due)
    # the probe, every 5 ms: a 20 ms gap inside the first stall, one at 120 ms (no stall),
    # and one after the node's last tick
    pdue = np.arange(0, 260, 5) * ms
    pstart = pdue + 10_000
    pstart[12] = 60 * ms + 20 * ms  # due at 60 ms, woke at 80 ms
    pstart[24] = 120 * ms + 7 * ms
    pstart[50] = 250 * ms + 9 * ms
    probe = _file(tmp_path / "p.npz", pstart, pstart - pdue)
    c = coincidences(probe, ticks)
    assert c == {"stalls": 2, "stalls_in_a_gap": 1, "gaps_in_run": 2, "gaps_in_a_stall": 1}
    # no stall at all (the UDP cases, mostly): nothing matched, the gaps still counted
    calm = _file(tmp_path / "calm.npz", due, np.zeros(due.size))
    assert coincidences(probe, calm) == {"stalls": 0, "stalls_in_a_gap": 0, "gaps_in_run": 2,
                                         "gaps_in_a_stall": 0}
