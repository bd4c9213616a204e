"""The 6-DOF vehicle kernels (kernels/rov6.py) against independent formulations."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import brentq

from oracles import coriolis_from_mass, damping_matrix
from uvms.kernels import rov6 as k
from uvms.kernels.jit import jit_disabled
from uvms.kernels.records import floats
from uvms.spatial import rpy_to_rot, skew
from uvms.vehicles import rov6
from uvms.vehicles.rov6 import Rov6Params, rigid_body_mass_matrix


def _split(source: str) -> tuple[Rov6Params, np.ndarray, np.ndarray]:
    """The vehicle (NED frames) with its rigid-body and added inertia apart."""
    p = Rov6Params.bluerov2_heavy("ned", source)
    if source == "wu2018":
        M_rb = rigid_body_mass_matrix(11.5, np.array([0.0, 0.0, 0.02]), np.eye(3) * 0.16)
    else:
        M_rb = rigid_body_mass_matrix(13.5, np.zeros(3), np.diag([0.26, 0.23, 0.37]))
    return p, M_rb, p.M - M_rb


@pytest.mark.parametrize("source", rov6.BLUEROV2_SOURCES)
def test_current_matches_fossen_split_form(source):
    # Fossen 2011 (10.3): M_RB nu_dot + C_RB(nu) nu + M_A nu_r_dot + C_A(nu_r) nu_r
    # + D(nu_r) nu_r + g = tau, nu_c_dot = (-omega x v_c; 0): the kernel writes it all in nu_r
    p, M_rb, M_a = _split(source)
    rng = np.random.default_rng(3)
    for _ in range(20):
        nu = rng.normal(size=6) * 0.4
        tau = rng.normal(size=6) * 20.0
        R = rpy_to_rot(rng.uniform(-0.5, 0.5, 3))
        v_c_w = rng.normal(size=3) * 0.3
        v_c = R.T @ v_c_w
        nu_r = nu - np.r_[v_c, 0.0, 0.0, 0.0]
        nu_c_dot = np.r_[-np.cross(nu[3:], v_c), 0.0, 0.0, 0.0]
        rhs = (
            tau
            - coriolis_from_mass(M_rb, nu) @ nu
            - coriolis_from_mass(M_a, nu_r) @ nu_r
            - damping_matrix(p, nu_r) @ nu_r
            - rov6.restoring_forces(p, R)
            + M_a @ nu_c_dot
        )
        expected = np.linalg.solve(M_rb + M_a, rhs)
        got = rov6.nu_dot(p, nu, tau, R, v_c_w)
        np.testing.assert_allclose(got, expected, rtol=1e-10, atol=1e-10)


def test_no_current_is_3_1_as_printed():
    p = Rov6Params.bluerov2_heavy()
    rng = np.random.default_rng(4)
    nu, tau, R = rng.normal(size=6), rng.normal(size=6) * 10, rpy_to_rot([0.2, -0.1, 0.7])
    expected = p.M_inv @ (
        tau
        - coriolis_from_mass(p.M, nu) @ nu
        - damping_matrix(p, nu) @ nu
        - rov6.restoring_forces(p, R)
    )
    np.testing.assert_allclose(rov6.nu_dot(p, nu, tau, R), expected, rtol=1e-12, atol=1e-12)


def _steady_axis(d_lin: float, d_quad: float, t: float) -> float:
    """The root of d_quad |x| x + d_lin x = t, by bracketing (not the closed form)."""
    return brentq(lambda x: d_quad * abs(x) * x + d_lin * x - t, -10.0, 10.0, xtol=1e-15)


@pytest.mark.parametrize("source", rov6.BLUEROV2_SOURCES)
@pytest.mark.parametrize(("axis", "current", "thrust"), [(0, 0.2, -6.0), (1, -0.3, 8.0)])
def test_drift_in_a_current_reaches_current_plus_steady_relative_speed(
    source, axis, current, thrust
):
    # neutral and level, attitude held, current and thrust along one axis (no Munk moment):
    # the speed over ground tends to the current plus the speed at which the damping law
    # balances the thrust, on the relative velocity
    # Wu's inertia couples surge and pitch through r_g: keep its diagonal for this test
    p = Rov6Params.bluerov2_heavy("thesis", source)
    p = dataclasses.replace(p, M=np.diag(np.diag(p.M)), r_g=(0, 0, 0), B=p.W, r_b=(0, 0, 0))
    rec = p.record
    R = floats(np.eye(3), 9)
    v_c_w = tuple(current if i == axis else 0.0 for i in range(3))
    tau = tuple(thrust if i == axis else 0.0 for i in range(6))
    nu = (0.0,) * 6
    for _ in range(6000):
        nu = k.rk4_nu6(rec, nu, tau, R, v_c_w, 0.01)
    d_l, d_q = np.diag(p.D_lin), p.d_quad
    expected_r = [_steady_axis(d_l[i], d_q[i], tau[i]) for i in range(3)]
    np.testing.assert_allclose(np.array(nu[:3]) - v_c_w, expected_r, atol=1e-9)
    np.testing.assert_allclose(nu[3:], 0.0, atol=1e-12)


def test_quadratic_damping_of_the_two_sets_differs_5_to_10_times():
    vb = Rov6Params.bluerov2_heavy("ned", "von_benzon2022").d_quad
    wu = Rov6Params.bluerov2_heavy("ned", "wu2018").d_quad
    ratio = vb[:3] / wu[:3]
    assert np.all(ratio > 5.0) and np.all(ratio < 10.1)
    np.testing.assert_allclose(ratio, [141 / 18.18, 217 / 21.66, 190 / 36.99])


def test_pose_step_is_the_se3_exponential():
    rng = np.random.default_rng(5)
    for scale in (1e-7, 1e-3, 0.5, 3.0):
        x = rng.normal(size=3)
        R = rpy_to_rot(rng.uniform(-1, 1, 3))
        nu = rng.normal(size=6) * scale
        dt = 0.01 * (1 + scale)
        x2, R2 = k.pose_step(floats(x), floats(R, 9), floats(nu), dt)
        X = np.zeros((4, 4))
        X[:3, :3] = skew(nu[3:]) * dt
        X[:3, 3] = nu[:3] * dt
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, x
        T2 = T @ expm(X)
        np.testing.assert_allclose(np.array(R2).reshape(3, 3), T2[:3, :3], atol=1e-14)
        np.testing.assert_allclose(x2, T2[:3, 3], atol=1e-14)


def test_python_engine_is_the_same_law():
    p = Rov6Params.bluerov2_heavy()
    args = (p.record, (0.1, -0.2, 0.05, 0.3, -0.1, 0.2), (1.0, 2.0, -3.0, 0.1, 0.2, 0.3),
            floats(rpy_to_rot([0.1, 0.2, 0.3]), 9), (0.2, 0.0, 0.1), 0.01)  # fmt: skip
    compiled = k.rk4_nu6(*args)
    with jit_disabled():
        from uvms.kernels import rov6 as k_py

        python = k_py.rk4_nu6(*args)
    np.testing.assert_allclose(compiled, python, rtol=1e-12, atol=1e-15)


def test_wrong_source_is_named():
    with pytest.raises(ValueError, match="source"):
        Rov6Params.bluerov2_heavy(source="nobody2020")
