"""``[[faults]] kind = "thruster_fail"``: the schema's checks, the thesis scenarios' refusal,
and the BlueROV2 cases' loop failing (and restoring) thrusters, one FaultSpec path for the
table and ``--thruster-fail``."""

from __future__ import annotations

import dataclasses
import tomllib

import numpy as np
import pytest
from uvms.sim.hull_cleaning import HullCleaning, simulate_hull_cleaning

from uvms.cli import main
from uvms.scenarios.load import scenario_from_dict
from uvms.scenarios.schema import FaultSpec
from uvms.suites.bluerov import UNTIL_END_S, _spec_toml, case_specs
from uvms.usage import UsageError


def _fail(n, start_s, duration_s=UNTIL_END_S):
    return FaultSpec("thruster_fail", start_s, duration_s, thruster=n)


# --- the schema -----------------------------------------------------------------------------


def test_the_schema_takes_a_thruster_number_for_thruster_fail_only():
    assert _fail(8, 3.0).thruster == 8
    assert FaultSpec("joint_read_nan", joint=2).thruster is None  # the other kinds as before
    with pytest.raises(ValueError, match="^thruster: required for kind = 'thruster_fail'"):
        FaultSpec("thruster_fail")
    for bad in (0, 9, True, 2.0):
        with pytest.raises(ValueError, match="^thruster: expected a thruster number 1..8"):
            FaultSpec("thruster_fail", thruster=bad)
    with pytest.raises(ValueError, match="^thruster: not a key of kind = 'sensor_nan'"):
        FaultSpec("sensor_nan", thruster=3)
    with pytest.raises(ValueError, match="^joint: not a key of kind = 'thruster_fail'"):
        FaultSpec("thruster_fail", thruster=3, joint=1)


def test_a_thesis_scenario_refuses_thruster_fail_at_load(tmp_path, capsys):
    d = {"faults": [{"kind": "sensor_nan"}, {"kind": "thruster_fail", "thruster": 2}]}
    with pytest.raises(ValueError, match=r"^x\.toml: faults\.1\.kind: 'thruster_fail' needs"):
        scenario_from_dict(d, "x.toml")
    path = tmp_path / "s.toml"
    path.write_text('[[faults]]\nkind = "thruster_fail"\nthruster = 2\n')
    for plant in ("internal", "mujoco"):
        out = tmp_path / f"o-{plant}"
        assert main(["run", str(path), "--out", str(out), "--plant", plant]) == 2
        err = capsys.readouterr().err
        assert "faults.0.kind" in err and "Traceback" not in err
        assert not out.exists() or not any(out.iterdir())


# --- the BlueROV2 cases ---------------------------------------------------------------------


def test_the_cases_refuse_a_measurement_fault_and_an_impossible_set():
    with pytest.raises(ValueError, match="^faults.0.kind: the BlueROV2 cases take only"):
        HullCleaning(faults=(FaultSpec("sensor_nan"),))
    # thrusters 1 and 2 are two of the four horizontal ones: the other two cannot give surge,
    # sway and yaw at once; failed one after the other they can
    with pytest.raises(ValueError, match="^faults: thrusters 1, 2 failed together"):
        HullCleaning(faults=(_fail(1, 2.0), _fail(2, 3.0)))
    HullCleaning(faults=(_fail(1, 2.0, 1.0), _fail(2, 3.0)))


def test_two_thrusters_fail_one_comes_back_and_the_commands_stay_within_one():
    # thruster 3 (horizontal) fails over [2, 4) s, thruster 6 (vertical) from 2.5 s on
    spec = HullCleaning(duration_s=6.0, faults=(_fail(3, 2.0, 2.0), _fail(6, 2.5)))
    c = simulate_hull_cleaning(spec).columns
    t = c["t"]
    thr = np.column_stack([c[f"thr_{i}"] for i in range(1, 9)])
    assert np.all(np.abs(thr) <= 1.0)
    down_3 = (t >= 2.0) & (t < 4.0)
    down_6 = t >= 2.5
    assert np.all(c["thr_3"][down_3] == 0.0) and np.all(c["thr_6"][down_6] == 0.0)
    assert np.all(c["thr_3"][t < 2.0] != 0.0) and np.all(c["thr_6"][t < 2.5] != 0.0)
    assert np.all(c["thr_3"][t >= 4.0] != 0.0)  # back: commanded again
    alive = 8.0 - down_3 - down_6  # the allocation's thrusters: over six in [2.5, 4)
    np.testing.assert_array_equal(c["thr_alive"], alive)
    # the others take the work: their commands change when thruster 3 fails
    assert np.abs(c["thr_1"][down_3 & ~down_6][0] - c["thr_1"][t < 2.0][-1]) > 1e-3


def test_the_table_and_the_option_make_the_same_fault_and_the_same_run(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text(
        "force_n = 15.0\n[[faults]]\nkind = 'thruster_fail'\nthruster = 4\nstart_s = 2.0\n"
        "duration_s = 1e9\n"
    )
    by_table = case_specs(["hull-cleaning"], case_file=path)["hull-cleaning"]
    by_option = case_specs(["hull-cleaning"], ["force_n=15"], 4, 2.0)["hull-cleaning"]
    assert by_table == by_option and by_table.faults == (_fail(4, 2.0),)
    a, b = (simulate_hull_cleaning(dataclasses.replace(s, duration_s=3.0))
            for s in (by_table, by_option))  # fmt: skip
    assert np.all(a.columns["thr_4"][a.t >= 2.0] == 0.0)
    for name in a.columns:
        np.testing.assert_array_equal(a.columns[name], b.columns[name], err_msg=name)
    # a case's own case.toml, given back as --case-file, is that case again
    again = tmp_path / "again.toml"
    again.write_text(_spec_toml("hull-cleaning", by_option, "uvms reproduce"))
    assert case_specs(["hull-cleaning"], case_file=again)["hull-cleaning"] == by_option
    assert tomllib.loads(again.read_text())["faults"][0]["thruster"] == 4


@pytest.mark.parametrize(
    ("text", "named"),
    [
        ("speed = 1\n", "speed: unknown key"),
        ("[[faults]]\nkind = 'thruster_fail'\nthruster = 9\n", "faults.0.thruster"),
        ("[[faults]]\nkind = 'thruster_fail'\nthruster = 1\nlevel = 2\n", "faults.0.level"),
        ("[[faults]]\nkind = 'nav_nan'\n", "faults.0.kind"),
        ("[gains]\nkp = 1\n", "gains.kp: unknown key"),
        ("force_n = [", "not TOML"),
    ],
)
def test_a_bad_case_file_is_refused_naming_the_key(tmp_path, capsys, text, named):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(UsageError, match=f"--case-file {path}"):
        case_specs(case_file=path)
    args = ["reproduce", "--suite", "bluerov", "--case-file", str(path)]
    assert main([*args, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert named in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_case_file_needs_the_suite(tmp_path, capsys):
    path = tmp_path / "c.toml"
    path.write_text("")
    assert main(["reproduce", "--case-file", str(path), "--out", str(tmp_path / "o")]) == 2
    assert "--case-file" in capsys.readouterr().err


def test_the_pages_faults_example_is_a_case_file_of_two_failures(tmp_path):
    from pathlib import Path

    page = Path(__file__).resolve().parents[2] / "docs" / "bluerov2-alpha5.md"
    text = page.read_text().split('```toml title="faults.toml"\n', 1)[1].split("```", 1)[0]
    path = tmp_path / "faults.toml"
    path.write_text(text)
    for spec in case_specs(case_file=path).values():
        assert spec.faults == (_fail(3, 15.0, 5.0), _fail(6, 18.0))
