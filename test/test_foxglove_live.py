"""The live view as a Foxglove client sees it: ``sil --foxglove`` and ``replay --foxglove``.

A WebSocket client (bench/foxglove_client.py) connects as the Foxglove app does, reads the
server info and the advertised channels, subscribes and decodes the CDR messages from the
advertised ``ros2msg`` schema alone. Every process runs in a session of its own, under a hard
timeout, on a DDS domain of its own (this host only), and is stopped by pid.
"""

import json
import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from ros_harness import REPO, child_env, unique_domain_id

from bench.foxglove_client import FoxgloveClient
from mass_control.bag.msg_definitions import message_definition
from mass_control.bag.reader import BagReader, read_messages
from mass_control.bag.writer import BagWriter, qos_profile
from mass_control.messages.cdr import OdometryEncoder
from mass_control.messages.convert import ns_from_time
from mass_control.scenario import load_scenario
from mass_control.simulate import simulate_law
from mass_sim.measurement import OdometrySample

LAYOUT = REPO / "config" / "foxglove" / "mass_control.json"
MAX_RATE_HZ = 100.0  # the foxglove node's default max_rate_hz
LAYOUT_TOPICS = {"/viz/markers", "/viz/track", "/viz/reference_path", "/viz/tracking_error",
                 "/wrench", "/controller/gains/k1", "/controller/gains/k2",
                 "/controller/sliding_surface", "/diagnostics"}


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def layout_topics() -> set[str]:
    """Every topic the layout names: 3D panel topics, plot message paths, diagnostics."""
    found: set[str] = set()

    def walk(node: object) -> None:
        if isinstance(node, list):
            for item in node:
                walk(item)
        elif isinstance(node, dict):
            for key, value in node.items():
                if key == "topics":
                    found.update(value)
                elif key == "value" and isinstance(value, str):
                    found.add(value.split(".", 1)[0])  # "/topic.field.x": ROS names hold no dot
                elif key == "topicToRender":
                    found.add(value)
                else:
                    walk(value)

    walk(json.loads(LAYOUT.read_text()))
    return found


def stop_session(process: subprocess.Popen) -> None:
    """SIGINT to the process's session (group), then SIGKILL if it lingers."""
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGINT)
        try:
            process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=10)


def test_the_layout_names_the_runs_topics():
    assert layout_topics() == LAYOUT_TOPICS


def test_sil_foxglove_streams_the_run_at_a_viewer_rate_and_changes_nothing(tmp_path):
    """20 s of AST-TDE in lockstep, a client subscribed to the 1 kHz odometry (the server
    starts a few seconds into the run, after the plant; 20 s leave the 2 s window room)."""
    port, out, duration = free_port(), tmp_path / "run", 20.0
    process = subprocess.Popen(
        [sys.executable, "-m", "mass_control.sil", "--laws", "ast_tde", "--duration",
         str(duration), "--out", str(out), "--json", "--foxglove", str(port)],
        cwd=REPO, env=child_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        stdin=subprocess.DEVNULL, start_new_session=True)
    client = None
    try:
        client = FoxgloveClient(port, timeout_s=150.0)
        assert client.pump_until(lambda: {"/odom", "/viz/markers"} <= client.topics(), 60.0)
        odom, markers = client.subscribe("/odom"), client.subscribe("/viz/markers")
        assert client.pump_until(lambda: client.received.get(odom), 30.0)
        start = len(client.received[odom])
        client.pump(2.0)
        window = client.received[odom][start:]
        client.pump_until(lambda: client.closed, 200.0)  # the server stops with the run
        stdout, stderr = process.communicate(timeout=200)
    finally:
        if client is not None:
            client.close()
        stop_session(process)
    assert process.returncode == 0, stderr[-3000:]

    # The server spoke the protocol: its info, the Foxglove SDK's name for the subprotocol.
    assert client.server_info["name"] == "mass_control"
    assert client.connection.subprotocol == "foxglove.sdk.v1"
    channel = client.channel("/odom")
    assert (channel["encoding"], channel["schemaEncoding"], channel["schemaName"]) == (
        "cdr", "ros2msg", "nav_msgs/msg/Odometry")
    assert channel["schema"] == message_definition("nav_msgs/msg/Odometry")

    # At least 100 odometry messages in 2 s, decoded with the advertised schema...
    decode = client.decoder("/odom")
    messages = [decode(data) for _, _, data in window]
    assert len(messages) >= 100
    assert {(m.header.frame_id, m.child_frame_id) for m in messages} == {
        ("world_ned", "base_link_frd")}
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in messages]
    assert stamps == sorted(stamps) and stamps[0] >= 0 and stamps[-1] <= duration * 1e9
    # ... at the viewer's rate, not the plant's: the plant published one per ms of the stamps
    # spanned (lockstep runs >= 300 steps per wall second, or sil fails it), the server sent
    # at most max_rate_hz a second (2 s, 1 s margin for the client's own scheduling, burst 5),
    # and each within a second of its arrival at the server: nothing queued behind.
    published = (stamps[-1] - stamps[0]) / 1e6 + 1
    assert len(messages) <= MAX_RATE_HZ * 3.0 + 5 and len(messages) < 0.5 * published
    assert max(received - logged for received, logged, _ in window) < 1e9

    assert client.received.get(markers), "no /viz/markers reached the client"
    marker_array = client.decoder("/viz/markers")(client.received[markers][-1][2])
    assert {m.ns for m in marker_array.markers} >= {"hull", "wrench"}
    assert {m.header.frame_id for m in marker_array.markers} == {"world_ned"}

    # Every topic the layout names was recorded and served live; the static transform too.
    with BagReader(out / "ast_tde") as bag:
        recorded = set(bag.topics)
    assert recorded >= LAYOUT_TOPICS
    assert LAYOUT_TOPICS | {"/tf_static", "/odom"} <= client.topics()

    # The loop did not notice the viewer: every sample answered in its own step (lockstep's
    # closure figure), and every recorded sample is the offline run's state at that step
    # (doubles carried exactly, docs/bags.md: 1e-9). A recorder starved of CPU by other jobs
    # can lose a few samples (publisher depth 10; its summary counts them): that is the
    # recorder's limit, not the loop's, so the check is per recorded sample.
    plant = [status for _, _, _, array in read_messages(out / "ast_tde", ["/diagnostics"])
             for status in array.status if status.name == "mass_control: plant"]
    values = {kv.key: kv.value for kv in plant[-1].values}
    assert float(values["same_step_fraction"]) == 1.0 and values["lockstep_timeouts"] == "0"
    assert values["steps"] == "20000"
    [run] = json.loads(stdout)["runs"]
    assert run["bounded"] and run["steps"] >= 0.999 * 20000
    offline = simulate_law(load_scenario("paper"), "ast_tde", duration_s=duration).series
    recorded = {ns_from_time(m.header.stamp): (m.pose.pose.position.x, m.pose.pose.position.y)
                for _, _, _, m in read_messages(out / "ast_tde", ["/odom"])}
    steps = np.array(sorted(recorded)) // 1_000_000
    assert len(steps) >= 0.999 * 20000 and steps[-1] == 19999
    positions = np.array([recorded[stamp] for stamp in sorted(recorded)])
    np.testing.assert_allclose(positions, offline.eta[steps, :2], rtol=1e-9, atol=1e-12)


def _odometry_bag(path: Path) -> None:
    """2 s of 1 kHz odometry on a circle of 20 m, as the plant would publish it."""
    writer = BagWriter(path)
    channel = writer.add_topic("/odom", "nav_msgs/msg/Odometry", [qos_profile(depth=10)])
    encoder = OdometryEncoder("world_ned", "base_link_frd")
    for k in range(2000):
        stamp_ns = k * 1_000_000
        sample = OdometrySample(20.0 + 0.001 * k, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0)
        writer.write(channel, encoder.encode(stamp_ns, sample), 10**18 + stamp_ns)
    writer.close()


def _children(pid: int) -> list[int]:
    """Pids whose parent is ``pid`` (from /proc)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(entry.name))
    return found


def test_replay_foxglove_serves_the_bag_and_stops_its_viewers(tmp_path):
    bag, port = tmp_path / "bag", free_port()
    _odometry_bag(bag)
    env = {**child_env(), "ROS_DOMAIN_ID": str(unique_domain_id())}
    process = subprocess.Popen(
        [sys.executable, "-m", "mass_control.nodes.replay", str(bag), "--loop", "--quiet",
         "--foxglove", str(port)], cwd=REPO, env=env, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL, start_new_session=True)
    client = None
    try:
        client = FoxgloveClient(port, timeout_s=60.0)
        assert client.pump_until(lambda: {"/odom", "/viz/markers"} <= client.topics(), 30.0)
        odom, markers = client.subscribe("/odom"), client.subscribe("/viz/markers")
        assert client.pump_until(lambda: len(client.received.get(odom, [])) >= 20
                                 and client.received.get(markers), 30.0)
        viewers = _children(process.pid)
        assert len(viewers) == 2  # viz and foxglove
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=60)
    finally:
        if client is not None:
            client.close()
        stop_session(process)
    assert process.returncode == 130, stderr[-2000:]
    for pid in viewers:  # stopped by the replay itself, before it exited
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
    positions = [client.decoder("/odom")(data).pose.pose.position.x
                 for _, _, data in client.received[odom]]
    assert all(20.0 <= x <= 22.0 for x in positions)
    hull = next(m for m in client.decoder("/viz/markers")(client.received[markers][-1][2]).markers
                if m.ns == "hull")
    assert 20.0 - 1.0 < hull.points[0].x < 22.0 + 1.0  # the bow, within a hull length


@pytest.mark.parametrize("port, reason", [(70000, "a TCP port is 1..65535"),
                                          (None, "cannot listen there")])
def test_sil_refuses_a_port_it_cannot_serve_on(tmp_path, port, reason):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = port or taken.getsockname()[1]
        result = subprocess.run([sys.executable, "-m", "mass_control.sil", "--foxglove",
                                 str(port), "--out", str(tmp_path / "x")], cwd=REPO,
                                env=child_env(), capture_output=True, text=True, timeout=60,
                                stdin=subprocess.DEVNULL, check=False)
    assert result.returncode == 2
    assert result.stderr.startswith(f"sil: error: --foxglove {port}: {reason}")
    assert len(result.stderr.strip().splitlines()) == 1 and not (tmp_path / "x").exists()


def test_the_foxglove_node_refuses_a_taken_port_in_one_line():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        result = subprocess.run([sys.executable, "-m", "mass_control.nodes.foxglove",
                                 "--ros-args", "-p", f"port:={port}"], cwd=REPO,
                                env=child_env(unique_domain_id()), capture_output=True,
                                text=True, timeout=60, stdin=subprocess.DEVNULL, check=False)
    assert result.returncode == 2, result.stderr
    assert "Address already in use" in result.stderr and "Traceback" not in result.stderr
