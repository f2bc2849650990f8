"""Real-time mode and the controller's lifecycle, over DDS with installed executables.

Only functional facts are asserted (the loop closes, commands arrive, the ship converges);
rates and latencies are the benchmark's business (bench/, docs/performance.md).
"""

import math
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros_harness import TopicRecorder, latest_values, series_from_messages

from mass_control.reference.trajectory import CircleTrajectory
from mass_control.ros.lifecycle_client import change_state, current_state

KEEP_ALL = QoSProfile(depth=20000, reliability=ReliabilityPolicy.RELIABLE)


def test_realtime_loop_closes_and_the_ship_converges(nodes, domain_id):
    recorder = TopicRecorder(domain_id, {"odom": (Odometry, KEEP_ALL),
                                         "wrench": (WrenchStamped, KEEP_ALL)})
    start_time = round(time.time() + 10.0, 3)  # time for discovery before the first sample
    try:
        nodes.start("reference", "reference", "--ros-args", "-p", f"start_time:={start_time}")
        nodes.start("controller", "controller", "--ros-args", "-p", "law:=cst",
                    "-p", "autostart:=true")
        # The plant waits for both odometry subscriptions (the controller and this test's),
        # or under load this test's matched seconds late and missed the start (3027 of 5000).
        nodes.start("plant", "plant", "--ros-args", "-p", "mode:=realtime", "-p",
                    "duration:=5.0", "-p", f"start_time:={start_time}",
                    "-p", "wait_for_subscribers:=2")
        assert nodes.wait("plant", timeout=60) == 0, nodes.log("plant")
        time.sleep(0.5)
    finally:
        recorder.close()
    odometry, wrenches = recorder.messages["odom"], recorder.messages["wrench"]
    # Every one of the 5000 steps published its odometry, and the controller answered
    # (nearly) every one; a reliable link loses none, a late answer is still an answer.
    assert len(odometry) == 5000
    assert len(wrenches) >= 4900
    trajectory = CircleTrajectory(start_time_s=start_time)
    _, series = series_from_messages(odometry, wrenches, trajectory)
    error = series.tracking_error()
    # CST closes the 20 m y error to about 6 m in 5 s offline; in real time the command
    # may lag by a step now and then, which must not change the picture.
    assert abs(error[0, 1] + 20.0) < 0.05
    assert np.abs(error[-1, 1]) < 8.0
    assert np.abs(error[-1, [0, 2]]).max() < 0.05


def test_only_an_active_controller_commands_and_the_plant_then_times_out(nodes, domain_id):
    recorder = TopicRecorder(domain_id, {"wrench": (WrenchStamped, KEEP_ALL),
                                         "/diagnostics": (DiagnosticArray, 100)})
    client = recorder.node
    try:
        nodes.start("reference", "reference")
        nodes.start("controller", "controller", "--ros-args", "-p", "law:=st_tde")
        nodes.start("plant", "plant", "--ros-args", "-p", "mode:=realtime",
                    "-p", "wrench_timeout:=0.2")
        assert current_state(client, "controller", timeout_s=30, spin=False) == "unconfigured"
        assert change_state(client, "controller", "configure", spin=False)
        time.sleep(1.0)
        assert recorder.messages["wrench"] == []  # inactive: silent
        assert change_state(client, "controller", "activate", spin=False)
        assert len(recorder.wait_for("wrench", 500, timeout=10)) >= 500
        assert change_state(client, "controller", "deactivate", spin=False)
        time.sleep(0.5)
        stopped_at = len(recorder.messages["wrench"])
        time.sleep(1.5)
        assert len(recorder.messages["wrench"]) == stopped_at  # deactivated: silent again
        end = time.monotonic() + 5.0
        status = latest_values(recorder, "mass_control: plant")
        while (status is None or int(status["wrench_timeouts"]) < 1) and time.monotonic() < end:
            time.sleep(0.1)
            status = latest_values(recorder, "mass_control: plant")
        # The plant noticed the silence and applies zero command.
        assert status is not None and int(status["wrench_timeouts"]) == 1, status
    finally:
        recorder.close()


def test_live_parameter_changes_are_refused(nodes, domain_id):
    recorder = TopicRecorder(domain_id, {})
    try:
        nodes.start("controller", "controller", "--ros-args", "-p", "law:=st_tde")
        client = recorder.node.create_client(SetParameters, "/controller/set_parameters")
        assert client.wait_for_service(timeout_sec=30)
        request = SetParameters.Request(parameters=[
            Parameter("law", Parameter.Type.STRING, "cst").to_parameter_msg()])
        future = client.call_async(request)
        end = time.monotonic() + 10
        while not future.done() and time.monotonic() < end:
            time.sleep(0.05)
        [result] = future.result().results
        assert not result.successful
        assert "read-only" in result.reason
    finally:
        recorder.close()


def test_initial_state_parameter_sets_the_first_odometry(nodes, domain_id):
    recorder = TopicRecorder(domain_id, {"odom": (Odometry, KEEP_ALL)})
    try:
        nodes.start("plant", "plant", "--ros-args", "-p", "mode:=realtime",
                    "-p", "initial_eta:=[5.0, -2.0, 0.5]", "-p", "duration:=0",
                    "-p", "wait_for_subscribers:=1")  # this test's: it sees step 0
        first = recorder.wait_for("odom", 1, timeout=30)[0]
    finally:
        recorder.close()
    pose = first.pose.pose
    # Without a command the ship drifts only by the Eq. 29 disturbance, micrometres in the
    # first second, should a sample be missed all the same.
    assert (pose.position.x, pose.position.y) == pytest.approx((5.0, -2.0), abs=1e-3)
    assert 2.0 * math.atan2(pose.orientation.z, pose.orientation.w) == pytest.approx(0.5,
                                                                                    abs=1e-3)
