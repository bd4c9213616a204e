"""``uvms up --live``: a Foxglove WebSocket server that shows the running system as it runs.

The server runs in the ``up`` supervisor's process, never in a node: a thread reads the rows
the nodes append to ``nodes/NAME/rows.f64`` as they run (:mod:`uvms.runtime.recorder`) and, at
``rate_hz`` (25 Hz), publishes the newest state as the messages of ``run.mcap`` (the same
builders, :mod:`uvms.export.messages`, and the same ROS 2 schemas in CDR): ``/joint_states``,
``/wrench``, ``/odom``, ``/tf``, ``/tool/reference``, ``/scene``, each fault of
``nodes/*/faults.jsonl`` on ``/faults``, and ``/robot_description`` every 2 s (for a viewer that
connects late). Stamps are the simulation time of the row. The nodes do nothing more with it
on; what it costs them is measured by ``benchmarks/live_view.py`` (docs/tutorials/mcap.md).
"""

from __future__ import annotations

import json
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from uvms.export import messages as msg
from uvms.export.mcap_log import TOPICS
from uvms.export.msgdefs import msgdef
from uvms.export.robot import robot_model
from uvms.frames import mounting_of

__all__ = ["LiveView", "serve_live"]

_DESCRIPTION_EVERY_S = 2.0


class _Tail:
    """The rows appended so far to ``folder/rows.f64`` (column names in ``rows.json``)."""

    def __init__(self, folder: Path) -> None:
        self.folder, self.offset, self.names = folder, 0, None

    def latest(self) -> dict[str, float] | None:
        """The newest whole row since the last call, by column name; None when none."""
        if self.names is None:
            try:
                self.names = json.loads((self.folder / "rows.json").read_text())["names"]
            except (OSError, ValueError, KeyError):
                return None
        size = 8 * len(self.names)
        try:
            with (self.folder / "rows.f64").open("rb") as f:
                end = f.seek(0, 2)
                whole = self.offset + (end - self.offset) // size * size
                if whole == self.offset:
                    return None
                f.seek(whole - size)
                row = np.frombuffer(f.read(size), dtype=np.float64)
        except OSError:
            return None
        self.offset = whole
        return dict(zip(self.names, row.tolist(), strict=True))


class _Lines:
    """The lines appended so far to a text file (whole lines only)."""

    def __init__(self, path: Path) -> None:
        self.path, self.offset = path, 0

    def new(self) -> list[str]:
        try:
            with self.path.open("rb") as f:
                f.seek(self.offset)
                data = f.read()
        except OSError:
            return []
        whole = data[: data.rfind(b"\n") + 1]
        self.offset += len(whole)
        return whole.decode("utf-8", "replace").splitlines()


class LiveView:
    """Serve ``out``'s running nodes on a Foxglove WebSocket at ``host:port`` (a context manager).

    scenario: the run's :class:`uvms.scenarios.schema.Scenario` (its arm, surface and plant
    period). ``published`` counts the messages sent; ``port`` is the port bound (0 asks the
    system for a free one). Raises ``ValueError`` naming ``--live-port`` when the server
    cannot start.
    """

    def __init__(self, out: Path, scenario: Any, host: str = "127.0.0.1", port: int = 8765,
                 rate_hz: float = 25.0) -> None:  # fmt: skip
        self.out, self.scenario, self.host, self.port = Path(out), scenario, host, port
        self.period_s = 1.0 / rate_hz
        self.model = robot_model(scenario.arm, mounting_of(scenario))
        self.urdf = self.model.urdf()
        point = np.asarray(scenario.surface.point, dtype=float).reshape(1, 3)
        self.surface = msg.surface_entity(scenario.surface, point)
        self.published = 0
        self.cpu_s = 0.0  # CPU time of the publishing thread (s), known once it stopped
        self.wall_s = 0.0
        self.error = ""  # why the publishing thread stopped early, if it did
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._server = None

    def __enter__(self) -> LiveView:
        import foxglove
        from mcap_ros2._dynamic import serialize_dynamic  # the CDR encoder of mcap-ros2-support

        self._context = foxglove.Context()
        try:
            self._server = foxglove.start_server(name="uvms", host=self.host, port=self.port,
                                                 context=self._context)  # fmt: skip
        except Exception as exc:  # the SDK's own error type: a port in use, a bad host
            where = f"{self.host}:{self.port}"
            raise ValueError(f"--live-port: cannot serve on {where}: {exc}") from None
        self.port = self._server.port
        self._channels, self._encoders = {}, {}
        for topic, kind in TOPICS.items():
            text = msgdef(kind)
            schema = foxglove.Schema(name=kind, encoding="ros2msg", data=text.encode())
            self._channels[topic] = foxglove.Channel(topic, schema=schema, message_encoding="cdr",
                                                     context=self._context)  # fmt: skip
            self._encoders[topic] = serialize_dynamic(kind, text)[kind]
        self._thread = threading.Thread(target=self._run, name="uvms-live", daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        if self._server is not None:
            self._server.stop()

    def _put(self, topic: str, message: dict, ns: int) -> None:
        self._channels[topic].log(self._encoders[topic](message), log_time=ns)
        self.published += 1

    def _run(self) -> None:
        nodes = self.out / "nodes"
        plant, arm = _Tail(nodes / "plant"), _Tail(nodes / "arm")
        faults = {n: _Lines(nodes / n / "faults.jsonl") for n in ("plant", "arm", "vehicle")}
        dt = float(self.scenario.plant_dt_s)
        last_description = -_DESCRIPTION_EVERY_S
        ns = 0
        cpu0, wall0 = time.thread_time(), time.perf_counter()
        try:
            self._loop(plant, arm, faults, dt, last_description, ns)
        finally:
            self.cpu_s = time.thread_time() - cpu0
            self.wall_s = time.perf_counter() - wall0

    def _loop(self, plant: _Tail, arm: _Tail, faults: dict, dt: float, last_description: float,
              ns: int) -> None:  # fmt: skip
        while not self._stop.wait(self.period_s):
            try:
                ns, last_description = self._step(plant, arm, faults, dt, last_description, ns)
            except Exception as exc:  # a viewer's problem must not end the run; said at the end
                self.error = f"{type(exc).__name__}: {exc}"
                return

    def _step(self, plant: _Tail, arm: _Tail, faults: dict, dt: float, last_description: float,
              ns: int) -> tuple[int, float]:  # fmt: skip
        """One publication: the newest rows, new faults, the URDF now and then."""
        row = plant.latest()
        if row is not None:
            ns = msg.ns_of(row["tick"] * dt)
            self._publish_state(row, ns)
        ref = arm.latest()
        if ref is not None:
            r_ns = msg.ns_of(ref["tick"] * dt)
            x_ref = np.array([ref["ee_ref_x"], ref["ee_ref_y"], ref["ee_ref_z"]])
            self._put("/tool/reference", msg.reference(msg.stamp(r_ns), x_ref), r_ns)
        for node, lines in faults.items():
            for line in lines.new():
                try:
                    e = json.loads(line)
                    f_ns = msg.ns_of(float(e["t_s"]))
                    self._put(
                        "/faults",
                        msg.fault(
                            msg.stamp(f_ns),
                            node,
                            str(e["code"]),
                            bool(e["active"]),
                            str(e["text"]),
                        ),
                        f_ns,
                    )
                except (ValueError, KeyError, TypeError):
                    continue  # fmt: skip
        if ns * 1e-9 - last_description >= _DESCRIPTION_EVERY_S or last_description < 0:
            self._put("/robot_description", {"data": self.urdf}, ns)
            last_description = ns * 1e-9
        return ns, last_description

    def _publish_state(self, row: dict[str, float], ns: int) -> None:
        st = msg.stamp(ns)
        q = np.array([row[f"q{i + 1}"] for i in range(len(self.model.joint_names))])
        eta = np.array([row["veh_x"], row["veh_y"], row["veh_yaw"]])
        w = np.array([row[k] for k in ("force_x", "force_y", "force_z",
                                       "torque_x", "torque_y", "torque_z")])  # fmt: skip
        self._put("/joint_states", msg.joint_state(st, self.model, q, None), ns)
        self._put("/wrench", msg.wrench(st, self.model, w), ns)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(eta))):
            return
        pose = msg.Pose(self.model, eta, q)
        nu = np.array([row["veh_u"], row["veh_v"], row["veh_r"]])
        self._put("/odom", msg.odometry(st, pose, nu), ns)
        self._put("/tf", msg.tf(st, pose), ns)
        tip = np.array([row["ee_x"], row["ee_y"], row["ee_z"]])
        self._put("/scene", msg.scene(st, self.surface, pose, w[:3], tip), ns)


@contextmanager
def serve_live(out: Path, scenario: Any, port: int) -> Iterator[LiveView]:
    """The :class:`LiveView` of ``uvms up --live`` on 127.0.0.1:``port``, said on stderr when
    it starts; a bad port, or one in use, is a :class:`uvms.usage.UsageError` (exit status 2)."""
    from uvms.usage import UsageError

    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise UsageError(f"--live-port: expected a port 0..65535, got {port!r}")
    view = LiveView(out, scenario, port=port)
    try:
        view.__enter__()
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    print(f"uvms: live view on ws://{view.host}:{view.port} (in Foxglove: Open connection, "
          "Foxglove WebSocket)", file=sys.stderr, flush=True)  # fmt: skip
    try:
        yield view
    finally:
        view.__exit__(None, None, None)
        share = view.cpu_s / view.wall_s if view.wall_s > 0 else 0.0
        print(f"uvms: live view sent {view.published} messages; its thread used "
              f"{view.cpu_s:.2f} s of CPU in {view.wall_s:.1f} s ({100 * share:.1f} % of a core)",
              file=sys.stderr, flush=True)  # fmt: skip
        if view.error:
            print(f"uvms: live view stopped early: {view.error}", file=sys.stderr, flush=True)
