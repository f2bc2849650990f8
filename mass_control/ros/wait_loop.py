"""The nodes' own spin loop: one subscription on a wait set, everything else at a slower pace.

rclpy's executors rebuild a wait set of every service, timer and QoS event of a node on each
spin (about 0.85 ms here, measured with cProfile), which caps a loop near 1 kHz; the
EventsExecutor delivered no message at all with these wheels (docs/nodes.md). So the hot
subscription gets a wait set of its own and its raw messages are taken directly; services,
timers and parameters are served by a plain executor every ``service_period_ns``.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from rclpy.executors import SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerGuardCondition
from rclpy.subscription import Subscription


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
    wait_set = _rclpy.WaitSet(1, 1, 0, 0, 0, 0, node.context.handle)
    interrupt = SignalHandlerGuardCondition(node.context)
    next_service_ns = 0
    while node.context.ok():
        hot = subscription()
        if hot is None:
            executor.spin_once(timeout_sec=service_period_ns / 1e9)
            continue
        wait_set.clear_entities()
        wait_set.add_subscription(hot.handle)
        wait_set.add_guard_condition(interrupt.handle)
        wait_set.wait(wait_ns)
        while node.context.ok():
            with hot.handle:
                taken = hot.handle.take_message(hot.msg_type, True)
            if taken is None:
                break
            handle(taken[0])
        now_ns = time.monotonic_ns()
        if after_wake is not None:
            after_wake(now_ns)
        if now_ns >= next_service_ns:
            executor.spin_once(timeout_sec=0.0)
            if after_service is not None:
                after_service()
            next_service_ns = now_ns + service_period_ns
