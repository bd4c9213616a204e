"""Each injected fault kind of docs/safety.md is detected on the BlueROV2 Heavy + Reach Alpha 5
(``hull-cleaning``: a 6-DOF vehicle on thrusters, a 4-joint arm, a 1 kHz sensor) as on the
thesis's ``line-contact``: the one loop's health, hold and latch kernels run on every platform.
The true contact force is the tip's compression times its stiffness (``penetration`` times K),
which no controller sees."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from uvms.faults import Fault
from uvms.scenarios import FaultSpec, load_scenario_with_overrides
from uvms.sim import simulate

CASES = ("line-contact", "hull-cleaning")


def _run(name: str, faults=(), sets=()):
    s = load_scenario_with_overrides(name, ["duration_s=6", *sets])
    if faults:
        s = dataclasses.replace(s, faults=tuple(FaultSpec(**f) for f in faults))
    return s, simulate(s)


def _first(r, name: str) -> float:
    on = r[name] != 0.0
    assert on.any(), f"{name} never raised"
    return float(r.t[int(np.argmax(on))])


def _true_peak(s, r) -> float:
    return float(np.nanmax(r["penetration"]) * s.tip_stiffness)


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize(
    ("fault", "code", "periods"),
    [
        (dict(kind="sensor_freeze"), Fault.SENSOR_FROZEN, 10),  # 10 identical samples
        (dict(kind="sensor_slow", rate_hz=2.0), Fault.SENSOR_STALE, 3),
        (dict(kind="sensor_saturate", level_n=8.0), Fault.SENSOR_SATURATED, 3),
    ],
)
def test_an_injected_sensor_fault_holds_then_stops(name, fault, code, periods):
    start = 3.0
    s, r = _run(name, [dict(fault, start_s=start, duration_s=2.0)])
    T = s.arm.period_s
    t_hold = _first(r, "force_hold")
    assert start < t_hold <= start + (periods + 1) * T
    assert r.fault is code and not r.complete
    assert r.t[-1] == pytest.approx(t_hold + s.arm.sensor_hold_s, abs=2 * T)
    assert _true_peak(s, r) < 1.2 * s.task.force_n
    n = 6 if s.arm.urdf is None else 4  # the Zebra-Zero, or the Alpha 5
    assert np.all(r.columns(*(f"u{j}" for j in range(1, n + 1)))[-1] == 0.0)


@pytest.mark.parametrize("name", CASES)
def test_a_nan_sample_holds_from_the_first_tick_then_stops(name):
    s, r = _run(name, [dict(kind="sensor_nan", start_s=3.0, duration_s=1.0)])
    t_hold = _first(r, "force_hold")
    assert 3.0 <= t_hold <= 3.0 + s.arm.period_s
    assert r.fault is Fault.SENSOR
    assert r["sensor_health"][r.t == t_hold][0] == int(Fault.SENSOR)


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize(("kind", "periods"), [("nav_nan", 1), ("nav_freeze", 4)])
def test_bad_navigation_holds_the_vehicle_and_recovers(name, kind, periods):
    """NaN or frozen navigation: tau = 0 (and no thrust), NAV_INVALID, the force axes hold;
    when good data returns it recovers by itself, nothing NaN, the force still held."""
    s, r = _run(name, [dict(kind=kind, start_s=2.0, duration_s=1.5)])
    Tv = s.vehicle.period_s
    assert r.complete, r.stop_reason
    nav = r["nav_invalid"] != 0
    t0 = _first(r, "nav_invalid")
    assert 2.0 <= t0 <= 2.0 + periods * Tv + 1e-9
    assert np.all(r.columns("veh_tau_x", "veh_tau_y", "veh_tau_yaw", "veh_tau_z")[nav] == 0.0)
    assert np.all(r["force_hold"][nav] != 0)
    assert not nav[r.t > 3.5 + 2 * Tv + 1e-9].any()
    after = r.t > 3.8
    cols = [r.names.index(c) for c in ("veh_tau_x", "veh_tau_z", "u1", "ep_x", "ef_z")]
    assert np.all(np.isfinite(r.data[after][:, cols]))
    assert _true_peak(s, r) < 1.2 * s.task.force_n


@pytest.mark.parametrize("name", CASES)
def test_a_nan_joint_reading_is_a_protective_stop(name):
    s, r = _run(name, [dict(kind="joint_read_nan", start_s=2.0, duration_s=0.1, joint=3)])
    assert r.fault is Fault.JOINT_READ
    assert "joint 3" in r.stop_reason
    assert 2.0 <= r.t[-1] <= 2.0 + s.arm.period_s


def test_a_failed_thruster_is_reallocated_over_the_others_and_comes_back():
    """thruster 5 fails from 10 s for 5 s: the allocation uses 7 (thr_alive), commands 0 to
    the dead one, the force stays in its band; afterwards all 8 again."""
    s, r = _run("hull-cleaning", [dict(kind="thruster_fail", thruster=5, start_s=10.0,
                                       duration_s=5.0)], ["duration_s=20"])  # fmt: skip
    assert r.complete
    on = (r.t >= 10.0 + 0.011) & (r.t < 15.0)
    assert np.all(r["thr_alive"][on] == 7) and np.all(r["thr_5"][on] == 0.0)
    assert np.all(r["thr_alive"][r.t >= 15.02] == 8) and np.any(r["thr_5"][r.t >= 15.02] != 0)
    w = r.t >= 3.0
    assert np.max(np.abs(r["ef_z"][w])) < 0.1 * s.task.force_n


def test_a_thruster_fail_on_a_plant_without_thrusters_is_refused_naming_the_table():
    with pytest.raises(ValueError, match=r"faults\.0\.kind: 'thruster_fail' needs thrusters"):
        load_scenario_with_overrides(
            "line-contact", ['faults=[{kind = "thruster_fail", thruster = 2}]']
        )


@pytest.mark.parametrize("current", [(2.0, 0.0, 0.0), (0.0, 2.0, 0.0), (0.0, -2.0, 0.0)])
def test_a_2_m_s_current_ends_in_a_protective_stop_never_complete(current):
    """Beyond what the vehicle's thrust holds, the run stops on a fault (a sensor hold, the
    singularity guard or the divergence check), never "complete"."""
    s, r = _run("hull-cleaning", sets=[f"rov.current_w={list(current)}", "duration_s=32"])
    assert not r.complete and r.fault is not Fault.NONE
    assert np.nanmax(np.abs(r["force_z"])) <= 100.0 + 1e-9  # never past the sensor's range
