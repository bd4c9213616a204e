"""The replay of a URDF arm and of a 6-DOF vehicle pose.

References: the elbow arm's link frames as a product of its URDF's joint transforms written out
here (independent of Pinocchio and of the chain kernel), the chain kernel's poses and joint
axes, Pinocchio's own visual geometry model, and the 6-DOF RPY pose of uvms.vehicles.rov6.
"""

import base64
import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import umsgpack

from uvms.arms import from_urdf, zebra_zero
from uvms.arms.chain_params import chain_params
from uvms.frames import T_wv, zenom_mounting
from uvms.kernels import chain
from uvms.spatial import make_transform, quat_to_rot, rot_x, rot_y, rot_z
from uvms.vehicles.rov6 import kinematic_jacobian
from uvms.viz import write_replay
from uvms.viz.scene import BODIES, arm_bodies, arm_frames, replay_frames, vehicle_pose
from uvms.viz.urdf_view import BASE_BODY, arm_layout

ELBOW_LINKS = {"base_link": "base_link", "tip_link": "tool_link", "wrist_link": "wrist_link"}
MOUNT = zenom_mounting()
DATA = re.compile(r'<script type="application/json" id="uvms-replay-data">(.*?)</script>', re.S)


ELBOW = Path(__file__).parent.parent / "data" / "elbow6.urdf"


@pytest.fixture(scope="module")
def elbow():
    return from_urdf(ELBOW, **ELBOW_LINKS)


def _T(R=None, p=(0.0, 0.0, 0.0)):
    return make_transform(np.eye(3) if R is None else R, np.asarray(p, dtype=float))


def elbow_links_by_hand(q):
    """Every link frame of tests/data/elbow6.urdf in base_link, from its joints' text."""
    F = {"base_link": np.eye(4)}
    F["l1"] = F["base_link"] @ _T(rot_z(q[0]))
    F["l2"] = F["l1"] @ _T(p=(0, 0, 0.1)) @ _T(rot_y(q[1]))
    F["l3"] = F["l2"] @ _T(p=(0.3, 0, 0)) @ _T(rot_y(q[2]))
    F["l4"] = F["l3"] @ _T(p=(0.25, 0, 0)) @ _T(rot_x(q[3]))
    F["l5"] = F["l4"] @ _T(rot_y(q[4]))
    F["l6"] = F["l5"] @ _T(rot_x(q[5]))
    F["wrist_link"] = F["l6"]
    F["tool_link"] = F["wrist_link"] @ _T(rot_y(np.pi / 2), (0.12, 0, 0))
    return F


def _drawn_links(arm, layout, q):
    bodies = arm_frames(arm, q, layout)
    return {
        link: (np.eye(4) if body == BASE_BODY else bodies[body]) @ T_body_link
        for link, (body, T_body_link) in layout.links.items()
    }


def test_drawn_link_frames_are_the_forward_kinematics(elbow):
    """Each URDF link drawn at body frame x constant placement equals the product of the
    URDF's joint transforms (1e-9); the bodies' axes and the tool and wrist equal the chain
    kernel's (Eq. 2.10, 2.16)."""
    layout = arm_layout(elbow)
    assert layout.bodies == tuple(f"links/l{j}" for j in range(1, 7))
    assert set(layout.links) == {"base_link", *(f"l{j}" for j in range(1, 7)), "wrist_link",
                                 "tool_link"}  # fmt: skip
    cp = chain_params(elbow)
    axes = [(0, 0, 1), (0, 1, 0), (0, 1, 0), (1, 0, 0), (0, 1, 0), (1, 0, 0)]
    rng = np.random.default_rng(11)
    J_p, J_e = np.zeros((6, 6)), np.zeros((6, 6))
    for _ in range(40):
        q = rng.uniform(elbow.q_min, elbow.q_max)
        drawn = _drawn_links(elbow, layout, q)
        expected = elbow_links_by_hand(q)
        for link, T in expected.items():
            np.testing.assert_allclose(drawn[link], T, rtol=0, atol=1e-9, err_msg=link)
        frames = arm_frames(elbow, q, layout)
        R_bp, x_p, R_be, x_e = chain.chain_jacobian(q, *cp.kernel_args(), J_p, J_e)
        np.testing.assert_allclose(frames["tool"][:3, :3].ravel(), R_be, atol=1e-9)
        np.testing.assert_allclose(frames["tool"][:3, 3], x_e, atol=1e-9)
        np.testing.assert_allclose(frames["wrist"][:3, :3].ravel(), R_bp, atol=1e-9)
        np.testing.assert_allclose(frames["wrist"][:3, 3], x_p, atol=1e-9)
        for j, body in enumerate(layout.bodies):
            T = frames[body]
            z = T[:3, :3] @ axes[j]  # the joint's axis, the kernel's Jacobian column
            np.testing.assert_allclose(J_e[3:, j], z, atol=1e-9)
            np.testing.assert_allclose(J_e[:3, j], np.cross(z, x_e - T[:3, 3]), atol=1e-9)


def test_elbow_is_drawn_as_capsules_between_its_joint_origins(elbow):
    """No visuals in elbow6.urdf: capsules of 0.1, 0.3, 0.25 and 0.12 m from each link's
    origin to the next joint's, with a ball at every moved link's origin."""
    layout = arm_layout(elbow)
    caps = [(s.link, s) for b in layout.shapes for s in layout.shapes[b] if s.kind == "capsule"]
    assert sorted((link, round(s.size[1], 12)) for link, s in caps) == [
        ("l1", 0.1), ("l2", 0.3), ("l3", 0.25), ("wrist_link", 0.12)
    ]  # fmt: skip
    q = np.array([0.3, -0.4, 0.9, 0.2, -0.7, 1.1])
    frames = arm_frames(elbow, q, layout)
    hand = elbow_links_by_hand(q)
    for link, s in caps:
        body = layout.links[link][0]
        T = frames[body] @ s.T_bs
        ends = [T[:3, 3] - T[:3, 2] * s.size[1] / 2, T[:3, 3] + T[:3, 2] * s.size[1] / 2]
        np.testing.assert_allclose(ends[0], hand[link][:3, 3], atol=1e-12)
        child = {"l1": "l2", "l2": "l3", "l3": "l4", "wrist_link": "tool_link"}[link]
        np.testing.assert_allclose(ends[1], hand[child][:3, 3], atol=1e-12)
    balls = {s.link for b in layout.shapes for s in layout.shapes[b] if s.kind == "sphere"}
    assert {f"l{j}" for j in range(1, 7)} <= balls


def _page(result, path, **kw):
    text = write_replay(result, path, **kw).read_text(encoding="utf-8")
    data = json.loads(DATA.search(text).group(1))
    return text, data, [umsgpack.unpackb(base64.b64decode(c)) for c in data["commands"]]


def _tracks(commands, node):
    (anim,) = [c for c in commands if c["type"] == "set_animation"]
    (clip,) = [a["clip"] for a in anim["animations"] if a["path"] == f"/uvms/{node}"]
    return {t["name"]: t["keys"] for t in clip["tracks"]}


def test_a_urdf_runs_replay_draws_that_arm(elbow_run, elbow, tmp_path):
    """``[arm] urdf`` in the scenario: the page draws the elbow's links (not the Zebra-Zero's)
    and each link body's keys are T_wv T_vb T_bl(q) of the row shown."""
    _, data, commands = _page(elbow_run, tmp_path / "replay.html")
    objects = {c["path"] for c in commands if c["type"] == "set_object"}
    for j in range(1, 7):
        assert any(p.startswith(f"/uvms/links/l{j}/") for p in objects), j
    for zebra in ("link1", "upper_arm", "forearm"):
        assert not any(p.startswith(f"/uvms/{zebra}/") for p in objects)
    for j in (2, 5):
        pos, quat = (_tracks(commands, f"links/l{j}")[k] for k in (".position", ".quaternion"))
        assert len(pos) == len(data["t"]) > 20
        for kp, kq, t in zip(pos, quat, data["t"], strict=True):
            i = elbow_run.at(t)
            q = np.array([elbow_run[f"q{m}"][i] for m in range(1, 7)])
            eta = [elbow_run[c][i] for c in ("veh_x", "veh_y", "veh_yaw")]
            T = T_wv(eta) @ MOUNT.T_vb @ elbow_links_by_hand(q)[f"l{j}"]
            np.testing.assert_allclose(kp["value"], T[:3, 3], atol=1e-6)
            x, y, z, w = kq["value"]
            np.testing.assert_allclose(quat_to_rot([w, x, y, z]), T[:3, :3], atol=1e-6)
    # the scenario's arm, named by [arm] urdf, is what the page drew without being told
    fr = replay_frames(elbow_run, elbow, MOUNT)
    assert set(fr.poses) == set(arm_bodies(elbow))
    tip = fr.poses["tool"][:, :3, 3]
    rigid = elbow_run.columns("ee_rigid_x", "ee_rigid_y", "ee_rigid_z")[fr.rows]
    np.testing.assert_allclose(tip, rigid, atol=1e-9)


def test_zebra_zero_page_has_no_urdf_links(short_run, tmp_path):
    _, _, commands = _page(short_run, tmp_path / "z.html")
    objects = {c["path"] for c in commands if c["type"] == "set_object"}
    assert not any(p.startswith("/uvms/links/") for p in objects)
    for body in BODIES:
        assert any(p.startswith(f"/uvms/{body}/") for p in objects), body


def _with_columns(result, **cols):
    """result with the columns cols set (every run logs veh_z, veh_roll, veh_pitch: 0 for a
    planar vehicle), added where it has none."""
    names = list(result.names)
    data = result.data.copy()
    for name, v in cols.items():
        if name in names:
            data[:, names.index(name)] = v
        else:
            names.append(name)
            data = np.column_stack([data, v])
    return dataclasses.replace(result, data=data, names=tuple(names))


def test_vehicle_pose_is_the_6dof_rpy_pose():
    """R_wv = Rz(yaw - pi/2) Ry(roll) Rx(pitch): rov6's (B.1) pose with phi = yaw - pi/2;
    roll turns about the front y_v (starboard side down), pitch about x_v (nose up)."""
    rng = np.random.default_rng(5)
    for _ in range(30):
        x, y, z, yaw, roll, pitch = rng.uniform(-1.2, 1.2, 6)
        T = vehicle_pose([x, y, yaw, z, roll, pitch])
        J = kinematic_jacobian([x, y, z, pitch, roll, yaw - np.pi / 2])
        np.testing.assert_allclose(T[:3, :3], J[:3, :3], atol=1e-12)
        np.testing.assert_allclose(T[:3, 3], [x, y, z], atol=1e-15)
        np.testing.assert_allclose(vehicle_pose([x, y, yaw, 0, 0, 0]), T_wv([x, y, yaw]),
                                   atol=1e-15)  # fmt: skip
    yaw = 0.4
    front = T_wv([0, 0, yaw])[:3, 1]
    nose_up = vehicle_pose([0, 0, yaw, 0, 0, 0.3])
    assert nose_up[:3, 1] @ [0, 0, 1] == pytest.approx(np.sin(0.3))
    assert nose_up[:3, 0] @ [0, 0, 1] == pytest.approx(0.0, abs=1e-15)
    rolled = vehicle_pose([0, 0, yaw, 0, 0.2, 0])
    np.testing.assert_allclose(rolled[:3, 1], front, atol=1e-15)
    assert rolled[:3, 0] @ [0, 0, 1] == pytest.approx(-np.sin(0.2))


@pytest.mark.parametrize("which", ["zebra", "urdf"])
def test_logged_roll_pitch_and_z_move_the_vehicle_and_the_arm(which, short_run, elbow_run,
                                                              elbow, tmp_path):  # fmt: skip
    """Signals with veh_z, veh_roll, veh_pitch: the vehicle and the tool are drawn at
    T_wv(x, y, z, yaw, roll, pitch) T_vb T_be(q), also in the page's keys; without them at z,
    roll, pitch = 0."""
    result, arm = (short_run, zebra_zero()) if which == "zebra" else (elbow_run, elbow)
    n = result.t.size
    ramp = np.linspace(0.0, 1.0, n)
    moved = _with_columns(result, veh_z=-0.3 * ramp, veh_roll=0.25 * ramp,
                          veh_pitch=-0.15 * ramp)  # fmt: skip
    flat, fr = replay_frames(result, arm, MOUNT), replay_frames(moved, arm, MOUNT)
    np.testing.assert_array_equal(fr.rows, flat.rows)
    for k, i in enumerate(fr.rows):
        q = np.array([result[f"q{j}"][i] for j in range(1, 7)])
        x, y, yaw = (result[c][i] for c in ("veh_x", "veh_y", "veh_yaw"))
        R = rot_z(yaw - np.pi / 2) @ rot_y(0.25 * ramp[i]) @ rot_x(-0.15 * ramp[i])
        T_v = make_transform(R, (x, y, -0.3 * ramp[i]))
        np.testing.assert_allclose(fr.poses["vehicle"][k], T_v, atol=1e-12)
        np.testing.assert_allclose(fr.poses["tool"][k], T_v @ MOUNT.T_vb @ arm.fk(q), atol=1e-12)
        np.testing.assert_allclose(flat.poses["vehicle"][k], T_wv([x, y, yaw]), atol=1e-15)
    last = fr.poses["vehicle"][-1]
    assert last[2, 3] == pytest.approx(-0.3 * ramp[fr.rows[-1]])
    assert last[:3, 0] @ [0, 0, 1] < -0.2  # rolled: the starboard side down
    _, data, commands = _page(moved, tmp_path / "moved.html", arm=arm)
    veh = _tracks(commands, "vehicle")
    x, y, z, w = veh[".quaternion"][-1]["value"]
    np.testing.assert_allclose(quat_to_rot([w, x, y, z]), last[:3, :3], atol=1e-6)
    np.testing.assert_allclose(veh[".position"][-1]["value"], last[:3, 3], atol=1e-6)
    (path,) = [c for c in commands if c["path"] == "/uvms/paths/vehicle"]
    ext = path["object"]["geometries"][0]["data"]["attributes"]["position"]["array"]
    xyz = np.frombuffer(ext.data, dtype=np.float32).reshape(-1, 3)
    assert xyz[:, 2].min() == pytest.approx(-0.3 * ramp[-1], abs=1e-3)  # the path goes down


PRIMITIVES = """<?xml version="1.0"?>
<robot name="shapes">
  <material name="red"><color rgba="1 0 0 1"/></material>
  <link name="base">
    <visual><origin xyz="0 0 -0.02"/><geometry><box size="0.2 0.1 0.04"/></geometry></visual>
  </link>
  <joint name="a" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.05" rpy="0.1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <link name="upper">
    <visual>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.3"/></geometry>
      <material name="red"/>
    </visual>
  </link>
  <joint name="b" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.3 0 0" rpy="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <link name="fore">
    <visual>
      <origin xyz="0.1 0.01 0" rpy="0.3 -0.2 0.5"/>
      <geometry><box size="0.2 0.04 0.05"/></geometry>
      <material name="inline"><color rgba="0 0.5 1 0.5"/></material>
    </visual>
    <visual><origin xyz="0.2 0 0"/><geometry><sphere radius="0.025"/></geometry></visual>
  </link>
  <joint name="c" type="fixed">
    <parent link="fore"/><child link="tip"/><origin xyz="0.22 0 0"/>
  </joint>
  <link name="tip"/>
</robot>
"""


def _shape_poses(arm, q):
    layout = arm_layout(arm)
    frames = arm_frames(arm, q, layout)
    out = []
    for body, shapes in layout.shapes.items():
        T_b = np.eye(4) if body == BASE_BODY else frames[body]
        out += [(s, T_b @ s.T_bs) for s in shapes]
    return out


def test_primitive_visuals_are_pinocchios_visual_geometry(tmp_path):
    """Boxes, cylinders and spheres where Pinocchio's own URDF visual model puts them, with
    its sizes, at any q; the material colours."""
    path = tmp_path / "shapes.urdf"
    path.write_text(PRIMITIVES)
    arm = from_urdf(path, base_link="base", tip_link="tip")
    model = pin.buildModelFromUrdf(str(path))
    geom = pin.buildGeomFromUrdf(model, str(path), pin.GeometryType.VISUAL)
    rng = np.random.default_rng(2)
    for _ in range(10):
        q = rng.uniform(arm.q_min, arm.q_max)
        data, gdata = model.createData(), geom.createData()
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        pin.updateGeometryPlacements(model, data, geom, gdata)
        bMo = np.linalg.inv(data.oMf[model.getFrameId("base")].homogeneous)
        drawn = [(s, T) for s, T in _shape_poses(arm, q) if s.kind != "capsule"]
        assert len(drawn) == len(geom.geometryObjects) == 4
        for k, obj in enumerate(geom.geometryObjects):
            s, T = drawn[k]
            assert s.link == model.frames[obj.parentFrame].name
            np.testing.assert_allclose(T, bMo @ gdata.oMg[k].homogeneous, atol=1e-12)
            shape = obj.geometry
            if s.kind == "box":
                np.testing.assert_allclose(s.size, 2 * np.asarray(shape.halfSide), atol=1e-15)
            elif s.kind == "cylinder":
                assert s.size == pytest.approx((shape.radius, 2 * shape.halfLength))
            else:
                assert s.size == pytest.approx((shape.radius,))
    colors = {s.link + s.kind: (s.color, s.opacity) for s, _ in _shape_poses(arm, np.zeros(2))}
    assert colors["uppercylinder"] == (0xFF0000, 1.0)
    assert colors["forebox"] == (0x0080FF, 0.5)


def test_a_mesh_whose_file_is_absent_falls_back_to_capsules(tmp_path):
    """The forearm's visual a mesh in a file that does not exist: drawn as a capsule to the
    next joint, the page is written; the other links keep their primitives."""
    text = PRIMITIVES.replace(
        '<geometry><box size="0.2 0.04 0.05"/></geometry>',
        '<geometry><mesh filename="package://absent/fore.stl"/></geometry>',
    ).replace('<visual><origin xyz="0.2 0 0"/><geometry><sphere radius="0.025"/></geometry>'
              "</visual>", "")  # fmt: skip
    path = tmp_path / "mesh.urdf"
    path.write_text(text)
    arm = from_urdf(path, base_link="base", tip_link="tip")
    kinds = {(s.link, s.kind) for s, _ in _shape_poses(arm, np.zeros(2))}
    assert ("fore", "capsule") in kinds and ("fore", "box") not in kinds
    assert {("base", "box"), ("upper", "cylinder")} <= kinds
    ((s, T),) = [(s, T) for s, T in _shape_poses(arm, np.array([0.4, -0.3])) if s.kind ==
                 "capsule"]  # fmt: skip
    assert s.size[1] == pytest.approx(0.22)
    tip = arm.fk(np.array([0.4, -0.3]))
    np.testing.assert_allclose(T[:3, 3] + T[:3, 2] * 0.11, tip[:3, 3], atol=1e-12)


def test_arms_the_replay_cannot_draw_are_refused(short_run, elbow_run, tmp_path):
    with pytest.raises(ValueError, match="arm"):
        replay_frames(short_run, object(), MOUNT)
    five = np.delete(elbow_run.data, elbow_run.names.index("q6"), axis=1)
    names = tuple(n for n in elbow_run.names if n != "q6")
    with pytest.raises(ValueError, match="result: no signal q6"):
        write_replay(dataclasses.replace(elbow_run, data=five, names=names), tmp_path / "x.html")
    assert not (tmp_path / "x.html").exists()


TETRA_STL = """solid tetra
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0 0.05 0
  vertex 0.05 0 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex 0 0 0
  vertex 0.05 0 0
  vertex 0 0 0.05
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 0
  vertex 0 0 0.05
  vertex 0 0.05 0
 endloop
endfacet
facet normal 0.577 0.577 0.577
 outer loop
  vertex 0.05 0 0
  vertex 0 0.05 0
  vertex 0 0 0.05
 endloop
endfacet
endsolid tetra
"""


def mesh_arm(folder):
    """PRIMITIVES with the forearm's box a mesh in ``folder/shapes/meshes/fore.stl`` (named
    ``package://shapes/...``, the URDF in ``folder/shapes/urdf``), scaled 2, 1, 1."""
    (folder / "shapes" / "meshes").mkdir(parents=True)
    (folder / "shapes" / "urdf").mkdir()
    (folder / "shapes" / "meshes" / "fore.stl").write_text(TETRA_STL)
    path = folder / "shapes" / "urdf" / "mesh.urdf"
    path.write_text(PRIMITIVES.replace(
        '<geometry><box size="0.2 0.04 0.05"/></geometry>',
        '<geometry><mesh filename="package://shapes/meshes/fore.stl" scale="2 1 1"/></geometry>',
    ))  # fmt: skip
    return from_urdf(path, base_link="base", tip_link="tip")


def test_a_mesh_file_that_exists_is_embedded_at_its_visual_origin(short_run, tmp_path):
    arm = mesh_arm(tmp_path)
    q = np.array([0.5, -0.2])
    (mesh,) = [(s, T) for s, T in _shape_poses(arm, q) if s.kind == "mesh"]
    s, T = mesh
    assert s.link == "fore" and s.size == (2.0, 1.0, 1.0)
    fore = link_frames_by_pinocchio(arm, q)["fore"]
    expected = fore @ make_transform(rpy(0.3, -0.2, 0.5), (0.1, 0.01, 0.0))
    np.testing.assert_allclose(T, expected, atol=1e-12)
    _, _, commands = _page(short_run, tmp_path / "mesh.html", arm=arm)
    (cmd,) = [c for c in commands if c["type"] == "set_object" and "fore_0" in c["path"]]
    (geometry,) = cmd["object"]["geometries"]
    assert geometry["format"] == "stl"
    assert bytes(geometry["data"].data) == TETRA_STL.encode()
    (tf,) = [c for c in commands if c["type"] == "set_transform" and c["path"] == cmd["path"]]
    M = np.array(tf["matrix"]).reshape(4, 4).T  # three.js: column-major
    np.testing.assert_allclose(M[:3, :3], s.T_bs[:3, :3] @ np.diag([2.0, 1.0, 1.0]), atol=1e-6)


def rpy(r, p, y):
    return rot_z(y) @ rot_y(p) @ rot_x(r)  # URDF's fixed-axis roll, pitch, yaw


def link_frames_by_pinocchio(arm, q):
    from uvms.viz.urdf_view import link_frames

    return link_frames(arm, q)
