"""The controller without ROS: odometry in, the body wrench to send out, faults handled.

One call per odometry sample: the :class:`OdometryGuard` judges it; a usable sample is
turned into a measurement (yaw unwrapped), the reference is sampled at its stamp, and the
:class:`LimitedLaw` gives the applied wrench. A refused sample is answered with a zero
wrench (stamped with its stamp, so a lockstep plant is never left waiting); a sample after
a fault restarts the law (fresh history, no jump from stale differences). Before the first
reference there is nothing to track: no answer (counted); a reference that runs out later
is a fault. The node only moves bytes.
"""

from __future__ import annotations

from dataclasses import dataclass

from mass_control.command_limits import ZERO, CommandLimits
from mass_control.laws import ControlLaw
from mass_control.limited_law import LimitedLaw
from mass_control.odometry_guard import OK, WAITING, OdometryGuard
from mass_control.reference_horizon import ReferenceHorizon
from mass_sim.kinematics import Vec3
from mass_sim.measurement import OdometrySample, measurement_from_odometry


@dataclass(frozen=True)
class Answer:
    """The wrench [N, N, N m] (body frame) answering the odometry stamped ``stamp_ns``."""

    stamp_ns: int
    tau_body: Vec3
    fault: str | None = None  # why the wrench is zero, if it is a fault answer


class ControllerCore:
    """Guard + law + limits + reference horizon; counts what it could not use."""

    def __init__(self, law: ControlLaw, limits: CommandLimits, guard: OdometryGuard) -> None:
        self.law = law
        self.limited = LimitedLaw(law, limits)
        self.guard = guard
        self.horizon: ReferenceHorizon | None = None
        self.no_reference = 0
        self._previous_yaw: float | None = None

    def restart(self) -> None:
        """Forget the law's history (activation, recovery after a fault)."""
        self.limited.reset()
        self._previous_yaw = None

    def on_odometry(self, stamp_ns: int, frame_id: str, child_frame_id: str,
                    sample: OdometrySample, now_ns: int) -> Answer | None:
        """The answer to one sample received at ``now_ns`` (controller clock), or None."""
        fault = self.guard.check(stamp_ns, frame_id, child_frame_id, sample)
        if fault is not None:
            return Answer(stamp_ns, ZERO, fault)
        restarting = self.guard.state != OK
        eta, eta_dot = measurement_from_odometry(sample, None if restarting
                                                 else self._previous_yaw)
        reference = None if self.horizon is None else self.horizon.sample(stamp_ns, eta[2])
        if reference is None:
            self.no_reference += 1
            if self.guard.state == WAITING:
                return None  # not started yet: nothing to track, nothing to answer
            return Answer(stamp_ns, ZERO, self.guard.refuse(
                "no_reference", f"no reference point covers stamp {stamp_ns} ns"))
        if self.guard.accept(stamp_ns, now_ns):
            self.restart()
        self._previous_yaw = eta[2]
        return Answer(stamp_ns, self.limited.step(stamp_ns, eta, eta_dot, reference))

    @property
    def saturated_samples(self) -> int:
        """Samples whose wrench a limit changed."""
        return self.limited.limiter.saturated_samples
