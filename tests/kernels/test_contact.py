"""uvms.kernels.contact: the compliant tip's force is K times the penetration along the
normal (D.3), by the geometry of the plane and the cylinder; pushes; the wrist wrench."""

import math

import numpy as np
from scipy.spatial.transform import Rotation

from uvms.kernels import records
from uvms.kernels.contact import CYLINDER, NONE, PLANE, contact, push_force, wrench_wrist
from uvms.scenarios.schema import PushSpec

Z3 = (0.0, 0.0, 0.0)


def test_plane_force_is_k_delta_normal():
    n = np.array([0.0, 0.6, 0.8])
    pt = np.array([0.1, 0.2, 0.3])
    x = pt + np.array([0.05, 0.0, 0.0]) - 0.002 * n  # 2 mm inside
    delta, tip, f = contact(PLANE, tuple(pt), tuple(n), 0.0, Z3, 800.0, tuple(x))
    assert math.isclose(delta, 0.002, rel_tol=1e-9)
    np.testing.assert_allclose(f, 800.0 * 0.002 * n, rtol=1e-9)
    np.testing.assert_allclose(tip, x + 0.002 * n, atol=1e-15)  # on the plane
    assert abs(np.dot(np.array(tip) - pt, n)) < 1e-15
    outside = tuple(pt + 0.01 * n)
    assert contact(PLANE, tuple(pt), tuple(n), 0.0, Z3, 800.0, outside) == (0.0, outside, Z3)
    assert contact(NONE, tuple(pt), tuple(n), 0.0, Z3, 800.0, tuple(x))[0] == 0.0


def test_cylinder_force_is_radial():
    axis = np.array([0.0, 0.0, 1.0])
    c = np.array([1.0, 0.0, 0.0])
    R = 0.25
    x = c + np.array([0.0, R - 0.003, 0.4])
    delta, tip, f = contact(CYLINDER, tuple(c), tuple(axis), R, (1.0, 0, 0), 1000.0, tuple(x))
    assert math.isclose(delta, 0.003, rel_tol=1e-9)
    np.testing.assert_allclose(f, (0.0, 3.0, 0.0), atol=1e-12)
    np.testing.assert_allclose(tip, c + np.array([0.0, R, 0.4]), atol=1e-15)
    on_axis = tuple(c + np.array([0.0, 0.0, 0.1]))  # the fallback normal
    delta, _, f = contact(CYLINDER, tuple(c), tuple(axis), R, (1.0, 0, 0), 1000.0, on_axis)
    assert math.isclose(delta, R) and math.isclose(f[0], 1000.0 * R)


def test_push_rises_as_a_raised_cosine():
    pushes = records.array_of((PushSpec(1.0, 4.0, (10.0, 0.0, -2.0), 1.0),), PushSpec())
    assert push_force(pushes, 0.99) == (0.0, 0.0, 0.0)
    np.testing.assert_allclose(push_force(pushes, 1.5), (5.0, 0.0, -1.0), rtol=1e-12)
    np.testing.assert_allclose(push_force(pushes, 3.0), (10.0, 0.0, -2.0))
    np.testing.assert_allclose(push_force(pushes, 4.5), (5.0, 0.0, -1.0), rtol=1e-12)
    assert push_force(pushes, 5.0) == (0.0, 0.0, 0.0)


def test_wrist_wrench_is_the_force_and_its_moment_in_p():
    R = Rotation.from_euler("xyz", [0.3, -0.7, 1.1]).as_matrix()
    x_p, x_c, f_w = np.array([0.1, 0.2, 0.3]), np.array([0.0, 0.25, 0.1]), np.array([1, -2, 3.0])
    w = wrench_wrist(tuple(R.ravel()), tuple(x_p), tuple(x_c), tuple(f_w))
    np.testing.assert_allclose(w[:3], R.T @ f_w, rtol=1e-13)
    np.testing.assert_allclose(w[3:], R.T @ np.cross(x_c - x_p, f_w), rtol=1e-12, atol=1e-15)
