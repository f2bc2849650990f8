"""Hand-written CDR (little endian, XCDR1) for the 1 kHz messages of the contract.

rclpy's generic (de)serialization costs about 70 us per Odometry and 30 us per small stamped
message here (rclpy performance notes); these fixed layouts take a few microseconds with
:mod:`struct`. They cover exactly nav_msgs/Odometry, geometry_msgs/WrenchStamped and
Vector3Stamped (both ways), rosgraph_msgs/Clock, nav_msgs/Path (encode; the viewer's
tracks, thousands of poses) and trajectory_msgs/MultiDOFJointTrajectory (decode: rclpy took
0.9 ms for a 31-point horizon, which at 10 Hz made the 1 kHz controller miss answers);
the tests check them against what rclpy serializes and
deserializes. Used with raw subscriptions and ``publish(bytes)``.
"""

from __future__ import annotations

import struct

from mass_control.reference.horizon import ReferencePoint
from mass_sim.kinematics import Vec3, quaternion_to_yaw, yaw_to_quaternion
from mass_sim.measurement import OdometrySample
from mass_sim.timing import NANOSECONDS

ENCAPSULATION_LE = b"\x00\x01\x00\x00"
_STAMP_AND_LENGTH = struct.Struct("<iII")
_STAMP = struct.Struct("<iI")
_LENGTH = struct.Struct("<I")
_POSE = struct.Struct("<7d")
_TWIST = struct.Struct("<6d")
_VECTOR = struct.Struct("<3d")
_TRANSFORM = struct.Struct("<7d")  # translation x, y, z; rotation x, y, z, w
_COVARIANCE_BYTES = 36 * 8


def _align(offset: int, size: int) -> int:
    return (offset + size - 1) // size * size


def _read_string(body: memoryview, offset: int) -> tuple[str, int]:
    offset = _align(offset, 4)
    (length,) = _LENGTH.unpack_from(body, offset)
    start = offset + 4
    if length == 0 or start + length > len(body):
        raise ValueError("malformed CDR string")
    return bytes(body[start:start + length - 1]).decode("utf-8"), start + length


def _header(data: bytes) -> tuple[memoryview, int, str, int]:
    """(payload, stamp [ns], frame_id, offset after it) of a message starting with a Header."""
    if data[:4] != ENCAPSULATION_LE:
        raise ValueError("not little-endian CDR")
    body = memoryview(data)[4:]
    seconds, nanoseconds = _STAMP.unpack_from(body, 0)
    frame_id, offset = _read_string(body, 8)
    return body, seconds * NANOSECONDS + nanoseconds, frame_id, offset


def decode_odometry(data: bytes) -> tuple[int, str, str, OdometrySample]:
    """(stamp [ns], frame_id, child_frame_id, planar fields) of a serialized Odometry.

    Raises ValueError for anything that is not a little-endian CDR Odometry.
    """
    try:
        body, stamp_ns, frame_id, offset = _header(data)
        child_frame_id, offset = _read_string(body, offset)
        offset = _align(offset, 8)
        x, y, _, qx, qy, qz, qw = _POSE.unpack_from(body, offset)
        offset += _POSE.size + _COVARIANCE_BYTES
        u, v, _, _, _, r = _TWIST.unpack_from(body, offset)
    except struct.error as error:
        raise ValueError(f"truncated Odometry: {error}") from None
    return stamp_ns, frame_id, child_frame_id, OdometrySample(x, y, qx, qy, qz, qw, u, v, r)


class StampedEncoder:
    """Serializes a stamped message with a fixed frame_id and ``doubles`` float64 after it.

    WrenchStamped: 6 doubles (force x y z, torque x y z); Vector3Stamped: 3 doubles.
    """

    def __init__(self, frame_id: str, doubles: int) -> None:
        frame = frame_id.encode("utf-8") + b"\x00"
        self._frame = frame
        self._length = len(frame)
        end = 12 + len(frame)
        self._padding = b"\x00" * (_align(end, 8) - end)
        self._values = struct.Struct(f"<{doubles}d")

    def encode(self, stamp_ns: int, *values: float) -> bytes:
        """The serialized message (with the CDR encapsulation header)."""
        seconds, nanoseconds = divmod(stamp_ns, NANOSECONDS)
        return b"".join((ENCAPSULATION_LE,
                         _STAMP_AND_LENGTH.pack(seconds, nanoseconds, self._length),
                         self._frame, self._padding, self._values.pack(*values)))


def encode_wrench(encoder: StampedEncoder, stamp_ns: int, tau_body: Vec3) -> bytes:
    """A WrenchStamped carrying the body force (X, Y, 0) and torque (0, 0, N)."""
    return encoder.encode(stamp_ns, tau_body[0], tau_body[1], 0.0, 0.0, 0.0, tau_body[2])


def encode_vector3(encoder: StampedEncoder, stamp_ns: int, vector: Vec3) -> bytes:
    """A Vector3Stamped."""
    return encoder.encode(stamp_ns, vector[0], vector[1], vector[2])


_WRENCH = struct.Struct("<6d")
_ZERO_COVARIANCE = bytes(_COVARIANCE_BYTES)


def decode_wrench(data: bytes) -> tuple[int, str, Vec3]:
    """(stamp [ns], frame_id, (force.x, force.y, torque.z)) of a serialized WrenchStamped."""
    try:
        body, stamp_ns, frame_id, offset = _header(data)
        fx, fy, _, _, _, tz = _WRENCH.unpack_from(body, _align(offset, 8))
    except struct.error as error:
        raise ValueError(f"truncated WrenchStamped: {error}") from None
    return stamp_ns, frame_id, (fx, fy, tz)


def encode_clock(stamp_ns: int) -> bytes:
    """A rosgraph_msgs/Clock."""
    return ENCAPSULATION_LE + _STAMP.pack(*divmod(stamp_ns, NANOSECONDS))


class OdometryEncoder:
    """Serializes nav_msgs/Odometry with fixed frames and zero covariances."""

    def __init__(self, frame_id: str, child_frame_id: str) -> None:
        frame = frame_id.encode("utf-8") + b"\x00"
        child = child_frame_id.encode("utf-8") + b"\x00"
        child_at = _align(12 + len(frame), 4)
        pose_at = _align(child_at + 4 + len(child), 8)
        self._head = b"".join((_LENGTH.pack(len(frame)), frame,
                               b"\x00" * (child_at - 12 - len(frame)),
                               _LENGTH.pack(len(child)), child,
                               b"\x00" * (pose_at - child_at - 4 - len(child))))

    def encode(self, stamp_ns: int, sample: OdometrySample) -> bytes:
        """The serialized message: pose (x, y, 0, quaternion), twist (u, v, 0; 0, 0, r)."""
        return b"".join((ENCAPSULATION_LE, _STAMP.pack(*divmod(stamp_ns, NANOSECONDS)),
                         self._head,
                         _POSE.pack(sample.x, sample.y, 0.0, sample.qx, sample.qy, sample.qz,
                                    sample.qw), _ZERO_COVARIANCE,
                         _TWIST.pack(sample.u, sample.v, 0.0, 0.0, 0.0, sample.r),
                         _ZERO_COVARIANCE))


def decode_vector3(data: bytes) -> tuple[int, str, Vec3]:
    """(stamp [ns], frame_id, (x, y, z)) of a serialized Vector3Stamped."""
    try:
        body, stamp_ns, frame_id, offset = _header(data)
        vector = _VECTOR.unpack_from(body, _align(offset, 8))
    except struct.error as error:
        raise ValueError(f"truncated Vector3Stamped: {error}") from None
    return stamp_ns, frame_id, vector


def _sequence_length(body: memoryview, offset: int) -> tuple[int, int]:
    """(element count, offset after it) of a CDR sequence, checked against the bytes left."""
    offset = _align(offset, 4)
    (count,) = _LENGTH.unpack_from(body, offset)
    if count > len(body):  # every element takes at least a byte
        raise ValueError("malformed CDR sequence length")
    return count, offset + 4


def decode_trajectory(data: bytes) -> tuple[str, list[ReferencePoint]]:
    """(frame_id, points of the first joint) of a serialized MultiDOFJointTrajectory, as
    ``convert.reference_points`` reads the message: stamps = header stamp + time_from_start.

    Raises ValueError for anything that is not a little-endian CDR MultiDOFJointTrajectory,
    or a point without transform, velocity and acceleration.
    """
    try:
        body, start_ns, frame_id, offset = _header(data)
        names, offset = _sequence_length(body, offset)
        for _ in range(names):
            _, offset = _read_string(body, offset)
        count, offset = _sequence_length(body, offset)
        points = []
        for index in range(count):
            first = []
            for layout in (_TRANSFORM, _TWIST, _TWIST):
                entries, offset = _sequence_length(body, offset)
                if entries == 0:
                    raise ValueError(f"reference point {index} lacks transform, velocity or "
                                     "acceleration")
                offset = _align(offset, 8)
                first.append(layout.unpack_from(body, offset))
                offset += entries * layout.size
            seconds, nanoseconds = _STAMP.unpack_from(body, offset)
            offset += _STAMP.size
            (x, y, _, qx, qy, qz, qw), velocity, acceleration = first
            points.append(ReferencePoint(
                start_ns + seconds * NANOSECONDS + nanoseconds,
                (x, y, quaternion_to_yaw((qx, qy, qz, qw))),
                (velocity[0], velocity[1], velocity[5]),
                (acceleration[0], acceleration[1], acceleration[5])))
    except struct.error as error:
        raise ValueError(f"truncated MultiDOFJointTrajectory: {error}") from None
    if offset > len(body):
        raise ValueError("truncated MultiDOFJointTrajectory")
    return frame_id, points


def _padding(offset: int, size: int) -> bytes:
    return b"\x00" * (_align(offset, size) - offset)


class PathEncoder:
    """Serializes nav_msgs/Path with one frame_id (header and every pose) and planar poses.

    Poses are appended; each is serialized once, where it lands in the message (CDR aligns
    to the payload's start), so a long path costs one join per message.
    """

    def __init__(self, frame_id: str) -> None:
        self._frame = frame_id.encode("utf-8") + b"\x00"
        header_end = 12 + len(self._frame)
        self._head = _LENGTH.pack(len(self._frame)) + self._frame + _padding(header_end, 4)
        self._poses_at = _align(header_end, 4) + 4  # after the sequence length
        self.clear()

    def clear(self) -> None:
        """No poses."""
        self._chunks: list[bytes] = []
        self._end = self._poses_at

    def __len__(self) -> int:
        return len(self._chunks)

    def append(self, stamp_ns: int, x: float, y: float, yaw: float) -> None:
        """One geometry_msgs/PoseStamped at (x, y, 0) [m], heading ``yaw`` [rad] about z."""
        frame_end = self._end + 12 + len(self._frame)
        qx, qy, qz, qw = yaw_to_quaternion(yaw)
        self._chunks.append(b"".join((
            _STAMP.pack(*divmod(stamp_ns, NANOSECONDS)), _LENGTH.pack(len(self._frame)),
            self._frame, _padding(frame_end, 8), _POSE.pack(x, y, 0.0, qx, qy, qz, qw))))
        self._end = _align(frame_end, 8) + _POSE.size  # 8-aligned: the next starts aligned

    def encode(self, stamp_ns: int) -> bytes:
        """The serialized message (with the CDR encapsulation header)."""
        return b"".join((ENCAPSULATION_LE, _STAMP.pack(*divmod(stamp_ns, NANOSECONDS)),
                         self._head, _LENGTH.pack(len(self._chunks)), *self._chunks))


def encode_transforms(stamp_ns: int,
                      transforms: list[tuple[str, str, Vec3, tuple[float, ...]]]) -> bytes:
    """A tf2_msgs/TFMessage of (parent frame, child frame, translation [m], rotation (x, y,
    z, w)) entries, all stamped ``stamp_ns``: what ``/tf_static`` carries."""
    parts = [ENCAPSULATION_LE, _LENGTH.pack(len(transforms))]
    offset = 4
    for parent, child, translation, rotation in transforms:
        parts.append(_STAMP.pack(*divmod(stamp_ns, NANOSECONDS)))  # offset is 4-aligned here
        offset += _STAMP.size
        for text in (parent, child):
            encoded = text.encode("utf-8") + b"\x00"
            parts += [_padding(offset, 4), _LENGTH.pack(len(encoded)), encoded]
            offset = _align(offset, 4) + 4 + len(encoded)
        parts += [_padding(offset, 8), _POSE.pack(*translation, *rotation)]
        offset = _align(offset, 8) + _POSE.size
    return b"".join(parts)
