"""Tests of uvms.kernels.rotation, the ground floor: (D.1), Rodrigues (2.3), RPY (B.1, B.3, B.4),
quaternions (C.3, C.5 by Shepperd's method, C.6, C.7), the rotation vector and angle.

Independent references: scipy.spatial.transform.Rotation (RPY = intrinsic "ZYX" Euler angles
(phi, theta, psi); quaternions scalar last there), the matrix exponential by its series, the
thesis's (D.1) typed from the printed matrix, and closed forms of rotations by pi.
"""

import math

import numpy as np
import pytest
from numba.core.registry import CPUDispatcher
from scipy.spatial.transform import Rotation

from rotation_support import gimbal_rotations, random_rotations, rot_rpy
from uvms.kernels import rotation as rot
from uvms.kernels.jit import jit_disabled

DEG = math.pi / 180.0


def _t(M) -> tuple:
    """A matrix or vector as the flat tuple of floats the kernels take."""
    return tuple(float(v) for v in np.ravel(M))


def _m(R9) -> np.ndarray:
    return np.reshape(np.array(R9), (3, 3))








def _near_pi_rotations(seed: int, n: int) -> list[np.ndarray]:
    """Rotations by pi and within 1e-12..1e-3 rad of pi about random axes, and by pi about
    the axes (1, +-1, 0)/sqrt(2), (1, 0, -1)/sqrt(2), (0, 1, -1)/sqrt(2), x, y, z."""
    rng = np.random.default_rng(seed)
    axes = rng.normal(size=(n, 3))
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    offsets = np.concatenate(([0.0], 10.0 ** rng.uniform(-12, -3, size=n - 1)))
    out = [Rotation.from_rotvec((math.pi - d) * k).as_matrix() for k, d in zip(axes, offsets,
                                                                             strict=True)]
    special = [(1, 1, 0), (1, -1, 0), (1, 0, -1), (0, 1, -1), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
    for k in special:
        k = np.array(k, float) / np.linalg.norm(k)
        out.append(2.0 * np.outer(k, k) - np.eye(3))  # Rot(k, pi), exact
    return out


def _flat(value) -> np.ndarray:
    """Nested tuples of numbers and bools as one float array."""
    if isinstance(value, tuple | list):
        return np.concatenate([_flat(v) for v in value]) if value else np.zeros(0)
    return np.array([float(value)])


def _scalar_first(r: Rotation) -> np.ndarray:
    """scipy's quaternion of r, scalar first, with delta >= 0."""
    x, y, z, w = r.as_quat()
    q = np.array([w, x, y, z])
    return q if w >= 0 else -q


# --- (D.1) and Rodrigues (2.3) ----------------------------------------------------------------


def test_R_wv_is_the_printed_D1_and_Rz_of_phi_minus_90_deg():
    for phi in np.linspace(-7.0, 7.0, 29):
        R = _m(rot.R_wv(phi))
        s, c = math.sin(phi), math.cos(phi)
        np.testing.assert_array_equal(R, [[s, c, 0.0], [-c, s, 0.0], [0.0, 0.0, 1.0]])  # (D.1)
        want = Rotation.from_euler("z", phi - math.pi / 2).as_matrix()
        np.testing.assert_allclose(R, want, atol=1e-15)
        np.testing.assert_allclose(R @ [0.0, 1.0, 0.0], [c, s, 0.0], atol=1e-15)  # front +y_v


def test_axis_rotation_matches_scipy():
    rng = np.random.default_rng(20)
    for _ in range(300):
        k = rng.normal(size=3)
        k /= np.linalg.norm(k)
        a = rng.uniform(-2 * math.pi, 2 * math.pi)
        R = _m(rot.axis_rotation(_t(k), math.cos(a), math.sin(a)))
        np.testing.assert_allclose(R, Rotation.from_rotvec(a * k).as_matrix(), atol=1e-14)


def test_rotation_log_inverts_rodrigues():
    rng = np.random.default_rng(19)
    for theta in (0.0, 1e-9, 0.3, 2.0, np.pi - 1e-7, np.pi):
        k = rng.normal(size=3)
        k /= np.linalg.norm(k)
        R = rot.axis_rotation(tuple(k), np.cos(theta), np.sin(theta))
        e = np.array(rot.rotation_log(R))
        Rs = np.reshape(R, (3, 3))
        assert abs(np.linalg.norm(e) - theta) < 1e-9
        if 0.0 < theta < np.pi:
            np.testing.assert_allclose(e, theta * k, atol=1e-9)
        # axis_rotation against the matrix exponential of S(theta k)
        S = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]]) * theta
        expm = np.eye(3) + S + S @ S / 2
        term = S @ S / 2
        for j in range(3, 30):
            term = term @ S / j
            expm += term
        np.testing.assert_allclose(Rs, expm, atol=1e-12)


def test_rotation_log_matches_scipy_also_near_pi():
    rotations = list(random_rotations(21, 300)) + _near_pi_rotations(22, 100)
    for R in rotations:
        e = np.array(rot.rotation_log(_t(R)))
        want = Rotation.from_matrix(R).as_rotvec()
        if np.linalg.norm(want) > math.pi - 1e-6:  # theta k and -theta k are the same rotation
            np.testing.assert_allclose(Rotation.from_rotvec(e).as_matrix(), R, atol=1e-12)
            assert np.linalg.norm(e) == pytest.approx(np.linalg.norm(want), abs=1e-9)
        else:
            np.testing.assert_allclose(e, want, atol=1e-10)


# --- RPY (B.1), (B.3), (B.4) ------------------------------------------------------------------


def test_rpy_to_rot_matches_scipy():
    rng = np.random.default_rng(23)
    for rpy in rng.uniform(-4.0, 4.0, size=(500, 3)):
        np.testing.assert_allclose(_m(rot.rpy_to_rot(_t(rpy))), rot_rpy(rpy), atol=1e-14)


def test_rpy_branch_0_matches_scipy():
    for R in random_rotations(2, 500):
        psi, theta, phi = rot.rot_to_rpy(_t(R), 0)
        phi_s, theta_s, psi_s = Rotation.from_matrix(R).as_euler("ZYX")
        np.testing.assert_allclose([psi, theta, phi], [psi_s, theta_s, phi_s], atol=1e-12)
        assert abs(theta) <= math.pi / 2


def test_rpy_both_branches_rebuild_the_rotation_also_at_gimbal_lock():
    rotations = list(random_rotations(3, 300)) + gimbal_rotations(4, 50)
    for R in rotations:
        r0 = rot.rot_to_rpy(_t(R), 0)
        r1 = rot.rot_to_rpy(_t(R), 1)
        np.testing.assert_allclose(rot_rpy(r0), R, atol=1e-9)
        np.testing.assert_allclose(rot_rpy(r1), R, atol=1e-9)
        assert abs(r0[1]) <= math.pi / 2 + 1e-12
        assert abs(r1[1]) >= math.pi / 2 - 1e-9  # theta in [pi/2, 3pi/2], wrapped
        assert all(-math.pi <= a <= math.pi for a in (*r0, *r1))


# --- quaternions (C.3), (C.5), (C.6), (C.7) ---------------------------------------------------


def test_rot_to_quat_matches_scipy_with_scalar_first_and_nonnegative():
    for R in random_rotations(12, 300):
        np.testing.assert_allclose(
            rot.rot_to_quat(_t(R)), _scalar_first(Rotation.from_matrix(R)), atol=1e-12
        )


def test_rot_to_quat_is_exact_at_and_near_rotations_by_pi():
    # Shepperd's method (docs/errata.md item 1): at delta = 0, Q and -Q are both delta >= 0
    for R in _near_pi_rotations(24, 400):
        Q = np.array(rot.rot_to_quat(_t(R)))
        want = _scalar_first(Rotation.from_matrix(R))
        assert Q[0] >= 0.0
        assert np.linalg.norm(Q) == pytest.approx(1.0, abs=1e-15)
        assert min(np.abs(Q - want).max(), np.abs(Q + want).max()) < 1e-12
        np.testing.assert_allclose(_m(rot.quat_to_rot(tuple(Q))), R, atol=1e-12)


def test_rot_to_quat_of_the_rotation_by_pi_about_1_minus1_0():
    # the case the printed (C.5) gets wrong with its signs taken as copysign (MuJoCo's model
    # had it): eps must be along (1, -1, 0), not (1, 1, 0)
    k = np.array([1.0, -1.0, 0.0]) / math.sqrt(2.0)
    R = 2.0 * np.outer(k, k) - np.eye(3)
    np.testing.assert_allclose(R, Rotation.from_rotvec(math.pi * k).as_matrix(), atol=1e-15)
    Q = np.array(rot.rot_to_quat(_t(R)))
    assert min(np.abs(Q - [0, *k]).max(), np.abs(Q + [0, *k]).max()) < 1e-15
    np.testing.assert_allclose(_m(rot.quat_to_rot(tuple(Q))), R, atol=1e-15)


def test_quat_to_rot_matches_scipy_and_normalises():
    rng = np.random.default_rng(25)
    for q in rng.normal(size=(300, 4)):
        want = Rotation.from_quat(np.roll(q, -1)).as_matrix()  # scipy: scalar last, normalised
        np.testing.assert_allclose(_m(rot.quat_to_rot(_t(q))), want, atol=1e-14)
    assert all(math.isnan(v) for v in rot.quat_to_rot((0.0, 0.0, 0.0, 0.0)))


def test_quat_multiply_is_the_product_of_the_rotations():
    Rs, R2s = random_rotations(26, 300), random_rotations(27, 300)
    for R1, R2 in zip(Rs, R2s, strict=True):
        Q12 = rot.quat_multiply(rot.rot_to_quat(_t(R1)), rot.rot_to_quat(_t(R2)))  # (C.7)
        want = Rotation.from_matrix(R1) * Rotation.from_matrix(R2)
        assert min(np.abs(np.array(Q12) - _scalar_first(want)).max(),
                   np.abs(np.array(Q12) + _scalar_first(want)).max()) < 1e-14  # fmt: skip
        np.testing.assert_allclose(_m(rot.quat_to_rot(Q12)), R1 @ R2, atol=1e-13)


def test_quaternion_error_is_2_delta_eps_of_Qd_Qinv_by_scipy():
    Rs, Rds = random_rotations(10, 300), random_rotations(11, 300)
    for R, R_d in zip(Rs, Rds, strict=True):
        x, y, z, w = (Rotation.from_matrix(R_d) * Rotation.from_matrix(R).inv()).as_quat()
        if w < 0:
            x, y, z, w = -x, -y, -z, -w
        e = rot.quaternion_error(_t(R), _t(R_d))
        np.testing.assert_allclose(e, [2 * w * x, 2 * w * y, 2 * w * z], atol=1e-12)
        # = sin(angle) axis of the rotation from R to R_d, in w
        rv = (Rotation.from_matrix(R_d) * Rotation.from_matrix(R).inv()).as_rotvec()
        angle = np.linalg.norm(rv)
        np.testing.assert_allclose(e, math.sin(angle) * rv / angle, atol=1e-9)


# --- the rotation angle, is_rotation -----------------------------------------------------------


def test_rotation_angle_matches_scipy():
    Rs, Rds = random_rotations(13, 300), random_rotations(14, 300)
    for R, R_d in zip(Rs, Rds, strict=True):
        want = (Rotation.from_matrix(R).inv() * Rotation.from_matrix(R_d)).magnitude()
        assert rot.rotation_angle(_t(R), _t(R_d)) == pytest.approx(want, abs=1e-12)
    assert rot.rotation_angle(_t(np.eye(3)), _t(np.eye(3))) == 0.0
    assert rot.rotation_angle(_t(np.eye(3)), _t(np.diag([1.0, -1.0, -1.0]))) == pytest.approx(
        math.pi
    )
    assert math.isnan(rot.rotation_angle((math.nan,) * 9, _t(np.eye(3))))


@pytest.mark.parametrize("angle", [1e-9, 1e-7, 1e-4, 3.0, math.pi - 1e-6])
def test_rotation_angle_is_exact_to_rounding_at_small_and_large_angles(angle):
    # acos((tr - 1) / 2) alone gives about 1e-8 of noise near 0; the sine keeps it exact
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    R = Rotation.from_rotvec([0.4, 0.1, -0.2]).as_matrix()
    R_d = R @ Rotation.from_rotvec(angle * axis).as_matrix()
    got = rot.rotation_angle(_t(R), _t(R_d))
    assert got == pytest.approx(angle, rel=1e-6, abs=1e-15)


def test_is_rotation():
    for R in list(random_rotations(28, 100)) + _near_pi_rotations(29, 20):
        assert rot.is_rotation(_t(R))
    assert not rot.is_rotation(_t(np.diag([1.0, 1.0, -1.0])))  # a reflection
    assert not rot.is_rotation(_t(2.0 * np.eye(3)))
    assert not rot.is_rotation(_t(np.eye(3) + 1e-6))
    assert not rot.is_rotation((math.nan,) * 9)


# --- the same kernels as Python ---------------------------------------------------------------


def test_every_rotation_kernel_runs_as_python_with_the_same_results():
    R, R_d = random_rotations(16, 2)
    R_g = _t(rot_rpy((0.3, math.pi / 2, -0.2)))  # gimbal lock: the other code path of rot_to_rpy
    R_pi = _t(_near_pi_rotations(30, 2)[-6])  # by pi about (1, -1, 0): Shepperd's other branch
    k = (0.6, 0.0, 0.8)
    calls = [
        ("R_wv", (0.7,)),
        ("heading", (_t(R),)),
        ("axis_rotation", (k, math.cos(0.4), math.sin(0.4))),
        ("rpy_to_rot", ((0.1, -0.2, 0.3),)),
        ("rot_to_rpy", (_t(R), 0)),
        ("rot_to_rpy", (_t(R), 1)),
        ("rot_to_rpy", (R_g, 0)),
        ("rot_to_rpy", (R_g, 1)),
        ("quat_to_rot", ((0.5, 0.5, -0.5, 0.5),)),
        ("rot_to_quat", (_t(R),)),
        ("rot_to_quat", (R_pi,)),
        ("quat_multiply", ((0.5, 0.5, -0.5, 0.5), (0.8, 0.0, 0.6, 0.0))),
        ("quaternion_error", (_t(R), _t(R_d))),
        ("rotation_log", (_t(R),)),
        ("rotation_log", (R_pi,)),
        ("rotation_angle", (_t(R), _t(R_d))),
        ("is_rotation", (_t(R),)),
    ]
    compiled = [_flat(getattr(rot, name)(*a)) for name, a in calls]
    with jit_disabled():
        for (name, a), want in zip(calls, compiled, strict=True):
            fn = getattr(rot, name)
            assert not isinstance(fn, CPUDispatcher), name
            np.testing.assert_allclose(_flat(fn(*a)), want, rtol=1e-12, atol=1e-15, err_msg=name)
    assert isinstance(rot.rot_to_quat, CPUDispatcher)
    assert set(rot.__all__) == {name for name, _ in calls}


def test_heading_is_the_inverse_of_d1_and_the_yaw_of_b3_plus_a_right_angle():
    """heading(R_wv(phi)) = phi (mod 2 pi); with roll and pitch, R = R_wv(phi) Ry Rx (the
    6-DOF vehicle's pose) gives phi back: scipy's yaw of (B.1) plus pi/2."""
    rng = np.random.default_rng(8)
    for phi in rng.uniform(-3.0 * math.pi, 3.0 * math.pi, 20):
        got = rot.heading(rot.R_wv(phi))
        assert math.isclose(math.remainder(got - phi, 2.0 * math.pi), 0.0, abs_tol=1e-12)
    for _ in range(20):
        phi, roll, pitch = rng.uniform(-math.pi, math.pi), *rng.uniform(-1.2, 1.2, 2)
        R = np.reshape(rot.R_wv(phi), (3, 3)) @ rot_rpy((0.0, roll, 0.0)) @ rot_rpy((pitch, 0, 0))
        got = rot.heading(_t(R))
        yaw = Rotation.from_matrix(R).as_euler("ZYX")[0]
        assert math.isclose(math.remainder(got - (yaw + math.pi / 2), 2.0 * math.pi), 0.0,
                            abs_tol=1e-12)  # fmt: skip
        assert math.isclose(math.remainder(got - phi, 2.0 * math.pi), 0.0, abs_tol=1e-12)
