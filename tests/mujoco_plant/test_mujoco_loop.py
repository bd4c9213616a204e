"""The closed loop on MuJoCo: the loop's schedule is the internal loop's, and a built-in on
MuJoCo stays within the cross-check's tolerances of the internal plant."""

import dataclasses
import json

import numpy as np
import pytest

pytest.importorskip("mujoco")

from uvms.cli import main  # noqa: E402
from uvms.report.crosscheck import TOLERANCES, differences  # noqa: E402
from uvms.scenarios import load_scenario  # noqa: E402
from uvms.scenarios.schema import FaultSpec, ToolSpec  # noqa: E402
from uvms.sim import simulate  # noqa: E402
from uvms.sim.mujoco_run import simulate_mujoco  # noqa: E402


def test_the_python_loop_on_the_internal_plant_is_the_compiled_loop():
    """The Python loop that drives MuJoCo, given the internal plant's step, reproduces
    uvms.simulate exactly: the same controllers, schedule and log."""
    s = dataclasses.replace(load_scenario("regulation"), duration_s=6.0)  # the push from 5 s
    a = simulate(s)
    b = simulate_mujoco(s, plant="kernel")
    assert a.data.shape == b.data.shape
    np.testing.assert_array_equal(a.data, b.data)


def _with_the_newer_laws(name: str):
    """Scenarios that use what the controller tick gained after the thesis: the contact
    coordination (unknown-offset), a tool with its tare, injected measurement faults."""
    if name == "unknown-offset":
        return dataclasses.replace(load_scenario(name), duration_s=4.0)
    s = dataclasses.replace(load_scenario("line-contact"), duration_s=3.0)
    tool = ToolSpec(mass_kg=2.0, com_m=(0.0, 0.02, 0.12), volume_m3=0.5e-3, tare_at_start=True)
    faults = (FaultSpec("sensor_saturate", 1.0, 0.3, level_n=8.0),
              FaultSpec("nav_freeze", 1.5, 0.5))  # fmt: skip
    return dataclasses.replace(s, tool=tool, faults=faults)


@pytest.mark.parametrize("name", ["unknown-offset", "line-contact with tool and faults"])
def test_the_python_loop_has_the_compiled_loops_whole_tick(name):
    """The same on the scenarios that need the measurement layer, the tool's compensation,
    the sensor health, the navigation check and the contact coordination: one tick kernel."""
    s = _with_the_newer_laws(name)
    a = simulate(s)
    b = simulate_mujoco(s, plant="kernel")
    assert a.data.shape == b.data.shape and a.fault == b.fault
    np.testing.assert_array_equal(a.data, b.data)
    # and on MuJoCo the same laws act: the coordination's states, the faults' flags
    m = simulate(s, plant="mujoco")
    assert m.complete
    for r in (a, m):
        if name == "unknown-offset":  # free, approaching, in contact (docs/contact.md)
            assert set(np.unique(r["contact_state"])) == {1.0, 2.0, 3.0}
        else:  # the clipped reading flagged while it lasts, the frozen odometry found stale
            on = r.t[r["sensor_saturated"] != 0.0]
            assert on.min() == pytest.approx(1.0, abs=0.007) and on.max() < 1.3
            assert np.any(r["force_hold"] != 0.0)
            stale = r.t[r["nav_invalid"] != 0.0]
            assert stale.size and 1.5 < stale.min() < 2.1


def test_line_contact_on_mujoco_within_tolerance_of_the_internal_plant():
    s = load_scenario("line-contact")
    a = simulate(s)
    b = simulate(s, plant="mujoco")
    assert b.complete and b.meta["plant"] == "mujoco"
    assert b.names == a.names and b.data.shape == a.data.shape
    d = differences(a, b)
    for group, tol in TOLERANCES.items():
        assert d[group]["rms"] < tol, (group, d[group])
    # the force the controller holds (C1: 10 N over the last 5 s) on MuJoCo's contact too
    assert -np.mean(b["force_z"][b.t > b.t[-1] - 5.0]) == pytest.approx(10.0, abs=0.5)


def test_unknown_plant_is_refused_naming_it():
    s = load_scenario("regulation")
    with pytest.raises(ValueError, match="^plant:"):
        simulate(s, plant="bullet")


def test_run_and_crosscheck_commands(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "regulation", "--plant", "mujoco", "--out", str(out), "--no-figures",
                 "--set", "duration_s=0.5"]) == 0  # fmt: skip
    header = (out / "signals.csv").read_text().splitlines()[0]
    assert header.startswith("t,")
    cc = tmp_path / "cc"
    code = main(["crosscheck", "line-contact", "--out", str(cc), "--set", "duration_s=1"])
    assert code == 0
    summary = json.loads((cc / "crosscheck.json").read_text())
    assert list(summary["runs"]) == ["line-contact"]  # the one named, not the five
    diff = summary["runs"]["line-contact"]["differences"]
    assert set(diff) == set(TOLERANCES)
    assert (cc / "figures" / "line-contact.png").stat().st_size > 0
    assert (cc / "line-contact" / "mujoco" / "signals.csv").exists()
    assert "| line-contact | force |" in (cc / "crosscheck.md").read_text()
    with pytest.raises(SystemExit) as exc:
        main(["run", "regulation", "--plant", "bullet", "--out", str(tmp_path / "x")])
    assert exc.value.code == 2
