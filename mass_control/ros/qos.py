"""QoS profiles of the contract (docs/ros-interfaces.md, docs/nodes.md).

- control (``odom``, ``wrench``, debug topics): reliable, keep last 10, volatile. Reliable
  because a recorder must not lose samples and lockstep must not lose a wrench; depth 10
  absorbs a scheduling hiccup at 1 kHz without growing latency.
- reference: reliable, keep last 1, transient local: a controller that starts (or is
  activated) late still gets the current horizon at once.
- clock: reliable, keep last 1 (rclpy's own /clock subscription is best effort, which
  matches a reliable publisher).
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy


def control_qos(depth: int) -> QoSProfile:
    """The control profile with another history depth (a subscriber that must not drop)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


CONTROL_QOS = control_qos(10)
REFERENCE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                           reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)
CLOCK_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)
