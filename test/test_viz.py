"""What the viewers draw and send, without DDS: hull, arrows, errors, tracks, the static
transform, the Foxglove server's rate limit and QoS, and the layout file."""

import json
import math

import pytest
from geometry_msgs.msg import PoseStamped
from mcap_ros2._dynamic import generate_dynamic
from nav_msgs.msg import Path
from rclpy.qos import DurabilityPolicy, HistoryPolicy, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.topic_endpoint_info import TopicEndpointInfo
from ros_harness import REPO
from visualization_msgs.msg import Marker

from mass_control.messages.cdr import encode_transforms
from mass_control.messages.convert import time_from_ns
from mass_control.messages.viz import (
    MAP_FROM_NED,
    Arrow,
    DecimatedPath,
    commanded_force_earth,
    hull_outline,
    marker_array,
    outline_at,
    tracking_error,
)
from mass_control.nodes.foxglove import TF_MESSAGE, TokenBucket, tf_message_definition
from mass_control.ros.qos import CONTROL_QOS, REFERENCE_QOS
from mass_control.ros.topic_sources import viewer_qos
from tools.foxglove_layout import layout

L, B = 1.255, 0.29  # CyberShip II, the paper's vessel (config/vessels/paper_mass.yaml)


def test_hull_outline_is_the_body_plan_placed_at_the_pose():
    outline = hull_outline(L, B)
    assert outline[0] == outline[-1] == (L / 2, 0.0)  # closed, bow first
    assert max(x for x, _ in outline) == L / 2 and min(x for x, _ in outline) == -L / 2
    assert max(y for _, y in outline) == B / 2 and min(y for _, y in outline) == -B / 2
    # Heading east (psi = pi/2 in NED): the bow points to +y, starboard (+y body) to -x.
    placed = outline_at((10.0, 5.0, math.pi / 2), outline)
    assert placed[0] == pytest.approx((10.0, 5.0 + L / 2), abs=1e-12)
    assert placed[2] == pytest.approx((10.0 - B / 2, 5.0 - L / 2), abs=1e-12)  # stern, stbd


def test_arrows_start_at_the_ship_and_scale_their_vector():
    pose = (3.0, -4.0, math.pi / 2)
    force = commanded_force_earth(pose[2], (100.0, 0.0, 7.0))  # surge force, heading east
    assert force == pytest.approx((0.0, 100.0), abs=1e-12)
    array = marker_array(1_500_000_000, "world_ned", pose, hull_outline(L, B),
                         {"wrench": Arrow(force, 0.02, (1.0, 0.0, 0.0)),
                          "current": Arrow((0.2, -0.1), 2.0, (0.0, 1.0, 1.0))})
    hull, wrench, current = array.markers
    assert [m.ns for m in array.markers] == ["hull", "wrench", "current"]
    stamp = time_from_ns(1_500_000_000)
    assert all(m.header.frame_id == "world_ned" and m.header.stamp == stamp
               for m in array.markers)
    assert hull.type == Marker.LINE_STRIP and len(hull.points) == 6
    assert (hull.points[0].x, hull.points[0].y) == pytest.approx((3.0, -4.0 + L / 2))
    assert wrench.type == Marker.ARROW
    assert [c for p in wrench.points for c in (p.x, p.y)] == pytest.approx([3, -4, 3, -2])
    assert [c for p in current.points for c in (p.x, p.y)] == pytest.approx([3, -4, 3.4, -4.2])


def test_tracking_error_wraps_only_the_yaw():
    assert tracking_error((1.0, 2.0, 3.1), (0.5, 2.5, -3.1)) == pytest.approx(
        (0.5, -0.5, 6.2 - 2 * math.pi))


def test_decimated_path_keeps_its_spacing_thins_when_full_and_restarts_on_an_earlier_stamp():
    path = DecimatedPath("world_ned", spacing_ns=100, max_points=4)
    offered = [path.offer(stamp, (stamp / 10.0, 0.0, 0.0)) for stamp in range(0, 500, 50)]
    # 0, 100, 200, 300 kept; 400 makes five: thinned to 0, 200, 400 at a spacing of 200.
    assert offered == [True, False, True, False, True, False, True, False, True, False]
    assert [entry[0] for entry in path.poses] == [0, 200, 400] and path.spacing_ns == 200
    message = deserialize_message(path.encode(450), Path)
    assert [p.header.stamp.nanosec for p in message.poses] == [0, 200, 400]
    assert [p.pose.position.x for p in message.poses] == [0.0, 20.0, 40.0]
    assert path.offer(10, (1.0, 1.0, 0.0))  # a replay looped
    assert [entry[0] for entry in path.poses] == [10] and path.spacing_ns == 100
    assert deserialize_message(path.encode(11), Path).poses[0] == _pose_stamped(10, 1.0, 1.0)


def _pose_stamped(stamp_ns, x, y):
    pose = PoseStamped()
    pose.header.frame_id, pose.header.stamp = "world_ned", time_from_ns(stamp_ns)
    pose.pose.position.x, pose.pose.position.y, pose.pose.orientation.w = x, y, 1.0
    return pose


def test_static_transform_decodes_with_its_advertised_schema():
    """The TFMessage bytes, read by mcap_ros2's decoder from the schema text alone."""
    decode = generate_dynamic(TF_MESSAGE, tf_message_definition())[TF_MESSAGE]
    message = decode(encode_transforms(5_000_000_123, [MAP_FROM_NED, ("a", "bc", (1.0, 2.0, 3.0),
                                                                       (0.0, 0.0, 0.0, 1.0))]))
    first, second = message.transforms
    assert (first.header.frame_id, first.child_frame_id) == ("map", "world_ned")
    assert (first.header.stamp.sec, first.header.stamp.nanosec) == (5, 123)
    r = first.transform.rotation
    assert (r.x, r.y, r.z, r.w) == pytest.approx((math.sqrt(0.5), math.sqrt(0.5), 0.0, 0.0))
    assert (second.child_frame_id, second.transform.translation.z) == ("bc", 3.0)


def test_map_from_ned_turns_north_to_y_east_to_x_down_to_minus_z():
    x, y, z, w = MAP_FROM_NED[3]

    def rotate(v):  # q v q*, written out
        t = [2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])]
        return (v[0] + w * t[0] + y * t[2] - z * t[1], v[1] + w * t[1] + z * t[0] - x * t[2],
                v[2] + w * t[2] + x * t[1] - y * t[0])

    assert rotate((1.0, 0.0, 0.0)) == pytest.approx((0.0, 1.0, 0.0))  # north -> ENU y
    assert rotate((0.0, 1.0, 0.0)) == pytest.approx((1.0, 0.0, 0.0))  # east -> ENU x
    assert rotate((0.0, 0.0, 1.0)) == pytest.approx((0.0, 0.0, -1.0))  # down -> -z


def test_token_bucket_sends_a_burst_then_the_rate():
    bucket = TokenBucket(rate_hz=100.0, depth=5, now_ns=0)
    assert bucket.allow(10, 0) == 5  # the burst
    assert bucket.allow(10, 10_000_000) == 1  # 10 ms at 100 Hz: one token
    assert bucket.allow(10, 15_000_000) == 0  # half a token
    assert bucket.allow(10, 20_000_000) == 1
    assert bucket.allow(10, 10_020_000_000) == 5  # never more than the depth
    # 1 kHz offered for 1 s: the burst and 100 a second, never more.
    bucket = TokenBucket(rate_hz=100.0, depth=5, now_ns=0)
    sent = sum(bucket.allow(1, k * 1_000_000) for k in range(1, 1001))
    assert sent == 5 + 100 - 1  # the burst and 0.1 a ms, less the token still filling at 1 s


def test_layout_file_is_what_the_tool_writes():
    path = REPO / "config" / "foxglove" / "mass_control.json"
    assert json.loads(path.read_text()) == json.loads(layout().to_json())


def test_viewer_qos_latches_only_what_every_publisher_latches():
    latched = TopicEndpointInfo(qos_profile=REFERENCE_QOS)
    volatile = TopicEndpointInfo(qos_profile=CONTROL_QOS)
    reference = viewer_qos([latched], depth=1)
    assert (reference.reliability, reference.durability, reference.depth) == (
        ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL, 1)
    for publishers in ([volatile], [latched, volatile], []):
        qos = viewer_qos(publishers, depth=3)
        assert (qos.reliability, qos.durability, qos.history, qos.depth) == (
            ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.VOLATILE, HistoryPolicy.KEEP_LAST, 3)
