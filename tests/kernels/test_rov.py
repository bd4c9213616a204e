"""The thesis's reduced ROV (3.8), (3.12)-(3.14) as the one vehicle model (3.1) restricted to the
plane (uvms.vehicles.model.vehicle_model, uvms.kernels.rov6): against the matrices written out,
and its RK4 against scipy."""

import numpy as np
from scipy.integrate import solve_ivp

from uvms.kernels.rov6 import nu_dot6, rk4_nu6
from uvms.scenarios.schema import RovSpec
from uvms.vehicles.model import vehicle_model

SPEC = RovSpec(m=(215.0, 265.0, 80.0), d_lin=(70.0, 100.0, 50.0), d_quad=(100.0, 200.0, 100.0))
LEVEL = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
STILL = (0.0, 0.0, 0.0)


def _f(nu, tau):
    """M^-1 (tau - C(nu) nu - D(nu) nu) with the matrices written out (3.12)-(3.14)."""
    m1, m2, m3 = SPEC.m
    u, v, r = nu
    M = np.diag(SPEC.m)
    C = np.array([[0.0, 0.0, -m2 * v], [0.0, 0.0, m1 * u], [m2 * v, -m1 * u, 0.0]])
    D = np.diag(np.array(SPEC.d_lin) + np.array(SPEC.d_quad) * np.abs(nu))
    return np.linalg.solve(M, np.asarray(tau) - C @ nu - D @ nu)


def _six(x):
    return (x[0], x[1], 0.0, 0.0, 0.0, x[2])


def test_nu_dot_is_the_matrix_model():
    rov = vehicle_model(SPEC).record
    for nu, tau in (((0.3, -0.2, 0.5), (10.0, -5.0, 2.0)), ((-1.0, 0.4, -0.1), (0.0, 30.0, -8.0))):
        a = np.array(nu_dot6(rov, _six(nu), _six(tau), LEVEL, STILL))
        np.testing.assert_allclose(a[[0, 1, 5]], _f(np.array(nu), tau), rtol=1e-13)
        assert np.all(a[2:5] == 0.0)  # a planar motion stays planar


def test_rk4_follows_scipy_over_two_seconds():
    rov = vehicle_model(SPEC).record
    tau = (40.0, -25.0, 6.0)
    nu = _six((0.1, 0.0, -0.2))
    dt, n = 0.001, 2000
    for _ in range(n):
        nu = rk4_nu6(rov, nu, _six(tau), LEVEL, STILL, dt)
    ref = solve_ivp(lambda t, x: _f(x, tau), (0.0, n * dt), [0.1, 0.0, -0.2], rtol=1e-12,
                    atol=1e-14).y[:, -1]  # fmt: skip
    np.testing.assert_allclose(np.array(nu)[[0, 1, 5]], ref, atol=1e-10)
    assert nu[2] == nu[3] == nu[4] == 0.0
    # and it is not standing still: the steady state under tau is far from the start
    assert abs(nu[0] - 0.1) > 0.05
