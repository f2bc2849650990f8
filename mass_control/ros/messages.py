"""Conversions between the standard messages of the contract and the core's tuples.

Frames: odometry header ``world_ned`` / child ``base_link_frd`` (names are parameters),
wrench ``base_link_frd``, reference and debug vectors ``world_ned``. Stamps are handled as
integer nanoseconds.
"""

from __future__ import annotations

from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Transform, Twist, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from mass_control.reference_horizon import ReferencePoint
from mass_sim.kinematics import Vec3, quaternion_to_yaw, yaw_to_quaternion
from mass_sim.measurement import OdometrySample

NANOSECONDS = 1_000_000_000


def time_from_ns(stamp_ns: int) -> Time:
    """builtin_interfaces/Time of an integer-nanosecond stamp (>= 0)."""
    seconds, nanoseconds = divmod(stamp_ns, NANOSECONDS)
    return Time(sec=seconds, nanosec=nanoseconds)


def ns_from_time(stamp: Time | Duration) -> int:
    """Integer nanoseconds of a Time or Duration."""
    return stamp.sec * NANOSECONDS + stamp.nanosec


def fill_odometry(message: Odometry, stamp_ns: int, sample: OdometrySample) -> Odometry:
    """Write ``sample`` into a (reused) Odometry; frame names are left as they are."""
    message.header.stamp = time_from_ns(stamp_ns)
    pose = message.pose.pose
    pose.position.x, pose.position.y, pose.position.z = sample.x, sample.y, 0.0
    orientation = pose.orientation
    orientation.x, orientation.y, orientation.z, orientation.w = (
        sample.qx, sample.qy, sample.qz, sample.qw)
    twist = message.twist.twist
    twist.linear.x, twist.linear.y, twist.linear.z = sample.u, sample.v, 0.0
    twist.angular.x, twist.angular.y, twist.angular.z = 0.0, 0.0, sample.r
    return message


def odometry_sample(message: Odometry) -> OdometrySample:
    """The planar fields of an Odometry (no check of frames or finiteness here)."""
    pose, twist = message.pose.pose, message.twist.twist
    q = pose.orientation
    return OdometrySample(pose.position.x, pose.position.y, q.x, q.y, q.z, q.w,
                          twist.linear.x, twist.linear.y, twist.angular.z)


def fill_wrench(message: WrenchStamped, stamp_ns: int, tau_body: Vec3) -> WrenchStamped:
    """Write the body-frame generalized force (X [N], Y [N], N [N m]) into a WrenchStamped."""
    message.header.stamp = time_from_ns(stamp_ns)
    force, torque = message.wrench.force, message.wrench.torque
    force.x, force.y, force.z = tau_body[0], tau_body[1], 0.0
    torque.x, torque.y, torque.z = 0.0, 0.0, tau_body[2]
    return message


def wrench_vector(message: WrenchStamped) -> Vec3:
    """(force.x, force.y, torque.z) of a WrenchStamped."""
    wrench = message.wrench
    return (wrench.force.x, wrench.force.y, wrench.torque.z)


def fill_vector3(message: Vector3Stamped, stamp_ns: int, vector: Vec3) -> Vector3Stamped:
    """Write a 3-vector and its stamp into a (reused) Vector3Stamped."""
    message.header.stamp = time_from_ns(stamp_ns)
    message.vector.x, message.vector.y, message.vector.z = vector
    return message


def trajectory_message(points: list[ReferencePoint], frame_id: str,
                       joint_name: str) -> MultiDOFJointTrajectory:
    """A MultiDOFJointTrajectory whose header stamp is the first point's time."""
    message = MultiDOFJointTrajectory()
    first_ns = points[0].stamp_ns
    message.header.stamp = time_from_ns(first_ns)
    message.header.frame_id = frame_id
    message.joint_names = [joint_name]
    for point in points:
        entry = MultiDOFJointTrajectoryPoint()
        transform = Transform()
        transform.translation.x, transform.translation.y = point.position[:2]
        q = yaw_to_quaternion(point.position[2])
        (transform.rotation.x, transform.rotation.y, transform.rotation.z,
         transform.rotation.w) = q
        entry.transforms = [transform]
        entry.velocities = [_twist(point.velocity)]
        entry.accelerations = [_twist(point.acceleration)]
        offset_ns = point.stamp_ns - first_ns
        entry.time_from_start = Duration(sec=offset_ns // NANOSECONDS,
                                         nanosec=offset_ns % NANOSECONDS)
        message.points.append(entry)
    return message


def _twist(vector: Vec3) -> Twist:
    twist = Twist()
    twist.linear.x, twist.linear.y = vector[0], vector[1]
    twist.angular.z = vector[2]
    return twist


def reference_points(message: MultiDOFJointTrajectory) -> list[ReferencePoint]:
    """The points of a MultiDOFJointTrajectory (first joint), stamps in nanoseconds.

    Raises ValueError for a point without transform, velocity and acceleration.
    """
    start_ns = ns_from_time(message.header.stamp)
    points = []
    for index, entry in enumerate(message.points):
        if not (entry.transforms and entry.velocities and entry.accelerations):
            raise ValueError(f"reference point {index} lacks transform, velocity or "
                             "acceleration")
        transform, velocity, acceleration = (entry.transforms[0], entry.velocities[0],
                                             entry.accelerations[0])
        rotation = transform.rotation
        yaw = quaternion_to_yaw((rotation.x, rotation.y, rotation.z, rotation.w))
        points.append(ReferencePoint(
            start_ns + ns_from_time(entry.time_from_start),
            (transform.translation.x, transform.translation.y, yaw),
            (velocity.linear.x, velocity.linear.y, velocity.angular.z),
            (acceleration.linear.x, acceleration.linear.y, acceleration.angular.z)))
    return points
