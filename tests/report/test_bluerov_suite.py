"""``uvms reproduce --suite bluerov``: the built-in BlueROV2 scenarios through the thesis's
claim and report code, with its fault, case-file and sweep options.

The runs here are shortened to 12 s (``--set duration_s=12``: the claims' window is the
path's, from 11 s, to the path's end or the run's); the full 32 s suite is the command line's
default.
"""

from __future__ import annotations

import csv
import json
import tomllib

import numpy as np
import pytest

from uvms.cli import main
from uvms.report.claims import evaluate_claims
from uvms.report.platform_claims import platform_claims
from uvms.scenarios import FaultSpec, load_scenario, load_scenario_with_overrides
from uvms.sim import simulate
from uvms.suites.bluerov import CASES, SWEEP_CURRENTS, SWEEP_SETS, UNTIL_END_S, case_scenarios
from uvms.usage import UsageError

SHORT = ["--set", "duration_s=12"]


def _csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def test_the_suite_writes_each_case_runnable_and_every_claim_holds(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["reproduce", "--suite", "bluerov", "--out", str(out), *SHORT]) == 0
    files = json.loads((out / "manifest.json").read_text())["files"]
    for case in CASES:
        for name in ("scenario.toml", "signals.csv", "replay.html"):
            assert f"{case}/{name}" in files
        # the case's scenario.toml is a scenario uvms run takes (issue 22: it was refused)
        again = tmp_path / f"again-{case}"
        assert main(["run", str(out / case / "scenario.toml"), "--out", str(again),
                     "--no-figures"]) == 0  # fmt: skip
        a, b = _csv(out / case / "signals.csv"), _csv(again / "signals.csv")
        assert a[0] == b[0]
        np.testing.assert_array_equal(a[1], b[1])
    report = (out / "report.md").read_text()
    assert "**8 PASS, 0 FAIL, 0 NOT RUN** of 8 claims." in report
    assert "8 checks pass, 0 fail" in capsys.readouterr().out


def test_the_report_quotes_the_claims_measured_on_the_same_run(tmp_path):
    out = tmp_path / "o"
    args = ["reproduce", "--suite", "bluerov", "--out", str(out), "--only", "pipe-inspection"]
    assert main([*args, *SHORT]) == 0
    s = load_scenario_with_overrides("pipe-inspection", ["duration_s=12"])
    r = simulate(s)
    head, data = _csv(out / "pipe-inspection" / "signals.csv")
    np.testing.assert_array_equal(data[:, head.index("veh_roll")], r["veh_roll"])
    assert not (out / "hull-cleaning").exists()
    report = (out / "report.md").read_text()
    for claim, m in evaluate_claims({s.name: r}, platform_claims([s.name])):
        assert f"| {claim.id} |" in report and m.value_text.replace("|", "\\|") in report


def test_a_failing_claim_exits_1_with_the_output_complete(tmp_path, capsys):
    """1 m/s away from the wall: the vehicle cannot hold, the run stops on a fault; exit 1,
    the output complete (what ran, and why it stopped), each claim FAIL."""
    out = tmp_path / "o"
    args = ["reproduce", "--suite", "bluerov", "--out", str(out), "--only", "hull-cleaning"]
    assert main([*args, *SHORT, "--set", "rov.current_w=[0, -1.0, 0]"]) == 1
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["runs"]["hull-cleaning"]["complete"] is False
    report = (out / "report.md").read_text()
    assert "| A1 |" in report and "| FAIL |" in report and "the run stopped" in report
    head, data = _csv(out / "hull-cleaning" / "signals.csv")
    thr = data[:, [head.index(f"thr_{i}") for i in range(1, 9)]]
    assert np.all(np.abs(thr) <= 1.0)
    assert "fail" in capsys.readouterr().out


def test_a_thruster_fails_from_the_command_line_as_a_faults_table(tmp_path):
    out = tmp_path / "o"
    args = ["reproduce", "--suite", "bluerov", "--out", str(out), "--only", "hull-cleaning"]
    assert main([*args, *SHORT, "--thruster-fail", "3", "--thruster-fail-at", "10"]) == 0
    head, data = _csv(out / "hull-cleaning" / "signals.csv")
    t, thr_3 = data[:, 0], data[:, head.index("thr_3")]
    after = t >= 10.0 + 0.011  # the vehicle tick after the fault re-allocates
    assert np.all(thr_3[after] == 0.0) and np.any(thr_3[t < 10.0] != 0.0)
    alive = data[:, head.index("thr_alive")]
    assert np.all(alive[after] == 7.0) and np.all(alive[t < 10.0] == 8.0)
    case = tomllib.loads((out / "hull-cleaning" / "scenario.toml").read_text())
    assert case["faults"] == [
        {"kind": "thruster_fail", "start_s": 10.0, "duration_s": UNTIL_END_S, "thruster": 3}
    ]


def test_the_case_file_and_the_option_make_the_same_fault(tmp_path):
    path = tmp_path / "faults.toml"
    path.write_text("[[faults]]\nkind = 'thruster_fail'\nthruster = 4\nstart_s = 2.0\n"
                    "duration_s = 1e9\n[task]\nforce_n = 15.0\n")  # fmt: skip
    by_file = case_scenarios(["hull-cleaning"], case_file=str(path))["hull-cleaning"]
    by_option = case_scenarios(["hull-cleaning"], ["task.force_n=15"], 4, 2.0)["hull-cleaning"]
    assert by_file == by_option
    assert by_file.faults == (FaultSpec("thruster_fail", 2.0, 1e9, thruster=4),)


def test_the_sweep_adds_both_sets_against_four_currents():
    s = case_scenarios(["pipe-inspection"], ["duration_s=5"], sweep=True)
    names = [f"hull-cleaning-{p}-{c}" for p in SWEEP_SETS for c in SWEEP_CURRENTS]
    assert list(s) == ["pipe-inspection", *names]
    wu_towards = s["hull-cleaning-wu2018-towards"]
    assert wu_towards.rov.parameters == "wu2018"
    assert wu_towards.rov.current_w == SWEEP_CURRENTS["towards"]
    assert wu_towards.duration_s == 5.0  # --set applies to the sweep's cases too
    base = load_scenario("hull-cleaning")
    assert wu_towards.task == base.task and wu_towards.arm == base.arm


@pytest.mark.parametrize(
    ("extra", "named"),
    [
        (["--suite", "nosuch"], "--suite"),
        (["--suite", "bluerov", "--set", "nosuch=1"], "nosuch"),
        (["--suite", "bluerov", "--set", "duration_s=abc"], "duration_s"),
        (["--suite", "bluerov", "--set", "rov.current_w=[0, 1]"], "current_w"),
        (["--suite", "bluerov", "--set", "rov.parameters=nope"], "rov.parameters"),
        (["--suite", "bluerov", "--thruster-fail", "9"], "--thruster-fail"),
        (["--suite", "bluerov", "--thruster-fail-at", "3"], "--thruster-fail-at"),
        (["--suite", "bluerov", "--only", "circle"], "--only"),
        (["--sweep"], "--sweep"),
        (["--thruster-fail", "2"], "--thruster-fail"),
    ],
)
def test_bad_input_exits_2_naming_the_option_before_any_file(tmp_path, capsys, extra, named):
    out = tmp_path / "o"
    assert main(["reproduce", "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert named in err and "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize(
    ("text", "named"),
    [
        ("speed = 1\n", "speed: unknown key"),
        ("[[faults]]\nkind = 'thruster_fail'\nthruster = 9\n", "faults.0.thruster"),
        ("[[faults]]\nkind = 'thruster_fail'\nthruster = 1\nlevel = 2\n", "faults.0.level"),
        ("[vehicle.gains]\nkp = 1\n", "vehicle.gains.kp"),
        ("task = [", "not TOML"),
    ],
)
def test_a_bad_case_file_is_refused_naming_the_key(tmp_path, capsys, text, named):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(UsageError, match=named.replace(".", r"\.")):
        case_scenarios(case_file=str(path))
    args = ["reproduce", "--suite", "bluerov", "--case-file", str(path)]
    assert main([*args, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert named in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_two_thrusters_that_leave_a_wrench_unreachable_are_refused():
    """Thrusters 1 and 2 are two of the four horizontal ones: the other two cannot give surge,
    sway and yaw at once; failed one after the other they can."""
    f = 'faults=[{kind="thruster_fail", thruster=1, start_s=2.0}, {kind="thruster_fail", ' \
        'thruster=2, start_s=2.5}]'
    s = load_scenario_with_overrides("hull-cleaning", [f, "duration_s=0.5"])
    with pytest.raises(ValueError, match="faults: thrusters 1, 2 failed together"):
        simulate(s)
    ok = f.replace("start_s=2.0}", "start_s=2.0, duration_s=0.2}")
    assert simulate(load_scenario_with_overrides("hull-cleaning", [ok, "duration_s=0.5"])).complete


def test_a_non_empty_out_is_refused_before_any_run(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "mine.txt").write_text("keep")
    assert main(["reproduce", "--suite", "bluerov", "--out", str(out), *SHORT]) == 2
    assert "--force" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["mine.txt"]
