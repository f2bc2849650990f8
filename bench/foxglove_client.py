"""A Foxglove WebSocket client for tests and benchmarks, as the Foxglove app speaks it.

The protocol is ``foxglove.websocket.v1``'s; the Foxglove SDK (and foxglove_bridge 3.x on
Jazzy) names it ``foxglove.sdk.v1`` in the handshake, so the client offers both names, as the
Foxglove app does (docs/decisions.md, "Viewers"). Written from the protocol's
specification, not from the server's code: JSON text frames
``serverInfo``, ``advertise`` (channels with topic, encoding, schemaName, schema,
schemaEncoding) and ``subscribe``; binary ``messageData`` frames (opcode 1, uint32
subscription id, uint64 log time [ns], payload). Payloads are decoded with mcap_ros2's
decoder built from the advertised ``ros2msg`` schema text alone. Bounded: every wait has a
deadline.
"""

from __future__ import annotations

import json
import struct
import time
from collections.abc import Callable
from typing import Any

from mcap_ros2._dynamic import generate_dynamic
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import ClientConnection, connect

SUBPROTOCOLS = ("foxglove.websocket.v1", "foxglove.sdk.v1")
MESSAGE_DATA = 0x01
_MESSAGE_HEADER = struct.Struct("<BIQ")


class FoxgloveClient:
    """One connection: server info, the advertised channels, subscriptions, decoded data."""

    def __init__(self, port: int, timeout_s: float) -> None:
        self.connection = _connect_retrying(f"ws://127.0.0.1:{port}", timeout_s)
        self.server_info: dict[str, Any] | None = None
        self.channels: dict[int, dict[str, Any]] = {}  # id -> channel, every one advertised
        # subscription id -> (client receive time, server log time [ns, wall clock], payload)
        self.received: dict[int, list[tuple[int, int, bytes]]] = {}
        self.closed = False
        self._subscriptions: dict[int, int] = {}  # subscription id -> channel id

    def close(self) -> None:
        """Close the connection."""
        self.connection.close()

    def pump(self, duration_s: float) -> None:
        """Read frames for ``duration_s`` (or until the server closes the connection)."""
        end = time.monotonic() + duration_s
        while not self.closed and (remaining := end - time.monotonic()) > 0:
            try:
                frame = self.connection.recv(timeout=remaining)
            except TimeoutError:
                return
            except ConnectionClosed:
                self.closed = True
                return
            self._handle(frame)

    def pump_until(self, condition: Callable[[], bool], timeout_s: float) -> bool:
        """Read frames until ``condition()`` holds or ``timeout_s`` passed; whether it held."""
        end = time.monotonic() + timeout_s
        while not condition():
            if time.monotonic() >= end or self.closed:
                return condition()
            self.pump(min(0.1, end - time.monotonic()))
        return True

    def _handle(self, frame: str | bytes) -> None:
        if isinstance(frame, str):
            message = json.loads(frame)
            if message.get("op") == "serverInfo":
                self.server_info = message
            elif message.get("op") == "advertise":
                self.channels.update({channel["id"]: channel for channel in message["channels"]})
            return
        if frame and frame[0] == MESSAGE_DATA:
            _, subscription, log_ns = _MESSAGE_HEADER.unpack_from(frame, 0)
            self.received.setdefault(subscription, []).append(
                (time.time_ns(), log_ns, bytes(frame[_MESSAGE_HEADER.size:])))

    def channel(self, topic: str) -> dict[str, Any] | None:
        """The advertised channel of ``topic`` (None: not advertised)."""
        return next((c for c in self.channels.values() if c["topic"] == topic), None)

    def topics(self) -> set[str]:
        """Every topic advertised so far."""
        return {channel["topic"] for channel in self.channels.values()}

    def subscribe(self, topic: str) -> int:
        """Subscribe to the channel of ``topic``; returns the subscription id."""
        channel = self.channel(topic)
        if channel is None:
            raise AssertionError(f"{topic} is not advertised (have {sorted(self.topics())})")
        subscription = len(self._subscriptions) + 1
        self._subscriptions[subscription] = channel["id"]
        self.connection.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": subscription, "channelId": channel["id"]}]}))
        return subscription

    def decoder(self, topic: str) -> Callable[[bytes], Any]:
        """A decoder of the channel's messages from its advertised schema alone."""
        channel = self.channel(topic)
        assert channel["encoding"] == "cdr" and channel["schemaEncoding"] == "ros2msg", channel
        return generate_dynamic(channel["schemaName"], channel["schema"])[channel["schemaName"]]


def _connect_retrying(uri: str, timeout_s: float) -> ClientConnection:
    """Connect with the Foxglove subprotocol, retrying until the server listens."""
    end = time.monotonic() + timeout_s
    while True:
        try:
            return connect(uri, subprotocols=list(SUBPROTOCOLS), open_timeout=2.0, legacy=True,
                           max_size=None, proxy=None, compression=None)
        except OSError:
            if time.monotonic() >= end:
                raise
            time.sleep(0.2)
