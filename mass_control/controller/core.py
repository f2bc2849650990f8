"""The controller without ROS: odometry in, the body wrench to send out, faults handled.

One call per odometry sample: the :class:`OdometryGuard` judges it; a usable sample is
turned into a measurement, the reference is sampled at its stamp, both yaws are made
continuous (:class:`HeadingContinuity`), and the :class:`LimitedLaw` gives the applied
wrench. A refused sample is answered with a zero wrench (stamped with its stamp, so a
lockstep plant is never left waiting); a sample after a fault restarts the law (fresh
history, no jump from stale differences). Before the first reference there is nothing to
track: no answer (counted); a reference that runs out later is a fault. Without valid
odometry for the guard's timeout, :meth:`ControllerCore.watchdog` answers a zero wrench at
once and then once a second. The node only moves bytes.

The applied command (issue 12): the TDE laws' U_{k-1} is the command that was really applied
over the last interval. A plant (or bridge) that reports it (:meth:`ControllerCore.on_applied`:
the body wrench it held over the interval that ends at odometry stamp t_k) corrects the law's
assumption at sample k whenever that wrench is not the one the controller sent last (a late
answer: the plant held the older one); without a report the law keeps its own. Equal
reports change nothing, so a lockstep run is the same to the bit.

A repeat of the last answered sample (the same stamp, frames and values: a lockstep plant
publishes its first sample again until it is answered) gets the same answer again, without
a law step, and is counted in ``repeats``: refused as a stamp that does not advance, it put
the controller in a fault and restarted the law at the next sample whenever the answer and
a re-publication crossed, so a run's wrenches depended on when the controller became active
(a replayed bag's 2999 of 3000 wrenches differed from the run's under load, 2026-12-15).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

from mass_control.controller.guard import OK, WAITING, OdometryGuard
from mass_control.controller.heading import HeadingContinuity
from mass_control.controller.limits import ZERO, CommandLimits, LimitedLaw
from mass_control.laws import ControlLaw
from mass_control.reference.horizon import ReferenceHorizon
from mass_sim.kinematics import Vec3
from mass_sim.measurement import OdometrySample, command_from_body_wrench
from mass_sim.timing import NANOSECONDS

WATCHDOG_PERIOD_NS = NANOSECONDS  # a zero wrench once a second while odometry is timed out
APPLIED_REPORTS_KEPT = 64  # reports of the applied wrench waiting for their odometry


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
        self.last_stamp_ns = -1  # the newest stamp of any answer given
        self._heading = HeadingContinuity()
        self._last_watchdog_ns: int | None = None
        self._applied: OrderedDict[int, Vec3] = OrderedDict()  # odometry stamp -> tau held
        self._sent: tuple[Vec3, float] | None = None  # last law answer: tau, its yaw [rad]
        self.applied_corrections = 0  # samples whose U_{k-1} the report corrected
        self._answered: tuple[tuple, Answer] | None = None  # the last law answer, its sample
        self.repeats = 0  # repeats of the last answered sample, answered again

    def restart(self) -> None:
        """Forget the law's history (activation, recovery after a fault)."""
        self.limited.reset()
        self._heading.restart()
        self._sent = None
        self._answered = None

    def on_applied(self, stamp_ns: int, tau_body: Vec3) -> None:
        """The body wrench [N, N, N m] the plant held over the interval ending at the
        odometry stamped ``stamp_ns`` (kept until that sample comes)."""
        self._applied[stamp_ns] = tau_body
        while len(self._applied) > APPLIED_REPORTS_KEPT:
            self._applied.popitem(last=False)

    def _correct_applied(self, stamp_ns: int) -> None:
        """Tell the law what was applied before sample ``stamp_ns``, if a report says it
        was not the controller's last answer."""
        applied = self._applied.pop(stamp_ns, None)
        if applied is None or self._sent is None or applied == self._sent[0]:
            return
        self.law.set_applied_command(command_from_body_wrench(self._sent[1], applied))
        self.applied_corrections += 1

    def on_odometry(self, stamp_ns: int, frame_id: str, child_frame_id: str,
                    sample: OdometrySample, now_ns: int) -> Answer | None:
        """The answer to one sample received at ``now_ns`` (controller clock), or None."""
        answer = self._answer(stamp_ns, frame_id, child_frame_id, sample, now_ns)
        if answer is not None:
            self.last_stamp_ns = max(self.last_stamp_ns, answer.stamp_ns)
        return answer

    def _answer(self, stamp_ns: int, frame_id: str, child_frame_id: str,
                sample: OdometrySample, now_ns: int) -> Answer | None:
        received = (stamp_ns, frame_id, child_frame_id, sample)
        if self._answered is not None and self._answered[0] == received \
                and self.guard.state == OK:
            self.repeats += 1
            return self._answered[1]
        fault = self.guard.check(stamp_ns, frame_id, child_frame_id, sample)
        if fault is not None:
            return Answer(stamp_ns, ZERO, fault)
        reference = None if self.horizon is None else self.horizon.sample(stamp_ns)
        if reference is None:
            self.no_reference += 1
            if self.guard.state == WAITING:
                return None  # not started yet: nothing to track, nothing to answer
            return Answer(stamp_ns, ZERO, self.guard.refuse(
                "no_reference", f"no reference point covers stamp {stamp_ns} ns"))
        if self.guard.state != OK:
            self._heading.restart()  # the turn is chosen again at the sample that restarts
        position_d, velocity_d, acceleration_d = reference
        eta, eta_dot, psi_d = self._heading.measure(sample, position_d[2])
        if self.guard.accept(stamp_ns, now_ns):
            self.restart()
        self._heading.commit(eta[2], psi_d)
        desired = ((position_d[0], position_d[1], psi_d), velocity_d, acceleration_d)
        self._correct_applied(stamp_ns)
        tau = self.limited.step(stamp_ns, eta, eta_dot, desired)
        self._sent = (tau, eta[2])
        answer = Answer(stamp_ns, tau)
        self._answered = (received, answer)
        return answer

    def watchdog(self, now_ns: int, clock_ns: int) -> Answer | None:
        """The zero wrench to send while odometry is timed out at ``now_ns`` (the timeout
        clock): at once, then every second; stamped ``clock_ns`` (the node's ROS clock, as
        nothing is being answered) but always after the last stamp answered, so that it is
        never taken for an answer (sim time stands still when a plant stops)."""
        if not self.guard.poll(now_ns):
            self._last_watchdog_ns = None
            return None
        last = self._last_watchdog_ns
        if last is not None and now_ns - last < WATCHDOG_PERIOD_NS:
            return None
        self._last_watchdog_ns = now_ns
        answer = Answer(max(clock_ns, self.last_stamp_ns + 1), ZERO, self.guard.reason)
        self.last_stamp_ns = answer.stamp_ns
        return answer

    @property
    def saturated_samples(self) -> int:
        """Samples whose wrench a limit changed."""
        return self.limited.limiter.saturated_samples
