"""``frame_adapter``: odometry from an ENU/FLU source (REP 103, what most INS drivers publish)
into the NED/FRD the controller expects, and the controller's FRD wrench back into FLU.

Subscribes ``odom_enu`` (nav_msgs/Odometry, ``input_frame_id`` / ``input_child_frame_id``)
and publishes ``odom`` (``frame_id`` / ``child_frame_id``): position ENU -> NED, orientation
R_ned_frd = R_NED<-ENU R_enu_flu R_FLU<-FRD, twist FLU -> FRD, covariances alike
(mass_sim/frames.py). Subscribes ``wrench`` (FRD) and publishes ``wrench_flu`` (FLU, in
``input_child_frame_id``). Stamps are kept. A message in other frames than configured is
counted and dropped, never guessed at; NaN passes through for the controller to refuse.
"""

from __future__ import annotations

import sys

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node

from mass_control.messages.diagnostics import OK, WARN, diagnostic_array
from mass_control.ros.node_main import run_node, spin_plain
from mass_control.ros.parameters import ParameterSpec, declare_parameters
from mass_control.ros.qos import CONTROL_PUBLISHER_QOS, CONTROL_QOS
from mass_sim.frames import (
    FRD_FROM_FLU,
    NED_FROM_ENU,
    SignedPermutation,
    ned_frd_orientation,
    permute,
    permute_covariance,
)

ADAPTER_PARAMETERS = [
    ParameterSpec("input_frame_id", "odom", "earth frame (ENU) of the incoming odometry",
                  kind="str"),
    ParameterSpec("input_child_frame_id", "base_link", "body frame (FLU) of the incoming "
                  "odometry and of the outgoing wrench", kind="str"),
    ParameterSpec("frame_id", "world_ned", "earth frame (NED) of the published odometry",
                  kind="str"),
    ParameterSpec("child_frame_id", "base_link_frd", "body frame (FRD) of the published "
                  "odometry and of the accepted wrench", kind="str"),
]


def _vector(vector: Vector3, permutation: SignedPermutation) -> Vector3:
    x, y, z = permute((vector.x, vector.y, vector.z), permutation)
    return Vector3(x=x, y=y, z=z)


class FrameAdapterNode(Node):
    """ENU/FLU odometry -> NED/FRD, FRD wrench -> FLU."""

    def __init__(self) -> None:
        super().__init__("frame_adapter")
        self.params = declare_parameters(self, ADAPTER_PARAMETERS)
        self.counters = {"odometry": 0, "wrenches": 0, "wrong_frame_odometry": 0,
                         "wrong_frame_wrenches": 0}
        self.odom_publisher = self.create_publisher(Odometry, "odom", CONTROL_PUBLISHER_QOS)
        self.wrench_publisher = self.create_publisher(WrenchStamped, "wrench_flu",
                                                      CONTROL_PUBLISHER_QOS)
        self.diagnostics = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_subscription(Odometry, "odom_enu", self.on_odometry, CONTROL_QOS)
        self.create_subscription(WrenchStamped, "wrench", self.on_wrench, CONTROL_QOS)
        self.create_timer(1.0, self.report)

    def on_odometry(self, message: Odometry) -> None:
        """Republish one ENU/FLU odometry as NED/FRD."""
        p = self.params
        if message.header.frame_id != p["input_frame_id"] \
                or message.child_frame_id != p["input_child_frame_id"]:
            self.counters["wrong_frame_odometry"] += 1
            return
        pose, twist = message.pose, message.twist
        position = pose.pose.position
        position.x, position.y, position.z = permute((position.x, position.y, position.z),
                                                     NED_FROM_ENU)
        q = pose.pose.orientation
        q.x, q.y, q.z, q.w = ned_frd_orientation((q.x, q.y, q.z, q.w))
        pose.covariance = permute_covariance(list(pose.covariance), NED_FROM_ENU)
        twist.twist.linear = _vector(twist.twist.linear, FRD_FROM_FLU)
        twist.twist.angular = _vector(twist.twist.angular, FRD_FROM_FLU)
        twist.covariance = permute_covariance(list(twist.covariance), FRD_FROM_FLU)
        message.header.frame_id, message.child_frame_id = p["frame_id"], p["child_frame_id"]
        self.odom_publisher.publish(message)
        self.counters["odometry"] += 1

    def on_wrench(self, message: WrenchStamped) -> None:
        """Republish the controller's FRD wrench in FLU."""
        if message.header.frame_id != self.params["child_frame_id"]:
            self.counters["wrong_frame_wrenches"] += 1
            return
        message.wrench.force = _vector(message.wrench.force, FRD_FROM_FLU)
        message.wrench.torque = _vector(message.wrench.torque, FRD_FROM_FLU)
        message.header.frame_id = self.params["input_child_frame_id"]
        self.wrench_publisher.publish(message)
        self.counters["wrenches"] += 1

    def report(self) -> None:
        """/diagnostics about once a second."""
        dropped = self.counters["wrong_frame_odometry"] + self.counters["wrong_frame_wrenches"]
        self.diagnostics.publish(diagnostic_array(
            self.get_clock().now().nanoseconds, "mass_control: frame_adapter", self.get_name(),
            OK if dropped == 0 else WARN, "converting" if dropped == 0
            else "messages in unexpected frames dropped", self.counters))


def main() -> int:
    """Entry point of the ``frame_adapter`` executable."""
    return run_node("frame_adapter", FrameAdapterNode, spin_plain)


if __name__ == "__main__":
    sys.exit(main())
