"""Framing: every message round-trips; junk, truncated, oversized, wrong-version and
out-of-order datagrams are dropped and counted by reason, never returned."""

from __future__ import annotations

import hashlib
import hmac
import os
import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uvms.runtime.messages import (
    MAX_DATAGRAM,
    MAX_FRAMES,
    BodyVelocityCommand,
    ContactReference,
    Decoder,
    Encoder,
    Fault,
    FaultReset,
    Heartbeat,
    JointState,
    JointVelocityCommand,
    Odometry,
    ThrusterCommand,
    WrenchCommand,
    WrenchStamped,
)

KEY = os.urandom(32)
S = 0x1122334455667788
I3 = np.eye(3)


def enc_(node, instance=None):
    return Encoder(node, KEY, S) if instance is None else Encoder(node, KEY, S, instance)


def dec_():
    return Decoder(KEY, S)


MSGS = [
    JointState(np.arange(6) * 0.1, -np.arange(6) * 0.01, True),
    WrenchStamped(np.array([1.0, -2.0, -10.5]), np.array([0.1, 0.2, 0.3]), 0b100, 4567, 1.25),
    Odometry(np.array([0.1, -0.2, 0.3]), np.array([0.01, 0.02, -0.03]), 1.12),
    JointVelocityCommand(np.linspace(-1, 1, 6)),
    BodyVelocityCommand(np.array([0.01, -0.02, 0.003])),
    Heartbeat(Heartbeat.RUNNING),
    Fault("ARM_CMD_TIMEOUT", True, "no arm command for 4 periods"),
    FaultReset("ARM_CMD_LATCHED"),
    ContactReference(3, np.array([0.7, -0.1, 0.03]), np.array([-0.93, -0.34, 0.14]),
                     np.linspace(-1, 1, 9)),  # fmt: skip
]
# issue 22's: the full pose, the thrusters' and the wrench command, a 4-joint arm
MSGS_POSE = [
    # the full pose of a 6-DOF vehicle (a rotation about x_w by 0.2 rad), the planar part apart
    Odometry(np.array([-0.5, 0.57, 1.5708]), np.array([0.01, 0.0, 0.002]), 2.5,
             np.array([-0.5, 0.57, -2.045]),
             np.array([[1, 0, 0], [0, np.cos(0.2), -np.sin(0.2)], [0, np.sin(0.2), np.cos(0.2)]]),
             np.array([0.01, 0.0, -0.003]), np.array([0.001, -0.002, 0.002])),  # fmt: skip
    ThrusterCommand(np.array([0.3, -0.3, 1.0, -1.0, 0.0, 0.05, -0.05, 0.7])),
    WrenchCommand(np.array([1.5, -2.0, 30.0, 0.1, -0.2, 0.3])),
    JointState(np.arange(4) * 0.1, -np.arange(4) * 0.01),  # the Reach Alpha 5's four joints
    JointVelocityCommand(np.linspace(-0.5, 0.5, 4)),
]


def _same(a, b) -> bool:
    for k, v in vars(a).items():
        w = getattr(b, k)
        if isinstance(v, np.ndarray):
            if not np.array_equal(v, w):
                return False
        elif v != w:
            return False
    return type(a) is type(b)


@pytest.mark.parametrize("msg", MSGS + MSGS_POSE, ids=lambda m: type(m).__name__)
def test_round_trip(msg):
    enc, dec = enc_("plant", instance=7), dec_()
    data = enc.encode(msg, tick=1234, stamp_ns=99)
    assert len(data) <= MAX_DATAGRAM
    h, back = dec.decode(data)
    assert _same(msg, back)
    assert (h.node, h.session, h.instance, h.seq, h.stamp_ns, h.tick) == (1, S, 7, 1, 99, 1234)
    assert h.type == msg.TYPE


def _reframe(data: bytes, body_change) -> bytes:
    """Change the datagram and sign it again (so only the intended defect remains)."""
    body = bytes(body_change(bytearray(data[:-32])))
    return body + hmac.new(KEY, body, hashlib.sha256).digest()


def test_each_defect_is_dropped_and_counted():
    enc, dec = enc_("arm"), dec_()
    good = enc.encode(JointVelocityCommand(np.ones(6)), 7, 0)
    cases = {
        "oversized": good + b"\0" * MAX_DATAGRAM,
        "truncated": [good[:10], good[:-1], good[:40]],
        "malformed": [
            b"XX" + good[2:],  # magic
            _reframe(good, lambda b: b.__setitem__(3, 99) or b),  # unknown type
            good + b"\0",  # trailing byte
            enc.encode(JointVelocityCommand(np.array([np.nan] * 6)), 14, 0),  # NaN command
            # a contact reference with a NaN normal, or a contact state that does not exist
            enc.encode(ContactReference(3, I3[0], np.array([np.nan, 0, 0]), I3.ravel()), 21, 0),
            enc.encode(ContactReference(5, I3[0], I3[0], I3.ravel()), 28, 0),
            # a non-finite thruster or wrench command
            enc.encode(ThrusterCommand(np.array([0.0] * 7 + [np.inf])), 35, 0),
            enc.encode(WrenchCommand(np.array([np.nan] + [0.0] * 5)), 42, 0),
        ],
        "wrong_version": _reframe(good, lambda b: b.__setitem__(2, 1) or b),
        "unauthenticated": [
            good[:-1] + bytes([good[-1] ^ 1]),  # the MAC
            good[:41] + bytes([good[41] ^ 0x40]) + good[42:],  # a flipped payload bit
            Encoder("arm", os.urandom(32), S).encode(JointVelocityCommand(np.ones(6)), 7, 0),
            # the old framing (CRC-32, no key) in the new header: no MAC, no entry
            good[:-32] + struct.pack("<I", 0) + b"\0" * 28,
        ],
        "wrong_session": Encoder("arm", KEY, S + 1).encode(JointVelocityCommand(np.ones(6)), 7, 0),
    }
    for reason, items in cases.items():
        for item in items if isinstance(items, list) else [items]:
            before = dict(dec.drops)
            assert dec.decode(item) is None, reason
            assert dec.drops[reason] == before[reason] + 1, reason
    assert dec.decode(good) is not None  # the intact one still passes after all that


def test_out_of_order_and_duplicates_are_dropped_a_new_instance_is_not():
    enc, dec = enc_("arm", instance=1), dec_()
    first = enc.encode(JointVelocityCommand(np.ones(6)), 7, 0)
    second = enc.encode(JointVelocityCommand(np.ones(6)), 14, 0)
    assert dec.decode(second) is not None
    assert dec.decode(first) is None  # older sequence number
    assert dec.decode(second) is None  # duplicate
    assert dec.drops["out_of_order"] == 2
    # other message types keep their own sequence
    assert dec.decode(enc.encode(Heartbeat(1), 14, 0)) is not None
    restarted = enc_("arm", instance=2)  # the node restarted: its numbering starts again
    assert dec.decode(restarted.encode(JointVelocityCommand(np.ones(6)), 21, 0)) is not None


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=2 * MAX_DATAGRAM))
def test_random_junk_is_never_accepted(junk):
    dec = dec_()
    assert dec.decode(junk) is None
    assert sum(dec.drops.values()) == 1


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 200), st.integers(0, 255))
def test_any_single_byte_change_is_refused(pos, value):
    enc = enc_("plant")
    data = bytearray(enc.encode(WrenchStamped(np.ones(3), np.ones(3)), 7, 5))
    pos %= len(data)
    if data[pos] == value:
        return
    data[pos] = value
    assert dec_().decode(bytes(data)) is None


def test_the_mac_is_rfc_2104_hmac_sha256_of_the_frame():
    """An independent HMAC (hashlib over the pads, RFC 2104) of bytes 0 .. 40+n matches the tag."""
    data = enc_("arm").encode(JointVelocityCommand(np.ones(6)), 7, 0)
    k = KEY.ljust(64, b"\0")
    inner = hashlib.sha256(bytes(b ^ 0x36 for b in k) + data[:-32]).digest()
    assert data[-32:] == hashlib.sha256(bytes(b ^ 0x5C for b in k) + inner).digest()


def test_a_datagram_of_several_frames_comes_apart_in_order_or_is_refused_whole():
    enc = enc_("plant")
    state = MSGS[1], MSGS[2], MSGS[0]  # the plant's state of a tick: wrench, odometry, joints
    bundle = b"".join(enc.encode(m, 40, 5) for m in state)
    dec = dec_()
    got = dec.decode_all(bundle)
    assert [type(m) for _, m in got] == [type(m) for m in state]
    assert all(_same(a, b) for (_, a), b in zip(got, state, strict=True))
    assert [h.tick for h, _ in got] == [40] * 3 and dec.accepted == 3
    # one byte changed in the last frame: nothing of the datagram is returned
    fresh = b"".join(enc.encode(m, 41, 6) for m in state)
    tampered = fresh[:-1] + bytes([fresh[-1] ^ 1])
    assert dec.decode_all(tampered) == [] and dec.drops["unauthenticated"] == 1
    # bytes after the last frame are not signed by it: refused whole
    assert dec.decode_all(b"".join(enc.encode(m, 42, 7) for m in state) + b"\0") == []
    assert dec.drops["truncated"] == 1
    # at most MAX_FRAMES frames in one datagram
    many = b"".join(enc.encode(Heartbeat(1), 43, 8) for _ in range(MAX_FRAMES + 1))
    assert dec.decode_all(many) == [] and dec.drops["oversized"] == 1
    assert dec.accepted == 3


def test_the_contact_reference_is_the_coordinations_fields_in_one_frame():
    """121 bytes of payload: the state (u8), x_ref, normal and R_ref (15 f64), as
    docs/runtime.md lays them out; in free motion (state 0) it does not hold the vehicle."""
    m = MSGS[-1]
    body = m.payload()
    assert len(body) == 1 + 15 * 8
    assert struct.unpack("<B15d", body) == (3, *m.x_ref, *m.normal, *m.R_ref)
    assert m.active and not ContactReference(0, m.x_ref, m.normal, m.R_ref).active


def test_odometry_of_the_planar_pose_is_its_full_pose():
    """Given eta and eta_dot only (the planar platform), the full pose is (x, y, 0), R_wv(phi)
    of D.1, (x_dot, y_dot, 0), (0, 0, phi_dot): what the nodes computed on before."""
    from uvms.frames import R_wv

    o = Odometry(np.array([0.4, -0.3, 2.0]), np.array([0.1, 0.2, -0.05]), 0.5)
    assert np.array_equal(o.x_w, [0.4, -0.3, 0.0])
    assert np.allclose(o.R_wv, R_wv(2.0).ravel(), atol=1e-15)
    assert np.array_equal(o.v_w, [0.1, 0.2, 0.0]) and np.array_equal(o.omega_w, [0, 0, -0.05])
    with pytest.raises(ValueError):
        Odometry(np.zeros(3), np.zeros(3), 0.0, np.zeros(2))  # x_w of 2 values


def test_a_non_finite_pose_travels_for_the_kernels_to_judge():
    """A NaN pose is a navigation fault (NAV_INVALID, the kernels' verdict), not a bad frame."""
    enc, dec = enc_("plant"), dec_()
    nan3 = np.full(3, np.nan)
    h, back = dec.decode(enc.encode(Odometry(nan3, nan3, 0.0, nan3, np.full(9, np.nan), nan3,
                                             nan3), 7, 0))  # fmt: skip
    assert np.all(np.isnan(back.x_w)) and np.all(np.isnan(back.R_wv))


def test_the_state_of_a_tick_fits_one_datagram():
    """Wrench, the full-pose odometry and six joints: one datagram of three frames."""
    enc, dec = enc_("plant"), dec_()
    frames = [enc.encode(m, 7, 0) for m in (MSGS[1], MSGS_POSE[0], MSGS[0])]
    assert all(len(f) <= MAX_DATAGRAM for f in frames)
    got = dec.decode_all(b"".join(frames))
    assert [type(m) for _, m in got] == [WrenchStamped, Odometry, JointState]
