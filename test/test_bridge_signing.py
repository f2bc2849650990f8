"""The vessel datagram format, version 2 (signed): layout, MAC, every rejection reason with
exact counters, key rotation, replay by timestamp, fuzz; key files and their command."""

import hashlib
import hmac
import os
import socket
import struct
import subprocess
import sys
import time
import zlib

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_bridge_protocol import COMMAND, STATE

from mass_control.bridge.keys import link_keys, load_key_file, main, write_new_key_file
from mass_control.bridge.protocol import (
    REASONS,
    DatagramError,
    Heartbeat,
    Kind,
    datagram_bytes,
    decode,
    encode_command,
    encode_heartbeat,
    encode_state,
    seal,
)
from mass_control.bridge.signing import Key, KeyRing, ReplayFilter, Signer
from mass_control.bridge.udp_link import REJECTIONS, UdpLink
from mass_sim.validation import ConfigurationError

KEY_A = Key(7, bytes(range(32)))
KEY_B = Key(8, bytes(range(100, 132)))
RING = KeyRing((KEY_A,))
NOW_NS = 1_800_000_000 * 10**9  # a wall-clock time [ns since the Unix epoch], in 2027
REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class FakeClock:
    """A wall clock the test sets [ns]."""

    def __init__(self, now_ns=NOW_NS):
        self.now_ns = now_ns

    def __call__(self):
        return self.now_ns


def _signer(key=KEY_A, now_ns=NOW_NS):
    return Signer(key, FakeClock(now_ns))


def _reason(datagram, keys=RING):
    with pytest.raises(DatagramError) as raised:
        decode(datagram, keys)
    return raised.value.reason


# --- layout and round trips -------------------------------------------------------------------


def test_lengths_are_97_73_and_49_bytes():
    signer = _signer()
    datagrams = [encode_state(1, 2, STATE, 0, signer), encode_command(1, 2, COMMAND, 0, signer),
                 encode_heartbeat(1, 2, 0, signer)]
    assert [len(d) for d in datagrams] == [97, 73, 49]
    assert [datagram_bytes(kind, signed=True) for kind in Kind] == [97, 73, 49]


def test_state_layout_and_mac_are_the_documented_ones():
    datagram = encode_state(0x01020304, -2, STATE, 1, _signer(now_ns=NOW_NS))
    assert datagram[:4] == b"MASS" and datagram[4:8] == bytes([2, 1, 1, 0])
    assert datagram[8:12] == bytes([4, 3, 2, 1])
    assert struct.unpack_from("<q", datagram, 12) == (-2,)
    assert datagram[20] == 7  # key id
    assert struct.unpack_from("<Q", datagram, 21) == (NOW_NS,)
    assert struct.unpack_from("<6d", datagram, 29) == (12.5, -3.25, -2.9, 1.5, -0.25, 0.0625)
    # HMAC-SHA256 with the key over bytes 0..76, its first 16 bytes; crc32 over 0..92.
    expected_mac = hmac.new(bytes(range(32)), datagram[:77], hashlib.sha256).digest()[:16]
    assert datagram[77:93] == expected_mac
    assert struct.unpack_from("<I", datagram, 93) == (zlib.crc32(datagram[:93]),)


def test_round_trip_of_every_kind_carries_key_id_and_timestamp():
    signer = _signer()
    decoded = [decode(encode_state(5, 10, STATE, 1, signer), RING),
               decode(encode_command(6, 10, COMMAND, 0, signer), RING),
               decode(encode_heartbeat(7, -5, 0, signer), RING)]
    assert [(d.kind, d.sequence, d.stamp_ns, d.flags, d.payload) for d in decoded] == [
        (Kind.STATE, 5, 10, 1, STATE), (Kind.COMMAND, 6, 10, 0, COMMAND),
        (Kind.HEARTBEAT, 7, -5, 0, Heartbeat())]
    # The clock stands still: each timestamp is 1 ns after the last.
    assert [(d.key_id, d.signed_ns) for d in decoded] == [
        (7, NOW_NS), (7, NOW_NS + 1), (7, NOW_NS + 2)]


def test_signer_timestamps_strictly_increase_even_when_the_clock_steps_back():
    clock = FakeClock(1000)
    signer = Signer(KEY_A, clock)
    stamps = []
    for now in (1000, 1000, 5000, 3000, 6000):
        clock.now_ns = now
        stamps.append(signer.next_timestamp())
    assert stamps == [1000, 1001, 5000, 5001, 6000]


def test_keys_must_be_32_bytes_with_an_id_of_0_to_255():
    with pytest.raises(ValueError, match="31 bytes, expected 32"):
        Key(1, bytes(31))
    with pytest.raises(ValueError, match=r"not in 0\.\.255"):
        Key(256, bytes(32))
    assert "secret" not in repr(KEY_A) and "\\x00" not in repr(KEY_A)


# --- every rejection reason of decode ---------------------------------------------------------


def test_each_signed_reason_from_a_crafted_datagram():
    signer = _signer()
    good = encode_state(1, 2, STATE, 0, signer)
    wrong_secret = Key(7, bytes(32))  # the right key id, another secret: a forger's guess
    flipped = bytearray(good)
    flipped[40] ^= 0x04
    recomputed = bytes(flipped[:-4]) + struct.pack("<I", zlib.crc32(bytes(flipped[:-4])))
    assert _reason(encode_state(1, 2, STATE)) == "unsigned"  # version 1
    assert _reason(encode_state(1, 2, STATE, 0, _signer(KEY_B))) == "unknown_key"
    assert _reason(encode_state(1, 2, STATE, 0, _signer(wrong_secret))) == "forged"
    assert _reason(bytes(flipped)) == "bit_flipped"  # the crc32 catches a flip in transit
    assert _reason(recomputed) == "forged"  # a flip with the crc32 made right: only the MAC
    assert _reason(good[:-1]) == "truncated" and _reason(good + b"\0") == "bad_length"
    body = struct.pack("<4sBBHIqBQ", b"MASS", 2, 1, 0x0100, 1, 2, 7, NOW_NS)
    assert _reason(seal(body + struct.pack("<6d", *vars(STATE).values()), signer)) == \
        "bad_flags"
    body = struct.pack("<4sBBHIqBQ", b"MASS", 2, 2, 0, 1, 2, 7, NOW_NS)
    assert _reason(seal(body + struct.pack("<3d", 0.0, float("nan"), 0.0), signer)) == \
        "non_finite"
    assert _reason(seal(struct.pack("<4sBBHIqBQ", b"MASS", 3, 3, 0, 1, 2, 7, NOW_NS),
                        signer)) == "bad_version"
    # A version 1 receiver refuses version 2 by its version.
    assert _reason(good, keys=None) == "bad_version"


def test_key_id_is_checked_before_the_mac_and_the_crc_before_both():
    signer = _signer(KEY_B)
    foreign = bytearray(encode_heartbeat(1, 2, 0, signer))
    assert _reason(bytes(foreign)) == "unknown_key"
    foreign[-1] ^= 0x01
    assert _reason(bytes(foreign)) == "bit_flipped"


def test_every_prefix_of_a_valid_datagram_is_truncated():
    good = encode_command(3, 4, COMMAND, 0, _signer())
    assert {_reason(good[:n]) for n in range(len(good))} == {"truncated"}


def test_every_single_bit_flip_is_rejected():
    good = encode_state(3, 4, STATE, 0, _signer())
    reasons = set()
    for bit in range(8 * len(good)):
        flipped = bytearray(good)
        flipped[bit // 8] ^= 1 << (bit % 8)
        reasons.add(_reason(bytes(flipped)))
    # Version 2 -> 3, 0, 6, ...: bad_version (never 1, unsigned); kind 1 -> 3 (HEARTBEAT):
    # bad_length; anything after the kind: the crc32.
    assert reasons == {"bad_magic", "bad_version", "bad_kind", "bad_length", "bit_flipped"}


@settings(max_examples=3000, deadline=None)
@given(st.binary(max_size=700))
def test_random_bytes_raise_only_datagram_errors(data):
    with pytest.raises(DatagramError) as raised:
        decode(data, RING)
    assert raised.value.reason in REASONS


@settings(max_examples=3000, deadline=None)
@given(st.binary(min_size=29, max_size=120), st.sampled_from([1, 2, 3]))
def test_random_bodies_behind_a_valid_header_and_crc_are_never_accepted(tail, kind):
    # Past magic, version, kind and (when the length fits) the crc32: only key id and MAC.
    data = b"MASS" + bytes([2, kind]) + tail
    data = data[:-4] + struct.pack("<I", zlib.crc32(data[:-4]))
    with pytest.raises(DatagramError) as raised:
        decode(data, RING)
    assert raised.value.reason in {"truncated", "bad_length", "unknown_key", "forged"}


# --- the replay filter ------------------------------------------------------------------------


def test_replay_filter_is_per_key_and_refuses_old_and_far_timestamps():
    clock = FakeClock()
    replay = ReplayFilter(clock, window_ns=10**9)
    assert replay.check(7, NOW_NS) is None
    assert replay.check(7, NOW_NS) == "replayed"  # the same again
    assert replay.check(7, NOW_NS - 5) == "replayed"  # older
    assert replay.check(8, NOW_NS - 5) is None  # another key has its own last timestamp
    assert replay.check(7, NOW_NS + 1) is None
    assert replay.check(7, NOW_NS + 10**9 + 2) == "stale"  # more than the window ahead
    clock.now_ns = NOW_NS + 5 * 10**9
    assert replay.check(8, NOW_NS) == "stale"  # newer than key 8's last, but 5 s old
    assert replay.last_ns == {7: NOW_NS + 1, 8: NOW_NS - 5}


# --- UdpLink with keys, on loopback -----------------------------------------------------------

LOOPBACK = ("127.0.0.1", 0)
TIMEOUT_NS = 500_000_000


@pytest.fixture
def raw_socket():
    """A plain UDP socket on loopback: the peer, sending crafted bytes."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(LOOPBACK)
        yield sock


def _receive(link, expected, timeout_s=2.0):
    accepted, deadline = [], time.monotonic() + timeout_s
    while link.counters["received"] < expected and time.monotonic() < deadline:
        accepted += link.receive(0)
        time.sleep(0.001)
    return accepted + link.receive(0)


def test_two_signed_links_exchange_states_and_commands():
    with UdpLink(LOOPBACK, timeout_ns=TIMEOUT_NS, keys=RING) as bridge, \
            UdpLink(LOOPBACK, bridge.address, timeout_ns=TIMEOUT_NS, keys=RING) as vessel:
        assert vessel.send_state(1_000, STATE) and vessel.send_heartbeat(2_000)
        received = _receive(bridge, expected=2)
        assert [(d.kind, d.payload, d.key_id) for d in received] == [
            (Kind.STATE, STATE, 7), (Kind.HEARTBEAT, Heartbeat(), 7)]
        assert received[0].signed_ns < received[1].signed_ns
        assert abs(received[0].signed_ns - time.time_ns()) < 5 * 10**9  # the wall clock
        assert bridge.send_command(1_000, COMMAND)
        assert [d.payload for d in _receive(vessel, expected=1)] == [COMMAND]


def test_each_rejection_is_counted_by_reason_exactly(raw_socket):
    clock = FakeClock()
    signer = _signer(now_ns=NOW_NS)
    genuine = [encode_state(n, n, STATE, 0, signer) for n in range(3)]
    flipped = bytearray(genuine[1])
    flipped[50] ^= 0x80
    attacks = {
        "unsigned": [encode_state(10, 0, STATE), encode_heartbeat(11, 0)],
        "unknown_key": [encode_heartbeat(12, 0, 0, _signer(KEY_B))],
        "forged": [encode_command(13, 0, COMMAND, 0, _signer(Key(7, bytes(32))))] * 3,
        "bit_flipped": [bytes(flipped)],
        "replayed": [genuine[0], genuine[1], genuine[0]],
        "stale": [encode_heartbeat(14, 0, 0, _signer(now_ns=NOW_NS + 11 * 10**9))],
    }
    with UdpLink(LOOPBACK, raw_socket.getsockname(), timeout_ns=TIMEOUT_NS, keys=RING,
                 wall_clock=clock) as link:
        raw_socket.sendto(genuine[0], link.address)
        raw_socket.sendto(genuine[1], link.address)
        sent = 2
        for datagrams in attacks.values():
            for datagram in datagrams:
                raw_socket.sendto(datagram, link.address)
                sent += 1
        raw_socket.sendto(genuine[2], link.address)
        received = _receive(link, expected=sent + 1)
        counts = link.rejected()
    assert [d.sequence for d in received] == [0, 1, 2]
    expected = dict.fromkeys(REJECTIONS, 0) | {reason: len(d) for reason, d in attacks.items()}
    assert counts == expected
    assert link.counters["accepted"] == 3 and link.counters["resyncs"] == 0


def test_rotation_a_receiver_with_two_keys_accepts_both_and_signs_with_the_first(raw_socket):
    both = KeyRing((KEY_B, KEY_A))
    with UdpLink(LOOPBACK, raw_socket.getsockname(), timeout_ns=TIMEOUT_NS, keys=both) as link:
        raw_socket.sendto(encode_heartbeat(0, 0, 0, Signer(KEY_A)), link.address)
        raw_socket.sendto(encode_heartbeat(1, 0, 0, Signer(KEY_B)), link.address)
        raw_socket.sendto(encode_heartbeat(2, 0, 0, Signer(Key(9, bytes(32)))), link.address)
        received = _receive(link, expected=3)
        assert link.send_heartbeat(0)
        answer = raw_socket.recv(2048)
    assert [d.key_id for d in received] == [7, 8]
    assert link.counters["unknown_key"] == 1
    assert decode(answer, both).key_id == 8  # the first key of the ring signs
    assert _reason(answer, keys=RING) == "unknown_key"  # not yet rotated: refused, counted


def test_a_restarted_signed_peer_is_accepted_at_once(raw_socket):
    # Version 2 keeps no sequence filter: a peer restarting at sequence 0 goes on with newer
    # timestamps and is accepted within the link timeout (version 1 refuses it as replayed).
    with UdpLink(LOOPBACK, raw_socket.getsockname(), timeout_ns=TIMEOUT_NS, keys=RING) as link:
        raw_socket.sendto(encode_heartbeat(1000, 0, 0, Signer(KEY_A)), link.address)
        raw_socket.sendto(encode_heartbeat(0, 0, 0, Signer(KEY_A)), link.address)
        assert [d.sequence for d in _receive(link, expected=2)] == [1000, 0]


@settings(max_examples=500, deadline=None)
@given(st.lists(st.binary(max_size=200), max_size=20))
def test_no_exception_escapes_the_link_on_random_datagrams(datagrams):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sender:
        sender.bind(LOOPBACK)
        with UdpLink(LOOPBACK, sender.getsockname(), timeout_ns=TIMEOUT_NS,
                     keys=RING) as link:
            for datagram in datagrams:
                sender.sendto(datagram, link.address)
            assert _receive(link, expected=len(datagrams)) == []
            assert sum(link.rejected().values()) == link.counters["received"] == len(datagrams)


# --- key files --------------------------------------------------------------------------------


def _key_file(path, text, mode=0o600):
    path.write_text(text)
    path.chmod(mode)
    return path


def test_a_key_file_with_two_keys_loads_in_order(tmp_path):
    path = _key_file(tmp_path / "keys", f"# rotation\n\n8 {bytes(range(100, 132)).hex()}\n"
                                        f"  7 {bytes(range(32)).hex().upper()}  \n")
    assert load_key_file(path) == KeyRing((KEY_B, KEY_A))


@pytest.mark.parametrize(("text", "mode", "message"), [
    ("1 " + "00" * 32, 0o640, "accessible by group or others (mode 0640); refused: chmod 600"),
    ("1 " + "00" * 32, 0o604, "accessible by group or others (mode 0604)"),
    ("1 " + "00" * 31, 0o600, "line 1: key 1 is 31 bytes, expected 32 (64 hex digits)"),
    ("1 " + "zz" * 32, 0o600, "line 1: key 1 is not hexadecimal"),
    ("1\n", 0o600, "line 1: expected 'KEY_ID HEX64', got 1 field(s)"),
    ("x " + "00" * 32, 0o600, "line 1: expected 'KEY_ID HEX64'"),
    ("300 " + "00" * 32, 0o600, "line 1: key id 300 is not in 0..255"),
    ("# nothing\n", 0o600, "holds 0 keys, expected 1 or 2"),
    ("\n".join(f"{n} " + "00" * 32 for n in range(3)), 0o600, "holds 3 keys"),
    ("1 " + "00" * 32 + "\n1 " + "11" * 32, 0o600, "key ids [1, 1] repeat"),
])
def test_a_bad_key_file_is_refused_in_one_line(tmp_path, text, mode, message):
    path = _key_file(tmp_path / "keys", text, mode)
    with pytest.raises(ConfigurationError) as raised:
        load_key_file(path)
    assert message in str(raised.value) and "\n" not in str(raised.value)


def test_a_missing_key_file_says_how_to_make_one(tmp_path):
    with pytest.raises(ConfigurationError, match=r"does not exist \(make one with python -m "
                                                 r"mass_control\.bridge\.keys new"):
        load_key_file(tmp_path / "absent")


def test_a_link_needs_exactly_one_of_key_and_permission(tmp_path):
    path = str(_key_file(tmp_path / "keys", f"7 {bytes(range(32)).hex()}\n"))
    names = {"key_file_name": "--key-file", "allow_name": "--allow-unauthenticated"}
    assert link_keys(path, False, **names) == RING
    assert link_keys("", True, **names) is None
    with pytest.raises(ConfigurationError, match="no key: give --key-file"):
        link_keys("", False, **names)
    with pytest.raises(ConfigurationError, match="not both"):
        link_keys(path, True, **names)


def test_new_writes_a_private_key_file_that_loads_and_never_overwrites(tmp_path, capsys):
    path = tmp_path / "vessel.key"
    assert main(["new", str(path), "--key-id", "3"]) == 0
    assert (path.stat().st_mode & 0o777) == 0o600
    [key] = load_key_file(path).keys
    assert key.key_id == 3 and len(key.secret) == 32
    before = path.read_bytes()
    assert main(["new", str(path)]) == 2
    assert path.read_bytes() == before
    assert "cannot create" in capsys.readouterr().err
    write_new_key_file(tmp_path / "other", 1)
    assert load_key_file(tmp_path / "other").keys[0].secret != key.secret  # random


def test_new_as_a_command(tmp_path):
    path = tmp_path / "k"
    result = subprocess.run([sys.executable, "-m", "mass_control.bridge.keys", "new", str(path)],
                            cwd=REPO_ROOT, capture_output=True, text=True, timeout=60,
                            check=False)
    assert result.returncode == 0, result.stderr
    assert result.stdout == f"{path}: key id 1, mode 0600\n"
    assert load_key_file(path).key_ids == [1]
