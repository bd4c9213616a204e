"""Messages between the runtime's nodes: ROS-shaped, versioned, compact binary.

Every datagram is ``header | payload | mac``, little endian:

====== ======= ===========================================================================
offset size    field
====== ======= ===========================================================================
0      2       magic ``b"UV"``
2      1       version (:data:`VERSION`)
3      1       message type (:class:`MsgType`)
4      1       sender node id (:data:`NODE_IDS`): the role it speaks for
5      1       reserved, 0
6      2       payload length (bytes)
8      8       session: the run's id (``runtime.toml``); another run's message is refused
16     4       instance: random per start of the sender (its identity in the run)
20     4       sequence number, +1 per message of this type from this instance
24     8       stamp: the sender's ``time.monotonic_ns()`` when it sent
32     8       tick: the plant tick (of ``plant_dt_s``) the content belongs to
40     n       payload (below)
40+n   32      HMAC-SHA256 of bytes 0 .. 40+n with the run's key (:mod:`uvms.runtime.auth`)
====== ======= ===========================================================================

:class:`Decoder` drops (and counts by reason) anything oversized, truncated, malformed (bad
magic, length, type, a non-finite command (the arm's, the vehicle's: body velocity, thrusters,
wrench) or contact reference), of another version,
unauthenticated (a MAC that does not match: no key, another key, or bytes changed on the
way), of another session, or out of order (a sequence number not above the last one seen
from that instance and type). Which instance may speak for a role is the node's business
(:mod:`uvms.runtime.roles`).

A datagram may carry up to :data:`MAX_FRAMES` such frames back to back (each with its own
header and MAC; the payload length delimits them): the plant sends the state of a tick
(wrench, odometry, joints) as one datagram, so each subscriber gets one message per arm period,
not three. :meth:`Decoder.decode_all` splits it, and refuses the whole datagram when any frame
in it is dropped (bytes after a good frame are not signed by it).
"""

from __future__ import annotations

import os
import struct
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from uvms.runtime.auth import MAC_BYTES, Signer

__all__ = [
    "VERSION", "MAX_DATAGRAM", "NODE_IDS", "NODE_NAMES", "MsgType", "Header", "JointState",
    "WrenchStamped", "Odometry", "JointVelocityCommand", "BodyVelocityCommand", "Heartbeat",
    "Fault", "FaultReset", "ContactReference", "Message", "Encoder", "Decoder", "DROP_REASONS",
    "MAX_FRAMES", "ThrusterCommand", "WrenchCommand",
]  # fmt: skip

VERSION = 3  # 3: the full pose in Odometry, the thruster and wrench commands
MAX_DATAGRAM = 512  # one frame
MAX_FRAMES = 4  # frames in one datagram
NODE_IDS = {"plant": 1, "arm": 2, "vehicle": 3, "tool": 4}
NODE_NAMES = {v: k for k, v in NODE_IDS.items()}
_HEADER = struct.Struct("<2sBBBxHQIIqq")
_MAGIC = b"UV"
DROP_REASONS = ("oversized", "truncated", "malformed", "wrong_version", "unauthenticated",
                "wrong_session", "out_of_order", "role_conflict")


class MsgType(IntEnum):
    JOINT_STATE = 1
    WRENCH = 2
    ODOMETRY = 3
    ARM_CMD = 4
    VEHICLE_CMD = 5
    HEARTBEAT = 6
    FAULT = 7
    FAULT_RESET = 8
    CONTACT = 9
    THRUSTER_CMD = 10
    WRENCH_CMD = 11


@dataclass(frozen=True)
class Header:
    """type, sender node id, session (the run), instance (the sender's start), seq, stamp_ns
    (sender's monotonic clock), tick."""

    type: MsgType
    node: int
    session: int
    instance: int
    seq: int
    stamp_ns: int
    tick: int


@dataclass(frozen=True)
class JointState:
    """sensor_msgs/JointState: position (n,) rad, velocity (n,) rad/s; limited: a joint sat
    at a limit since the last message; io_fault: the arm's driver failed (ARM_IO_FAULT), the
    position is the last one read and the velocity zero. Flags byte: bit 0 limited, bit 1
    io_fault."""

    position: np.ndarray
    velocity: np.ndarray
    limited: bool = False
    io_fault: bool = False
    TYPE = MsgType.JOINT_STATE

    def payload(self) -> bytes:
        n = len(self.position)
        flags = int(self.limited) | int(self.io_fault) << 1
        return struct.pack(f"<BB{2 * n}d", n, flags, *self.position, *self.velocity)

    @classmethod
    def parse(cls, b: bytes) -> JointState:
        n = b[0]
        if len(b) != 2 + 16 * n or b[1] > 3:
            raise ValueError("JointState: bad length")
        v = np.array(struct.unpack_from(f"<{2 * n}d", b, 2))
        return cls(v[:n], v[n:], bool(b[1] & 1), bool(b[1] & 2))


@dataclass(frozen=True)
class WrenchStamped:
    """geometry_msgs/WrenchStamped in the wrist frame p: force (3,) N, torque (3,) N m about
    the wrist centre. saturated: bit i set when axis i (f then m) sat at its limit. count: the
    sensor's own sample counter; t_sample: the time of that sample (s, plant time), so the
    receiver judges the sample's age, not the message's (docs/safety.md)."""

    force: np.ndarray
    torque: np.ndarray
    saturated: int = 0
    count: int = -1  # -1: not known (then the message's tick dates the sample)
    t_sample: float = float("nan")
    TYPE = MsgType.WRENCH
    _S = struct.Struct("<6dBqd")  # (count, t_sample added at the end)

    def payload(self) -> bytes:
        return self._S.pack(*self.force, *self.torque, self.saturated, int(self.count),
                            float(self.t_sample))  # fmt: skip

    @classmethod
    def parse(cls, b: bytes) -> WrenchStamped:
        v = cls._S.unpack(b)
        return cls(np.array(v[:3]), np.array(v[3:6]), v[6], v[7], v[8])

    @property
    def wrench(self) -> np.ndarray:
        """(6,) [f; m]."""
        return np.concatenate((self.force, self.torque))


def _vec(a, n: int) -> np.ndarray:
    """a as a float64 array of n values (ValueError otherwise)."""
    v = np.asarray(a, dtype=float).reshape(-1)
    if v.size != n:
        raise ValueError(f"expected {n} values, got {v.size}")
    return v


@dataclass(frozen=True)
class Odometry:
    """nav_msgs/Odometry: the vehicle's measured pose and velocity, stamped t_nav (the time the
    pose was measured, s, plant time; docs/safety.md: older than vehicle.nav_stale_periods
    periods is invalid; NaN: not known, then the message's tick dates the pose).

    The full pose, what the nodes compute on: x_w (3,) the vehicle's origin (m, w), R_wv (9,)
    v into w (row-major), v_w (3,) the origin's velocity (m/s, w), omega_w (3,) the angular
    velocity (rad/s, w). Its planar part, for the planar platform and the log: eta = (x, y,
    phi) of D.1 (m, m, rad) and eta_dot (m/s, m/s, rad/s, w). Given eta and eta_dot only, the
    full pose is the planar one's (x, y, 0), R_wv(phi) (D.1), (x_dot, y_dot, 0), (0, 0,
    phi_dot). Non-finite values travel (a NaN pose is a navigation fault the kernels judge)."""

    eta: np.ndarray
    eta_dot: np.ndarray
    t_nav: float = float("nan")
    x_w: np.ndarray | None = None
    R_wv: np.ndarray | None = None
    v_w: np.ndarray | None = None
    omega_w: np.ndarray | None = None
    TYPE = MsgType.ODOMETRY
    _S = struct.Struct("<25d")  # eta, eta_dot, t_nav, x_w, R_wv, v_w, omega_w

    def __post_init__(self) -> None:
        e, ed = _vec(self.eta, 3), _vec(self.eta_dot, 3)
        sp, cp = np.sin(e[2]), np.cos(e[2])  # R_wv(phi) of D.1 (uvms.frames.R_wv)
        planar = {
            "x_w": (e[0], e[1], 0.0),
            "R_wv": (sp, cp, 0.0, -cp, sp, 0.0, 0.0, 0.0, 1.0),
            "v_w": (ed[0], ed[1], 0.0),
            "omega_w": (0.0, 0.0, ed[2]),
        }
        object.__setattr__(self, "eta", e)
        object.__setattr__(self, "eta_dot", ed)
        for name, default in planar.items():
            v = getattr(self, name)
            object.__setattr__(self, name, _vec(default if v is None else v, len(default)))

    def payload(self) -> bytes:
        return self._S.pack(*self.eta, *self.eta_dot, float(self.t_nav), *self.x_w, *self.R_wv,
                            *self.v_w, *self.omega_w)  # fmt: skip

    @classmethod
    def parse(cls, b: bytes) -> Odometry:
        v = np.array(cls._S.unpack(b))
        return cls(v[:3], v[3:6], float(v[6]), v[7:10], v[10:19], v[19:22], v[22:25])


@dataclass(frozen=True)
class JointVelocityCommand:
    """Joint velocity command u (n,) rad/s, computed from the state of the header's tick."""

    velocity: np.ndarray
    TYPE = MsgType.ARM_CMD

    def payload(self) -> bytes:
        n = len(self.velocity)
        return struct.pack(f"<B{n}d", n, *self.velocity)

    @classmethod
    def parse(cls, b: bytes) -> JointVelocityCommand:
        n = b[0]
        if len(b) != 1 + 8 * n:
            raise ValueError("JointVelocityCommand: bad length")
        v = np.array(struct.unpack_from(f"<{n}d", b, 1))
        if not np.all(np.isfinite(v)):
            raise ValueError("JointVelocityCommand: non-finite")
        return cls(v)


@dataclass(frozen=True)
class BodyVelocityCommand:
    """geometry_msgs/Twist, planar: body velocity nu = (u, v, r) in frame v (m/s, m/s, rad/s)
    of the emulated ROV, for the Nomad (fig. 3.5)."""

    nu: np.ndarray
    TYPE = MsgType.VEHICLE_CMD
    _S = struct.Struct("<3d")

    def payload(self) -> bytes:
        return self._S.pack(*self.nu)

    @classmethod
    def parse(cls, b: bytes) -> BodyVelocityCommand:
        v = np.array(cls._S.unpack(b))
        if not np.all(np.isfinite(v)):
            raise ValueError("BodyVelocityCommand: non-finite")
        return cls(v)


@dataclass(frozen=True)
class ThrusterCommand:
    """The thrusters' normalised commands thr_u (8,), in [-1, 1] (``rov.actuation =
    "thrusters"``: the vehicle controller's tau allocated by
    :func:`uvms.kernels.vehicle.allocate_thrusters`; the plant applies the curve, lag and
    failures; it clamps the range). Order: the thrusters of ``rov`` (uvms.vehicles.thrusters)."""

    thr_u: np.ndarray
    TYPE = MsgType.THRUSTER_CMD
    N = 8  # the BlueROV2 Heavy's (uvms.scenarios.schema.N_THRUSTERS)
    _S = struct.Struct("<8d")

    def payload(self) -> bytes:
        return self._S.pack(*self.thr_u)

    @classmethod
    def parse(cls, b: bytes) -> ThrusterCommand:
        v = np.array(cls._S.unpack(b))
        if not np.all(np.isfinite(v)):
            raise ValueError("ThrusterCommand: non-finite")
        return cls(v)


@dataclass(frozen=True)
class WrenchCommand:
    """The vehicle controller's control tau (6,) = [X, Y, Z; K, M, N] in frame v (N, N m),
    for ``rov.actuation = "wrench"`` (applied by the plant as it is)."""

    tau: np.ndarray
    TYPE = MsgType.WRENCH_CMD
    _S = struct.Struct("<6d")

    def payload(self) -> bytes:
        return self._S.pack(*self.tau)

    @classmethod
    def parse(cls, b: bytes) -> WrenchCommand:
        v = np.array(cls._S.unpack(b))
        if not np.all(np.isfinite(v)):
            raise ValueError("WrenchCommand: non-finite")
        return cls(v)


@dataclass(frozen=True)
class Heartbeat:
    """state: 0 waiting for peers, 1 running, 2 finished, 3 stopping (signal or error)."""

    state: int
    TYPE = MsgType.HEARTBEAT
    WAITING, RUNNING, FINISHED, STOPPING = 0, 1, 2, 3

    def payload(self) -> bytes:
        return bytes([self.state])

    @classmethod
    def parse(cls, b: bytes) -> Heartbeat:
        if len(b) != 1 or b[0] > 3:
            raise ValueError("Heartbeat: bad payload")
        return cls(b[0])


@dataclass(frozen=True)
class Fault:
    """A fault raised (active) or cleared: code (e.g. ``ARM_CMD_TIMEOUT``) and a short text."""

    code: str
    active: bool
    text: str = ""
    TYPE = MsgType.FAULT

    def payload(self) -> bytes:
        c, t = self.code.encode()[:40], self.text.encode()[:300]
        return bytes([int(self.active), len(c)]) + c + struct.pack("<H", len(t)) + t

    @classmethod
    def parse(cls, b: bytes) -> Fault:
        nc = b[1]
        (nt,) = struct.unpack_from("<H", b, 2 + nc)
        if len(b) != 4 + nc + nt or b[0] > 1:
            raise ValueError("Fault: bad length")
        return cls(b[2 : 2 + nc].decode(), bool(b[0]), b[4 + nc :].decode())


@dataclass(frozen=True)
class FaultReset:
    """Clear latched faults: code to clear, or "" for all."""

    code: str = ""
    TYPE = MsgType.FAULT_RESET

    def payload(self) -> bytes:
        return self.code.encode()[:40]

    @classmethod
    def parse(cls, b: bytes) -> FaultReset:
        return cls(b.decode())


@dataclass(frozen=True)
class ContactReference:
    """What the vehicle controller takes from the arm's contact coordination
    (``arm.coordination = "contact"``, docs/contact.md; the fields of
    :class:`uvms.kernels.contact_state.ContactState` after the arm tick of the header's
    tick): state (0 free motion .. 4 lost contact; in free motion the vehicle follows the
    task), x_ref (3,) the tangential reference point (w, m), normal (3,) the estimated outward
    unit normal (w), R_ref (9,) the orientation reference R_we^d (row-major). The vehicle's
    reference (4.48) is :func:`uvms.kernels.vehicle.contact_reference` of them."""

    state: int
    x_ref: np.ndarray
    normal: np.ndarray
    R_ref: np.ndarray
    TYPE = MsgType.CONTACT
    _S = struct.Struct("<B15d")
    N_STATES = 5  # free, approach, touch-down, contact, lost (kernels/contact_state)

    def payload(self) -> bytes:
        return self._S.pack(int(self.state), *self.x_ref, *self.normal, *self.R_ref)

    @classmethod
    def parse(cls, b: bytes) -> ContactReference:
        v = cls._S.unpack(b)
        x = np.array(v[1:])
        if v[0] >= cls.N_STATES or not np.all(np.isfinite(x)):
            raise ValueError("ContactReference: bad state or non-finite")
        return cls(v[0], x[0:3], x[3:6], x[6:15])

    @property
    def active(self) -> bool:
        """Whether the coordination holds the vehicle's reference (not in free motion)."""
        return self.state != 0


Message = (
    JointState | WrenchStamped | Odometry | JointVelocityCommand | BodyVelocityCommand
    | Heartbeat | Fault | FaultReset | ContactReference | ThrusterCommand | WrenchCommand
)  # fmt: skip
_CLASSES = {c.TYPE: c for c in (JointState, WrenchStamped, Odometry, JointVelocityCommand,
                                 BodyVelocityCommand, Heartbeat, Fault, FaultReset,
                                 ContactReference, ThrusterCommand, WrenchCommand)}  # fmt: skip


def _instance() -> int:
    return int.from_bytes(os.urandom(4), "little") or 1


@dataclass
class Encoder:
    """Frames messages from one node instance: numbers each type's messages from 1, signs each
    with ``key``. session: the run's id; instance: this start's (random)."""

    node: str
    key: bytes
    session: int
    instance: int = field(default_factory=_instance)
    seq: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self._signer = Signer(self.key)

    def encode(self, msg: Message, tick: int, stamp_ns: int) -> bytes:
        t = msg.TYPE
        self.seq[t] = seq = (self.seq.get(t, 0) + 1) & 0xFFFFFFFF
        body = msg.payload()
        data = _HEADER.pack(
            _MAGIC, VERSION, int(t), NODE_IDS[self.node], len(body), self.session,
            self.instance, seq, stamp_ns, tick,
        ) + body  # fmt: skip
        return data + self._signer.tag(data)


class Decoder:
    """Checks and parses datagrams of the run ``session`` signed with ``key``;
    ``drops[reason]`` counts what was refused."""

    def __init__(self, key: bytes, session: int) -> None:
        self.key, self.session = key, session
        self._signer = Signer(key)
        self.drops = dict.fromkeys(DROP_REASONS, 0)
        self.accepted = 0
        self._last: dict[tuple[int, int, int], int] = {}

    def decode(self, data: bytes) -> tuple[Header, Message] | None:
        """(header, message), or None when the datagram is dropped (and counted)."""
        reason, out = self._check(data)
        if reason:
            self.drops[reason] += 1
            return None
        self.accepted += 1
        return out

    def decode_all(self, data: bytes) -> list[tuple[Header, Message]]:
        """Every frame of a datagram of up to :data:`MAX_FRAMES` frames back to back, in
        order; [] when any of them is dropped (the datagram is refused whole, counted once
        by the first reason, as :meth:`decode` counts it)."""
        if len(data) > MAX_FRAMES * MAX_DATAGRAM:
            self.drops["oversized"] += 1
            return []
        out: list[tuple[Header, Message]] = []
        off, size = 0, len(data)
        while off < size:
            end = off + _HEADER.size + MAC_BYTES
            if end <= size:
                end += _HEADER.unpack_from(data, off)[4]  # + the payload length
            reason, got = self._check(data[off:end] if off or end < size else data)
            if reason or len(out) == MAX_FRAMES:
                self.drops[reason or "oversized"] += 1
                return []
            out.append(got)
            off = end
        self.accepted += len(out)
        return out

    def _check(self, data: bytes):
        if len(data) > MAX_DATAGRAM:
            return "oversized", None
        if len(data) < _HEADER.size + MAC_BYTES:
            return "truncated", None
        magic, version, typ, node, n, session, inst, seq, stamp, tick = _HEADER.unpack_from(data)
        if magic != _MAGIC:
            return "malformed", None
        if version != VERSION:
            return "wrong_version", None
        end = _HEADER.size + n
        if len(data) < end + MAC_BYTES:
            return "truncated", None
        if len(data) > end + MAC_BYTES:
            return "malformed", None
        if not self._signer.ok(data[:end], data[end:]):
            return "unauthenticated", None  # nothing past here is read from an unsigned frame
        if session != self.session:
            return "wrong_session", None
        if typ not in _CLASSES or node not in NODE_NAMES:
            return "malformed", None
        try:
            msg = _CLASSES[typ].parse(data[_HEADER.size : end])
        except (ValueError, struct.error, IndexError, UnicodeDecodeError):
            return "malformed", None
        key = (node, inst, typ)
        last = self._last.get(key)
        if last is not None and seq <= last:
            return "out_of_order", None
        self._last[key] = seq
        return None, (Header(MsgType(typ), node, session, inst, seq, stamp, tick), msg)
