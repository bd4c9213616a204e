"""Bad input at the command line: exit status 2, one line naming the culprit, no traceback.

Every case goes through ``uvms.cli.main`` with the real loader; the simulator is not reached
(it is replaced by a stub that fails the test if called), so nothing here runs a scenario.
"""

import subprocess
import sys

import pytest

from uvms.cli import main

LC = ["run", "line-contact"]

CASES = [
    # (argv before --out, text the one line must hold)
    (["run", "line-contakt"], "line-contakt: no such scenario file or built-in name"),
    ([*LC, "--set", "arm.gain=1"], "arm.gain: unknown key"),
    ([*LC, "--set", "task.kind=3"], "task.kind: expected a string, got an integer 3"),
    ([*LC, "--set", "arm.velocity_feedforward=1"], "arm.velocity_feedforward: expected true"),
    ([*LC, "--set", "rov.m=[0,265,80]"], "rov.m: each entry must be > 0"),
    ([*LC, "--set", "rov.m=[-215,265,80]"], "rov.m: each entry must be > 0"),
    ([*LC, "--set", "rov.d_lin=[0,100,50]"], "rov.d_lin: each entry must be > 0"),
    ([*LC, "--set", "rov.d_quad=[-1,0,0]"], "rov.d_quad: each entry must be >= 0"),
    ([*LC, "--set", "tip_stiffness=0"], "tip_stiffness: must be > 0"),
    ([*LC, "--set", "duration_s=-1"], "duration_s: must be > 0"),
    ([*LC, "--set", "pushes.0.duration_s=0"], "pushes.0.duration_s: must be > 0"),
    ([*LC, "--set", "arm.period_s=-0.007"], "arm.period_s: must be > 0"),
    ([*LC, "--set", "vehicle.period_s=0"], "vehicle.period_s: must be > 0"),
    ([*LC, "--set", "task.force_n=nan"], "task.force_n: must be finite"),
    ([*LC, "--set", "duration_s=inf"], "duration_s: must be finite"),
    ([*LC, "--set", "duration_s=1e999"], "duration_s: must be finite"),
    ([*LC, "--set", "surface.point=[0.6,nan,0]"], "surface.point: must be finite"),
    ([*LC, "--set", "arm.force.kp=[0,0,-inf]"], "arm.force.kp: must be finite"),
    ([*LC, "--set", "duration_s=1" + "0" * 400], "duration_s: 1000"),
    ([*LC, "--set", "task.timing.t_end_s=0.5"], "task.timing.t_end_s: must be > t_start_s"),
    (
        [*LC, "--set", "vehicle.w_low_ratio=0.96"],
        "vehicle.w_high_ratio: need w_low_ratio < w_high_ratio",
    ),
    ([*LC, "--set", "arm.cond_stop=50"], "arm.cond_stop: must be > cond_slow"),
    ([*LC, "--set", "arm.cond_slow=0.5"], "arm.cond_slow: a condition number is >= 1"),
    ([*LC, "--set", "surface.normal=[0,0,0]"], "surface.normal: must be non-zero"),
    (
        ["run", "circle", "--set", "surface.axis=[0,0,0]"],
        "surface.axis: must be non-zero",
    ),
    ([*LC, "--set", "arm.position.kp=[15,15]"], "arm.position.kp: expected 3 values, got 2"),
    ([*LC, "--set", "vehicle.gains.kd=2.5"], "vehicle.gains.kd: expected an array"),
    ([*LC, "--set", "arm.force={kp=[0,0,-0.05,1]}"], "arm.force.kp: expected 3 values, got 4"),
    ([*LC, "--set", "arm.force_limit_n=0"], "arm.force_limit_n: must be > 0"),
    ([*LC, "--set", "arm.sensor_max_bad_frames=1.5"], "arm.sensor_max_bad_frames: expected an"),
    ([*LC, "--set", "stability.max_speed=-1"], "stability.max_speed: must be > 0"),
    ([*LC, "--set", "stability.max_force=1"], "stability.max_force: unknown key"),
    ([*LC, "--set", "plant_dt_s=1e-300"], "plant_dt_s: 1e-300 s is too small"),
    ([*LC, "--set", f"sensor.seed={2**70}"], "sensor.seed: must be < 2**63"),
    ([*LC, "--set", "pushes.5.t_start_s=1"], "index 5 of pushes is out of range"),
    (["reproduce", "--set", "nomad.tau_s=0"], "nomad.tau_s: must be > 0"),
]


@pytest.fixture
def no_simulation(monkeypatch):
    import uvms.sim

    def simulate(*args, **kwargs):  # pragma: no cover - reaching it is the failure
        raise AssertionError("bad input reached the simulator")

    monkeypatch.setattr(uvms.sim, "simulate", simulate)


def _one_line_error(capsys, argv):
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.startswith("uvms: error: ") and len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    return err


@pytest.mark.parametrize(("argv", "expected"), CASES, ids=[c[1][:40] for c in CASES])
def test_bad_value_exits_2_naming_it(tmp_path, capsys, no_simulation, argv, expected):
    out = tmp_path / "out"
    err = _one_line_error(capsys, [*argv, "--out", str(out)])
    assert expected in err
    assert not out.exists()  # refused before anything was written


def _file_case(tmp_path, name):
    p = tmp_path / "s.toml"
    good = "duration_s = 1.0\n[arm]\nperiod_s = 0.007\n[arm.position]\nkp = [15.0, 15.0, 0.0]\n"
    if name == "empty":
        p.write_text("")
    elif name == "comments only":
        p.write_text("# nothing here\n\n   \n")
    elif name == "truncated":
        p.write_text(good[: good.index("0.0]") + 2])
    elif name == "binary":
        p.write_bytes(b"\x89PNG\r\n\x1a\n\x00\xff\xfe")
    elif name == "nul":
        p.write_text('name = "a\x00b"\n')
    elif name == "a directory":
        p.mkdir()
    elif name == "missing":
        pass
    return p


FILE_CASES = [
    ("empty", "s.toml: empty scenario file"),
    ("comments only", "s.toml: empty scenario file"),
    ("truncated", "s.toml: invalid TOML"),
    ("binary", "s.toml: cannot read"),
    ("nul", "s.toml: invalid TOML"),
    ("a directory", "s.toml: no such scenario file"),
    ("missing", "s.toml: no such scenario file"),
]


@pytest.mark.parametrize(("case", "expected"), FILE_CASES, ids=[c[0] for c in FILE_CASES])
def test_bad_file_exits_2_naming_it(tmp_path, capsys, no_simulation, case, expected):
    path = _file_case(tmp_path, case)
    err = _one_line_error(capsys, ["run", str(path), "--out", str(tmp_path / "out")])
    assert expected in err


def test_unusable_paths_exit_2(tmp_path, capsys, no_simulation):
    for name in ("a\x00b.toml", "x" * 5000 + ".toml"):  # a NUL byte, a name too long
        err = _one_line_error(capsys, ["run", name, "--out", str(tmp_path / "o")])
        assert "not a usable path" in err or f"{name}: no such scenario file" in err


def test_unreadable_file_exits_2(tmp_path, capsys, no_simulation):
    import os

    path = tmp_path / "locked.toml"
    path.write_text("duration_s = 1.0\n")
    path.chmod(0)
    try:
        if os.access(path, os.R_OK):  # root reads anything: a FIFO-free stand-in is a bad byte
            path.chmod(0o644)
            path.write_bytes(b"duration_s = 1.0\n\xc3\x28\n")
        err = _one_line_error(capsys, ["run", str(path), "--out", str(tmp_path / "o")])
    finally:
        path.chmod(0o644)
    assert "locked.toml: cannot read" in err


def test_out_that_is_a_file_exits_2(tmp_path, capsys, no_simulation):
    target = tmp_path / "file"
    target.write_text("mine\n")
    err = _one_line_error(capsys, ["run", "line-contact", "--out", str(target)])
    assert "--out:" in err and "is not a directory" in err
    assert target.read_text() == "mine\n"


@pytest.mark.live
def test_a_subprocess_shows_one_line_and_no_traceback(tmp_path):
    empty = tmp_path / "empty.toml"
    empty.write_text("")
    r = subprocess.run(
        [sys.executable, "-m", "uvms", "run", str(empty), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    assert r.stderr.strip() == f"uvms: error: {empty}: empty scenario file (no keys)"
