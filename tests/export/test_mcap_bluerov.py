"""``uvms reproduce --suite bluerov --mcap``: each case's run.mcap, the 4-joint Alpha 5 on the
BlueROV2 in 6 DOF, read back with the mcap reader and compared with the case's signals.csv.

The vehicle's pose is written out here independently: ``R_wv = Rz(phi - pi/2) Ry(roll)
Rx(pitch)`` (phi the heading of D.1, uvms.signals), origin (veh_x, veh_y, veh_z); the tool tip
composed from the /tf chain (Pinocchio's kinematics of the Alpha 5's URDF) must be the run's
logged rigid tip.
"""

import csv
import json

import numpy as np
import pytest
from mcap_support import in_world, quat_matrix, read_mcap, tf_chain

from uvms.cli import main

TOL = 1e-9
JOINTS = ["arm_axis_e", "arm_axis_d", "arm_axis_c", "arm_axis_b"]


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    out = tmp_path_factory.mktemp("bluerov_mcap") / "o"
    argv = ["reproduce", "--suite", "bluerov", "--out", str(out), "--only", "hull-cleaning"]
    assert main([*argv, "--set", "duration_s=11.5", "--mcap"]) == 0
    folder = out / "hull-cleaning"
    with (folder / "signals.csv").open() as f:
        rows = list(csv.reader(f))
    data = np.array(rows[1:], dtype=float)
    s = {name: data[:, i] for i, name in enumerate(rows[0])}
    stamped, _ = read_mcap(folder / "run.mcap")
    messages = {topic: [m for _, m in got] for topic, got in stamped.items()}
    return out, s, messages


def test_the_files_are_in_the_manifest(case):
    out, _, _ = case
    files = json.loads((out / "manifest.json").read_text())["files"]
    assert "hull-cleaning/run.mcap" in files and "hull-cleaning/robot.urdf" in files
    urdf = (out / "hull-cleaning" / "robot.urdf").read_text()
    assert all(f'name="{j}"' in urdf for j in JOINTS)


def test_joint_states_are_the_alphas_four_joints(case):
    _, s, messages = case
    js = messages["/joint_states"]
    assert len(js) == s["t"].size
    assert all(list(m.name) == JOINTS for m in js)
    q = np.array([m.position for m in js])
    u = np.array([m.velocity for m in js])
    np.testing.assert_allclose(q, np.column_stack([s[f"q{i}"] for i in range(1, 5)]), atol=TOL)
    np.testing.assert_allclose(u, np.column_stack([s[f"u{i}"] for i in range(1, 5)]), atol=TOL)


def test_odometry_is_the_6dof_pose_and_body_velocity(case):
    _, s, messages = case
    odom = messages["/odom"]
    assert len(odom) == s["t"].size
    pos = np.array([[m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z]
                    for m in odom])  # fmt: skip
    np.testing.assert_allclose(pos, np.column_stack([s["veh_x"], s["veh_y"], s["veh_z"]]))
    assert np.ptp(s["veh_z"]) > 0.0 and np.max(np.abs(s["veh_z"] + 2.0)) < 0.5  # at 2 m depth
    for k, m in enumerate(odom):
        R = _rz(s["veh_yaw"][k] - np.pi / 2) @ _ry(s["veh_roll"][k]) @ _rx(s["veh_pitch"][k])
        np.testing.assert_allclose(quat_matrix(m.pose.pose.orientation), R, atol=TOL)
    lin = np.array([[m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z]
                    for m in odom])  # fmt: skip
    ang = np.array([[m.twist.twist.angular.x, m.twist.twist.angular.y, m.twist.twist.angular.z]
                    for m in odom])  # fmt: skip
    np.testing.assert_allclose(lin, np.column_stack([s["veh_u"], s["veh_v"], s["veh_w"]]))
    np.testing.assert_allclose(ang, np.column_stack([s["veh_p"], s["veh_q"], s["veh_r"]]))
    assert np.max(np.abs(s["veh_w"])) > 0.0 and np.max(np.abs(s["veh_p"])) > 0.0


def test_the_tf_chain_puts_the_tool_at_the_logged_rigid_tip(case):
    _, s, messages = case
    tfs = messages["/tf"]
    tip = np.array([in_world(tf_chain(m), "arm_tool_link")[:3, 3] for m in tfs])
    rigid = np.column_stack([s["ee_rigid_x"], s["ee_rigid_y"], s["ee_rigid_z"]])
    np.testing.assert_allclose(tip, rigid, rtol=0, atol=1e-9)
    # the wrench is in the wrist frame p, as logged: about 20 N pressed at the end
    w = messages["/wrench"][-1].wrench.force
    assert np.hypot(np.hypot(w.x, w.y), w.z) == pytest.approx(20.0, abs=1.0)
