"""vessel_bridge over real UDP and DDS: what reaches the controller, and the closed loop.

The test plays the vessel with a UdpLink of its own (malformed-datagram classes), or runs
fake_vessel (the closed loop fake_vessel <-UDP-> vessel_bridge <-DDS-> controller).
"""

import contextlib
import json
import math
import os
import select
import signal
import socket
import subprocess
import sys
import time
import warnings
import zlib
from dataclasses import astuple

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros_harness import REPO, TopicRecorder, latest_values, run_installed, statuses

from mass_control.bridge.protocol import (
    FLAG_ENU_FLU,
    HEADER,
    MAGIC,
    SIGNATURE,
    STATE_PAYLOAD,
    TRAILER,
    VERSION_SIGNED,
    Command,
    Kind,
    State,
    encode_state,
    seal,
)
from mass_control.bridge.signing import Key, Signer
from mass_control.bridge.udp_link import UdpLink
from mass_control.messages.convert import ns_from_time, odometry_sample, wrench_vector
from mass_control.offline.closed_loop import run_closed_loop
from mass_control.offline.sampling import SampleSchedule
from mass_control.reference.trajectory import CircleTrajectory
from mass_control.scenario import load_scenario
from mass_sim.measurement import measurement_from_odometry

KEEP_ALL = QoSProfile(depth=20000, reliability=ReliabilityPolicy.RELIABLE)
MS = 1_000_000


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def bridge_status(recorder):
    """(message, values) of the bridge's newest status, or (None, {})."""
    found = statuses(recorder, "mass_control: vessel_bridge")
    if not found:
        return None, {}
    return found[-1].message, latest_values(recorder, "mass_control: vessel_bridge")


def raw_state(sequence, values, signer, flags=0):
    """A signed STATE with any payload (NaN included) or flags, a valid MAC and checksum."""
    body = HEADER.pack(MAGIC, VERSION_SIGNED, Kind.STATE, flags, sequence, 0)
    body += SIGNATURE.pack(signer.key.key_id, signer.next_timestamp())
    return seal(body + STATE_PAYLOAD.pack(*values), signer)


def with_crc(body):
    return body + TRAILER.pack(zlib.crc32(body))


def malformed_datagrams(sequence, key):
    """(counter, datagram) for each class the bridge must drop, all from the vessel's port:
    malformed, or not signed with ``key`` now."""
    signer = Signer(key)
    state = State(1.0, 2.0, 0.1, 0.5, 0.0, 0.0)
    good = encode_state(sequence, 0, state, 0, signer)
    header = bytearray(good[:-4])
    wrong_version, wrong_kind = bytearray(header), bytearray(header)
    wrong_version[4], wrong_kind[5] = 9, 7
    flipped = bytearray(good)
    flipped[30] ^= 0x10
    ahead = Signer(key, lambda: time.time_ns() + 60 * 10**9)  # a clock a minute ahead
    return [
        ("link_truncated", good[:40]),
        ("link_oversized", bytes(600)),
        ("link_bad_magic", with_crc(b"XXXX" + bytes(header[4:]))),
        ("link_bad_version", with_crc(bytes(wrong_version))),
        ("link_bad_kind", with_crc(bytes(wrong_kind))),
        ("link_bad_length", with_crc(bytes(header) + b"\x00" * 8)),
        ("link_bit_flipped", bytes(flipped)),
        ("link_bad_flags", raw_state(sequence, astuple(state), signer, flags=0x02)),
        ("link_non_finite", raw_state(sequence, (math.nan, 0.0, 0.0, 0.0, 0.0, 0.0), signer)),
        ("link_unsigned", encode_state(sequence, 0, state)),
        ("link_unknown_key", encode_state(sequence, 0, state, 0, Signer(Key(99, bytes(32))))),
        ("link_forged", encode_state(sequence, 0, state, 0,
                                     Signer(Key(key.key_id, bytes(32))))),
        ("link_stale", encode_state(sequence, 0, state, 0, ahead)),
    ]


def test_bad_datagrams_are_counted_and_never_published(nodes, domain_id, vessel_keys):
    bridge_port, vessel_port = free_port(), free_port()
    key_file, keys = vessel_keys
    recorder = TopicRecorder(domain_id, {"odom": (Odometry, KEEP_ALL),
                                         "/diagnostics": (DiagnosticArray, KEEP_ALL)})
    vessel = UdpLink(("127.0.0.1", vessel_port), ("127.0.0.1", bridge_port),
                     timeout_ns=10**9, keys=keys)
    stranger = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    publisher = recorder.node.create_publisher(WrenchStamped, "wrench", KEEP_ALL)
    try:
        nodes.start("bridge", "vessel_bridge", "--ros-args", "-p", f"bind_port:={bridge_port}",
                    "-p", f"vessel_port:={vessel_port}", "-p", "link_timeout:=2.0",
                    "-p", f"key_file:={key_file}")
        recorder.wait_for_publishers("odom", 1, timeout=30)
        base_ns = 5_000 * 10**9
        sent, datagrams = [], []

        def send_good(k):
            state = State(float(k), -float(k), 0.1 * k, 0.5, 0.0, 0.01)
            datagrams.append(vessel.encode_state(base_ns + k * 10 * MS, state))
            vessel.send(datagrams[-1])
            sent.append(state)
            time.sleep(0.01)

        for k in range(5):
            send_good(k)
        for _, datagram in malformed_datagrams(vessel.next_sequence(), keys.signing):
            vessel.send(datagram)
        vessel.send(datagrams[1])  # a genuine datagram again: replayed
        vessel.send_state(base_ns + 60 * MS, State(7.0, 7.0, 0.0, 0.0, 0.0, 0.0),
                          FLAG_ENU_FLU)  # wrong frames
        stranger.sendto(encode_state(10**6, base_ns, State(8.0, 8.0, 0.0, 0.0, 0.0, 0.0)),
                        ("127.0.0.1", bridge_port))
        for k in range(5, 8):
            send_good(k)
        odometry = recorder.wait_for("odom", 8, timeout=10)
        time.sleep(0.3)
        # Wrenches back: a NaN one is not forwarded, a valid one echoes the vessel stamp.
        stamp = odometry[-1].header.stamp
        nan_wrench = WrenchStamped()
        nan_wrench.header.stamp, nan_wrench.header.frame_id = stamp, "base_link_frd"
        nan_wrench.wrench.force.x = math.nan
        good_wrench = WrenchStamped()
        good_wrench.header.stamp, good_wrench.header.frame_id = stamp, "base_link_frd"
        good_wrench.wrench.force.x, good_wrench.wrench.torque.z = 12.5, -1.5
        publisher.publish(nan_wrench)
        publisher.publish(good_wrench)
        commands = []
        deadline = time.monotonic() + 10
        while not commands and time.monotonic() < deadline:
            commands = [d for d in vessel.receive(time.monotonic_ns()) if d.kind == Kind.COMMAND]
            time.sleep(0.02)
        deadline = time.monotonic() + 5
        while bridge_status(recorder)[1].get("commands_sent", "0") == "0" \
                or time.monotonic() < deadline - 3.8:  # one more report with all counted
            assert time.monotonic() < deadline, bridge_status(recorder)
            vessel.send_heartbeat(time.monotonic_ns())  # the link stays up meanwhile
            time.sleep(0.1)
        message, values = bridge_status(recorder)
    finally:
        vessel.close()
        stranger.close()
        recorder.close()
    assert len(odometry) == 8, [o.pose.pose.position.x for o in odometry]
    xs = [o.pose.pose.position.x for o in odometry]
    assert xs == [s.x for s in sent]
    stamps = [ns_from_time(o.header.stamp) for o in odometry]
    assert np.diff(stamps).tolist()[:4] == [10 * MS] * 4  # the vessel's intervals, kept
    for counter, _ in malformed_datagrams(0, keys.signing):
        assert values[counter] == "1", (counter, values)
    assert values["protocol"] == "protocol v2, key ids [1] (signing with 1)"
    assert values["link_replayed"] == "1" and values["link_wrong_source"] == "1"
    assert values["frame_mismatch"] == "1" and values["non_finite_wrenches"] == "1"
    assert values["commands_sent"] == "1" and message == "link up"
    [command] = commands
    assert command.stamp_ns == base_ns + 70 * MS  # the stamp of the STATE it answers
    assert command.payload == Command(12.5, 0.0, -1.5) and command.key_id == 1
    assert nodes.procs["bridge"].poll() is None  # still running


def test_heartbeat_and_link_loss_are_reported_unauthenticated(nodes, domain_id):
    """With allow_unauthenticated: protocol v1 as before, and a warning at start."""
    bridge_port, vessel_port = free_port(), free_port()
    recorder = TopicRecorder(domain_id, {"/diagnostics": (DiagnosticArray, KEEP_ALL)})
    vessel = UdpLink(("127.0.0.1", vessel_port), ("127.0.0.1", bridge_port),
                     timeout_ns=10**9, keys=None)
    try:
        nodes.start("bridge", "vessel_bridge", "--ros-args", "-p", f"bind_port:={bridge_port}",
                    "-p", f"vessel_port:={vessel_port}", "-p", "link_timeout:=0.5",
                    "-p", "heartbeat_period:=0.1", "-p", "allow_unauthenticated:=true")
        deadline = time.monotonic() + 30
        while bridge_status(recorder)[0] is None:
            assert time.monotonic() < deadline, nodes.log("bridge")
            vessel.send_heartbeat(time.monotonic_ns())
            time.sleep(0.05)
        heartbeats = []
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            vessel.send_heartbeat(time.monotonic_ns())
            heartbeats += [d.stamp_ns for d in vessel.receive(time.monotonic_ns())
                           if d.kind == Kind.HEARTBEAT]
            time.sleep(0.05)
        up_message = bridge_status(recorder)[0]
        time.sleep(2.0)  # silence: the link times out
        down_message, values = bridge_status(recorder)
    finally:
        vessel.close()
        recorder.close()
    spacing = np.diff(heartbeats) / 1e9  # the bridge's heartbeat stamps, its own clock
    assert len(heartbeats) >= 8 and 0.095 < np.median(spacing) < 0.12, spacing
    assert up_message == "link up"
    assert down_message.startswith("link down") and values["link_losses"] == "1"
    assert values["protocol"] == "protocol v1 (unauthenticated)"
    assert "running UNAUTHENTICATED (protocol v1)" in nodes.log("bridge")


def test_vessel_parameter_file_sets_only_declared_parameters():
    """config/vessel.yaml, the sea-trial file: every key is a parameter its node declares."""
    from mass_control.nodes.controller import parameter_names
    from mass_control.nodes.reference import REFERENCE_PARAMETERS
    from mass_control.nodes.vessel_bridge import BRIDGE_PARAMETERS
    from mass_control.scenario import load_scenario
    from mass_sim.config_files import config_directory, load_yaml_mapping
    declared = {"controller": parameter_names(load_scenario("paper")),
                "vessel_bridge": {spec.name for spec in BRIDGE_PARAMETERS},
                "reference": {spec.name for spec in REFERENCE_PARAMETERS}}
    document = load_yaml_mapping(config_directory() / "vessel.yaml")
    assert set(document) == set(declared)
    for node, entry in document.items():
        keys = set(entry["ros__parameters"])
        assert keys - declared[node] <= {"use_sim_time"}, (node, keys - declared[node])


def test_bridge_refuses_a_heartbeat_slower_than_its_timeout(colcon_install):
    proc = run_installed(colcon_install, "vessel_bridge", "--ros-args", "-p",
                         "link_timeout:=0.1", "-p", "heartbeat_period:=0.2", timeout=60)
    assert proc.returncode == 2 and "link_timeout" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_bridge_refuses_to_start_without_a_usable_key(colcon_install, tmp_path, vessel_keys):
    shared = tmp_path / "shared.key"
    shared.write_text(vessel_keys[0].read_text())
    shared.chmod(0o640)
    cases = {(): "no key: give parameter 'key_file'",
             ("-p", f"key_file:={shared}"): "accessible by group or others (mode 0640)",
             ("-p", f"key_file:={tmp_path / 'none'}"): "does not exist",
             ("-p", f"key_file:={vessel_keys[0]}", "-p", "allow_unauthenticated:=true"):
                 "not both"}
    for args, message in cases.items():
        proc = run_installed(colcon_install, "vessel_bridge", "--ros-args", *args, timeout=60)
        assert proc.returncode == 2, (args, proc.stderr)
        assert "vessel_bridge: error: " in proc.stderr and message in proc.stderr, proc.stderr
        assert "[FATAL]" in proc.stderr and "Traceback" not in proc.stderr


def start_controller_side(nodes, colcon_install, directory, law, bridge_port, vessel_port,
                          frames, key_file, label=""):
    """vessel_bridge, reference and controller (autostart) from the installed sea-trial file
    with this test's on top; returns the trajectory's start time [s, ROS = wall clock]."""
    start_time = round(time.time() + 8.0, 3)
    # The sea-trial parameter file as installed, then this test's own file on top (a later
    # file wins for the same node; -p would not beat a node-named section).
    trial = directory / f"trial{label}.yaml"
    trial.write_text(
        f"controller:\n  ros__parameters:\n    autostart: true\n"
        f"vessel_bridge:\n  ros__parameters:\n    bind_port: {bridge_port}\n"
        f"    vessel_port: {vessel_port}\n    vessel_frames: {frames}\n"
        f"    key_file: {key_file}\n"
        f"reference:\n  ros__parameters:\n    start_time: {start_time}\n")
    params = ["--params-file", str(colcon_install / "mass_control" / "share" / "mass_control"
                                   / "config" / "vessel.yaml"), "--params-file", str(trial)]
    nodes.start(f"bridge{label}", "vessel_bridge", "--ros-args", *params)
    nodes.start(f"reference{label}", "reference", "--ros-args", *params)
    nodes.start(f"controller{label}", "controller", "--ros-args", "-p", f"law:={law}", *params)
    return start_time


def loop_recorder(domain_id):
    """A recorder of odom, wrench and /diagnostics."""
    return TopicRecorder(domain_id, {"odom": (Odometry, KEEP_ALL),
                                     "wrench": (WrenchStamped, KEEP_ALL),
                                     "/diagnostics": (DiagnosticArray, KEEP_ALL)})


def tracking_errors(odometry, start_time, from_s):
    """(n, 3) x, y [m] and yaw [rad] errors against the reference, from ``from_s`` [s after
    the trajectory's start] on."""
    trajectory = CircleTrajectory(start_time_s=start_time)
    errors, previous = [], None
    for message in odometry:
        t_s = ns_from_time(message.header.stamp) / 1e9
        eta, _ = measurement_from_odometry(odometry_sample(message), previous)
        previous = eta[2]
        if t_s - start_time >= from_s:
            desired = trajectory.sample(t_s)[0]
            errors.append([eta[0] - desired[0], eta[1] - desired[1],
                           math.remainder(eta[2] - desired[2], 2 * math.pi)])
    return np.asarray(errors)


@pytest.mark.parametrize("law", ["ast_tde"])
def test_udp_closed_loop_tracks_in_enu_with_drops_and_reordering(nodes, domain_id, tmp_path,
                                                                  colcon_install, law,
                                                                  vessel_keys):
    """30 s at 100 Hz, 5 % of STATEs dropped and 5 % reordered, the vessel speaking ENU/FLU:
    the ship is on the track after the transient (the offline 100 Hz run: 0.12 m, 0.04 m,
    0.21 rad at most over 20-30 s)."""
    bridge_port, vessel_port = free_port(), free_port()
    recorder = loop_recorder(domain_id)
    log = tmp_path / "vessel.npz"
    try:
        start_time = start_controller_side(nodes, colcon_install, tmp_path, law, bridge_port,
                                           vessel_port, "enu_flu", vessel_keys[0])
        recorder.wait_for_publishers("wrench", 1, timeout=40)
        recorder.wait_for_publishers("odom", 1, timeout=40)
        time.sleep(max(0.0, start_time - time.time()))
        nodes.start("vessel", "fake_vessel", "--bind", f"127.0.0.1:{vessel_port}",
                    "--bridge", f"127.0.0.1:{bridge_port}", "--frames", "enu",
                    "--state-rate", "100", "--duration", "30", "--drop", "0.05",
                    "--reorder", "0.05", "--seed", "3", "--log", str(log), "--summary",
                    "--key-file", str(vessel_keys[0]))
        assert nodes.wait("vessel", timeout=90) == 0, nodes.log("vessel")
        time.sleep(1.5)
        _, bridge = bridge_status(recorder)
    finally:
        recorder.close()
    summary = json.loads(nodes.log("vessel").strip().splitlines()[-1])
    odometry, wrenches = recorder.messages["odom"], recorder.messages["wrench"]
    # About 3000 STATEs, 5 % dropped and 5 % sent late (then refused as replayed).
    assert 2500 < len(odometry) < 2900, len(odometry)
    assert int(bridge["link_replayed"]) > 50 and bridge["frame_mismatch"] == "0"
    assert len(wrenches) >= len(odometry) - 5
    assert summary["commands_accepted"] > 2000 and summary["frame_mismatch"] == 0, summary
    errors = tracking_errors(odometry, start_time, 20.0)
    late = np.abs(errors).max(axis=0)
    print(f"bridge loop: {len(odometry)} odometry, replayed {bridge['link_replayed']}, "
          f"max |e| over 20-30 s {late}")  # docs/reliability.md
    assert len(errors) > 800
    assert (late < [0.5, 0.5, 0.35]).all(), late


ATTACK_DURATION_S = 35.0
STATE_RATE_HZ = 50
ATTACKS = ("forged", "unsigned", "unknown_key", "replayed", "bit_flipped")


def _run_through_attacker(nodes, colcon_install, directory, vessel_keys, attack, label):
    """fake_vessel <-UDP-> attacker <-UDP-> vessel_bridge <-DDS-> controller, 35 s at 50 Hz
    (NED); the attacker attacks both ends from 1 s to 34 s after the vessel's first datagram,
    or only forwards. Returns odometry, wrenches, the bridge's last values, the vessel's summary and
    log, the attacker's counts and the trajectory's start time."""
    key_file, keys = vessel_keys
    bridge_port, vessel_port, attacker_vessel_side, attacker_bridge_side = (
        free_port() for _ in range(4))
    recorder = loop_recorder(nodes.domain_id)
    log = directory / f"vessel{label}.npz"
    window = ["--attack-from", "1", "--attack-until", str(ATTACK_DURATION_S - 1)] \
        if attack else []
    attacker = subprocess.Popen(
        [sys.executable, str(REPO / "test" / "udp_attacker.py"),
         "--vessel-side", str(attacker_vessel_side), "--bridge-side", str(attacker_bridge_side),
         "--vessel", f"127.0.0.1:{vessel_port}", "--bridge", f"127.0.0.1:{bridge_port}",
         "--key-id", str(keys.signing.key_id), *window], cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)}, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        ready, _, _ = select.select([attacker.stdout], [], [], 30)
        assert ready and attacker.stdout.readline() == "attacker: ready\n"
        start_time = start_controller_side(nodes, colcon_install, directory, "ast_tde",
                                           bridge_port, attacker_bridge_side, "ned_frd",
                                           key_file, label)
        recorder.wait_for_publishers("wrench", 1, timeout=40)
        recorder.wait_for_publishers("odom", 1, timeout=40)
        time.sleep(max(0.0, start_time - time.time()))
        nodes.start(f"vessel{label}", "fake_vessel", "--bind", f"127.0.0.1:{vessel_port}",
                    "--bridge", f"127.0.0.1:{attacker_vessel_side}", "--state-rate",
                    str(STATE_RATE_HZ), "--duration", str(ATTACK_DURATION_S), "--log", str(log),
                    "--summary", "--key-file", str(key_file))
        assert nodes.wait(f"vessel{label}", timeout=90) == 0, nodes.log(f"vessel{label}")
        time.sleep(1.5)
        _, bridge = bridge_status(recorder)
        attacker.send_signal(signal.SIGINT)
        stdout, stderr = attacker.communicate(timeout=30)
    finally:
        recorder.close()
        with contextlib.suppress(ProcessLookupError):
            attacker.kill()
        attacker.wait(timeout=30)
        for name in ("vessel", "controller", "reference", "bridge"):
            if f"{name}{label}" in nodes.procs:
                nodes.stop(f"{name}{label}")
    assert attacker.returncode == 0, stderr
    return {"odometry": recorder.messages["odom"], "wrenches": recorder.messages["wrench"],
            "bridge": bridge, "vessel": json.loads(nodes.log(f"vessel{label}").splitlines()[-1]),
            "log": np.load(log), "attacker": json.loads(stdout.splitlines()[-1]),
            "start_time": start_time}


def _kept_real_time(run):
    """The controller answered 98 % of the STATEs and the vessel woke late in under 10 % of
    its steps."""
    return len(run["wrenches"]) >= 0.98 * len(run["odometry"]) and \
        run["vessel"]["late_steps"] < 0.1 * run["vessel"]["steps"]


def _lag_s(run):
    """How long [s] after the trajectory's start the vessel's first STATE came."""
    return ns_from_time(run["odometry"][0].header.stamp) / 1e9 - run["start_time"]


def _rms(run):
    """RMS x, y [m] and yaw [rad] errors from 20 s after the vessel's first STATE to its
    end (35 s), past the transient."""
    return np.sqrt(np.mean(tracking_errors(run["odometry"], run["start_time"],
                                           _lag_s(run) + 20.0) ** 2, axis=0))


def _offline_rms(lag_s):
    """:func:`_rms` of the offline core's run of this loop: the paper scenario, AST-TDE on
    50 Hz odometry, the vessel starting ``lag_s`` after the trajectory.

    The lag sets the errors after the transient: offline, yaw RMS over the vessel's
    20-35 s is 0.199 rad at a lag of 1.6 s and 0.075 rad at 6.3 s (x 0.080 and 0.096 m),
    and the vessel starts once the nodes are up, seconds apart from run to run on a loaded
    machine. So each run is compared with its own offline twin, not with the other run."""
    scenario = load_scenario("paper")
    run = run_closed_loop(scenario.plant.build_plant(), scenario.make_law("ast_tde"),
                          scenario.trajectory.starting_at(-lag_s),
                          scenario.plant.initial_state, duration_s=ATTACK_DURATION_S,
                          dt_s=scenario.plant.dt_s, limits=scenario.limits,
                          command_limits=scenario.command_limits,
                          schedule=SampleSchedule(period_steps=round(
                              1.0 / (STATE_RATE_HZ * scenario.plant.dt_s))))
    error = run.series.tracking_error()[run.series.t_s >= 20.0]
    error[:, 2] = np.remainder(error[:, 2] + math.pi, 2 * math.pi) - math.pi
    return np.sqrt(np.mean(error ** 2, axis=0))


def test_a_man_in_the_middle_can_neither_command_nor_deceive_and_is_counted(
        nodes, colcon_install, tmp_path, vessel_keys):
    """Forged, unsigned, unknown-key, replayed and bit-flipped datagrams at 20 Hz each, to both
    ends, from an attacker that forwards the genuine traffic (so it is each end's peer)."""
    baseline = _run_through_attacker(nodes, colcon_install, tmp_path, vessel_keys, False,
                                     "_plain")
    attacked = _run_through_attacker(nodes, colcon_install, tmp_path, vessel_keys, True,
                                     "_attacked")
    to_bridge, to_vessel = attacked["attacker"]["to_bridge"], attacked["attacker"]["to_vessel"]
    bridge, vessel = attacked["bridge"], attacked["vessel"]
    # About 33 s x 20 Hz of each attack, each way.
    assert all(to_bridge[attack] > 600 and to_vessel[attack] > 600 for attack in ATTACKS), \
        json.dumps(attacked["attacker"])
    # Every one refused and counted by its reason; replays at least (none of the genuine).
    for attack in ("forged", "unsigned", "unknown_key", "bit_flipped"):
        assert int(bridge[f"link_{attack}"]) == to_bridge[attack], (attack, bridge)
        assert vessel["rejected"][attack] == to_vessel[attack], (attack, vessel)
    assert int(bridge["link_replayed"]) >= to_bridge["replayed"]
    assert vessel["rejected"]["replayed"] >= to_vessel["replayed"]
    # Nothing but the genuine traffic accepted: every genuine STATE published, genuine
    # COMMANDs applied (all but those still in flight when the vessel stopped: the
    # controller runs a little behind on a loaded machine), no forged value anywhere.
    assert int(bridge["link_accepted"]) == to_bridge["forwarded"]
    assert int(bridge["odometry_published"]) == len(attacked["odometry"]) == \
        to_bridge["forwarded_states"]
    assert vessel["commands_accepted"] == vessel["commands_received"]
    assert 0.95 * to_vessel["forwarded_commands"] < vessel["commands_received"] <= \
        to_vessel["forwarded_commands"]
    assert all(abs(o.pose.pose.position.x) < 100 for o in attacked["odometry"])
    controller_wrenches = {wrench_vector(w) for w in attacked["wrenches"]}
    applied = {tuple(tau) for tau in attacked["log"]["tau_body"].tolist() if any(tau)}
    assert applied <= controller_wrenches
    assert len(applied) > 0.6 * len(attacked["log"]["t_s"])
    # The loop tracks as without the attacker: each run as its offline twin (the same lag),
    # RMS errors over the vessel's last 15 s.
    for name, run in (("plain", baseline), ("attacked", attacked)):
        run["rms"], run["offline_rms"] = _rms(run), _offline_rms(_lag_s(run))
        print(f"attacker test, {name}: vessel {_lag_s(run):.2f} s after the trajectory, RMS "
              f"e x, y, psi over its 20-35 s {run['rms'].round(3)} (offline "
              f"{run['offline_rms'].round(3)}), late steps {run['vessel']['late_steps']}, "
              f"wrenches / odometry {len(run['wrenches'])} / {len(run['odometry'])}")
    print(f"attacker test: sent to the bridge {to_bridge}, to the vessel {to_vessel}")
    # The data path is the genuine one (above); what is left to differ is real time. Compared
    # when both runs kept it (controller and vessel not starved by other processes:
    # docs/vessel-bridge.md, the attacker test); else the spread is the machine's, not the
    # attack's, and the comparison is reported, not asserted.
    if all(_kept_real_time(run) for run in (baseline, attacked)):
        for run in (baseline, attacked):
            assert (np.abs(run["rms"] - run["offline_rms"])
                    <= 0.15 * run["offline_rms"] + 0.02).all(), \
                (run["rms"], run["offline_rms"])
    else:
        warnings.warn("attacker test: a run did not keep real time; RMS plain "
                      f"{baseline['rms']} (offline {baseline['offline_rms']}), attacked "
                      f"{attacked['rms']} (offline {attacked['offline_rms']}) not compared",
                      stacklevel=1)
