"""``controller``: one of the three laws as a managed (lifecycle) ROS 2 node (docs/nodes.md).

Subscribes ``odom`` (nav_msgs/Odometry) and ``reference`` (MultiDOFJointTrajectory);
publishes ``wrench`` (body frame, stamped with the odometry stamp it answers) and the debug
topics ``controller/sliding_surface``, ``controller/gains/k1``, ``controller/gains/k2`` and,
for the TDE laws, ``controller/tde_estimate`` (earth frame). One law step per odometry
message, with the message stamps as the only time base. ``applied_wrench_topic``
(default ``plant/applied_wrench``; empty: none) carries what the plant really applied before
each sample, which the TDE laws take as U_{k-1} (:class:`ControllerCore`). Commands are
published only while the node is active; ``autostart:=true`` configures and activates it at
start-up.

``scenario`` (a preset or a YAML path) gives the nominal model (the scenario's vessel and
Coriolis form), the law's gains (config/laws/<law>.yaml with the scenario's overrides) and
the output limits; each gain and limit is also a parameter of its own, defaulting to those.

Safety contract (docs/reliability.md), all in :class:`ControllerCore`: bad odometry is
answered with a zero wrench, no valid odometry for ``odom_timeout`` (own clock) makes
it publish a zero wrench (stamped with its ROS clock) at once and then every second, the
wrench is saturated and rate limited, and every fault and recovery is published on
``/diagnostics`` at once.
"""

from __future__ import annotations

import sys
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.subscription import Subscription
from trajectory_msgs.msg import MultiDOFJointTrajectory

from mass_control.controller.core import Answer, ControllerCore
from mass_control.controller.guard import FAULT, OK, OdometryGuard
from mass_control.controller.limits import CommandLimits
from mass_control.laws import LAW_NAMES
from mass_control.messages.cdr import (
    StampedEncoder,
    decode_odometry,
    decode_trajectory,
    decode_wrench,
    encode_vector3,
    encode_wrench,
)
from mass_control.messages.diagnostics import ERROR, WARN, diagnostic_array
from mass_control.messages.diagnostics import OK as LEVEL_OK
from mass_control.reference.horizon import ReferenceHorizon
from mass_control.ros.node_main import run_node
from mass_control.ros.parameters import ParameterSpec, declare_parameters, scenario_parameter
from mass_control.ros.qos import CONTROL_PUBLISHER_QOS, CONTROL_QOS, REFERENCE_QOS, control_qos
from mass_control.ros.scheduling import priority_parameter, request_fifo
from mass_control.ros.wait_loop import spin_hot_subscription, take_raw
from mass_control.scenario import Scenario, load_scenario
from mass_sim.timing import NANOSECONDS

SERVICE_PERIOD_S = 0.02  # lifecycle/parameter services, timers and the reference: 50 Hz
SATURATION_NAMES = ("max_force_x", "max_force_y", "max_torque_z")
RATE_LIMIT_NAMES = ("max_force_rate_x", "max_force_rate_y", "max_torque_rate_z")
AXES = ("surge force X", "sway force Y", "yaw moment N")
UNITS = ("N", "N", "N m")


def common_parameters(limits: CommandLimits) -> list[ParameterSpec]:
    """Parameters every law shares; the output limits default to the scenario's."""
    return [
        ParameterSpec("frame_id", "world_ned", "expected earth frame of odometry/reference",
                      kind="str"),
        ParameterSpec("child_frame_id", "base_link_frd", "expected body frame (wrench frame)",
                      kind="str"),
        ParameterSpec("autostart", False, "configure and activate at start-up", kind="bool"),
        ParameterSpec("applied_wrench_topic", "plant/applied_wrench", "the body wrench the "
                      "plant applied before each sample, for the TDE's U_{k-1} (empty: none)",
                      kind="str"),
        ParameterSpec("odom_timeout", 0.5, "no valid odometry for this long [s] (own steady "
                      "clock; sim time under use_sim_time): fault, zero wrench; also the "
                      "stamp gap that restarts the law",
                      strictly_positive=True),
        priority_parameter("wall-clock runs (use_sim_time false), once active"),
        ParameterSpec("odom_queue_depth", 10, "odometry subscription depth (keep last); raise "
                      "it when replaying faster than the controller keeps up", kind="int",
                      minimum=1),
        *(ParameterSpec(name, default, f"saturation of {axis} [{unit}] (default: the "
                        "scenario's)", strictly_positive=True)
          for name, default, axis, unit in zip(SATURATION_NAMES, limits.max_abs, AXES, UNITS)),
        *(ParameterSpec(name, default, f"rate limit of {axis} [{unit}/s] (0: none; default: "
                        "the scenario's)", minimum=0.0)
          for name, default, axis, unit in zip(RATE_LIMIT_NAMES, limits.max_rate, AXES,
                                               UNITS)),
    ]


def command_limits(params: dict[str, Any]) -> CommandLimits:
    """The output limits from the node's parameters."""
    return CommandLimits(tuple(params[name] for name in SATURATION_NAMES),
                         tuple(params[name] for name in RATE_LIMIT_NAMES))


def law_parameter_specs(law: str, gains: dict[str, Any]) -> list[ParameterSpec]:
    """The law's gains, with ``gains`` (Table 1 of config/laws/<law>.yaml and the scenario's
    overrides) as defaults."""
    specs = []
    for name, default in gains.items():
        if name == "law":
            continue
        kind = "float3" if isinstance(default, list) else (
            "str" if isinstance(default, str) else "float")
        specs.append(ParameterSpec(name, default, f"{law} gain/option '{name}' (Table 1; "
                                   "docs/model-and-laws)", kind=kind))
    return specs


def parameter_names(scenario: Scenario) -> set[str]:
    """Every parameter the node may declare, for any law, with ``scenario``'s defaults."""
    names = {"scenario", "law"} | {spec.name for spec in common_parameters(
        scenario.command_limits)}
    for law in LAW_NAMES:
        names |= {spec.name for spec in law_parameter_specs(law, scenario.law_parameters(law))}
    return names


class ControllerNode(LifecycleNode):
    """A thin shell: messages in, :class:`ControlLaw` step, messages out."""

    def __init__(self) -> None:
        super().__init__("controller")
        scenario_name, law_name = declare_parameters(self, [
            scenario_parameter(), ParameterSpec("law", "ast_tde", "control law", kind="str",
                                                choices=LAW_NAMES)]).values()
        scenario = load_scenario(scenario_name)
        self.params = declare_parameters(self, common_parameters(scenario.command_limits))
        gains = declare_parameters(self, law_parameter_specs(
            law_name, scenario.law_parameters(law_name)))
        law = scenario.make_law(law_name, {**gains, "law": law_name})
        self.core = ControllerCore(law, command_limits(self.params), OdometryGuard(
            self.params["frame_id"], self.params["child_frame_id"],
            round(self.params["odom_timeout"] * NANOSECONDS)))
        self.counters = {"odometry": 0, "commands": 0, "zero_commands": 0, "bad_message": 0,
                         "bad_reference": 0, "wrong_frame_reference": 0}
        self._reported_state = self.core.guard.state
        self._sim_time = bool(self.get_parameter("use_sim_time").value)
        self._wrench_encoder = StampedEncoder(self.params["child_frame_id"], 6)
        self._vector_encoder = StampedEncoder(self.params["frame_id"], 3)
        self._outputs: dict[str, Any] = {}
        self._inputs: list[Any] = []
        self.odometry_subscription: Subscription | None = None
        self.applied_subscription: Subscription | None = None
        self._report_timer = None
        if self.params["autostart"]:
            self.trigger_configure()
            self.trigger_activate()

    # --- lifecycle ---------------------------------------------------------------------

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Create publishers (lifecycle: silent until active) and subscriptions."""
        topics = {"wrench": ("wrench", WrenchStamped), "s": ("controller/sliding_surface",
                  Vector3Stamped), "k1": ("controller/gains/k1", Vector3Stamped),
                  "k2": ("controller/gains/k2", Vector3Stamped)}
        if self.core.law.tde_estimate is not None:
            topics["tde"] = ("controller/tde_estimate", Vector3Stamped)
        self._outputs = {key: self.create_lifecycle_publisher(kind, topic, CONTROL_PUBLISHER_QOS)
                            for key, (topic, kind) in topics.items()}
        self._diagnostics = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.odometry_subscription = self.create_subscription(
            Odometry, "odom", self.on_odometry, control_qos(self.params["odom_queue_depth"]),
            raw=True)
        self._inputs = [self.odometry_subscription, self.create_subscription(
            MultiDOFJointTrajectory, "reference", self.on_reference, REFERENCE_QOS, raw=True)]
        if self.params["applied_wrench_topic"]:
            self.applied_subscription = self.create_subscription(
                WrenchStamped, self.params["applied_wrench_topic"], self.on_applied,
                CONTROL_QOS, raw=True)
            self._inputs.append(self.applied_subscription)
        self._report_timer = self.create_timer(1.0, self.report)
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Start from a clean law state at the next odometry; realtime priority on the wall
        clock (the plant's answer must arrive within its step)."""
        self.core.restart()
        if not self._sim_time:
            request_fifo(self.params["realtime_priority"], self.get_logger())
        return super().on_activate(state)

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop publishing commands (the plant then times out to zero)."""
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Drop publishers, subscriptions and the timer."""
        for publisher in self._outputs.values():
            self.destroy_lifecycle_publisher(publisher)
        for subscription in self._inputs:
            self.destroy_subscription(subscription)
        if self._report_timer is not None:
            self.destroy_timer(self._report_timer)
        self._outputs, self._inputs, self._report_timer = {}, [], None
        self.odometry_subscription = self.applied_subscription = None
        return TransitionCallbackReturn.SUCCESS

    # --- data --------------------------------------------------------------------------

    def on_reference(self, data: bytes) -> None:
        """Keep the newest horizon (``data``: the serialized MultiDOFJointTrajectory, decoded
        by messages.cdr: rclpy's 0.9 ms for a 3 s horizon delayed the next answer)."""
        try:
            frame_id, points = decode_trajectory(data)
            if frame_id != self.params["frame_id"]:
                self.counters["wrong_frame_reference"] += 1
                return
            self.core.horizon = ReferenceHorizon(points)
        except ValueError:
            self.counters["bad_reference"] += 1

    def on_applied(self, data: bytes) -> None:
        """A report of the wrench the plant applied before the sample of its stamp."""
        try:
            stamp_ns, _, tau_body = decode_wrench(data)
        except ValueError:
            self.counters["bad_message"] += 1
            return
        self.core.on_applied(stamp_ns, tau_body)

    def on_odometry(self, data: bytes) -> None:
        """One law step: measurement, reference at the same stamp, command, publish.

        ``data`` is the serialized Odometry (raw subscription, decoded by messages.cdr).
        """
        self.counters["odometry"] += 1
        if not self._outputs["wrench"].is_activated:
            return
        try:
            stamp_ns, frame_id, child_frame_id, sample = decode_odometry(data)
        except ValueError:
            self.counters["bad_message"] += 1
            return
        if self.applied_subscription is not None:  # the report precedes its sample
            for report, _ in take_raw(self.applied_subscription):
                self.on_applied(report)
        # Receipt time for the timeout: under use_sim_time the sample's own stamp (sim time;
        # the node's ROS clock follows /clock only at the service ticks and lags).
        received_ns = stamp_ns if self._sim_time else time.monotonic_ns()
        answer = self.core.on_odometry(stamp_ns, frame_id, child_frame_id, sample, received_ns)
        if answer is not None:
            self.publish(answer)
        self.report_transition()

    def publish(self, answer: Answer) -> None:
        """The wrench, and the law's signals with it when it is not a fault answer."""
        publishers, stamp_ns = self._outputs, answer.stamp_ns
        publishers["wrench"].publish(encode_wrench(self._wrench_encoder, stamp_ns,
                                                   answer.tau_body))
        if answer.fault is not None:
            self.counters["zero_commands"] += 1
            return
        law, vector = self.core.law, self._vector_encoder
        k1, k2 = law.gains
        publishers["s"].publish(encode_vector3(vector, stamp_ns, law.sliding_surface))
        publishers["k1"].publish(encode_vector3(vector, stamp_ns, k1))
        publishers["k2"].publish(encode_vector3(vector, stamp_ns, k2))
        if "tde" in publishers:
            publishers["tde"].publish(encode_vector3(vector, stamp_ns, law.tde_estimate))
        self.counters["commands"] += 1

    def watchdog(self) -> None:
        """Odometry timed out: the core's zero wrench (at once, then once a second)."""
        if self._outputs and self._outputs["wrench"].is_activated:
            answer = self.core.watchdog(self.timeout_clock_ns(),
                                        self.get_clock().now().nanoseconds)
            if answer is not None:
                self.publish(answer)
        self.report_transition()

    def timeout_clock_ns(self) -> int:
        """The clock ``odom_timeout`` runs on [ns]: steady (monotonic) in real time; the ROS
        clock under use_sim_time, so that a lockstep plant that pauses is not a fault (it
        lags sim time, so it can only under-report the time since the last sample)."""
        if self._sim_time:
            return self.get_clock().now().nanoseconds
        return time.monotonic_ns()

    def report_transition(self) -> None:
        """Publish /diagnostics (and log) at once when the state changed (fault, recovery)."""
        state = self.core.guard.state
        if state != self._reported_state:
            if state == FAULT:
                self.get_logger().warning(f"fault: {self.core.guard.reason}; zero wrench")
            elif self._reported_state == FAULT:
                self.get_logger().info("recovered: valid odometry again, law restarted")
            self._reported_state = state
            self.report()

    def report(self) -> None:
        """/diagnostics: about once a second and at every fault and recovery."""
        if not self._outputs:
            return
        guard, active = self.core.guard, self._outputs["wrench"].is_activated
        if not active:
            level, message = WARN, "inactive"
        elif guard.state == FAULT:
            level, message = ERROR, f"fault: {guard.reason}; zero wrench"
        elif guard.state == OK:
            level, message = LEVEL_OK, "active"
        else:
            level, message = WARN, "active, waiting for odometry and reference"
        values = {"law": self.core.law.name, "active": active, "state": guard.state,
                  "last_fault": guard.reason or "", "recoveries": guard.recoveries,
                  "gaps": guard.gaps, "no_reference": self.core.no_reference,
                  "saturated_samples": self.core.saturated_samples,
                  "applied_corrections": self.core.applied_corrections,
                  "repeats": self.core.repeats, **self.counters,
                  **{f"fault_{kind}": count for kind, count in guard.faults.items()}}
        self._diagnostics.publish(diagnostic_array(
            self.get_clock().now().nanoseconds, "mass_control: controller", self.get_name(),
            level, message, values))


def spin_controller(node: ControllerNode) -> None:
    """Wait on the odometry subscription alone; services and the watchdog at 50 Hz."""
    period_ns = round(SERVICE_PERIOD_S * NANOSECONDS)
    spin_hot_subscription(node, lambda: node.odometry_subscription, node.on_odometry,
                          wait_ns=period_ns, service_period_ns=period_ns,
                          after_service=node.watchdog)


def main() -> int:
    """Entry point of the ``controller`` executable."""
    return run_node("controller", ControllerNode, spin_controller)


if __name__ == "__main__":
    sys.exit(main())
