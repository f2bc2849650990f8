"""``recorder``: record topics into a rosbag2 bag (MCAP) with raw subscriptions (docs/nodes.md).

Writes ``<output>/<name>_0.mcap`` + ``metadata.yaml`` with :class:`mass_control.bag.writer.
BagWriter` (the format of docs/ros-interfaces.md, Bags). Each topic gets a raw subscription:
the serialized bytes go into the bag as received, never deserialized or re-serialized. The
log time is the middleware's receive time, the publish time the sender's source timestamp
(both wall clock [ns], also with ``use_sim_time``), as ``ros2 bag record`` does.

Topics: the ``topics`` list (relative names resolve in the node's namespace), or every topic
of the graph when it is empty (hidden ``_`` topics excepted), scanned every
``discovery_period``. A topic is subscribed once a publisher is known; the request adapts to
the publishers as rosbag2 does: reliable if every publisher is reliable, else best effort;
transient local if every publisher is, else volatile; keep last ``qos_depth``. Their offered
profiles and type hash go into the bag.

The loop is the controller's pattern: a WaitSet over the raw subscriptions and the signal
guard condition, every waiting message taken and written, then a short pause (``BATCH_S``) so
that one wake-up serves many messages; parameter services are served at 50 Hz by an executor
that never touches the subscriptions. The current chunk is closed every ``flush_period``, so
a killed recorder loses at most that much (``python -m mass_control.bag.recover`` repairs
the file). SIGINT or SIGTERM: the file is finished and fsynced, ``metadata.yaml`` written,
one ``summary {json}`` line logged (received/written per topic), exit code 0.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.subscription import Subscription
from rclpy.topic_endpoint_info import TopicEndpointInfo

from mass_control.bag.msg_definitions import DefinitionNotFoundError
from mass_control.bag.writer import COMPRESSIONS, BagWriter, qos_profile
from mass_control.messages.classes import UnknownMessageTypeError, message_class
from mass_control.messages.diagnostics import OK, WARN, diagnostic_array
from mass_control.ros.node_main import run_node, running
from mass_control.ros.parameters import ParameterSpec, StringListSpec, declare_parameters
from mass_control.ros.topic_sources import OwnLoop, is_hidden, never_called
from mass_control.ros.wait_loop import SubscriptionWaiter, take_raw
from mass_sim.timing import NANOSECONDS
from mass_sim.validation import ConfigurationError

SERVICE_PERIOD_S = 0.02  # parameter services: 50 Hz
REPORT_PERIOD_S = 1.0  # /diagnostics
BATCH_S = 0.002  # pause after a drain: messages accumulate instead of one wake-up each


RECORDER_PARAMETERS: list[ParameterSpec] = [
    ParameterSpec("output", "", "bag directory to create (required); it must not exist or "
                  "be empty; the file is <output>/<basename>_0.mcap", kind="str"),
    StringListSpec("topics", Parameter.Type.STRING_ARRAY, "topics to record; empty: every "
                   "topic seen, discovered every discovery_period", kind="str_list"),
    ParameterSpec("compression", "zstd", "MCAP chunk compression", kind="str",
                  choices=tuple(COMPRESSIONS)),
    ParameterSpec("flush_period", 0.2, "close the current chunk every flush_period [s]: a "
                  "killed recorder loses at most about this much", strictly_positive=True),
    ParameterSpec("qos_depth", 1000, "keep-last depth of each subscription [messages]",
                  kind="int", minimum=1),
    ParameterSpec("discovery_period", 0.5, "graph scan period for new topics and "
                  "publishers [s]", strictly_positive=True),
]


def validate_output(value: str, node_name: str) -> Path:
    """The bag directory to create; ConfigurationError naming the parameter otherwise."""
    label = f"parameter '{node_name}.output'"
    if not value.strip():
        raise ConfigurationError(f"{label} is required: the bag directory to create "
                                 f"(e.g. -p output:=runs/bag1), got {value!r}")
    path = Path(value).expanduser()
    if path.exists() and not path.is_dir():
        raise ConfigurationError(f"{label}: {value!r} exists and is not a directory")
    if path.is_dir() and any(path.iterdir()):
        raise ConfigurationError(f"{label}: directory {value!r} exists and is not empty; "
                                 "a bag is never overwritten")
    return path


def offered_profile(info: TopicEndpointInfo) -> dict[str, Any]:
    """A publisher's QoS as rosbag2 records it (metadata version 9)."""
    q = info.qos_profile
    return qos_profile(history=int(q.history), depth=int(q.depth),
                       reliability=int(q.reliability), durability=int(q.durability),
                       deadline_ns=q.deadline.nanoseconds, lifespan_ns=q.lifespan.nanoseconds,
                       liveliness=int(q.liveliness),
                       liveliness_lease_duration_ns=q.liveliness_lease_duration.nanoseconds,
                       avoid_ros_namespace_conventions=q.avoid_ros_namespace_conventions)


def adapted_qos(publishers: list[TopicEndpointInfo], depth: int) -> QoSProfile:
    """rosbag2's request for these publishers: compatible with all of them, keep last."""
    profiles = [p.qos_profile for p in publishers]
    reliable = all(p.reliability == ReliabilityPolicy.RELIABLE for p in profiles)
    latched = all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in profiles)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE if reliable
                      else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                      else DurabilityPolicy.VOLATILE)


@dataclass
class RecordedTopic:
    """One recorded topic: subscription, bag channel and counters."""

    name: str
    type: str
    msg_class: type
    subscription: Subscription
    channel_id: int
    single_publisher: bool
    received: int = 0
    written: int = 0
    gaps: int = 0  # missing in the publisher's sequence numbers (while it is the only one)
    last_sequence: int = 0

    def summary(self) -> dict[str, Any]:
        """Counters for the summary line."""
        return {"type": self.type, "received": self.received, "written": self.written,
                "lost": self.gaps if self.single_publisher else None}


class RecorderNode(Node):
    """Topics in, raw bytes into the bag."""

    def __init__(self) -> None:
        super().__init__("recorder")
        self.params = declare_parameters(self, RECORDER_PARAMETERS)
        self.output = validate_output(self.params["output"], self.get_name())
        try:
            self.requested = [self.resolve_topic_name(t) for t in self.params["topics"]]
        except Exception as error:  # rclpy raises several kinds for an invalid name
            raise ConfigurationError(f"parameter '{self.get_name()}.topics': {error}") from None
        try:
            self.writer = BagWriter(self.output, compression=self.params["compression"])
        except OSError as error:
            raise ConfigurationError(f"parameter '{self.get_name()}.output': cannot create "
                                     f"the bag: {error}") from None
        self.topics: dict[str, RecordedTopic] = {}
        self.skipped: dict[str, str] = {}  # topic -> why it is not recorded
        self._own_loop = OwnLoop()
        self._diagnostics = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._started = time.monotonic()
        self._finished = False
        what = ", ".join(self.requested) if self.requested else "every topic"
        self.get_logger().info(f"recording {what} into {self.writer.path} "
                               f"({self.params['compression']})")

    # --- discovery ---------------------------------------------------------------------

    def discover(self) -> None:
        """Subscribe to every wanted topic that has a publisher and is not recorded yet."""
        for topic in self.topics.values():
            if topic.single_publisher and self.count_publishers(topic.name) > 1:
                topic.single_publisher = False
        if self.requested and len(self.topics) + len(self.skipped) >= len(self.requested):
            return
        types = dict(self.get_topic_names_and_types())
        wanted = self.requested or sorted(name for name in types if not is_hidden(name))
        for name in wanted:
            if name in self.topics or name in self.skipped or not types.get(name):
                continue
            publishers = self.get_publishers_info_by_topic(name)
            if publishers:
                self._subscribe(name, types[name], publishers)

    def _subscribe(self, name: str, type_names: list[str],
                   publishers: list[TopicEndpointInfo]) -> None:
        type_name = type_names[0]
        if len(type_names) > 1:
            self.get_logger().warning(f"{name} has several types {type_names}; recording "
                                      f"{type_name}")
        try:
            kind = message_class(type_name)
        except UnknownMessageTypeError as error:
            self._skip(name, str(error))
            return
        type_hash = str(publishers[0].topic_type_hash)
        try:
            channel_id = self.writer.add_topic(
                name, type_name, [offered_profile(p) for p in publishers],
                type_hash if type_hash.startswith("RIHS01_") else None)
        except DefinitionNotFoundError as error:
            self._skip(name, f"no message definition ({error})")
            return
        qos = adapted_qos(publishers, self.params["qos_depth"])
        subscription = self.create_subscription(kind, name, never_called, qos, raw=True,
                                                callback_group=self._own_loop)
        self.topics[name] = RecordedTopic(name, type_name, kind, subscription, channel_id,
                                          single_publisher=len(publishers) == 1)
        self.get_logger().info(
            f"subscribed {name} [{type_name}] {qos.reliability.name.lower()}/"
            f"{qos.durability.name.lower()} depth {qos.depth}, {len(publishers)} publisher(s)")

    def _skip(self, name: str, reason: str) -> None:
        self.skipped[name] = reason
        self.get_logger().warning(f"not recording {name}: {reason}")

    # --- data --------------------------------------------------------------------------

    def take_all(self) -> int:
        """Take every waiting message of every topic into the bag; returns how many."""
        taken_total = 0
        writer = self.writer
        for topic in self.topics.values():
            for data, info in take_raw(topic.subscription):
                topic.received += 1
                log_ns = info.get("received_timestamp") or time.time_ns()
                sequence = info.get("publication_sequence_number") or 0
                if topic.single_publisher and topic.last_sequence:
                    if sequence <= topic.last_sequence:  # a second publisher
                        topic.single_publisher = False
                    elif sequence > topic.last_sequence + 1:
                        topic.gaps += sequence - topic.last_sequence - 1
                topic.last_sequence = sequence
                writer.write(topic.channel_id, data, log_ns,
                             info.get("source_timestamp") or 0, topic.received)
                topic.written += 1
                taken_total += 1
        return taken_total

    def report(self) -> None:
        """/diagnostics: counts, rate, file."""
        received = sum(t.received for t in self.topics.values())
        elapsed = max(time.monotonic() - self._started, 1e-9)
        values: dict[str, Any] = {"output": str(self.writer.path), "topics": len(self.topics),
                                  "received": received, "messages_per_s": received / elapsed,
                                  "lost": _lost(self.topics.values()),
                                  "skipped": len(self.skipped)}
        values.update({f"received {t.name}": t.received for t in self.topics.values()})
        level = OK if values["lost"] == 0 and not self.skipped else WARN
        self._diagnostics.publish(diagnostic_array(
            self.get_clock().now().nanoseconds, "mass_control: recorder", self.get_name(),
            level, "recording" if level == OK else "recording; see lost/skipped", values))

    def finish(self) -> dict[str, Any]:
        """Close the bag (summary, fsync, metadata.yaml); returns the run's summary."""
        if not self._finished:
            self._finished = True
            self.writer.close()
        wall_s = time.monotonic() - self._started
        topics = {name: topic.summary() for name, topic in sorted(self.topics.items())}
        received = sum(t.received for t in self.topics.values())
        size = self.writer.path.stat().st_size if self.writer.path.exists() else 0
        return {"output": str(self.output), "file": str(self.writer.path), "bytes": size,
                "compression": self.params["compression"], "received": received,
                "written": sum(t.written for t in self.topics.values()),
                "lost": _lost(self.topics.values()), "wall_s": wall_s,
                "messages_per_s": received / wall_s if wall_s > 0 else 0.0,
                "topics": topics, "skipped": self.skipped}


def _lost(topics: Any) -> int:
    """Sequence gaps over the topics where they are measurable (a single publisher)."""
    return sum(t.gaps for t in topics if t.single_publisher)


def spin_recorder(node: RecorderNode) -> int:
    """Own loop until SIGINT/SIGTERM (or shutdown), then finish the bag and log the summary."""
    try:
        _record(node)
    except OSError as error:  # disk full, directory removed, ...: keep what can be kept
        node.get_logger().error(f"writing {node.writer.path} failed: {error}")
        return max(_close(node, drain=False), 1)
    except BaseException:
        _close(node, drain=False)
        raise
    return _close(node, drain=True)


def _record(node: RecorderNode) -> None:
    """The loop: wait, take everything, flush, serve services, report."""
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    waiter = SubscriptionWaiter(node)
    flush_ns = round(node.params["flush_period"] * NANOSECONDS)
    discovery_ns = round(node.params["discovery_period"] * NANOSECONDS)
    now = time.monotonic_ns()
    next_flush, next_discovery = now + flush_ns, now
    next_service = next_report = now
    while running(node):
        now = time.monotonic_ns()
        if now >= next_discovery:
            node.discover()
            next_discovery = now + discovery_ns
        timeout = min(next_flush, next_discovery, next_service) - time.monotonic_ns()
        waiter.wait([topic.subscription for topic in node.topics.values()], timeout)
        taken = node.take_all()
        now = time.monotonic_ns()
        if now >= next_flush:
            node.writer.flush()
            next_flush = now + flush_ns
        if now >= next_service:
            executor.spin_once(timeout_sec=0.0)
            next_service = now + round(SERVICE_PERIOD_S * NANOSECONDS)
        if now >= next_report:
            node.report()
            next_report = now + round(REPORT_PERIOD_S * NANOSECONDS)
        if taken:
            time.sleep(BATCH_S)


def _close(node: RecorderNode, drain: bool) -> int:
    """Take what the middleware still holds (``drain``), finish the bag, log the summary."""
    if drain:
        try:
            node.take_all()
        except Exception as error:  # rcl may refuse (an external shutdown); close the bag anyway
            node.get_logger().warning(f"final take failed: {error}")
    try:
        summary = node.finish()
    except OSError as error:
        node.get_logger().error(f"closing {node.writer.path} failed: {error}; try "
                                f"python -m mass_control.bag.recover {node.output}")
        return 1
    node.get_logger().info("summary " + json.dumps(summary))
    return 0


def main() -> int:
    """Entry point of the ``recorder`` executable."""
    return run_node("recorder", RecorderNode, spin_recorder)


if __name__ == "__main__":
    sys.exit(main())
