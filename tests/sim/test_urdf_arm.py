"""A serial arm from URDF in the one loop (uvms.kernels.chain): the package's zebra_zero.urdf
against the closed-form Zebra-Zero (two independent kinematics: Pinocchio-derived chain arrays
against appendix D), a second, non-Zebra 6-joint arm whose tool axes are not its wrist's,
JIT on against JIT off, and a scenario file with a relative ``urdf`` through ``uvms run``."""

from __future__ import annotations

import dataclasses
import functools
import shutil
from pathlib import Path

import numpy as np
import pytest

from uvms.arms.select import arm_of_scenario
from uvms.arms.urdf import UrdfArm, from_urdf, zebra_zero_urdf_path
from uvms.faults import Fault
from uvms.scenarios import builtin_names, load_scenario
from uvms.sim import simulate
from uvms.sim.params import preferred_posture

ELBOW = Path(__file__).parent.parent / "data" / "elbow6.urdf"
LINKS = {"base_link": "base_link", "tip_link": "tool_link", "wrist_link": "wrist_link"}


def _urdf(s, path: Path | str):
    return dataclasses.replace(s, arm=dataclasses.replace(s.arm, urdf=str(path), **LINKS))


@functools.lru_cache(maxsize=4)
def _elbow_scenario(duration: float = 5.0):
    """tracking's gains on the elbow arm: a 30 mm line along -y in 0.5..3.5 s, no push,
    starting at the arm's optimal posture (q* of 6.2, 6.3), so the vehicle's reference
    (4.48)-(4.50) starts where the vehicle is."""
    s = load_scenario("tracking")
    task = dataclasses.replace(
        s.task,
        displacement_m=(0.0, -0.03, 0.0),
        timing=dataclasses.replace(s.task.timing, t_start_s=0.5, t_end_s=3.5, ramp_s=1.0),
    )
    s = dataclasses.replace(
        _urdf(s, ELBOW), task=task, duration_s=duration, pushes=(),
        vehicle=dataclasses.replace(s.vehicle, posture="optimal"),
    )  # fmt: skip
    arm = arm_of_scenario(dataclasses.replace(s, q0_deg=(0.0, 30.0, 60.0, 0.0, 60.0, 0.0)))
    q_star = preferred_posture(arm, "optimal", np.radians([0.0, 30.0, 60.0, 0.0, 60.0, 0.0]))
    return dataclasses.replace(s, q0_deg=tuple(np.degrees(q_star)))


@pytest.mark.parametrize("name", builtin_names())
def test_zebra_zero_urdf_gives_the_closed_form_signals(name):
    """The whole run (every built-in, full length) on the chain kernel from the package's
    URDF against the closed form: every signal within 1e-6."""
    s = load_scenario(name)
    a = simulate(s)
    b = simulate(_urdf(s, zebra_zero_urdf_path()))
    assert a.complete and b.complete and b.fault is Fault.NONE
    assert a.names == b.names and a.data.shape == b.data.shape
    assert np.all(np.isnan(a.data) == np.isnan(b.data))
    np.testing.assert_allclose(b.data, a.data, rtol=0, atol=1e-6, equal_nan=True)
    assert b.meta["w_star"] == pytest.approx(a.meta["w_star"], rel=1e-12)
    np.testing.assert_allclose(b.meta["q_star_deg"], a.meta["q_star_deg"], atol=1e-12)


@pytest.mark.parametrize(
    ("name", "arm"),
    [
        ("tracking", {"law": "coupled", "orientation": "rpy"}),  # the chain's full J_e
        ("tracking", {"orientation": "quaternion"}),
        ("line-contact", {"frame": "surface", "joint_model": "first_order"}),
    ],
)
def test_every_law_and_frame_runs_on_the_chain(name, arm):
    """The closed-loop orientation, the coupled law and the surface frame on the chain of
    zebra_zero.urdf give the closed form's signals to 1e-6 (6 s of each)."""
    s = load_scenario(name)
    s = dataclasses.replace(s, duration_s=6.0, arm=dataclasses.replace(s.arm, **arm))
    a = simulate(s)
    b = simulate(_urdf(s, zebra_zero_urdf_path()))
    assert a.complete and b.complete
    np.testing.assert_allclose(b.data, a.data, rtol=0, atol=1e-6, equal_nan=True)


def test_an_explicit_urdf_arm_is_the_scenarios():
    """``simulate(s, arm=UrdfArm)`` runs the chain too, and overrides a scenario without urdf."""
    s = dataclasses.replace(load_scenario("line-contact"), duration_s=2.0)
    arm = from_urdf(zebra_zero_urdf_path(), **LINKS)
    assert isinstance(arm, UrdfArm)
    a = simulate(s, arm=arm)
    b = simulate(_urdf(s, zebra_zero_urdf_path()))
    np.testing.assert_array_equal(a.data, b.data)
    c = simulate(s)  # the closed form: equal to rounding, not bit for bit
    np.testing.assert_allclose(a.data, c.data, rtol=0, atol=1e-6, equal_nan=True)
    assert not np.array_equal(a.data, c.data, equal_nan=True)


def test_a_second_arm_tracks_a_line_holding_its_tool():
    """The elbow arm (x-y-x wrist, tool z along the wrist's x): the tool follows the line to
    under a millimetre while the vehicle carries the base along, and the open-loop wrist
    (6.4.1, the chain's numeric IK) holds the tool's rotation R_we (not R_wp) at R_we^d."""
    r = simulate(_elbow_scenario())
    assert r.complete and r.fault is Fault.NONE, r.stop_reason
    ee = r.columns("ee_x", "ee_y", "ee_z")
    ref = r.columns("ee_ref_x", "ee_ref_y", "ee_ref_z")
    err = np.linalg.norm(ee - ref, axis=1)
    moved = ee[-1] - ee[0]
    assert moved[1] == pytest.approx(-0.03, abs=1e-3) and abs(moved[0]) < 1e-3
    assert err.max() < 2e-3 and err[-1] < 5e-4
    assert np.nanmax(r["ori_err"]) < 1e-4
    veh = r.columns("veh_x", "veh_y", "veh_yaw")
    assert veh[-1, 1] == pytest.approx(-0.03, abs=5e-3)  # the vehicle followed (4.48)
    q = r.columns("q1", "q2", "q3", "q4", "q5", "q6")
    np.testing.assert_allclose(q[-1], np.radians(r.scenario.q0_deg), atol=0.05)  # near q*


def test_the_second_arms_tool_axes_are_not_its_wrists():
    """The premise of the test above: R_be and R_bp differ by 90 degrees on the elbow arm, so
    kernels that took R_be = R_bp (the Zebra-Zero's tool) would log ori_err near 90 degrees
    and drive the wrist to the wrong rotation."""
    arm = arm_of_scenario(_elbow_scenario())
    q = np.radians(_elbow_scenario().q0_deg)
    R_be, R_bp = arm.fk(q)[:3, :3], arm.fk_wrist(q)[:3, :3]
    angle = np.degrees(np.arccos(np.clip((np.trace(R_bp.T @ R_be) - 1) / 2, -1, 1)))
    assert angle == pytest.approx(90.0, abs=1e-9)


def test_jit_on_and_off_agree_on_a_urdf_arm():
    s = _elbow_scenario(0.3)
    a = simulate(s, engine="compiled")
    b = simulate(s, engine="python")
    assert a.data.shape == b.data.shape and np.all(np.isfinite(a.data))
    np.testing.assert_allclose(a.data, b.data, rtol=0, atol=1e-9)


def test_a_scenario_file_with_a_relative_urdf_runs_from_the_command_line(tmp_path, monkeypatch):
    """``uvms run FILE --out DIR`` with ``[arm] urdf = "elbow6.urdf"`` beside the file, run
    from another working directory."""
    from uvms.cli import main
    from uvms.outputs import write_scenario

    folder = tmp_path / "scn"
    folder.mkdir()
    shutil.copy(ELBOW, folder / "elbow6.urdf")
    s = _elbow_scenario(1.0)
    s = dataclasses.replace(s, arm=dataclasses.replace(s.arm, urdf="elbow6.urdf"))
    path = write_scenario(s, folder / "elbow.toml", "test")
    text = path.read_text()
    assert 'urdf = "elbow6.urdf"' in text
    work = tmp_path / "elsewhere"
    work.mkdir()
    monkeypatch.chdir(work)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--no-figures"]) == 0
    signals = np.genfromtxt(out / "signals.csv", delimiter=",", names=True)
    direct = simulate(dataclasses.replace(s, arm=dataclasses.replace(s.arm, urdf=str(ELBOW))))
    assert signals.shape[0] == direct.data.shape[0] == 1000 // 7 + 1
    np.testing.assert_allclose(signals["q3"], direct["q3"], rtol=0, atol=1e-9)


def test_arms_the_loop_does_not_take_are_refused_naming_the_field():
    s = _elbow_scenario()
    two = from_urdf(ELBOW, base_link="base_link", tip_link="l2")
    with pytest.raises(ValueError, match="arm: a UrdfArm of 2 joints"):
        simulate(s, arm=two)  # three joints at least place the tool point
    no_wrist = from_urdf(ELBOW, base_link="base_link", tip_link="tool_link")
    with pytest.raises(ValueError, match='arm.law: "decoupled"'):
        simulate(s, arm=no_wrist)  # the decoupled law needs the wrist centre
    thesis = dataclasses.replace(s, vehicle=dataclasses.replace(s.vehicle, posture="thesis"))
    with pytest.raises(ValueError, match="vehicle.posture"):
        simulate(thesis)  # the Zebra-Zero's q* (6.4) is outside the elbow arm's limits
