"""Zero-order hold of the commanded wrench with a timeout, as the plant (or a bridge) applies it.

Safety contract (docs/ros-interfaces.md): a non-finite wrench is ignored (the last valid one
stays) and counted; without a valid wrench for ``timeout_ns`` the command is zero.
Times are integer nanoseconds on the plant's clock.
"""

from __future__ import annotations

import math

from mass_sim.kinematics import Vec3

ZERO: Vec3 = (0.0, 0.0, 0.0)


class CommandHold:
    """The body-frame wrench to apply now: latest valid one, or zero after a timeout."""

    def __init__(self, timeout_ns: int) -> None:
        self.timeout_ns = timeout_ns
        self.tau_body: Vec3 = ZERO
        self.stamp_ns: int | None = None  # stamp of the odometry the held wrench answers
        self.received_ns: int | None = None
        self.rejected_non_finite = 0
        self.timeouts = 0
        self._timed_out = False

    def offer(self, stamp_ns: int, tau_body: Vec3, now_ns: int) -> bool:
        """Take a new wrench unless it is non-finite; returns whether it was accepted."""
        if not all(math.isfinite(value) for value in tau_body):
            self.rejected_non_finite += 1
            return False
        self.tau_body, self.stamp_ns, self.received_ns = tau_body, stamp_ns, now_ns
        self._timed_out = False
        return True

    @property
    def state(self) -> str:
        """What the hold applies: ``none yet``, ``held``, or ``zero (wrench timed out)``."""
        if self.received_ns is None:
            return "none yet"
        return "zero (wrench timed out)" if self._timed_out else "held"

    def command(self, now_ns: int) -> Vec3:
        """The wrench to hold over the next step (zero if none is fresh enough)."""
        if self.received_ns is None or now_ns - self.received_ns > self.timeout_ns:
            if not self._timed_out and self.received_ns is not None:
                self.timeouts += 1
            self._timed_out = self.received_ns is not None
            return ZERO
        return self.tau_body
