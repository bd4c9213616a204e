"""uvms.kernels.rov: (3.8) against the matrices of (3.12)-(3.14), RK4 against scipy."""

import numpy as np
from scipy.integrate import solve_ivp

from uvms.kernels import records
from uvms.kernels.rov import nu_dot, rk4_nu
from uvms.scenarios.schema import RovSpec

SPEC = RovSpec(m=(215.0, 265.0, 80.0), d_lin=(70.0, 100.0, 50.0), d_quad=(100.0, 200.0, 100.0))


def _f(nu, tau):
    """M^-1 (tau - C(nu) nu - D(nu) nu) with the matrices written out (3.12)-(3.14)."""
    m1, m2, m3 = SPEC.m
    u, v, r = nu
    M = np.diag(SPEC.m)
    C = np.array([[0.0, 0.0, -m2 * v], [0.0, 0.0, m1 * u], [m2 * v, -m1 * u, 0.0]])
    D = np.diag(np.array(SPEC.d_lin) + np.array(SPEC.d_quad) * np.abs(nu))
    return np.linalg.solve(M, np.asarray(tau) - C @ nu - D @ nu)


def test_nu_dot_is_the_matrix_model():
    rov = records.record(SPEC)
    for nu, tau in (((0.3, -0.2, 0.5), (10.0, -5.0, 2.0)), ((-1.0, 0.4, -0.1), (0.0, 30.0, -8.0))):
        np.testing.assert_allclose(nu_dot(rov, nu, tau), _f(np.array(nu), tau), rtol=1e-13)


def test_rk4_follows_scipy_over_two_seconds():
    rov = records.record(SPEC)
    tau = (40.0, -25.0, 6.0)
    nu = (0.1, 0.0, -0.2)
    dt, n = 0.001, 2000
    for _ in range(n):
        nu = rk4_nu(rov, nu, tau, dt)
    ref = solve_ivp(lambda t, x: _f(x, tau), (0.0, n * dt), [0.1, 0.0, -0.2], rtol=1e-12,
                    atol=1e-14).y[:, -1]  # fmt: skip
    np.testing.assert_allclose(nu, ref, atol=1e-10)
    # and it is not standing still: the steady state under tau is far from the start
    assert abs(nu[0] - 0.1) > 0.05
