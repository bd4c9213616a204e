"""Scenario regressions: the five built-in runs reproduce every claim of chapters 7 and 8
(thesis.md section 5), as evaluated by :mod:`uvms.report.claims` with its stated tolerances.

The runs take about 80 s together; they are shared by the tests of this module.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from uvms.report.claims import evaluate_claims, thesis_claims
from uvms.scenarios import builtin_names, load_scenario
from uvms.sim import simulate


@pytest.fixture(scope="module")
def results():
    return {name: simulate(load_scenario(name)) for name in builtin_names()}


def test_every_run_completes_without_limits_or_damping(results):
    for name, r in results.items():
        assert r.complete, name
        assert np.all(np.isfinite(r.data)), name
        assert r.meta["dls_ticks"] == 0, name  # q* stays far from the singularities
        assert r.meta["sensor_saturated_ticks"] == 0, name


def test_joint_limits_only_in_the_circles_first_ticks(results):
    """The circle starts touching the cylinder at zero force: the force law asks for
    |Kp_f| 10 N = 0.5 m/s along the tool, beyond the 90 deg/s joint speed limit, for a few
    ticks. No other run meets a limit."""
    for name, r in results.items():
        t_limited = r.t[r["joint_limited"] > 0]
        if name == "circle":
            assert 0 < t_limited.size <= 10 and t_limited.max() < 0.1
        else:
            assert t_limited.size == 0, name


@pytest.mark.parametrize("claim", thesis_claims(), ids=lambda c: c.id)
def test_claim_is_reproduced(results, claim):
    [(c, measured)] = evaluate_claims(results, claims=[claim])
    assert measured.status == "PASS", f"{c.id} {c.text}: {measured.value_text}"


def test_vehicle_is_pushed_back_by_exactly_the_contact_force_over_kp(results):
    """Line with contact: no vehicle integral (table 7.1), so the vehicle settles where its PID
    balances the 10 N reaction: 10 N / Kp_v = 0.1 m behind its reference (3.8, 6.7)."""
    r = results["line-contact"]
    late = r.t > 22.0
    lag = np.mean(r["veh_ref_x"][late] - r["veh_x"][late])
    assert lag == pytest.approx(10.0 / 100.0, rel=0.02)


def test_regulation_heading_faces_the_push(results):
    r = results["regulation"]
    i = r.at(20.0)
    facing = math.degrees(math.atan2(-r["push_y"][i], -r["push_x"][i]))
    assert facing == pytest.approx(-36.87, abs=0.01)
    assert math.degrees(r["veh_ref_yaw"][i]) == pytest.approx(facing, abs=1.0)
