"""Tests of uvms.kernels.frames: the tangent frame of a normal and the control-frame choice.

(Named test_control_frame.py: tests/test_frames.py already holds the module name test_frames.)
References: orthonormality and handedness computed with NumPy, the defining properties of the
frame (z along the normal, x in the plane of z and the least-aligned world axis).
"""

import math

import numpy as np
from numba.core.registry import CPUDispatcher
from scipy.spatial.transform import Rotation

import uvms.kernels.frames as fr
from uvms.kernels.jit import jit_disabled


def _t(M) -> tuple:
    return tuple(float(v) for v in np.ravel(M))


def _M(R) -> np.ndarray:
    return np.array(R).reshape(3, 3)


def _normals(seed: int, n: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    out = [rng.normal(size=3) for _ in range(n)]
    out += [np.array(v, dtype=float) for v in np.eye(3)] + [-np.eye(3)[i] for i in range(3)]
    out += [np.array([1.0, 1.0, 1.0]), np.array([0.0, 1.0, -1.0]), np.array([2.0, 2.0, 0.0])]
    return out


def test_tangent_frame_is_a_proper_rotation_with_z_along_the_normal():
    for v in _normals(1, 500):
        R, ok = fr.tangent_frame(_t(v))
        assert ok
        R = _M(R)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)
        assert abs(np.linalg.det(R) - 1.0) < 1e-14  # right-handed
        np.testing.assert_allclose(R[:, 2], v / np.linalg.norm(v), atol=1e-15)


def test_tangent_frame_x_comes_from_the_least_aligned_world_axis():
    for v in _normals(2, 300):
        z = v / np.linalg.norm(v)
        k = int(np.argmin(np.abs(z)))  # the first on a tie
        e = np.eye(3)[k]
        R = _M(fr.tangent_frame(_t(v))[0])
        x = R[:, 0]
        assert abs(np.dot(x, np.cross(z, e))) < 1e-14  # x in the plane of z and e_k
        assert np.dot(x, e) > 0.0  # towards e_k
        # and the projection of e_k: x = (e - (e.z) z) / |...|
        p = e - np.dot(e, z) * z
        np.testing.assert_allclose(x, p / np.linalg.norm(p), atol=1e-15)


def test_tangent_frame_of_a_zero_or_non_finite_normal_is_reported():
    for v in ((0.0, 0.0, 0.0), (math.nan, 0.0, 1.0), (math.inf, 0.0, 0.0)):
        R, ok = fr.tangent_frame(v)
        assert not ok
        assert R == _t(np.eye(3))


def test_control_frame_choices():
    R_wp = _t(Rotation.random(random_state=3).as_matrix())
    R_last = _t(Rotation.random(random_state=4).as_matrix())
    none = (0.0, 0.0, 0.0)
    # wrist and world: the state passes through unchanged
    assert fr.control_frame(fr.FRAME_WRIST, R_wp, (0.0, 0.0, 1.0), True, R_last, True) == (
        R_wp, R_last, True,
    )  # fmt: skip
    assert fr.control_frame(fr.FRAME_WORLD, R_wp, (0.0, 0.0, 1.0), True, R_last, False) == (
        _t(np.eye(3)), R_last, False,
    )  # fmt: skip
    # surface with a normal: z_r presses into the surface, along -normal; the frame is kept
    n = np.array([0.3, -0.2, 0.9])
    R_wr, last, has = fr.control_frame(fr.FRAME_SURFACE, R_wp, _t(n), True, R_last, False)
    np.testing.assert_allclose(_M(R_wr)[:, 2], -n / np.linalg.norm(n), atol=1e-15)
    assert last == R_wr and has
    # then no normal: the last frame stays (not the wrist's)
    R_wr2, last2, has2 = fr.control_frame(fr.FRAME_SURFACE, R_wp, none, False, last, has)
    assert R_wr2 == R_wr and last2 == R_wr and has2
    # a zero normal counts as none
    assert fr.control_frame(fr.FRAME_SURFACE, R_wp, none, True, last, has)[0] == R_wr
    # no normal and no last frame (a fresh state): the wrist frame, and still no last frame
    R_wr3, _, has3 = fr.control_frame(fr.FRAME_SURFACE, R_wp, none, False, R_last, False)
    assert R_wr3 == R_wp and not has3


def test_frame_kernels_run_as_python_with_the_same_results():
    R_wp = _t(Rotation.random(random_state=5).as_matrix())
    args = {
        "tangent_frame": ((0.2, -0.5, 0.7),),
        "control_frame": (fr.FRAME_SURFACE, R_wp, (0.2, -0.5, 0.7), True, R_wp, False),
    }
    compiled = {name: getattr(fr, name)(*a) for name, a in args.items()}
    with jit_disabled():
        for name, a in args.items():
            fn = getattr(fr, name)
            assert not isinstance(fn, CPUDispatcher), name
            got = fn(*a)
            assert np.allclose(np.hstack([np.ravel(x) for x in got]).astype(float),
                               np.hstack([np.ravel(x) for x in compiled[name]]).astype(float),
                               rtol=1e-14, atol=1e-15), name  # fmt: skip
