"""Raw subscriptions that a node's own loop takes itself, and the fixed-rate loop of a viewer.

The recorder, the Foxglove server and the viz node all subscribe to other nodes' topics with
raw subscriptions kept out of the executor (:class:`OwnLoop`) and take the messages
themselves (:func:`mass_control.ros.wait_loop.take_raw`). The two viewers poll at a fixed
rate (:func:`spin_at_rate`) on keep-last queues, so that a 1 kHz topic costs them one take
per tick instead of one wake-up per message, and the control loop is never waited for.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from rclpy.callback_groups import CallbackGroup
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.topic_endpoint_info import TopicEndpointInfo

from mass_control.ros.wait_loop import SubscriptionWaiter
from mass_sim.timing import NANOSECONDS


class OwnLoop(CallbackGroup):
    """A callback group no executor runs: the node's own loop takes these messages itself."""

    def can_execute(self, entity: Any) -> bool:
        """Never: keeps the subscriptions out of the executor's wait set."""
        return False

    def beginning_execution(self, entity: Any) -> bool:
        """Never."""
        return False

    def ending_execution(self, entity: Any) -> None:
        """Nothing to release."""


def never_called(data: bytes) -> None:
    """Subscription callback placeholder: the node's own loop takes the messages."""


def is_hidden(topic: str) -> bool:
    """A hidden topic (a name component starting with ``_``), as ``ros2 topic list`` hides."""
    return any(part.startswith("_") for part in topic.split("/"))


def viewer_qos(publishers: list[TopicEndpointInfo], depth: int) -> QoSProfile:
    """What a viewer asks of these publishers: the latest ``depth`` messages, never a resend.

    Transient local (reliable) when every publisher is, so that a late viewer gets the latched
    message (the reference horizon); else best effort and volatile: the publisher never waits
    for the viewer's acknowledgements, and a lost sample is simply not drawn.
    """
    latched = bool(publishers) and all(
        p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in publishers)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE if latched
                      else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                      else DurabilityPolicy.VOLATILE)


def spin_at_rate(node: Node, rate_hz: float, tick: Callable[[int], None]) -> None:
    """Until shutdown: ``tick(now_ns)`` every ``1 / rate_hz`` s on absolute deadlines (a late
    tick is not repeated), the node's services after each; Ctrl-C wakes the wait at once."""
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    waiter = SubscriptionWaiter(node)
    period_ns = round(NANOSECONDS / rate_hz)
    deadline_ns = time.monotonic_ns()
    while node.context.ok():
        now_ns = time.monotonic_ns()
        if now_ns < deadline_ns:
            waiter.wait([], deadline_ns - now_ns)
            continue
        tick(now_ns)
        executor.spin_once(timeout_sec=0.0)
        deadline_ns += period_ns
        if deadline_ns <= now_ns:
            deadline_ns = now_ns + period_ns
