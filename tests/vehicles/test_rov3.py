"""Reduced 3-DOF ROV model, Eq. (3.8), (3.11)-(3.14), table 6.1."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import root

from oracles import rk4_step
from uvms.scenarios.schema import RovSpec
from uvms.vehicles import rov3
from uvms.vehicles.rov3 import Rov3Params

RNG_SEED = 20030601


def _f3(nu: np.ndarray, p: Rov3Params, tau: np.ndarray) -> np.ndarray:
    return rov3.nu_dot(p, nu, tau)


# The thesis's matrices, written out here as the reference the model is checked against.
def _M(p: Rov3Params) -> np.ndarray:
    """(3.13): M = diag(m1, m2, m6)."""
    return np.diag(p.m)


def _C(p: Rov3Params, nu) -> np.ndarray:
    """(3.12): C(nu) = [[0, 0, -m2 v], [0, 0, m1 u], [m2 v, -m1 u, 0]]."""
    u, v, _ = nu
    m1, m2, _ = p.m
    return np.array([[0.0, 0.0, -m2 * v], [0.0, 0.0, m1 * u], [m2 * v, -m1 * u, 0.0]])


def _D(p: Rov3Params, nu) -> np.ndarray:
    """(3.14): D(nu) = diag(d_lin_i + d_quad_i |nu_i|)."""
    return np.diag(p.d_lin + p.d_quad * np.abs(np.asarray(nu, dtype=float)))


def test_defaults_are_table_6_1():
    p = Rov3Params()
    np.testing.assert_array_equal(p.m, [215.0, 265.0, 80.0])
    np.testing.assert_array_equal(p.d_lin, [70.0, 100.0, 50.0])
    np.testing.assert_array_equal(p.d_quad, [100.0, 200.0, 100.0])
    np.testing.assert_array_equal(_M(p), np.diag([215.0, 265.0, 80.0]))


def test_params_are_read_only():
    p = Rov3Params()
    with pytest.raises(TypeError):
        p.m[0] = 1.0  # a tuple
    with pytest.raises(AttributeError):
        p.m = np.ones(3)  # type: ignore[misc]


def test_nu_dot_has_the_planar_block_of_3_11():
    """(3.11): the 6x6 C(nu) of (3.4a) with M = diag(m1, m2, m3, m4, m5, m6), on a planar nu,
    gives the Coriolis terms of the planar model: M nu_dot = tau - [C6 nu6]_(x,y,yaw) - D nu."""
    p = Rov3Params(m=(200.0, 300.0, 50.0))
    m1, m2, m6 = p.m
    rng = np.random.default_rng(RNG_SEED + 1)
    for _ in range(10):
        u, v, r = rng.normal(size=3)
        # -S(M11 x_dot) and -S(M22 omega) as printed under (3.10), assembled as in (3.11).
        minus_S_M11 = np.array([[0, 0, -m2 * v], [0, 0, m1 * u], [m2 * v, -m1 * u, 0]])
        minus_S_M22 = np.array([[0, m6 * r, 0], [-m6 * r, 0, 0], [0, 0, 0]])
        C6 = np.block([[np.zeros((3, 3)), minus_S_M11], [minus_S_M11, minus_S_M22]])
        nu6 = np.array([u, v, 0.0, 0.0, 0.0, r])
        full = C6 @ nu6
        nu = np.array([u, v, r])
        np.testing.assert_allclose(full[[2, 3, 4]], 0.0, atol=1e-12)
        tau = rng.normal(scale=50.0, size=3)
        expected = (tau - full[[0, 1, 5]] - _D(p, nu) @ nu) / p.m
        np.testing.assert_allclose(rov3.nu_dot(p, nu, tau), expected, rtol=1e-12, atol=1e-12)


def test_damping_is_3_14_per_axis():
    """With one axis moving alone (no Coriolis term), nu_dot is (tau - (d_lin + d_quad |x|) x)
    / m on that axis (3.14, the hand values of table 6.1)."""
    p = Rov3Params()
    for axis, (m, dl, dq) in enumerate(((215, 70, 100), (265, 100, 200), (80, 50, 100))):
        for x in (0.3, -0.2):
            nu = np.zeros(3)
            nu[axis] = x
            a = rov3.nu_dot(p, nu, np.zeros(3))
            assert a[axis] == pytest.approx(-(dl + dq * abs(x)) * x / m, rel=1e-14)
            assert np.all(np.delete(a, axis) == 0.0)


def test_nu_dot_satisfies_3_8():
    p = Rov3Params()
    rng = np.random.default_rng(RNG_SEED + 4)
    for _ in range(20):
        nu = rng.normal(size=3)
        tau = rng.normal(scale=100.0, size=3)
        nu_before, tau_before = nu.copy(), tau.copy()
        a = rov3.nu_dot(p, nu, tau)
        residual = (
            _M(p) @ a
            + _C(p, nu) @ nu
            + _D(p, nu) @ nu
            - tau
        )
        np.testing.assert_allclose(residual, 0.0, atol=1e-9)
        np.testing.assert_array_equal(nu, nu_before)
        np.testing.assert_array_equal(tau, tau_before)


def test_energy_rate_is_damping_power():
    """dT/dt = nu^T tau - nu^T D(nu) nu (C does no work), by a central finite difference."""
    p = Rov3Params()
    rng = np.random.default_rng(RNG_SEED + 5)
    h = 1e-6
    for _ in range(10):
        nu = rng.normal(size=3)
        tau = rng.normal(scale=50.0, size=3)
        a = rov3.nu_dot(p, nu, tau)
        dT = (rov3.kinetic_energy(p, nu + h * a) - rov3.kinetic_energy(p, nu - h * a)) / (2 * h)
        expected = nu @ tau - nu @ _D(p, nu) @ nu
        assert dT == pytest.approx(expected, rel=1e-6, abs=1e-6)


def test_kinetic_energy_never_increases_without_force():
    p = Rov3Params()
    rng = np.random.default_rng(RNG_SEED + 6)
    zero = np.zeros(3)
    for _ in range(5):
        nu = rng.normal(scale=1.0, size=3)
        energies = [rov3.kinetic_energy(p, nu)]
        for _ in range(400):
            nu = rk4_step(lambda x: rov3.nu_dot(p, x, zero), nu, 0.05)
            energies.append(rov3.kinetic_energy(p, nu))
        energies = np.array(energies)
        assert np.all(np.diff(energies) <= 1e-14 * energies[:-1])
        assert energies[-1] < 1e-3 * energies[0]


def test_steady_velocity_solves_damping_equation_against_root():
    p = Rov3Params()
    rng = np.random.default_rng(RNG_SEED + 7)
    for _ in range(20):
        tau = rng.normal(scale=80.0, size=3)
        nu = rov3.steady_velocity(p, tau)
        np.testing.assert_allclose(_D(p, nu) @ nu, tau, rtol=1e-12, atol=1e-10)
        sol = root(lambda x, t=tau: _D(p, x) @ x - t, x0=np.zeros(3), tol=1e-13)
        assert sol.success
        np.testing.assert_allclose(nu, sol.x, rtol=1e-9, atol=1e-12)


def test_steady_velocity_without_quadratic_damping_is_linear():
    p = Rov3Params(d_quad=(0.0, 0.0, 0.0))
    tau = np.array([7.0, -3.0, 2.0])
    np.testing.assert_allclose(rov3.steady_velocity(p, tau), tau / p.d_lin)


@pytest.mark.parametrize(
    "tau",
    [(60.0, 0.0, 0.0), (-60.0, 0.0, 0.0), (0.0, 40.0, 0.0), (0.0, 0.0, 15.0), (0.0, 0.0, -15.0)],
)
def test_long_integration_reaches_steady_velocity(tau):
    """Along a single axis C(nu) nu = 0, so the steady state of (3.8) is D(nu) nu = tau."""
    p = Rov3Params()
    tau = np.asarray(tau)
    nu = np.array([0.05, -0.02, 0.01])
    # 200 s: in surge at 0.5 m/s the Munk moment (m2 - m1) u v couples sway and yaw into a mode
    # that decays at only 0.12 1/s (it turns unstable above sqrt(d̄2 d̄6 / (m1 (m2 - m1))) m/s).
    for _ in range(4000):
        nu = rk4_step(_f3, nu, 0.05, p, tau)
    np.testing.assert_allclose(nu, rov3.steady_velocity(p, tau), atol=1e-8)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"m": (215.0, -1.0, 80.0)}, "m: each entry must be > 0"),
        ({"m": (215.0, 265.0)}, "m"),
        ({"m": (np.nan, 265.0, 80.0)}, "m"),
        ({"d_lin": (70.0, 100.0, 0.0)}, "d_lin: each entry must be > 0"),
        ({"d_lin": "abc"}, "d_lin"),
        ({"d_quad": (-1.0, 200.0, 100.0)}, "d_quad: each entry must be >= 0"),
        ({"d_quad": (1.0, np.inf, 100.0)}, "d_quad"),
    ],
)
def test_params_validation(kwargs, field):
    with pytest.raises(ValueError, match=f"^{field}"):
        Rov3Params(**kwargs)


def test_straight_surge_loses_stability_at_munk_threshold():
    """Linearising (3.8) about steady surge (u, 0, 0): sway-yaw det = (d̄2 d̄6 - m1 (m2 - m1) u^2).

    So table 6.1's ROV runs straight along x_v stably only below u_c = sqrt(d̄2 d̄6 / (m1 (m2 -
    m1))) = 0.682 m/s; the Jacobian here is a finite difference of nu_dot.
    """
    p = Rov3Params()
    m1, m2, _ = p.m
    u_c = np.sqrt(p.d_lin[1] * p.d_lin[2] / (m1 * (m2 - m1)))
    assert u_c == pytest.approx(0.682, abs=1e-3)
    for u, stable in ((0.9 * u_c, True), (1.1 * u_c, False)):
        nu0 = np.array([u, 0.0, 0.0])
        tau = _D(p, nu0) @ nu0  # holds the steady surge
        h = 1e-7
        J = np.column_stack(
            [
                (rov3.nu_dot(p, nu0 + h * e, tau) - rov3.nu_dot(p, nu0 - h * e, tau)) / (2 * h)
                for e in np.eye(3)
            ]
        )
        assert (np.max(np.linalg.eigvals(J).real) < 0.0) == stable


def test_the_parameters_are_the_scenario_s_rov_table():
    """One declaration: Rov3Params is the schema's RovSpec, and each value its own record."""
    assert Rov3Params is RovSpec
    tau = np.array([10.0, -4.0, 2.0])
    light = RovSpec(m=(1.0, 2.0, 4.0))
    np.testing.assert_allclose(rov3.nu_dot(light, np.zeros(3), tau), tau / (1.0, 2.0, 4.0))
    np.testing.assert_allclose(rov3.nu_dot(RovSpec(), np.zeros(3), tau), tau / (215, 265, 80))
    with pytest.raises(TypeError, match="^p: expected a RovSpec"):
        rov3.nu_dot({"m": (1.0, 2.0, 4.0)}, np.zeros(3), tau)  # type: ignore[arg-type]
    for other in (RovSpec(model="bluerov2_heavy", actuation="wrench"),
                  RovSpec(current_w=(0.2, 0.0, 0.0))):  # fmt: skip
        with pytest.raises(ValueError, match='^p: the reduced model .* model = "reduced"'):
            rov3.nu_dot(other, np.zeros(3), tau)
