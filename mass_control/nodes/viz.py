"""``viz``: what any ROS viewer shows of a run, at a viewer's rate (docs/visualization.md).

Publishes, in ``world_ned`` (x north, y east, z down; docs/decisions.md, "Viewers"):

- ``viz/markers`` (visualization_msgs/MarkerArray, every ``1 / rate_hz``): the hull outline
  at the latest odometry pose (the ``hull`` section of the scenario's vessel file), arrows from
  the ship for the commanded wrench (``wrench``, body frame, turned into the earth frame),
  the environmental force (``environment_wrench_topic``, earth frame) and the wind and
  current velocities (``wind_topic``, ``current_topic``, Vector3Stamped in the earth frame);
  an arrow whose topic has no publisher is simply not drawn;
- ``viz/tracking_error`` (geometry_msgs/Vector3Stamped, with each marker frame that has a
  reference at its stamp): e = (x - x_d, y - y_d, psi - psi_d) [m, m, rad], the yaw error
  wrapped to [-pi, pi) (a view; the metrics keep the continuous one, docs/decisions.md);
- ``viz/track`` and ``viz/reference_path`` (nav_msgs/Path, every ``1 / path_rate_hz``): the
  travelled track and the reference's points, at least ``path_spacing`` seconds of stamp
  time apart, at most ``max_path_points`` (then thinned by half).

Every input is a keep-last-1 raw subscription that the node's own loop polls at ``rate_hz``
(best effort, so no publisher ever waits for it): the 1 kHz loop costs it one take per tick,
whatever the odometry rate.
"""

from __future__ import annotations

import sys

from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry, Path
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.subscription import Subscription
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

from mass_control.messages.cdr import (
    StampedEncoder,
    decode_odometry,
    decode_trajectory,
    decode_vector3,
    decode_wrench,
    encode_vector3,
)
from mass_control.messages.viz import (
    Arrow,
    DecimatedPath,
    commanded_force_earth,
    hull_outline,
    marker_array,
    tracking_error,
)
from mass_control.reference.horizon import ReferenceHorizon
from mass_control.ros.node_main import run_node
from mass_control.ros.parameters import ParameterSpec, declare_parameters, scenario_parameter
from mass_control.ros.qos import REFERENCE_QOS
from mass_control.ros.topic_sources import OwnLoop, never_called, spin_at_rate
from mass_control.ros.wait_loop import take_raw
from mass_control.scenario import load_scenario
from mass_sim.kinematics import Vec3, quaternion_to_yaw
from mass_sim.timing import NANOSECONDS
from mass_sim.validation import ConfigurationError

LATEST = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                    reliability=ReliabilityPolicy.BEST_EFFORT)
PATH_QOS = REFERENCE_QOS  # latched: a viewer that connects late gets the whole track
INPUTS = {"odom_topic": (Odometry, LATEST), "wrench_topic": (WrenchStamped, LATEST),
          "environment_wrench_topic": (WrenchStamped, LATEST),
          "wind_topic": (Vector3Stamped, LATEST), "current_topic": (Vector3Stamped, LATEST),
          "reference_topic": (MultiDOFJointTrajectory, REFERENCE_QOS)}
ARROW_COLORS = {"wrench": (0.85, 0.1, 0.1), "environment_force": (1.0, 0.55, 0.0),
                "current": (0.0, 0.7, 0.8), "wind": (0.55, 0.55, 0.55)}

VIZ_PARAMETERS = [
    scenario_parameter(),
    ParameterSpec("rate_hz", 25.0, "markers per second [Hz] (the loop's rate)",
                  strictly_positive=True),
    ParameterSpec("path_rate_hz", 2.0, "track and reference paths per second [Hz]",
                  strictly_positive=True),
    ParameterSpec("path_spacing", 0.2, "least stamp time between two poses of a path [s]",
                  strictly_positive=True),
    ParameterSpec("max_path_points", 2000, "poses of a path before it is thinned by half",
                  kind="int", minimum=2),
    ParameterSpec("force_scale", 0.02, "arrow length per force [m/N]", strictly_positive=True),
    ParameterSpec("velocity_scale", 2.0, "arrow length per velocity [m per m/s]",
                  strictly_positive=True),
    ParameterSpec("frame_id", "world_ned", "earth frame of odometry and of what is drawn",
                  kind="str"),
    ParameterSpec("odom_topic", "odom", "nav_msgs/Odometry: the ship's pose", kind="str"),
    ParameterSpec("wrench_topic", "wrench", "geometry_msgs/WrenchStamped: the commanded "
                  "wrench, body frame", kind="str"),
    ParameterSpec("reference_topic", "reference", "trajectory_msgs/MultiDOFJointTrajectory",
                  kind="str"),
    ParameterSpec("environment_wrench_topic", "environment/wrench", "geometry_msgs/"
                  "WrenchStamped: the environmental force, earth frame", kind="str"),
    ParameterSpec("wind_topic", "environment/wind", "geometry_msgs/Vector3Stamped: the wind "
                  "velocity [m/s], earth frame", kind="str"),
    ParameterSpec("current_topic", "environment/current", "geometry_msgs/Vector3Stamped: the "
                  "current velocity [m/s], earth frame", kind="str"),
]


class VizNode(Node):
    """Newest inputs in, markers and paths out, at a fixed rate."""

    def __init__(self) -> None:
        super().__init__("viz")
        self.params = p = declare_parameters(self, VIZ_PARAMETERS)
        hull = load_scenario(p["scenario"]).plant.hull
        if hull.length_m is None or hull.beam_m is None:
            raise ConfigurationError(f"viz: the vessel file of scenario {p['scenario']!r} has "
                                     "no hull.length_m and hull.beam_m to draw the hull")
        self.outline = hull_outline(hull.length_m, hull.beam_m)
        spacing_ns = round(p["path_spacing"] * NANOSECONDS)
        self.track = DecimatedPath(p["frame_id"], spacing_ns, p["max_path_points"])
        self.reference = DecimatedPath(p["frame_id"], spacing_ns, p["max_path_points"])
        self.pose: tuple[int, Vec3] | None = None  # (stamp [ns], (x, y, psi))
        self.arrows: dict[str, Arrow] = {}
        group = OwnLoop()
        self.inputs: dict[str, Subscription] = {
            key: self.create_subscription(kind, p[key], never_called, qos, raw=True,
                                          callback_group=group)
            for key, (kind, qos) in INPUTS.items()}
        self.horizon: ReferenceHorizon | None = None
        self.marker_publisher = self.create_publisher(MarkerArray, "viz/markers", 10)
        self.error_publisher = self.create_publisher(Vector3Stamped, "viz/tracking_error", 10)
        self._error_encoder = StampedEncoder(p["frame_id"], 3)
        self.track_publisher = self.create_publisher(Path, "viz/track", PATH_QOS)
        self.reference_publisher = self.create_publisher(Path, "viz/reference_path", PATH_QOS)
        self.path_period_ns = round(NANOSECONDS / p["path_rate_hz"])
        self.next_path_ns = 0
        self.paths_changed = False

    def newest(self, key: str) -> bytes | None:
        """The newest waiting message of input ``key`` (None: nothing new)."""
        taken = [data for data, _ in take_raw(self.inputs[key])]
        return taken[-1] if taken else None

    def take_inputs(self) -> None:
        """Update the pose, the arrows and the paths from what arrived since the last tick."""
        if (data := self.newest("odom_topic")) is not None:
            stamp_ns, _, _, s = decode_odometry(data)
            pose = (s.x, s.y, quaternion_to_yaw((s.qx, s.qy, s.qz, s.qw)))
            self.pose = (stamp_ns, pose)
            self.paths_changed |= self.track.offer(stamp_ns, pose)
        if (data := self.newest("reference_topic")) is not None:
            _, points = decode_trajectory(data)
            for point in points:
                self.paths_changed |= self.reference.offer(point.stamp_ns, point.position)
            self.horizon = ReferenceHorizon(points) if points else None
        scales = {"force": self.params["force_scale"], "velocity": self.params["velocity_scale"]}
        for key, name, unit in (("wrench_topic", "wrench", "force"),
                                ("environment_wrench_topic", "environment_force", "force"),
                                ("wind_topic", "wind", "velocity"),
                                ("current_topic", "current", "velocity")):
            if (data := self.newest(key)) is None:
                continue
            if unit == "velocity":
                vector = decode_vector3(data)[2][:2]
            elif name == "wrench":
                if self.pose is None:
                    continue
                vector = commanded_force_earth(self.pose[1][2], decode_wrench(data)[2])
            else:
                vector = decode_wrench(data)[2][:2]
            self.arrows[name] = Arrow(vector, scales[unit], ARROW_COLORS[name])

    def tick(self, now_ns: int) -> None:
        """One viewer frame: inputs, markers; the paths every ``1 / path_rate_hz``."""
        try:
            self.take_inputs()
        except ValueError as error:  # a malformed message: skipped, said once per tick
            self.get_logger().warning(f"skipped a malformed input: {error}",
                                      throttle_duration_sec=5.0)
        if self.pose is None:
            return
        stamp_ns, pose = self.pose
        self.marker_publisher.publish(marker_array(stamp_ns, self.params["frame_id"], pose,
                                                   self.outline, self.arrows))
        reference = self.horizon.sample(stamp_ns) if self.horizon is not None else None
        if reference is not None:
            self.error_publisher.publish(encode_vector3(
                self._error_encoder, stamp_ns, tracking_error(pose, reference[0])))
        if self.paths_changed and now_ns >= self.next_path_ns:
            self.track_publisher.publish(self.track.encode(stamp_ns))
            self.reference_publisher.publish(self.reference.encode(stamp_ns))
            self.paths_changed, self.next_path_ns = False, now_ns + self.path_period_ns


def spin_viz(node: VizNode) -> None:
    """The node's loop at ``rate_hz``."""
    spin_at_rate(node, node.params["rate_hz"], node.tick)


def main() -> int:
    """Entry point of the ``viz`` executable."""
    return run_node("viz", VizNode, spin_viz)


if __name__ == "__main__":
    sys.exit(main())
