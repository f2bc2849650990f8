"""``plant``: the simulated ship as a ROS 2 node (docs/nodes.md).

Integrates at ``rate_hz`` and publishes ``odom`` (nav_msgs/Odometry: what the scenario's sensors
measure; the true state with perfect sensors) and ``plant/disturbance`` (the true U_d, earth
frame, the sea's load included) every ``rate_hz / odometry_rate_hz`` steps (every step by
default; e.g. 50 Hz odometry from a 1 kHz plant, like an INS), and ``/diagnostics``; subscribes
``wrench`` (body frame, held between samples). Before an odometry sample whose last step did not
hold the wrench answering the previous sample (a late answer, a timeout), it publishes
``plant/applied_wrench`` (WrenchStamped, body frame, stamped with that sample's stamp): the
wrench it held over that step, which the controller's TDE takes as U_{k-1}. With noisy sensors
it also publishes the true state on ``plant/ground_truth`` (same type, frames and stamps; a
sample the sensors lose is still published there). In a sea, at ``environment_rate_hz``: the sea
at the vessel on ``environment/wrench`` (U_env, earth frame), ``environment/wind`` and
``environment/current`` (the air's and water's velocity over ground, Vector3Stamped, earth frame
[m/s]) and ``environment/wave_elevation`` (PointStamped: the free surface above the body origin,
NED, z = -elevation). Modes:

- ``lockstep``: publishes ``/clock`` and the odometry of a sampled step k, waits
  for the wrench stamped t_k (up to ``lockstep_timeout`` of wall time; then the step is
  counted as a fault and the held command is applied), integrates, repeats; a sample the
  sensors lose is not waited for (the held command applies, as offline). Same numbers as
  ``simulate`` with the same sample schedule.
- ``realtime``: a wall-clock loop at ``rate_hz`` with absolute deadlines; each step applies
  the latest valid wrench (zero-order hold, zero after ``wrench_timeout``).

``scenario`` (a preset or a YAML path, loaded by :mod:`mass_control.scenario`) gives the
vessel, model, disturbance, initial state, step and the divergence limits. At every sampled
step the state is judged against those limits (velocities, yaw rate, finiteness, as the
offline loop does): a state out of bounds is the run's divergence: the plant publishes that
sample if it is finite (a non-finite state never), reports ``diverged_at_s`` and the reason on
``/diagnostics`` (ERROR), logs it, stops integrating and exits with status 0 (the run ended;
it did not fail). The diagnostics also carry ``first_step_stamp_ns``, the stamp of step 0,
which a bag's evaluation takes as t = 0 of the run.

All physics is in :class:`mass_sim.plant.Plant`; this file only wires it to topics.
"""

from __future__ import annotations

import json
import sys
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from mass_control.messages.cdr import (
    OdometryEncoder,
    StampedEncoder,
    decode_wrench,
    encode_clock,
    encode_vector3,
    encode_wrench,
)
from mass_control.messages.diagnostics import ERROR, OK, WARN, diagnostic_array
from mass_control.ros.node_main import POLL_PERIOD_S, run_node, running
from mass_control.ros.parameters import (
    ParameterSpec,
    declare_parameters,
    scenario_override_parameters,
    scenario_overrides,
    scenario_parameter,
)
from mass_control.ros.qos import CLOCK_QOS, CONTROL_PUBLISHER_QOS, CONTROL_QOS
from mass_control.ros.scheduling import priority_parameter, request_fifo
from mass_control.ros.wait_loop import SubscriptionWaiter, take_raw
from mass_control.scenario import load_scenario
from mass_sim.command_hold import CommandHold
from mass_sim.measurement import command_from_body_wrench, odometry_from_state
from mass_sim.plant import SeaAtVessel
from mass_sim.timing import NANOSECONDS, LatenessRecord, sleep_until
from mass_sim.validation import ConfigurationError

MODES = ("realtime", "lockstep")
MATCH_SETTLE_S = 0.5
# Realtime: a start this late after start_time is refused: the reference node's horizon
# begins one point spacing (0.1 s) before its clock, so later stamps would precede it.
LATE_START_S = 0.05
END_OF_RUN_WAIT_S = 5.0  # wall time for the readers to take the last samples of a run
BUSY_TAIL_NS = 200_000  # realtime: poll the clock for the last 200 us before each tick


def plant_parameters(default_rate_hz: float, initial_state: tuple[float, ...] = (0.0,) * 6,
                     ) -> list[ParameterSpec]:
    """The plant's parameters; rate and initial state default to the scenario's."""
    return [
        ParameterSpec("initial_eta", list(initial_state[:3]), "initial pose x [m], y [m], "
                      "psi [rad] in the earth frame", kind="float3"),
        ParameterSpec("initial_eta_dot", list(initial_state[3:]), "initial earth-frame "
                      "velocity [m/s, m/s, rad/s]", kind="float3"),
        ParameterSpec("mode", "lockstep", "realtime: wall-clock loop; lockstep: wait for the "
                      "wrench of every step and publish /clock", kind="str", choices=MODES),
        ParameterSpec("rate_hz", default_rate_hz, "integration rate [Hz]",
                      strictly_positive=True),
        ParameterSpec("odometry_rate_hz", 0.0, "odometry rate [Hz]; must divide rate_hz "
                      "(0: every integration step)", minimum=0.0),
        ParameterSpec("duration", 0.0, "simulated time [s] after which the node exits "
                      "cleanly (0: run until stopped)", minimum=0.0),
        ParameterSpec("start_time", 0.0, "realtime: ROS time [s] of the first sample "
                      "(0: now); lockstep always starts at t = 0", minimum=0.0),
        ParameterSpec("wrench_timeout", 0.1, "apply zero command when no valid wrench came "
                      "for this long [s]", strictly_positive=True),
        ParameterSpec("lockstep_timeout", 1.0, "lockstep: wall time [s] to wait for the wrench "
                      "of a step before counting a fault and holding the last command",
                      strictly_positive=True),
        ParameterSpec("answer_grace", 0.0005, "realtime: wait up to this long [s] past a tick "
                      "for the answer to the last sample before integrating with the held "
                      "command; the next odometry is then published as late (stamped on time)",
                      minimum=0.0),
        ParameterSpec("startup_timeout", 60.0, "lockstep: wall time [s] to wait for the first "
                      "wrench (discovery, activation) before giving up", strictly_positive=True),
        ParameterSpec("wait_for_subscribers", 0, "before the first step, wait until this many "
                      "subscriptions are matched on odom (e.g. 2: controller and recorder), so "
                      "that no subscriber misses the start", kind="int", minimum=0),
        ParameterSpec("environment_rate_hz", 50.0, "rate [Hz] of the environment/* topics "
                      "in a sea (rounded to whole odometry samples; 0: every sample)",
                      minimum=0.0),
        ParameterSpec("frame_id", "world_ned", "earth frame of odometry and disturbance",
                      kind="str"),
        ParameterSpec("child_frame_id", "base_link_frd", "body frame of the odometry twist",
                      kind="str"),
        priority_parameter("realtime"),
    ]


def odometry_decimation(params: dict) -> int:
    """Integration steps per odometry sample, checked: it must be a whole number and the
    wrench timeout must outlast one odometry period."""
    rate_hz, odometry_hz = params["rate_hz"], params["odometry_rate_hz"] or params["rate_hz"]
    every = round(rate_hz / odometry_hz)
    if every < 1 or abs(every * odometry_hz - rate_hz) > 1e-9 * rate_hz:
        raise ConfigurationError(f"parameter 'plant.odometry_rate_hz' must divide rate_hz = "
                                 f"{rate_hz:g} Hz into whole steps, got {odometry_hz:g}")
    if params["wrench_timeout"] <= 1.0 / odometry_hz:
        raise ConfigurationError(f"parameter 'plant.wrench_timeout' must exceed one odometry "
                                 f"period ({1.0 / odometry_hz:g} s), got "
                                 f"{params['wrench_timeout']:g}")
    return every


class PlantNode(Node):
    """The ship model behind the odometry/wrench contract."""

    def __init__(self) -> None:
        super().__init__("plant")
        chosen = declare_parameters(self, [scenario_parameter(),
                                           *scenario_override_parameters()])
        loaded = load_scenario(chosen["scenario"], scenario_overrides(chosen))
        scenario, self.limits = loaded.plant, loaded.limits
        self.params = declare_parameters(self, plant_parameters(1.0 / scenario.dt_s,
                                                                scenario.initial_state))
        self.dt_ns = round(NANOSECONDS / self.params["rate_hz"])
        self.dt_s = self.dt_ns / NANOSECONDS
        self.odometry_every = odometry_decimation(self.params)
        self.plant = scenario.build_plant()
        self.sensor = loaded.make_sensor(self.dt_s)
        self.environment_every = self._environment_decimation()
        self.state = self.params["initial_eta"] + self.params["initial_eta_dot"]
        self.hold = CommandHold(round(self.params["wrench_timeout"] * NANOSECONDS))
        self.inbox: list[bytes] = []
        self.counters = {"steps": 0, "samples": 0, "same_step": 0, "late": 0, "missed": 0,
                         "lockstep_timeouts": 0, "bad_messages": 0, "sensor_lost": 0}
        self.published = False  # whether this step's odometry was published
        self._last_odometry: bytes | None = None
        self.lateness = LatenessRecord()  # realtime: wake-up after each absolute deadline
        self.first_step_ns: int | None = None
        self.divergence: tuple[float, str] | None = None  # (t [s] of the run, reason)
        self._wall_started = time.monotonic()
        self._odometry = OdometryEncoder(self.params["frame_id"], self.params["child_frame_id"])
        self._disturbance = StampedEncoder(self.params["frame_id"], 6)
        self._vector = StampedEncoder(self.params["frame_id"], 3)
        self._body_wrench = StampedEncoder(self.params["child_frame_id"], 6)
        self.applied_tau = (0.0, 0.0, 0.0)  # the body wrench held over the last step
        self.answered_tau: tuple | None = None  # the wrench answering the last sample, if held
        self._last_sample_ns: int | None = None  # the stamp of the last published odometry
        stream = CONTROL_PUBLISHER_QOS
        self.applied_publisher = self.create_publisher(WrenchStamped, "plant/applied_wrench",
                                                       stream)
        self.odom_publisher = self.create_publisher(Odometry, "odom", stream)
        self.truth_publisher = (None if self.sensor is None else
                                self.create_publisher(Odometry, "plant/ground_truth", stream))
        self.environment_publishers = (None if self.plant.environment is None else {
            "wrench": self.create_publisher(WrenchStamped, "environment/wrench", stream),
            "wind": self.create_publisher(Vector3Stamped, "environment/wind", stream),
            "current": self.create_publisher(Vector3Stamped, "environment/current", stream),
            "wave": self.create_publisher(PointStamped, "environment/wave_elevation", stream)})
        self.disturbance_publisher = self.create_publisher(WrenchStamped, "plant/disturbance",
                                                           stream)
        self.stream_publishers = [publisher for publisher in (
            self.applied_publisher, self.odom_publisher, self.truth_publisher,
            self.disturbance_publisher, *(self.environment_publishers or {}).values())
            if publisher is not None]
        self.diagnostics_publisher = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.clock_publisher = (self.create_publisher(Clock, "/clock", CLOCK_QOS)
                                if self.params["mode"] == "lockstep" else None)
        self.wrench_subscription = self.create_subscription(
            WrenchStamped, "wrench", self.inbox.append, CONTROL_QOS, raw=True)
        self._waiter = SubscriptionWaiter(self)
        self.executor_for_services = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor_for_services.add_node(self)

    # --- one step ----------------------------------------------------------------------

    def is_sampled(self, step: int) -> bool:
        """Whether step ``step`` publishes odometry."""
        return step % self.odometry_every == 0

    def _environment_decimation(self) -> int:
        """Integration steps between two publications of the environment topics."""
        rate_hz = self.params["environment_rate_hz"]
        samples_per_second = self.params["rate_hz"] / self.odometry_every
        every_sample = max(1, round(samples_per_second / rate_hz)) if rate_hz > 0.0 else 1
        return every_sample * self.odometry_every

    def publish_sample(self, step: int, stamp_ns: int) -> bool:
        """Prepare the step (the sea's held inputs); at the sampled steps publish /clock
        (lockstep), odometry, truth and disturbance (``published``: whether the odometry
        was); False (and the divergence reported) when the state has left the scenario's
        bounds."""
        self.published = False
        self.plant.prepare_step(step * self.dt_s, self.state, self.dt_s)
        if not self.is_sampled(step):
            if self.sensor is not None:
                self.sensor.record(step, self.state)
            return True
        if self.first_step_ns is None:
            self.first_step_ns = stamp_ns
        reason = self.limits.state_violation(self.state)
        if reason is not None:
            if all(value - value == 0.0 for value in self.state):
                self._publish_state(step, stamp_ns)
            self.divergence = (step * self.dt_s, reason)
            self.get_logger().error(f"diverged at t = {step * self.dt_s:.3f} s: {reason}; "
                                    "stopped integrating")
            return False
        self._publish_state(step, stamp_ns)
        return True

    def _publish_state(self, step: int, stamp_ns: int) -> None:
        if self.clock_publisher is not None:
            self.clock_publisher.publish(encode_clock(stamp_ns))
        state, t_s = self.state, step * self.dt_s
        truth = odometry_from_state(state)
        if self.sensor is None:
            measured = truth
        else:
            self.truth_publisher.publish(self._odometry.encode(stamp_ns, truth))
            measured = self.sensor.measure(step, state)
        if measured is None:
            self.counters["sensor_lost"] += 1
        else:
            if self.applied_tau != self.answered_tau:  # only what the controller cannot know
                self.applied_publisher.publish(encode_wrench(self._body_wrench, stamp_ns,
                                                             self.applied_tau))
            self.answered_tau = None  # until the wrench answering this sample is held
            self._last_sample_ns = stamp_ns
            self._last_odometry = self._odometry.encode(stamp_ns, measured)
            self.odom_publisher.publish(self._last_odometry)
            self.published = True
        self.disturbance_publisher.publish(encode_wrench(
            self._disturbance, stamp_ns, self.plant.disturbance_earth(t_s, state)))
        if self.environment_publishers is not None and step % self.environment_every == 0:
            self._publish_sea(stamp_ns, self.plant.sea_at_vessel(t_s, state))

    def _publish_sea(self, stamp_ns: int, sea: SeaAtVessel) -> None:
        publishers, vector = self.environment_publishers, self._vector
        publishers["wrench"].publish(encode_wrench(self._disturbance, stamp_ns,
                                                   sea.load_earth))
        publishers["wind"].publish(encode_vector3(vector, stamp_ns, sea.wind_velocity_ned))
        publishers["current"].publish(encode_vector3(vector, stamp_ns,
                                                     sea.current_velocity_ned))
        publishers["wave"].publish(encode_vector3(vector, stamp_ns, (
            self.state[0], self.state[1], -sea.wave_elevation_m)))

    def take_wrenches(self, now_ns: int) -> None:
        """Move every waiting wrench into the hold (newest last); count malformed ones."""
        self.inbox.extend(data for data, _ in take_raw(self.wrench_subscription))
        for data in self.inbox:
            try:
                stamp_ns, _, tau_body = decode_wrench(data)
            except ValueError:
                self.counters["bad_messages"] += 1
                continue
            self.hold.offer(stamp_ns, tau_body, now_ns)
        self.inbox.clear()

    def integrate(self, step: int, stamp_ns: int) -> None:
        """Advance the state by one step with the held command (body wrench -> earth)."""
        tau = self.hold.command(stamp_ns)
        if self.published:
            self.counters["samples"] += 1
            if self.hold.stamp_ns == stamp_ns:
                self.counters["same_step"] += 1
        self.applied_tau = tau
        if self.hold.stamp_ns == self._last_sample_ns and tau == self.hold.tau_body:
            self.answered_tau = tau  # what the controller sent for the last sample
        u_earth = command_from_body_wrench(self.state[2], tau)
        self.state = self.plant.advance(step * self.dt_s, self.state, u_earth, self.dt_s)
        self.counters["steps"] += 1

    def wait_for_wrench(self, stamp_ns: int, timeout_s: float) -> bool:
        """Block until the wrench stamped ``stamp_ns`` is held, or ``timeout_s`` passed
        (lockstep's wait; realtime's ``answer_grace``)."""
        deadline = time.monotonic() + timeout_s
        while self.hold.stamp_ns != stamp_ns:
            remaining = deadline - time.monotonic()
            if remaining <= 0.0 or not running(self):
                return False
            self._waiter.wait([self.wrench_subscription], int(min(remaining, 0.1) * NANOSECONDS))
            self.take_wrenches(stamp_ns)
        return True

    def wait_for_readers(self, timeout_s: float) -> bool:
        """Until every reliable reader acknowledged every sample of the 1 kHz topics, at most
        ``timeout_s`` [s] in all; whether they all did. The writers keep the last 1000
        samples (ros/qos.py): a plant that exits at once takes with it what a slow recorder
        has not yet received (a test's recorder missed the last 46 of 10,000)."""
        give_up = time.monotonic() + timeout_s
        for publisher in self.stream_publishers:
            remaining_ns = round((give_up - time.monotonic()) * NANOSECONDS)
            if remaining_ns <= 0 or not publisher.wait_for_all_acked(
                    Duration(nanoseconds=remaining_ns)):
                return False
        return True

    def report(self, stamp_ns: int) -> None:
        """Publish /diagnostics and serve parameter services (about once a second)."""
        hold, counters = self.hold, self.counters
        faults = (counters["lockstep_timeouts"] + counters["bad_messages"]
                  + hold.rejected_non_finite + hold.timeouts)
        level = OK if faults == 0 else (WARN if counters["lockstep_timeouts"] == 0 else ERROR)
        message = "running" if faults == 0 else "faults counted (see values)"
        if self.divergence is not None:
            level = ERROR
            message = f"diverged at t = {self.divergence[0]:.3f} s: {self.divergence[1]}"
        values = self.status_values()
        self.diagnostics_publisher.publish(diagnostic_array(
            stamp_ns, "mass_control: plant", self.get_name(), level, message, values))
        self.executor_for_services.spin_once(timeout_sec=0.0)

    # --- the loops ---------------------------------------------------------------------

    def last_step(self) -> int | None:
        """Number of samples to publish (duration / dt), or None to run forever."""
        duration = self.params["duration"]
        return round(duration / self.dt_s) if duration > 0.0 else None

    def run_lockstep(self) -> int:
        """Publish, wait for the answer, integrate; deterministic.

        The subscribers are waited for before sample 0 is first published: published before
        the recorder had matched, it was lost to the recorder whenever the controller
        answered that first publication (test runs under load recorded bags without sample 0).
        """
        self._wait_for_subscribers(time.monotonic() + self.params["startup_timeout"])
        steps = self.last_step()
        report_every = max(1, round(1.0 / self.dt_s))
        step = 0
        answered = False  # whether the controller has answered a first sample
        while running(self) and (steps is None or step < steps):
            stamp_ns = step * self.dt_ns
            if not self.publish_sample(step, stamp_ns):
                break
            if not answered:
                if self.published and not self._wait_for_first_wrench(stamp_ns):
                    return 0 if not running(self) else 1
                answered = self.published
            elif self.published and not self.wait_for_wrench(
                    stamp_ns, self.params["lockstep_timeout"]):
                if not running(self):
                    break
                self.counters["lockstep_timeouts"] += 1
                self.get_logger().warning(f"lockstep: no wrench for t = {stamp_ns} ns within "
                                          f"{self.params['lockstep_timeout']} s; holding")
            self.integrate(step, stamp_ns)
            step += 1
            if step % report_every == 0:
                self.report(stamp_ns)
        self.report(step * self.dt_ns)
        return 0

    def _wait_for_first_wrench(self, stamp_ns: int) -> bool:
        """Re-publish the first sample (stamped ``stamp_ns``) until the controller answers it
        (discovery, activation)."""
        give_up = time.monotonic() + self.params["startup_timeout"]
        while not self.wait_for_wrench(stamp_ns, 0.2):
            if not running(self):
                return False
            if time.monotonic() > give_up:
                self.get_logger().error(f"lockstep: no wrench answered the first odometry within "
                                        f"{self.params['startup_timeout']} s; exiting")
                return False
            if self.clock_publisher is not None:
                self.clock_publisher.publish(encode_clock(stamp_ns))
            self.odom_publisher.publish(self._last_odometry)
            self.executor_for_services.spin_once(timeout_sec=0.0)
        return True

    def _wait_for_subscribers(self, give_up: float) -> None:
        """Until ``wait_for_subscribers`` odom subscriptions are matched (or ``give_up``),
        then a moment more: the subscriber's side of a match can complete after ours, and a
        sample published before it would be lost to it (volatile)."""
        wanted = self.params["wait_for_subscribers"]
        while (self.odom_publisher.get_subscription_count() < wanted
               and running(self) and time.monotonic() < give_up):
            self.executor_for_services.spin_once(timeout_sec=0.05)
        if wanted:
            settle = time.monotonic() + MATCH_SETTLE_S
            while running(self) and time.monotonic() < settle:
                self.executor_for_services.spin_once(timeout_sec=0.05)

    def run_realtime(self) -> int:
        """Absolute-deadline loop: sleep to tick k, take wrenches (waiting up to
        ``answer_grace`` for the answer to sample k-1), integrate, publish."""
        self._wait_for_subscribers(time.monotonic() + self.params["startup_timeout"])
        request_fifo(self.params["realtime_priority"], self.get_logger())
        start_ns = self._realtime_start_ns()
        if start_ns is None:
            return 1
        steps = self.last_step()
        report_every = max(1, round(1.0 / self.dt_s))
        grace_s = self.params["answer_grace"]
        started = time.monotonic_ns()
        step = 0
        while running(self) and (steps is None or step < steps):
            stamp_ns = start_ns + step * self.dt_ns
            if not self.publish_sample(step, stamp_ns):
                break
            lateness = sleep_until(started + (step + 1) * self.dt_ns, BUSY_TAIL_NS)
            self.lateness.add(lateness)
            if lateness > self.dt_ns:
                self.counters["missed"] += 1
            elif lateness > self.dt_ns // 10:
                self.counters["late"] += 1
            self.take_wrenches(stamp_ns)
            if self.published and self.hold.stamp_ns != stamp_ns and grace_s > 0.0:
                self.wait_for_wrench(stamp_ns, grace_s)
            self.integrate(step, stamp_ns)
            step += 1
            if step % report_every == 0:
                self.report(stamp_ns)
        self.report(start_ns + step * self.dt_ns)
        return 0

    def _realtime_start_ns(self) -> int | None:
        """The stamp of step 0: ``start_time``, slept until (now when 0); None when it has
        passed by more than LATE_START_S (the reference's t = 0 is that time: a plant
        running behind it would publish stamps no reference horizon covers)."""
        start_ns = round(self.params["start_time"] * NANOSECONDS)
        now_ns = self.get_clock().now().nanoseconds
        if start_ns == 0:
            return now_ns
        if now_ns - start_ns > LATE_START_S * NANOSECONDS:
            self.get_logger().error(
                f"realtime: started {(now_ns - start_ns) / NANOSECONDS:.2f} s after start_time "
                f"= {self.params['start_time']:.3f}; give a later start_time")
            return None
        wake = time.monotonic() + (start_ns - now_ns) / NANOSECONDS
        while running(self) and time.monotonic() < wake:  # a Ctrl-C does not wait for it
            time.sleep(max(0.0, min(POLL_PERIOD_S, wake - time.monotonic())))
        return start_ns

    def status_values(self) -> dict:
        """The counters, the command hold, t = 0 of the run and its divergence, if any."""
        hold, counters = self.hold, self.counters
        diverged_at_s, reason = self.divergence or (None, None)
        return {"mode": self.params["mode"], **counters,
                "same_step_fraction": counters["same_step"] / max(counters["samples"], 1),
                "non_finite_wrenches": hold.rejected_non_finite,
                "wrench_timeouts": hold.timeouts, "command": hold.state,
                "first_step_stamp_ns": self.first_step_ns, "diverged_at_s": diverged_at_s,
                "divergence_reason": reason}

    def summary(self) -> dict:
        """Counters of the whole run, period error percentiles [us] and the step rate."""
        wall_s = time.monotonic() - self._wall_started
        steps = self.counters["steps"]
        summary = {**self.status_values(), "wall_s": wall_s,
                   "steps_per_wall_s": steps / wall_s if wall_s > 0 else 0.0}
        if self.lateness.count:
            summary["period_error_us"] = {  # p50, p99 within 3.7 % (LatenessRecord)
                "p50": self.lateness.quantile_ns(0.5) / 1e3,
                "p99": self.lateness.quantile_ns(0.99) / 1e3,
                "max": self.lateness.max_ns / 1e3}
        return summary


def spin_plant(node: PlantNode) -> int:
    """Run the loop of the configured mode, let the readers take the last samples, log the
    run's summary as one JSON line."""
    run = node.run_lockstep if node.params["mode"] == "lockstep" else node.run_realtime
    code = run()
    if running(node) and not node.wait_for_readers(END_OF_RUN_WAIT_S):
        node.get_logger().warning(f"a reader had not taken every sample {END_OF_RUN_WAIT_S} s "
                                  "after the run; exiting anyway")
    node.get_logger().info("summary " + json.dumps(node.summary()))
    return code


def main() -> int:
    """Entry point of the ``plant`` executable."""
    return run_node("plant", PlantNode, spin_plant)


if __name__ == "__main__":
    sys.exit(main())
