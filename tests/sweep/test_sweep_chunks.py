"""Chunks of runs: their sizes, one task per chunk, rows committed per chunk, resume."""

from __future__ import annotations

import csv
import io
import itertools

import pytest

from uvms.scenarios import load_scenario_with_overrides, scenario_to_toml
from uvms.sweep import SweepDefinition, parse_param, run_sweep
from uvms.sweep.chunks import ChunkSizer
from uvms.sweep.executor import run_serial, split_task
from uvms.sweep.runner import make_task
from uvms.sweep.worker import run_chunk


@pytest.fixture(scope="module")
def definition():
    base = scenario_to_toml(load_scenario_with_overrides("line-contact", ["duration_s=0.05"]))
    return SweepDefinition(base, (parse_param("tip_stiffness=500:1500:6"),))


def test_chunks_hold_one_run_until_a_run_time_is_known():
    sizer = ChunkSizer(slots=4, target_s=0.2)
    assert sizer.per_run_s() is None
    assert sizer.size(10_000) == 1
    sizer.observe(float("nan"))  # ignored, as a missing time
    sizer.observe(None)
    assert sizer.size(10_000) == 1


def test_chunks_aim_at_the_target_time_and_shrink_at_the_end():
    sizer = ChunkSizer(slots=4, target_s=0.2, max_runs=256)
    for w in (0.01, 0.01, 0.01, 5.0):  # one slow run (a worker's first) does not move a median
        sizer.observe(w)
    assert sizer.per_run_s() == pytest.approx(0.01)
    assert sizer.size(10_000) == 20  # 0.2 s / 0.01 s
    assert sizer.size(80) == 10  # 80 left over 2 x 4 slots: 10 per chunk
    assert sizer.size(3) == 1
    fast = ChunkSizer(slots=2, target_s=0.2, max_runs=50)
    fast.observe(1e-6)
    assert fast.size(10_000) == 50  # capped
    slow = ChunkSizer(slots=2, target_s=0.2)
    slow.observe(11.0)  # a Python-engine run of 25 s: one run per task
    assert slow.size(10_000) == 1
    with pytest.raises(ValueError):
        ChunkSizer(slots=0)


def test_a_chunk_task_runs_its_runs_in_order_from_one_base(definition):
    specs = list(definition.runs())
    answers = run_chunk(make_task(definition, specs[1:4], None, None))
    assert [a["run_id"] for a in answers] == [s.run_id for s in specs[1:4]]
    assert [a["status"] for a in answers] == ["ok"] * 3
    # each run its own scenario: the stiffness changes the contact force, so the force error
    assert len({a["metrics"]["force_err_rms_n"] for a in answers}) == 3
    alone = run_chunk(make_task(definition, specs[2:3], None, None))[0]
    assert alone["metrics"] == answers[1]["metrics"]  # a run does not depend on its chunk


def test_a_failed_run_does_not_fail_its_chunk(definition):
    specs = list(definition.runs())[:2]
    task = make_task(definition, specs, None, None)
    task["runs"].insert(1, ["bad", ["tip_stiffness=-1"]])
    answers = run_chunk(task)
    assert [a["status"] for a in answers] == ["ok", "failed", "ok"]
    assert "tip_stiffness" in answers[1]["error"] and answers[1]["metrics"] == {}


def test_split_task_gives_one_task_per_run(definition):
    specs = list(definition.runs())[:3]
    task = make_task(definition, specs, "compiled", None)
    parts = split_task(task)
    assert [p["runs"] for p in parts] == [[r] for r in task["runs"]]
    assert all(p["scenario_toml"] == task["scenario_toml"] for p in parts)
    assert all(p["engine"] == "compiled" for p in parts)


def test_rows_are_committed_per_chunk_and_a_torn_chunk_resumes(definition, tmp_path, monkeypatch):
    import uvms.sweep.runner as runner

    writes = []
    chunks = []

    def spy(tasks, on_answers):
        def record(answers):
            chunks.append([a["run_id"] for a in answers])
            on_answers(answers)
            writes.append((tmp_path / "a" / "results.csv").read_text().count("\n") - 1)

        run_serial(tasks, record)

    run_chunk(make_task(definition, list(definition.runs())[:1], None, None))  # warm
    monkeypatch.setattr(runner, "run_serial", spy)
    summary = run_sweep(definition, tmp_path / "a", workers=1, stream=io.StringIO())
    monkeypatch.undo()
    assert summary.counts["ok"] == 6
    assert [rid for c in chunks for rid in c] == [s.run_id for s in definition.runs()]
    assert max(len(c) for c in chunks) > 1  # the later tasks hold several runs
    # after each chunk, the file holds exactly the rows of the chunks so far
    assert writes == list(itertools.accumulate(len(c) for c in chunks))
    # a crash in the middle of writing the last chunk: its torn line is dropped, its run redone
    text = (tmp_path / "a" / "results.csv").read_text()
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "sweep.json").write_text((tmp_path / "a" / "sweep.json").read_text())
    (tmp_path / "b" / "results.csv").write_text(text[: len(text) - 10])
    again = run_sweep(definition, tmp_path / "b", workers=1, stream=io.StringIO())
    assert (again.n_skipped, again.n_ran) == (5, 1)
    with open(tmp_path / "b" / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert sorted(r["run_id"] for r in rows) == [s.run_id for s in definition.runs()]


@pytest.mark.live
def test_a_worker_killed_mid_chunk_loses_no_run(definition):
    """A chunk whose worker dies is run again one run per task; none is lost or failed."""
    import multiprocessing
    import os
    import signal

    from uvms.sweep.executor import run_local

    slow_toml = scenario_to_toml(load_scenario_with_overrides("line-contact", ["duration_s=1"]))
    slow = SweepDefinition(slow_toml, definition.params)
    fast_specs, slow_specs = list(definition.runs())[:3], list(slow.runs())[3:]
    # the fast chunk ends first; the slow one (Python engine, about a second a run) is then
    # running, on the other worker or after it on the same one
    tasks = [
        make_task(definition, fast_specs, "compiled", None),
        make_task(slow, slow_specs, "python", None),
    ]
    answers, killed = [], []

    def on_answers(chunk):
        answers.extend(chunk)
        if not killed:
            mine = {int(a["worker"].split(":")[1]) for a in chunk}
            for child in multiprocessing.active_children():
                if child.pid not in mine:
                    os.kill(child.pid, signal.SIGKILL)
                    killed.append(child.pid)

    run_local(lambda slots: iter(tasks), 2, on_answers)
    assert killed
    ids = sorted(a["run_id"] for a in answers)
    assert ids == sorted(s.run_id for s in fast_specs + slow_specs)  # each answered once
    assert all(a["status"] == "ok" for a in answers)  # the lost chunk was run again
    first_pool = {int(a["worker"].split(":")[1]) for a in answers[:3]} | set(killed)
    again = answers[3:]
    assert len(again) == 3 and all(int(a["worker"].split(":")[1]) not in first_pool for a in again)
