"""Tests of uvms.control.kinematic: damped least squares, orientation errors, frames.

Independent references: numpy's solve and SVD, scipy.spatial.transform.Rotation, finite
differences of rotation matrices, and hand values.
"""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from uvms.control.kinematic import (
    dls_solve,
    quaternion_error,
    rotation_angle,
    rpy_error,
    rpy_to_omega,
    tangent_frame,
    wrap_angle,
)
from uvms.spatial import rpy_rate_jacobian, rpy_to_rot, unskew

DEG = math.pi / 180.0


def _random_rotations(seed: int, n: int) -> np.ndarray:
    return Rotation.random(n, random_state=np.random.default_rng(seed)).as_matrix()


def _random_unit(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _with_singular_values(rng: np.random.Generator, s: np.ndarray) -> np.ndarray:
    n = s.size
    U, _ = np.linalg.qr(rng.normal(size=(n, n)))
    V, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return U @ np.diag(s) @ V.T


def _random_rpy(rng: np.random.Generator, margin: float = 0.1) -> np.ndarray:
    """(psi, theta, phi) with |theta| <= pi/2 - margin (away from the RPY singularity)."""
    return np.array(
        [
            rng.uniform(-np.pi, np.pi),
            rng.uniform(-np.pi / 2 + margin, np.pi / 2 - margin),
            rng.uniform(-np.pi, np.pi),
        ]
    )


# --- dls_solve -----------------------------------------------------------------------------


def test_dls_is_a_plain_solve_above_the_threshold():
    rng = np.random.default_rng(1)
    for n in (3, 6):
        for _ in range(20):
            A = _with_singular_values(rng, rng.uniform(0.05, 2.0, size=n))
            b = rng.normal(size=n)
            x, damped = dls_solve(A, b, sigma_min=0.02, lambda_max=0.02)
            assert not damped
            np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=1e-10, atol=1e-12)
            np.testing.assert_allclose(A @ x, b, atol=1e-10)


def test_dls_below_the_threshold_matches_the_svd_form():
    # x = sum_i s_i / (s_i^2 + lambda^2) (u_i . b) v_i, lambda^2 = lmax^2 (1 - (s_min/smin)^2)
    rng = np.random.default_rng(2)
    sigma_min, lambda_max = 0.1, 0.05
    for s_small in (0.0, 1e-6, 0.03, 0.0999):
        s = np.array([1.5, 0.7, s_small])
        A = _with_singular_values(rng, s)
        b = rng.normal(size=3)
        x, damped = dls_solve(A, b, sigma_min, lambda_max)
        assert damped
        lam2 = lambda_max**2 * (1 - (s_small / sigma_min) ** 2)
        U, s_, Vt = np.linalg.svd(A)
        want = Vt.T @ ((s_ / (s_**2 + lam2)) * (U.T @ b))
        np.testing.assert_allclose(x, want, rtol=1e-9, atol=1e-12)
        # the damped normal equations (A^T A + lambda^2 I) x = A^T b
        np.testing.assert_allclose((A.T @ A + lam2 * np.eye(3)) @ x, A.T @ b, atol=1e-10)


def test_dls_is_finite_and_bounded_for_a_singular_matrix():
    # |x| <= |b| / (2 lambda) since s / (s^2 + lambda^2) <= 1 / (2 lambda)
    rng = np.random.default_rng(3)
    lambda_max = 0.02
    A_sing = [
        np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 1.0]]),
        np.zeros((3, 3)),
        _with_singular_values(rng, np.array([0.5, 0.0, 0.0])),
        _with_singular_values(rng, np.array([2.0, 1.0, 0.4, 0.2, 0.1, 0.0])),
    ]
    for A in A_sing:
        n = A.shape[0]
        for _ in range(10):
            b = rng.normal(size=n)
            x, damped = dls_solve(A, b, sigma_min=0.02, lambda_max=lambda_max)
            assert damped
            assert np.all(np.isfinite(x))
            assert np.linalg.norm(x) <= np.linalg.norm(b) / (2 * lambda_max) * (1 + 1e-9)


def test_dls_is_continuous_at_the_threshold():
    rng = np.random.default_rng(4)
    sigma_min, lambda_max = 0.02, 0.02
    U, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    V, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    b = U[:, 2] + 0.3 * U[:, 0]  # a large component along the weakest direction
    results = []
    for s3 in (sigma_min * (1 + 1e-9), sigma_min * (1 - 1e-9)):
        A = U @ np.diag([1.0, 0.5, s3]) @ V.T
        results.append(dls_solve(A, b, sigma_min, lambda_max))
    (x_above, d_above), (x_below, d_below) = results
    assert not d_above and d_below
    # |x| ~ 1 / sigma_min = 50 here; the two agree to ~1e-9 relative
    np.testing.assert_allclose(x_below, x_above, rtol=1e-7)
    # and the damping grows smoothly as s decreases: |x| falls monotonically to s = 0
    norms = []
    for s3 in np.linspace(sigma_min, 0.0, 41)[1:]:
        A = U @ np.diag([1.0, 0.5, s3]) @ V.T
        norms.append(np.linalg.norm(dls_solve(A, b, sigma_min, lambda_max)[0]))
    assert np.all(np.diff(norms) < 0.0)


# --- wrap_angle ----------------------------------------------------------------------------


def test_wrap_angle_hand_values():
    assert wrap_angle(0.0) == 0.0
    assert wrap_angle(math.pi) == pytest.approx(-math.pi)
    assert wrap_angle(-math.pi) == pytest.approx(-math.pi)
    assert wrap_angle(358 * DEG) == pytest.approx(-2 * DEG)
    assert wrap_angle(-358 * DEG) == pytest.approx(2 * DEG)
    assert wrap_angle(7 * math.pi + 0.25) == pytest.approx(-math.pi + 0.25)
    rng = np.random.default_rng(5)
    a = rng.uniform(-50.0, 50.0, size=1000)
    w = wrap_angle(a)
    assert np.all((w >= -math.pi) & (w < math.pi))
    k = (a - w) / (2 * math.pi)
    np.testing.assert_allclose(k, np.round(k), atol=1e-9)


# --- rpy_to_omega --------------------------------------------------------------------------


def test_rpy_to_omega_is_the_inverse_of_the_rate_jacobian():
    rng = np.random.default_rng(6)
    for _ in range(200):
        rpy = _random_rpy(rng)
        E = rpy_to_omega(rpy)
        J = rpy_rate_jacobian(rpy)
        np.testing.assert_allclose(E @ J, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(J @ E, np.eye(3), atol=1e-12)


def test_rpy_to_omega_matches_the_angular_velocity_of_rpy_to_rot():
    # omega from S(omega) = R_dot R^T along rpy(t) = rpy0 + t w1 + t^2 w2
    rng = np.random.default_rng(7)
    h = 1e-6
    for _ in range(50):
        rpy0 = _random_rpy(rng, margin=0.3)
        w1, w2 = rng.normal(size=3), rng.normal(size=3)
        t = rng.uniform(-0.1, 0.1)

        def rpy(tt, rpy0=rpy0, w1=w1, w2=w2):
            return rpy0 + tt * w1 + tt**2 * w2

        rpy_dot = w1 + 2 * t * w2
        R = rpy_to_rot(rpy(t))
        R_dot = (rpy_to_rot(rpy(t + h)) - rpy_to_rot(rpy(t - h))) / (2 * h)
        W = R_dot @ R.T
        np.testing.assert_allclose(W, -W.T, atol=1e-8)
        np.testing.assert_allclose(rpy_to_omega(rpy(t)) @ rpy_dot, unskew(W), atol=1e-7)


def test_rpy_to_omega_is_bounded_and_rank_two_at_the_singularity():
    for theta in (math.pi / 2, -math.pi / 2):
        E = rpy_to_omega(np.array([0.4, theta, -1.3]))
        assert np.all(np.isfinite(E))
        assert np.linalg.matrix_rank(E, tol=1e-9) == 2


# --- rpy_error -----------------------------------------------------------------------------


def test_rpy_error_is_zero_for_equal_orientations():
    for R in _random_rotations(8, 200):
        e, phi, phi_d = rpy_error(R, R)
        np.testing.assert_allclose(e, np.zeros(3), atol=1e-12)
        np.testing.assert_allclose(phi_d, phi, atol=1e-12)


def test_rpy_error_of_a_pure_yaw_offset():
    rng = np.random.default_rng(9)
    for _ in range(100):
        rpy = _random_rpy(rng)
        d = rng.uniform(-np.pi + 1e-6, np.pi - 1e-6)
        R = rpy_to_rot(rpy)
        R_d = rpy_to_rot(rpy + [0.0, 0.0, d])
        e, _, _ = rpy_error(R, R_d)
        np.testing.assert_allclose(e, [0.0, 0.0, d], atol=1e-10)


def test_rpy_error_takes_the_short_way_across_pi():
    # desired yaw 179 deg, actual -179 deg: e = wrap(179 - (-179)) = -2 deg, not +358 deg
    R = rpy_to_rot(np.array([0.2, -0.3, -179 * DEG]))
    R_d = rpy_to_rot(np.array([0.2, -0.3, 179 * DEG]))
    e, phi, phi_d = rpy_error(R, R_d)
    np.testing.assert_allclose(e, [0.0, 0.0, -2 * DEG], atol=1e-12)
    np.testing.assert_allclose(phi, [0.2, -0.3, -179 * DEG], atol=1e-12)
    np.testing.assert_allclose(phi_d, phi + e, atol=1e-15)
    np.testing.assert_allclose(rpy_to_rot(phi_d), R_d, atol=1e-12)
    # and the other way round
    e_back, _, _ = rpy_error(R_d, R)
    np.testing.assert_allclose(e_back, [0.0, 0.0, 2 * DEG], atol=1e-12)


def test_rpy_error_uses_the_nearest_branch_near_the_singularity():
    # R_d = rpy (0.1, 91 deg, 0.2): its branch-0 angles are (0.1 + pi, 89 deg, 0.2 + pi); from
    # the actual (0.1, 89.5 deg, 0.2) the short error is the 1.5 deg pitch of branch 1.
    R = rpy_to_rot(np.array([0.1, 89.5 * DEG, 0.2]))
    R_d = rpy_to_rot(np.array([0.1, 91.0 * DEG, 0.2]))
    e, _, phi_d = rpy_error(R, R_d)
    np.testing.assert_allclose(e, [0.0, 1.5 * DEG, 0.0], atol=1e-9)
    np.testing.assert_allclose(rpy_to_rot(phi_d), R_d, atol=1e-12)


def test_rpy_error_rebuilds_the_desired_orientation():
    Rs, R_ds = _random_rotations(10, 300), _random_rotations(11, 300)
    for R, R_d in zip(Rs, R_ds, strict=True):
        e, phi, phi_d = rpy_error(R, R_d)
        assert np.all(np.abs(e) <= math.pi)
        np.testing.assert_allclose(rpy_to_rot(phi), R, atol=1e-12)
        np.testing.assert_allclose(phi_d, phi + e, atol=1e-15)
        np.testing.assert_allclose(rpy_to_rot(phi + e), R_d, atol=1e-12)


def test_rpy_error_of_a_small_rotation_is_the_rate_jacobian_times_the_rotation_vector():
    # R_d = Rot(delta) R with small world-frame rotation vector delta: e ~ J_R(phi) delta
    rng = np.random.default_rng(12)
    for _ in range(100):
        rpy = _random_rpy(rng, margin=0.3)
        R = rpy_to_rot(rpy)
        delta = 1e-5 * _random_unit(rng)
        R_d = Rotation.from_rotvec(delta).as_matrix() @ R
        e, _, _ = rpy_error(R, R_d)
        np.testing.assert_allclose(e, rpy_rate_jacobian(rpy) @ delta, atol=1e-9)


# --- quaternion_error ----------------------------------------------------------------------


def test_quaternion_error_is_zero_for_equal_orientations():
    for R in _random_rotations(13, 200):
        np.testing.assert_allclose(quaternion_error(R, R), np.zeros(3), atol=1e-14)


def test_quaternion_error_is_sin_angle_times_axis():
    rng = np.random.default_rng(14)
    Rs = _random_rotations(15, 300)
    for k, R in enumerate(Rs):
        n = _random_unit(rng)
        # angles over (0, 2 pi): beyond pi the rotation is the short one about -n, same e
        a = rng.uniform(0.0, np.pi) if k % 2 else rng.uniform(np.pi, 2 * np.pi)
        R_d = Rotation.from_rotvec(a * n).as_matrix() @ R
        np.testing.assert_allclose(quaternion_error(R, R_d), math.sin(a) * n, atol=1e-12)


def test_quaternion_error_across_the_quaternion_sign_flip():
    # yaw 170 deg to -170 deg: both quaternions have delta > 0 but Q_d Q^-1 has delta < 0;
    # the rotation from actual to desired is +20 deg about z.
    R = Rotation.from_euler("z", 170, degrees=True).as_matrix()
    R_d = Rotation.from_euler("z", -170, degrees=True).as_matrix()
    np.testing.assert_allclose(quaternion_error(R, R_d), [0, 0, math.sin(20 * DEG)], atol=1e-14)
    np.testing.assert_allclose(quaternion_error(R_d, R), [0, 0, -math.sin(20 * DEG)], atol=1e-14)


def test_quaternion_error_small_rotation_is_the_rotation_vector():
    rng = np.random.default_rng(16)
    for R in _random_rotations(17, 50):
        delta = 1e-4 * _random_unit(rng)
        R_d = Rotation.from_rotvec(delta).as_matrix() @ R
        np.testing.assert_allclose(quaternion_error(R, R_d), delta, atol=1e-12)


# --- rotation_angle ------------------------------------------------------------------------


def test_rotation_angle_matches_scipy():
    Rs, R_ds = _random_rotations(18, 500), _random_rotations(19, 500)
    for R, R_d in zip(Rs, R_ds, strict=True):
        want = Rotation.from_matrix(R.T @ R_d).magnitude()
        assert rotation_angle(R, R_d) == pytest.approx(want, abs=1e-7)
        assert 0.0 <= rotation_angle(R, R_d) <= math.pi


def test_rotation_angle_of_a_known_rotation():
    rng = np.random.default_rng(20)
    for R in _random_rotations(21, 100):
        a = rng.uniform(0.01, np.pi - 0.01)
        R_d = Rotation.from_rotvec(a * _random_unit(rng)).as_matrix() @ R
        assert rotation_angle(R, R_d) == pytest.approx(a, abs=1e-9)
        assert rotation_angle(R_d, R) == pytest.approx(a, abs=1e-9)
    assert rotation_angle(np.eye(3), np.eye(3)) == 0.0
    assert rotation_angle(np.eye(3), np.diag([1.0, -1.0, -1.0])) == pytest.approx(math.pi)


# --- tangent_frame -------------------------------------------------------------------------


def test_tangent_frame_is_a_rotation_with_z_along_the_normal():
    rng = np.random.default_rng(22)
    normals = [_random_unit(rng) for _ in range(300)]
    normals += [np.array(v, dtype=float) for v in np.vstack((np.eye(3), -np.eye(3)))]
    normals += [np.array([1.0, 1.0, 0.0]) / math.sqrt(2), np.ones(3) / math.sqrt(3)]
    for z in normals:
        R = tangent_frame(z)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)
        np.testing.assert_allclose(R[:, 2], z, atol=1e-15)
