"""Is an odometry sample fit to control with? The safety contract's checks, without ROS.

A sample is refused, and the controller put in a fault state, when a field the controller
uses is NaN/Inf, its stamp does not advance past the last accepted one, or its frames are
not the expected ones. No accepted sample for ``timeout_ns`` of the controller's own
(monotonic) clock is the ``odometry_timeout`` fault; it also forgets the last stamp, so a
restarted source whose clock starts again (a restarted plant, a new INS clock) is accepted.
A reference that ran out after the start is the ``no_reference`` fault. A sample used after
a fault, or more than ``timeout_ns`` after the previous one by the stamps (a gap), restarts
the law: its history would be stale (docs/reliability.md).
Stamps are only ever compared with stamps, never with the controller's clock.
"""

from __future__ import annotations

from mass_sim.measurement import OdometrySample
from mass_sim.timing import NANOSECONDS

WAITING, OK, FAULT = "waiting", "ok", "fault"
FAULT_KINDS = ("non_finite", "stamp_backwards", "wrong_frame", "odometry_timeout",
               "no_reference")


class OdometryGuard:
    """Checks each sample; tracks the state (waiting, ok, fault) and counts every fault kind."""

    def __init__(self, frame_id: str, child_frame_id: str, timeout_ns: int) -> None:
        self.frame_id, self.child_frame_id = frame_id, child_frame_id
        self.timeout_ns = timeout_ns
        self.state = WAITING
        self.reason: str | None = None  # the current (or last) fault, with its detail
        self.faults = dict.fromkeys(FAULT_KINDS, 0)
        self.recoveries = 0
        self.gaps = 0
        self.timed_out = False
        self._last_stamp_ns: int | None = None
        self._last_accepted_at_ns: int | None = None

    def check(self, stamp_ns: int, frame_id: str, child_frame_id: str,
              sample: OdometrySample) -> str | None:
        """None if the sample may be used, else the fault it raises (state -> fault)."""
        if frame_id != self.frame_id or child_frame_id != self.child_frame_id:
            return self.refuse("wrong_frame", f"frames ({frame_id!r}, {child_frame_id!r}), "
                               f"expected ({self.frame_id!r}, {self.child_frame_id!r})")
        if not sample.is_finite():
            bad = [name for name, value in zip(sample._fields, sample, strict=True)
                   if value - value != 0.0]
            return self.refuse("non_finite", f"non-finite {', '.join(bad)}")
        last = self._last_stamp_ns
        if last is not None and stamp_ns <= last:
            return self.refuse("stamp_backwards", f"stamp {stamp_ns} ns does not advance past "
                               f"{last} ns")
        return None

    def accept(self, stamp_ns: int, now_ns: int) -> bool:
        """Record a used sample received at ``now_ns``; True if the law must restart at it."""
        restart = self.state != OK
        if not restart and stamp_ns - self._last_stamp_ns > self.timeout_ns:
            self.gaps += 1
            restart = True
        if self.state == FAULT:
            self.recoveries += 1
        self.state, self.timed_out = OK, False
        self._last_stamp_ns, self._last_accepted_at_ns = stamp_ns, now_ns
        return restart

    def refuse(self, kind: str, detail: str) -> str:
        """Enter the fault ``kind`` (one of FAULT_KINDS); returns the reason with its detail."""
        self.faults[kind] += 1
        self.state, self.reason = FAULT, f"{kind}: {detail}"
        return self.reason

    def poll(self, now_ns: int) -> bool:
        """Apply the timeout at ``now_ns``; True while the odometry is timed out."""
        accepted_at = self._last_accepted_at_ns
        if not self.timed_out and accepted_at is not None \
                and now_ns - accepted_at > self.timeout_ns:
            self.timed_out = True
            self._last_stamp_ns = None
            self.refuse("odometry_timeout", f"no valid odometry for more than "
                        f"{self.timeout_ns / NANOSECONDS:g} s")
        return self.timed_out

