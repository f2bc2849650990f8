"""``evaluate`` and the bag reader on bags written here from offline runs, and on the two bags
written by the real rosbag2. Pure: no DDS, no node processes.

The synthetic bags carry what a lockstep SIL run records: odometry, wrench, debug vectors and
the true disturbance stamped k * 1 ms, reference horizons every 100 ms (3 s ahead, points
every 100 ms, as the reference node publishes them) and a controller /diagnostics status.
"""

from __future__ import annotations

import dataclasses
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mcap.writer import Writer as McapWriter
from mcap_ros2.writer import Writer as McapRos2Writer
from rclpy.serialization import serialize_message
from ros_harness import ROSBAG2_BAGS
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
from test_msgs.msg import BasicTypes

from mass_control import evaluate
from mass_control.analysis.metrics import METRIC_KEYS
from mass_control.analysis.summary import comparison_document
from mass_control.bag.reader import BagError, BagReader, read_messages
from mass_control.laws import LAW_NAMES
from mass_control.messages.convert import trajectory_message
from mass_control.offline.closed_loop import ClosedLoopRun
from mass_control.reference.horizon import horizon_points
from mass_control.scenario import load_scenario
from mass_control.simulate import simulate_law
from mass_sim.measurement import body_wrench_from_command, odometry_from_state

REPO = Path(__file__).resolve().parents[1]
TS = get_typestore(Stores.ROS2_JAZZY)
T = TS.types
DURATION_S = 5.0
DT_NS = 1_000_000
HORIZON_EVERY_NS = 100_000_000
SPACING_NS = 100_000_000
HORIZON_POINTS = 32  # horizon 3 s / spacing 0.1 s + 2, as the reference node
RUN_KEYS = {"law", "bounded", "diverged_at_s", "divergence_reason", "steps", "wall_s",
            "measured_on", *METRIC_KEYS}

ODOM, WRENCH, VECTOR3 = ("nav_msgs/msg/Odometry", "geometry_msgs/msg/WrenchStamped",
                         "geometry_msgs/msg/Vector3Stamped")
TRAJECTORY = "trajectory_msgs/msg/MultiDOFJointTrajectory"
DIAGNOSTICS = "diagnostic_msgs/msg/DiagnosticArray"


# --- messages as the nodes publish them --------------------------------------------------


def _header(stamp_ns: int, frame_id: str) -> object:
    stamp = T["builtin_interfaces/msg/Time"](sec=stamp_ns // 1_000_000_000,
                                             nanosec=stamp_ns % 1_000_000_000)
    return T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame_id)


def _v3(values: tuple[float, float, float]) -> object:
    return T["geometry_msgs/msg/Vector3"](x=float(values[0]), y=float(values[1]),
                                          z=float(values[2]))


def odometry_message(stamp_ns: int, state: tuple) -> object:
    """nav_msgs/Odometry of a plant state (earth pose, body twist), as the plant sends it."""
    sample = odometry_from_state(state)
    g = "geometry_msgs/msg/"
    pose = T[g + "Pose"](position=T[g + "Point"](x=sample.x, y=sample.y, z=0.0),
                         orientation=T[g + "Quaternion"](x=sample.qx, y=sample.qy,
                                                         z=sample.qz, w=sample.qw))
    twist = T[g + "Twist"](linear=_v3((sample.u, sample.v, 0.0)),
                           angular=_v3((0.0, 0.0, sample.r)))
    return T["nav_msgs/msg/Odometry"](
        header=_header(stamp_ns, "world_ned"), child_frame_id="base_link_frd",
        pose=T[g + "PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
        twist=T[g + "TwistWithCovariance"](twist=twist, covariance=np.zeros(36)))


def wrench_message(stamp_ns: int, frame_id: str, vector: tuple[float, float, float]) -> object:
    """geometry_msgs/WrenchStamped with (force.x, force.y, torque.z) = ``vector``."""
    wrench = T["geometry_msgs/msg/Wrench"](force=_v3((vector[0], vector[1], 0.0)),
                                           torque=_v3((0.0, 0.0, vector[2])))
    return T[WRENCH](header=_header(stamp_ns, frame_id), wrench=wrench)


def vector_message(stamp_ns: int, vector: tuple[float, float, float]) -> object:
    return T[VECTOR3](header=_header(stamp_ns, "world_ned"), vector=_v3(vector))


def diagnostics_message(stamp_ns: int, law: str) -> object:
    pairs = [T["diagnostic_msgs/msg/KeyValue"](key=key, value=value)
             for key, value in (("law", law), ("active", "True"))]
    status = T["diagnostic_msgs/msg/DiagnosticStatus"](
        level=b"\x00"[0], name="mass_control: controller", message="active",
        hardware_id="controller", values=pairs)
    return T[DIAGNOSTICS](header=_header(stamp_ns, ""), status=[status])


def reference_raw(trajectory: object, now_ns: int) -> bytes:
    """The horizon the reference node publishes at ``now_ns``, serialized (via rosbags, so the
    bytes are exactly the CDR of the message)."""
    first_ns = max(0, (now_ns // SPACING_NS - 1) * SPACING_NS)
    points = horizon_points(trajectory, first_ns, SPACING_NS, HORIZON_POINTS)
    message = trajectory_message(points, "world_ned", "base_link_frd")
    return bytes(TS.serialize_cdr(TS.deserialize_cdr(serialize_message(message), TRAJECTORY),
                                  TRAJECTORY))


def recorded_messages(run: ClosedLoopRun, trajectory: object, law: str | None = "auto",
                      with_reference: bool = True) -> list[tuple[str, str, int, bytes]]:
    """(topic, type, log time [ns], CDR) of a SIL recording of ``run``, in log-time order.

    Log time = stamp; ``law``: the /diagnostics law value ("auto": the run's; None: none).
    """
    series = run.series
    state = np.column_stack((series.eta, series.eta_dot))
    out: list[tuple[str, str, int, bytes]] = []

    def add(topic: str, msgtype: str, time_ns: int, message: object) -> None:
        out.append((topic, msgtype, time_ns, bytes(TS.serialize_cdr(message, msgtype))))

    for k in range(len(series)):
        stamp_ns = k * DT_NS
        if with_reference and stamp_ns % HORIZON_EVERY_NS == 0:
            out.append(("/reference", TRAJECTORY, stamp_ns, reference_raw(trajectory, stamp_ns)))
        if law is not None and stamp_ns % 1_000_000_000 == 0:
            add("/diagnostics", DIAGNOSTICS, stamp_ns,
                diagnostics_message(stamp_ns, run.law if law == "auto" else law))
        psi = series.eta[k, 2]
        add("/odom", ODOM, stamp_ns, odometry_message(stamp_ns, tuple(state[k])))
        add("/plant/disturbance", WRENCH, stamp_ns,
            wrench_message(stamp_ns, "world_ned", tuple(series.disturbance_earth[k])))
        add("/wrench", WRENCH, stamp_ns, wrench_message(
            stamp_ns, "base_link_frd", body_wrench_from_command(psi, tuple(series.u_earth[k]))))
        add("/controller/sliding_surface", VECTOR3, stamp_ns,
            vector_message(stamp_ns, tuple(series.sliding_surface[k])))
        add("/controller/gains/k1", VECTOR3, stamp_ns, vector_message(stamp_ns,
                                                                      tuple(series.k1[k])))
        add("/controller/gains/k2", VECTOR3, stamp_ns, vector_message(stamp_ns,
                                                                      tuple(series.k2[k])))
        if series.tde_estimate is not None:
            add("/controller/tde_estimate", VECTOR3, stamp_ns,
                vector_message(stamp_ns, tuple(series.tde_estimate[k])))
    return out


def write_rosbag2(path: Path, messages: list[tuple[str, str, int, bytes]],
                  custom: dict[str, str] | None = None) -> Path:
    """A rosbag2 directory (version 9, MCAP storage) as rosbag2 writes it."""
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        for key, value in (custom or {}).items():
            writer.set_custom_data(key, value)
        connections = {}
        for topic, msgtype, time_ns, raw in messages:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=TS)
            writer.write(connections[topic], time_ns, raw)
    return path


def _plain(value: object) -> object:
    """A rosbags message as nested dicts and lists (what mcap_ros2's encoder accepts)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, list):
        return [_plain(item) for item in value]
    if dataclasses.is_dataclass(value):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    return value


def write_bare_mcap(path: Path, messages: list[tuple[str, str, int, bytes]]) -> Path:
    """A bare .mcap written by ``mcap_ros2.writer`` (zstd chunks, ros2msg schemas)."""
    schemas = {}
    with path.open("wb") as stream:
        writer = McapRos2Writer(stream)
        for topic, msgtype, time_ns, raw in messages:
            if msgtype not in schemas:
                schemas[msgtype] = writer.register_msgdef(
                    msgtype, TS.generate_msgdef(msgtype, ros_version=2)[0])
            writer.write_message(topic, schemas[msgtype], _plain(TS.deserialize_cdr(raw, msgtype)),
                                 log_time=time_ns, publish_time=time_ns)
        writer.finish()
    return path


# --- fixtures --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def paper():
    return load_scenario("paper")


@pytest.fixture(scope="module")
def offline_runs(paper):
    """simulate_law of each law for 5 s of preset paper."""
    return {law: simulate_law(paper, law, duration_s=DURATION_S) for law in LAW_NAMES}


@pytest.fixture(scope="module")
def recordings(offline_runs, paper):
    return {law: recorded_messages(run, paper.trajectory) for law, run in offline_runs.items()}


@pytest.fixture(scope="module")
def bags(recordings, tmp_path_factory):
    """One rosbag2 directory per law, named run_<law> (the law comes from /diagnostics)."""
    root = tmp_path_factory.mktemp("bags")
    return {law: write_rosbag2(root / f"run_{law}", messages, {"preset": "paper"})
            for law, messages in recordings.items()}


@pytest.fixture(scope="module")
def bare_mcap(recordings, tmp_path_factory):
    """The AST-TDE recording as a bare .mcap from mcap_ros2, no /diagnostics."""
    messages = [m for m in recordings["ast_tde"] if m[0] != "/diagnostics"]
    return write_bare_mcap(tmp_path_factory.mktemp("bare") / "ast_tde.mcap", messages)


def _run_cli(capsys, *args: str) -> tuple[int, str, str]:
    code = evaluate.main([str(arg) for arg in args])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _assert_close(ours: object, theirs: object, where: str) -> None:
    if theirs is None or ours is None:
        assert ours is theirs, f"{where}: {ours} != {theirs}"
    elif isinstance(theirs, float) and math.isnan(theirs):
        assert isinstance(ours, float) and math.isnan(ours), f"{where}: {ours} != NaN"
    else:
        assert math.isclose(ours, theirs, rel_tol=1e-9, abs_tol=1e-12), (
            f"{where}: bag {ours!r} != simulate {theirs!r}")


def _assert_metrics_equal(bag_run: dict, offline_run: dict) -> None:
    for key in METRIC_KEYS:
        assert set(bag_run[key]) == set(offline_run[key]), key
        for axis, value in offline_run[key].items():
            _assert_close(bag_run[key][axis], value, f"{offline_run['law']} {key}.{axis}")


def _one_error_line(err: str, *fragments: str) -> None:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("evaluate: error: "), err
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in lines[0], f"{fragment!r} not in {lines[0]!r}"


# --- evaluate equals simulate ----------------------------------------------------------


@pytest.mark.parametrize("law", LAW_NAMES)
def test_bag_metrics_equal_the_offline_run(law, bags, offline_runs, capsys):
    code, out, err = _run_cli(capsys, bags[law], "--json")
    assert code == 0, err
    document = json.loads(out)
    offline = comparison_document("paper", DURATION_S, 0.001, [offline_runs[law]])
    assert (document["preset"], document["duration_s"], document["dt_s"]) == ("paper", 5.0, 0.001)
    [bag_run], [offline_run] = document["runs"], offline["runs"]
    assert bag_run["law"] == law  # from /diagnostics: the directory is run_<law>
    assert bag_run["bounded"] is True and bag_run["diverged_at_s"] is None
    assert bag_run["steps"] == offline_run["steps"] == 5000
    _assert_metrics_equal(bag_run, offline_run)


def test_metrics_after_10_s_equal_the_offline_run(paper, tmp_path, capsys):
    """12 s of CST: RMS and max |e| after 10 s and settling are numbers, not NaN/None.

    Equal within 1e-9 relative or 1e-12 absolute: CST's max |e_x| after 10 s is ~5e-8 m, so
    the 1e-14 m round-off of the interpolated reference is ~1e-7 of it."""
    run = simulate_law(paper, "cst", duration_s=12.0)
    bag = write_rosbag2(tmp_path / "cst", recorded_messages(run, paper.trajectory))
    code, out, err = _run_cli(capsys, bag, "--json")
    assert code == 0, err
    [bag_run] = json.loads(out)["runs"]
    [offline_run] = comparison_document("paper", 12.0, 0.001, [run])["runs"]
    assert all(math.isfinite(value) for value in offline_run["rms_error_after_10s"].values())
    _assert_metrics_equal(bag_run, offline_run)


def test_series_from_the_bag_is_the_offline_series(bags, offline_runs):
    run = evaluate.read_bag_run(bags["ast_tde"])
    offline = offline_runs["ast_tde"].series
    np.testing.assert_array_equal(run.series.t_s, offline.t_s)
    for name in ("eta", "eta_dot", "eta_d", "eta_d_dot", "u_earth"):
        np.testing.assert_allclose(getattr(run.series, name), getattr(offline, name),
                                   rtol=1e-12, atol=1e-9, err_msg=name)
    for name in ("sliding_surface", "k1", "k2", "tde_estimate", "disturbance_earth"):
        np.testing.assert_array_equal(getattr(run.series, name), getattr(offline, name),
                                      err_msg=name)
    assert run.series.perturbation_true is None
    cst = evaluate.read_bag_run(bags["cst"])
    assert cst.series.tde_estimate is None  # CST publishes no TDE estimate


def test_bare_mcap_from_mcap_ros2_gives_the_same_metrics(bare_mcap, offline_runs, capsys):
    code, out, err = _run_cli(capsys, bare_mcap, "--json")
    assert code == 0, err
    document = json.loads(out)
    assert document["preset"] == "bag"  # a bare file has no metadata.yaml custom_data
    [bag_run] = document["runs"]
    assert bag_run["law"] == "ast_tde"  # no /diagnostics: the file's name
    offline = comparison_document("paper", DURATION_S, 0.001, [offline_runs["ast_tde"]])
    _assert_metrics_equal(bag_run, offline["runs"][0])


def test_json_output_is_exactly_one_object_with_the_schema(bags):
    result = subprocess.run(
        [sys.executable, "-m", "mass_control.evaluate", *(str(bags[law]) for law in LAW_NAMES),
         "--json"], cwd=REPO, capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 0, result.stderr
    document = json.loads(result.stdout)  # fails on any extra output
    assert set(document) == {"preset", "duration_s", "dt_s", "sea_state", "seed", "runs"}
    # From bags alone the scenario's sea is not known (docs/metrics.md).
    assert document["sea_state"] is None and document["seed"] is None
    assert [run["law"] for run in document["runs"]] == list(LAW_NAMES)
    for run in document["runs"]:
        assert set(run) == RUN_KEYS
        assert set(run["effort_eq32"]) == {"x", "y", "psi"}
        assert set(run["effort_eq32_body"]) == {"surge", "sway", "yaw"}


def test_table_output_names_every_law(bags, capsys):
    code, out, err = _run_cli(capsys, *(bags[law] for law in LAW_NAMES))
    assert code == 0, err
    assert "preset paper: 5 s at dt = 1 ms" in out
    for law in LAW_NAMES:
        assert law in out


def test_out_writes_figures_report_md_and_self_contained_html(bags, tmp_path, capsys):
    out_dir = tmp_path / "report"
    code, _, err = _run_cli(capsys, *(bags[law] for law in LAW_NAMES), "--out", out_dir)
    assert code == 0, err
    names = {path.name for path in out_dir.iterdir()}
    assert {"report.md", "report.html", "summary.json", "comparison.png",
            "cst_tracking.png", "cst_commands.png", "ast_tde_gains.png",
            "st_tde_tde.png", "ast_tde_tde.png"} <= names
    assert "cst_tde.png" not in names
    markdown = (out_dir / "report.md").read_text()
    assert "## Eq. 32 in the body frame" in markdown and "## Eq. 32 in the earth frame" in markdown
    for paper_value in ("125.8380", "53.0196", "4.9560"):  # Table 2: CST, ST-TDE, AST-TDE
        assert paper_value in markdown
    images = markdown.count("![")
    assert images >= 9
    page = (out_dir / "report.html").read_text()
    assert page.count('src="data:image/png;base64,') == images
    assert "<table>" in page and ".png)" not in page
    assert 'src="' not in page.replace('src="data:image/png;base64,', "")


def test_divergence_is_detected_from_the_recording(recordings, paper, tmp_path, capsys):
    run = simulate_law(paper, "cst", duration_s=1.0)
    messages = recorded_messages(run, paper.trajectory)
    # The wrench of sample 500 is huge: the run is out of bounds from t = 0.5 s.
    index = next(i for i, m in enumerate(messages)
                 if m[0] == "/wrench" and m[2] == 500 * DT_NS)
    messages[index] = ("/wrench", WRENCH, 500 * DT_NS, bytes(TS.serialize_cdr(
        wrench_message(500 * DT_NS, "base_link_frd", (2.0e6, 0.0, 0.0)), WRENCH)))
    bag = write_rosbag2(tmp_path / "diverged", messages)
    code, out, err = _run_cli(capsys, bag, "--json", "--out", tmp_path / "report")
    assert code == 0, err
    [entry] = json.loads(out)["runs"]
    assert entry["bounded"] is False and entry["diverged_at_s"] == 0.5
    assert "command" in entry["divergence_reason"]
    assert entry["effort_eq32"] == {"x": None, "y": None, "psi": None}
    assert "diverged at t = 0.500 s" in (tmp_path / "report" / "report.md").read_text()


# --- bad input -------------------------------------------------------------------------


def test_missing_path_is_a_one_line_error(tmp_path, capsys):
    code, out, err = _run_cli(capsys, tmp_path / "nope", "--json")
    assert code != 0 and out == ""
    _one_error_line(err, "nope", "no such file or directory")


def test_empty_directory_is_a_one_line_error(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    code, _, err = _run_cli(capsys, tmp_path / "empty")
    assert code != 0
    _one_error_line(err, "empty directory")


def test_truncated_mcap_names_the_problem_and_the_recovery(bare_mcap, tmp_path):
    data = bare_mcap.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    result = subprocess.run([sys.executable, "-m", "mass_control.evaluate", str(cut)], cwd=REPO,
                            capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode != 0 and result.stdout == ""
    _one_error_line(result.stderr, "truncated", "python -m mass_control.bag.recover")


def test_truncated_rosbag2_directory_names_its_directory(bags, tmp_path, capsys):
    bag = shutil.copytree(bags["cst"], tmp_path / "cst")
    [storage] = bag.glob("*.mcap")
    data = storage.read_bytes()
    storage.write_bytes(data[: len(data) // 2])
    code, _, err = _run_cli(capsys, bag)
    assert code != 0
    _one_error_line(err, "truncated", f"python -m mass_control.bag.recover {bag}")


def test_corrupt_file_is_a_one_line_error(tmp_path, capsys):
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"this is no MCAP file at all" * 10)
    code, _, err = _run_cli(capsys, junk)
    assert code != 0
    _one_error_line(err, "corrupt")


def test_odom_of_the_wrong_type_is_named(tmp_path, capsys):
    string = T["std_msgs/msg/String"](data="not odometry")
    messages = [("/odom", "std_msgs/msg/String", 0,
                 bytes(TS.serialize_cdr(string, "std_msgs/msg/String"))),
                ("/wrench", WRENCH, 0, bytes(TS.serialize_cdr(
                    wrench_message(0, "base_link_frd", (0.0, 0.0, 0.0)), WRENCH)))]
    bag = write_rosbag2(tmp_path / "wrong", messages)
    code, _, err = _run_cli(capsys, bag)
    assert code != 0
    _one_error_line(err, "wrong topic type", "'/odom' is std_msgs/msg/String",
                    "nav_msgs/msg/Odometry")


def test_bag_without_reference_exits_1_naming_it(paper, tmp_path, capsys):
    run = simulate_law(paper, "cst", duration_s=0.05)
    bag = write_rosbag2(tmp_path / "noref",
                        recorded_messages(run, paper.trajectory, with_reference=False))
    code, _, err = _run_cli(capsys, bag)
    assert code == 1
    _one_error_line(err, "missing required topic(s): reference")


def test_bag_without_odom_and_wrench_lists_both(tmp_path, capsys):
    bag = write_rosbag2(tmp_path / "nothing", [("/reference", TRAJECTORY, 0,
                                                reference_raw(load_scenario("paper").trajectory,
                                                              0))])
    code, _, err = _run_cli(capsys, bag)
    assert code == 1
    _one_error_line(err, "missing required topic(s): odom, wrench")


# --- the reader ------------------------------------------------------------------------


def test_reads_every_message_of_the_rosbag2_talker_mcap():
    messages = list(read_messages(ROSBAG2_BAGS / "talker.mcap"))
    by_topic: dict[str, list] = {}
    for message in messages:
        by_topic.setdefault(message.topic, []).append(message)
    assert {topic: {m.msgtype for m in items} for topic, items in by_topic.items()} == {
        "/topic": {"std_msgs/msg/String"}, "/rosout": {"rcl_interfaces/msg/Log"}}
    assert [m.message.data for m in by_topic["/topic"]] == [f"Hello, world! {i}"
                                                            for i in range(10)]
    assert len(by_topic["/rosout"]) == 10
    assert all(isinstance(m.message.msg, str) for m in by_topic["/rosout"])
    times = [m.log_time_ns for m in messages]
    assert times == sorted(times)


def test_reads_every_message_of_the_rosbag2_cdr_test_bag():
    with BagReader(ROSBAG2_BAGS / "cdr_test") as bag:
        assert bag.unknown_types == {}
        counts = {name: summary.count for name, summary in bag.topics.items()}
        messages = list(bag.messages())
    assert counts == {"/test_topic": 3, "/array_topic": 4}
    types = {m.topic: m.msgtype for m in messages}
    assert types == {"/test_topic": "test_msgs/msg/BasicTypes",
                     "/array_topic": "test_msgs/msg/Arrays"}
    assert len(messages) == 7
    basic = next(m.message for m in messages if m.topic == "/test_topic")
    assert hasattr(basic, "float64_value") and hasattr(basic, "int64_value")
    arrays = next(m.message for m in messages if m.topic == "/array_topic")
    assert list(arrays.bool_values) == [True, False, True]


def test_topics_are_matched_with_or_without_the_leading_slash():
    with BagReader(ROSBAG2_BAGS / "talker.mcap") as bag:
        assert bag.find_topic("topic").name == "/topic"
        assert bag.find_topic("/topic").name == "/topic"
        assert len(list(bag.messages(["topic"]))) == 10
        assert list(bag.messages(["absent"])) == []


def test_directory_without_metadata_reads_its_mcap_with_a_recovery_note(tmp_path):
    copy = tmp_path / "cdr_test"
    copy.mkdir()
    shutil.copy(ROSBAG2_BAGS / "cdr_test" / "cdr_test_0.mcap", copy)
    with BagReader(copy) as bag:
        assert len(list(bag.messages())) == 7
        assert any("metadata.yaml" in note and "mass_control.bag.recover" in note
                   for note in bag.notes)


def test_directory_without_metadata_or_mcap_is_named(tmp_path):
    (tmp_path / "notes.txt").write_text("hello")
    with pytest.raises(BagError, match=r"neither metadata\.yaml nor an \.mcap"):
        BagReader(tmp_path)


def _raw_mcap(path: Path, channels: list[tuple[str, str, bytes, bytes]]) -> Path:
    """An MCAP with one message per (topic, schema name, schema text, CDR payload)."""
    with path.open("wb") as stream:
        writer = McapWriter(stream)
        writer.start(profile="ros2", library="test")
        for index, (topic, name, schema_text, payload) in enumerate(channels):
            schema = writer.register_schema(name=name, encoding="ros2msg", data=schema_text)
            channel = writer.register_channel(topic=topic, message_encoding="cdr",
                                              schema_id=schema)
            writer.add_message(channel_id=channel, log_time=index, publish_time=index,
                               data=payload)
        writer.finish()
    return path


def test_types_embedded_installed_or_unknown(tmp_path):
    """Embedded definitions decode types no store knows; a type without a definition comes
    from the installed share/<pkg>/msg; one nobody knows is reported by name."""
    custom = b"\x00\x01\x00\x00" + np.float64(2.5).tobytes() + b"\x03\x00\x00\x00ab\x00"
    basic = bytes(serialize_message(BasicTypes(int32_value=7)))
    chatter = bytes(TS.serialize_cdr(T["std_msgs/msg/String"](data="hi"),
                                     "std_msgs/msg/String"))
    bag = _raw_mcap(tmp_path / "types.mcap", [
        ("/custom", "custom_msgs/msg/Thing", b"float64 value\nstring name\n", custom),
        ("/basic", "test_msgs/msg/BasicTypes", b"", basic),
        ("/ghost", "ghost_msgs/msg/Ghost", b"", b"\x00\x01\x00\x00"),
        ("/chatter", "std_msgs/msg/String", b"", chatter),
    ])
    with BagReader(bag) as reader:
        assert set(reader.unknown_types) == {"ghost_msgs/msg/Ghost"}
        [thing] = list(reader.messages(["custom"]))
        assert (thing.message.value, thing.message.name) == (2.5, "ab")
        [basic_message] = list(reader.messages(["basic"]))
        assert basic_message.message.int32_value == 7
        [chatter_message] = list(reader.messages(["chatter"]))
        assert chatter_message.message.data == "hi"
        with pytest.raises(BagError, match="ghost_msgs/msg/Ghost"):
            list(reader.messages(["ghost"]))
        with pytest.raises(BagError, match="'/ghost' has message type 'ghost_msgs/msg/Ghost'"):
            list(reader.messages())

