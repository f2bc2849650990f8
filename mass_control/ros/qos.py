"""QoS profiles of the contract (docs/ros-interfaces.md, docs/nodes.md).

- control (``odom``, ``wrench``, debug topics): reliable, volatile. Reliable because a
  recorder must not lose samples and lockstep must not lose a wrench. A reader keeps the last
  10 (a scheduling hiccup at 1 kHz is absorbed without growing the controller's latency); a
  writer keeps the last 1000 (one second at 1 kHz): once its history is full, a reliable
  keep-last writer (Fast DDS) waits at most its max_blocking_time (100 ms) for the slowest
  reader's acknowledgement, then drops the sample. With 10, a test recorder on a loaded CI
  machine lost 34 of 10,000 lockstep samples (2026-12-15), and a recorder paused while the
  plant published 500 samples lost some (test_recorder.py); with 1000 it loses none. A
  reader more than 1000 samples behind loses the oldest: the lockstep plant does not wait
  for it (a recorder paused while the plant published 3000 samples did not hold it back).
  The writer's depth costs memory, never latency: the readers' depth sets what a late
  reader catches up on.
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
CONTROL_PUBLISHER_QOS = control_qos(1000)
REFERENCE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                           reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)
CLOCK_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)
