"""What every run produces, whatever ran it (the offline loop, a ROS bag)."""

from __future__ import annotations

from dataclasses import dataclass

from mass_control.analysis.series import RunSeries


@dataclass(kw_only=True)
class RunOutcome:
    """A run's samples, whether it stayed bounded (and if not, when and why), and its cost.

    ``measured_on``: what the tracking metrics were measured on: ``truth`` (the plant's true
    state: offline, or a bag's ``plant/ground_truth``) or ``odom`` (a bag's odometry, which
    is the truth only when the sensors were perfect).
    """

    law: str
    series: RunSeries
    wall_s: float
    diverged_at_s: float | None = None
    divergence_reason: str | None = None
    measured_on: str = "truth"

    @property
    def bounded(self) -> bool:
        """True when no sample left the divergence limits."""
        return self.diverged_at_s is None

    @property
    def steps(self) -> int:
        """Number of control samples."""
        return len(self.series)
