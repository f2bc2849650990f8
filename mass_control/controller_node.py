"""``controller``: one of the three laws as a managed (lifecycle) ROS 2 node (docs/nodes.md).

Subscribes ``odom`` (nav_msgs/Odometry) and ``reference`` (MultiDOFJointTrajectory);
publishes ``wrench`` (body frame, stamped with the odometry stamp it answers) and the debug
topics ``controller/sliding_surface``, ``controller/gains/k1``, ``controller/gains/k2`` and,
for the TDE laws, ``controller/tde_estimate`` (earth frame). One law step per odometry
message, with the message stamps as the only time base. Commands are published only while
the node is active; ``autostart:=true`` configures and activates it at start-up.
"""

from __future__ import annotations

import sys
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from trajectory_msgs.msg import MultiDOFJointTrajectory

from mass_control.laws import LAW_NAMES, ControlLaw, make_law
from mass_control.reference_horizon import ReferenceHorizon
from mass_control.ros.diagnostics import OK, WARN, diagnostic_array
from mass_control.ros.messages import (
    fill_vector3,
    fill_wrench,
    ns_from_time,
    odometry_sample,
    reference_points,
)
from mass_control.ros.node_main import run_node
from mass_control.ros.parameters import ParameterSpec, declare_parameters
from mass_control.ros.qos import CONTROL_QOS, REFERENCE_QOS
from mass_control.scenario import law_parameters
from mass_sim.config_files import config_file
from mass_sim.measurement import body_wrench_from_command, measurement_from_odometry
from mass_sim.model import CORIOLIS_FORMS, ShipModel
from mass_sim.vessel import VesselParameters


def common_parameters() -> list[ParameterSpec]:
    """Parameters every law shares."""
    return [
        ParameterSpec("vessel", "paper_mass", "nominal vessel model (config/vessels)",
                      kind="str"),
        ParameterSpec("coriolis", "derived", "Coriolis form of the nominal model", kind="str",
                      choices=CORIOLIS_FORMS),
        ParameterSpec("frame_id", "world_ned", "expected earth frame of odometry/reference",
                      kind="str"),
        ParameterSpec("child_frame_id", "base_link_frd", "expected body frame (wrench frame)",
                      kind="str"),
        ParameterSpec("autostart", False, "configure and activate at start-up", kind="bool"),
    ]


def law_parameter_specs(law: str) -> list[ParameterSpec]:
    """The law's gains, with the shipped Table 1 values (config/laws/<law>.yaml) as defaults."""
    specs = []
    for name, default in law_parameters(law).items():
        if name == "law":
            continue
        kind = "float3" if isinstance(default, list) else (
            "str" if isinstance(default, str) else "float")
        specs.append(ParameterSpec(name, default, f"{law} gain/option '{name}' (Table 1; "
                                   "docs/model-and-laws)", kind=kind))
    return specs


class ControllerNode(LifecycleNode):
    """A thin shell: messages in, :class:`ControlLaw` step, messages out."""

    def __init__(self) -> None:
        super().__init__("controller")
        [law_name] = declare_parameters(self, [ParameterSpec(
            "law", "ast_tde", "control law", kind="str", choices=LAW_NAMES)]).values()
        self.params = declare_parameters(self, common_parameters())
        gains = declare_parameters(self, law_parameter_specs(law_name))
        vessel = VesselParameters.from_yaml(config_file("vessels", self.params["vessel"]))
        self.law: ControlLaw = make_law(law_name, {**gains, "law": law_name},
                                        ShipModel(vessel, self.params["coriolis"]))
        self.horizon: ReferenceHorizon | None = None
        self.previous_yaw: float | None = None
        self.counters = {"odometry": 0, "commands": 0, "no_reference": 0, "wrong_frame": 0,
                         "bad_reference": 0, "stale_stamp": 0}
        self._messages = {"wrench": WrenchStamped(), "s": Vector3Stamped(),
                          "k1": Vector3Stamped(), "k2": Vector3Stamped(),
                          "tde": Vector3Stamped()}
        self._messages["wrench"].header.frame_id = self.params["child_frame_id"]
        for key in ("s", "k1", "k2", "tde"):
            self._messages[key].header.frame_id = self.params["frame_id"]
        self._outputs: dict[str, Any] = {}
        self._inputs: list[Any] = []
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
        if self.law.tde_estimate is not None:
            topics["tde"] = ("controller/tde_estimate", Vector3Stamped)
        self._outputs = {key: self.create_lifecycle_publisher(kind, topic, CONTROL_QOS)
                            for key, (topic, kind) in topics.items()}
        self._diagnostics = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._inputs = [
            self.create_subscription(Odometry, "odom", self.on_odometry, CONTROL_QOS),
            self.create_subscription(MultiDOFJointTrajectory, "reference", self.on_reference,
                                     REFERENCE_QOS),
        ]
        self._report_timer = self.create_timer(1.0, self.report)
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Start from a clean law state at the next odometry."""
        self.law.reset()
        self.previous_yaw = None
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
        return TransitionCallbackReturn.SUCCESS

    # --- data --------------------------------------------------------------------------

    def on_reference(self, message: MultiDOFJointTrajectory) -> None:
        """Keep the newest horizon."""
        if message.header.frame_id != self.params["frame_id"]:
            self.counters["wrong_frame"] += 1
            return
        try:
            self.horizon = ReferenceHorizon(reference_points(message))
        except ValueError:
            self.counters["bad_reference"] += 1

    def on_odometry(self, message: Odometry) -> None:
        """One law step: measurement, reference at the same stamp, command, publish."""
        self.counters["odometry"] += 1
        if not self._outputs["wrench"].is_activated:
            return
        if (message.header.frame_id != self.params["frame_id"]
                or message.child_frame_id != self.params["child_frame_id"]):
            self.counters["wrong_frame"] += 1
            return
        stamp_ns = ns_from_time(message.header.stamp)
        eta, eta_dot = measurement_from_odometry(odometry_sample(message), self.previous_yaw)
        reference = None if self.horizon is None else self.horizon.sample(stamp_ns, eta[2])
        if reference is None:
            self.counters["no_reference"] += 1
            return
        try:
            u_earth = self.law.step(stamp_ns, eta, eta_dot, reference)
        except ValueError:
            self.counters["stale_stamp"] += 1
            return
        self.previous_yaw = eta[2]
        tau = body_wrench_from_command(eta[2], u_earth)
        publishers, messages = self._outputs, self._messages
        publishers["wrench"].publish(fill_wrench(messages["wrench"], stamp_ns, tau))
        k1, k2 = self.law.gains
        publishers["s"].publish(fill_vector3(messages["s"], stamp_ns, self.law.sliding_surface))
        publishers["k1"].publish(fill_vector3(messages["k1"], stamp_ns, k1))
        publishers["k2"].publish(fill_vector3(messages["k2"], stamp_ns, k2))
        if "tde" in publishers:
            publishers["tde"].publish(fill_vector3(messages["tde"], stamp_ns,
                                                   self.law.tde_estimate))
        self.counters["commands"] += 1

    def report(self) -> None:
        """/diagnostics about once a second."""
        problems = sum(value for key, value in self.counters.items()
                       if key not in ("odometry", "commands"))
        active = bool(self._outputs) and self._outputs["wrench"].is_activated
        self._diagnostics.publish(diagnostic_array(
            self.get_clock().now().nanoseconds, "mass_control: controller", self.get_name(),
            OK if problems == 0 else WARN, "active" if active else "inactive",
            {"law": self.law.name, "active": active, **self.counters}))


def spin_controller(node: ControllerNode) -> None:
    """SingleThreadedExecutor (rclpy's EventsExecutor delivered no message here: docs/nodes.md)."""
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    executor.spin()


def main() -> int:
    """Entry point of the ``controller`` executable."""
    return run_node("controller", ControllerNode, spin_controller)


if __name__ == "__main__":
    sys.exit(main())
