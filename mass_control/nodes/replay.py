"""Replay a rosbag2 bag onto ROS topics (what ``ros2 bag play`` does, which is not installable
here).

    python -m mass_control.nodes.replay BAG [--rate R] [--loop] [--topics T ...] [--start-offset S]
                                      [--clock] [--remap FROM:=TO ...] [--wait S] [--quiet]
                                      [--foxglove [PORT]]

Each message is published as the serialized CDR bytes the bag holds (``publish(bytes)``, no
decode and re-encode), on its recorded topic (or its ``--remap`` target) with its recorded
type, whose Python class must be installed (``pkg/msg/Name`` -> ``pkg.msg.Name``). Timing:
the log-time deltas divided by ``--rate``, against absolute deadlines on ``time.monotonic``
(no drift). ``--wait S`` (1 s) pauses after the publishers are created, for discovery;
``--wait-for-subscribers N`` then also waits (at most ``--wait-timeout``, 10 s) until every
replayed topic has N matched subscribers. Reliable publishers are given up to 2 s to have
every message acknowledged before the process exits. QoS per topic from the recorded
``offered_qos_profiles`` (reliable only if every recorded publisher was, transient local
likewise, the largest depth; 10 where unknown or 0).
``--clock`` publishes ``rosgraph_msgs/Clock`` on ``/clock`` with the bag's log time, at
100 Hz while waiting and before each message. Progress (elapsed/total bag time) goes to
stderr (a bar on a terminal, one line a second otherwise). Ctrl-C stops (exit 130), SIGTERM too
(exit 0).

``--foxglove [PORT]`` also starts the Foxglove server and, for a bag without the viz node's
topics, the viz node (docs/visualization.md) on this process's domain, and stops them at the
end.

Exit codes: 0 done, 2 the bag cannot be read (missing, truncated or corrupt: one line naming
where, with the recovery hint where it helps), bad arguments or a message type that is not
installed, 130 interrupted.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NamedTuple

from tqdm import tqdm

from mass_control.bag.reader import (
    BagError,
    BagReader,
    normalize_topic,
)
from mass_control.messages.classes import UnknownMessageTypeError, message_class
from mass_control.ros.processes import NodeGroup, port_unavailable
from mass_control.ros.progress import progress_bar, show
from mass_sim.interrupt import interruptible
from mass_sim.timing import NANOSECONDS

PROG = "replay"
EXIT_OK, EXIT_BAG_ERROR, EXIT_USAGE = 0, 2, 2
DEFAULT_DEPTH = 10
CLOCK_PERIOD_S = 0.01  # 100 Hz
VIZ_NAMESPACE = "/viz/"  # the viz node's topics


class ReplayError(Exception):
    """A problem reported as one line; ``code`` is the exit code."""

    def __init__(self, message: str, code: int = EXIT_BAG_ERROR) -> None:
        super().__init__(message)
        self.code = code


class RawMessage(NamedTuple):
    """One recorded message: topic as recorded, log time [ns], serialized CDR bytes."""

    topic: str
    log_time_ns: int
    data: bytes


class TopicPlan(NamedTuple):
    """A topic to replay: recorded name, output name, type, count and the QoS to offer."""

    name: str
    output: str
    msgtype: str
    count: int
    reliable: bool
    transient_local: bool
    depth: int


class RawBagReader(BagReader):
    """BagReader that also yields the undecoded bytes and the recorded QoS of each topic."""

    def connections(self) -> list[Any]:
        return list(self._open_reader.connections)

    @property
    def start_ns(self) -> int:
        return int(self._open_reader.start_time)

    @property
    def end_ns(self) -> int:
        return int(self._open_reader.end_time)

    def raw_messages(self, topics: Sequence[str]) -> Iterator[RawMessage]:
        """The messages of ``topics`` (names as recorded) in log-time order, as bytes."""
        reader = self._open_reader
        wanted = set(topics)
        connections = [c for c in reader.connections if c.topic in wanted]
        if not connections:
            return
        for connection, log_time_ns, raw in self.records(connections):
            yield RawMessage(connection.topic, log_time_ns, bytes(raw))


def _enum_value(value: Any) -> int:
    return int(getattr(value, "value", value))


def recorded_qos(connections: list[Any]) -> tuple[bool, bool, int]:
    """(reliable, transient_local, depth) from the offered profiles of one topic's
    connections; reliable / volatile / depth 10 where nothing usable was recorded."""
    profiles = [p for c in connections
                for p in (getattr(getattr(c, "ext", None), "offered_qos_profiles", None) or [])]
    if not profiles:
        return True, False, DEFAULT_DEPTH
    # rmw values (rosbags' Qos enums use the same): reliability 1 reliable, 2 best effort;
    # durability 1 transient local, 2 volatile.
    reliable = all(_enum_value(p.reliability) == 1 for p in profiles)
    transient_local = all(_enum_value(p.durability) == 1 for p in profiles)
    depth = max(int(p.depth or 0) for p in profiles) or DEFAULT_DEPTH
    return reliable, transient_local, depth


def installed_class(msgtype: str) -> type:
    """The installed Python class of ``pkg/msg/Name``; ReplayError (exit 2) if missing."""
    try:
        return message_class(msgtype)
    except UnknownMessageTypeError as error:
        raise ReplayError(str(error), EXIT_USAGE) from None


def parse_remaps(items: Sequence[str]) -> dict[str, str]:
    """``FROM:=TO`` pairs, both normalized to ``/name``."""
    remaps: dict[str, str] = {}
    for item in items:
        source, sep, target = item.partition(":=")
        if not sep or not source.strip("/") or not target.strip("/"):
            raise ReplayError(f"--remap {item!r}: expected FROM:=TO", EXIT_USAGE)
        remaps[normalize_topic(source)] = normalize_topic(target)
    return remaps


def plan_topics(bag: RawBagReader, topics: Sequence[str] | None,
                remaps: dict[str, str]) -> list[TopicPlan]:
    """The topics to replay (those with messages), checked against the bag."""
    by_topic: dict[str, list[Any]] = {}
    for connection in bag.connections():
        by_topic.setdefault(connection.topic, []).append(connection)
    if topics is not None:
        recorded = {normalize_topic(t): t for t in by_topic}
        missing = [t for t in topics if normalize_topic(t) not in recorded]
        if missing:
            raise ReplayError(f"{bag.path}: no topic {', '.join(map(repr, missing))} in the "
                              f"bag (it has {', '.join(sorted(by_topic)) or 'none'})",
                              EXIT_USAGE)
        chosen = {recorded[normalize_topic(t)] for t in topics}
        by_topic = {t: c for t, c in by_topic.items() if t in chosen}
    plans = []
    for name, connections in by_topic.items():
        count = sum(int(c.msgcount) for c in connections)
        types = sorted({c.msgtype for c in connections})
        if len(types) > 1:
            raise ReplayError(f"{bag.path}: topic {name!r} was recorded with several types "
                              f"({', '.join(types)}); choose other topics with --topics")
        if count == 0:
            continue
        reliable, transient_local, depth = recorded_qos(connections)
        output = remaps.get(normalize_topic(name), name)
        plans.append(TopicPlan(name, output, types[0], count, reliable, transient_local,
                               depth))
    return plans


class Player:
    """The node, its publishers, and the timed publishing loop."""

    def __init__(self, plans: list[TopicPlan], args: argparse.Namespace) -> None:
        import rclpy
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

        from mass_control.ros.qos import CLOCK_QOS

        self.args = args
        classes = {plan.msgtype: installed_class(plan.msgtype) for plan in plans}
        clock_class = installed_class("rosgraph_msgs/msg/Clock") if args.clock else None
        self.node = rclpy.create_node("mass_control_replay", enable_rosout=False,
                                      start_parameter_services=False)
        self.publishers: dict[str, Any] = {}
        for plan in plans:
            qos = QoSProfile(
                history=HistoryPolicy.KEEP_LAST, depth=args.depth or plan.depth,
                reliability=(ReliabilityPolicy.RELIABLE if plan.reliable
                             else ReliabilityPolicy.BEST_EFFORT),
                durability=(DurabilityPolicy.TRANSIENT_LOCAL if plan.transient_local
                            else DurabilityPolicy.VOLATILE))
            self.publishers[plan.name] = self.node.create_publisher(
                classes[plan.msgtype], plan.output, qos)
        self.clock_class = clock_class
        self.clock_publisher = (self.node.create_publisher(clock_class, "/clock", CLOCK_QOS)
                                if clock_class is not None else None)

    def publish_clock(self, bag_time_ns: int) -> None:
        if self.clock_publisher is None:
            return
        message = self.clock_class()
        message.clock.sec, message.clock.nanosec = divmod(int(bag_time_ns), NANOSECONDS)
        self.clock_publisher.publish(message)

    def wait_until(self, deadline: float, begin_ns: int, t0: float, rate: float,
                    progress: tqdm, published: int) -> None:
        """Wait to ``deadline`` (monotonic [s]), publishing the clock at 100 Hz meanwhile."""
        while True:
            now = time.monotonic()
            if now >= deadline:
                return
            show(progress, (now - t0) * rate, f"{published} messages")
            step = deadline - now
            if self.clock_publisher is not None:
                step = min(step, CLOCK_PERIOD_S)
                self.publish_clock(begin_ns + int((now - t0) * rate * NANOSECONDS))
            time.sleep(min(step, 0.1))

    def play(self, bag: RawBagReader, plans: list[TopicPlan]) -> int:
        """Publish every pass (one, or until interrupted with --loop); messages published."""
        args = self.args
        begin_ns = bag.start_ns + round(args.start_offset * NANOSECONDS)
        total_s = max(0.0, (bag.end_ns - begin_ns) / NANOSECONDS)
        progress = progress_bar(total_s, PROG, "s bag time", enabled=not args.quiet)
        topics = [plan.name for plan in plans]
        published = 0
        try:
            while True:
                t0 = time.monotonic()
                progress.reset(total=total_s)
                for message in bag.raw_messages(topics):
                    if message.log_time_ns < begin_ns:
                        continue
                    deadline = t0 + (message.log_time_ns - begin_ns) / NANOSECONDS / args.rate
                    self.wait_until(deadline, begin_ns, t0, args.rate, progress, published)
                    self.publish_clock(message.log_time_ns)
                    self.publishers[message.topic].publish(message.data)
                    published += 1
                    show(progress, (message.log_time_ns - begin_ns) / NANOSECONDS,
                         f"{published} messages")
                show(progress, total_s, f"{published} messages")
                progress.refresh()
                if not args.loop:
                    break
        finally:
            progress.close()
        return published

    def flush(self, timeout_s: float = 2.0) -> None:
        """Give reliable readers time to acknowledge what was published."""
        from rclpy.duration import Duration

        for publisher in self.publishers.values():
            with contextlib.suppress(Exception):  # best effort, or an rmw without it
                publisher.wait_for_all_acked(Duration(seconds=timeout_s))

    def wait_for_subscribers(self, count: int, timeout_s: float) -> None:
        """Until every publisher has ``count`` matched subscriptions, or ``timeout_s``."""
        end = time.monotonic() + timeout_s
        while True:
            short = [t for t in self.publishers if self.subscribers(t) < count]
            if not short:
                return
            if time.monotonic() >= end:
                print(f"{PROG}: warning: fewer than {count} subscriber(s) after {timeout_s} s "
                      f"on {', '.join(short)}; playing anyway", file=sys.stderr)
                return
            time.sleep(0.02)

    def subscribers(self, topic: str) -> int:
        """Matched subscriptions of the publisher of recorded ``topic``."""
        return self.publishers[topic].get_subscription_count()

    def close(self) -> None:
        self.node.destroy_node()


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=PROG, description="Replay a rosbag2 bag onto ROS "
                                     "topics with the recorded timing, types and QoS.")
    parser.add_argument("bag", type=Path, help="rosbag2 directory or .mcap file")
    parser.add_argument("--rate", type=float, default=1.0,
                        help="playback speed factor (default 1.0)")
    parser.add_argument("--loop", action="store_true", help="replay until interrupted")
    parser.add_argument("--topics", nargs="+", metavar="T",
                        help="replay only these topics (with or without leading /)")
    parser.add_argument("--start-offset", type=float, default=0.0, metavar="S",
                        help="skip the first S seconds of the bag")
    parser.add_argument("--clock", action="store_true",
                        help="publish /clock (rosgraph_msgs/Clock) from the bag's log time")
    parser.add_argument("--remap", nargs="+", default=[], metavar="FROM:=TO",
                        help="publish topic FROM on TO")
    parser.add_argument("--wait", type=float, default=1.0, metavar="S",
                        help="seconds between creating the publishers and the first message, "
                             "so that subscribers are discovered (default 1.0)")
    parser.add_argument("--wait-for-subscribers", type=int, default=0, metavar="N",
                        help="after --wait, also wait until every replayed topic has N "
                             "matched subscribers (at most --wait-timeout s; default 0)")
    parser.add_argument("--wait-timeout", type=float, default=10.0, metavar="S",
                        help="longest wait for --wait-for-subscribers, then play anyway "
                             "with a warning (default 10)")
    parser.add_argument("--depth", type=int, default=0, metavar="N",
                        help="keep-last depth of every publisher instead of the recorded one "
                             "(0: recorded); a deep history lets a loaded subscriber lose "
                             "nothing")
    parser.add_argument("--quiet", action="store_true", help="no progress line")
    parser.add_argument("--foxglove", type=int, nargs="?", const=8765, metavar="PORT",
                        help="also serve the replay to Foxglove on ws://127.0.0.1:PORT (8765), "
                             "with the viz node's markers and tracks (docs/visualization.md)")
    return parser


def _check_args(args: argparse.Namespace) -> None:
    if not (args.rate > 0 and args.rate < float("inf")):
        raise ReplayError(f"--rate must be a positive number, got {args.rate}", EXIT_USAGE)
    if not (args.start_offset >= 0 and args.start_offset < float("inf")):
        raise ReplayError(f"--start-offset must be >= 0, got {args.start_offset}", EXIT_USAGE)
    if not (args.wait >= 0 and args.wait < float("inf")):
        raise ReplayError(f"--wait must be >= 0, got {args.wait}", EXIT_USAGE)
    if args.wait_for_subscribers < 0:
        raise ReplayError(f"--wait-for-subscribers must be >= 0, got "
                          f"{args.wait_for_subscribers}", EXIT_USAGE)
    if args.depth < 0:
        raise ReplayError(f"--depth must be >= 0, got {args.depth}", EXIT_USAGE)
    if not (args.wait_timeout >= 0 and args.wait_timeout < float("inf")):
        raise ReplayError(f"--wait-timeout must be >= 0, got {args.wait_timeout}", EXIT_USAGE)
    if args.foxglove is not None and (reason := port_unavailable(args.foxglove)):
        raise ReplayError(f"--foxglove {args.foxglove}: {reason}", EXIT_USAGE)


def start_viewers(port: int, drawn: bool) -> NodeGroup:
    """The Foxglove server on this process's DDS domain (this host) and, unless the bag holds
    the viz topics already (``drawn``: recorded by ``sil --foxglove``), the viz node; their
    output in a temporary directory."""
    log_dir = Path(tempfile.mkdtemp(prefix="replay-foxglove-"))
    viewers = NodeGroup(int(os.environ.get("ROS_DOMAIN_ID", "0")), log_dir)
    if not drawn:
        viewers.start("viz", "viz")
    viewers.start("foxglove", "foxglove", "-p", f"port:={port}")
    print(f"{PROG}: Foxglove on ws://127.0.0.1:{port} (logs in {log_dir})", file=sys.stderr)
    return viewers


def run(args: argparse.Namespace) -> int:
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    _check_args(args)
    remaps = parse_remaps(args.remap)
    with RawBagReader(args.bag) as bag:
        for note in bag.notes:
            if not args.quiet:
                print(f"{PROG}: note: {note}", file=sys.stderr)
        duration_s = (bag.end_ns - bag.start_ns) / NANOSECONDS
        if args.start_offset > duration_s:
            raise ReplayError(f"--start-offset {args.start_offset} s is beyond the end of the "
                              f"bag ({duration_s:.3f} s long)", EXIT_USAGE)
        plans = plan_topics(bag, args.topics, remaps)
        if not plans:
            raise ReplayError(f"{args.bag}: no messages to replay")
        for plan in plans:  # every type importable before anything starts
            installed_class(plan.msgtype)
        # main's handlers (KeyboardInterrupt, mass_sim.interrupt): nothing here spins an
        # executor.
        rclpy.init(args=["--ros-args"], signal_handler_options=SignalHandlerOptions.NO)
        player = viewers = None
        try:
            if args.foxglove is not None:
                viewers = start_viewers(args.foxglove, drawn=any(
                    plan.output.startswith(VIZ_NAMESPACE) for plan in plans))
            player = Player(plans, args)
            if args.wait > 0:
                time.sleep(args.wait)
            if args.wait_for_subscribers > 0:
                player.wait_for_subscribers(args.wait_for_subscribers, args.wait_timeout)
            if not args.quiet:
                print(f"{PROG}: " + ", ".join(
                    f"{plan.output} [{plan.msgtype}] {player.subscribers(plan.name)} subscriber(s)"
                    for plan in plans), file=sys.stderr)
            started = time.monotonic()
            count = player.play(bag, plans)
            played_s = time.monotonic() - started
            player.flush()
            if not args.quiet:
                print(f"{PROG}: published {count} messages on {len(plans)} topic(s) in "
                      f"{played_s:.3f} s", file=sys.stderr)
        finally:
            if player is not None:
                player.close()
            if viewers is not None:
                viewers.stop_all()
            rclpy.try_shutdown()
    return EXIT_OK


@interruptible(PROG, sigterm_code=EXIT_OK)
def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return run(args)
    except (ReplayError, BagError) as error:
        print(f"{PROG}: error: {error}", file=sys.stderr)
        return error.code if isinstance(error, ReplayError) else EXIT_BAG_ERROR


if __name__ == "__main__":
    sys.exit(main())
