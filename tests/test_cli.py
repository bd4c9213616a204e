"""The command line: files written, the thesis's reference pose, exit status 2 on bad input."""

import json
import subprocess
import sys

import numpy as np
import pytest

from uvms import __version__
from uvms.cli import main


def test_posture_writes_figures_and_the_reference_pose(tmp_path, capsys):
    out = tmp_path / "posture"
    assert main(["posture", "--out", str(out)]) == 0
    for name in ("robot_posture.png", "fig_6_5_manipulability.png", "posture.json"):
        assert (out / name).stat().st_size > 0
    summary = json.loads((out / "posture.json").read_text())
    np.testing.assert_allclose(
        summary["tool_tip_w_m"], [0.6855, 0.008, 0.03592], atol=5e-5
    )  # (7.1b)
    assert summary["optimum_w"] >= summary["w_at_q"]
    # only q2, q3 are optimised (6.3): q1 = 0 and the wrist keeps q*'s, away from q5 = 0
    np.testing.assert_allclose(np.array(summary["optimum_q_deg"])[[0, 3, 4, 5]], [0, 180, -45, 90])
    assert "0.6855" in capsys.readouterr().out


def test_posture_rejects_q_outside_limits(tmp_path, capsys):
    code = main(
        ["posture", "--out", str(tmp_path), "--q-deg", "0", "45", "-60", "180", "-45", "90"]
    )
    assert code == 2
    err = capsys.readouterr().err
    assert "--q-deg" in err and "Traceback" not in err


@pytest.mark.live
def test_bad_arguments_exit_2_without_traceback(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "uvms.cli", "posture", "--out", str(tmp_path), "--q-deg", "a"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and "--q-deg" in r.stderr


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert __version__ in capsys.readouterr().out


# --- list, run, reproduce ----------------------------------------------------------------------
# The tests of `run` and `reproduce` below check the command line's plumbing only (exit status,
# files written, progress, messages): the simulator and the report are replaced by fakes. The
# end-to-end runs of the built-ins against the thesis's claims are tested with the simulator
# and the report (later, with those modules).


def _fake_result(scenario, n=5, complete=True, stop_reason=""):
    from uvms.sim.result import SIGNALS, Result

    data = np.arange(n * len(SIGNALS), dtype=float).reshape(n, len(SIGNALS)) / 8
    return Result(scenario, data, tuple(SIGNALS), complete=complete, stop_reason=stop_reason)


@pytest.fixture
def fakes(monkeypatch):
    """Fake simulate, write_run_figures and write_reproduction; records their calls."""
    import types

    import uvms.sim

    calls = {"simulate": [], "figures": [], "reproduce": []}
    state = {"complete": True, "n_fail": 0, "raise": None}

    def simulate(scenario, progress=None, engine="auto"):
        calls["simulate"].append(scenario)
        for k in range(1, 101):
            progress(k / 100)
        if state["raise"] is not None:
            raise state["raise"]
        return _fake_result(scenario, complete=state["complete"], stop_reason="diverged at 1 s")

    def write_run_figures(result, out):
        calls["figures"].append((result, out))
        path = out / "fig_test.png"
        path.write_bytes(b"png")
        return [path]

    def write_reproduction(results, out):
        calls["reproduce"].append((results, out))
        md, html = out / "report.md", out / "report.html"
        md.write_text("# report\n")
        html.write_text("<html></html>\n")
        return types.SimpleNamespace(n_pass=7, n_fail=state["n_fail"], md_path=md, html_path=html)

    monkeypatch.setattr(uvms.sim, "simulate", simulate, raising=False)
    figures = types.ModuleType("uvms.report.figures")
    figures.write_run_figures = write_run_figures
    reproduce = types.ModuleType("uvms.report.reproduce")
    reproduce.write_reproduction = write_reproduction
    monkeypatch.setitem(sys.modules, "uvms.report.figures", figures)
    monkeypatch.setitem(sys.modules, "uvms.report.reproduce", reproduce)
    return calls, state


def test_list_shows_each_builtin_with_its_section_and_description(capsys):
    from uvms.scenarios import builtin_names, load_scenario

    assert main(["list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    sections = ["7.1.1", "7.1.2", "7.2", "8.1.1", "8.1.2"]
    for line, name, section in zip(lines[:5], builtin_names(), sections, strict=True):
        assert line.split()[:2] == [name, section]
        assert line.endswith(load_scenario(name).description)


def test_list_shows_the_contact_builtins_and_the_suites(capsys):
    """Every name ``uvms run`` loads as a built-in and every ``--suite`` is listed, once."""
    import importlib.resources

    from uvms.scenarios import load_scenario
    from uvms.suites import SUITES
    from uvms.suites.bluerov import CASES

    assert main(["list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    packaged = sorted(
        f.name.removesuffix(".toml")
        for f in importlib.resources.files("uvms.scenarios").iterdir()
        if f.name.endswith(".toml")
    )
    assert len(packaged) == 10 and len(SUITES) >= 2
    assert len(lines) == len(packaged) + len(SUITES)
    by_name = {line.split()[0]: line for line in lines}
    assert sorted(by_name) == sorted([*packaged, *SUITES])
    for name in ("unknown-plane", "unknown-offset", "unknown-cylinder"):
        assert by_name[name].split()[1] == "contact"  # docs/contact.md
        assert by_name[name].endswith(load_scenario(name).description)
    for name in SUITES:
        assert by_name[name].split()[1:5] == ["--suite", "uvms", "reproduce", "--suite"]
        assert by_name[name].split()[5] == f"{name}:"
    assert all(case in by_name["bluerov"] for case in CASES)
    contact = ("unknown-plane", "unknown-offset", "unknown-cylinder")
    assert lines[5:8] == [by_name[n] for n in contact]  # after the thesis's five
    for name in ("hull-cleaning", "pipe-inspection"):  # then the BlueROV2's
        assert by_name[name].split()[1] == "bluerov"
        assert by_name[name].endswith(load_scenario(name).description)


def test_run_writes_signals_scenario_and_figures(tmp_path, capsys, fakes):
    from uvms.scenarios import load_scenario, load_scenario_with_overrides

    calls, _ = fakes
    out = tmp_path / "run"
    code = main(["run", "line-contact", "--out", str(out), "--set", "task.force_n=12"])
    assert code == 0
    expected = load_scenario_with_overrides("line-contact", ["task.force_n=12"])
    assert calls["simulate"] == [expected]
    header = (out / "signals.csv").read_text().splitlines()
    assert header[0].startswith("t,ee_x,ee_y,ee_z") and len(header) == 6  # header + 5 rows
    # the resolved scenario re-runs as it ran
    assert load_scenario(out / "scenario.toml") == expected
    assert calls["figures"][0][1] == out and (out / "fig_test.png").exists()
    captured = capsys.readouterr()
    assert "5 rows" in captured.out and str(out / "signals.csv") in captured.out
    assert str(out / "fig_test.png") in captured.out
    # not a terminal: one progress line every 10 %
    progress = [line for line in captured.err.splitlines() if line.startswith("line-contact")]
    assert len(progress) == 10
    assert progress[-1].split() == ["line-contact", "100%", "25.0/25.0", "s"]


def test_run_no_figures_and_a_file_scenario(tmp_path, fakes):
    calls, _ = fakes
    first = tmp_path / "first"
    assert main(["run", "regulation", "--out", str(first), "--no-figures"]) == 0
    assert main(["run", str(first / "scenario.toml"), "--out", str(tmp_path / "again")]) == 0
    assert calls["simulate"][0] == calls["simulate"][1]
    assert len(calls["figures"]) == 1  # only the second run drew figures
    assert not (first / "fig_test.png").exists()


def test_run_incomplete_exits_1_with_the_reason(tmp_path, capsys, fakes):
    _, state = fakes
    state["complete"] = False
    assert main(["run", "circle", "--out", str(tmp_path), "--no-figures"]) == 1
    assert (tmp_path / "signals.csv").exists()
    assert "diverged at 1 s" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (["run", "line-contakt"], "line-contakt: no such scenario file or built-in name"),
        (["run", "line-contact", "--set", "task.force_n"], "override 'task.force_n'"),
        (["run", "line-contact", "--set", "surface.nromal=[1,0,0]"], "surface.nromal: unknown"),
        (["run", "line-contact", "--set", "arm.selection=[0,0,2]"], "arm.selection: each entry"),
        (["reproduce", "--only", "line-contact", "circel"], "--only: 'circel' is not a built-in"),
        (["reproduce", "--set", "task.force_n=-1"], "task.force_n: must be >= 0"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, fakes, argv, expected):
    calls, _ = fakes
    assert main([*argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("uvms: error: ") and expected in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert calls["simulate"] == []  # nothing ran


def test_bad_file_exits_2_naming_file_and_line(tmp_path, capsys):
    path = tmp_path / "broken.toml"
    path.write_text('name = "x"\n[task\n')
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"uvms: error: {path}: invalid TOML" in err and "line 2" in err


def test_simulator_rejecting_the_scenario_exits_2(tmp_path, capsys, fakes):
    _, state = fakes
    state["raise"] = ValueError("q0_deg: outside the joint limits")
    assert main(["run", "tracking", "--out", str(tmp_path)]) == 2
    assert "uvms: error: tracking: q0_deg: outside" in capsys.readouterr().err


def test_unexpected_error_exits_1_and_uvms_debug_reraises(tmp_path, capsys, fakes, monkeypatch):
    _, state = fakes
    state["raise"] = RuntimeError("boom")
    monkeypatch.delenv("UVMS_DEBUG", raising=False)
    assert main(["run", "tracking", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "uvms: error: RuntimeError: boom" in err and "UVMS_DEBUG=1" in err
    assert "Traceback" not in err
    monkeypatch.setenv("UVMS_DEBUG", "1")
    with pytest.raises(RuntimeError, match="boom"):  # the first run's files are there: --force
        main(["run", "tracking", "--out", str(tmp_path), "--force"])


def test_reproduce_runs_each_case_into_its_directory(tmp_path, capsys, fakes):
    from uvms.scenarios import builtin_names, load_scenario

    calls, state = fakes
    assert main(["reproduce", "--out", str(tmp_path)]) == 0
    ((results, out),) = calls["reproduce"]
    assert list(results) == list(builtin_names()) and out == tmp_path
    for name, result in results.items():
        assert result.scenario == load_scenario(name)
        assert load_scenario(tmp_path / name / "scenario.toml") == load_scenario(name)
        assert (tmp_path / name / "signals.csv").read_text().startswith("t,")
    printed = capsys.readouterr().out
    assert "7 checks pass, 0 fail" in printed and str(tmp_path / "report.html") in printed

    state["n_fail"] = 2
    code = main(
        ["reproduce", "--out", str(tmp_path / "b"), "--only", "circle", "--only", "tracking"]
    )
    assert code == 1
    assert list(calls["reproduce"][-1][0]) == ["circle", "tracking"]


def test_progress_rewrites_one_line_on_a_terminal():
    import io

    from uvms.cli import Progress

    class Tty(io.StringIO):
        def isatty(self):
            return True

    stream = Tty()
    progress = Progress("circle", 55.0, stream)
    for k in range(1, 201):
        progress(k / 200)
    progress.done()
    text = stream.getvalue()
    # one rewrite per new percent, 0 % (first call, at 0.5 %) to 100 %, then a newline
    assert text.count("\r") == 101 and text.endswith("\rcircle  100%  55.0/55.0 s\n")
    assert f"\rcircle   43%  {86 / 200 * 55:.1f}/55.0 s\r" in text  # 43 % first at k = 86


@pytest.mark.live
def test_run_bad_set_exits_2_without_traceback_in_a_process(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "uvms", "run", "line-contact", "--out", str(tmp_path)]
        + ["--set", "arm.selection=[0,0,2]"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    assert r.stderr.startswith("uvms: error: line-contact.toml with overrides: arm.selection:")
    assert "Traceback" not in r.stderr
