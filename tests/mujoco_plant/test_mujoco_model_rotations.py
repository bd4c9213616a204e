"""The MuJoCo model's rotations: each body's ``quat`` in the MJCF is (C.5) by Shepperd's method
(docs/errata.md item 1), so the model is right also at the rotations by pi where the printed
(C.5) loses the signs; URDF rpy is (B.1).

Independent references: scipy's ``Rotation.from_matrix(R).as_quat()`` and MuJoCo's own
reading of the quaternion (the body's ``xmat`` after ``mj_forward``).
"""

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from uvms.arms.select import arm_of_scenario
from uvms.frames import zenom_mounting
from uvms.mujoco.model import _quat, build_model
from uvms.scenarios import load_scenario
from uvms.sim.params import build_params

try:  # imported at collection: its first import starts a process (a test must not)
    import mujoco
except ImportError:  # the model's text is tested all the same; MuJoCo's reading of it is not
    mujoco = None

needs_mujoco = pytest.mark.skipif(mujoco is None, reason="needs the mujoco package")


def _parse(text: str) -> np.ndarray:
    return np.array([float(v) for v in text.split()])


def _rotations() -> list[np.ndarray]:
    """Random rotations, rotations within 1e-12..1e-3 rad of pi and by pi exactly, and the rotation
    by pi about (1, -1, 0)/sqrt(2)."""
    rng = np.random.default_rng(2003)
    out = list(Rotation.random(300, random_state=rng).as_matrix())
    axes = rng.normal(size=(100, 3))
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    offsets = np.concatenate((np.zeros(20), 10.0 ** rng.uniform(-12, -3, size=80)))
    out += [Rotation.from_rotvec((math.pi - d) * k).as_matrix() for k, d in zip(axes, offsets,
                                                                              strict=True)]
    for k in [(1, -1, 0), (1, 1, 0), (0, 1, -1), (-1, 0, 1), (1, 0, 0), (0, 1, 0), (0, 0, 1)]:
        k = np.array(k, float) / np.linalg.norm(k)
        out.append(2.0 * np.outer(k, k) - np.eye(3))
    return out


def test_quat_of_the_rotation_by_pi_about_1_minus1_0():
    k = np.array([1.0, -1.0, 0.0]) / math.sqrt(2.0)
    R = 2.0 * np.outer(k, k) - np.eye(3)  # Rot(k, pi) = [[0, -1, 0], [-1, 0, 0], [0, 0, -1]]
    q = _parse(_quat(R))
    # the printed (C.5) with sign(0) taken as +1 gives (0, 0.7071, 0.7071, 0): a rotation about
    # (1, 1, 0), whose matrix is [[0, 1, 0], [1, 0, 0], [0, 0, -1]]
    assert min(np.abs(q - [0, *k]).max(), np.abs(q + [0, *k]).max()) < 1e-15
    x, y, z, w = Rotation.from_matrix(R).as_quat()
    assert min(np.abs(q - [w, x, y, z]).max(), np.abs(q + [w, x, y, z]).max()) < 1e-15


def test_quat_matches_scipy_over_random_rotations_and_near_pi():
    for R in _rotations():
        q = _parse(_quat(R))
        x, y, z, w = Rotation.from_matrix(R).as_quat()
        want = np.array([w, x, y, z])
        assert q[0] >= 0.0
        # q and -q are the same rotation (both have delta = 0 at pi)
        assert min(np.abs(q - want).max(), np.abs(q + want).max()) < 1e-12, R


@needs_mujoco
def test_mujoco_reads_the_quats_back_as_the_rotations():
    rotations = _rotations()
    bodies = "".join(
        f'<body name="b{i}" quat="{_quat(R)}"><geom size="0.01" mass="1"/></body>'
        for i, R in enumerate(rotations)
    )
    model = mujoco.MjModel.from_xml_string(f"<mujoco><worldbody>{bodies}</worldbody></mujoco>")
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for i, R in enumerate(rotations):
        np.testing.assert_allclose(data.xmat[i + 1].reshape(3, 3), R, atol=1e-12, err_msg=str(i))


@needs_mujoco
def test_the_zebra_zero_model_has_the_urdf_link_rotations():
    """Each link body of the model is turned by its joint origin's URDF rpy (fixed axes x, y,
    z: scipy's extrinsic "xyz"), read from the URDF file here, as MuJoCo reads the quat."""
    s = load_scenario("line-contact")
    k = build_params(s, arm_of_scenario(s), zenom_mounting())
    xml, info = build_model(s, k.p.d, zenom_mounting())
    model = mujoco.MjModel.from_xml_string(xml)
    root = ET.parse(info.chain.path).getroot()
    checked = 0
    for el in root.findall("joint"):
        child = el.find("child").get("link")
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, child)
        if bid < 0:
            continue  # not on the chain base -> tip
        o = el.find("origin")
        rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, model.body_quat[bid])
        want = Rotation.from_euler("xyz", rpy).as_matrix()
        np.testing.assert_allclose(R.reshape(3, 3), want, atol=1e-12, err_msg=child)
        checked += 1
    assert checked >= 6
