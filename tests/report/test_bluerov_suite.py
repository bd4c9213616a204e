"""``uvms reproduce --suite bluerov``: its files, its claims, its fault and sweep options.

The runs here are shortened to 11.5 s (``--set duration_s=11.5``: the press is settled from
11 s, where the claims' window opens); the full 32 s suite is the command line's default.
"""

from __future__ import annotations

import csv
import json
import tomllib

import numpy as np
import pytest
from uvms.sim.hull_cleaning import SWEEP_CURRENTS, HullCleaning, claims, simulate_hull_cleaning

from uvms.cli import main
from uvms.suites.bluerov import CASES

SHORT = ["--set", "duration_s=11.5"]


def _csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def test_the_suite_writes_each_case_and_every_claim_holds(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["reproduce", "--suite", "bluerov", "--out", str(out), *SHORT]) == 0
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["complete"] and not (out / "INCOMPLETE").exists()
    assert set(manifest["runs"]) == set(CASES) == {"hull-cleaning", "pipe-inspection"}
    for name in CASES:
        figs = ("figures/force_attitude.png", "figures/thrusters.png")
        for f in ("signals.csv", "case.toml", "replay.html", *figs):
            assert (out / name / f).stat().st_size > 0
            assert f"{name}/{f}" in manifest["files"]
        head, data = _csv(out / name / "signals.csv")
        col = {n: data[:, head.index(n)] for n in head}
        for n in ("veh_z", "veh_roll", "veh_pitch", *(f"thr_{i}" for i in range(1, 9))):
            assert n in head
        thr = np.column_stack([col[f"thr_{i}"] for i in range(1, 9)])
        assert np.all(np.abs(thr) <= 1.0) and np.any(thr != 0.0)
        assert data.shape[0] == 1150 and col["t"][-1] == pytest.approx(11.49)
        # the compliant tip (D.3): |f| = K delta, K = 2000 N/m, and it pressed about 20 N; the
        # sensor's force is the one the plant's last 1 ms sub-step acted with, the penetration
        # the row's own (at its pose): they differ by at most K times delta's change over a row
        f = np.hypot(np.hypot(col["force_x"], col["force_y"]), col["force_z"])
        k_delta = 2000.0 * col["penetration"]
        change = np.abs(np.diff(k_delta, prepend=0.0))
        assert np.all(np.abs(f - k_delta) <= change + 1e-9)
        assert np.max(np.abs(f - k_delta)) > 0.0  # the sub-step is there, and bounded
        assert f[-1] == pytest.approx(20.0, abs=1.0)
        # the wall's (and the pipe's facing) normal is -y_w: the rigid tip is delta behind it
        touching = col["penetration"] > 1e-4
        np.testing.assert_allclose(
            (col["ee_rigid_y"] - col["ee_y"])[touching], col["penetration"][touching], rtol=1e-6
        )
        # the file's case is the case run
        case = tomllib.loads((out / name / "case.toml").read_text())
        assert case["surface"] == CASES[name][1]["surface"] and case["duration_s"] == 11.5
        page = (out / name / "replay.html").read_text()
        assert f"<b>{name}</b>" in page and "uvms-replay-data" in page
    report = (out / "report.md").read_text()
    assert "**8 PASS, 0 FAIL.**" in report and "pipe-inspection" in report
    assert "[pipe-inspection/replay.html](pipe-inspection/replay.html)" in report
    page = (out / "report.html").read_text()
    assert 'class="fail"' not in page and page.count('class="pass"') == 8
    assert page.index("8 PASS, 0 FAIL.") < page.index("<h2>hull-cleaning</h2>")
    assert report.index("8 PASS, 0 FAIL.") < report.index("## hull-cleaning")
    assert "8 checks pass, 0 fail" in capsys.readouterr().out


def test_the_signals_are_the_runs_and_the_claims_its_claims(tmp_path):
    out = tmp_path / "o"
    args = ["reproduce", "--suite", "bluerov", "--out", str(out), "--only", "pipe-inspection"]
    assert main([*args, *SHORT]) == 0
    run = simulate_hull_cleaning(HullCleaning(**CASES["pipe-inspection"][1], duration_s=11.5))
    head, data = _csv(out / "pipe-inspection" / "signals.csv")
    np.testing.assert_array_equal(data[:, head.index("veh_roll")], run.veh_roll)
    np.testing.assert_array_equal(data[:, head.index("veh_z")], run.veh_z)
    assert (out / "hull-cleaning").exists() is False
    value = claims(run)["attitude"][1]
    assert f"{value:.3g} deg" in (out / "report.md").read_text()


def test_a_failing_claim_exits_1_with_the_output_complete(tmp_path, capsys):
    out = tmp_path / "o"
    args = ["reproduce", "--suite", "bluerov", "--out", str(out), "--only", "hull-cleaning"]
    # 1 m/s away from the wall: the thrusters saturate and the tool leaves the wall
    assert main([*args, *SHORT, "--set", "current_w=[0, -1.0, 0]"]) == 1
    assert json.loads((out / "manifest.json").read_text())["complete"]
    report = (out / "report.md").read_text()
    assert "| force_band |" in report and "| FAIL |" in report
    head, data = _csv(out / "hull-cleaning" / "signals.csv")
    thr = data[:, [head.index(f"thr_{i}") for i in range(1, 9)]]
    assert np.all(np.abs(thr) <= 1.0)  # saturated, still within +-1, and flagged
    assert data[:, head.index("thr_saturated")].mean() > 0.05
    assert "fail" in capsys.readouterr().out


def test_a_thruster_fails_from_the_command_line(tmp_path):
    out = tmp_path / "o"
    args = ["reproduce", "--suite", "bluerov", "--out", str(out), "--only", "hull-cleaning"]
    assert main([*args, *SHORT, "--thruster-fail", "3", "--thruster-fail-at", "10"]) == 0
    head, data = _csv(out / "hull-cleaning" / "signals.csv")
    t, thr_3 = data[:, 0], data[:, head.index("thr_3")]
    after = t >= 10.0
    assert np.all(thr_3[after] == 0.0) and np.any(thr_3[~after] != 0.0)
    alive = data[:, head.index("thr_alive")]
    assert np.all(alive[after] == 7.0) and np.all(alive[~after] == 8.0)
    case = tomllib.loads((out / "hull-cleaning" / "case.toml").read_text())
    # the option is the [[faults]] table of kind thruster_fail, until the end
    assert case["faults"] == [
        {"kind": "thruster_fail", "start_s": 10.0, "duration_s": 1e9, "thruster": 3}
    ]
    assert "thruster 3 fails at 10 s" in (out / "report.md").read_text()


def test_the_sweep_preset_from_the_command_line(tmp_path):
    out = tmp_path / "o"
    # with --only pipe-inspection too, the sweep runs the hull-cleaning case, --set applied
    args = ["reproduce", "--suite", "bluerov", "--out", str(out), "--only", "pipe-inspection"]
    assert main([*args, *SHORT, "--sweep"]) == 0
    assert (out / "sweep" / "sweep.png").stat().st_size > 0
    with open(out / "sweep" / "sweep.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    expected = [(s, c) for s in ("von_benzon2022", "wu2018") for c in SWEEP_CURRENTS]
    got = [(r["source"], tuple(float(r[f"current_{a}"]) for a in "xyz")) for r in rows]
    assert got == expected
    # a row is that run's claims: the Wu set, 0.2 m/s towards the wall, run alone
    alone = claims(
        simulate_hull_cleaning(
            HullCleaning(source="wu2018", current_w=(0.0, 0.2, 0.0), duration_s=11.5)
        )
    )
    assert float(rows[6]["force_err_n"]) == alone["force_band"][1]
    assert float(rows[6]["force_err_n"]) != float(rows[4]["force_err_n"])  # the current acts
    assert all(r["all_pass"] == "1" for r in rows)
    assert "## sweep" in (out / "report.md").read_text()


@pytest.mark.parametrize(
    ("extra", "named"),
    [
        (["--suite", "nosuch"], "--suite"),
        (["--suite", "bluerov", "--set", "nosuch=1"], "--set nosuch"),
        (["--suite", "bluerov", "--set", "duration_s=abc"], "--set duration_s"),
        (["--suite", "bluerov", "--set", "duration_s=5"], "--set duration_s"),
        (["--suite", "bluerov", "--set", "current_w=[0, 1]"], "current_w"),
        (["--suite", "bluerov", "--set", 'surface="roof"'], "surface"),
        (["--suite", "bluerov", "--set", "thruster_fail=1"], "--thruster-fail"),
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


def test_a_non_empty_out_is_refused_before_any_run(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "mine.txt").write_text("keep")
    assert main(["reproduce", "--suite", "bluerov", "--out", str(out), *SHORT]) == 2
    assert "--force" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["mine.txt"]


def test_force_replaces_a_previous_suite_output_whole(tmp_path):
    out = tmp_path / "o"
    args = ["reproduce", "--suite", "bluerov", "--out", str(out), *SHORT]
    assert main([*args, "--only", "pipe-inspection"]) == 0
    assert main([*args, "--only", "hull-cleaning", "--force"]) == 0
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["complete"] and list(manifest["runs"]) == ["hull-cleaning"]
    assert not (out / "pipe-inspection").exists() and not (out / ".uvms-new").exists()
    assert (out / "hull-cleaning" / "signals.csv").stat().st_size > 0
