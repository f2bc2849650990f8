"""The vessel datagram formats, version 1 (unsigned) and 2 (signed), without sockets.

Little-endian (docs/vessel-bridge.md). Header (20 bytes): magic ``b"MASS"``, version u8,
kind u8, flags u16, sequence u32, stamp_ns i64. Version 2 then has key_id u8 and the signing
timestamp u64 [ns since the Unix epoch] (:mod:`.signing`). Then the kind's payload of
float64; version 2 then the truncated HMAC-SHA256 of every byte before it; then a crc32 u32
(``zlib.crc32`` of every byte before it). STATE (vessel -> bridge) is 72 / 97 bytes,
COMMAND (bridge -> vessel) 48 / 73, HEARTBEAT (both ways) 24 / 49 (version 1 / 2).

:func:`decode` checks, in this order, and raises :class:`DatagramError` at the first failure:
size (``oversized``, ``truncated``), magic, version (a version 1 datagram to a receiver with
keys is ``unsigned``), kind, length (``truncated``, ``bad_length``), checksum
(``bit_flipped``), then for version 2 the key id (``unknown_key``) and the MAC (``forged``),
then flags, finiteness. A corruption in transit fails the crc32 (``bit_flipped``); a
datagram with a right crc32 and a wrong MAC was made by someone without the key
(``forged``): a random corruption passes crc32 with a probability of 2^-32.
"""

from __future__ import annotations

import math
import struct
import zlib
from dataclasses import astuple, dataclass
from enum import IntEnum

from mass_control.bridge.signing import MAC_BYTES, KeyRing, Signer
from mass_sim.frames import enu_pose_from_ned, frd_from_flu

MAGIC = b"MASS"
VERSION_UNSIGNED = 1
VERSION_SIGNED = 2
MAX_DATAGRAM_BYTES = 512
FLAG_ENU_FLU = 0x0001  # bit 0: pose ENU, body velocities / wrench FLU; clear: NED / FRD
KNOWN_FLAGS = FLAG_ENU_FLU
SEQUENCE_MODULUS = 1 << 32

HEADER = struct.Struct("<4sBBHIq")
SIGNATURE = struct.Struct("<BQ")  # version 2, after the header: key_id, signing timestamp
TRAILER = struct.Struct("<I")
STATE_PAYLOAD = struct.Struct("<6d")
COMMAND_PAYLOAD = struct.Struct("<3d")

UNSIGNED_REASONS = ("oversized", "truncated", "bad_magic", "bad_version", "bad_kind",
                    "bad_length", "bit_flipped", "bad_flags", "non_finite")
SIGNED_REASONS = ("unsigned", "unknown_key", "forged")  # only a receiver with keys
REASONS = UNSIGNED_REASONS + SIGNED_REASONS


class Kind(IntEnum):
    """The datagram kinds of version 1."""

    STATE = 1
    COMMAND = 2
    HEARTBEAT = 3


@dataclass(frozen=True)
class State:
    """Earth pose x, y [m], yaw [rad] and body velocities u, v [m/s], r [rad/s].

    NED/FRD, or ENU/FLU when the datagram's flag bit 0 is set.
    """

    x: float
    y: float
    yaw: float
    u: float
    v: float
    r: float


@dataclass(frozen=True)
class Command:
    """Body wrench: surge X [N], sway Y [N], yaw moment N [N m]; FRD, or FLU with flag bit 0."""

    surge: float
    sway: float
    yaw: float


@dataclass(frozen=True)
class Heartbeat:
    """No payload: only says that the sender is alive."""


Payload = State | Command | Heartbeat


def swap_state_frames(state: State) -> State:
    """The same STATE in the other convention, NED/FRD <-> ENU/FLU (yaw wrapped to [-pi, pi)).

    An involution (mass_sim.frames): one function serves both directions.
    """
    x, y, yaw = enu_pose_from_ned((state.x, state.y, state.yaw))
    u, v, r = frd_from_flu((state.u, state.v, state.r))
    return State(x, y, yaw, u, v, r)


def swap_command_frames(command: Command) -> Command:
    """The same COMMAND wrench in the other body convention, FRD <-> FLU (an involution)."""
    return Command(*frd_from_flu((command.surge, command.sway, command.yaw)))


_PAYLOADS: dict[Kind, tuple[type, struct.Struct | None]] = {
    Kind.STATE: (State, STATE_PAYLOAD),
    Kind.COMMAND: (Command, COMMAND_PAYLOAD),
    Kind.HEARTBEAT: (Heartbeat, None),
}
_KIND_VALUES = frozenset(kind.value for kind in Kind)
MINIMUM_BYTES = HEADER.size + TRAILER.size  # the shortest datagram: an unsigned HEARTBEAT
SIGNED_HEADER_BYTES = HEADER.size + SIGNATURE.size


def datagram_bytes(kind: Kind, signed: bool = False) -> int:
    """The exact length of a datagram of ``kind``, version 2 if ``signed`` [bytes]."""
    payload = _PAYLOADS[kind][1]
    length = MINIMUM_BYTES + (payload.size if payload is not None else 0)
    return length + SIGNATURE.size + MAC_BYTES if signed else length


@dataclass(frozen=True)
class Datagram:
    """A decoded, checked datagram; ``key_id`` and ``signed_ns`` (the signing timestamp [ns
    since the Unix epoch]) are None for version 1."""

    kind: Kind
    sequence: int
    stamp_ns: int
    flags: int
    payload: Payload
    key_id: int | None = None
    signed_ns: int | None = None


class DatagramError(ValueError):
    """A received datagram is malformed; ``reason`` is one of :data:`REASONS`."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason


def seal(body: bytes, signer: Signer | None) -> bytes:
    """``body`` (header, signature fields if signed, payload) + the MAC if signed + crc32."""
    if signer is not None:
        body += signer.key.mac(body)
    return body + TRAILER.pack(zlib.crc32(body))


def _encode(kind: Kind, sequence: int, stamp_ns: int, flags: int, payload: Payload,
            signer: Signer | None) -> bytes:
    if not 0 <= sequence < SEQUENCE_MODULUS:
        raise ValueError(f"sequence {sequence} is not a u32")
    if not -(1 << 63) <= stamp_ns < 1 << 63:
        raise ValueError(f"stamp_ns {stamp_ns} is not an i64")
    if flags < 0 or flags & ~KNOWN_FLAGS:
        raise ValueError(f"flags {flags:#x} has bits other than {KNOWN_FLAGS:#x}")
    values = astuple(payload)
    if not all(math.isfinite(value) for value in values):
        raise ValueError(f"non-finite value in {payload}")
    version = VERSION_UNSIGNED if signer is None else VERSION_SIGNED
    body = HEADER.pack(MAGIC, version, kind, flags, sequence, stamp_ns)
    if signer is not None:
        body += SIGNATURE.pack(signer.key.key_id, signer.next_timestamp())
    layout = _PAYLOADS[kind][1]
    if layout is not None:
        body += layout.pack(*values)
    return seal(body, signer)


def encode_state(sequence: int, stamp_ns: int, state: State, flags: int = 0,
                 signer: Signer | None = None) -> bytes:
    """A STATE datagram; ``stamp_ns`` is the vessel's clock at the sample; version 2, signed
    with the signer's key and next timestamp, if a signer is given (so for every encoder).

    Raises ValueError for an out-of-range sequence or stamp, unknown flags or a non-finite value
    (nothing non-finite is ever put on the wire).
    """
    return _encode(Kind.STATE, sequence, stamp_ns, flags, state, signer)


def encode_command(sequence: int, stamp_ns: int, command: Command, flags: int = 0,
                   signer: Signer | None = None) -> bytes:
    """A COMMAND datagram; ``stamp_ns`` is the stamp of the STATE it answers (vessel clock)."""
    return _encode(Kind.COMMAND, sequence, stamp_ns, flags, command, signer)


def encode_heartbeat(sequence: int, stamp_ns: int, flags: int = 0,
                     signer: Signer | None = None) -> bytes:
    """A HEARTBEAT datagram; ``stamp_ns`` is the sender's clock."""
    return _encode(Kind.HEARTBEAT, sequence, stamp_ns, flags, Heartbeat(), signer)


def _check_version(version: int, keys: KeyRing | None) -> bool:
    """Whether the datagram is signed (version 2); DatagramError unless this receiver takes
    that version: version 1 without keys, version 2 with keys."""
    if keys is not None and version == VERSION_UNSIGNED:
        raise DatagramError("unsigned", "version 1 datagram to a receiver with keys")
    expected = VERSION_UNSIGNED if keys is None else VERSION_SIGNED
    if version != expected:
        raise DatagramError("bad_version", f"version {version}, expected {expected}")
    return keys is not None


def decode(datagram: bytes, keys: KeyRing | None = None) -> Datagram:
    """Check and decode one datagram, in the order of the module docstring: version 1 if
    ``keys`` is None, else version 2 signed with one of ``keys``."""
    size = len(datagram)
    if size > MAX_DATAGRAM_BYTES:
        raise DatagramError("oversized", f"{size} bytes > {MAX_DATAGRAM_BYTES}")
    if size < MINIMUM_BYTES:
        raise DatagramError("truncated", f"{size} bytes < {MINIMUM_BYTES}")
    magic, version, kind_value, flags, sequence, stamp_ns = HEADER.unpack_from(datagram)
    if magic != MAGIC:
        raise DatagramError("bad_magic", f"{magic!r} is not {MAGIC!r}")
    signed = _check_version(version, keys)
    if kind_value not in _KIND_VALUES:
        raise DatagramError("bad_kind", f"kind {kind_value}")
    kind = Kind(kind_value)
    expected = datagram_bytes(kind, signed)
    if size < expected:
        raise DatagramError("truncated", f"{kind.name} of {size} bytes < {expected}")
    if size > expected:
        raise DatagramError("bad_length", f"{kind.name} of {size} bytes > {expected}")
    (crc,) = TRAILER.unpack_from(datagram, size - TRAILER.size)
    if crc != zlib.crc32(datagram[:-TRAILER.size]):
        raise DatagramError("bit_flipped", f"crc32 {crc:#010x} does not match")
    key_id = signed_ns = None
    payload_offset = HEADER.size
    if signed:
        key_id, signed_ns = SIGNATURE.unpack_from(datagram, HEADER.size)
        _verify(datagram[:-TRAILER.size], key_id, keys)
        payload_offset = SIGNED_HEADER_BYTES
    if flags & ~KNOWN_FLAGS:
        raise DatagramError("bad_flags", f"flags {flags:#06x}")
    payload_type, layout = _PAYLOADS[kind]
    values = layout.unpack_from(datagram, payload_offset) if layout is not None else ()
    if not all(math.isfinite(value) for value in values):
        raise DatagramError("non_finite", f"{kind.name} payload {values}")
    return Datagram(kind, sequence, stamp_ns, flags, payload_type(*values), key_id, signed_ns)


def _verify(signed_part: bytes, key_id: int, keys: KeyRing) -> None:
    """DatagramError unless ``signed_part`` (all but the crc32) ends in key_id's MAC."""
    key = keys.get(key_id)
    if key is None:
        raise DatagramError("unknown_key", f"key id {key_id}, known {keys.key_ids}")
    if not key.verifies(signed_part[:-MAC_BYTES], signed_part[-MAC_BYTES:]):
        raise DatagramError("forged", f"MAC of key {key_id} does not match")


def sequence_newer(sequence: int, than: int) -> bool:
    """RFC 1982 serial-number order over u32: 0 < (sequence - than) mod 2^32 < 2^31.

    A distance of exactly 2^31 is undefined there and counts as not newer.
    """
    distance = (sequence - than) % SEQUENCE_MODULUS
    return 0 < distance < SEQUENCE_MODULUS // 2


class SequenceFilter:
    """Accepts only datagrams newer than the last accepted one (per sender).

    A repeated or older sequence is rejected as replayed; so is a datagram reordered behind a
    newer one (it arrives late, and a late state or command is of no use anyway).
    """

    def __init__(self) -> None:
        self.last: int | None = None

    def accept(self, sequence: int) -> bool:
        """Whether ``sequence`` is new; if so it becomes the last accepted one."""
        if self.last is not None and not sequence_newer(sequence, self.last):
            return False
        self.last = sequence
        return True

    def resync(self) -> None:
        """Forget the last sequence: the next datagram is accepted whatever its number."""
        self.last = None
