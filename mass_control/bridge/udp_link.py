"""One end of the vessel link: a non-blocking UDP socket speaking :mod:`.protocol`.

The link numbers (and, given keys, signs) what it sends, drops what it receives unless it is
well formed, from the peer, authentic (given keys) and new, and counts every drop by reason.
It never raises on what the network delivers. With keys it speaks version 2 and a datagram
is new if its signed timestamp is (:class:`.signing.ReplayFilter`); without, version 1 and
its sequence number must be (:class:`.protocol.SequenceFilter`). Times are integer
nanoseconds on the caller's monotonic clock, signing timestamps on the wall clock; IPv4 only.
"""

from __future__ import annotations

import socket
import time
from types import TracebackType

from mass_control.bridge.protocol import (
    REASONS,
    SEQUENCE_MODULUS,
    Command,
    Datagram,
    DatagramError,
    SequenceFilter,
    State,
    decode,
    encode_command,
    encode_heartbeat,
    encode_state,
)
from mass_control.bridge.signing import KeyRing, ReplayFilter, Signer, WallClock

Address = tuple[str, int]

RECEIVE_BUFFER_BYTES = 2048  # > MAX_DATAGRAM_BYTES, so that an oversized datagram shows
MAX_DATAGRAMS_PER_RECEIVE = 1024  # a flood cannot hold the caller's loop in receive()
REJECTIONS = (*REASONS, "replayed", "stale", "wrong_source")  # every reason a datagram is dropped
COUNTERS = ("received", "accepted", *REJECTIONS, "resyncs", "receive_errors", "sent",
            "send_errors", "no_peer")


def resolve(address: Address) -> Address:
    """(dotted IPv4, port) of a (host name or IPv4, port), as recvfrom reports sources."""
    host, port = address
    return socket.gethostbyname(host), port


class UdpLink:
    """A UDP endpoint bound to ``bind`` talking to ``peer``.

    ``peer=None``: the peer is learned from the first valid datagram (and learned again from
    the next valid one after it has timed out). Once the peer is known, datagrams from any
    other address are dropped as ``wrong_source``. A datagram received after more than
    ``timeout_ns`` without an accepted one resyncs the sequence filter, so that a restarted
    peer, whose sequence starts again at 0, is accepted (version 1; version 2 needs no resync:
    a restarted peer's signing timestamps go on increasing).

    ``keys``: sign with the first and accept any of them (version 2), or None for version 1.
    ``wall_clock``: the clock of the signing timestamps and of their freshness check.
    """

    def __init__(self, bind: Address, peer: Address | None = None, *, timeout_ns: int,
                 keys: KeyRing | None, wall_clock: WallClock = time.time_ns) -> None:
        self._socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self._socket.setblocking(False)
            self._socket.bind(resolve(bind))
        except OSError:
            self._socket.close()
            raise
        self._configured_peer = resolve(peer) if peer is not None else None
        self.peer = self._configured_peer
        self.timeout_ns = timeout_ns
        self.counters = dict.fromkeys(COUNTERS, 0)
        self.last_accepted_ns: int | None = None
        self.keys = keys
        self._signer = Signer(keys.signing, wall_clock) if keys is not None else None
        self._replay = ReplayFilter(wall_clock) if keys is not None else None
        self._filter = SequenceFilter()
        self._sequence = 0
        self._last_heartbeat_ns: int | None = None

    @property
    def address(self) -> Address:
        """The bound (host, port); the port the system picked when bound to port 0."""
        host, port = self._socket.getsockname()
        return host, port

    # --- sending -------------------------------------------------------------------------

    def next_sequence(self) -> int:
        """The sequence number of the next datagram; every datagram takes one, sent or not."""
        sequence = self._sequence
        self._sequence = (sequence + 1) % SEQUENCE_MODULUS
        return sequence

    def send(self, datagram: bytes) -> bool:
        """Send encoded bytes to the peer; False (and counted) if unsent."""
        if self.peer is None:
            self.counters["no_peer"] += 1
            return False
        try:
            self._socket.sendto(datagram, self.peer)
        except OSError:
            self.counters["send_errors"] += 1
            return False
        self.counters["sent"] += 1
        return True

    def encode_state(self, stamp_ns: int, state: State, flags: int = 0) -> bytes:
        """A STATE stamped with the vessel's clock at the sample, numbered and signed."""
        return encode_state(self.next_sequence(), stamp_ns, state, flags, self._signer)

    def send_state(self, stamp_ns: int, state: State, flags: int = 0) -> bool:
        """Send :meth:`encode_state`."""
        return self.send(self.encode_state(stamp_ns, state, flags))

    def send_command(self, stamp_ns: int, command: Command, flags: int = 0) -> bool:
        """A COMMAND stamped with the stamp of the STATE it answers."""
        return self.send(encode_command(self.next_sequence(), stamp_ns, command, flags,
                                        self._signer))

    def send_heartbeat(self, stamp_ns: int, flags: int = 0) -> bool:
        """A HEARTBEAT stamped ``stamp_ns``, on the clock :meth:`heartbeat_due` is asked on."""
        self._last_heartbeat_ns = stamp_ns
        return self.send(encode_heartbeat(self.next_sequence(), stamp_ns, flags, self._signer))

    def heartbeat_due(self, now_ns: int, period_ns: int) -> bool:
        """True if no heartbeat was sent yet, or the last one is ``period_ns`` old or older."""
        last = self._last_heartbeat_ns
        return last is None or now_ns - last >= period_ns

    # --- receiving -----------------------------------------------------------------------

    def receive(self, now_ns: int) -> list[Datagram]:
        """Drain the socket: the accepted datagrams, oldest first; the rest are counted."""
        accepted = []
        for _ in range(MAX_DATAGRAMS_PER_RECEIVE):
            try:
                data, source = self._socket.recvfrom(RECEIVE_BUFFER_BYTES)
            except BlockingIOError:
                break
            except OSError:
                self.counters["receive_errors"] += 1
                break
            self.counters["received"] += 1
            datagram = self._check(data, source, now_ns)
            if datagram is not None:
                accepted.append(datagram)
        return accepted

    def _check(self, data: bytes, source: Address, now_ns: int) -> Datagram | None:
        """The datagram if it is from the peer, well formed, authentic and new; None (counted)
        if not."""
        relearn = self._configured_peer is None and not self.peer_alive(now_ns)
        if self.peer is not None and source != self.peer and not relearn:
            self.counters["wrong_source"] += 1
            return None
        try:
            datagram = decode(data, self.keys)
        except DatagramError as error:
            self.counters[error.reason] += 1
            return None
        reason = self._newness(datagram, now_ns)
        if reason is not None:
            self.counters[reason] += 1
            return None
        self.peer = source
        self.last_accepted_ns = now_ns
        self.counters["accepted"] += 1
        return datagram

    def _newness(self, datagram: Datagram, now_ns: int) -> str | None:
        """None if the datagram is new, else why not: its signed timestamp (version 2) or its
        sequence (version 1, resynced after a link timeout) is not newer than the last."""
        if self._replay is not None:
            return self._replay.check(datagram.key_id, datagram.signed_ns)
        if self.last_accepted_ns is not None and not self.peer_alive(now_ns):
            self._filter.resync()
            self.counters["resyncs"] += 1
        return None if self._filter.accept(datagram.sequence) else "replayed"

    def rejected(self) -> dict[str, int]:
        """How many received datagrams were dropped, by reason (every reason, zeros too)."""
        return {reason: self.counters[reason] for reason in REJECTIONS}

    def peer_alive(self, now_ns: int, timeout_ns: int | None = None) -> bool:
        """Whether a datagram was accepted within ``timeout_ns`` (default: the link's)."""
        timeout = self.timeout_ns if timeout_ns is None else timeout_ns
        return self.last_accepted_ns is not None and now_ns - self.last_accepted_ns <= timeout

    # --- lifetime ------------------------------------------------------------------------

    def close(self) -> None:
        """Close the socket."""
        self._socket.close()

    def __enter__(self) -> UdpLink:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self.close()
