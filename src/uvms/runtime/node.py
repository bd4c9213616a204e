"""What every node does: framing, receiving, peers' liveness, heartbeats, faults, timing.

A node hears a peer through any valid message from it; a peer silent for ``peer_periods``
arm periods (the runtime's communication period, 7 ms in the thesis) is lost
(``PEER_LOST_<NAME>``), and cleared when it is heard again. A peer that announced its end
(heartbeat FINISHED or STOPPING) is not reported lost.

Trust: every message is signed with the run's key and carries the run's session
(:mod:`uvms.runtime.messages`, :mod:`uvms.runtime.auth`); of the instances that speak for a
role, one at a time is heard (:mod:`uvms.runtime.roles`): a second sender is refused and
raises ROLE_CONFLICT (latched: the run is not to be trusted).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from uvms.atomic import atomic_path, write_text_atomic
from uvms.runtime import strict_json
from uvms.runtime.auth import read_key
from uvms.runtime.clock import ComputeStats, LoopStats, MonotonicClock
from uvms.runtime.config import RuntimeConfig
from uvms.runtime.faults import FaultLog
from uvms.runtime.messages import (
    NODE_NAMES,
    Decoder,
    Encoder,
    Fault,
    FaultReset,
    Heartbeat,
    MsgType,
)
from uvms.runtime.realtime import thread_ids
from uvms.runtime.roles import RoleTable
from uvms.runtime.setup import RunSetup
from uvms.runtime.topics import SUBSCRIPTIONS

__all__ = ["Node"]

_TOPIC = {MsgType.JOINT_STATE: "joint_state", MsgType.WRENCH: "wrench", MsgType.ODOMETRY: "odom",
          MsgType.ARM_CMD: "arm_cmd", MsgType.VEHICLE_CMD: "vehicle_cmd",
          MsgType.HEARTBEAT: "heartbeat", MsgType.FAULT: "fault",
          MsgType.FAULT_RESET: "reset", MsgType.CONTACT: "contact",
          MsgType.THRUSTER_CMD: "vehicle_cmd", MsgType.WRENCH_CMD: "vehicle_cmd"}  # fmt: skip


_REACHES = {t: tuple(n for n, subs in SUBSCRIPTIONS.items() if t in subs)
            for t in (*_TOPIC.values(), "state")}  # fmt: skip


class Node:
    """Base of the three nodes. ``out_dir`` None: nothing written (tests)."""

    name = ""
    peers: tuple[str, ...] = ()

    def __init__(self, cfg: RuntimeConfig, setup: RunSetup, transport, clock=None,
                 out_dir: Path | None = None) -> None:  # fmt: skip
        self.cfg, self.setup, self.tr = cfg, setup, transport
        self.clock = clock or MonotonicClock()
        self.out_dir = out_dir
        if out_dir is not None:
            out_dir.mkdir(parents=True, exist_ok=True)
        if not cfg.key_file:
            raise ValueError("runtime.key_file: missing (uvms up writes one; see docs/runtime.md)")
        key = read_key(cfg.key_file)
        self.enc = Encoder(self.name, key, cfg.session_id)
        self.dec = Decoder(key, cfg.session_id)
        self.dt_ns = round(setup.dt * 1e9)
        self.T_ns = setup.n_arm * self.dt_ns  # the communication period
        self.roles = RoleTable(self.name, self.enc.instance, cfg.peer_periods * self.T_ns)
        self.faults = FaultLog(
            None if out_dir is None else out_dir / "faults.jsonl", self.name, self._send_fault
        )
        self.last_heard: dict[str, int | None] = dict.fromkeys(self.peers)
        self.peer_state: dict[str, int | None] = dict.fromkeys(self.peers)
        self.tick = 0  # the plant tick of the newest state this node has
        self.stop = False  # set by a signal handler
        self.watch_from_ns: int | None = None  # peers watched from here (after the start)
        self.hb_next_ns: int | None = None
        self.hb_state = Heartbeat.WAITING
        self.reached_ns: dict[str, int] = {}  # peer -> when a message last went its way
        self.stats = LoopStats(setup.n_arm * setup.dt)
        self.compute_stats = ComputeStats()  # the law or plant step of each tick alone

    # -- messages ---------------------------------------------------------------------------
    @property
    def t_s(self) -> float:
        return self.tick * self.setup.dt

    def send(self, msg, tick: int | None = None) -> None:
        tick = self.tick if tick is None else tick
        now = self.clock.now_ns()
        self._put(_TOPIC[msg.TYPE], self.enc.encode(msg, tick, now), now)

    def send_state(self, msgs, tick: int | None = None) -> None:
        """Send ``msgs`` (a tick's wrench, odometry and joint state) as one datagram on the
        ``state`` topic: one message per subscriber, not one per message."""
        tick = self.tick if tick is None else tick
        now = self.clock.now_ns()
        self._put("state", b"".join(self.enc.encode(m, tick, now) for m in msgs), now)

    def _put(self, topic: str, data: bytes, now: int) -> None:
        """Send ``data`` on ``topic`` and note that its subscribers were reached at ``now``
        (the heartbeat skips a peer reached within the period)."""
        self.tr.send(topic, data)
        for p in _REACHES[topic]:
            self.reached_ns[p] = now

    def _send_fault(self, code: str, active: bool, text: str) -> None:
        self.send(Fault(code, active, text))

    max_per_poll = 256  # a flood cannot hold the loop: the rest waits for the next wake

    def poll(self, timeout_s: float = 0.0) -> None:
        """Receive what is waiting (the first up to timeout_s, at most ``max_per_poll``) and
        hand each valid message on."""
        data = self.tr.recv(timeout_s)
        n = 0
        while data is not None:
            for got in self.dec.decode_all(data):
                self._dispatch(*got)
            n += 1
            data = self.tr.recv(0.0) if n < self.max_per_poll else None

    def _dispatch(self, h, msg) -> None:
        peer = NODE_NAMES[h.node]
        now = self.clock.now_ns()
        why = self.roles.admit(peer, h.instance, now)
        if why == "self":
            return
        if why is not None:
            self.dec.accepted -= 1
            self.dec.drops[why] += 1
            self.faults.raise_("ROLE_CONFLICT", f"a second sender for {peer} (instance "
                               f"{h.instance:08x}) refused", self.t_s, now)  # fmt: skip
            return
        if peer in self.last_heard:
            self.last_heard[peer] = now
            code = f"PEER_LOST_{peer.upper()}"
            if code in self.faults.active:
                self.faults.clear(code, f"{peer} heard again", self.t_s, now)
        if h.type == MsgType.HEARTBEAT:
            if peer in self.peer_state:
                self.peer_state[peer] = msg.state
            if msg.state in (Heartbeat.FINISHED, Heartbeat.STOPPING):
                self.roles.end(peer)
        elif h.type == MsgType.FAULT_RESET:
            self.on_reset(msg)
        elif h.type == MsgType.FAULT:
            self.on_fault(peer, msg)
        else:
            self.on_message(h, msg)

    def on_message(self, h, msg) -> None:
        """A state or command message (subclasses)."""

    def on_fault(self, peer: str, msg: Fault) -> None:
        """A peer's fault raised or cleared (subclasses that care)."""

    def on_reset(self, msg: FaultReset) -> None:
        """An explicit fault reset (subclasses that latch)."""

    # -- scheduling ---------------------------------------------------------------------------
    realtime_hook = None  # set by uvms.runtime.runner.run_node: (re)apply nice, SCHED_FIFO ...
    _rt_next_ns = 0
    _rt_threads = 0

    def keep_realtime(self, now_ns: int) -> None:
        """Once a second: the transport starts threads as links come up (Zenoh: about ten more
        once the peers are connected); each new one gets the node's scheduling too."""
        if self.realtime_hook is None or now_ns < self._rt_next_ns:
            return
        self._rt_next_ns = now_ns + 1_000_000_000
        n = len(thread_ids())
        if n != self._rt_threads:
            self._rt_threads = n
            self.realtime_hook()

    # -- liveness ---------------------------------------------------------------------------
    def check_peers(self, now_ns: int) -> None:
        self.keep_realtime(now_ns)
        if self.watch_from_ns is None:
            return
        limit = self.cfg.peer_periods * self.T_ns
        for p in self.peers:
            if self.peer_state[p] in (Heartbeat.FINISHED, Heartbeat.STOPPING):
                continue
            last = self.last_heard[p]
            silence = now_ns - max(last or 0, self.watch_from_ns)
            if silence > limit:
                self.faults.raise_(
                    f"PEER_LOST_{p.upper()}",
                    f"{p} silent for {silence * 1e-6:.1f} ms (limit {limit * 1e-6:.1f} ms); "
                    f"what follows runs without it",
                    self.t_s, now_ns,
                )  # fmt: skip

    def heartbeat(self, now_ns: int) -> None:
        """Send a heartbeat every communication period, on absolute deadlines."""
        if self.hb_next_ns is None:
            self.hb_next_ns = now_ns
        if now_ns >= self.hb_next_ns:
            # a peer that got another message from this node within the period has heard it
            # (any valid message counts): the beat is sent only when some peer has not
            if not all(now_ns - self.reached_ns.get(p, -(1 << 62)) < self.T_ns
                       for p in self.peers):  # fmt: skip
                self.send(Heartbeat(self.hb_state))
            self.hb_next_ns += self.T_ns
            if now_ns >= self.hb_next_ns:  # fell behind: skip the missed beats, keep the grid
                self.hb_next_ns += ((now_ns - self.hb_next_ns) // self.T_ns + 1) * self.T_ns

    def wait_for_peers(self, running: bool = False) -> None:
        """Heartbeat until every peer has been heard (``wait_peers_s``), else RuntimeError.
        running: until every peer's heartbeat says RUNNING too, that is, each has heard all
        of its own peers and waits on the state: the plant's start barrier (a controller
        still connecting when the first states come would let the command watchdog latch;
        measured: an arm 67 ms late at a 1 ms period latched it at t = 24 ms)."""
        t_end = self.clock.now_ns() + round(self.cfg.wait_peers_s * 1e9)

        def waiting() -> list[str]:
            return [p for p in self.peers if self.last_heard[p] is None
                    or (running and self.peer_state[p] != Heartbeat.RUNNING)]  # fmt: skip

        while missing := waiting():
            now = self.clock.now_ns()
            if now > t_end or self.stop:
                unheard = [p for p in missing if self.last_heard[p] is None]
                why = (f"no word from {', '.join(unheard)}" if unheard
                       else f"{', '.join(missing)} not running")  # fmt: skip
                raise RuntimeError(f"{self.name}: {why} in {self.cfg.wait_peers_s} s")
            self.heartbeat(now)
            self.keep_realtime(now)
            self.poll(0.002)

    def announce(self, state: int, times: int = 3) -> None:
        """Tell the peers this node ends (repeated: UDP may lose one)."""
        for _ in range(times):
            self.send(Heartbeat(state))

    # -- results ----------------------------------------------------------------------------
    def timing(self) -> dict:
        """This node's timing figures and packet counts (timing.json): the loop's period and
        jitter, and ``compute_p50_s`` / ``compute_p99_s``, the time of each tick's own
        computation (None where there was none)."""
        return {
            "node": self.name,
            "pid": os.getpid(),
            "transport": self.cfg.transport,
            "nice": getattr(self, "nice", None),
            "realtime": getattr(self, "realtime", None),
            **self.stats.summary(),
            **self.compute_stats.summary(),
            "packets_accepted": self.dec.accepted,
            "packets_dropped": dict(self.dec.drops),
            "session": self.cfg.session,
            "instance": f"{self.enc.instance:08x}",
            "send_errors": getattr(self.tr, "send_errors", 0),
        }

    def tick_arrays(self) -> dict:
        """Each tick's start, lateness and compute time (ns; :meth:`LoopStats.arrays`,
        :meth:`ComputeStats.arrays`): what timing.json summarises, for finding a pattern
        such as a stall that comes once a second."""
        return {**self.stats.arrays(), **self.compute_stats.arrays()}

    def write_timing(self) -> None:
        """timing.json, and ticks.npz (:meth:`tick_arrays`), each written whole."""
        if self.out_dir is not None:
            write_text_atomic(self.out_dir / "timing.json", strict_json.dumps(self.timing()))
            with atomic_path(self.out_dir / "ticks.npz") as tmp, tmp.open("wb") as f:
                np.savez(f, **self.tick_arrays())

    def close(self) -> None:
        self.write_timing()
        self.faults.close()
