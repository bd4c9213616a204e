"""The scene a replay draws: link frames, tool, force and surface against the kinematics."""

import dataclasses

import numpy as np
import pytest

from uvms.arms import zebra_zero
from uvms.frames import T_wv, pose_in_world, zenom_mounting
from uvms.scenarios.schema import SurfaceSpec
from uvms.sim.result import Result
from uvms.viz.scene import (
    BODIES,
    arm_frames,
    frame_rows,
    replay_frames,
    rotation_y_to,
    surface_view,
)

ARM = zebra_zero()
MOUNT = zenom_mounting()


def _random_q(rng):
    return rng.uniform(ARM.q_min, ARM.q_max)


def test_link_frames_agree_with_the_closed_form_kinematics():
    """Frames 1-3 against link_origins, fk_wrist and the Jacobian's joint axes (D.3, D.7)."""
    rng = np.random.default_rng(7)
    L1, L2 = ARM.params.L1, ARM.params.L2
    for _ in range(50):
        q = _random_q(rng)
        F = arm_frames(ARM, q)
        shoulder, elbow, wrist, tip = ARM.link_origins(q)
        axes = ARM.jacobian(q, point="wrist")[3:]
        np.testing.assert_allclose(F["link1"][:3, 3], shoulder, atol=1e-12)
        np.testing.assert_allclose(F["upper_arm"][:3, 3], elbow, atol=1e-12)
        np.testing.assert_allclose(F["forearm"][:3, 3], wrist, atol=1e-12)
        # the drawn links end where the previous frame starts
        np.testing.assert_allclose((F["upper_arm"] @ [-L1, 0, 0, 1])[:3], shoulder, atol=1e-12)
        np.testing.assert_allclose((F["forearm"] @ [-L2, 0, 0, 1])[:3], elbow, atol=1e-12)
        # joint 2 turns about z1, joint 3 about z2, joint 4 about x3
        np.testing.assert_allclose(F["link1"][:3, 2], axes[:, 1], atol=1e-12)
        np.testing.assert_allclose(F["upper_arm"][:3, 2], axes[:, 2], atol=1e-12)
        np.testing.assert_allclose(F["forearm"][:3, 0], axes[:, 3], atol=1e-12)
        np.testing.assert_allclose(F["wrist"], ARM.fk_wrist(q), atol=1e-12)
        np.testing.assert_allclose(F["tool"][:3, 3], tip, atol=1e-12)
        for T in F.values():
            R = T[:3, :3]
            np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)


def test_drawn_bodies_sit_at_the_logged_pose(short_run):
    """Each frame's tool is T_wv(eta) T_vb fk(q) at that row's logged q and vehicle pose."""
    fr = replay_frames(short_run, ARM, MOUNT, fps=25.0)
    assert set(fr.poses) == set(BODIES)
    assert fr.rows.size == pytest.approx(2.0 * 25 + 1, abs=1)
    # each frame is the 7 ms row nearest its instant k / 25 s (the last may be the final row)
    k = np.arange(fr.t.size - 1)
    assert np.all(np.abs(fr.t[:-1] - (fr.t[0] + k * 0.04)) <= 0.0035 + 1e-9)
    assert fr.rows[-1] == short_run.t.size - 1
    for k, i in enumerate(fr.rows):
        q = np.array([short_run[f"q{j}"][i] for j in range(1, 7)])
        eta = np.array([short_run["veh_x"][i], short_run["veh_y"][i], short_run["veh_yaw"][i]])
        np.testing.assert_allclose(fr.poses["tool"][k], pose_in_world(ARM.fk(q), eta, MOUNT))
        np.testing.assert_allclose(fr.poses["wrist"][k], pose_in_world(ARM.fk_wrist(q), eta, MOUNT))
        np.testing.assert_allclose(fr.poses["vehicle"][k], T_wv(eta))
        R_wp = fr.poses["wrist"][k][:3, :3]
        f_p = [short_run[f"force_{c}"][i] for c in "xyz"]
        np.testing.assert_allclose(fr.force_w[k], R_wp @ f_p, atol=1e-12)
    # the rigid tool point is the logged undeformed tool point
    rigid = short_run.columns("ee_rigid_x", "ee_rigid_y", "ee_rigid_z")[fr.rows]
    np.testing.assert_allclose(fr.poses["tool"][:, :3, 3], rigid, atol=1e-9)


def test_force_on_the_tool_points_out_of_the_plane(short_run):
    """The plane (outward normal -x_w) pushes the pressing tool back: f_w along -x_w, ~10 N."""
    fr = replay_frames(short_run, ARM, MOUNT)
    late = fr.t > 1.0
    f = fr.force_w[late]
    unit = f / np.linalg.norm(f, axis=1, keepdims=True)
    assert np.all(unit @ np.array([-1.0, 0.0, 0.0]) > 0.95)
    assert np.median(np.linalg.norm(f, axis=1)) == pytest.approx(10.0, abs=1.5)


def test_tool_moves_along_the_path(short_run):
    fr = replay_frames(short_run, ARM, MOUNT)
    y = fr.poses["tool"][:, 1, 3]
    assert y[0] - y[-1] == pytest.approx(0.2, abs=0.02)


def test_rows_with_unknown_pose_are_skipped(short_run):
    data = short_run.data.copy()
    data[5:40, short_run.names.index("q3")] = np.nan
    r = dataclasses.replace(short_run, data=data)
    fr = replay_frames(r, ARM, MOUNT)
    assert not np.any((fr.rows >= 5) & (fr.rows < 40))
    assert np.all(np.isfinite(np.stack(list(fr.poses.values()))))
    data[:, short_run.names.index("veh_yaw")] = np.nan
    with pytest.raises(ValueError, match="result"):
        replay_frames(dataclasses.replace(short_run, data=data), ARM, MOUNT)
    with pytest.raises(ValueError, match="fps"):
        replay_frames(short_run, ARM, MOUNT, fps=0.0)


def test_frame_rows_pick_the_nearest_valid_row():
    t = np.arange(0.0, 1.0, 0.007)
    valid = np.ones(t.size, bool)
    rows = frame_rows(t, valid, fps=10.0)
    # instants 0, 0.1, ... 0.9 s, and 1.0 s: within half a period of the last row (0.994 s)
    np.testing.assert_array_equal(rows, [round(k * 0.1 / 0.007) for k in range(10)] + [142])
    assert frame_rows(t, np.zeros(t.size, bool), 10.0).size == 0
    np.testing.assert_array_equal(frame_rows(t, t == t[3], 10.0), [3])


def test_rotation_y_to_takes_y_onto_the_direction():
    rng = np.random.default_rng(3)
    dirs = list(rng.normal(size=(30, 3))) + [np.array([0, -2.0, 0]), np.array([0, 1e-3, 0])]
    for d in dirs:
        R = rotation_y_to(d)
        np.testing.assert_allclose(R[:, 1], d / np.linalg.norm(d), atol=1e-12)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="d"):
        rotation_y_to(np.zeros(3))


def test_plane_patch_has_its_front_face_on_the_plane_and_holds_the_path():
    n = np.array([-1.0, 1.0, 0.0]) / np.sqrt(2)
    surf = SurfaceSpec(kind="plane", point=(0.7, 0.0, 0.0), normal=tuple(n))
    pts = np.array([[0.7, 0.0, 0.0], [0.9, 0.2, 0.1], [0.8, 0.1, -0.2]])
    v = surface_view(surf, pts)
    R, c = v.T_ws[:3, :3], v.T_ws[:3, 3]
    np.testing.assert_allclose(R[:, 1], n, atol=1e-12)
    front = c + n * v.size[1] / 2
    assert (front - np.array(surf.point)) @ n == pytest.approx(0.0, abs=1e-12)
    local = (pts - front) @ R
    assert np.all(np.abs(local[:, 0]) < v.size[0] / 2)
    assert np.all(np.abs(local[:, 2]) < v.size[2] / 2)


def test_cylinder_is_the_scenarios_cylinder():
    surf = SurfaceSpec(kind="cylinder", point=(1.0, 0.0, 0.0), axis=(0.0, 0.0, 1.0), radius=0.3)
    pts = np.array([[0.7, 0.0, 0.05], [1.3, 0.0, 0.15]])
    v = surface_view(surf, pts, margin_m=0.2)
    np.testing.assert_allclose(v.T_ws[:3, 1], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(v.T_ws[:3, 3], [1.0, 0.0, 0.1], atol=1e-12)
    np.testing.assert_allclose(v.size, [0.3, 0.1 + 0.4, 0.3])
    assert surface_view(SurfaceSpec(), pts).kind == "none"


def test_result_type_is_the_simulators(short_run):
    assert isinstance(short_run, Result)
