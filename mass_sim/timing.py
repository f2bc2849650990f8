"""Time in integer nanoseconds, as ROS stamps carry it, and sleeping to absolute deadlines."""

from __future__ import annotations

import math
import time

NANOSECONDS = 1_000_000_000  # per second


def stamp_to_seconds(stamp_ns: int) -> float:
    """Seconds of an integer-nanosecond stamp, the one conversion every component uses."""
    return stamp_ns / NANOSECONDS


def sleep_until(deadline_ns: int, busy_tail_ns: int = 0) -> int:
    """Sleep to an absolute ``time.monotonic_ns()`` deadline; returns how late it woke [ns].

    The last ``busy_tail_ns`` are spent polling the clock instead of sleeping, which a 1 kHz
    loop needs (the scheduler's wake-up latency is then not added to every period).
    """
    remaining = deadline_ns - time.monotonic_ns()
    if remaining > busy_tail_ns:
        time.sleep((remaining - busy_tail_ns) / NANOSECONDS)
    while time.monotonic_ns() < deadline_ns:
        pass
    return time.monotonic_ns() - deadline_ns


class LatenessRecord:
    """Wake-up lateness [ns] of a loop's ticks in constant memory, for a run of any length.

    Counts in log-spaced bins, ``BINS_PER_DECADE`` per decade from 1 ns to 100 s (a longer
    lateness lands in the last bin), and the exact maximum. A quantile is the upper edge of
    the bin that holds it: never below the exact order statistic, at most 10^(1/64) - 1 =
    3.7 % above it (a list of every tick grew by 36 kB/s at 1 kHz).
    """

    BINS_PER_DECADE = 64
    DECADES = 11  # 1 ns .. 100 s

    def __init__(self) -> None:
        self.counts = [0] * (self.BINS_PER_DECADE * self.DECADES + 1)
        self.count = 0
        self.max_ns = 0

    def add(self, lateness_ns: int) -> None:
        """Count one tick that woke ``lateness_ns`` after its deadline (<= 1 ns: bin 0)."""
        index = 0 if lateness_ns <= 1 else min(
            len(self.counts) - 1, math.ceil(math.log10(lateness_ns) * self.BINS_PER_DECADE))
        self.counts[index] += 1
        self.count += 1
        self.max_ns = max(self.max_ns, lateness_ns)

    def quantile_ns(self, fraction: float) -> float:
        """The ``fraction`` quantile [ns]: the smallest bin edge with at least
        ceil(fraction * count) ticks at or below it (the maximum for the top bin)."""
        if self.count == 0:
            raise ValueError("no tick recorded")
        wanted, seen = max(1, math.ceil(fraction * self.count)), 0
        for index, count in enumerate(self.counts):
            seen += count
            if seen >= wanted:
                if index == len(self.counts) - 1:  # the overflow bin: no upper edge
                    return float(self.max_ns)
                return min(10.0 ** (index / self.BINS_PER_DECADE), float(self.max_ns))
        return float(self.max_ns)
