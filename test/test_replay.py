"""``replay`` (``python -m mass_control.nodes.replay``) over DDS: the shared rosbag2 bags
replayed to a subscriber.

Every replay runs as its own process on the test's ROS domain under a hard timeout (killed by
PID when it expires). The subscriber (TopicRecorder) exists before the replay starts; the
replay waits until each of its publishers has matched a subscriber
(``--wait-for-subscribers 1``), and the test waits until it has exited.
Received messages must equal the recorded bytes decoded by rclpy, in number and content.
"""

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from builtin_interfaces.msg import Time
from rcl_interfaces.msg import Log
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from ros_harness import REPO, ROSBAG2_BAGS, TopicRecorder, child_env
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from mass_control.bag.writer import BagWriter, qos_profile
from mass_control.messages.classes import message_class
from mass_control.nodes.replay import RawBagReader, plan_topics

TALKER = ROSBAG2_BAGS / "talker.mcap"
CDR_TEST = ROSBAG2_BAGS / "cdr_test"
RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def run_replay(domain_id: int, *args: str, timeout: float = 20) -> tuple[int, str, float]:
    """Run the replay to completion (killed by PID after ``timeout``): code, stderr, wall s."""
    start = time.monotonic()
    proc = subprocess.Popen([sys.executable, "-m", "mass_control.nodes.replay", *map(str, args)],
                            cwd=REPO, env=child_env(domain_id), stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _, stderr = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGINT)
        try:
            proc.communicate(timeout=3)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate(timeout=5)
        raise AssertionError(f"replay {args} did not finish within {timeout} s") from None
    return proc.returncode, stderr, time.monotonic() - start


def played_seconds(stderr: str) -> float:
    """The play time the replay reports in its last line (``... in X s``)."""
    lines = [line for line in stderr.splitlines() if " messages on " in line]
    assert lines, stderr
    return float(lines[-1].rsplit(" in ", 1)[1].split()[0])


def recorded(path: Path) -> dict[str, tuple[str, list[bytes]]]:
    """Topic -> (type, raw messages in order) of a bag."""
    topics: dict[str, tuple[str, list[bytes]]] = {}
    with RawBagReader(path) as bag:
        types = {c.topic: c.msgtype for c in bag.connections()}
        for message in bag.raw_messages(list(types)):
            topics.setdefault(message.topic, (types[message.topic], []))[1].append(message.data)
    return topics


def replay_and_collect(domain_id: int, bag: Path, topics: dict[str, type], *args: str,
                       settle: float = 3.0) -> tuple[TopicRecorder, float, str]:
    """Subscribe to ``topics``, replay ``bag``, wait for it to exit; recorder, wall s, stderr."""
    recorder = TopicRecorder(domain_id, {t: (kind, RELIABLE) for t, kind in topics.items()})
    try:
        code, stderr, wall = run_replay(domain_id, bag, "--wait", "0.2",
                                        "--wait-for-subscribers", "1", *args)
        assert code == 0, stderr
        # reliable delivery was acknowledged before the replay exited; let callbacks drain
        end, last, stable_since = time.monotonic() + settle, -1, time.monotonic()
        while time.monotonic() < end and time.monotonic() - stable_since < 0.3:
            total = sum(len(recorder.messages[t]) for t in topics)
            if total != last:
                last, stable_since = total, time.monotonic()
            time.sleep(0.05)
    except BaseException:
        recorder.close()
        raise
    return recorder, wall, stderr


def assert_delivered(recorder: TopicRecorder, expected: dict[str, tuple[str, list[bytes]]],
                     classes: dict[str, type], stderr: str) -> None:
    for topic, kind in classes.items():
        msgtype, raws = expected[topic]
        assert message_class(msgtype) is kind
        got = recorder.messages[topic]
        assert len(got) == len(raws), (f"{topic}: received {len(got)} of {len(raws)}; "
                                     f"replay said:\n{stderr}")
        assert got == [deserialize_message(raw, kind) for raw in raws], topic


def test_talker_every_message_on_its_topic(domain_id):
    expected = recorded(TALKER)
    assert len(expected["/topic"][1]) == 10 and len(expected["/rosout"][1]) == 10
    classes = {"/topic": String, "/rosout": Log}
    recorder, _, stderr = replay_and_collect(domain_id, TALKER, classes, "--rate", "2")
    try:
        assert_delivered(recorder, expected, classes, stderr)
        assert recorder.messages["/topic"][0].data.startswith("Hello")
        assert played_seconds(stderr) >= 4.53 / 2 * 0.95  # the recorded timing, halved
        assert played_seconds(stderr) < 4.53 / 2 + 1.0
    finally:
        recorder.close()


def test_cdr_test_arrays_and_basic_types(domain_id):
    from test_msgs.msg import Arrays, BasicTypes  # not installed: the test fails

    expected = recorded(CDR_TEST)
    assert expected["/array_topic"][0] == "test_msgs/msg/Arrays"
    assert expected["/test_topic"][0] == "test_msgs/msg/BasicTypes"
    classes = {"/array_topic": Arrays, "/test_topic": BasicTypes}
    recorder, _, stderr = replay_and_collect(domain_id, CDR_TEST, classes)
    try:
        assert_delivered(recorder, expected, classes, stderr)
    finally:
        recorder.close()


def test_topics_restricts_and_remap(domain_id):
    expected = recorded(TALKER)
    classes = {"/topic": String, "/rosout": Log, "/chatter": String}
    recorder, _, _ = replay_and_collect(domain_id, TALKER, classes, "--rate", "20",
                                        "--topics", "topic", "--remap", "/topic:=chatter")
    try:
        assert recorder.messages["/rosout"] == []
        assert recorder.messages["/topic"] == []
        got = recorder.messages["/chatter"]
        assert got == [deserialize_message(raw, String) for raw in expected["/topic"][1]]
    finally:
        recorder.close()


def test_rate_plays_faster(domain_id):
    expected = recorded(TALKER)
    classes = {"/topic": String}
    recorder, wall, stderr = replay_and_collect(domain_id, TALKER, classes, "--rate", "10",
                                                "--topics", "/topic")
    try:
        assert len(recorder.messages["/topic"]) == len(expected["/topic"][1])
        # bag: 4.53 s (the /topic messages span about 4.5 s); at 10x about 0.45 s
        played = played_seconds(stderr)
        assert 0.3 < played < 1.5, f"replay at --rate 10 played {played:.2f} s"
        assert wall < 15, f"replay process took {wall:.2f} s"
    finally:
        recorder.close()


def test_missing_path_is_one_line_error(domain_id, tmp_path):
    code, stderr, _ = run_replay(domain_id, tmp_path / "nope")
    assert code != 0
    assert "Traceback" not in stderr
    assert stderr.strip().count("\n") == 0 and "no such file or directory" in stderr


def test_empty_directory_is_an_error(domain_id, tmp_path):
    code, stderr, _ = run_replay(domain_id, tmp_path)
    assert code != 0 and "Traceback" not in stderr and "empty directory" in stderr


def test_truncated_bag_names_the_recovery(domain_id, tmp_path):
    bag = tmp_path / "cut"
    bag.mkdir()
    (bag / "cut_0.mcap").write_bytes(TALKER.read_bytes()[:6000])
    code, stderr, _ = run_replay(domain_id, bag)
    assert code != 0
    assert "Traceback" not in stderr
    assert stderr.strip().count("\n") == 0
    assert "truncated" in stderr and f"python -m mass_control.bag.recover {bag}" in stderr


@pytest.mark.parametrize("args", [["--rate", "0"], ["--remap", "nocolon"],
                                  ["--topics", "/absent"], ["--depth", "-1"]])
def test_bad_arguments_exit_2(domain_id, args):
    code, stderr, _ = run_replay(domain_id, TALKER, *args)
    assert code == 2, stderr
    assert "Traceback" not in stderr and "error:" in stderr


def test_clock_and_start_offset(domain_id):
    expected = recorded(TALKER)
    with RawBagReader(TALKER) as bag:
        start_ns, end_ns = bag.start_ns, bag.end_ns
        offset_ns = 2_000_000_000
        later = [m.data for m in bag.raw_messages(["/topic"])
                 if m.log_time_ns >= start_ns + offset_ns]
    assert 0 < len(later) < len(expected["/topic"][1])
    classes = {"/topic": String, "/clock": Clock}
    recorder, _, stderr = replay_and_collect(domain_id, TALKER, classes, "--rate", "4",
                                             "--topics", "/topic", "--clock",
                                             "--start-offset", "2")
    try:
        assert recorder.messages["/topic"] == [deserialize_message(r, String) for r in later]
        stamps = [m.clock.sec * 10**9 + m.clock.nanosec for m in recorder.messages["/clock"]]
        assert len(stamps) > 20, stderr  # 100 Hz over about 0.6 s of playing
        assert stamps == sorted(stamps)
        assert start_ns + offset_ns <= stamps[0] and stamps[-1] <= end_ns
        assert isinstance(recorder.messages["/clock"][0].clock, Time)
    finally:
        recorder.close()


def _bag_with(tmp_path: Path, type_name: str, schema: tuple[str, str] | None,
              profile: dict) -> Path:
    directory = tmp_path / "bag"
    writer = BagWriter(directory, compression="none")
    topic = writer.add_topic("/thing", type_name, [profile], type_description_hash="",
                             schema=schema)
    writer.write(topic, b"\x00\x01\x00\x00\x05\x00\x00\x00", 1_000_000_000)
    writer.close()
    return directory


def test_type_not_installed_exits_2(domain_id, tmp_path):
    bag = _bag_with(tmp_path, "nope_msgs/msg/Thing", ("ros2msg", "int32 x\n"), qos_profile())
    code, stderr, _ = run_replay(domain_id, bag)
    assert code == 2, stderr
    assert "Traceback" not in stderr and stderr.strip().count("\n") == 0
    assert "'nope_msgs/msg/Thing' is not installed" in stderr


def test_qos_from_recorded_profiles(tmp_path):
    bag = _bag_with(tmp_path, "std_msgs/msg/Int32", None,
                    qos_profile(history=1, depth=7, reliability=2, durability=1))
    with RawBagReader(bag) as reader:
        (plan,) = plan_topics(reader, None, {"/thing": "/other"})
    assert (plan.output, plan.msgtype, plan.count) == ("/other", "std_msgs/msg/Int32", 1)
    assert (plan.reliable, plan.transient_local, plan.depth) == (False, True, 7)
    with RawBagReader(CDR_TEST) as reader:
        plans = {p.name: p for p in plan_topics(reader, None, {})}
    assert (plans["/array_topic"].reliable, plans["/array_topic"].transient_local,
            plans["/array_topic"].depth) == (True, True, 4)


def test_ctrl_c_stops_a_loop_cleanly(domain_id):
    proc = subprocess.Popen([sys.executable, "-m", "mass_control.nodes.replay", str(TALKER),
                             "--loop",
                             "--rate", "5", "--wait", "0"], cwd=REPO,
                            env=child_env(domain_id), stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(2.5)
        assert proc.poll() is None, "the loop ended by itself"
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=5)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate(timeout=5)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "interrupted" in stderr
