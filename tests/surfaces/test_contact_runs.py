"""The contact coordination in closed loop (docs/contact.md): the three built-ins against
surfaces the controller is not told, against the thesis's coordination on the same world; the
thesis mode unchanged; a few suite cases (the full suite is not run in CI)."""

import dataclasses
import math

import numpy as np
import pytest

from uvms.faults import Fault
from uvms.report.surfaces import case_metrics, case_scenario, contact_events, run_suite
from uvms.scenarios import builtin_names, load_scenario
from uvms.scenarios.schema import Q_STAR_DEG, ArmSpec, Scenario
from uvms.signals import SIGNALS
from uvms.sim import simulate

THESIS_COLUMNS = [n for n in SIGNALS if n not in (
    "contact_state", "normal_est_x", "normal_est_y", "normal_est_z", "normal_est_std",
    "surface_curvature",
)]  # fmt: skip


def _mode(s, mode):
    return dataclasses.replace(s, arm=dataclasses.replace(s.arm, coordination=mode))


def _force(r):
    return np.linalg.norm(r.columns("force_x", "force_y", "force_z"), axis=1)


def _angle_deg(a, b):
    return math.degrees(math.acos(min(1.0, abs(float(np.dot(a, b))))))


@pytest.fixture(scope="module")
def plane_runs():
    s = load_scenario("unknown-plane")
    return s, simulate(_mode(s, "contact")), simulate(_mode(s, "thesis"))


def test_defaults_and_the_thesis_built_ins():
    assert ArmSpec().coordination == "contact" and Scenario().arm.coordination == "contact"
    for name in builtin_names():
        assert load_scenario(name).arm.coordination == "thesis", name
    for name in ("unknown-plane", "unknown-offset", "unknown-cylinder"):
        assert load_scenario(name).arm.coordination == "contact", name


def test_an_unknown_tilted_plane(plane_runs):
    """Thesis coordination: the arm stretches to the singularity stop. Contact coordination:
    the run completes at 10 N on the plane, the estimated normal is the plane's, the tool
    turned with it, the vehicle followed the receding plane and the arm ends near q*."""
    s, r, th = plane_runs
    assert not th.complete and th.fault == Fault.COND_STOP
    assert r.complete, r.stop_reason
    assert [e[1:] for e in contact_events(r)] == [("approach", "touch-down"),
                                                  ("touch-down", "contact")]  # fmt: skip
    m = case_metrics({"kind": "plane"}, s, r)
    assert m["success"] and m["fraction_in_band"] > 0.95
    assert m["peak_touchdown_n"] <= 1.2 * s.task.force_n
    assert m["progress"] == pytest.approx(1.0, abs=0.02)
    n_true = np.array(s.surface.normal)
    assert _angle_deg(r.columns("normal_est_x", "normal_est_y", "normal_est_z")[-1], n_true) < 1.5
    assert r["normal_est_std"][-1] < math.radians(1.0)
    # the tool's axis (z of e) points into the plane; the deformed tip is on it
    d = (r.columns("ee_x", "ee_y", "ee_z")[r["contact_state"] == 3] - s.surface.point) @ n_true
    assert np.abs(d).max() < 1e-9
    q_end = np.degrees(r.columns("q1", "q2", "q3", "q4", "q5", "q6")[-1])
    assert np.abs(q_end - np.array(Q_STAR_DEG)).max() < 10.0
    veh = r.columns("veh_x", "veh_y", "veh_yaw")[-1]
    assert veh[0] > 0.12  # came forward with the receding plane (0.17 m over the line)
    assert math.degrees(veh[2]) == pytest.approx(20.0, abs=3.0)  # turned to face it


def test_an_unknown_offset_approach_and_soft_touch_down():
    s = load_scenario("unknown-offset")
    r = simulate(s)
    assert r.complete, r.stop_reason
    ev = contact_events(r)
    assert [e[1:] for e in ev] == [("approach", "touch-down"), ("touch-down", "contact")]
    # 70 mm at 30 mm/s, after the first tick
    assert ev[0][0] == pytest.approx((0.07 + s.arm.contact.on_threshold_n / 800.0) / 0.03,
                                     abs=0.1)  # fmt: skip
    m = case_metrics({"kind": "plane"}, s, r)
    assert m["success"] and m["peak_touchdown_n"] <= 1.2 * s.task.force_n
    assert r.columns("veh_x", "veh_y", "veh_yaw")[-1][0] == pytest.approx(0.07, abs=0.02)
    q_end = np.degrees(r.columns("q1", "q2", "q3", "q4", "q5", "q6")[-1])
    assert np.abs(q_end - np.array(Q_STAR_DEG)).max() < 5.0


def test_an_unknown_cylinder_is_gone_around_once():
    s = load_scenario("unknown-cylinder")
    r = simulate(s)
    assert r.complete, r.stop_reason
    c = np.array(s.surface.point)
    x = r.columns("ee_x", "ee_y", "ee_z")
    f = _force(r)
    on = r["contact_state"] == 3
    ang = np.unwrap(np.arctan2(x[on, 1] - c[1], x[on, 0] - c[0]))
    assert (ang[-1] - ang[0]) / (2 * math.pi) == pytest.approx(s.task.turns, abs=0.02)
    assert np.mean(np.abs(f[on] - s.task.force_n) <= 1.5) > 0.95
    # the estimated radius (rigid tool path, |f|/K = 12.5 mm inside) within 20 %
    assert 1.0 / r["surface_curvature"][-1] == pytest.approx(s.surface.radius, rel=0.2)


def test_the_coordinations_agree_without_a_force_task():
    """force_n = 0: the contact coordination stays in free motion, the thesis's law: the
    same signals, bit for bit, as the thesis coordination."""
    s = load_scenario("regulation")
    a = simulate(s)
    b = simulate(_mode(s, "contact"))
    assert s.task.force_n == 0.0 and set(b["contact_state"]) == {0.0}
    cols = [a.names.index(n) for n in THESIS_COLUMNS]
    assert np.array_equal(a.data[:, cols], b.data[:, cols], equal_nan=True)


def test_no_surface_along_the_expected_normal_is_a_no_contact_fault():
    s = load_scenario("unknown-offset")
    s = dataclasses.replace(s, task=dataclasses.replace(s.task, expected_normal=(0.0, 1.0, 0.0)))
    r = simulate(s)
    assert not r.complete and r.fault == Fault.NO_CONTACT
    assert "arm.contact.reapproach_m" in r.stop_reason
    x = r.columns("ee_rigid_x", "ee_rigid_y", "ee_rigid_z")
    assert np.linalg.norm(x[-1] - x[0]) == pytest.approx(s.arm.contact.reapproach_m, abs=0.01)


def test_a_few_suite_cases_in_both_modes():
    cases = [
        {"id": 0, "kind": "plane", "tilt_deg": 20.0, "azimuth_deg": 180.0, "offset_m": 0.08,
         "radius_m": 0.0},
        {"id": 1, "kind": "plane", "tilt_deg": 15.0, "azimuth_deg": 70.0, "offset_m": 0.0,
         "radius_m": 0.0},
        {"id": 2, "kind": "cylinder", "tilt_deg": 0.0, "azimuth_deg": 0.0, "offset_m": 0.06,
         "radius_m": 0.2},
        {"id": 3, "kind": "cylinder", "tilt_deg": 0.0, "azimuth_deg": 0.0, "offset_m": 0.02,
         "radius_m": 1.0},
    ]  # fmt: skip
    rows = run_suite(cases)
    assert len(rows) == 8
    contact = [r for r in rows if r["mode"] == "contact"]
    assert all(r["success"] for r in contact), [r for r in contact if not r["success"]]
    for r in contact:
        assert r["peak_touchdown_n"] <= 12.0
        assert r["progress"] == pytest.approx(1.0, abs=0.05)
        assert r["path_error_m"] < 0.005
    # the suite's scenarios: the world in [surface], the coordination as asked
    s = case_scenario(cases[0], "thesis")
    assert s.arm.coordination == "thesis" and s.surface.kind == "plane"
    assert np.dot(s.surface.normal, [-1.0, 0.0, 0.0]) == pytest.approx(math.cos(math.radians(20)))


def test_the_contact_coordination_runs_the_same_with_the_jit_off():
    """line-contact's world under the contact coordination (pressing at the start: touch-down,
    then contact and the line), 1.2 s: the Python engine gives the compiled one's signals."""
    s = _mode(load_scenario("line-contact"), "contact")
    s = dataclasses.replace(s, duration_s=1.2)
    a = simulate(s, engine="compiled")
    b = simulate(s, engine="python")
    assert set(a["contact_state"]) == {2.0, 3.0}
    assert np.all(np.isfinite(a.data))
    np.testing.assert_allclose(a.data, b.data, rtol=0, atol=1e-9)
