"""The replay page: self-contained, and the animation it carries is the run's kinematics."""

import base64
import json
import re

import numpy as np
import pytest
import umsgpack

from uvms.arms import zebra_zero
from uvms.frames import pose_in_world, zenom_mounting
from uvms.spatial import quat_to_rot
from uvms.viz import write_replay
from uvms.viz.replay import viewer_js

DATA = re.compile(r'<script type="application/json" id="uvms-replay-data">(.*?)</script>', re.S)


@pytest.fixture(scope="module")
def page(short_run, tmp_path_factory):
    path = write_replay(short_run, tmp_path_factory.mktemp("replay") / "replay.html")
    text = path.read_text(encoding="utf-8")
    data = json.loads(DATA.search(text).group(1))
    commands = [umsgpack.unpackb(base64.b64decode(c)) for c in data["commands"]]
    return path, text, data, commands


def _tracks(commands, node):
    (anim,) = [c for c in commands if c["type"] == "set_animation"]
    (clip,) = [a["clip"] for a in anim["animations"] if a["path"] == f"/uvms/{node}"]
    return {t["name"]: t["keys"] for t in clip["tracks"]}


def test_page_is_self_contained(page):
    path, text, _, _ = page
    assert viewer_js() in text  # the installed meshcat viewer, inlined
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", text)
    assert "<script src" not in text and "<link" not in text
    assert path.stat().st_size < 3_000_000
    assert not path.with_name("replay.html.part").exists()


def test_tool_track_is_fk_at_the_logged_joints(short_run, page):
    """The drawn tool frame at each key is T_wv T_vb fk(q) of the row shown (float32 keys)."""
    _, _, data, commands = page
    arm, mount = zebra_zero(), zenom_mounting()
    tracks = _tracks(commands, "tool")
    pos, quat = tracks[".position"], tracks[".quaternion"]
    assert len(pos) == len(data["t"]) > 40
    for key_p, key_q, t in zip(pos, quat, data["t"], strict=True):
        i = short_run.at(t)
        q = np.array([short_run[f"q{j}"][i] for j in range(1, 7)])
        eta = np.array([short_run["veh_x"][i], short_run["veh_y"][i], short_run["veh_yaw"][i]])
        T = pose_in_world(arm.fk(q), eta, mount)
        assert key_p["time"] == pytest.approx(t - data["t"][0], abs=1e-4)
        np.testing.assert_allclose(key_p["value"], T[:3, 3], atol=1e-6)
        x, y, z, w = key_q["value"]  # three.js order
        np.testing.assert_allclose(quat_to_rot([w, x, y, z]), T[:3, :3], atol=1e-6)


def test_force_arrow_ends_at_the_tip_with_its_length(short_run, page):
    """The arrow's shaft starts |f| * 0.01 m behind the tip, back along the force."""
    _, _, data, commands = page
    shaft, tip = _tracks(commands, "force_shaft"), _tracks(commands, "tip")
    k = len(data["t"]) - 1
    i = short_run.at(data["t"][k])
    tip_w = np.array([short_run[f"ee_{c}"][i] for c in "xyz"])
    np.testing.assert_allclose(tip[".position"][k]["value"], tip_w, atol=1e-6)
    x, y, z, w = shaft[".quaternion"][k]["value"]
    d = quat_to_rot([w, x, y, z])[:, 1]
    f = data["fmag"][k]
    assert f == pytest.approx(abs(short_run["force_z"][i]), rel=0.05)
    tail = np.array(shaft[".position"][k]["value"])
    np.testing.assert_allclose(tail + d * f * 0.01, tip_w, atol=1e-3)
    assert d @ [-1.0, 0.0, 0.0] > 0.95  # the plane pushes the tool back along its normal


def test_scene_holds_the_surface_paths_and_camera(page):
    _, _, _, commands = page
    objects = {c["path"] for c in commands if c["type"] == "set_object"}
    for p in ("/uvms/surface/shape", "/uvms/paths/desired", "/uvms/paths/actual"):
        assert p in objects
    assert any(c["path"].startswith("/Cameras/default") for c in commands)


def test_page_is_reproducible(short_run, page, tmp_path):
    again = write_replay(short_run, tmp_path / "again.html")
    assert again.read_text(encoding="utf-8") == page[1]


def test_not_a_zebra_zero_is_refused(short_run, tmp_path):
    with pytest.raises(ValueError, match="arm"):
        write_replay(short_run, tmp_path / "x.html", arm=object())


def test_the_bluerov2_replay_draws_the_alpha_5_where_the_run_put_its_tool(tmp_path):
    """hull-cleaning's replay (the arm, its mount and the vehicle from the scenario): the
    BlueROV2's hull is drawn, and the tool frame at each key is the logged rigid tool point
    (ee_rigid_*), so the Alpha 5's chain, its mount and the 6-DOF pose agree."""
    from uvms.scenarios import load_scenario_with_overrides
    from uvms.sim import simulate

    r = simulate(load_scenario_with_overrides("hull-cleaning", ["duration_s=4"]))
    text = write_replay(r, tmp_path / "replay.html").read_text(encoding="utf-8")
    data = json.loads(DATA.search(text).group(1))
    commands = [umsgpack.unpackb(base64.b64decode(c)) for c in data["commands"]]
    (hull,) = [
        c for c in commands if c["type"] == "set_object" and c["path"] == "/uvms/vehicle/hull"
    ]
    kinds = {g["type"] for g in hull["object"]["geometries"]}
    assert kinds == {"BoxGeometry"}  # the BlueROV2's frame, not the Nomad's cylinder
    pos = _tracks(commands, "tool")[".position"]
    assert len(pos) == len(data["t"]) > 40
    for key, t in zip(pos, data["t"], strict=True):
        i = r.at(t)
        want = [r["ee_rigid_x"][i], r["ee_rigid_y"][i], r["ee_rigid_z"][i]]
        np.testing.assert_allclose(key["value"], want, atol=2e-6)
