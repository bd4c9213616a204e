"""Tests of uvms.kernels.coupled: damped least squares, the coupled (4.23) and decoupled
(4.32)+(4.43) laws.

References: numpy.linalg.solve, lstsq, pinv and cond away from singularity; near it the
damped normal equations ``(A^T A + lambda^2 I) x = A^T b``, which the damped solution satisfies
by definition; the tool Jacobian of a spherical wrist built by hand from its blocks (2.18).
"""

import math

import numpy as np
import pytest
from numba.core.registry import CPUDispatcher
from scipy.spatial.transform import Rotation

import uvms.kernels.coupled as co
from uvms.kernels.jit import jit_disabled
from uvms.kernels.zebra import jacobian_wrist

SHAPES = [(3, 3), (6, 6), (6, 7), (6, 5), (7, 6), (2, 4)]


def _t(M) -> tuple:
    return tuple(float(v) for v in np.ravel(M))


def _M(R) -> np.ndarray:
    return np.array(R).reshape(3, 3)


def _with_singular_values(rng, m, n, s) -> np.ndarray:
    """An m x n matrix with the given min(m, n) singular values."""
    U, _ = np.linalg.qr(rng.normal(size=(m, m)))
    V, _ = np.linalg.qr(rng.normal(size=(n, n)))
    S = np.zeros((m, n))
    S[: len(s), : len(s)] = np.diag(s)
    return U @ S @ V.T


def _skew(a) -> np.ndarray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


# --- dls_solve -------------------------------------------------------------------------------


@pytest.mark.parametrize("m,n", SHAPES)
def test_dls_away_from_singularity_is_the_least_squares_minimum_norm_solution(m, n):
    rng = np.random.default_rng(m * 10 + n)
    for _ in range(20):
        k = min(m, n)
        A = _with_singular_values(rng, m, n, rng.uniform(0.05, 2.0, size=k))
        b = rng.normal(size=m)
        x, damped, cond = co.dls_solve(A, b, 0.02, 0.03)
        assert not damped
        np.testing.assert_allclose(x, np.linalg.lstsq(A, b, rcond=None)[0], atol=1e-11)
        np.testing.assert_allclose(x, np.linalg.pinv(A) @ b, atol=1e-11)
        if m == n:
            np.testing.assert_allclose(x, np.linalg.solve(A, b), atol=1e-11)
        assert cond == pytest.approx(np.linalg.cond(A), rel=1e-10)


@pytest.mark.parametrize("m,n", SHAPES)
def test_dls_near_singularity_solves_the_damped_normal_equations(m, n):
    rng = np.random.default_rng(100 + m * 10 + n)
    sigma_min, lambda_max = 0.1, 0.05
    k = min(m, n)
    for s_small in (0.0, 1e-7, 0.03, 0.0999):
        s = np.sort(rng.uniform(0.5, 2.0, size=k))[::-1]
        s[-1] = s_small
        A = _with_singular_values(rng, m, n, s)
        b = rng.normal(size=m)
        x, damped, cond = co.dls_solve(A, b, sigma_min, lambda_max)
        assert damped
        s_min = np.linalg.svd(A, compute_uv=False)[-1]
        lam2 = lambda_max**2 * (1.0 - (s_min / sigma_min) ** 2)
        np.testing.assert_allclose(
            (A.T @ A + lam2 * np.eye(n)) @ x, A.T @ b, atol=1e-10
        )  # fmt: skip
        if m <= n:  # the form of the thesis's DLS: x = A^T (A A^T + lambda^2 I)^-1 b
            want = A.T @ np.linalg.solve(A @ A.T + lam2 * np.eye(m), b)
            np.testing.assert_allclose(x, want, atol=1e-10)


def test_dls_is_bounded_for_singular_matrices_and_continuous_at_the_threshold():
    rng = np.random.default_rng(7)
    lambda_max, sigma_min = 0.02, 0.02
    for m, n in SHAPES:
        A = _with_singular_values(rng, m, n, [1.0] + [0.0] * (min(m, n) - 1))
        b = rng.normal(size=m)
        x, damped, cond = co.dls_solve(A, b, sigma_min, lambda_max)
        assert damped and cond > 1e12 and np.all(np.isfinite(x))
        # s / (s^2 + lambda^2) <= 1 / (2 lambda)
        assert np.linalg.norm(x) <= np.linalg.norm(b) / (2 * lambda_max) * (1 + 1e-9)
    U, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    V, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    b = U[:, 5] + 0.3 * U[:, 0]
    xs = []
    for s6 in (sigma_min * (1 + 1e-9), sigma_min * (1 - 1e-9)):
        A = U @ np.diag([2.0, 1.5, 1.0, 0.7, 0.5, s6]) @ V.T
        xs.append(co.dls_solve(A, b, sigma_min, lambda_max))
    assert not xs[0][1] and xs[1][1]
    np.testing.assert_allclose(xs[1][0], xs[0][0], rtol=1e-7)


def test_dls_without_damping_reports_a_singular_or_non_finite_matrix_as_nan():
    for m, n in SHAPES:  # a zero singular value, no damping (sigma_min = 0): no solution
        x, damped, cond = co.dls_solve(np.zeros((m, n)), np.ones(m), 0.0, 0.02)
        assert not damped and cond == math.inf and x.shape == (n,) and np.all(np.isnan(x))
    # and with damping on, the zero matrix gives the damped answer, zero
    x, damped, cond = co.dls_solve(np.zeros((6, 6)), np.ones(6), 0.01, 0.02)
    assert damped and np.all(x == 0.0)
    x, damped, cond = co.dls_solve(np.full((6, 6), math.nan), np.ones(6), 0.02, 0.02)
    assert np.all(np.isnan(x)) and math.isnan(cond)
    # sigma_min = 0 switches damping off: a regular matrix is solved plainly
    rng = np.random.default_rng(8)
    B = rng.normal(size=(6, 6))
    x, damped, _ = co.dls_solve(B, np.ones(6), 0.0, 0.02)
    assert not damped
    np.testing.assert_allclose(B @ x, np.ones(6), atol=1e-10)


def test_singular_values_and_condition_number_match_numpy():
    rng = np.random.default_rng(9)
    for m, n in SHAPES:
        A = rng.normal(size=(m, n))
        s = co.singular_values(A)
        np.testing.assert_allclose(s, np.linalg.svd(A, compute_uv=False), rtol=1e-12)
        assert co.condition_number(s) == pytest.approx(np.linalg.cond(A), rel=1e-10)
    assert co.condition_number(np.array([1.0, 0.0])) == math.inf


# --- the laws ---------------------------------------------------------------------------------


def test_wrist_angular_velocity_is_omega_relative_to_the_base_in_b():
    R_wb = Rotation.random(random_state=10).as_matrix()
    w, w_v = np.array([0.3, -0.2, 0.5]), np.array([0.0, 0.0, 0.1])
    got = co.wrist_angular_velocity(_t(R_wb), _t(w), _t(w_v))
    np.testing.assert_allclose(R_wb @ np.array(got), w - w_v, atol=1e-15)


def test_coupled_law_makes_the_tool_jacobian_give_the_wanted_twist():
    rng = np.random.default_rng(11)
    for n in (6, 7):
        for _ in range(10):
            J = _with_singular_values(rng, 6, n, rng.uniform(0.1, 1.5, size=6))
            v, w = rng.normal(size=3), rng.normal(size=3)
            u, damped, cond = co.coupled_law(J, _t(v), _t(w), 0.02, 0.02)
            assert not damped and u.shape == (n,)
            np.testing.assert_allclose(J @ u, np.r_[v, w], atol=1e-11)  # (4.23)
            np.testing.assert_allclose(u, np.linalg.pinv(J) @ np.r_[v, w], atol=1e-11)
            assert cond == pytest.approx(np.linalg.cond(J), rel=1e-10)


def _tool_jacobian(J11, J21, J22, r_b) -> np.ndarray:
    """6x6 Jacobian of the tool tip from the wrist's blocks, moved by r_b (2.18)."""
    J_wrist = np.block([[J11, np.zeros((3, 3))], [J21, J22]])
    S = _skew(r_b)
    return np.block([[np.eye(3), -S], [np.zeros((3, 3)), np.eye(3)]]) @ J_wrist


def test_decoupled_law_equals_the_tool_jacobian_solve_on_the_zebra_zero():
    rng = np.random.default_rng(12)
    L1, L2, L3 = 0.2794, 0.2794, 0.05
    done = 0
    while done < 50:
        q = rng.uniform(-2.5, 2.5, size=6)
        J11, J21, J22 = jacobian_wrist(q, L1, L2)
        M11, M21, M22 = _M(J11), _M(J21), _M(J22)
        s11, s22 = (np.linalg.svd(M, compute_uv=False)[-1] for M in (M11, M22))
        if min(s11, s22) < 0.05:
            continue
        done += 1
        r_b = M22 @ rng.normal(size=3)
        r_b *= L3 / np.linalg.norm(r_b)
        v, w = rng.normal(scale=0.05, size=3), rng.normal(scale=0.3, size=3)
        u_p, u_o, damped, cond = co.decoupled_law(
            J11, J21, J22, _t(v), _t(w), _t(r_b), 0.01, 0.01, 0.01, 0.01
        )
        assert not damped
        want = np.linalg.solve(_tool_jacobian(M11, M21, M22, r_b), np.r_[v, w])
        np.testing.assert_allclose(np.r_[u_p, u_o], want, atol=1e-10)
        assert cond == pytest.approx(max(np.linalg.cond(M11), np.linalg.cond(M22)), rel=1e-6)


def test_decoupled_law_reports_an_exactly_singular_undamped_block():
    eye, zero = _t(np.eye(3)), (0.0,) * 9
    v, w, r = (0.1, 0.0, 0.0), (0.0, 0.0, 0.2), (0.0, 0.0, 0.05)
    for J11, J22 in ((zero, eye), (eye, zero), (_t(np.diag([1.0, 1.0, 0.0])), eye)):
        u_p, u_o, damped, cond = co.decoupled_law(J11, eye, J22, v, w, r, 0.0, 0.0, 0.0, 0.0)
        assert cond == math.inf and not damped
        assert not all(math.isfinite(x) for x in (*u_p, *u_o))
        # damping on: finite, bounded rates instead
        u_p, u_o, damped, cond = co.decoupled_law(J11, eye, J22, v, w, r, 0.01, 0.02, 0.01, 0.02)
        assert damped and all(math.isfinite(x) for x in (*u_p, *u_o))
    with jit_disabled():  # no division by a zero pivot as Python either
        u_p, u_o, _, cond = co.decoupled_law(zero, eye, eye, v, w, r, 0.0, 0.0, 0.0, 0.0)
        assert cond == math.inf and math.isnan(u_p[0])


def test_spherical_tool_jacobian_moves_the_wrist_twist_to_the_tip():
    rng = np.random.default_rng(16)
    for _ in range(20):
        J11, J21, J22 = (rng.normal(size=(3, 3)) for _ in range(3))
        r_b, u = rng.normal(size=3), rng.normal(size=6)
        J = co.spherical_tool_jacobian(np.zeros((6, 6)), _t(J11), _t(J21), _t(J22), _t(r_b))
        omega = J21 @ u[:3] + J22 @ u[3:]
        v_tip = J11 @ u[:3] + np.cross(omega, r_b)  # rigid body: v_e = v_p + omega x r
        np.testing.assert_allclose(J @ u, np.r_[v_tip, omega], atol=1e-13)


def test_coupled_law_on_a_spherical_wrist_gives_the_decoupled_law():
    # with omega_p_b known first (docs/errata.md item 9) the two laws solve the same equations
    rng = np.random.default_rng(17)
    for _ in range(20):
        q = rng.uniform(-2.5, 2.5, size=6)
        J11, J21, J22 = jacobian_wrist(q, 0.2794, 0.2794)
        r_b = 0.05 * rng.normal(size=3)
        J = co.spherical_tool_jacobian(np.zeros((6, 6)), J11, J21, J22, _t(r_b))
        if np.linalg.cond(J) > 1e4:
            continue
        v, w = rng.normal(scale=0.05, size=3), rng.normal(scale=0.3, size=3)
        u, _, _ = co.coupled_law(J, _t(v), _t(w), 0.0, 0.0)
        u_p, u_o, _, _ = co.decoupled_law(J11, J21, J22, _t(v), _t(w), _t(r_b), 0.0, 0.0, 0.0, 0.0)
        np.testing.assert_allclose(np.r_[u_p, u_o], u, atol=1e-9)


def test_decoupled_law_damps_each_block_below_its_own_threshold():
    rng = np.random.default_rng(13)
    J11 = _with_singular_values(rng, 3, 3, [0.5, 0.3, 1e-4])  # nearly singular arm
    J21 = rng.normal(size=(3, 3))
    J22 = _with_singular_values(rng, 3, 3, [1.0, 0.9, 0.8])  # a good wrist
    r_b, v, w = rng.normal(size=3) * 0.05, rng.normal(size=3), rng.normal(size=3)
    s_min, l_max = 0.01, 0.02
    u_p, u_o, damped, cond = co.decoupled_law(
        _t(J11), _t(J21), _t(J22), _t(v), _t(w), _t(r_b), s_min, l_max, 0.001, 0.001
    )
    assert damped
    b = v - np.cross(w, r_b)  # (4.32) with x_dot_ffe
    lam2 = l_max**2 * (1 - (1e-4 / s_min) ** 2)
    np.testing.assert_allclose((J11.T @ J11 + lam2 * np.eye(3)) @ u_p, J11.T @ b, atol=1e-9)
    # the wrist still gives exactly the angular velocity wanted (4.43)
    np.testing.assert_allclose(J21 @ np.array(u_p) + J22 @ np.array(u_o), w, atol=1e-12)
    assert cond == pytest.approx(np.linalg.cond(J11), rel=1e-4)


# --- the same kernels as Python ----------------------------------------------------------------


def test_coupled_kernels_run_as_python_with_the_same_results():
    rng = np.random.default_rng(14)
    J = rng.normal(size=(6, 6))
    A = _with_singular_values(rng, 6, 7, [1.0, 0.9, 0.8, 0.5, 0.2, 1e-3])
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    J11, J21, J22 = (_t(rng.normal(size=(3, 3))) for _ in range(3))
    R = _t(Rotation.random(random_state=15).as_matrix())
    v = (0.1, -0.2, 0.3)
    args = {
        "singular_values": (A,),
        "condition_number": (s,),
        "dls_solve_svd": (U, s, Vt, np.ones(6), 0.01, 0.02),
        "dls_solve": (A, np.ones(6), 0.01, 0.02),
        "wrist_angular_velocity": (R, v, (0.0, 0.0, 0.1)),
        "coupled_law": (J, v, v, 0.01, 0.02),
        "decoupled_law": (J11, J21, J22, v, v, v, 0.01, 0.02, 0.01, 0.02),
        "decoupled_law_s": (J11, J21, J22, v, v, v, 0.1, 0.2, 0.01, 0.02, 0.01, 0.02),
        "spherical_tool_jacobian": (np.zeros((6, 6)), J11, J21, J22, v),
    }

    def flat(value):  # a copy: an output buffer is written again by the Python run
        if isinstance(value, tuple | list):
            return np.concatenate([flat(x) for x in value])
        return np.array(value, dtype=float).ravel()

    compiled = {name: flat(getattr(co, name)(*a)) for name, a in args.items()}

    with jit_disabled():
        for name, a in args.items():
            fn = getattr(co, name)
            assert not isinstance(fn, CPUDispatcher), name
            np.testing.assert_allclose(
                flat(fn(*a)), compiled[name], rtol=1e-10, atol=1e-13, err_msg=name
            )
