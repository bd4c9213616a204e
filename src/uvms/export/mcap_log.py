"""``run.mcap``: a run folder's signals as ROS 2 messages (CDR), for Foxglove and PlotJuggler.

Read from the folder: ``signals.csv`` (one row per arm tick), ``scenario.toml`` (the arm, the
surface), ``faults.jsonl`` where ``uvms up`` wrote one, and the stop reason of a run that
stopped early (``manifest.json`` of the folder or of the one above it, for a ``reproduce``
case). Written beside them: ``run.mcap`` and ``robot.urdf`` (the whole system,
:meth:`uvms.export.robot.RobotModel.urdf`). docs/tutorials/mcap.md says how to open them.

Channels (every header stamp and log time is the simulation time ``t``, from 0; frames as in
:mod:`uvms.export.robot`):

- ``/joint_states``, ``sensor_msgs/msg/JointState``: q1..q6 (rad); velocity: the joint-rate
  command u1..u6 (rad/s), which the joints follow exactly with ``arm.joint_model = "ideal"``
  (q_dot = u, Eq. 4.22); empty with ``"first_order"``.
- ``/wrench``, ``geometry_msgs/msg/WrenchStamped``: force_x..z (N) and torque_x..z (N m) in the
  wrist frame p, with the thesis's sign (compression negative), as in signals.csv.
- ``/odom``, ``nav_msgs/msg/Odometry``: the vehicle pose in ``odom`` (Eq. D.1); its body
  velocity veh_u, veh_v, veh_r in ``base_link``.
- ``/tf``, ``tf2_msgs/msg/TFMessage``: odom -> base_link -> arm_base_link -> links -> tool.
- ``/tool/reference``, ``geometry_msgs/msg/PoseStamped``: ee_ref_x..z in ``odom``; the
  orientation is the identity (signals.csv holds no orientation reference).
- ``/faults``, ``uvms_msgs/msg/Fault``: each fault raised or cleared (only when there is one).
- ``/scene``, ``foxglove_msgs/msg/SceneUpdate``: the surface and the measured force arrow, 25
  frames per second of simulation time.
- ``/robot_description``, ``std_msgs/msg/String``: the URDF, once at the start.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import numpy as np

from uvms.atomic import atomic_path, write_text_atomic
from uvms.export import messages as msg
from uvms.export.msgdefs import msgdef
from uvms.export.robot import RobotModel, robot_model
from uvms.frames import mounting_of
from uvms.viz.scene import frame_rows

__all__ = ["MCAP_NAME", "TOPICS", "URDF_NAME", "read_signals", "write_mcap"]

MCAP_NAME = "run.mcap"
URDF_NAME = "robot.urdf"
SCENE_FPS = 25.0

# topic -> message type
TOPICS: dict[str, str] = {
    "/joint_states": "sensor_msgs/msg/JointState",
    "/wrench": "geometry_msgs/msg/WrenchStamped",
    "/odom": "nav_msgs/msg/Odometry",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/tool/reference": "geometry_msgs/msg/PoseStamped",
    "/faults": "uvms_msgs/msg/Fault",
    "/scene": "foxglove_msgs/msg/SceneUpdate",
    "/robot_description": "std_msgs/msg/String",
}


def read_signals(path: Path) -> tuple[tuple[str, ...], np.ndarray]:
    """The header and the rows (n, m) of a ``signals.csv``. Raises ``ValueError`` naming the
    file when it is empty, ragged or not numbers."""
    try:
        with path.open(newline="") as f:
            rows = list(csv.reader(f))
    except OSError as exc:
        raise ValueError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if len(rows) < 2:
        raise ValueError(f"{path}: no rows of signals")
    names = tuple(rows[0])
    try:
        data = np.array([[float(v) for v in row] for row in rows[1:]], dtype=float)
    except ValueError as exc:
        raise ValueError(f"{path}: not a table of numbers ({exc})") from None
    if data.ndim != 2 or data.shape[1] != len(names):
        raise ValueError(f"{path}: rows do not all have the {len(names)} columns of the header")
    return names, data


def _manifest_stop(run_dir: Path) -> str:
    """The stop reason of a run that stopped early, from its manifest (or '' if none)."""
    for manifest, key in ((run_dir / "manifest.json", None),
                          (run_dir.parent / "manifest.json", run_dir.name)):  # fmt: skip
        try:
            m = json.loads(manifest.read_text("utf-8"))
        except (OSError, ValueError):
            continue
        if key is None:
            return "" if m.get("complete", True) else str(m.get("stop_reason", ""))
        run = m.get("runs", {}).get(key)
        if isinstance(run, dict):
            return "" if run.get("complete", True) else str(run.get("stop_reason", ""))
    return ""


def _fault_events(run_dir: Path, t_end: float, reason: str | None) -> list[dict[str, Any]]:
    """Fault events as (t_s, source, code, active, text) dicts, in time order."""
    events = []
    path = run_dir / "faults.jsonl"
    if path.is_file():
        for k, line in enumerate(path.read_text("utf-8").splitlines(), 1):
            if not line.strip():
                continue
            try:
                e = json.loads(line)
                events.append({"t_s": float(e["t_s"]), "source": str(e["node"]),
                               "code": str(e["code"]), "active": bool(e["active"]),
                               "text": str(e["text"])})  # fmt: skip
            except (ValueError, KeyError, TypeError):
                raise ValueError(f"{path}: line {k} is not a fault event") from None
    if reason is None:
        reason = _manifest_stop(run_dir)
    if reason:
        events.append({"t_s": t_end, "source": "simulation", "code": "RUN_STOPPED",
                       "active": True, "text": reason})  # fmt: skip
    return sorted(events, key=lambda e: e["t_s"])


class _Columns:
    def __init__(self, names: tuple[str, ...], data: np.ndarray, path: Path) -> None:
        self.index = {n: i for i, n in enumerate(names)}
        self.data, self.path = data, path

    def __call__(self, *names: str) -> np.ndarray:
        missing = [n for n in names if n not in self.index]
        if missing:
            raise ValueError(f"{self.path}: no column {missing[0]!r}")
        return self.data[:, [self.index[n] for n in names]]


def write_mcap(
    run_dir: str | Path,
    stop_reason: str | None = None,
    model: RobotModel | None = None,
    scenario: Any = None,
) -> list[Path]:
    """Write ``run.mcap`` and ``robot.urdf`` into the run folder ``run_dir``; returns both paths.

    stop_reason: why the run stopped early ('' when it did not); None: read from the folder's
    manifest. model: the robot (default: that of the folder's ``scenario.toml``). scenario:
    the run's :class:`~uvms.scenarios.schema.Scenario` (its surface and ``arm.joint_model``;
    default: the folder's ``scenario.toml``). A 6-DOF run (signals ``veh_z``, ``veh_roll``,
    ``veh_pitch``, and ``veh_w``, ``veh_p``, ``veh_q``) is posed and its odometry given in
    6 DOF (:class:`uvms.export.messages.Pose`). Each file is written whole under a temporary
    name and renamed. Raises ``ValueError`` naming the folder or file when ``signals.csv`` or
    ``scenario.toml`` is missing or wrong.
    """
    from mcap_ros2.writer import Writer

    from uvms.scenarios import load_scenario

    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ValueError(f"{run_dir}: not a folder")
    for name in ("signals.csv",) if scenario is not None else ("signals.csv", "scenario.toml"):
        if not (run_dir / name).is_file():
            raise ValueError(f"{run_dir}: no {name} (not the folder of a run)")
    if scenario is None:
        scenario = load_scenario(run_dir / "scenario.toml")
    names, data = read_signals(run_dir / "signals.csv")
    col = _Columns(names, data, run_dir / "signals.csv")
    if model is None:
        model = robot_model(scenario.arm, mounting_of(scenario))
    n_joints = len(model.joint_names)
    q = col(*(f"q{i + 1}" for i in range(n_joints)))
    u = col(*(f"u{i + 1}" for i in range(n_joints)))
    t = col("t")[:, 0]
    six = all(n in col.index for n in ("veh_z", "veh_roll", "veh_pitch"))
    eta = col("veh_x", "veh_y", "veh_yaw", *(("veh_z", "veh_roll", "veh_pitch") if six else ()))
    if all(n in col.index for n in ("veh_w", "veh_p", "veh_q")):
        nu = col("veh_u", "veh_v", "veh_w", "veh_p", "veh_q", "veh_r")
    else:
        nu = col("veh_u", "veh_v", "veh_r")
    wrench = col("force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z")
    ref = col("ee_ref_x", "ee_ref_y", "ee_ref_z")
    tips = col("ee_x", "ee_y", "ee_z")
    ideal = scenario.arm.joint_model == "ideal"
    valid = np.all(np.isfinite(q), axis=1) & np.all(np.isfinite(eta), axis=1)
    scene_rows = set(frame_rows(t, valid & np.isfinite(t), SCENE_FPS).tolist())
    urdf_text = model.urdf()
    events = _fault_events(run_dir, float(t[-1]), stop_reason)

    surface = msg.surface_entity(scenario.surface, tips)
    urdf_path = write_text_atomic(run_dir / URDF_NAME, urdf_text)
    mcap_path = run_dir / MCAP_NAME
    with atomic_path(mcap_path) as tmp, tmp.open("wb") as f:
        writer = Writer(f)
        schemas = {topic: writer.register_msgdef(kind, msgdef(kind))
                   for topic, kind in TOPICS.items()}  # fmt: skip

        def put(topic: str, message: dict, ns: int) -> None:
            writer.write_message(topic, schemas[topic], message, log_time=ns, publish_time=ns)

        def put_fault(e: dict) -> None:
            ns = msg.ns_of(e["t_s"])
            put("/faults", msg.fault(msg.stamp(ns), e["source"], e["code"], e["active"],
                                     e["text"]), ns)  # fmt: skip

        put("/robot_description", {"data": urdf_text}, msg.ns_of(float(t[0])))
        k_event = 0
        for i in range(t.size):
            ns = msg.ns_of(float(t[i]))
            st = msg.stamp(ns)
            while k_event < len(events) and events[k_event]["t_s"] <= t[i]:
                put_fault(events[k_event])
                k_event += 1
            put("/joint_states", msg.joint_state(st, model, q[i], u[i] if ideal else None), ns)
            put("/wrench", msg.wrench(st, model, wrench[i]), ns)
            put("/tool/reference", msg.reference(st, ref[i]), ns)
            if not valid[i]:
                continue  # no pose to draw: a diverged run's last rows
            pose = msg.Pose(model, eta[i], q[i])
            put("/odom", msg.odometry(st, pose, nu[i]), ns)
            put("/tf", msg.tf(st, pose), ns)
            if i in scene_rows:
                put("/scene", msg.scene(st, surface, pose, wrench[i, :3], tips[i]), ns)
        for e in events[k_event:]:  # after the last row (none in practice)
            put_fault(e)
        writer.finish()
        f.flush()
    return [mcap_path, urdf_path]
