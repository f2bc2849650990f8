"""Message signing of protocol version 2 (docs/vessel-bridge.md): keys, MACs, timestamps, replay.

A datagram is signed with one pre-shared 32-byte key, named on the wire by its key id (u8):
the MAC is HMAC-SHA256 over header and payload, truncated to its first :data:`MAC_BYTES`
bytes (RFC 4868's HMAC-SHA-256-128). Every signed datagram carries the signer's timestamp
[ns since the Unix epoch, the sender's CLOCK_REALTIME], strictly increasing per signer; a
receiver accepts a key's datagram only if its timestamp is newer than the last one accepted
with that key and within :data:`FRESHNESS_WINDOW_NS` of its own clock.
"""

from __future__ import annotations

import hashlib
import hmac
import time
from collections.abc import Callable
from dataclasses import dataclass, field

KEY_BYTES = 32
MAC_BYTES = 16
MAX_KEY_ID = 255
FRESHNESS_WINDOW_NS = 10_000_000_000  # 10 s: NTP-synchronised hosts are well within it
WallClock = Callable[[], int]


@dataclass(frozen=True)
class Key:
    """A pre-shared key: its id on the wire (0..255) and its 32 secret bytes (never shown)."""

    key_id: int
    secret: bytes = field(repr=False)

    def __post_init__(self) -> None:
        if not 0 <= self.key_id <= MAX_KEY_ID:
            raise ValueError(f"key id {self.key_id} is not in 0..{MAX_KEY_ID}")
        if len(self.secret) != KEY_BYTES:
            raise ValueError(f"key {self.key_id} is {len(self.secret)} bytes, "
                             f"expected {KEY_BYTES}")

    def mac(self, body: bytes) -> bytes:
        """The truncated HMAC-SHA256 of ``body`` [MAC_BYTES bytes]."""
        return hmac.new(self.secret, body, hashlib.sha256).digest()[:MAC_BYTES]

    def verifies(self, body: bytes, mac: bytes) -> bool:
        """Whether ``mac`` is this key's MAC of ``body`` (constant-time comparison)."""
        return hmac.compare_digest(self.mac(body), mac)


@dataclass(frozen=True)
class KeyRing:
    """The keys a link end holds: it signs with the first and accepts any of them."""

    keys: tuple[Key, ...]

    def __post_init__(self) -> None:
        if not self.keys:
            raise ValueError("a key ring needs at least one key")
        ids = [key.key_id for key in self.keys]
        if len(set(ids)) != len(ids):
            raise ValueError(f"key ids {ids} repeat")

    @property
    def signing(self) -> Key:
        """The key this end signs with: the first."""
        return self.keys[0]

    @property
    def key_ids(self) -> list[int]:
        """The ids of every key, the signing one first."""
        return [key.key_id for key in self.keys]

    def get(self, key_id: int) -> Key | None:
        """The key called ``key_id``, or None if this end does not hold it."""
        return next((key for key in self.keys if key.key_id == key_id), None)


class Signer:
    """Signs with one key; each timestamp is the wall clock, or 1 ns after the last if the
    clock did not advance (or stepped back), so the timestamps strictly increase."""

    def __init__(self, key: Key, clock: WallClock = time.time_ns) -> None:
        self.key, self._clock = key, clock
        self._last_ns: int | None = None

    def next_timestamp(self) -> int:
        """The timestamp of the next signed datagram [ns since the Unix epoch]."""
        now_ns = self._clock()
        if self._last_ns is not None and now_ns <= self._last_ns:
            now_ns = self._last_ns + 1
        self._last_ns = now_ns
        return now_ns


class ReplayFilter:
    """Per key id, the timestamp of the last accepted datagram; refuses what is not newer
    (``replayed``) and what is more than ``window_ns`` off this end's clock (``stale``)."""

    def __init__(self, clock: WallClock = time.time_ns,
                 window_ns: int = FRESHNESS_WINDOW_NS) -> None:
        self._clock, self.window_ns = clock, window_ns
        self.last_ns: dict[int, int] = {}

    def check(self, key_id: int, timestamp_ns: int) -> str | None:
        """None, and the timestamp becomes the key's last, if it is new; else the reason."""
        last = self.last_ns.get(key_id)
        if last is not None and timestamp_ns <= last:
            return "replayed"
        if abs(timestamp_ns - self._clock()) > self.window_ns:
            return "stale"
        self.last_ns[key_id] = timestamp_ns
        return None
