"""The hand-written CDR against rclpy's own serialization.

rclpy leaves its alignment padding uninitialised, so encoded messages are compared by length
and by what rclpy deserializes from them, not byte for byte.
"""

import math

import pytest
from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import (
    PoseStamped,
    Quaternion,
    Transform,
    Twist,
    Vector3,
    Vector3Stamped,
    WrenchStamped,
)
from hypothesis import given, settings
from hypothesis import strategies as st
from nav_msgs.msg import Odometry, Path
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from mass_control.messages.cdr import (
    OdometryEncoder,
    PathEncoder,
    StampedEncoder,
    decode_odometry,
    decode_trajectory,
    decode_vector3,
    decode_wrench,
    encode_clock,
    encode_vector3,
    encode_wrench,
)
from mass_control.messages.convert import reference_points, time_from_ns
from mass_sim.kinematics import Vec3, yaw_to_quaternion
from mass_sim.measurement import OdometrySample

SAMPLE = OdometrySample(12.5, -3.25, 0.0, 0.0, math.sin(0.4), math.cos(0.4), 1.2, -0.3, 0.05)


# How an rclpy node would fill the generated messages (the reference for the CDR code).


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


def fill_wrench(message: WrenchStamped, stamp_ns: int, tau_body: Vec3) -> WrenchStamped:
    """Write the body-frame generalized force (X [N], Y [N], N [N m]) into a WrenchStamped."""
    message.header.stamp = time_from_ns(stamp_ns)
    force, torque = message.wrench.force, message.wrench.torque
    force.x, force.y, force.z = tau_body[0], tau_body[1], 0.0
    torque.x, torque.y, torque.z = 0.0, 0.0, tau_body[2]
    return message


def fill_vector3(message: Vector3Stamped, stamp_ns: int, vector: Vec3) -> Vector3Stamped:
    """Write a 3-vector and its stamp into a (reused) Vector3Stamped."""
    message.header.stamp = time_from_ns(stamp_ns)
    message.vector.x, message.vector.y, message.vector.z = vector
    return message


@pytest.mark.parametrize("frames", [("world_ned", "base_link_frd"), ("", "b"),
                                    ("odom", "a_much_longer_child_frame_name_x")])
def test_decode_odometry_reads_what_rclpy_serializes(frames):
    message = Odometry()
    message.header.frame_id, message.child_frame_id = frames
    message.pose.covariance[5] = 7.0  # covariances must be skipped, not read
    fill_odometry(message, 1_234_567_891_011, SAMPLE)
    stamp, frame_id, child, sample = decode_odometry(serialize_message(message))
    assert (stamp, frame_id, child) == (1_234_567_891_011, *frames)
    assert sample == SAMPLE


@pytest.mark.parametrize("frame", ["base_link_frd", "", "abc", "abcd", "world_ned_long"])
def test_encoded_wrench_is_what_rclpy_reads(frame):
    expected = WrenchStamped()
    expected.header.frame_id = frame
    fill_wrench(expected, 98_000_000_001, (1.5, -2.25, 0.125))
    encoded = encode_wrench(StampedEncoder(frame, 6), 98_000_000_001, (1.5, -2.25, 0.125))
    assert len(encoded) == len(serialize_message(expected))
    assert deserialize_message(encoded, WrenchStamped) == expected


def test_encoded_vector3_is_what_rclpy_reads():
    expected = Vector3Stamped()
    expected.header.frame_id = "world_ned"
    fill_vector3(expected, 5, (0.1, 0.2, -0.3))
    encoded = encode_vector3(StampedEncoder("world_ned", 3), 5, (0.1, 0.2, -0.3))
    assert len(encoded) == len(serialize_message(expected))
    assert deserialize_message(encoded, Vector3Stamped) == expected


def test_truncated_or_foreign_odometry_is_a_value_error():
    message = Odometry()
    message.header.frame_id = "world_ned"
    data = serialize_message(message)
    with pytest.raises(ValueError, match="truncated"):
        decode_odometry(data[:100])
    with pytest.raises(ValueError, match="little-endian"):
        decode_odometry(b"\x00\x00\x00\x00" + data[4:])


@pytest.mark.parametrize("frames", [("world_ned", "base_link_frd"), ("", ""), ("a", "bc")])
def test_encoded_odometry_is_what_rclpy_reads(frames):
    expected = Odometry()
    expected.header.frame_id, expected.child_frame_id = frames
    fill_odometry(expected, 3_000_000_007, SAMPLE)
    encoded = OdometryEncoder(*frames).encode(3_000_000_007, SAMPLE)
    assert len(encoded) == len(serialize_message(expected))
    assert deserialize_message(encoded, Odometry) == expected


def test_decode_wrench_reads_what_rclpy_serializes():
    message = WrenchStamped()
    message.header.frame_id = "base_link_frd"
    fill_wrench(message, 42_000_000_123, (3.0, -4.0, 0.5))
    assert decode_wrench(serialize_message(message)) == (42_000_000_123, "base_link_frd",
                                                         (3.0, -4.0, 0.5))


def test_encoded_clock_is_what_rclpy_reads():
    assert deserialize_message(encode_clock(12_345_678_901), Clock).clock == Time(
        sec=12, nanosec=345_678_901)


@pytest.mark.parametrize("frame", ["world_ned", "m", "abcdefg", ""])
def test_encoded_path_is_what_rclpy_reads(frame):
    """Every alignment of the header and pose strings: 0..3 bytes of padding occur."""
    poses = [(k * 200_000_001, 1.5 * k, -2.0 * k, 0.3 * k - 1.0) for k in range(7)]
    encoder = PathEncoder(frame)
    expected = Path()
    expected.header.frame_id = frame
    expected.header.stamp = time_from_ns(9_000_000_007)
    for stamp_ns, x, y, yaw in poses:
        encoder.append(stamp_ns, x, y, yaw)
        pose = PoseStamped()
        pose.header.frame_id, pose.header.stamp = frame, time_from_ns(stamp_ns)
        pose.pose.position.x, pose.pose.position.y = x, y
        q = pose.pose.orientation
        q.x, q.y, q.z, q.w = yaw_to_quaternion(yaw)
        expected.poses.append(pose)
    data = encoder.encode(9_000_000_007)
    assert len(data) == len(serialize_message(expected))
    assert deserialize_message(data, Path) == expected
    encoder.clear()
    assert deserialize_message(encoder.encode(1), Path).poses == []


def test_decode_vector3_reads_what_rclpy_serializes():
    message = Vector3Stamped()
    message.header.frame_id, message.header.stamp = "world_ned", time_from_ns(3_000_000_017)
    message.vector.x, message.vector.y, message.vector.z = 1.25, -2.5, 0.125
    assert decode_vector3(serialize_message(message)) == (3_000_000_017, "world_ned",
                                                          (1.25, -2.5, 0.125))
    with pytest.raises(ValueError):
        decode_vector3(serialize_message(message)[:-8])


finite = st.floats(-1e6, 1e6, allow_nan=False)
vector3 = st.tuples(finite, finite, finite)
names = st.text(st.characters(exclude_characters="\x00", exclude_categories=("Cs",)),
                max_size=12)  # UTF-8 C strings


@st.composite
def trajectories(draw) -> MultiDOFJointTrajectory:
    """MultiDOFJointTrajectory messages as any publisher may fill them: several joints (the
    first is read), several points, names of any length, stamps of any size."""
    message = MultiDOFJointTrajectory()
    message.header.frame_id = draw(names)
    message.header.stamp = time_from_ns(draw(st.integers(0, 2**40)))
    message.joint_names = draw(st.lists(names, max_size=3))
    joints = draw(st.integers(1, 3))
    for _ in range(draw(st.integers(0, 5))):
        point = MultiDOFJointTrajectoryPoint()
        for _ in range(joints):
            x, y, z = draw(vector3)
            yaw = draw(st.floats(-3.0, 3.0))
            qx, qy, qz, qw = yaw_to_quaternion(yaw)
            point.transforms.append(Transform(translation=Vector3(x=x, y=y, z=z),
                                              rotation=Quaternion(x=qx, y=qy, z=qz, w=qw)))
            for twists in (point.velocities, point.accelerations):
                linear, angular = draw(vector3), draw(vector3)
                twists.append(Twist(linear=Vector3(x=linear[0], y=linear[1], z=linear[2]),
                                    angular=Vector3(x=angular[0], y=angular[1],
                                                    z=angular[2])))
        point.time_from_start = Duration(sec=draw(st.integers(0, 10**6)),
                                         nanosec=draw(st.integers(0, 999_999_999)))
        message.points.append(point)
    return message


@settings(max_examples=200, deadline=None, derandomize=True)
@given(trajectories())
def test_decode_trajectory_reads_what_rclpy_serializes(message):
    data = serialize_message(message)
    frame_id, points = decode_trajectory(data)
    assert frame_id == message.header.frame_id
    assert points == reference_points(deserialize_message(data, MultiDOFJointTrajectory))


@settings(max_examples=50, deadline=None, derandomize=True)
@given(trajectories(), st.data())
def test_a_cut_trajectory_is_a_value_error(message, data):
    serialized = serialize_message(message)
    cut = data.draw(st.integers(0, len(serialized) - 1))
    with pytest.raises(ValueError):  # the message's last field ends at its last byte
        decode_trajectory(serialized[:cut])


def test_a_point_without_velocity_is_a_value_error():
    message = MultiDOFJointTrajectory()
    point = MultiDOFJointTrajectoryPoint(transforms=[Transform()], accelerations=[Twist()])
    message.points.append(point)
    with pytest.raises(ValueError, match="point 0 lacks"):
        decode_trajectory(serialize_message(message))
    with pytest.raises(ValueError, match="point 0 lacks"):
        reference_points(message)
