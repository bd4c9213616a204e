"""Per-run metrics on synthetic results whose answers are worked out by hand."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from uvms.scenarios import load_scenario
from uvms.sim.result import SIGNALS, Result
from uvms.sweep.metrics import METRICS, compute_metrics, run_status


def _result(scenario, n, **columns):
    names = tuple(SIGNALS)
    data = np.zeros((n, len(names)))
    for name, values in columns.items():
        data[:, names.index(name)] = values
    return Result(scenario, data, names)


@pytest.fixture(scope="module")
def synthetic():
    """line-contact (force 10 N, selection (0, 0, 1)) on a 0.01 s grid from 0 to 2 s."""
    s = load_scenario("line-contact")
    t = np.round(np.arange(201) * 0.01, 10)
    pen = np.where(t >= 0.5, 0.01, 0.0)  # contact from row 50, t = 0.5 s
    ef = np.where(t < 0.5, 100.0, np.where(t < 1.0, 2.0, 0.1))  # 100 N before contact: ignored
    ep_x, ep_y, ep_z = np.zeros(201), np.zeros(201), np.zeros(201)
    ep_x[30], ep_y[30] = 0.003, 0.004  # |(ep_x, ep_y)| = 0.005
    ep_x[60] = 0.0045
    ep_z[:] = 1.0  # the force-controlled axis: not a tracking error
    veh_x, veh_y = np.zeros(201), np.zeros(201)
    veh_x[120], veh_y[120] = 1.3, 2.4
    ref_x, ref_y = np.zeros(201), np.zeros(201)
    ref_x[120], ref_y[120] = 1.0, 2.0  # 0.5 m away
    veh_x[10] = 0.45
    w = np.full(201, 0.02)
    w[77] = 0.011
    dls, lim = np.zeros(201), np.zeros(201)
    dls[[3, 4, 150]] = 1
    lim[[10, 11]] = 1
    return _result(s, 201, t=t, penetration=pen, ef_z=ef, ep_x=ep_x, ep_y=ep_y, ep_z=ep_z,
                   veh_x=veh_x, veh_y=veh_y, veh_ref_x=ref_x, veh_ref_y=ref_y,
                   manipulability=w, dls_active=dls, joint_limited=lim)  # fmt: skip


def test_metrics_of_a_synthetic_run(synthetic):
    m = compute_metrics(synthetic)
    assert set(m) == set(METRICS)
    assert m["t_contact_s"] == pytest.approx(0.5)
    # rows 50..99 at 2 N (50 rows) and 100..200 at 0.1 N (101 rows)
    assert m["force_err_rms_n"] == pytest.approx(math.sqrt((50 * 4 + 101 * 0.01) / 151))
    # band 0.5 N; a 10-row trailing mean ending at row k holds 109 - k rows at 2 N for
    # k = 100..109: mean <= 0.5 needs 2 n + 0.1 (10 - n) <= 5, n <= 2, k >= 107: t = 1.07 s
    assert m["force_settling_s"] == pytest.approx(1.07 - 0.5)
    assert m["max_tracking_err_m"] == pytest.approx(0.005)
    assert m["vehicle_excursion_m"] == pytest.approx(0.5)
    assert m["min_manipulability_m3"] == pytest.approx(0.011)
    assert (m["dls_ticks"], m["joint_limited_ticks"], m["sensor_saturated_ticks"]) == (3, 2, 0)


def test_a_force_that_never_settles_and_a_run_without_force_control(synthetic):
    ef = synthetic["ef_z"].copy()
    ef[-1] = 50.0  # the last sample leaves the band: not settled by the end
    data = synthetic.data.copy()
    data[:, synthetic.names.index("ef_z")] = ef
    m = compute_metrics(dataclasses.replace(synthetic, data=data))
    assert math.isnan(m["force_settling_s"])
    assert not math.isnan(m["force_err_rms_n"])
    s = synthetic.scenario
    no_force = dataclasses.replace(s, task=dataclasses.replace(s.task, force_n=0.0))
    m = compute_metrics(dataclasses.replace(synthetic, scenario=no_force))
    for name in ("t_contact_s", "force_err_rms_n", "force_settling_s"):
        assert math.isnan(m[name])
    assert m["max_tracking_err_m"] == pytest.approx(0.005)


def test_tracking_error_uses_the_position_controlled_axes(synthetic):
    s = synthetic.scenario
    all_position = dataclasses.replace(s, arm=dataclasses.replace(s.arm, selection=(0, 0, 0)))
    m = compute_metrics(dataclasses.replace(synthetic, scenario=all_position))
    assert m["max_tracking_err_m"] == pytest.approx(math.sqrt(0.005**2 + 1.0))


def test_run_status():
    s = load_scenario("line-contact")
    assert run_status(_result(s, 3)) == ("ok", "")
    stopped = dataclasses.replace(
        _result(s, 3), complete=False, stop_reason="the state became non-finite at t = 1 s"
    )
    assert run_status(stopped) == ("unstable", "the state became non-finite at t = 1 s")
