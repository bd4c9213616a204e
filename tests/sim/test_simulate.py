"""The simulator: scheduling on integer ticks, the log's contract, and runs the thesis did not
make (a tilted plane, another cylinder, a plane approached at an angle)."""

from __future__ import annotations

import csv
import dataclasses
import math

import numpy as np
import pytest

from uvms.arms import zebra_zero
from uvms.scenarios import load_scenario
from uvms.scenarios.schema import Gains, SurfaceSpec, TaskSpec, TimingSpec
from uvms.sim import CONTRACT_COLUMNS, simulate
from uvms.sim.result import SIGNALS

CONTRACT = (
    "t ee_x ee_y ee_z ee_ref_x ee_ref_y ee_ref_z force_x force_y force_z veh_x veh_y veh_yaw "
    "veh_ref_x veh_ref_y veh_ref_yaw q1 q2 q3 q4 q5 q6 veh_force_x veh_force_y"
).split()


def _short(name: str, duration: float, **changes):
    s = load_scenario(name)
    return dataclasses.replace(s, duration_s=duration, **changes)


@pytest.fixture(scope="module")
def short_run():
    return simulate(_short("line-contact", 2.0))


def test_contract_columns_come_first_in_order():
    assert list(CONTRACT_COLUMNS) == CONTRACT
    assert list(SIGNALS)[: len(CONTRACT)] == CONTRACT


def test_one_row_per_arm_tick_on_integer_ticks(short_run):
    r = short_run
    n = 2000 // 7  # plant ticks 0..2000, an arm tick every 7
    assert r.data.shape[0] == n + 1
    assert np.array_equal(r.t, np.arange(n + 1) * 7 * 0.001)  # k * dt, k integer: no drift
    assert r.complete and np.all(np.isfinite(r.data))


def test_vehicle_reference_is_held_between_vehicle_ticks():
    """The vehicle controller runs every 140 ms = 20 arm rows: its outputs are piecewise constant
    in blocks of 20 rows starting at t = 0 (zero-order hold)."""
    r = simulate(_short("tracking", 4.0))
    yref = r["veh_ref_y"]
    blocks = yref[: (yref.size // 20) * 20].reshape(-1, 20)
    assert np.all(blocks == blocks[:, :1])
    assert np.unique(blocks[:, 0]).size > 3  # and it does change from block to block


def test_csv_has_the_contract_header_and_all_rows(short_run, tmp_path):
    path = short_run.to_csv(tmp_path / "signals.csv")
    with path.open() as f:
        rows = list(csv.reader(f))
    assert rows[0][: len(CONTRACT)] == CONTRACT
    assert len(rows) == short_run.data.shape[0] + 1
    back = np.array(rows[1:], dtype=float)
    assert np.array_equal(back, short_run.data)  # repr() round-trips floats exactly
    assert not list(tmp_path.glob("*.part"))


def test_initial_state_matches_the_thesis(short_run):
    """(7.1b): tool at (0.6855, 0.008, 0.03592) with the rigid tip; 10 mm in the plane: 8 N."""
    r = short_run
    assert r["ee_rigid_x"][0] == pytest.approx(0.6855, abs=5e-5)
    assert r["ee_x"][0] == pytest.approx(0.6755, abs=1e-12)  # deformed tip on the plane
    assert r["force_z"][0] == pytest.approx(-8.0, abs=0.3)  # noise of the sensor model
    assert r["veh_force_y"][0] == pytest.approx(-8.0, abs=0.3)  # pushes the vehicle back


def _settled(r, name, t0):
    return float(np.mean(r[name][r.t >= t0]))


def test_tilted_plane():
    """A plane tilted 20 deg about z, force controlled along its normal (constraint frame fixed
    to the surface, 5.6), the tool kept at its initial orientation by the quaternion law, so
    20 deg off the normal: the normal force settles at 10 N, the tool axis sees 10 cos 20 deg,
    and the tip slides 50 mm down the plane while staying on it."""
    a = math.radians(20.0)
    n = (-math.cos(a), math.sin(a), 0.0)
    x0 = np.array([0.6855, 0.008, 0.03592])
    point = tuple(x0 + 0.005 * np.array(n))  # 5 mm in front of the tip: contact at once
    base = load_scenario("line-contact")
    s = dataclasses.replace(
        base,
        duration_s=8.0,
        surface=SurfaceSpec("plane", point, n),
        task=dataclasses.replace(
            base.task,
            displacement_m=(0.0, 0.0, -0.05),
            timing=TimingSpec(1.0, 6.0, "trapezoid", 1.0),
        ),
        arm=dataclasses.replace(base.arm, frame="surface", orientation="quaternion"),
    )
    r = simulate(s)
    assert r.complete
    late = r.t >= 6.0
    f = np.linalg.norm(r.columns("force_x", "force_y", "force_z")[late].mean(axis=0))
    assert f == pytest.approx(10.0, abs=0.2)
    assert np.mean(-r["force_z"][late]) == pytest.approx(10.0 * math.cos(a), abs=0.2)
    d = (r.columns("ee_x", "ee_y", "ee_z") - np.array(point)) @ np.array(n)
    assert np.abs(d).max() < 1e-9  # the deformed tip is on the plane
    assert r["ee_z"][-1] - r["ee_z"][0] == pytest.approx(-0.05, abs=2e-3)


def test_cylinder_of_another_radius():
    """Half a turn around a cylinder of radius 0.2 m (the thesis: 0.3 m): force at 10 N, the
    tip on the cylinder, the tracking error small."""
    base = load_scenario("circle")
    r0 = 0.2
    s = dataclasses.replace(
        base,
        duration_s=22.0,
        surface=SurfaceSpec("cylinder", (0.6855 + r0, 0.008, 0.0), axis=(0, 0, 1), radius=r0),
        task=dataclasses.replace(
            base.task, turns=0.5, timing=TimingSpec(1.0, 21.0, "trapezoid", 4.0)
        ),
    )
    r = simulate(s)
    assert r.complete
    c = np.array([0.6855 + r0, 0.008])
    rad = np.linalg.norm(r.columns("ee_x", "ee_y") - c, axis=1)
    assert np.abs(rad[r.t > 0.5] - r0).max() < 1e-9
    assert np.mean(-r["force_z"][r.t > 3.0]) == pytest.approx(10.0, abs=0.5)
    e = r.columns("ee_ref_x", "ee_ref_y") - r.columns("ee_x", "ee_y")
    assert np.linalg.norm(e, axis=1)[r.t > 3.0].max() < 5e-3
    # the robot went half way round: the vehicle turned by about 180 deg
    assert math.degrees(r["veh_yaw"][-1]) == pytest.approx(180.0, abs=10.0)


def test_plane_approached_at_an_angle():
    """The tool axis 15 deg off the normal of the plane (wrist-frame force control, as in
    chapter 7): contact is made and the force along p_z settles so the normal force is such that
    the tool-axis component is 10 N; the deformed tip is on the plane."""
    base = load_scenario("line-approach")
    a = math.radians(15.0)
    n = (-math.cos(a), -math.sin(a), 0.0)
    x0 = np.array([0.6855, 0.008, 0.03592])
    point = tuple(x0 - 0.01 * np.array(n))  # 10 mm ahead along the normal
    s = dataclasses.replace(
        base,
        duration_s=10.0,
        surface=SurfaceSpec("plane", point, n),
        task=TaskSpec("hold", force_n=10.0, force_ramp_s=1.0),
    )
    r = simulate(s)
    assert r.complete
    t_contact = r.t[np.argmax(r["penetration"] > 0)]
    assert 0.2 < t_contact < 3.0
    assert _settled(r, "force_z", 8.0) == pytest.approx(-10.0, abs=0.3)
    d = (r.columns("ee_x", "ee_y", "ee_z") - np.array(point)) @ np.array(n)
    assert np.abs(d[r.t > t_contact + 0.1]).max() < 1e-9
    # the contact force is along the normal, 15 deg off the tool axis: a p_x or p_y part
    f_t = np.hypot(_settled(r, "force_x", 8.0), _settled(r, "force_y", 8.0))
    assert f_t == pytest.approx(10.0 * math.tan(a), rel=0.1)


def test_absurd_gains_are_held_by_the_joint_limits():
    """A force gain 1e6 times table 7.1's: the commands saturate at the joint speed and position
    limits, the run stays finite, and every cut is recorded."""
    base = load_scenario("line-contact")
    s = dataclasses.replace(
        base, duration_s=3.0, arm=dataclasses.replace(base.arm, force=Gains((0, 0, -5e4)))
    )
    r = simulate(s)
    assert r.complete and np.all(np.isfinite(r.data))
    q = r.columns("q1", "q2", "q3", "q4", "q5", "q6")
    arm = zebra_zero()
    assert np.all(q >= arm.q_min - 1e-12) and np.all(q <= arm.q_max + 1e-12)
    u = r.columns("u1", "u2", "u3", "u4", "u5", "u6")
    assert np.abs(u).max() <= math.radians(90.0) + 1e-9
    assert r.meta["joint_limited_ticks"] > 0
    assert r.meta["joint_limited_ticks"] == int(r["joint_limited"].sum())


def test_optimal_posture_changes_the_vehicle_reference():
    """posture = "optimal": q* is the maximum of |det J_p| (q2 31.3, q3 -160.7 deg), so the
    vehicle's reference at t = 0 is no longer the start pose."""
    base = load_scenario("regulation")
    s = dataclasses.replace(
        base, duration_s=0.5, vehicle=dataclasses.replace(base.vehicle, posture="optimal")
    )
    r = simulate(s)
    assert r.meta["q_star_deg"][1] == pytest.approx(31.31, abs=0.05)
    assert r.meta["q_star_deg"][2] == pytest.approx(-160.73, abs=0.05)
    assert np.hypot(r["veh_ref_x"][0], r["veh_ref_y"][0]) > 0.01


def test_hysteresis_keeps_the_vehicle_still_until_the_arm_loses_manipulability():
    """(6.5): with the band [0.8, 0.95] w(q*), the vehicle stays put while the tool moves out
    along +x and the arm stretches; it moves once w(q) falls below 0.8 w(q*)."""
    base = load_scenario("tracking")
    task = dataclasses.replace(
        base.task, displacement_m=(0.16, 0.0, 0.0), timing=TimingSpec(0.0, 6.0, "trapezoid", 2.0)
    )
    s = dataclasses.replace(
        base,
        duration_s=10.0,
        pushes=(),
        task=task,
        vehicle=dataclasses.replace(base.vehicle, hysteresis=True, alignment=False),
    )
    r = simulate(s)
    moving = r["vehicle_moving"] > 0
    first = int(np.argmax(moving))
    assert first > 0 and moving.any()
    w_star = r.meta["w_star"]
    # the switch is checked at vehicle ticks (every 20 rows): it comes within one period
    assert np.all(r["manipulability"][: max(0, first - 20)] >= 0.8 * w_star)
    assert r["manipulability"][first] < 0.8 * w_star
    still = np.hypot(r["veh_x"][:first], r["veh_y"][:first])
    assert still.max() < 1e-3  # only the sensor noise (tau_E) moves it before the switch
    assert np.hypot(r["veh_x"][-1], r["veh_y"][-1]) > 0.05


def test_first_order_joints_still_settle_the_force():
    """Joints with a 10 ms inner velocity loop (fig. 4.2) instead of q_dot = u: the line with
    contact still settles at 10 N."""
    base = load_scenario("line-contact")
    arm = dataclasses.replace(base.arm, joint_model="first_order", joint_time_constant_s=0.01)
    r = simulate(dataclasses.replace(base, duration_s=4.0, arm=arm))
    assert r.complete
    assert np.mean(-r["force_z"][r.t > 3.0]) == pytest.approx(10.0, abs=0.3)
