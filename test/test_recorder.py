"""The ``recorder`` executable over DDS: complete bags on SIGINT/SIGTERM, recoverable on SIGKILL.

Each run uses the installed executables (colcon install), the test's own ROS domain, and
hard timeouts; the ``nodes`` fixture stops every process by PID. Bags are checked with two
independent readers: rosbags' AnyReader and mcap + mcap_ros2.
"""

import json
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from nav_msgs.msg import Odometry
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros_harness import REPO, TopicRecorder, child_env, output, run_installed
from test_bag_writer import read_with_mcap, read_with_rosbags

from mass_control.messages.convert import ns_from_time

KEEP_ALL = QoSProfile(depth=20000, reliability=ReliabilityPolicy.RELIABLE)
STEP_NS = 1_000_000


def wait_until(condition, timeout: float, what: str) -> None:
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.05)


def summary_line(log: str) -> dict:
    lines = [line for line in log.splitlines() if "summary {" in line]
    assert len(lines) == 1, log
    return json.loads(lines[0].split("summary ", 1)[1])


def stop_with(nodes, label: str, signum: int, timeout: float = 30) -> int:
    """Send ``signum`` to one process and wait for its exit code."""
    proc = nodes.procs[label]
    proc.send_signal(signum)
    try:
        return proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise AssertionError(f"{label} ignored signal {signum}:\n{nodes.log(label)}") from None


def odom_stamps(bag: Path) -> list[int]:
    """Odometry stamps [ns] via both readers (they must agree)."""
    by_rosbags = read_with_rosbags(bag)
    by_mcap = read_with_mcap(bag / f"{bag.name}_0.mcap")
    by_mcap.pop("_connections", None)
    connections = by_rosbags.pop("_connections")
    assert set(by_rosbags) == set(by_mcap)
    for topic, messages in by_rosbags.items():
        assert len(messages) == len(by_mcap[topic]) == connections[topic].msgcount, topic
    stamps = [ns_from_time(m.header.stamp) for _, m in by_rosbags["/odom"]]
    assert stamps == [ns_from_time(m.header.stamp) for _, _, m in by_mcap["/odom"]]
    return stamps


def record_lockstep_run(nodes, domain_id: int, bag: Path, duration_s: float,
                        *recorder_args: str, reference_subscribers: int = 2,
                        odom_subscribers: int = 2,
                        during_run: Callable[[], None] | None = None) -> None:
    """Recorder first, then reference + controller (sim time), then a lockstep plant run
    that waits for ``odom_subscribers`` (the controller, the recorder and any of the test's)
    (``during_run`` is called once the plant is started)."""
    graph = TopicRecorder(domain_id, {})
    try:
        nodes.start("recorder", "recorder", "--ros-args", "-p", f"output:={bag}",
                    *recorder_args)
        nodes.start("reference", "reference", "--ros-args", "-p", "use_sim_time:=true")
        nodes.start("controller", "controller", "--ros-args", "-p", "use_sim_time:=true",
                    "-p", "autostart:=true")
        # Subscribed: the only subscriber of wrench before the plant exists is the recorder;
        # reference has the controller (and the recorder when it records every topic). The
        # plant then waits for the subscriptions on odom.
        wait_until(lambda: graph.node.count_subscribers("/wrench") >= 1
                   and graph.node.count_subscribers("/reference") >= reference_subscribers,
                   30, "the recorder's subscriptions")
        time.sleep(0.5)
        nodes.start("plant", "plant", "--ros-args", "-p", "mode:=lockstep",
                    "-p", f"duration:={duration_s}",
                    "-p", f"wait_for_subscribers:={odom_subscribers}")
        if during_run is not None:
            during_run()
        assert nodes.wait("plant", timeout=90) == 0, nodes.log("plant")
        time.sleep(0.5)  # the last wrench and debug topics reach the recorder
    finally:
        graph.close()


@pytest.mark.parametrize(("signum", "duration_s", "topics"), [
    (signal.SIGINT, 3.0, None),  # every topic, discovered
    (signal.SIGTERM, 1.0, "[odom, wrench, /clock]"),
])
def test_stopped_recorder_leaves_a_complete_bag(nodes, domain_id, tmp_path, signum,
                                                duration_s, topics):
    bag = tmp_path / "lockstep"
    extra = ["-p", f"topics:={topics}"] if topics else []
    record_lockstep_run(nodes, domain_id, bag, duration_s, *extra,
                        reference_subscribers=1 if topics else 2)
    assert stop_with(nodes, "recorder", signum) == 0, nodes.log("recorder")
    steps = round(duration_s * 1000)
    summary = summary_line(nodes.log("recorder"))
    for topic, counts in summary["topics"].items():
        assert counts["received"] == counts["written"], (topic, counts)
    assert summary["topics"]["/odom"]["written"] == steps
    # One answer per step, plus the zero wrench the controller's odometry watchdog publishes
    # once the plant has stopped (docs/reliability.md) if the recorder is still up by then.
    assert summary["topics"]["/wrench"]["written"] in (steps, steps + 1)
    if topics:
        assert set(summary["topics"]) == {"/odom", "/wrench", "/clock"}
    else:
        assert {"/clock", "/controller/sliding_surface", "/plant/disturbance",
                "/reference"} <= set(summary["topics"])
    assert (bag / "metadata.yaml").exists() and not list(bag.glob("*.damaged"))
    assert odom_stamps(bag) == [k * STEP_NS for k in range(steps)]
    wrenches = [ns_from_time(m.header.stamp) for _, m in read_with_rosbags(bag)["/wrench"]]
    assert wrenches[:steps] == [k * STEP_NS for k in range(steps)]
    assert wrenches[steps:] in ([], [(steps - 1) * STEP_NS + 1])  # the watchdog's zero


@pytest.mark.parametrize(("paused_at", "resumed_after"), [
    (1000, 500),  # mid-run: the plant publishes 500 samples meanwhile
    (3800, None),  # at the end: the plant publishes the last 200, then waits for the readers
])
def test_a_paused_recorder_loses_nothing(nodes, domain_id, tmp_path, paused_at, resumed_after):
    """A recorder descheduled while the lockstep plant runs on: the writers' history (1000
    samples, docs/nodes.md) holds what it has not acknowledged, and the plant waits for its
    readers before it exits, so every step reaches the bag. With a writer depth of 10 the
    mid-run case lost 123 of 4000 samples; without the wait at the end the last samples were
    lost. The plant waits for all three odometry readers (controller, recorder, this test's):
    waiting for two, it sometimes started before the recorder had matched, and the bag
    lacked the first 0.4 s (2026-12-15)."""
    bag = tmp_path / "paused"
    odom_seen = TopicRecorder(domain_id, {"odom": (Odometry, KEEP_ALL)})
    seen = odom_seen.messages["odom"]

    def pause_the_recorder() -> None:
        try:
            wait_until(lambda: len(seen) >= paused_at, 60, f"{paused_at} samples of odometry")
        except AssertionError as error:
            raise AssertionError(f"{error} (seen {len(seen)}); plant:\n{nodes.log('plant')}\n"
                                 f"controller:\n{nodes.log('controller')}") from None
        recorder = nodes.procs["recorder"]
        recorder.send_signal(signal.SIGSTOP)
        resume_at = len(seen) + (resumed_after or 4000)
        end = time.monotonic() + (5.0 if resumed_after else 1.5)
        while len(seen) < resume_at and time.monotonic() < end:
            time.sleep(0.005)
        recorder.send_signal(signal.SIGCONT)
        assert resumed_after is None or len(seen) < 4000, "the run ended before the pause"

    try:
        record_lockstep_run(nodes, domain_id, bag, 4.0, "-p", "topics:=[odom, wrench]",
                            reference_subscribers=1, odom_subscribers=3,
                            during_run=pause_the_recorder)
    finally:
        odom_seen.close()
    assert stop_with(nodes, "recorder", signal.SIGINT) == 0, nodes.log("recorder")
    # Sample 0 is published again until the controller's first answer (docs/nodes.md).
    assert list(dict.fromkeys(odom_stamps(bag))) == [k * STEP_NS for k in range(4000)]


def test_killed_recorder_is_recovered(nodes, domain_id, tmp_path):
    """SIGKILL during a real-time run: recover keeps all but the last flush period or so."""
    bag = tmp_path / "realtime"
    received: list[tuple[int, int]] = []  # (arrival [ns, wall], stamp [ns])
    peer = TopicRecorder(domain_id, {})
    peer.node.create_subscription(
        Odometry, "odom",
        lambda m: received.append((time.time_ns(), ns_from_time(m.header.stamp))), KEEP_ALL)
    start_time = round(time.time() + 10.0, 3)  # discovery of three subscribers, under load
    try:
        nodes.start("recorder", "recorder", "--ros-args", "-p", f"output:={bag}")
        nodes.start("reference", "reference", "--ros-args", "-p", f"start_time:={start_time}")
        nodes.start("controller", "controller", "--ros-args", "-p", "law:=cst",
                    "-p", "autostart:=true")
        nodes.start("plant", "plant", "--ros-args", "-p", "mode:=realtime",
                    "-p", "duration:=6.0", "-p", f"start_time:={start_time}",
                    "-p", "wait_for_subscribers:=3")  # controller, recorder, this test
        wait_until(lambda: len(received) >= 2500, 40, "2.5 s of odometry")
        kill_ns = time.time_ns()
        nodes.procs["recorder"].kill()
        assert nodes.procs["recorder"].wait(timeout=10) == -signal.SIGKILL
        last_published = max(stamp for arrival, stamp in received if arrival <= kill_ns)
    finally:
        peer.close()
    assert not (bag / "metadata.yaml").exists()
    result = subprocess.run([sys.executable, "-m", "mass_control.bag.recover", str(bag)],
                            cwd=REPO, env=child_env(), capture_output=True, text=True,
                            timeout=60, check=False)
    assert result.returncode == 0, output(result)
    assert (bag / f"{bag.name}_0.mcap.damaged").exists()
    stamps = odom_stamps(bag)
    assert stamps, "nothing recovered"
    # Nothing missing in the middle, and at most 0.25 s missing at the end.
    assert stamps == list(range(stamps[0], stamps[-1] + STEP_NS, STEP_NS))
    assert stamps[0] <= min(stamp for _, stamp in received)  # the start is there too
    assert last_published - stamps[-1] <= 250_000_000, (last_published - stamps[-1]) / 1e6


@pytest.mark.parametrize(("arguments", "named"), [
    ([], "output"),
    (["-p", "output:={tmp}/taken"], "output"),
    (["-p", "output:={tmp}/new", "-p", "compression:=gzip"], "compression"),
    (["-p", "output:={tmp}/new", "-p", "flush_period:=0.0"], "flush_period"),
])
def test_bad_parameter_exits_2_naming_it(colcon_install, domain_id, tmp_path, arguments,
                                         named):
    (tmp_path / "taken").mkdir()
    (tmp_path / "taken" / "old.mcap").write_bytes(b"")
    result = run_installed(colcon_install, "recorder", "--ros-args",
                           *[a.format(tmp=tmp_path) for a in arguments], domain_id=domain_id)
    assert result.returncode == 2, output(result)
    assert named in result.stderr and "error" in result.stderr, output(result)
    assert "Traceback" not in result.stderr, output(result)
    assert not (tmp_path / "new").exists()
