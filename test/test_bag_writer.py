"""The bag writer and recovery, checked with two independent readers (no DDS, no processes).

A bag written by :class:`mass_control.bag.writer.BagWriter` must open in ``rosbags``
(``AnyReader`` on the directory: metadata.yaml + MCAP) and in the ``mcap`` library with the
``mcap_ros2`` decoder, every message must decode, and metadata.yaml must agree with the file.
"""

import json
import os
import shutil
import subprocess
import sys
import tracemalloc
from pathlib import Path

import pytest
import yaml
from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Transform, Twist, Vector3Stamped, WrenchStamped
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from ros_harness import REPO, ROSBAG2_BAGS, child_env
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from mass_control.bag import msg_definitions
from mass_control.bag.recover import recover
from mass_control.bag.writer import BagWriter, qos_profile
from mass_control.messages.convert import ns_from_time, time_from_ns

START_NS = 1_700_000_000_000_000_000
COUNT = 40  # messages per topic


def odometry(stamp_ns: int) -> Odometry:
    message = Odometry()
    message.header.stamp = time_from_ns(stamp_ns)
    message.header.frame_id = "world_ned"
    message.child_frame_id = "base_link_frd"
    message.pose.pose.position.x = stamp_ns * 1e-9
    message.pose.covariance[0] = 0.5
    message.twist.twist.angular.z = -0.25
    return message


def wrench(stamp_ns: int) -> WrenchStamped:
    message = WrenchStamped()
    message.header.stamp = time_from_ns(stamp_ns)
    message.header.frame_id = "base_link_frd"
    message.wrench.force.x = 12.5
    message.wrench.torque.z = -3.0
    return message


def vector(stamp_ns: int) -> Vector3Stamped:
    message = Vector3Stamped()
    message.header.stamp = time_from_ns(stamp_ns)
    message.header.frame_id = "world_ned"
    message.vector.x, message.vector.y, message.vector.z = 1.0, -2.0, 3.0
    return message


def trajectory(stamp_ns: int) -> MultiDOFJointTrajectory:
    message = MultiDOFJointTrajectory()
    message.header.stamp = time_from_ns(stamp_ns)
    message.header.frame_id = "world_ned"
    message.joint_names = ["base_link_frd"]
    for k in range(4):
        point = MultiDOFJointTrajectoryPoint(transforms=[Transform()], velocities=[Twist()],
                                             accelerations=[Twist()],
                                             time_from_start=Duration(sec=0,
                                                                      nanosec=k * 100_000_000))
        point.transforms[0].translation.x = float(k)
        point.transforms[0].rotation.w = 1.0
        message.points.append(point)
    return message


def diagnostics(stamp_ns: int) -> DiagnosticArray:
    status = DiagnosticStatus(level=DiagnosticStatus.WARN, name="mass_control: test",
                              hardware_id="test", message="ok",
                              values=[KeyValue(key="steps", value=str(stamp_ns))])
    message = DiagnosticArray(status=[status])
    message.header.stamp = time_from_ns(stamp_ns)
    return message


def clock(stamp_ns: int) -> Clock:
    return Clock(clock=time_from_ns(stamp_ns))


TOPICS = {  # topic: (type, make message)
    "/odom": ("nav_msgs/msg/Odometry", odometry),
    "/wrench": ("geometry_msgs/msg/WrenchStamped", wrench),
    "/controller/sliding_surface": ("geometry_msgs/msg/Vector3Stamped", vector),
    "/reference": ("trajectory_msgs/msg/MultiDOFJointTrajectory", trajectory),
    "/diagnostics": ("diagnostic_msgs/msg/DiagnosticArray", diagnostics),
    "/clock": ("rosgraph_msgs/msg/Clock", clock),
}


def write_bag(directory: Path, compression: str = "zstd", flush_every: int = 7) -> dict:
    """A bag with COUNT messages per topic, interleaved; returns what was written."""
    written = {topic: [] for topic in TOPICS}
    with BagWriter(directory, compression=compression) as bag:
        ids = {topic: bag.add_topic(topic, kind, [qos_profile(depth=10 if i % 2 else 0)])
               for i, (topic, (kind, _)) in enumerate(TOPICS.items())}
        for k in range(COUNT):
            stamp = START_NS + k * 1_000_000
            for i, (topic, (_, make)) in enumerate(TOPICS.items()):
                data = serialize_message(make(stamp))
                log_time = stamp + 1_000 * i + 50_000
                bag.write(ids[topic], data, log_time, stamp, k)
                written[topic].append((log_time, stamp, data))
            if k % flush_every == 0:
                bag.flush()
    return written


def read_with_rosbags(directory: Path) -> dict:
    """topic -> [(log time, message)], every message deserialized with the bag's own types."""
    result = {}
    with AnyReader([directory], default_typestore=get_typestore(Stores.EMPTY)) as reader:
        for connection, log_time, raw in reader.messages():
            message = reader.deserialize(raw, connection.msgtype)
            result.setdefault(connection.topic, []).append((log_time, message))
        result["_connections"] = {c.topic: c for c in reader.connections}
    return result


def read_with_mcap(path: Path) -> dict:
    """topic -> [(log time, publish time, decoded)] in file order, with mcap_ros2."""
    result = {}
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
            result.setdefault(channel.topic, []).append(
                (message.log_time, message.publish_time, decoded))
    return result


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    """One bag per compression (written once for the module)."""
    root = tmp_path_factory.mktemp("bags")
    return {compression: (root / f"run_{compression}",
                          write_bag(root / f"run_{compression}", compression))
            for compression in ("zstd", "lz4", "none")}


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_rosbags_reads_every_message(bags, compression):
    directory, written = bags[compression]
    assert sorted(os.listdir(directory)) == sorted([f"{directory.name}_0.mcap", "metadata.yaml"])
    read = read_with_rosbags(directory)
    connections = read.pop("_connections")
    assert set(read) == set(TOPICS)
    for topic, (kind, _) in TOPICS.items():
        assert connections[topic].msgtype == kind
        assert connections[topic].digest == msg_definitions.type_description_hash(kind)
        assert [t for t, _ in read[topic]] == [t for t, _, _ in written[topic]]
        for (_, message), (_, stamp, _) in zip(read[topic], written[topic]):
            if topic == "/clock":
                assert message.clock.sec * 10**9 + message.clock.nanosec == stamp
            else:
                assert message.header.stamp.sec * 10**9 + message.header.stamp.nanosec == stamp
    assert read["/odom"][3][1].child_frame_id == "base_link_frd"
    assert read["/reference"][0][1].points[2].transforms[0].translation.x == 2.0
    assert read["/diagnostics"][0][1].status[0].values[0].key == "steps"


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_mcap_ros2_decodes_every_message(bags, compression):
    directory, written = bags[compression]
    read = read_with_mcap(directory / f"{directory.name}_0.mcap")
    assert set(read) == set(TOPICS)
    for topic in TOPICS:
        assert [(log, pub) for log, pub, _ in read[topic]] == \
            [(log, pub) for log, pub, _ in written[topic]]
        log_times = [log for log, _, _ in read[topic]]
        assert log_times == sorted(log_times), f"{topic}: log times go backwards"
    odom = read["/odom"][5][2]
    assert ns_from_time(odom.header.stamp) == START_NS + 5_000_000
    assert odom.pose.covariance[0] == 0.5 and odom.twist.twist.angular.z == -0.25
    assert read["/wrench"][0][2].wrench.force.x == 12.5


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_mcap_layout_is_what_rosbag2_writes(bags, compression):
    directory, _ = bags[compression]
    with open(directory / f"{directory.name}_0.mcap", "rb") as stream:
        reader = make_reader(stream)
        header, summary = reader.get_header(), reader.get_summary()
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    assert header.profile == "ros2"
    assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
    assert {s.name for s in summary.schemas.values()} == {kind for kind, _ in TOPICS.values()}
    for channel in summary.channels.values():
        assert channel.message_encoding == "cdr"
        assert set(channel.metadata) == {"offered_qos_profiles", "topic_type_hash"}
        profiles = yaml.safe_load(channel.metadata["offered_qos_profiles"])
        assert profiles[0]["reliability"] == "reliable" and profiles[0]["history"] == "unknown"
        kind = TOPICS[channel.topic][0]
        assert channel.metadata["topic_type_hash"] == msg_definitions.type_description_hash(kind)
    statistics = summary.statistics
    assert statistics.message_count == COUNT * len(TOPICS)
    assert sorted(statistics.channel_message_counts.values()) == [COUNT] * len(TOPICS)
    assert summary.chunk_indexes, "messages must be chunked"
    expected = "" if compression == "none" else compression
    assert {c.compression for c in summary.chunk_indexes} == {expected}
    assert all(c.message_index_offsets for c in summary.chunk_indexes), "message indexes"
    assert len(summary.chunk_indexes) >= COUNT // 7  # flush() closes the chunk
    # The rosbag2 metadata record (read by rosbag2's MCAP plugin) = metadata.yaml.
    embedded = yaml.safe_load(metadata["rosbag2"]["serialized_metadata"])
    on_disk = yaml.safe_load((directory / "metadata.yaml").read_text())
    assert embedded == on_disk["rosbag2_bagfile_information"]


def test_metadata_yaml_agrees_with_the_file(bags):
    directory, written = bags["zstd"]
    info = yaml.safe_load((directory / "metadata.yaml").read_text())
    info = info["rosbag2_bagfile_information"]
    log_times = [t for messages in written.values() for t, _, _ in messages]
    name = f"{directory.name}_0.mcap"
    assert info["version"] == 9
    assert info["storage_identifier"] == "mcap"
    assert info["message_count"] == COUNT * len(TOPICS)
    assert info["starting_time"]["nanoseconds_since_epoch"] == min(log_times)
    assert info["duration"]["nanoseconds"] == max(log_times) - min(log_times)
    assert info["relative_file_paths"] == [name]
    assert info["files"] == [{"path": name, "starting_time": info["starting_time"],
                              "duration": info["duration"],
                              "message_count": info["message_count"]}]
    assert info["compression_format"] == "" and info["compression_mode"] == ""
    assert info["custom_data"] is None and info["ros_distro"] == "jazzy"
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert set(topics) == set(TOPICS)
    for topic, (kind, _) in TOPICS.items():
        entry = topics[topic]
        assert entry["message_count"] == COUNT
        assert entry["topic_metadata"]["type"] == kind
        assert entry["topic_metadata"]["serialization_format"] == "cdr"
        assert entry["topic_metadata"]["type_description_hash"].startswith("RIHS01_")
        [profile] = entry["topic_metadata"]["offered_qos_profiles"]  # a list in version 9
        assert profile["durability"] == "volatile"
        assert profile["deadline"] == {"sec": 9223372036, "nsec": 854775807}
    # Every key rosbag2 itself wrote (version 7 sample) is there, nested keys too.
    reference = yaml.safe_load((ROSBAG2_BAGS / "cdr_test" / "metadata.yaml").read_text())
    reference = reference["rosbag2_bagfile_information"]
    assert set(reference) <= set(info)
    assert set(reference["topics_with_message_count"][0]["topic_metadata"]) <= \
        set(topics["/odom"]["topic_metadata"])
    assert set(reference["files"][0]) == set(info["files"][0])


def test_type_hash_is_the_installed_one():
    for kind in ("nav_msgs/msg/Odometry", "geometry_msgs/msg/WrenchStamped"):
        package, name = kind.split("/msg/")
        path = msg_definitions.interface_file(kind, ".json")
        assert path.parent == msg_definitions.interface_file(kind, ".msg").parent
        hashes = json.loads(path.read_text())["type_hashes"]
        [expected] = [h["hash_string"] for h in hashes if h["type_name"] == kind]
        assert msg_definitions.type_description_hash(kind) == expected
        assert msg_definitions.type_description_hash(f"{package}/{name}") == expected
    assert msg_definitions.type_description_hash("nav_msgs/msg/Odometry") == (
        "RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0")


def test_odometry_schema_has_every_dependency_once():
    text = msg_definitions.message_definition("nav_msgs/msg/Odometry")
    separator = "=" * 80
    sections = text.split(f"\n{separator}\n")
    assert sections[0] == msg_definitions.interface_file(
        "nav_msgs/msg/Odometry", ".msg").read_text()
    names = [s.splitlines()[0] for s in sections[1:]]
    assert "MSG: std_msgs/Header" in names and "MSG: geometry_msgs/PoseWithCovariance" in names
    assert len(names) == len(set(names))
    assert set(names) >= {"MSG: builtin_interfaces/Time", "MSG: geometry_msgs/Pose",
                          "MSG: geometry_msgs/TwistWithCovariance", "MSG: geometry_msgs/Vector3"}
    header = msg_definitions.interface_file("std_msgs/msg/Header", ".msg").read_text()
    assert f"MSG: std_msgs/Header\n{header}" in text
    assert "float64[36] covariance" in text


def test_unknown_type_is_a_clear_error(tmp_path):
    with pytest.raises(msg_definitions.DefinitionNotFoundError, match="no_such_msgs"):
        msg_definitions.message_definition("no_such_msgs/msg/Thing")
    with BagWriter(tmp_path / "bag") as bag, \
            pytest.raises(msg_definitions.DefinitionNotFoundError):
        bag.add_topic("/thing", "no_such_msgs/msg/Thing")


def test_an_existing_bag_is_never_overwritten(tmp_path):
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("x")
    with pytest.raises(FileExistsError, match="not empty"):
        BagWriter(tmp_path / "full")
    (tmp_path / "empty").mkdir()
    BagWriter(tmp_path / "empty").close()  # an existing empty directory is fine
    assert (tmp_path / "empty" / "metadata.yaml").exists()
    with pytest.raises(ValueError, match="compression"):
        BagWriter(tmp_path / "other", compression="gzip")


def killed_bag(directory: Path, compression: str) -> tuple[Path, int, int]:
    """A bag whose writer 'died' after a flush: the file as it was on disk at that moment.

    Returns (directory, messages flushed, messages written after the flush).
    """
    bag = BagWriter(directory, compression=compression)
    odom = bag.add_topic("/odom", "nav_msgs/msg/Odometry", [qos_profile()])
    for k in range(300):
        bag.write(odom, serialize_message(odometry(START_NS + k * 1_000_000)),
                  START_NS + k * 1_000_000)
        if k % 100 == 99:
            bag.flush()
    for k in range(300, 350):
        bag.write(odom, serialize_message(odometry(START_NS + k * 1_000_000)),
                  START_NS + k * 1_000_000)
    snapshot = bag.path.read_bytes()  # what a SIGKILL would leave (no summary, no yaml)
    bag.close()
    shutil.rmtree(directory)
    directory.mkdir()
    (directory / f"{directory.name}_0.mcap").write_bytes(snapshot + b"\x06\x10\x00")  # torn
    return directory, 300, 50


@pytest.mark.parametrize("compression", ["zstd", "none"])
def test_recover_keeps_everything_up_to_the_last_flush(tmp_path, compression):
    directory, flushed, _ = killed_bag(tmp_path / "killed", compression)
    name = f"{directory.name}_0.mcap"
    report = recover(directory)
    assert report.messages == flushed and report.topics == {"/odom": flushed}
    assert sorted(os.listdir(directory)) == sorted([name, f"{name}.damaged", "metadata.yaml"])
    read = read_with_rosbags(directory)
    stamps = [ns_from_time(m.header.stamp) for _, m in read["/odom"]]
    assert stamps == [START_NS + k * 1_000_000 for k in range(flushed)]
    decoded = read_with_mcap(directory / name)
    assert len(decoded["/odom"]) == flushed
    with open(directory / name, "rb") as stream:
        summary = make_reader(stream).get_summary()
    expected = "" if compression == "none" else compression
    assert {c.compression for c in summary.chunk_indexes} == {expected}
    info = yaml.safe_load((directory / "metadata.yaml").read_text())
    assert info["rosbag2_bagfile_information"]["message_count"] == flushed
    [channel] = summary.channels.values()
    assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
    assert recover(directory).already_complete  # a second run changes nothing


def test_recover_reads_what_rosbag2_wrote(tmp_path):
    """A truncated copy of a bag the real rosbag2 wrote (schemas and QoS as it writes them)."""
    directory = tmp_path / "cdr_test"
    directory.mkdir()
    original = (ROSBAG2_BAGS / "cdr_test" / "cdr_test_0.mcap").read_bytes()
    (directory / "cdr_test_0.mcap").write_bytes(original[:-150])  # summary gone
    report = recover(directory)
    assert report.messages == 7
    read = read_with_rosbags(directory)
    assert len(read["/test_topic"]) == 3 and len(read["/array_topic"]) == 4
    info = yaml.safe_load((directory / "metadata.yaml").read_text())
    profiles = info["rosbag2_bagfile_information"]["topics_with_message_count"][0][
        "topic_metadata"]["offered_qos_profiles"]
    # Version 8 numbers (history 3, reliability 1, durability 1) become version 9 names.
    assert profiles[0]["history"] == "unknown" and profiles[0]["reliability"] == "reliable"
    assert profiles[0]["durability"] == "transient_local" and profiles[0]["depth"] == 3


def run_recover(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mass_control.bag.recover", *args], cwd=REPO,
                          env=child_env(), capture_output=True, text=True, timeout=60,
                          check=False)


def test_recover_command_line(tmp_path):
    directory, flushed, _ = killed_bag(tmp_path / "run", "lz4")
    result = run_recover(str(directory))
    assert result.returncode == 0, result.stderr
    assert f"recovered {flushed} messages" in result.stdout
    missing = run_recover(str(tmp_path / "nope"))
    assert missing.returncode == 2 and "no such directory" in missing.stderr
    (tmp_path / "empty").mkdir()
    empty = run_recover(str(tmp_path / "empty"))
    # Every input recover cannot use exits 2 (docs/bags.md), a directory without a bag too.
    assert empty.returncode == 2 and "nothing to recover" in empty.stderr
    assert "Traceback" not in missing.stderr + empty.stderr


def test_many_chunks_cost_their_records_and_the_summary_indexes_each(tmp_path):
    """A long recording closes a chunk every flush_period: the writer keeps each chunk's index
    record (~170 bytes) instead of mcap's ChunkIndex object (~1.3 kB, 3.9 MB per 10 min in a
    soak), and the summary still indexes every chunk, as a seeking reader uses it."""
    chunks = 3000
    with BagWriter(tmp_path / "long") as bag:
        topic = bag.add_topic("/odom", "nav_msgs/msg/Odometry", [qos_profile(depth=10)])
        data = serialize_message(odometry(0))
        for k in range(200):  # warm-up: first allocations of every kind
            bag.write(topic, data, k)
            bag.flush()
        tracemalloc.start()
        before = tracemalloc.take_snapshot()
        for k in range(200, chunks):
            bag.write(topic, data, k)
            bag.flush()
        growth = sum(stat.size_diff for stat in
                     tracemalloc.take_snapshot().compare_to(before, "filename"))
        tracemalloc.stop()
    # bytes per chunk: 505 with mcap's objects for this one-topic bag (more per topic)
    assert growth / (chunks - 200) < 300, growth / (chunks - 200)
    with open(tmp_path / "long" / "long_0.mcap", "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert len(summary.chunk_indexes) == chunks
        assert [index.message_start_time for index in summary.chunk_indexes] == list(range(chunks))
        assert [message.log_time for _, _, message in reader.iter_messages()] == \
            list(range(chunks))
