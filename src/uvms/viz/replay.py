"""A run as a self-contained 3-D replay page: ``replay.html``, viewable offline in any browser.

The page inlines meshcat's compiled viewer (three.js inside), read from the installed meshcat
package, and feeds it meshcat's own command protocol: ``set_object`` / ``set_transform`` /
``set_animation`` commands lowered by ``meshcat.commands`` and packed with msgpack, embedded as
base64. No server and no network: the page opens from disk. A play/pause button, a speed choice
and a time slider drive the animation (one keyframe per shown frame, times in s of sim time).

Scene (see :mod:`uvms.viz.scene` for the frames): the vehicle in its 6-DOF pose (the Nomad's
0.30 m cylinder, or the BlueROV2 Heavy's frame as a box, its front +y_v marked), the run's
arm at its joint angles (the Zebra-Zero's links, or a URDF arm's visuals and capsules,
:mod:`uvms.viz.urdf_view`), the tool and its frame e, the deformed tip, the surface, the
desired (grey) and actual (blue) tool paths, the vehicle's path, and the measured contact
force as a red arrow whose head is at the tip (0.01 m per N, along the force the surface puts
on the tool).
"""

from __future__ import annotations

import base64
import html
import json
import os
import uuid
import warnings
from collections.abc import Iterator
from importlib import resources
from pathlib import Path

import numpy as np
import umsgpack

from uvms.arms.select import arm_of_scenario
from uvms.arms.urdf import UrdfArm
from uvms.arms.zebra_zero import ZebraZero
from uvms.atomic import write_text_atomic
from uvms.frames import Mounting, mounting_of
from uvms.sim.result import Result
from uvms.spatial import make_transform, rot_to_quat, rot_x
from uvms.viz.scene import (
    MAX_DRAWN,
    ReplayFrames,
    replay_frames,
    rotation_y_to,
    surface_view,
    vehicle_poses,
)
from uvms.viz.urdf_view import BASE_BODY, ArmLayout, Shape, arm_layout

with warnings.catch_warnings():
    # meshcat's package import loads its zmq server, which imports a pyzmq module that warns
    # it is deprecated; the replay uses none of it (only the geometry and command lowering).
    warnings.filterwarnings("ignore", "zmq.eventloop.ioloop", DeprecationWarning)
    import meshcat.geometry as g
    from meshcat.animation import Animation, AnimationClip
    from meshcat.commands import SetAnimation, SetObject, SetProperty, SetTransform
    from meshcat.path import Path as MPath

__all__ = ["write_replay", "replay_html", "viewer_js", "FORCE_SCALE_M_PER_N", "VEHICLES"]

FORCE_SCALE_M_PER_N = 0.01  # arrow length per newton of measured force
_HULL_HEIGHT_M = 0.5  # drawn height of the Nomad below the arm base (as the side views)
_MAX_PATH_POINTS = 4000
_HEAD_M = 0.03  # length of the force arrow's head
_ROOT = "uvms"
_NOMAD_RADIUS_M = 0.30  # the Nomad, a cylinder of about 30 cm radius (appendix D.1)
# the BlueROV2 Heavy's frame as a box in v (m): width along x_v (starboard), length along y_v
# (front), height along z_v, centred on v's origin (Blue Robotics' published dimensions of the
# Heavy configuration: 457 mm long, 575 mm wide, 254 mm high)
_BLUEROV2_BOX_M = (0.575, 0.457, 0.254)
#: The vehicles a replay can draw: the thesis's Nomad, or a BlueROV2 Heavy (6-DOF runs).
VEHICLES = ("nomad", "bluerov2")


def viewer_js() -> str:
    """The compiled meshcat viewer (``viewer/dist/main.min.js`` of the installed package)."""
    path = resources.files("meshcat") / "viewer" / "dist" / "main.min.js"
    return path.read_text(encoding="utf-8")


# --- meshcat objects with reproducible ids ---------------------------------------------------


def _ids(obj: g.Object, name: str) -> g.Object:
    """Give ``obj``, its geometry and material uuids derived from ``name`` (a stable page)."""
    for part, suffix in ((obj, "o"), (obj.geometry, "g"), (obj.material, "m")):
        part.uuid = str(uuid.uuid5(uuid.NAMESPACE_URL, f"uvms-replay/{name}/{suffix}"))
    return obj


def _mesh(name: str, geometry: g.Geometry, color: int, opacity: float = 1.0) -> g.Object:
    return _ids(g.Mesh(geometry, g.MeshLambertMaterial(color=color, opacity=opacity)), name)


def _line(name: str, points_w: np.ndarray, color: int) -> g.Object:
    pts = np.asarray(points_w, dtype=np.float32).T  # (3, n)
    return _ids(g.Line(g.PointsGeometry(pts), g.LineBasicMaterial(color=color)), name)


def _path(*parts: str) -> MPath:
    return MPath((_ROOT, *parts))


# --- the scene -------------------------------------------------------------------------------

_Y_TO_Z = make_transform(rot_x(np.pi / 2), np.zeros(3))  # cylinders along local z instead of y


def _shift(T: np.ndarray, p: tuple[float, float, float]) -> np.ndarray:
    return make_transform(T[:3, :3], np.asarray(p, dtype=float))


def _vehicle_shapes(
    mounting: Mounting, vehicle: str = "nomad"
) -> list[tuple[str, g.Object, np.ndarray]]:
    """The vehicle's shapes in its frame v. Nomad: hull, front mark, the arm base's column.
    BlueROV2: its frame as a box centred on v's origin, a front mark on the box's front face
    (the URDF arm's base link draws the mount)."""
    I4 = np.eye(4)
    if vehicle == "bluerov2":
        w, length, h = _BLUEROV2_BOX_M
        return [
            ("hull", _mesh("rov_hull", g.Box(list(_BLUEROV2_BOX_M)), 0x2F6FB5, 0.55), I4),
            (
                "front",
                _mesh("rov_front", g.Box([0.10, 0.02, 0.06]), 0xC0392B),
                _shift(I4, (0, length / 2 + 0.01, h / 4)),
            ),
        ]
    r, h = _NOMAD_RADIUS_M, _HULL_HEIGHT_M
    return [
        ("hull", _mesh("hull", g.Cylinder(h, r), 0xE8C34A, 0.85), _shift(_Y_TO_Z, (0, 0, -h / 2))),
        ("front", _mesh("front", g.Box([0.08, 0.06, 0.03]), 0xC0392B), _shift(I4, (0, r, 0.015))),
        (  # the arm base b, fixed on the vehicle (Eq. D.2)
            "column",
            _mesh("column", g.Cylinder(0.04, 0.06), 0x555555),
            mounting.T_vb @ _shift(_Y_TO_Z, (0, 0, 0.02)),
        ),
    ]


def _body_shapes(
    arm: ZebraZero, mounting: Mounting, vehicle: str = "nomad"
) -> dict[str, list[tuple[str, g.Object, np.ndarray]]]:
    """Shapes of each animated body, in that body's own frame: (name, object, offset (4, 4))."""
    L1, L2, L3 = arm.params.L1, arm.params.L2, arm.params.L3
    I4 = np.eye(4)
    return {
        "vehicle": _vehicle_shapes(mounting, vehicle),
        "link1": [("shoulder", _mesh("shoulder", g.Cylinder(0.09, 0.04), 0x2E5E8C), _Y_TO_Z)],
        "upper_arm": [
            (
                "link",
                _mesh("upper", g.Box([L1, 0.05, 0.05]), 0x3A7BBF),
                _shift(I4, (-L1 / 2, 0, 0)),
            ),
            ("elbow", _mesh("elbow", g.Cylinder(0.07, 0.035), 0x2E5E8C), _Y_TO_Z),
        ],
        "forearm": [
            ("link", _mesh("fore", g.Box([L2, 0.04, 0.04]), 0x5B9BD5), _shift(I4, (-L2 / 2, 0, 0)))
        ],
        "wrist": [
            ("ball", _mesh("wristball", g.Sphere(0.03), 0x2E5E8C), I4),
            ("rod", _mesh("rod", g.Cylinder(L3, 0.008), 0x333333), _shift(_Y_TO_Z, (0, 0, L3 / 2))),
        ],
        "tool": [("axes", _ids(g.triad(0.06), "triad"), I4)],
    }


def _shape_objects(body: str, k: int, s: Shape) -> list[tuple[str, g.Object, np.ndarray]]:
    """The meshcat objects of one URDF shape: (part name, object, offset in the body)."""
    part = f"{s.link}_{k}"
    key = f"{body}/{part}"
    if s.kind == "box":
        return [(part, _mesh(key, g.Box(list(s.size)), s.color, s.opacity), s.T_bs)]
    if s.kind == "sphere":
        return [(part, _mesh(key, g.Sphere(s.size[0]), s.color, s.opacity), s.T_bs)]
    if s.kind == "mesh":
        fmt = Path(s.file).suffix.lower().lstrip(".")
        read = {"stl": g.StlMeshGeometry, "obj": g.ObjMeshGeometry, "dae": g.DaeMeshGeometry}
        geometry = read[fmt].from_file(s.file)
        scaled = s.T_bs @ np.diag([*s.size, 1.0])
        return [(part, _mesh(key, geometry, s.color, s.opacity), scaled)]
    radius, length = s.size
    cyl = _mesh(key, g.Cylinder(length, radius), s.color, s.opacity)
    out = [(part, cyl, s.T_bs @ _Y_TO_Z)]  # the viewer's cylinders lie along y, URDF's along z
    if s.kind == "capsule":  # balls capping both ends
        for end, z in (("a", -0.5 * length), ("b", 0.5 * length)):
            ball = _mesh(f"{key}/{end}", g.Sphere(radius), s.color, s.opacity)
            out.append((f"{part}{end}", ball, s.T_bs @ _shift(np.eye(4), (0, 0, z))))
    return out


def _urdf_shapes(
    layout: ArmLayout, mounting: Mounting, vehicle: str = "nomad"
) -> dict[str, list[tuple[str, g.Object, np.ndarray]]]:
    """The bodies of a URDF arm (:mod:`uvms.viz.urdf_view`): the static links on the vehicle."""
    shapes = {"vehicle": _vehicle_shapes(mounting, vehicle)}
    for k, s in enumerate(layout.shapes[BASE_BODY]):
        for part, obj, T in _shape_objects("base", k, s):
            shapes["vehicle"].append((f"base_{part}", obj, mounting.T_vb @ T))
    for body in layout.bodies:
        shapes[body] = [o for k, s in enumerate(layout.shapes[body])
                        for o in _shape_objects(body, k, s)]  # fmt: skip
    shapes["wrist"] = []
    shapes["tool"] = [("axes", _ids(g.triad(0.06), "triad"), np.eye(4))]
    return shapes


def _force_poses(tip: np.ndarray, f_w: np.ndarray) -> tuple[np.ndarray, np.ndarray, list, list]:
    """The force arrow ending at the tip, along ``f_w`` (N), 0.01 m per N.

    Returns (shaft pose (4, 4), head pose (4, 4), shaft scale, head scale): the shaft runs from
    the tail ``tip - L d`` to the head's base, the head's point is at the tip. A force under
    0.01 N is drawn as nothing (scale 1e-6).
    """
    length = float(np.linalg.norm(f_w)) * FORCE_SCALE_M_PER_N
    if length < 1e-4:
        hidden = [1e-6] * 3
        return make_transform(np.eye(3), tip), make_transform(np.eye(3), tip), hidden, hidden
    R = rotation_y_to(f_w)
    d = R[:, 1]
    head = min(_HEAD_M, length)
    shaft = max(length - head, 1e-6)
    head_scale = [head / _HEAD_M] * 3
    return (
        make_transform(R, tip - d * length),
        make_transform(R, tip - d * head),
        [1.0, shaft, 1.0],
        head_scale,
    )


def _quat_xyzw(R: np.ndarray) -> list[float]:
    d, ex, ey, ez = rot_to_quat(R)
    return [float(ex), float(ey), float(ez), float(d)]


def _pose_keys(clip: AnimationClip, tau: float, T: np.ndarray, scale: list[float] | None = None):
    clip.set_property(tau, "position", "vector3", [float(v) for v in T[:3, 3]])
    clip.set_property(tau, "quaternion", "quaternion", _quat_xyzw(T[:3, :3]))
    if scale is not None:
        clip.set_property(tau, "scale", "vector3", scale)


def _animation(frames: ReplayFrames, drawn: set[str]) -> dict:
    """The set_animation command: one clip per animated node that draws something (``drawn``),
    key times in s from the start."""
    tau = frames.t - frames.t[0]
    clips: dict[MPath, AnimationClip] = {}
    for name, poses in frames.poses.items():
        if name not in drawn:
            continue
        clip = clips[_path(name)] = AnimationClip(fps=1)
        for k in range(tau.size):
            _pose_keys(clip, float(tau[k]), poses[k])
    tip = clips[_path("tip")] = AnimationClip(fps=1)
    shaft = clips[_path("force_shaft")] = AnimationClip(fps=1)
    head = clips[_path("force_head")] = AnimationClip(fps=1)
    for k in range(tau.size):
        t_k = float(tau[k])
        tip.set_property(t_k, "position", "vector3", [float(v) for v in frames.tip_w[k]])
        T_shaft, T_head, s_shaft, s_head = _force_poses(frames.tip_w[k], frames.force_w[k])
        _pose_keys(shaft, t_k, T_shaft, s_shaft)
        _pose_keys(head, t_k, T_head, s_head)
    return SetAnimation(Animation(clips=clips), play=False).lower()


def _decimate(points: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore"):  # a diverged run's points past MAX_DRAWN are dropped
        pts = points[np.all(np.isfinite(points) & (np.abs(points) <= MAX_DRAWN), axis=1)]
    step = max(1, int(np.ceil(len(pts) / _MAX_PATH_POINTS)))
    return pts[::step] if len(pts) else np.zeros((1, 3))


def _scene_commands(
    result: Result,
    frames: ReplayFrames,
    bodies: dict[str, list[tuple[str, g.Object, np.ndarray]]],
) -> Iterator[dict]:
    """Every command of the page in order: objects, first-frame poses, camera, animation."""
    ref = _decimate(result.columns("ee_ref_x", "ee_ref_y", "ee_ref_z"))
    act = _decimate(result.columns("ee_x", "ee_y", "ee_z"))
    veh = frames.poses["vehicle"][:, :3, 3]
    pts = np.vstack([ref, act, veh, frames.poses["tool"][:, :3, 3]])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    lo[2] = min(lo[2], float(np.min(veh[:, 2])) - _HULL_HEIGHT_M)
    centre = 0.5 * (lo + hi)
    extent = float(max(np.max(hi - lo), 0.8))
    yield SetTransform(make_transform(np.eye(3), -centre), MPath((_ROOT,))).lower()
    yield SetProperty("visible", False, MPath(("Grid",))).lower()
    yield SetTransform(make_transform(np.eye(3), -centre), MPath(("Axes",))).lower()  # frame w
    for name, shapes in bodies.items():
        if not shapes:  # the wrist of a URDF arm: its frame only carries the force
            continue
        for part, obj, offset in shapes:
            yield SetObject(obj, path=_path(name, part)).lower()
            yield SetTransform(offset, _path(name, part)).lower()
        yield SetTransform(frames.poses[name][0], _path(name)).lower()
    tip = _mesh("tip", g.Sphere(0.009), 0xE67E22)
    yield SetObject(tip, path=_path("tip", "ball")).lower()
    shaft = _mesh("shaft", g.Cylinder(1.0, 0.005), 0xD62728)
    head = _mesh("head", g.Cylinder(_HEAD_M, radiusTop=0.0, radiusBottom=0.013), 0xD62728)
    yield SetObject(shaft, path=_path("force_shaft", "body")).lower()
    yield SetTransform(make_transform(np.eye(3), (0, 0.5, 0)), _path("force_shaft", "body")).lower()
    yield SetObject(head, path=_path("force_head", "body")).lower()
    yield SetTransform(
        make_transform(np.eye(3), (0, _HEAD_M / 2, 0)), _path("force_head", "body")
    ).lower()
    yield SetObject(_line("ref", ref, 0x888888), path=_path("paths", "desired")).lower()
    yield SetObject(_line("act", act, 0x1F5FD0), path=_path("paths", "actual")).lower()
    veh_path = _decimate(vehicle_poses(result)[:, [0, 1, 3]])  # x, y, z
    yield SetObject(_line("veh", veh_path, 0x444444), path=_path("paths", "vehicle")).lower()
    view = surface_view(result.scenario.surface, np.vstack([ref, act]))
    if view.kind == "plane":
        box = _mesh("surface", g.Box(list(view.size)), 0x8B5A2B, 0.45)
        yield SetObject(box, path=_path("surface", "shape")).lower()
        yield SetTransform(view.T_ws, _path("surface")).lower()
    elif view.kind == "cylinder":
        cyl = _mesh("surface", g.Cylinder(view.size[1], view.size[0]), 0x8B5A2B, 0.45)
        yield SetObject(cyl, path=_path("surface", "shape")).lower()
        yield SetTransform(view.T_ws, _path("surface")).lower()
    view_dir = np.array([0.55, -1.0, 0.65]) / np.linalg.norm([0.55, -1.0, 0.65])
    eye_w = view_dir * max(1.6, 1.1 * extent)  # from the -y side, above, the whole run in view
    camera = MPath(("Cameras", "default", "rotated", "<object>"))
    eye_rotated = [float(eye_w[0]), float(eye_w[2]), float(-eye_w[1])]  # the viewer's y-up frame
    yield SetProperty("position", eye_rotated, camera).lower()
    yield _animation(frames, {name for name, shapes in bodies.items() if shapes})


def _pack(cmd: dict) -> str:
    return base64.b64encode(umsgpack.packb(cmd, force_float_precision="single")).decode("ascii")


# --- the page --------------------------------------------------------------------------------

_CSS = """
html, body { margin: 0; height: 100%; overflow: hidden; font-family: sans-serif; }
#meshcat-pane { position: absolute; inset: 0 0 3.2em 0; }
#bar { position: absolute; left: 0; right: 0; bottom: 0; height: 3.2em; display: flex;
  align-items: center; gap: 0.8em; padding: 0 1em; background: #f2f2f2;
  border-top: 1px solid #bbb; }
#time { flex: 1; }
#clock { font-family: monospace; min-width: 16em; }
#title { position: absolute; top: 0.5em; left: 0.8em; background: rgba(255,255,255,0.8);
  padding: 0.3em 0.6em; font-size: 0.9em; border-radius: 3px; }
"""

_CONTROLS_JS = """
(function () {
  const data = JSON.parse(document.getElementById("uvms-replay-data").textContent);
  const viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
  for (const b64 of data.commands) {
    const bin = atob(b64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    viewer.handle_command_bytearray(bytes);
  }
  const slider = document.getElementById("time");
  const button = document.getElementById("play");
  const speed = document.getElementById("speed");
  const clock = document.getElementById("clock");
  const tau = data.tau, duration = tau[tau.length - 1];
  slider.max = String(duration);
  let playing = false, wall0 = 0, tau0 = 0;
  function nearest(t) {
    let lo = 0, hi = tau.length - 1;
    while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (tau[mid] <= t) lo = mid; else hi = mid; }
    return (t - tau[lo] <= tau[hi] - t) ? lo : hi;
  }
  function seek(t) {
    t = Math.max(0, Math.min(duration, t));
    for (const a of viewer.animator.actions) {
      a.enabled = true; a.paused = true; a.play();
      a.time = Math.min(t, a.getClip().duration);
    }
    viewer.animator.mixer.update(0);
    viewer.set_dirty();
    slider.value = String(t);
    const k = nearest(t);
    clock.textContent =
      "t = " + data.t[k].toFixed(2) + " s   |f| = " + data.fmag[k].toFixed(1) + " N";
    return t;
  }
  function frame(now) {
    if (!playing) return;
    const t = tau0 + (now - wall0) / 1000 * Number(speed.value);
    if (seek(t) >= duration) { pause(); return; }
    requestAnimationFrame(frame);
  }
  function play() {
    if (playing) return;
    tau0 = Number(slider.value) >= duration ? 0 : Number(slider.value);
    wall0 = performance.now(); playing = true; button.textContent = "Pause";
    requestAnimationFrame(frame);
  }
  function pause() { playing = false; button.textContent = "Play"; }
  button.addEventListener("click", () => (playing ? pause() : play()));
  slider.addEventListener("input", () => { pause(); seek(Number(slider.value)); });
  speed.addEventListener("change", () => { if (playing) { pause(); play(); } });
  seek(0);
  window.uvmsReplay = { seek: seek, play: play, pause: pause, duration: duration, viewer: viewer };
})();
"""


def _round(values: np.ndarray, digits: int) -> list[float]:
    return [round(float(v), digits) for v in values]


def replay_html(
    result: Result,
    arm: ZebraZero | UrdfArm | None = None,
    mounting: Mounting | None = None,
    fps: float = 25.0,
    max_frames: int = 1000,
    vehicle: str | None = None,
) -> str:
    """The replay page of ``result`` as one HTML string (see :func:`write_replay`)."""
    if vehicle is None:
        vehicle = "bluerov2" if result.scenario.rov.model == "bluerov2_heavy" else "nomad"
    if vehicle not in VEHICLES:
        raise ValueError(f"vehicle: expected one of {', '.join(VEHICLES)}, got {vehicle!r}")
    arm = arm_of_scenario(result.scenario) if arm is None else arm
    if not isinstance(arm, ZebraZero | UrdfArm):
        raise ValueError(
            f"arm: the replay draws the Zebra-Zero or a UrdfArm, got {type(arm).__name__}"
        )
    mounting = mounting_of(result.scenario) if mounting is None else mounting
    span = float(np.nanmax(result.t) - np.nanmin(result.t)) if result.t.size else 0.0
    fps = min(fps, max_frames / span) if span > 0.0 else fps
    if isinstance(arm, UrdfArm):
        layout = arm_layout(arm)
        frames = replay_frames(result, arm, mounting, fps, layout)
        bodies = _urdf_shapes(layout, mounting, vehicle)
    else:
        frames = replay_frames(result, arm, mounting, fps)
        bodies = _body_shapes(arm, mounting, vehicle)
    data = {
        "commands": [_pack(c) for c in _scene_commands(result, frames, bodies)],
        "tau": _round(frames.t - frames.t[0], 4),
        "t": _round(frames.t, 4),
        "fmag": _round(np.linalg.norm(frames.force_w, axis=1), 2),
    }
    payload = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    s = result.scenario
    title = f"uvms replay: {s.name}"
    # the slider's step divides the run's span, so that its end reaches the last frame
    span_shown = data["tau"][-1]
    step = span_shown / max(1, round(span_shown * fps)) if span_shown > 0.0 else 1.0 / fps
    return "\n".join(
        [
            "<!DOCTYPE html>",
            '<html lang="en">',
            "<head>",
            '<meta charset="utf-8">',
            f"<title>{html.escape(title)}</title>",
            f"<style>{_CSS}</style>",
            "</head>",
            "<body>",
            '<div id="meshcat-pane"></div>',
            f'<div id="title"><b>{html.escape(s.name)}</b> {html.escape(s.description)}<br>'
            "grey: desired tool path, blue: actual, red arrow: measured force "
            f"({FORCE_SCALE_M_PER_N * 100:g} cm/N)</div>",
            '<div id="bar"><button id="play" type="button">Play</button>',
            '<select id="speed" aria-label="speed"><option value="1">1x</option>'
            '<option value="2">2x</option><option value="4" selected>4x</option>'
            '<option value="8">8x</option></select>',
            f'<input id="time" type="range" min="0" max="1" step="{step:.6g}" value="0" '
            'aria-label="time (s)">',
            '<span id="clock"></span></div>',
            f"<script>{viewer_js()}</script>",
            f'<script type="application/json" id="uvms-replay-data">{payload}</script>',
            f"<script>{_CONTROLS_JS}</script>",
            "</body>",
            "</html>",
            "",
        ]
    )


def write_replay(
    result: Result,
    path: str | os.PathLike[str],
    arm: ZebraZero | UrdfArm | None = None,
    mounting: Mounting | None = None,
    fps: float = 25.0,
    max_frames: int = 1000,
    vehicle: str | None = None,
) -> Path:
    """Write the 3-D replay of ``result`` to ``path`` (one self-contained HTML file).

    arm, mounting: the run's (default the scenario's arm, :func:`uvms.arms.select.arm_of_scenario`:
    the Zebra-Zero or its ``[arm] urdf``, on its mounting, :func:`uvms.frames.mounting_of`, as
    :func:`uvms.simulate`).
    fps: frames per second of sim time shown (25), fewer where the run would need more than
    ``max_frames`` frames (1000; the 65 s circle shows about 15 per second). vehicle: the hull
    drawn, one of :data:`VEHICLES` (the Nomad's cylinder, or the BlueROV2 Heavy's frame as a
    box; default the scenario's ``rov.model``). Written under a
    temporary name, then renamed. Returns the path. Raises ``ValueError`` naming ``result``
    when no row has a finite pose, ``arm`` when it is neither a Zebra-Zero nor a UrdfArm
    (``arm.*`` or ``path`` when the scenario's URDF cannot be read), ``vehicle`` when it is
    not one of :data:`VEHICLES`.
    """
    path = Path(path)
    return write_text_atomic(path, replay_html(result, arm, mounting, fps, max_frames, vehicle))
