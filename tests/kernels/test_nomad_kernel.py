"""uvms.kernels.nomad: the exact lag step against the analytic exponential and a fine ODE."""

import math

import numpy as np
from scipy.integrate import solve_ivp

from uvms.kernels import records
from uvms.kernels.nomad import lag_error, nomad_step
from uvms.scenarios.schema import NomadSpec


def test_unsaturated_lag_is_the_exponential():
    tau, dt, e0 = 0.08, 0.05, 0.1  # e0 < a_max tau: never acceleration-limited
    e, g = lag_error(e0, tau, 2.0, dt, math.exp(-dt / tau), math.expm1(-dt / tau))
    assert math.isclose(e, e0 * math.exp(-dt / tau), rel_tol=1e-14)
    assert math.isclose(g, e0 * tau * (1 - math.exp(-dt / tau)), rel_tol=1e-14)


def _ode(e0, tau, a_max, T):
    """e' = -min(e / tau, a_max) with its integral, by scipy."""
    sol = solve_ivp(lambda t, x: [-min(x[0] / tau, a_max), x[0]], (0, T), [e0, 0.0],
                    rtol=1e-11, atol=1e-13, max_step=T / 200)  # fmt: skip
    return sol.y[0, -1], sol.y[1, -1]


def test_saturated_lag_matches_the_ode():
    tau, a_max = 0.08, 2.0
    for e0, dt in ((1.0, 0.1), (1.0, 0.5), (0.5, 0.2)):  # limited at first, then exponential
        e, g = lag_error(e0, tau, a_max, dt, math.exp(-dt / tau), math.expm1(-dt / tau))
        e_ref, g_ref = _ode(e0, tau, a_max, dt)
        assert abs(e - e_ref) < 1e-8 and abs(g - g_ref) < 1e-8


def test_nomad_step_saturates_the_speed_and_moves_eta_by_the_integral():
    spec = NomadSpec(tau_s=0.08, v_max=1.0, omega_max=3.0, a_max=2.0, alpha_max=6.0)
    nomad = records.record(spec)
    eta, eta_dot = np.zeros(3), np.zeros(3)
    dt = 0.001
    for _ in range(3000):  # 3 s towards a command of 5 m/s along x: saturated to 1 m/s
        nomad_step(nomad, eta, eta_dot, (5.0, 0.0, 10.0), dt, math.exp(-dt / 0.08),
                   math.expm1(-dt / 0.08))  # fmt: skip
    assert abs(eta_dot[0] - 1.0) < 1e-9 and abs(eta_dot[2] - 3.0) < 1e-9
    # distance: the ODE of the speed from 0 to 1 m/s, integrated
    x_ref = _ode(1.0, 0.08, 2.0, 3.0)
    assert abs(eta[0] - (3.0 - x_ref[1])) < 1e-7
