"""Tests of uvms.kernels.orientation: the RPY error, the RPY rate Jacobian, (4.43).

The conversions it builds on (RPY, quaternions, the rotation angle) are tested with their
kernels in tests/kernels/test_rotation.py.

Independent references: scipy.spatial.transform.Rotation (RPY = intrinsic "ZYX" Euler angles
(phi, theta, psi), quaternions, rotation angles), finite differences of rotation matrices for
the rate Jacobian, and closed-loop integration against the analytic error dynamics.
"""

import math

import numpy as np
import pytest
from numba.core.registry import CPUDispatcher
from scipy.spatial.transform import Rotation

import uvms.kernels.orientation as ori
from rotation_support import gimbal_rotations, random_rotations, rot_rpy
from uvms.kernels import rotation
from uvms.kernels.jit import jit_disabled

DEG = math.pi / 180.0


def _t(M) -> tuple:
    """A matrix or vector as the flat tuple of floats the kernels take."""
    return tuple(float(v) for v in np.ravel(M))








def _flat(value) -> np.ndarray:
    """Nested tuples of numbers and bools as one float array."""
    if isinstance(value, tuple | list):
        return np.concatenate([_flat(v) for v in value]) if value else np.zeros(0)
    return np.array([float(value)])


def _skew_to_vec(S: np.ndarray) -> np.ndarray:
    return 0.5 * np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]])


# --- wrap_angle ------------------------------------------------------------------------------


def test_wrap_angle_range_and_period():
    assert ori.wrap_angle(0.0) == 0.0
    assert ori.wrap_angle(math.pi) == pytest.approx(-math.pi)
    assert ori.wrap_angle(-math.pi) == pytest.approx(-math.pi)
    assert ori.wrap_angle(358 * DEG) == pytest.approx(-2 * DEG)
    assert ori.wrap_angle(-358 * DEG) == pytest.approx(2 * DEG)
    rng = np.random.default_rng(1)
    for a in rng.uniform(-60.0, 60.0, 500):
        w = ori.wrap_angle(a)
        assert -math.pi <= w < math.pi
        k = (a - w) / (2 * math.pi)
        assert abs(k - round(k)) < 1e-9


# --- rpy_error (4.44) ------------------------------------------------------------------------


def test_rpy_error_takes_the_nearest_branch_and_rebuilds_the_desired_rotation():
    Rs = random_rotations(5, 300)
    Rds = list(random_rotations(6, 250)) + gimbal_rotations(7, 25)
    for R, R_d in zip(Rs, Rds, strict=True):
        e, phi, phi_d = ori.rpy_error(_t(R), _t(R_d))
        phi_s, theta_s, psi_s = Rotation.from_matrix(R).as_euler("ZYX")
        np.testing.assert_allclose(phi, [psi_s, theta_s, phi_s], atol=1e-12)
        np.testing.assert_allclose(np.array(phi_d) - np.array(phi), e, atol=1e-12)
        np.testing.assert_allclose(rot_rpy(phi_d), R_d, atol=1e-9)  # phi_d is an RPY of R_d
        assert np.all(np.abs(e) <= math.pi)
        # no 2 pi k shift of either scipy-built branch of R_d is nearer than e
        if abs(R_d[2, 0]) > 1.0 - 1e-9:
            continue  # gimbal lock: scipy splits phi -+ psi otherwise (round trip checked above)
        pd_s = Rotation.from_matrix(R_d).as_euler("ZYX")[::-1]
        other = np.array([pd_s[0] + math.pi, math.pi - pd_s[1], pd_s[2] + math.pi])
        for cand in (pd_s, other):
            d = (cand - np.array(phi) + math.pi) % (2 * math.pi) - math.pi
            assert np.linalg.norm(e) <= np.linalg.norm(d) + 1e-12


def test_rpy_error_is_the_angle_difference_for_small_errors():
    rng = np.random.default_rng(8)
    for _ in range(100):
        rpy = np.array([rng.uniform(-3, 3), rng.uniform(-1.3, 1.3), rng.uniform(-3, 3)])
        delta = rng.normal(scale=1e-3, size=3)
        e, _, _ = ori.rpy_error(_t(rot_rpy(rpy)), _t(rot_rpy(rpy + delta)))
        np.testing.assert_allclose(e, delta, atol=1e-10)


# --- the rate Jacobian (2.20) and its inverse ------------------------------------------------


def test_rpy_to_omega_matches_finite_differences_and_J_R_inverts_it():
    rng = np.random.default_rng(9)
    h = 1e-6
    for _ in range(100):
        rpy = np.array([rng.uniform(-3, 3), rng.uniform(-1.4, 1.4), rng.uniform(-3, 3)])
        rpy_dot = rng.normal(size=3)
        R_dot = (rot_rpy(rpy + h * rpy_dot) - rot_rpy(rpy - h * rpy_dot)) / (2 * h)
        # S(omega) = R_dot R^T, omega in the outer frame
        omega = _skew_to_vec(R_dot @ rot_rpy(rpy).T)
        E = np.array(ori.rpy_to_omega(_t(rpy))).reshape(3, 3)
        np.testing.assert_allclose(E @ rpy_dot, omega, atol=1e-8)
        J_R, ok = ori.rpy_rate_jacobian(_t(rpy))
        assert ok
        np.testing.assert_allclose(np.array(J_R).reshape(3, 3) @ omega, rpy_dot, atol=1e-7)


def test_rpy_rate_jacobian_reports_the_pitch_singularity():
    for theta in (math.pi / 2, -math.pi / 2, math.pi / 2 + 1e-14):
        J_R, ok = ori.rpy_rate_jacobian((0.3, theta, -0.7))
        assert not ok
        assert all(math.isfinite(v) for v in J_R)
    J_R, ok = ori.rpy_rate_jacobian((0.3, math.pi / 2 - 1e-6, -0.7))
    assert ok and max(abs(v) for v in J_R) > 1e5  # near, not at, the singularity: large
    E = np.array(ori.rpy_to_omega((0.3, math.pi / 2, -0.7))).reshape(3, 3)
    assert np.linalg.matrix_rank(E, tol=1e-12) == 2  # bounded, of rank 2 there


# --- the command (4.43) ----------------------------------------------------------------------


def test_omega_command_rpy_is_the_map_of_the_rpy_rates():
    # E(phi) (J_R(phi_d) omega_d + u) for phi = phi_d: the RPY rate of omega_d plus u, as omega
    rng = np.random.default_rng(15)
    for _ in range(50):
        rpy = np.array([rng.uniform(-3, 3), rng.uniform(-1.3, 1.3), rng.uniform(-3, 3)])
        omega_d, u = rng.normal(size=3), rng.normal(size=3)
        w, singular = ori.omega_command(ori.ORIENTATION_RPY, _t(omega_d), _t(u), _t(rpy), _t(rpy))
        assert not singular
        # independent: d/dt R(rpy + t u) R^T at t = 0, by finite differences, plus omega_d
        h = 1e-6
        R_dot = (rot_rpy(rpy + h * u) - rot_rpy(rpy - h * u)) / (2 * h)
        np.testing.assert_allclose(w, omega_d + _skew_to_vec(R_dot @ rot_rpy(rpy).T), atol=1e-7)


def test_omega_command_rpy_gives_the_rpy_rates_of_4_43_away_from_the_reference():
    # (4.43): the actual RPY rate is the reference's RPY rate plus u, phi_dot = phi_dot_d + u,
    # both measured here by finite differences of scipy's Euler angles of rotated matrices
    rng = np.random.default_rng(18)
    h = 1e-6

    def rpy_of(Rot):
        phi, theta, psi = Rot.as_euler("ZYX")
        return np.array([psi, theta, phi])

    for _ in range(50):
        R = Rotation.from_euler("ZYX", [rng.uniform(-2, 2), rng.uniform(-1.2, 1.2), 0.4])
        R_d = Rotation.from_euler("ZYX", [rng.uniform(-2, 2), rng.uniform(-1.2, 1.2), -0.3])
        omega_d, u = rng.normal(size=3), rng.normal(size=3)
        _, phi, phi_d = ori.rpy_error(_t(R.as_matrix()), _t(R_d.as_matrix()))
        w, singular = ori.omega_command_rpy(_t(omega_d), _t(u), phi, phi_d)
        assert not singular
        rate = (rpy_of(Rotation.from_rotvec(np.array(w) * h) * R) - rpy_of(R)) / h
        rate_d = (rpy_of(Rotation.from_rotvec(omega_d * h) * R_d) - rpy_of(R_d)) / h
        if math.cos(phi_d[1]) < 0.0:  # phi_d is the (B.4) branch (psi + pi, pi - theta, phi + pi)
            rate_d[1] = -rate_d[1]
        np.testing.assert_allclose(rate, rate_d + u, atol=1e-4)


def test_omega_command_rpy_at_desired_pitch_90_feeds_omega_d_forward_and_says_so():
    phi = (0.1, 1.2, -0.4)
    phi_d = (0.2, math.pi / 2, 0.3)
    omega_d, u = (0.1, -0.2, 0.3), (0.5, 0.0, -0.5)
    w, singular = ori.omega_command_rpy(omega_d, u, phi, phi_d)
    assert singular
    E = np.array(ori.rpy_to_omega(phi)).reshape(3, 3)
    np.testing.assert_allclose(w, np.array(omega_d) + E @ np.array(u), atol=1e-15)


def test_omega_command_quaternion_adds_the_pid_output():
    nine = (9.0, 9.0, 9.0)  # phi, phi_d: not used by the quaternion form
    w, singular = ori.omega_command(
        ori.ORIENTATION_QUATERNION, (0.1, 0.2, 0.3), (1.0, 2.0, 3.0), nine, nine
    )
    assert not singular
    assert w == pytest.approx((1.1, 2.2, 3.3))
    e, phi, phi_d = ori.orientation_error(ori.ORIENTATION_QUATERNION, _t(np.eye(3)), _t(np.eye(3)))
    assert e == (0.0, 0.0, 0.0) and phi == phi_d == (0.0, 0.0, 0.0)


def _run_closed_loop(orientation, R0, R_d_of_t, omega_d_of_t, K, T, n):
    """Integrate R_dot = S(omega_cmd) R with omega_cmd of (4.43), u_phi = K e (a P law).

    omega_cmd is held over each period and the rotation advanced exactly (scipy's exponential).
    Returns the rotation angle to R_d after each step and whether any step was singular.
    """
    R = Rotation.from_matrix(R0)
    angles, any_singular = [], False
    for k in range(n):
        t = k * T
        R_d = R_d_of_t(t)
        e, phi, phi_d = ori.orientation_error(orientation, _t(R.as_matrix()), _t(R_d))
        u_phi = tuple(K * v for v in e)
        w, singular = ori.omega_command(orientation, _t(omega_d_of_t(t)), u_phi, phi, phi_d)
        any_singular |= singular
        R = Rotation.from_rotvec(np.array(w) * T) * R  # world-frame angular velocity
        angles.append(rotation.rotation_angle(_t(R.as_matrix()), _t(R_d_of_t(t + T))))
    return np.array(angles), any_singular


def test_quaternion_closed_loop_follows_tan_half_angle_decay_through_pitch_90():
    # constant R_d = Ry(150 deg) from I: the geodesic passes pitch 90 deg. With e = sin(a) axis
    # and omega = K e, a_dot = -K sin a, so tan(a/2) = tan(a0/2) exp(-K t).
    K, T, n = 5.0, 1e-3, 1000
    R_d = Rotation.from_euler("y", 150 * DEG).as_matrix()
    angles, singular = _run_closed_loop(
        ori.ORIENTATION_QUATERNION, np.eye(3), lambda t: R_d, lambda t: np.zeros(3), K, T, n
    )
    assert not singular
    t = T * np.arange(1, n + 1)
    want = 2 * np.arctan(math.tan(75 * DEG) * np.exp(-K * t))
    np.testing.assert_allclose(angles, want, rtol=0.02, atol=1e-4)
    assert np.all(np.diff(angles) < 0)
    assert angles[-1] < 0.05
    # the motion is about y alone: R = Ry(150 deg - angle) passes pitch 90 deg at angle 60 deg
    assert angles.max() > 60 * DEG > angles.min()


def test_quaternion_closed_loop_tracks_a_reference_turning_through_pitch_90():
    # R_d(t) = Ry(w t) R_d0 turns about the world y axis through pitch +90 deg; omega_d = w y.
    K, T, n, w = 10.0, 1e-3, 800, 2.0
    R_d0 = Rotation.from_euler("y", 20 * DEG)
    R_d_of_t = lambda t: (Rotation.from_euler("y", w * t) * R_d0).as_matrix()  # noqa: E731
    R0 = (Rotation.from_rotvec([0.3, -0.4, 0.2]) * R_d0).as_matrix()
    angles, singular = _run_closed_loop(
        ori.ORIENTATION_QUATERNION, R0, R_d_of_t, lambda t: np.array([0.0, w, 0.0]), K, T, n
    )
    assert not singular
    pitches = [Rotation.from_matrix(R_d_of_t(k * T)).as_euler("ZYX")[1] for k in range(n)]
    assert max(pitches) > 89.9 * DEG  # the reference does pass pitch 90 deg
    a0 = rotation.rotation_angle(_t(R0), _t(R_d_of_t(0.0)))
    # with exact feed-forward the error obeys the constant-reference law: tan(a/2) decays
    t = T * np.arange(1, n + 1)
    want = 2 * np.arctan(math.tan(a0 / 2) * np.exp(-K * t))
    np.testing.assert_allclose(angles, want, rtol=0.03, atol=1e-4)
    assert angles[-1] < 1e-3


def test_rpy_closed_loop_error_decays_exponentially_per_angle():
    # J_R(phi) omega_cmd = J_R(phi_d) omega_d + K e: with a constant R_d, e_dot = -K e (4.26)
    K, T, n = 4.0, 1e-3, 500
    phi_0 = np.array([0.4, -0.5, 1.0])
    phi_d = np.array([-0.3, 0.6, 0.2])
    angles, singular = _run_closed_loop(
        ori.ORIENTATION_RPY, rot_rpy(phi_0), lambda t: rot_rpy(phi_d), lambda t: np.zeros(3), K,
        T, n,
    )
    assert not singular
    assert angles[-1] < 0.2 * angles[0]
    # replay to read e(t) and compare with e(0) exp(-K t)
    R = Rotation.from_matrix(rot_rpy(phi_0))
    for k in range(n):
        e, p, pd = ori.rpy_error(_t(R.as_matrix()), _t(rot_rpy(phi_d)))
        want = (phi_d - phi_0) * math.exp(-K * k * T)
        np.testing.assert_allclose(e, want, atol=0.01 * np.abs(phi_d - phi_0).max())
        w, _ = ori.omega_command_rpy((0.0, 0.0, 0.0), tuple(K * v for v in e), p, pd)
        R = Rotation.from_rotvec(np.array(w) * T) * R


# --- the same kernels as Python ---------------------------------------------------------------


def test_every_orientation_kernel_runs_as_python_with_the_same_results():
    R, R_d = random_rotations(16, 2)
    z3, o3 = (0.0, 0.0, 0.0), (0.1, 0.2, 0.3)
    calls = [
        ("wrap_angle", (7.0,)),
        ("rpy_error", (_t(R), _t(R_d))),
        ("rpy_rate_jacobian", (o3,)),
        ("rpy_rate_jacobian", ((0.1, math.pi / 2, 0.3),)),
        ("rpy_to_omega", (o3,)),
        ("orientation_error", (ori.ORIENTATION_RPY, _t(R), _t(R_d))),
        ("orientation_error", (ori.ORIENTATION_QUATERNION, _t(R), _t(R_d))),
        ("omega_command_rpy", (o3, (1.0, 0.0, 0.0), o3, (0.0, 0.5, 0.0))),
        ("omega_command_rpy", (o3, (1.0, 0.0, 0.0), o3, (0.0, math.pi / 2, 0.0))),
        ("omega_command_quaternion", (o3, (1.0, 0.0, 0.0))),
        ("omega_command", (ori.ORIENTATION_RPY, o3, (1.0, 1.0, 1.0), z3, o3)),
        ("omega_command", (ori.ORIENTATION_QUATERNION, o3, (1.0, 1.0, 1.0), z3, z3)),
    ]
    compiled = [_flat(getattr(ori, name)(*a)) for name, a in calls]
    with jit_disabled():
        for (name, a), want in zip(calls, compiled, strict=True):
            fn = getattr(ori, name)
            assert not isinstance(fn, CPUDispatcher), name
            np.testing.assert_allclose(_flat(fn(*a)), want, rtol=1e-12, atol=1e-15, err_msg=name)
    assert isinstance(ori.rpy_error, CPUDispatcher)
