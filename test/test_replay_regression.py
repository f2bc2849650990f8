"""The controller developer's regression test: replay a SIL bag's odometry and reference into
a fresh controller in open loop; it must publish the very wrenches the run recorded."""

import subprocess
import sys

from geometry_msgs.msg import WrenchStamped
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros_harness import REPO, TopicRecorder, child_env, output

from mass_control.bag.reader import read_messages

KEEP_ALL = QoSProfile(depth=20000, reliability=ReliabilityPolicy.RELIABLE)


def wrenches_by_stamp(messages):
    """{stamp [ns]: (force.x, force.y, torque.z)} from rclpy or rosbags WrenchStamped."""
    table = {}
    for message in messages:
        stamp = message.header.stamp
        wrench = message.wrench
        table[stamp.sec * 1_000_000_000 + stamp.nanosec] = (
            wrench.force.x, wrench.force.y, wrench.torque.z)
    return table


def test_open_loop_replay_reproduces_the_recorded_wrench(nodes, domain_id, tmp_path):
    run = tmp_path / "run"
    sil = subprocess.run([sys.executable, "-m", "mass_control.sil", "--laws", "st_tde",
                          "--duration", "3", "--out", str(run), "--json"], cwd=REPO,
                         env=child_env(), capture_output=True, text=True, timeout=180,
                         stdin=subprocess.DEVNULL, check=False)
    assert sil.returncode == 0, output(sil)
    recorded = wrenches_by_stamp(m for _, _, _, m in read_messages(run / "st_tde", ["wrench"]))
    assert len(recorded) == 3000
    replayed = TopicRecorder(domain_id, {"wrench": (WrenchStamped, KEEP_ALL)})
    try:
        nodes.start("controller", "controller", "--ros-args", "-p", "law:=st_tde",
                    "-p", "autostart:=true")
        replay = subprocess.run(
            [sys.executable, "-m", "mass_control.replay", str(run / "st_tde"), "--topics",
             "odom", "reference", "--rate", "0.25", "--wait-for-subscribers", "1", "--quiet"],
            cwd=REPO, env=child_env(domain_id), capture_output=True, text=True, timeout=120,
            stdin=subprocess.DEVNULL, check=False)
        assert replay.returncode == 0, output(replay)
        replayed.wait_for("wrench", 3000, timeout=10)
    finally:
        replayed.close()
    again = wrenches_by_stamp(replayed.messages["wrench"])
    missing = sorted(set(recorded) - set(again))
    assert not missing, (len(missing), missing[:10], nodes.log("controller")[-500:])
    # The same bytes in, the same law: the same doubles out, to the last bit.
    differ = [stamp for stamp in sorted(recorded) if again[stamp] != recorded[stamp]]
    assert not differ, (len(differ), differ[:3], [(again[s], recorded[s]) for s in differ[:3]])
