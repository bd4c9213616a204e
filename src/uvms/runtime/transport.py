"""Transports: one interface, Zenoh (peer mode) or raw UDP as in the thesis (6.5).

A transport moves opaque datagrams by topic; the node encodes and decodes them
(:mod:`uvms.runtime.messages`), so a junk datagram on either transport is refused the same way.

Topics and who subscribes (:data:`SUBSCRIPTIONS`):

- ``state``: plant -> arm, vehicle (every arm period): the tick's wrench, odometry and joint
  state as one datagram (:data:`uvms.runtime.messages.MAX_FRAMES`)
- ``joint_state``, ``wrench``, ``odom``: the same messages one by one (a tool's, a test's)
- ``arm_cmd``: arm -> plant; ``vehicle_cmd``: vehicle -> plant
- ``contact``: arm -> vehicle (every arm period under the contact coordination): the
  coordination's reference for the vehicle (:class:`uvms.runtime.messages.ContactReference`)
- ``heartbeat``, ``fault``, ``reset``: everyone -> everyone

Zenoh: key ``{prefix}/{topic}``; each node listens on ``tcp/{host}:{port}`` and connects to
the others' endpoints, multicast and gossip scouting off (nothing leaves the listed hosts).
UDP: each node binds ``{host}:{port}``; a publish is one ``sendto`` per subscriber.
"""

from __future__ import annotations

import json
import queue
import select
import socket
from collections.abc import Mapping
from typing import Protocol

__all__ = ["TOPICS", "SUBSCRIPTIONS", "Transport", "UdpTransport", "ZenohTransport",
           "MemoryBus", "make_transport"]  # fmt: skip

TOPICS = ("state", "joint_state", "wrench", "odom", "arm_cmd", "vehicle_cmd", "contact",
          "heartbeat", "fault", "reset")  # fmt: skip
_ALL = ("heartbeat", "fault", "reset")
SUBSCRIPTIONS: dict[str, tuple[str, ...]] = {
    "plant": ("arm_cmd", "vehicle_cmd") + _ALL,
    "arm": ("state", "joint_state", "wrench", "odom") + _ALL,
    "vehicle": ("state", "joint_state", "wrench", "odom", "contact") + _ALL,
    "tool": TOPICS,
}


class Transport(Protocol):
    """send(topic, data); recv(timeout_s) -> bytes or None; close()."""

    def send(self, topic: str, data: bytes) -> None: ...

    def recv(self, timeout_s: float) -> bytes | None: ...

    def close(self) -> None: ...


class UdpTransport:
    """UDP datagrams on loopback or a LAN. endpoints: node name -> (host, port)."""

    def __init__(self, node: str, endpoints: Mapping[str, tuple[str, int]]) -> None:
        self.node = node
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self.sock.bind(tuple(endpoints[node]) if node in endpoints else ("0.0.0.0", 0))
        self.sock.setblocking(False)
        self.routes = {
            t: [tuple(endpoints[n]) for n, subs in SUBSCRIPTIONS.items()
                if t in subs and n != node and n in endpoints]
            for t in TOPICS
        }  # fmt: skip
        self.send_errors = 0

    def send(self, topic: str, data: bytes) -> None:
        for addr in self.routes[topic]:
            try:
                self.sock.sendto(data, addr)
            except OSError:  # peer not up yet (ICMP refused) or a full buffer: a lost packet
                self.send_errors += 1

    def recv(self, timeout_s: float) -> bytes | None:
        while True:
            try:
                return self.sock.recv(65536)
            except BlockingIOError:
                if timeout_s <= 0:
                    return None
                r, _, _ = select.select([self.sock], [], [], timeout_s)
                if not r:
                    return None
                timeout_s = 0.0
            except OSError:  # an ICMP error reported on the socket: nothing to read
                if timeout_s <= 0:
                    return None

    def close(self) -> None:
        self.sock.close()


class ZenohTransport:
    """Zenoh peer session; endpoints as for UDP (each node's listen port). tls_dir: the run's
    TLS material (:mod:`uvms.runtime.zenoh_tls`): then ``tls/`` links with client
    certificates and Zenoh's access control; None: plain ``tcp/``."""

    def __init__(
        self, node: str, endpoints: Mapping[str, tuple[str, int]], prefix: str = "uvms",
        tls_dir: str | None = None,
    ) -> None:  # fmt: skip
        import zenoh

        proto = "tls" if tls_dir else "tcp"

        def ep(hp: tuple[str, int]) -> str:
            return f"{proto}/{hp[0]}:{hp[1]}"

        conf = zenoh.Config()
        if tls_dir:
            from uvms.runtime.zenoh_tls import tls_inserts

            for key, value in tls_inserts(node, tls_dir).items():
                conf.insert_json5(key, value)
        conf.insert_json5("mode", '"peer"')
        conf.insert_json5("scouting/multicast/enabled", "false")
        conf.insert_json5("scouting/gossip/enabled", "false")
        listen = [ep(endpoints[node])] if node in endpoints else []  # a tool only connects
        conf.insert_json5("listen/endpoints", json.dumps(listen))
        others = [ep(hp) for n, hp in endpoints.items() if n != node]
        conf.insert_json5("connect/endpoints", json.dumps(others))
        self.session = zenoh.open(conf)
        self.queue: queue.SimpleQueue[bytes] = queue.SimpleQueue()
        self.prefix = prefix
        # the callback as Zenoh calls it by default, on a Python thread of its own: measured
        # against Callback(indirect=False), on Zenoh's network thread, which holds that thread
        # whenever the loop has the GIL (1 ms arm period, 15 s, twice each: jitter p99 0.41 and
        # 0.46 ms against 0.57 and 0.99 ms)
        self.subs = [
            self.session.declare_subscriber(f"{prefix}/{t}", self._on_sample)
            for t in SUBSCRIPTIONS[node]
        ]
        # express: each put goes out at once, not batched with others (Zenoh holds a batch
        # up to a millisecond otherwise: that was the p99 of the arm's lateness over Zenoh)
        self.pubs = {t: self.session.declare_publisher(f"{prefix}/{t}", express=True)
                     for t in TOPICS}  # fmt: skip
        self.send_errors = 0

    def _on_sample(self, sample) -> None:  # zenoh's thread
        self.queue.put(sample.payload.to_bytes())

    def send(self, topic: str, data: bytes) -> None:
        try:
            self.pubs[topic].put(data)
        except Exception:  # a closing session: count it as a lost packet
            self.send_errors += 1

    def recv(self, timeout_s: float) -> bytes | None:
        try:
            if timeout_s <= 0:
                return self.queue.get_nowait()
            return self.queue.get(timeout=timeout_s)
        except queue.Empty:
            return None

    def close(self) -> None:
        for s in self.subs:
            s.undeclare()
        self.session.close()


class MemoryBus:
    """In-process bus for tests: ``bus.transport(node)`` gives a node's end."""

    def __init__(self) -> None:
        self.queues: dict[str, queue.SimpleQueue[bytes]] = {}

    def transport(self, node: str) -> _MemoryTransport:
        self.queues[node] = queue.SimpleQueue()
        return _MemoryTransport(self, node)


class _MemoryTransport:
    def __init__(self, bus: MemoryBus, node: str) -> None:
        self.bus, self.node, self.send_errors = bus, node, 0

    def send(self, topic: str, data: bytes) -> None:
        for n, q in self.bus.queues.items():
            if n != self.node and topic in SUBSCRIPTIONS[n]:
                q.put(data)

    def recv(self, timeout_s: float) -> bytes | None:
        try:
            return self.bus.queues[self.node].get_nowait()
        except queue.Empty:
            return None

    def close(self) -> None:
        pass


def make_transport(kind: str, node: str, endpoints: Mapping[str, tuple[str, int]],
                   tls_dir: str | None = None) -> Transport:  # fmt: skip
    """A transport of ``kind`` ("zenoh" or "udp") for ``node`` (tls_dir: Zenoh's TLS)."""
    if kind == "zenoh":
        return ZenohTransport(node, endpoints, tls_dir=tls_dir or None)
    if kind == "udp":
        return UdpTransport(node, endpoints)
    raise ValueError(f"transport: expected 'zenoh' or 'udp', got {kind!r}")
