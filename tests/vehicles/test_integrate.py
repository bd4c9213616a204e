"""Fixed-step RK4 and its stability limits on the vehicle models."""

from __future__ import annotations

import numpy as np
import pytest
from nomad_reference import nomad_ode
from scipy.linalg import expm

from oracles import damping_matrix, rk4_step
from uvms.vehicles import rov3
from uvms.vehicles.integrate import (
    RK4_REAL_AXIS_LIMIT,
    rk4_amplification,
    rk4_stable_dt,
    rk4_stable_dt_nomad,
    rk4_stable_dt_rov3,
    rk4_stable_dt_rov6,
)
from uvms.vehicles.nomad import NomadParams
from uvms.vehicles.rov3 import Rov3Params
from uvms.vehicles.rov6 import Rov6Params

A_TEST = np.array([[0.0, 1.0, 0.0], [-4.0, -0.4, 0.5], [0.0, 0.0, -1.5]])


def _linear(x, A):
    return A @ x


def _solve(dt: float, t_end: float = 2.0) -> np.ndarray:
    x = np.array([1.0, 0.0, 0.5])
    for _ in range(int(round(t_end / dt))):
        x = rk4_step(_linear, x, dt, A_TEST)
    return x


def test_rk4_is_fourth_order():
    exact = expm(A_TEST * 2.0) @ np.array([1.0, 0.0, 0.5])
    errors = [np.linalg.norm(_solve(dt) - exact) for dt in (0.1, 0.05, 0.025, 0.0125)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    np.testing.assert_allclose(orders, 4.0, atol=0.15)


def test_rk4_one_step_is_the_taylor_polynomial():
    dt = 0.3
    x0 = np.array([1.0, -2.0, 0.5])
    Z = A_TEST * dt
    expected = (np.eye(3) + Z + Z @ Z / 2 + Z @ Z @ Z / 6 + Z @ Z @ Z @ Z / 24) @ x0
    np.testing.assert_allclose(rk4_step(_linear, x0, dt, A_TEST), expected, atol=1e-14)


def test_rk4_does_not_modify_state():
    x = np.array([1.0, 2.0, 3.0])
    rk4_step(_linear, x, 0.1, A_TEST)
    np.testing.assert_array_equal(x, [1.0, 2.0, 3.0])


def test_real_axis_limit_is_root_of_amplification():
    # R(z) - 1 = z (1 + z/2 + z^2/6 + z^3/24): the real root of the cubic
    roots = np.roots([1 / 24, 1 / 6, 1 / 2, 1.0])
    real = roots[np.abs(roots.imag) < 1e-12].real
    assert RK4_REAL_AXIS_LIMIT == pytest.approx(-real[0], rel=1e-12)
    assert abs(rk4_amplification(-RK4_REAL_AXIS_LIMIT)) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("lam", [-3.0, -50.0, 2.0j, -1.0 + 2.0j, -2.0 + 0.3j])
def test_rk4_stable_dt_is_the_boundary(lam):
    dt = rk4_stable_dt([lam, np.conj(lam), 0.0])
    assert abs(rk4_amplification(0.99 * dt * lam)) <= 1.0
    assert abs(rk4_amplification(1.01 * dt * lam)) > 1.0
    if np.isreal(lam):
        assert dt == pytest.approx(RK4_REAL_AXIS_LIMIT / abs(lam))
    if np.real(lam) == 0.0:
        assert dt * abs(lam) == pytest.approx(np.sqrt(8.0), rel=1e-9)


def test_rk4_stable_dt_edge_cases():
    assert rk4_stable_dt([0.0, 0.0]) == np.inf
    with pytest.raises(ValueError, match="^eigenvalues"):
        rk4_stable_dt([-1.0, 0.5])
    with pytest.raises(ValueError, match="^eigenvalues"):
        rk4_stable_dt([np.nan])


def _yaw_run(p: Rov3Params, dt: float, r_star: float, n: int = 60) -> float:
    tau = np.array([0.0, 0.0, (p.d_lin[2] + p.d_quad[2] * r_star) * r_star])  # D(nu) nu (3.14)
    nu = np.array([0.0, 0.0, r_star + 1e-6])
    for _ in range(n):
        nu = rk4_step(lambda x: rov3.nu_dot(p, x, tau), nu, dt)
    return abs(nu[2] - r_star) / 1e-6


def test_rov3_limit_matches_nonlinear_simulation():
    """Table 6.1's yaw axis is the stiffest; RK4 on the nonlinear model about a steady yaw rate
    r* diverges just above the limit and converges just below it."""
    p = Rov3Params()
    r_star = 1.0
    dt = rk4_stable_dt_rov3(p, [0.0, 0.0, r_star])
    assert dt == pytest.approx(RK4_REAL_AXIS_LIMIT * 80.0 / (50.0 + 2 * 100.0 * r_star))
    assert _yaw_run(p, 0.97 * dt, r_star) < 0.1
    assert _yaw_run(p, 1.03 * dt, r_star) > 10.0


def test_rov3_limits_of_table_6_1():
    p = Rov3Params()
    assert rk4_stable_dt_rov3(p, 0.0) == pytest.approx(RK4_REAL_AXIS_LIMIT * 80.0 / 50.0)
    assert rk4_stable_dt_rov3(p, 1.0) == pytest.approx(0.891, abs=1e-3)
    # both far above the 140 ms vehicle period of the thesis
    assert rk4_stable_dt_rov3(p, 2.0) > 0.14


def test_rov6_limit_agrees_with_rov3_on_the_planar_embedding():
    p3 = Rov3Params()
    p6 = Rov6Params.from_planar(p3)
    for v in (0.0, 0.5, 2.0):
        assert rk4_stable_dt_rov6(p6, v) == pytest.approx(rk4_stable_dt_rov3(p3, v), rel=1e-12)


def test_rov6_limit_is_the_linearised_boundary():
    p = Rov6Params.bluerov2_heavy()
    nu_max = np.array([1.0, 1.0, 0.5, 1.0, 1.0, 1.0])
    dt = rk4_stable_dt_rov6(p, nu_max)
    # finite-difference Jacobian of the damping part of nu_dot at nu_max (no C, no g)
    h = 1e-7

    def damping_accel(nu):
        return -p.M_inv @ damping_matrix(p, nu) @ nu

    J = np.column_stack(
        [
            (damping_accel(nu_max + h * e) - damping_accel(nu_max - h * e)) / (2 * h)
            for e in np.eye(6)
        ]
    )
    lam = np.linalg.eigvals(J)
    assert np.max(np.abs(rk4_amplification(0.99 * dt * lam))) <= 1.0
    assert np.max(np.abs(rk4_amplification(1.01 * dt * lam))) > 1.0


def test_nomad_limit_matches_rk4_simulation():
    params = NomadParams(tau_s=0.08, a_max=1e6, alpha_max=1e6)  # the pure linear lag
    dt = rk4_stable_dt_nomad(params)
    assert dt == pytest.approx(RK4_REAL_AXIS_LIMIT * 0.08)
    cmd = np.array([0.1, 0.0, 0.0])

    def error_after(step):
        x = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        for _ in range(100):
            x = rk4_step(nomad_ode, x, step, params, cmd)
        return abs(x[3] - 0.1)

    assert error_after(0.97 * dt) < 1e-3
    assert error_after(1.03 * dt) > 1.0


@pytest.mark.parametrize("nu_max", [-1.0, (1.0, 2.0), (1.0, np.nan, 0.0)])
def test_speed_validation(nu_max):
    with pytest.raises(ValueError, match="^nu_max"):
        rk4_stable_dt_rov3(Rov3Params(), nu_max)
    with pytest.raises(ValueError, match="^nu_max"):
        rk4_stable_dt_rov6(Rov6Params.bluerov2_heavy(), nu_max)


def test_the_numpy_oracles_live_in_the_tests_not_the_package():
    """The laws are the kernels; NumPy copies of them are test oracles (tests/oracles.py)."""
    import uvms.vehicles as vehicles
    from uvms.vehicles import integrate, rov6

    for module, name in ((integrate, "rk4_step"), (vehicles, "rk4_step"),
                         (rov6, "coriolis_from_mass"), (rov6, "coriolis_matrix"),
                         (rov6, "damping_matrix")):  # fmt: skip
        assert not hasattr(module, name), f"{module.__name__}.{name}"
