"""Nomad XR4000 emulation: velocity lag with limits and ROV command (section 3.3.3, fig. 3.5)."""

from __future__ import annotations

import numpy as np
import pytest
from nomad_reference import nomad_ode

from oracles import rk4_step
from uvms.frames import R_wv
from uvms.scenarios.schema import NomadSpec
from uvms.spatial import rot_x
from uvms.vehicles.nomad import NomadParams, NomadState, nomad_step, rov_emulation_command

RNG_SEED = 2002


def _simulate(params, state, cmd, dt, n):
    etas, vels = [state.eta], [state.eta_dot]
    for _ in range(n):
        state = nomad_step(params, state, cmd, dt)
        etas.append(state.eta)
        vels.append(state.eta_dot)
    return np.array(etas), np.array(vels)


@pytest.mark.parametrize("tau_s", [0.05, 0.08, 0.1])
@pytest.mark.parametrize("axis", [0, 1, 2])
def test_step_response_time_constant(tau_s, axis):
    """Small step (no acceleration limit): the 63.2 % rise time is tau_s, within 2 %."""
    params = NomadParams(tau_s=tau_s)
    cmd = np.zeros(3)
    cmd[axis] = 0.1  # below a_max tau_s and alpha_max tau_s: the pure lag
    dt = 1e-3
    _, vels = _simulate(params, NomadState(), cmd, dt, 600)
    y = vels[:, axis] / cmd[axis]
    t = np.arange(len(y)) * dt
    k = int(np.argmax(y >= 1.0 - np.exp(-1.0)))
    # linear interpolation of the crossing between samples k-1 and k
    t63 = t[k - 1] + (1.0 - np.exp(-1.0) - y[k - 1]) / (y[k] - y[k - 1]) * dt
    assert t63 == pytest.approx(tau_s, rel=0.02)
    # and a log-linear least-squares fit of the whole response agrees
    mask = (t > 0) & (y < 0.999)
    slope = np.polyfit(t[mask], np.log(1.0 - y[mask]), 1)[0]
    assert -1.0 / slope == pytest.approx(tau_s, rel=0.02)
    others = [i for i in range(3) if i != axis]
    np.testing.assert_array_equal(vels[:, others], 0.0)


def test_large_step_is_rate_limited_then_exponential():
    params = NomadParams(tau_s=0.08, a_max=2.0)
    cmd = np.array([0.6, 0.8, 0.0])  # |cmd| = 1 = v_max: not clipped; e0 = 1 > a_max tau = 0.16
    dt = 1e-3
    _, vels = _simulate(params, NomadState(), cmd, dt, 1000)
    speed = np.linalg.norm(vels[:, :2], axis=1)
    t1 = (1.0 - 2.0 * 0.08) / 2.0  # end of the ramp: 0.42 s
    n1 = int(round(t1 / dt))
    np.testing.assert_allclose(np.diff(speed[: n1 - 1]) / dt, 2.0, rtol=1e-9)
    # direction of the velocity is the command's all along (straight segment)
    np.testing.assert_allclose(vels[1:, :2] / speed[1:, None], np.tile([0.6, 0.8], (1000, 1)))
    # after the knee, the remaining error decays with tau_s
    e = 1.0 - speed[n1 + 10 :]
    rate = np.diff(np.log(e)) / dt
    np.testing.assert_allclose(rate, -1.0 / 0.08, rtol=1e-6)


def test_limits_never_exceeded():
    params = NomadParams()
    rng = np.random.default_rng(RNG_SEED)
    state = NomadState()
    tol = 1e-12
    for _ in range(3000):
        cmd = rng.normal(scale=(1.5, 1.5, 5.0))
        dt = rng.uniform(1e-3, 0.2)
        new = nomad_step(params, state, cmd, dt)
        dv = new.eta_dot - state.eta_dot
        assert np.hypot(*new.eta_dot[:2]) <= params.v_max * (1 + tol)
        assert abs(new.eta_dot[2]) <= params.omega_max * (1 + tol)
        assert np.hypot(*dv[:2]) <= params.a_max * dt * (1 + tol) + tol
        assert abs(dv[2]) <= params.alpha_max * dt * (1 + tol) + tol
        state = new
    assert np.hypot(*state.eta_dot[:2]) > 0.0


def test_exact_step_agrees_with_fine_rk4_of_the_ode():
    """nomad_step (closed form) against RK4 of the ODE of fig. 3.4 at a fine step."""
    params = NomadParams()
    rng = np.random.default_rng(RNG_SEED + 1)
    state = NomadState(eta=(0.5, -0.2, 0.3), eta_dot=(0.1, 0.0, -0.5))
    x = np.concatenate((state.eta, state.eta_dot))
    for _ in range(10):
        cmd = rng.normal(scale=(1.0, 1.0, 4.0))
        state = nomad_step(params, state, cmd, 0.14)
        for _ in range(1400):
            x = rk4_step(nomad_ode, x, 1e-4, params, cmd)
        np.testing.assert_allclose(state.eta, x[:3], atol=2e-6)
        np.testing.assert_allclose(state.eta_dot, x[3:], atol=2e-6)


def test_step_composes_exactly():
    params = NomadParams()
    rng = np.random.default_rng(RNG_SEED + 2)
    for _ in range(50):
        state = NomadState(eta=rng.normal(size=3), eta_dot=rng.normal(scale=0.3, size=3))
        cmd = rng.normal(scale=(1.0, 1.0, 4.0))
        dt = rng.uniform(0.01, 0.5)
        one = nomad_step(params, state, cmd, dt)
        two = nomad_step(params, nomad_step(params, state, cmd, dt / 2), cmd, dt / 2)
        np.testing.assert_allclose(one.eta, two.eta, atol=1e-13)
        np.testing.assert_allclose(one.eta_dot, two.eta_dot, atol=1e-13)


def test_pose_integrates_velocity():
    """At steady velocity the pose advances by cmd dt; in general by the velocity's integral."""
    params = NomadParams()
    cmd = np.array([0.2, -0.1, 0.3])
    state = NomadState(eta=(1.0, 2.0, 0.5), eta_dot=cmd)
    new = nomad_step(params, state, cmd, 0.7)
    np.testing.assert_allclose(new.eta, state.eta + 0.7 * cmd, atol=1e-15)
    np.testing.assert_allclose(new.eta_dot, cmd)
    # from rest: trapezoid rule on a fine sampling of the velocity gives the pose
    etas, vels = _simulate(params, NomadState(), np.array([0.9, 0.3, 2.0]), 1e-4, 5000)
    traps = np.concatenate(([np.zeros(3)], np.cumsum(0.5 * (vels[1:] + vels[:-1]) * 1e-4, 0)))
    np.testing.assert_allclose(etas, traps, atol=1e-8)


def test_the_command_is_saturated():
    """A command beyond the speed limits is reached as its saturation: the planar part scaled
    to v_max (direction kept), the yaw rate clipped to omega_max."""
    params = NomadParams(v_max=1.0, omega_max=2.0)
    end = nomad_step(params, NomadState(), [3.0, 4.0, -5.0], 50.0)  # long after the lag
    np.testing.assert_allclose(end.eta_dot, [0.6, 0.8, -2.0], atol=1e-12)
    end = nomad_step(params, NomadState(), [0.1, 0.2, 0.3], 50.0)
    np.testing.assert_allclose(end.eta_dot, [0.1, 0.2, 0.3], atol=1e-12)


def test_acceleration_is_the_clipped_lag():
    """From rest, over a step short against tau_s, the velocity grows at the lag's rate
    (cmd / tau_s) when that is within a_max, else at a_max along the command's direction."""
    params = NomadParams(tau_s=0.1, a_max=1.0, alpha_max=2.0)
    h = 1e-6
    small = nomad_step(params, NomadState(), [0.05, 0.0, 0.1], h)
    np.testing.assert_allclose(small.eta_dot / h, [0.5, 0.0, 1.0], rtol=1e-4)
    big = nomad_step(params, NomadState(), [0.3, 0.4, 1.0], h)
    np.testing.assert_allclose(big.eta_dot / h, [0.6, 0.8, 2.0], rtol=1e-9)


def test_rov_emulation_command_rotates_body_velocity():
    # at phi = 0 the front +y_v points along +x_w (D.1)
    np.testing.assert_allclose(rov_emulation_command(R_wv(0.0), [0.0, 1.0, 0.0]), [1, 0, 0])
    rng = np.random.default_rng(RNG_SEED + 3)
    for phi in rng.uniform(-np.pi, np.pi, size=10):
        nu = rng.normal(size=3)
        s, c = np.sin(phi), np.cos(phi)
        expected = np.array([s * nu[0] + c * nu[1], -c * nu[0] + s * nu[1], nu[2]])
        np.testing.assert_allclose(rov_emulation_command(R_wv(phi), nu), expected, atol=1e-15)


def test_emulated_velocity_follows_rov_in_world():
    """Fig. 3.5 chain with a constant body velocity: the Nomad settles on R_wv nu."""
    params = NomadParams()
    nu = np.array([0.1, 0.25, 0.2])
    state = NomadState()
    for _ in range(400):
        cmd = rov_emulation_command(R_wv(state.eta[2]), nu)
        state = nomad_step(params, state, cmd, 0.007)
    # yaw rate passes unchanged; the world velocity has the body speed, turned by the heading
    assert state.eta_dot[2] == pytest.approx(0.2, rel=1e-9)
    assert np.hypot(*state.eta_dot[:2]) == pytest.approx(np.hypot(0.1, 0.25), rel=1e-3)


def test_rov_emulation_command_rejects_non_planar_attitude():
    with pytest.raises(ValueError, match="^R_wv"):
        rov_emulation_command(rot_x(0.1), [0.0, 1.0, 0.0])
    with pytest.raises(ValueError, match="^nu"):
        rov_emulation_command(np.eye(3), [0.0, 1.0])


@pytest.mark.parametrize("field", ["tau_s", "v_max", "omega_max", "a_max", "alpha_max"])
@pytest.mark.parametrize("value", [0.0, -1.0, np.nan, "fast"])
def test_params_validation(field, value):
    with pytest.raises(ValueError, match=f"^{field}"):
        NomadParams(**{field: value})


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"eta": (0.0, 0.0)}, "eta"), ({"eta_dot": (0.0, np.inf, 0.0)}, "eta_dot")],
)
def test_state_validation(kwargs, field):
    with pytest.raises(ValueError, match=f"^{field}"):
        NomadState(**kwargs)


def test_step_validation():
    with pytest.raises(ValueError, match="^dt"):
        nomad_step(NomadParams(), NomadState(), np.zeros(3), 0.0)
    with pytest.raises(ValueError, match="^cmd_w"):
        nomad_step(NomadParams(), NomadState(), np.zeros(2), 0.1)


def test_the_parameters_are_the_scenario_s_nomad_table():
    """One declaration: NomadParams is the schema's NomadSpec, and each value its own record:
    a slower lag moves less in the same step (first step at the lag, below a_max)."""
    assert NomadParams is NomadSpec
    cmd = np.array([0.05, 0.0, 0.0])  # |c| / tau_s < a_max: the lag alone
    fast = nomad_step(NomadSpec(tau_s=0.05), NomadState(), cmd, 0.01).eta_dot[0]
    slow = nomad_step(NomadSpec(tau_s=0.5), NomadState(), cmd, 0.01).eta_dot[0]
    assert fast == pytest.approx(0.05 * -np.expm1(-0.01 / 0.05), rel=1e-12)
    assert slow == pytest.approx(0.05 * -np.expm1(-0.01 / 0.5), rel=1e-12)
    with pytest.raises(TypeError, match="^params: expected a NomadSpec"):
        nomad_step({"tau_s": 0.05}, NomadState(), cmd, 0.01)  # type: ignore[arg-type]
