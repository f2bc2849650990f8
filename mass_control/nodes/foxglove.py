"""``foxglove``: the run's topics over the Foxglove WebSocket protocol (docs/visualization.md).

    ros2 run mass_control foxglove --ros-args -p port:=8765 [-p address:=0.0.0.0]

The Foxglove app connects to ``ws://HOST:8765`` as to foxglove_bridge: every topic of the
graph (or the ``topics`` list) is a channel with its ``ros2msg`` schema (the installed
definition, as rosbag2 stores it) and ``cdr`` messages: the serialized bytes as received,
never decoded. ``/tf_static`` adds the transform ``map`` -> ``world_ned`` (REP 103 viewers;
docs/decisions.md, "Viewers"). A topic is subscribed over DDS only while a client subscribes
to its channel.

A viewer, not a recorder: the loop ticks at ``max_rate_hz``, takes what waited on keep-last
queues one deep per publisher (``/diagnostics`` has several; at most ``burst``; best effort
unless every publisher is transient local) and forwards at most ``max_rate_hz`` messages a
second per topic (a token bucket ``burst`` deep: the newest go), so a 1 kHz topic costs one
take per tick, reaches the client at the viewer's rate and never queues up.
Bound to ``127.0.0.1`` unless ``address`` says otherwise. Exit: 0 on Ctrl-C; 2 with one
line for a bad parameter or an address or port it cannot bind.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass

import foxglove
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.subscription import Subscription

from mass_control.bag.msg_definitions import (
    SCHEMA_ENCODING,
    SEPARATOR,
    DefinitionNotFoundError,
    message_definition,
)
from mass_control.messages.cdr import encode_transforms
from mass_control.messages.classes import UnknownMessageTypeError, message_class
from mass_control.messages.viz import MAP_FROM_NED
from mass_control.ros.node_main import run_node
from mass_control.ros.parameters import ParameterSpec, StringListSpec, declare_parameters
from mass_control.ros.topic_sources import (
    OwnLoop,
    is_hidden,
    never_called,
    spin_at_rate,
    viewer_qos,
)
from mass_control.ros.wait_loop import take_raw
from mass_sim.timing import NANOSECONDS
from mass_sim.validation import ConfigurationError

TF_STATIC = "/tf_static"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
TF_PERIOD_S = 1.0  # /tf_static again for clients that subscribe later

FOXGLOVE_PARAMETERS: list[ParameterSpec] = [
    ParameterSpec("address", "127.0.0.1", "address the WebSocket server binds (0.0.0.0: "
                  "every interface)", kind="str"),
    ParameterSpec("port", 8765, "TCP port of the WebSocket server (0: any free one)",
                  kind="int", minimum=0),
    StringListSpec("topics", Parameter.Type.STRING_ARRAY, "topics to serve; empty: every "
                   "topic of the graph", kind="str_list"),
    ParameterSpec("max_rate_hz", 100.0, "most messages a second per topic to a client, and "
                  "the loop's rate [Hz]", strictly_positive=True),
    ParameterSpec("burst", 5, "messages a topic may send at once (token bucket depth; also "
                  "the most kept per topic between ticks)", kind="int", minimum=1),
    ParameterSpec("discovery_period", 0.5, "graph scan period for new topics [s]",
                  strictly_positive=True),
]


def tf_message_definition() -> str:
    """The ``ros2msg`` schema of tf2_msgs/TFMessage, whose interface package is not a
    dependency here: its one field, then geometry_msgs/TransformStamped as installed."""
    return (f"geometry_msgs/TransformStamped[] transforms\n{SEPARATOR}\n"
            f"MSG: geometry_msgs/TransformStamped\n"
            f"{message_definition('geometry_msgs/msg/TransformStamped')}")


class TokenBucket:
    """At most ``rate_hz`` a second on average, ``depth`` at once [messages]."""

    def __init__(self, rate_hz: float, depth: int, now_ns: int) -> None:
        self.rate_per_ns, self.depth = rate_hz / NANOSECONDS, depth
        self.tokens, self.last_ns = float(depth), now_ns

    def allow(self, wanted: int, now_ns: int) -> int:
        """How many of ``wanted`` messages may go now; those are spent."""
        self.tokens = min(self.depth, self.tokens + (now_ns - self.last_ns) * self.rate_per_ns)
        self.last_ns = now_ns
        granted = min(wanted, int(self.tokens))
        self.tokens -= granted
        return granted


@dataclass
class ServedTopic:
    """One ROS topic served as a Foxglove channel."""

    name: str
    msg_class: type
    channel: foxglove.Channel
    bucket: TokenBucket
    subscription: Subscription | None = None
    forwarded: int = 0
    dropped: int = 0


class FoxgloveNode(Node):
    """The graph's topics in, Foxglove channels out."""

    def __init__(self) -> None:
        super().__init__("foxglove")
        self.params = p = declare_parameters(self, FOXGLOVE_PARAMETERS)
        try:
            self.requested = {self.resolve_topic_name(t) for t in p["topics"]}
        except Exception as error:  # rclpy raises several kinds for an invalid name
            raise ConfigurationError(f"parameter 'foxglove.topics': {error}") from None
        self.served: dict[str, ServedTopic] = {}
        self.skipped: set[str] = set()
        self._own_loop = OwnLoop()
        self._sinks = foxglove.Context()
        try:
            self.server = foxglove.start_server(name="mass_control", host=p["address"],
                                                port=p["port"], context=self._sinks)
        except RuntimeError as error:
            raise ConfigurationError(f"parameter 'foxglove.address'/'port' "
                                     f"({p['address']}:{p['port']}): {error}") from None
        self.tf_channel = foxglove.Channel(
            TF_STATIC, message_encoding="cdr", context=self._sinks,
            schema=foxglove.Schema(name=TF_MESSAGE, encoding=SCHEMA_ENCODING,
                                   data=tf_message_definition().encode("utf-8")))
        self._tf_bytes = encode_transforms(time.time_ns(), [MAP_FROM_NED])
        self._next_tf_ns = self._next_discovery_ns = 0
        self.get_logger().info(f"Foxglove WebSocket server on ws://{p['address']}:"
                               f"{self.server.port}")

    def discover(self) -> None:
        """A channel for every wanted topic with a publisher and an installed definition."""
        for name, type_names in self.get_topic_names_and_types():
            if (name in self.served or name in self.skipped or is_hidden(name)
                    or (self.requested and name not in self.requested)):
                continue
            if not self.get_publishers_info_by_topic(name):
                continue
            try:
                kind = message_class(type_names[0])
                definition = message_definition(type_names[0])
            except (UnknownMessageTypeError, DefinitionNotFoundError) as error:
                self.skipped.add(name)
                self.get_logger().warning(f"not serving {name}: {error}")
                continue
            channel = foxglove.Channel(name, message_encoding="cdr", context=self._sinks,
                                       schema=foxglove.Schema(
                                           name=type_names[0], encoding=SCHEMA_ENCODING,
                                           data=definition.encode("utf-8")))
            self.served[name] = ServedTopic(name, kind, channel, TokenBucket(
                self.params["max_rate_hz"], self.params["burst"], time.monotonic_ns()))

    def follow_clients(self, topic: ServedTopic) -> None:
        """Subscribe over DDS while a client subscribes to the channel, not otherwise."""
        if topic.channel.has_sinks() and topic.subscription is None:
            publishers = self.get_publishers_info_by_topic(topic.name)
            qos = viewer_qos(publishers, min(max(len(publishers), 1), self.params["burst"]))
            topic.subscription = self.create_subscription(
                topic.msg_class, topic.name, never_called, qos, raw=True,
                callback_group=self._own_loop)
        elif not topic.channel.has_sinks() and topic.subscription is not None:
            self.destroy_subscription(topic.subscription)
            topic.subscription = None

    def tick(self, now_ns: int) -> None:
        """Discovery when due, then the newest allowed messages of every subscribed topic."""
        if now_ns >= self._next_discovery_ns:
            self.discover()
            self._next_discovery_ns = now_ns + round(self.params["discovery_period"]
                                                     * NANOSECONDS)
        for topic in self.served.values():
            self.follow_clients(topic)
            if topic.subscription is None:
                continue
            taken = list(take_raw(topic.subscription))
            granted = topic.bucket.allow(len(taken), now_ns)
            for data, info in taken[len(taken) - granted:]:
                topic.channel.log(data, log_time=info.get("received_timestamp")
                                  or time.time_ns())
            topic.forwarded += granted
            topic.dropped += len(taken) - granted
        if self.tf_channel.has_sinks() and now_ns >= self._next_tf_ns:
            self.tf_channel.log(self._tf_bytes)
            self._next_tf_ns = now_ns + round(TF_PERIOD_S * NANOSECONDS)

    def destroy_node(self) -> None:
        """Stop the server (clients see the connection close), log the counts, destroy."""
        self.server.stop()
        counts = {name: (topic.forwarded, topic.dropped) for name, topic in self.served.items()
                  if topic.forwarded or topic.dropped}
        self.get_logger().info(f"forwarded, dropped per topic: {counts}")
        super().destroy_node()


def spin_foxglove(node: FoxgloveNode) -> None:
    """The node's loop at ``max_rate_hz``."""
    spin_at_rate(node, node.params["max_rate_hz"], node.tick)


def main() -> int:
    """Entry point of the ``foxglove`` executable."""
    return run_node("foxglove", FoxgloveNode, spin_foxglove)


if __name__ == "__main__":
    sys.exit(main())
