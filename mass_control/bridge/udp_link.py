"""One end of the vessel link: a non-blocking UDP socket speaking :mod:`.protocol`.

The link numbers what it sends, drops what it receives unless it is well formed, from the
peer and newer than the last accepted datagram, and counts every drop by reason. It never
raises on what the network delivers. Times are integer nanoseconds on the caller's
monotonic clock; IPv4 only.
"""

from __future__ import annotations

import socket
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

Address = tuple[str, int]

RECEIVE_BUFFER_BYTES = 2048  # > MAX_DATAGRAM_BYTES, so that an oversized datagram shows
MAX_DATAGRAMS_PER_RECEIVE = 1024  # a flood cannot hold the caller's loop in receive()
COUNTERS = ("received", "accepted", *REASONS, "replayed", "wrong_source", "resyncs",
            "receive_errors", "sent", "send_errors", "no_peer")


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
    peer, whose sequence starts again at 0, is accepted.
    """

    def __init__(self, bind: Address, peer: Address | None = None, *,
                 timeout_ns: int) -> None:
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

    def send_state(self, stamp_ns: int, state: State, flags: int = 0) -> bool:
        """A STATE stamped with the vessel's clock at the sample."""
        return self.send(encode_state(self.next_sequence(), stamp_ns, state, flags))

    def send_command(self, stamp_ns: int, command: Command, flags: int = 0) -> bool:
        """A COMMAND stamped with the stamp of the STATE it answers."""
        return self.send(encode_command(self.next_sequence(), stamp_ns, command, flags))

    def send_heartbeat(self, stamp_ns: int, flags: int = 0) -> bool:
        """A HEARTBEAT stamped ``stamp_ns``, on the clock :meth:`heartbeat_due` is asked on."""
        self._last_heartbeat_ns = stamp_ns
        return self.send(encode_heartbeat(self.next_sequence(), stamp_ns, flags))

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
        """The datagram if it is from the peer, well formed and new; None (counted) if not."""
        relearn = self._configured_peer is None and not self.peer_alive(now_ns)
        if self.peer is not None and source != self.peer and not relearn:
            self.counters["wrong_source"] += 1
            return None
        try:
            datagram = decode(data)
        except DatagramError as error:
            self.counters[error.reason] += 1
            return None
        if self.last_accepted_ns is not None and not self.peer_alive(now_ns):
            self._filter.resync()
            self.counters["resyncs"] += 1
        if not self._filter.accept(datagram.sequence):
            self.counters["replayed"] += 1
            return None
        self.peer = source
        self.last_accepted_ns = now_ns
        self.counters["accepted"] += 1
        return datagram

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
