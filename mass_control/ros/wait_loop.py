"""The nodes' own wait loops: subscriptions on a wait set of their own, raw messages taken.

rclpy's executors rebuild a wait set of every service, timer and QoS event of a node on each
spin (about 0.85 ms here, measured with cProfile), which caps a loop near 1 kHz; the
EventsExecutor delivered no message at all with these wheels (docs/nodes.md). So the hot
subscriptions get a wait set of their own (:class:`SubscriptionWaiter`) and their raw
messages are taken directly; services, timers and parameters are served by a plain executor
at a slower pace. A stop signal is seen when a wait ends: callers wait at most
``node_main.POLL_PERIOD_S`` at a time.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Sequence

from rclpy.executors import SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.subscription import Subscription

from mass_control.ros.node_main import running
from mass_sim.timing import NANOSECONDS


class SubscriptionWaiter:
    """Blocks until one of some subscriptions has data, or a timeout."""

    def __init__(self, node: Node) -> None:
        self._context = node.context
        self._wait_set = None
        self._capacity = -1

    def wait(self, subscriptions: Sequence[Subscription], timeout_ns: int) -> None:
        """Wait up to ``timeout_ns`` [ns] (>= 0) for any of ``subscriptions``; with none (a
        recorder that has not discovered its topics yet), sleep (rcl refuses an empty set)."""
        if not subscriptions:
            time.sleep(max(timeout_ns, 0) / NANOSECONDS)
            return
        if len(subscriptions) != self._capacity:
            self._wait_set = _rclpy.WaitSet(len(subscriptions), 0, 0, 0, 0, 0,
                                            self._context.handle)
            self._capacity = len(subscriptions)
        self._wait_set.clear_entities()
        for subscription in subscriptions:
            self._wait_set.add_subscription(subscription.handle)
        self._wait_set.wait(max(timeout_ns, 0))


def take_raw(subscription: Subscription) -> Iterator[tuple[bytes, dict]]:
    """Every serialized message waiting on ``subscription``, with its message info (stamps,
    publication sequence number), taken directly (no executor, no deserialization)."""
    handle = subscription.handle
    with handle:
        while True:
            taken = handle.take_message(subscription.msg_type, True)
            if taken is None:
                return
            yield taken


def spin_hot_subscription(node: Node, subscription: Callable[[], Subscription | None],
                          handle: Callable[[bytes], None], wait_ns: int,
                          service_period_ns: int,
                          after_wake: Callable[[int], None] | None = None,
                          after_service: Callable[[], None] | None = None) -> None:
    """Until shutdown: wait up to ``wait_ns`` for ``subscription()`` (None: not created yet),
    hand each raw message to ``handle``, call ``after_wake(now_ns)``, and serve the rest of
    the node (then ``after_service()``) every ``service_period_ns`` [ns, monotonic]."""
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    waiter = SubscriptionWaiter(node)
    next_service_ns = 0
    while running(node):
        hot = subscription()
        if hot is None:
            executor.spin_once(timeout_sec=service_period_ns / NANOSECONDS)
            continue
        waiter.wait([hot], wait_ns)
        for data, _ in take_raw(hot):
            handle(data)
            if not running(node):
                break
        now_ns = time.monotonic_ns()
        if after_wake is not None:
            after_wake(now_ns)
        if now_ns >= next_service_ns:
            executor.spin_once(timeout_sec=0.0)
            if after_service is not None:
                after_service()
            next_service_ns = now_ns + service_period_ns
