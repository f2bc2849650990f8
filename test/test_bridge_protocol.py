"""The vessel datagram format, version 1 (unsigned): layout, rejection reasons, fuzz, sequences.

Version 2 (signed) is test_bridge_signing.py.
"""

import math
import random
import socket
import struct
import time
import zlib

import pytest

from mass_control.bridge.protocol import (
    FLAG_ENU_FLU,
    MAX_DATAGRAM_BYTES,
    UNSIGNED_REASONS,
    Command,
    DatagramError,
    Heartbeat,
    Kind,
    SequenceFilter,
    State,
    decode,
    encode_command,
    encode_heartbeat,
    encode_state,
    sequence_newer,
    swap_command_frames,
    swap_state_frames,
)
from mass_control.bridge.udp_link import UdpLink

STATE = State(x=12.5, y=-3.25, yaw=-2.9, u=1.5, v=-0.25, r=0.0625)
COMMAND = Command(surge=150.0, sway=-20.0, yaw=3.5)


def _with_crc(body: bytes) -> bytes:
    return body + struct.pack("<I", zlib.crc32(body))


def _reason(datagram: bytes) -> str:
    with pytest.raises(DatagramError) as raised:
        decode(datagram)
    return raised.value.reason


def _valid_datagrams():
    return [encode_state(7, 123_456_789, STATE),
            encode_command(8, 123_456_789, COMMAND, FLAG_ENU_FLU),
            encode_heartbeat(9, -5)]


# --- layout and round trips -----------------------------------------------------------------


def test_lengths_are_72_48_and_24_bytes():
    assert [len(datagram) for datagram in _valid_datagrams()] == [72, 48, 24]


def test_state_layout_is_the_documented_little_endian_one():
    datagram = encode_state(0x01020304, -2, STATE, FLAG_ENU_FLU)
    assert datagram[:4] == b"MASS"
    assert datagram[4:8] == bytes([1, 1, 1, 0])  # version 1, kind STATE, flags 0x0001
    assert datagram[8:12] == bytes([4, 3, 2, 1])  # sequence, little-endian
    assert struct.unpack_from("<q", datagram, 12) == (-2,)
    assert struct.unpack_from("<6d", datagram, 20) == (12.5, -3.25, -2.9, 1.5, -0.25, 0.0625)
    assert struct.unpack_from("<I", datagram, 68) == (zlib.crc32(datagram[:68]),)


@pytest.mark.parametrize("flags", [0, FLAG_ENU_FLU])
def test_state_round_trip(flags):
    decoded = decode(encode_state(0xFFFFFFFF, 2**63 - 1, STATE, flags))
    assert (decoded.kind, decoded.sequence, decoded.stamp_ns, decoded.flags) == (
        Kind.STATE, 0xFFFFFFFF, 2**63 - 1, flags)
    assert decoded.payload == STATE


def test_command_round_trip():
    decoded = decode(encode_command(42, 1_000_000, COMMAND))
    assert (decoded.kind, decoded.sequence, decoded.stamp_ns, decoded.flags) == (
        Kind.COMMAND, 42, 1_000_000, 0)
    assert decoded.payload == COMMAND


def test_heartbeat_round_trip():
    decoded = decode(encode_heartbeat(0, -(2**63), FLAG_ENU_FLU))
    assert (decoded.kind, decoded.sequence, decoded.stamp_ns, decoded.flags) == (
        Kind.HEARTBEAT, 0, -(2**63), FLAG_ENU_FLU)
    assert decoded.payload == Heartbeat()


@pytest.mark.parametrize("call", [
    lambda: encode_state(2**32, 0, STATE),
    lambda: encode_state(-1, 0, STATE),
    lambda: encode_state(0, 2**63, STATE),
    lambda: encode_state(0, 0, STATE, flags=0x0002),
    lambda: encode_command(0, 0, Command(math.nan, 0.0, 0.0)),
    lambda: encode_state(0, 0, State(0.0, 0.0, math.inf, 0.0, 0.0, 0.0)),
])
def test_encoders_refuse_what_decode_would_reject(call):
    with pytest.raises(ValueError):
        call()


# --- every rejection reason -------------------------------------------------------------------


def test_every_reason_is_produced_by_a_crafted_datagram():
    state = encode_state(1, 2, STATE)
    header_of = lambda version=1, kind=1, flags=0: struct.pack(  # noqa: E731
        "<4sBBHIq", b"MASS", version, kind, flags, 1, 2)
    payload = struct.pack("<6d", *vars(STATE).values())
    crafted = {
        "oversized": bytes(600),
        "truncated": state[:-1],
        "bad_magic": b"SSAM" + state[4:],
        "bad_version": _with_crc(header_of(version=2) + payload),
        "bad_kind": _with_crc(header_of(kind=4) + payload),
        "bad_length": state + b"\x00",
        "bit_flipped": state[:30] + bytes([state[30] ^ 0x01]) + state[31:],
        "bad_flags": _with_crc(header_of(flags=0x0100) + payload),
        "non_finite": _with_crc(header_of() + struct.pack("<6d", 0, 0, math.nan, 0, 0, 0)),
    }
    assert sorted(crafted) == sorted(UNSIGNED_REASONS)
    assert {reason: _reason(datagram) for reason, datagram in crafted.items()} == {
        reason: reason for reason in crafted}


@pytest.mark.parametrize(("size", "reason"), [
    (0, "truncated"), (23, "truncated"), (512, "bad_length"), (513, "oversized")])
def test_size_limits(size, reason):
    # A MASS/v1/STATE header padded with zeros to ``size`` bytes.
    datagram = (struct.pack("<4sBBHIq", b"MASS", 1, 1, 0, 0, 0) + bytes(size))[:size]
    assert MAX_DATAGRAM_BYTES == 512
    assert _reason(datagram) == reason


def test_a_heartbeat_long_enough_for_a_command_is_bad_length():
    heartbeat = encode_heartbeat(1, 2)
    assert _reason(heartbeat[:-4] + bytes(24) + heartbeat[-4:]) == "bad_length"


def test_a_command_cut_to_a_heartbeat_length_is_truncated():
    command = encode_command(1, 2, COMMAND)
    assert _reason(command[:20] + command[-4:]) == "truncated"


def test_check_order_magic_before_version_before_kind_before_length():
    assert _reason(_with_crc(struct.pack("<4sBBHIq", b"XXXX", 9, 9, 0, 0, 0))) == "bad_magic"
    assert _reason(_with_crc(struct.pack("<4sBBHIq", b"MASS", 9, 9, 0, 0, 0))) == "bad_version"
    assert _reason(_with_crc(struct.pack("<4sBBHIq", b"MASS", 1, 9, 0, 0, 0))) == "bad_kind"
    # Right kind, wrong length: the length is checked before the checksum.
    assert _reason(encode_state(1, 2, STATE)[:-1]) == "truncated"


def test_checksum_is_checked_before_flags_and_finiteness():
    # A bad flag and a NaN behind a wrong crc: the crc error is what is reported.
    body = struct.pack("<4sBBHIq", b"MASS", 1, 2, 0x8000, 0, 0) + struct.pack("<3d", math.nan,
                                                                               0, 0)
    assert _reason(body + struct.pack("<I", zlib.crc32(body) ^ 1)) == "bit_flipped"
    assert _reason(_with_crc(body)) == "bad_flags"


# --- fuzz -------------------------------------------------------------------------------------


def test_random_bytes_raise_only_datagram_errors():
    rng = random.Random(1)
    reasons = set()
    for _ in range(10_000):
        length = rng.choice([rng.randrange(0, 100), rng.randrange(0, 700)])
        data = rng.randbytes(length)
        if rng.random() < 0.5 and length >= 6:  # half of them get past the magic check
            data = b"MASS" + bytes([rng.randrange(0, 3), rng.randrange(0, 5)]) + data[6:]
        try:
            decode(data)
        except DatagramError as error:
            reasons.add(error.reason)
        else:
            pytest.fail(f"random bytes decoded: {data!r}")
    # Lengths, magic, version and kind were all hit, and at least one datagram got to the crc.
    assert {"oversized", "truncated", "bad_magic", "bad_version", "bad_kind",
            "bit_flipped"} <= reasons


def test_every_single_bit_flip_of_a_valid_datagram_is_rejected():
    # crc32 detects every single-bit error; magic, version and kind are checked before it.
    rng = random.Random(2)
    valid = _valid_datagrams()
    for _ in range(10_000):
        datagram = bytearray(rng.choice(valid))
        bit = rng.randrange(8 * len(datagram))
        datagram[bit // 8] ^= 1 << (bit % 8)
        with pytest.raises(DatagramError):
            decode(bytes(datagram))


# --- frames helpers ---------------------------------------------------------------------------


def test_swapping_frames_twice_is_identity_and_once_is_enu_flu():
    enu = swap_state_frames(State(x=1.0, y=2.0, yaw=0.0, u=3.0, v=0.5, r=0.1))
    # NED (north 1, east 2, heading north) -> ENU (east 2, north 1, heading pi/2 from east).
    assert enu == State(x=2.0, y=1.0, yaw=math.pi / 2.0, u=3.0, v=-0.5, r=-0.1)
    assert swap_state_frames(enu) == pytest.approx(State(1.0, 2.0, 0.0, 3.0, 0.5, 0.1))
    assert swap_command_frames(COMMAND) == Command(150.0, 20.0, -3.5)
    assert swap_command_frames(swap_command_frames(COMMAND)) == COMMAND


# --- sequences --------------------------------------------------------------------------------


def test_serial_number_order_wraps_around():
    assert sequence_newer(1, 0)
    assert sequence_newer(0, 0xFFFFFFFF)
    assert sequence_newer(5, 0xFFFFFFF0)
    assert not sequence_newer(0xFFFFFFFF, 0)
    assert not sequence_newer(7, 7)
    assert sequence_newer(2**31 - 1, 0)
    assert not sequence_newer(2**31, 0)  # exactly half way: undefined, taken as not newer


def test_filter_accepts_a_wrap_and_rejects_replays_and_late_datagrams():
    sequences = SequenceFilter()
    results = [sequences.accept(n) for n in (0xFFFFFFFE, 0xFFFFFFFF, 0, 0, 0xFFFFFFFF, 3, 2, 4)]
    assert results == [True, True, True, False, False, True, False, True]
    assert sequences.last == 4


def test_resync_accepts_a_restarted_sender():
    sequences = SequenceFilter()
    assert sequences.accept(1000)
    assert not sequences.accept(0)
    sequences.resync()
    assert sequences.last is None
    assert sequences.accept(0)
    assert not sequences.accept(0)


# --- UdpLink on loopback ----------------------------------------------------------------------

LOOPBACK = ("127.0.0.1", 0)
TIMEOUT_NS = 500_000_000


@pytest.fixture
def raw_socket():
    """A plain UDP socket on loopback, to send what a link would never send."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(LOOPBACK)
        yield sock


def _receive(link, now_ns, expected, timeout_s=2.0):
    """Everything the link accepts until ``expected`` datagrams were read off its socket."""
    accepted, deadline = [], time.monotonic() + timeout_s
    while link.counters["received"] < expected and time.monotonic() < deadline:
        accepted += link.receive(now_ns)
        time.sleep(0.001)
    return accepted + link.receive(now_ns)


def test_two_links_exchange_every_kind():
    with UdpLink(LOOPBACK, timeout_ns=TIMEOUT_NS, keys=None) as bridge, \
            UdpLink(LOOPBACK, bridge.address, timeout_ns=TIMEOUT_NS, keys=None) as vessel:
        assert bridge.address[1] != 0 and bridge.peer is None
        assert vessel.send_state(1_000, STATE, FLAG_ENU_FLU)
        assert vessel.send_heartbeat(2_000)
        received = _receive(bridge, 10, expected=2)
        assert [(d.kind, d.sequence, d.stamp_ns, d.flags) for d in received] == [
            (Kind.STATE, 0, 1_000, FLAG_ENU_FLU), (Kind.HEARTBEAT, 1, 2_000, 0)]
        assert received[0].payload == STATE
        assert bridge.peer == vessel.address  # learned from the first valid datagram
        assert bridge.send_command(1_000, COMMAND) and bridge.send_heartbeat(3_000)
        received = _receive(vessel, 20, expected=2)
        assert [(d.kind, d.sequence, d.payload) for d in received] == [
            (Kind.COMMAND, 0, COMMAND), (Kind.HEARTBEAT, 1, Heartbeat())]
        assert (bridge.counters["accepted"], bridge.counters["sent"]) == (2, 2)
        assert (vessel.counters["accepted"], vessel.counters["sent"]) == (2, 2)


def test_malformed_datagrams_are_counted_by_reason_and_never_returned(raw_socket):
    state = encode_state(5, 1, STATE)
    header = struct.pack("<4sBBHIq", b"MASS", 1, 1, 0, 6, 1)
    malformed = {
        "oversized": bytes(3000),  # bigger than the receive buffer: still seen as oversized
        "truncated": state[:40],
        "bad_magic": b"mass" + state[4:],
        "bad_version": _with_crc(struct.pack("<4sBBHIq", b"MASS", 0, 1, 0, 6, 1)
                                 + state[20:-4]),
        "bad_kind": _with_crc(struct.pack("<4sBBHIq", b"MASS", 1, 0, 0, 6, 1) + state[20:-4]),
        "bad_length": state[:-4] + bytes(8) + state[-4:],
        "bit_flipped": state[:-1] + bytes([state[-1] ^ 0x80]),
        "bad_flags": _with_crc(struct.pack("<4sBBHIq", b"MASS", 1, 1, 2, 6, 1) + state[20:-4]),
        "non_finite": _with_crc(header + struct.pack("<6d", 0, 0, 0, math.inf, 0, 0)),
    }
    with UdpLink(LOOPBACK, raw_socket.getsockname(), timeout_ns=TIMEOUT_NS, keys=None) as link:
        for datagram in malformed.values():
            raw_socket.sendto(datagram, link.address)
        raw_socket.sendto(state, link.address)
        received = _receive(link, 0, expected=len(malformed) + 1)
        assert [(d.sequence, d.payload) for d in received] == [(5, STATE)]
        assert {reason: link.counters[reason] for reason in UNSIGNED_REASONS} == dict.fromkeys(
            UNSIGNED_REASONS, 1)
        assert (link.counters["received"], link.counters["accepted"]) == (10, 1)


def test_replayed_and_late_datagrams_are_counted_and_dropped(raw_socket):
    with UdpLink(LOOPBACK, raw_socket.getsockname(), timeout_ns=TIMEOUT_NS, keys=None) as link:
        for sequence in (10, 10, 12, 11, 13):  # a replay, then 11 arriving after 12
            raw_socket.sendto(encode_heartbeat(sequence, sequence), link.address)
        received = _receive(link, 0, expected=5)
        assert [d.sequence for d in received] == [10, 12, 13]
        assert (link.counters["replayed"], link.counters["accepted"]) == (2, 3)


def test_datagrams_from_another_address_are_dropped(raw_socket):
    with UdpLink(LOOPBACK, timeout_ns=TIMEOUT_NS, keys=None) as link, \
            socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as intruder:
        raw_socket.sendto(encode_heartbeat(0, 0), link.address)
        assert len(_receive(link, 0, expected=1)) == 1  # the peer is learned
        intruder.sendto(encode_heartbeat(1, 1), link.address)
        intruder.sendto(b"garbage", link.address)  # not even decoded
        assert _receive(link, 1, expected=3) == []
        assert link.counters["wrong_source"] == 2 and link.counters["truncated"] == 0
        assert link.peer == raw_socket.getsockname()


def test_a_configured_peer_is_never_replaced(raw_socket):
    with UdpLink(LOOPBACK, raw_socket.getsockname(), timeout_ns=TIMEOUT_NS, keys=None) as link, \
            socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as intruder:
        intruder.sendto(encode_heartbeat(0, 0), link.address)  # long after any timeout
        assert _receive(link, 10 * TIMEOUT_NS, expected=1) == []
        assert link.counters["wrong_source"] == 1 and link.peer == raw_socket.getsockname()


def test_a_learned_peer_is_learned_again_after_a_timeout(raw_socket):
    with UdpLink(LOOPBACK, timeout_ns=TIMEOUT_NS, keys=None) as link, \
            socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as restarted:
        restarted.bind(LOOPBACK)
        raw_socket.sendto(encode_heartbeat(50, 0), link.address)
        _receive(link, 0, expected=1)
        restarted.sendto(encode_heartbeat(0, 0), link.address)
        assert _receive(link, TIMEOUT_NS, expected=2) == []  # still within the timeout
        restarted.sendto(encode_heartbeat(1, 0), link.address)
        assert [d.sequence for d in _receive(link, TIMEOUT_NS + 1, expected=3)] == [1]
        assert link.peer == restarted.getsockname()
        assert (link.counters["wrong_source"], link.counters["resyncs"]) == (1, 1)


def test_peer_timeout_and_resync_after_a_restart(raw_socket):
    with UdpLink(LOOPBACK, raw_socket.getsockname(), timeout_ns=TIMEOUT_NS, keys=None) as link:
        assert not link.peer_alive(0)
        raw_socket.sendto(encode_heartbeat(1000, 0), link.address)
        _receive(link, 0, expected=1)
        assert link.peer_alive(TIMEOUT_NS) and not link.peer_alive(TIMEOUT_NS + 1)
        assert link.peer_alive(2 * TIMEOUT_NS, timeout_ns=2 * TIMEOUT_NS)
        # The peer restarts: its counter starts again at 0. Rejected while the link is alive,
        # and a rejected datagram does not keep the link alive.
        raw_socket.sendto(encode_heartbeat(0, 0), link.address)
        assert _receive(link, TIMEOUT_NS // 2, expected=2) == []
        assert link.counters["replayed"] == 1 and not link.peer_alive(TIMEOUT_NS + 1)
        raw_socket.sendto(encode_heartbeat(1, 0), link.address)
        assert [d.sequence for d in _receive(link, TIMEOUT_NS + 1, expected=3)] == [1]
        assert link.counters["resyncs"] == 1 and link.peer_alive(TIMEOUT_NS + 1)


def test_heartbeat_due_after_each_period():
    with UdpLink(LOOPBACK, timeout_ns=TIMEOUT_NS, keys=None) as link:
        assert link.heartbeat_due(0, 200)
        link.send_heartbeat(100)  # no peer yet: counted, not sent, but the period restarts
        assert not link.heartbeat_due(299, 200) and link.heartbeat_due(300, 200)
        assert (link.counters["no_peer"], link.counters["sent"]) == (1, 0)


def test_a_send_error_is_counted_not_raised(raw_socket):
    with UdpLink(LOOPBACK, raw_socket.getsockname(), timeout_ns=TIMEOUT_NS, keys=None) as link:
        assert not link.send(bytes(70_000))  # larger than any UDP datagram: EMSGSIZE
        assert (link.counters["send_errors"], link.counters["sent"]) == (1, 0)
        assert link.next_sequence() == 0  # raw sends take no sequence number
        assert link.send_heartbeat(0) and link.next_sequence() == 2
