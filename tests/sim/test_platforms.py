"""Every platform on the one loop (:func:`uvms.kernels.loop.run_ticks`): the thesis's ZENOM
(the reduced model on the Nomad, the Zebra-Zero) and the BlueROV2 Heavy (the full (3.1) on
thrusters) with the Reach Alpha 5 (a 4-joint URDF arm), built-in scenarios of one schema."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from uvms.arms.select import arm_of_scenario
from uvms.frames import mounting_of
from uvms.kernels import rov6
from uvms.kernels.arm import position_solve
from uvms.kernels.kinematics import arm_jacobians, arm_pose, init_kinematics
from uvms.report.claims import evaluate_claims
from uvms.report.platform_claims import platform_claims
from uvms.scenarios import load_scenario, load_scenario_with_overrides
from uvms.scenarios.schema import RovSpec
from uvms.signals import SIGNALS
from uvms.sim import simulate
from uvms.sim.params import build_params
from uvms.vehicles.model import vehicle_model


def test_the_reduced_model_is_the_6_dof_model_restricted_to_the_plane():
    """(3.12)-(3.14) written out (diagonal M, C(nu) nu of 3.13, D of 3.14) against the one
    6-DOF kernel on vehicle_model(RovSpec()): the planar accelerations agree and heave, roll
    and pitch get none (a planar motion stays planar)."""
    spec = RovSpec()
    veh = vehicle_model(spec).record
    m, dl, dq = map(np.array, (spec.m, spec.d_lin, spec.d_quad))
    rng = np.random.default_rng(3)
    R = np.eye(3).ravel()
    for _ in range(20):
        u, v, r = rng.normal(0.0, 0.5, 3)
        tau = rng.normal(0.0, 50.0, 3)
        c = np.array([-m[1] * v * r, m[0] * u * r, (m[1] - m[0]) * u * v])  # (3.13)
        d = (dl + dq * np.abs([u, v, r])) * np.array([u, v, r])  # (3.14)
        want = (tau - c - d) / m
        got = rov6.nu_dot6(veh, (u, v, 0.0, 0.0, 0.0, r), (tau[0], tau[1], 0.0, 0.0, 0.0, tau[2]),
                           tuple(R), (0.0, 0.0, 0.0))  # fmt: skip
        np.testing.assert_allclose(np.array(got)[[0, 1, 5]], want, rtol=1e-12, atol=1e-12)
        assert got[2] == 0.0 and got[3] == 0.0 and got[4] == 0.0


@pytest.mark.parametrize("name", ["hull-cleaning", "pipe-inspection"])
def test_a_bluerov_case_holds_20_n_and_passes_its_claims(name):
    r = simulate(load_scenario(name))
    assert r.complete, r.stop_reason
    evaluated = evaluate_claims({name: r}, platform_claims([name]))
    assert len(evaluated) == 4
    assert all(m.passed for _, m in evaluated), [(c.id, m.value_text) for c, m in evaluated]
    w = (r.t > 3.0) & (r.t < 29.0)
    assert np.mean(-r["force_z"][w]) == pytest.approx(20.0, abs=1.0)  # the press, along z_p


@pytest.mark.parametrize("parameters", ["vonbenzon2022", "wu2018"])
def test_both_parameter_sets_pass_on_hull_cleaning(parameters):
    s = load_scenario_with_overrides("hull-cleaning", [f"rov.parameters={parameters}"])
    r = simulate(s)
    evaluated = evaluate_claims({s.name: r}, platform_claims([s.name]))
    assert all(m.passed for _, m in evaluated), [(c.id, m.value_text) for c, m in evaluated]


def test_the_two_parameter_sets_move_the_vehicle_differently():
    """The set is read: the same thrust moves the two published vehicles differently."""
    a = simulate(load_scenario_with_overrides("hull-cleaning", ["duration_s=3"]))
    b = simulate(load_scenario_with_overrides("hull-cleaning", ["duration_s=3",
                                                               "rov.parameters=wu2018"]))
    assert np.max(np.abs(a["veh_tau_y"] - b["veh_tau_y"])) > 0.1


def test_the_python_engine_runs_hull_cleaning_as_the_compiled_one():
    s = load_scenario_with_overrides("hull-cleaning", ["duration_s=2"])
    a, b = simulate(s), simulate(s, engine="python")
    assert a.names == b.names and a.data.shape == b.data.shape
    np.testing.assert_allclose(b.data, a.data, rtol=0, atol=1e-9)


def test_one_column_set_for_every_platform():
    """The thesis's planar run logs the 6-DOF and thruster columns as 0; the 4-joint arm its
    q5, q6, u5, u6 as 0 and joint B held (the vehicle points the tool)."""
    lc = simulate(load_scenario_with_overrides("line-contact", ["duration_s=1"]))
    hc = simulate(load_scenario_with_overrides("hull-cleaning", ["duration_s=3"]))
    assert lc.names == hc.names == tuple(SIGNALS)
    for c in ("veh_z", "veh_roll", "veh_pitch", "veh_w", "veh_p", "veh_q", "veh_tau_z",
              "thr_1", "thr_8", "thr_saturated", "thr_alive"):  # fmt: skip
        assert np.all(lc[c] == 0.0), c
    for c in ("q5", "q6", "u5", "u6", "u4"):
        assert np.all(hc[c] == 0.0), c
    assert np.all(hc["thr_alive"] == 8) and np.any(hc["thr_1"] != 0.0)
    assert np.all(np.abs(hc.columns(*(f"thr_{i}" for i in range(1, 9)))) <= 1.0)
    assert np.mean(hc["veh_z"]) == pytest.approx(-2.045, abs=0.05)


def test_the_position_law_of_a_4_joint_arm_gives_the_tool_velocity_asked():
    """position_solve at q* of the Alpha 5: the first three joints' rates move the tool point
    (finite differences of the chain's forward kinematics) at the velocity asked, in b."""
    s = load_scenario("hull-cleaning")
    arm = arm_of_scenario(s)
    k = build_params(s, arm, mounting_of(s))
    kin = init_kinematics()
    q = np.ascontiguousarray(k.q_star)
    arm_pose(kin, k.p, q, (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0))
    arm_jacobians(kin, k.p, q)
    v = (0.02, -0.01, 0.015)
    u, dls, cond = position_solve(kin, v, 4, 0.02, 0.02)
    assert not dls and u[3] == 0.0 and 1.0 <= cond < 10.0
    h = 1e-6
    x0 = arm.fk(q)[:3, 3]
    x1 = arm.fk(q + h * np.array(u[:4]))[:3, 3]
    np.testing.assert_allclose((x1 - x0) / h, v, rtol=1e-5, atol=1e-7)


def test_mujoco_refuses_the_6_dof_vehicle_saying_why():
    with pytest.raises(ValueError, match="^plant: the MuJoCo plant models the thesis's Nomad"):
        simulate(load_scenario("hull-cleaning"), plant="mujoco")


def test_a_bad_platform_key_is_refused_naming_it():
    for sets, key in (
        (["rov.actuation=nomad"], "rov.actuation"),
        (["rov.model=reduced"], "rov.actuation"),
        (["rov.parameters=nope"], "rov.parameters"),
        (["arm.mount_rpy_deg=[0,0]"], "arm.mount_rpy_deg"),
    ):
        with pytest.raises(ValueError, match=key.split(".")[1]):
            load_scenario_with_overrides("hull-cleaning", sets)
    with pytest.raises(ValueError, match="current_w: the reduced model moves in the plane"):
        load_scenario_with_overrides("line-contact", ["rov.current_w=[0,0,0.1]"])
    with pytest.raises(ValueError, match="vehicle0_z: the reduced model"):
        load_scenario_with_overrides("line-contact", ["vehicle0_z=-1"])
    assert dataclasses.replace(RovSpec(), current_w=(0.1, 0.0, 0.0)).current_w == (0.1, 0, 0)
