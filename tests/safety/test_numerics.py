"""Numerical safety of the simulator: divergence caught at the plant step it happens, named,
marked incomplete; a 100x stiffer contact; the plant step halved and doubled."""

import json
import re

import numpy as np
import pytest

from uvms.cli import main
from uvms.scenarios import load_scenario_with_overrides
from uvms.sim import simulate
from uvms.sim.result import CONTRACT_COLUMNS

DIVERGING = ["duration_s=3", "rov.m=[1,1,1]", "vehicle.gains.kp=[1e5,1e5,1e5]"]
# the Python loop is the reference; "auto" runs the compiled engine where it has the options
ENGINES = pytest.mark.parametrize("engine", ["python", "auto"])
UNSTABLE = re.compile(r"^unstable at t = (\d+\.\d{3}) s: (.*)$")


def _contract(result):
    return result.columns(*CONTRACT_COLUMNS)


@ENGINES
def test_absurd_magnitude_stops_the_run_naming_the_quantity(engine):
    """A 1 kg ROV under 1e5 gains: nu passes 100 m/s while still finite; the run stops there."""
    r = simulate(load_scenario_with_overrides("line-contact", DIVERGING), engine=engine)
    assert not r.complete
    m = UNSTABLE.match(r.stop_reason)
    assert m, r.stop_reason
    assert m[2].startswith("vehicle body velocity nu reached ")
    assert m[2].endswith("> stability.max_speed = 100")
    t_stop = float(m[1])
    assert 0.0 < t_stop < 3.0 and r.t[-1] <= t_stop
    assert np.all(np.isfinite(_contract(r)))  # the rows kept are the sound ones
    assert np.all(np.abs(r.columns("veh_u", "veh_v", "veh_r")) <= 100.0)


@pytest.mark.parametrize(
    ("field", "what"),
    [("nu", "vehicle body velocity nu is not finite"), ("q", "joint angles q is not finite")],
)
def test_nan_is_caught_at_the_plant_step_it_appears(monkeypatch, field, what):
    """NaN put into the state after plant tick 1234 (t = 1.234 s, between arm ticks): the run
    stops at that very tick, not at the next arm tick, and says which quantity. (The plant
    step of the Python engine replaced by one that poisons the state there.)"""
    import uvms.kernels.loop as loop
    from uvms.kernels.plant import plant_step

    step = plant_step.py_func

    def poisoned(ps, kin, p, pushes, noise, u, tau, thr_u, t_next):
        step(ps, kin, p, pushes, noise, u, tau, thr_u, t_next)
        if round(t_next / p.d.dt) == 1234:
            getattr(ps, field)[0] = np.nan

    monkeypatch.setattr(loop, "plant_step", poisoned)
    s = load_scenario_with_overrides("regulation", ["duration_s=1.4"])
    r = simulate(s, engine="python")  # the Python plant is the one poisoned
    assert not r.complete
    assert r.stop_reason == f"unstable at t = 1.234 s: {what} (nan)"
    assert r.t[-1] == pytest.approx(176 * 0.007)  # the last arm tick before it
    assert np.all(np.isfinite(_contract(r)))


def test_unstable_run_exits_1_and_its_output_is_marked_incomplete(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["run", "line-contact", "--out", str(out), "--no-figures"]
    assert main(argv + [f"--set={a}" for a in DIVERGING]) == 1
    err = capsys.readouterr().err
    assert "uvms: line-contact stopped early: unstable at t = " in err
    marker = (out / "INCOMPLETE").read_text()
    assert "stopped early: unstable at t = " in marker
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["complete"] is False and manifest["stop_reason"].startswith("unstable at")
    assert {"signals.csv", "scenario.toml"} <= set(manifest["files"])
    rows = (out / "signals.csv").read_text().splitlines()
    assert rows[0].startswith("t,") and 1 < len(rows) < 3 / 0.007


def test_partial_rows_with_inf_are_written(tmp_path):
    """A diverged run's rows may hold inf: the CSV writer keeps them (it used to crash)."""
    from uvms.scenarios import Scenario
    from uvms.sim.result import SIGNALS, Result

    data = np.zeros((2, len(SIGNALS)))
    data[1, :3] = [np.inf, -np.inf, np.nan]
    r = Result(Scenario(), data, tuple(SIGNALS), complete=False, stop_reason="unstable")
    text = r.to_csv(tmp_path / "s.csv").read_text().splitlines()
    assert text[2].startswith("inf,-inf,nan,0,")
    assert not (tmp_path / "s.csv.part").exists()


@ENGINES
def test_contact_100x_stiffer_runs_stably_or_reports_instability(engine):
    """K = 80 kN/m (100x D.3), the approach case: it either settles on the 10 N or stops with
    a named reason; it never ends "complete" with a wild force."""
    s = load_scenario_with_overrides("line-approach", ["tip_stiffness=80000", "duration_s=3"])
    r = simulate(s, engine=engine)
    if r.complete:
        f = r["force_z"][r.t >= 2.0]
        assert abs(f.mean() + 10.0) < 0.5 and f.std() < 1.0
        assert np.max(np.abs(r["force_z"])) < 3 * 10.0  # the touch overshoot included
        assert np.all(np.isfinite(_contract(r)))
    else:
        assert r.stop_reason.startswith(("unstable at t = ", "protective stop at t = "))


@ENGINES
def test_contact_100x_stiffer_pressed_at_t0_is_a_protective_stop(engine):
    """line-contact starts 10 mm into the plane: with K = 80 kN/m that is 800 N at t = 0,
    above the 150 N limit, so the arm stops at the first tick instead of pressing on."""
    r = simulate(
        load_scenario_with_overrides("line-contact", ["tip_stiffness=80000"]), engine=engine
    )
    assert not r.complete and len(r.t) == 1
    assert r.stop_reason.startswith("protective stop at t = 0.000 s: measured force 80")
    assert np.all(r.columns("u1", "u2", "u3", "u4", "u5", "u6") == 0.0)


@ENGINES
def test_halving_and_doubling_the_plant_step_changes_the_result_within_tolerance(engine):
    """The touch and the start of the move of line-approach (sensor noise off, so only the
    discretisation differs) at plant steps 0.35, 0.7 and 1.4 ms (all divide 7 and 140 ms),
    compared on the common 7 ms rows. Tolerances: force 0.05 N (0.5 % of the 10 N task),
    tool and vehicle position 0.1 mm, joints 1e-3 rad. Halving moves the result less than
    doubling (the error shrinks with the step)."""
    base = ["duration_s=2.1", "sensor.noise_std=[0,0,0,0,0,0]", "task.timing.t_start_s=0.1"]
    base += ["task.timing.t_end_s=4.1", "task.timing.ramp_s=1"]
    runs = {
        dt: simulate(
            load_scenario_with_overrides("line-approach", [*base, f"plant_dt_s={dt}"]),
            engine=engine,
        )
        for dt in (0.00035, 0.0007, 0.0014)
    }
    ref = runs[0.0007]
    assert all(r.complete and len(r.t) == len(ref.t) for r in runs.values())
    assert np.min(ref["force_z"]) < -9.0  # it did touch and press
    groups = {
        ("force_z",): 0.05,
        ("ee_x", "ee_y", "ee_z"): 1e-4,
        ("veh_x", "veh_y"): 1e-4,
        ("q1", "q2", "q3", "q4", "q5", "q6"): 1e-3,
    }
    for cols, tol in groups.items():
        half, double = (
            np.max(np.abs(runs[dt].columns(*cols) - ref.columns(*cols))) for dt in (0.00035, 0.0014)
        )
        assert half < tol and double < tol, (cols, half, double)
        assert half < double, cols
