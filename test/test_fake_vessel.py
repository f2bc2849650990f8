"""fake_vessel: its simulation core without sockets, and the real process behind a UdpLink."""

import contextlib
import dataclasses
import json
import math
import random
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from mass_control.bridge.fake_vessel import FakeVessel, FaultyStateSender, steps_per_state
from mass_control.bridge.protocol import (
    FLAG_ENU_FLU,
    Command,
    Kind,
    State,
    encode_command,
    swap_state_frames,
)
from mass_control.bridge.signing import Key, Signer
from mass_control.bridge.udp_link import UdpLink
from mass_sim.config_files import config_file, load_yaml_mapping
from mass_sim.kinematics import body_from_earth, wrap_to_pi
from mass_sim.measurement import command_from_body_wrench
from mass_sim.scenario import plant_scenario_from_mapping

REPO = Path(__file__).resolve().parents[1]
MS = 1_000_000
STARTUP_TIMEOUT_S = 20.0
SURGE = Command(surge=10.0, sway=0.0, yaw=0.0)


@pytest.fixture(scope="module")
def scenario():
    """The plant section of config/scenarios/paper.yaml (start at rest at the origin)."""
    return plant_scenario_from_mapping(
        load_yaml_mapping(config_file("scenarios", "paper"))["plant"])


def _plant_states(scenario, tau_body, steps):
    """The scenario's plant stepped directly with a constant body wrench: states 0..steps."""
    plant, state, dt_s = scenario.build_plant(), scenario.initial_state, scenario.dt_s
    states = [state]
    for k in range(steps):
        state = plant.step(k * dt_s, state, command_from_body_wrench(state[2], tau_body), dt_s)
        states.append(state)
    return states


# --- the core, without sockets ----------------------------------------------------------------


def test_core_with_a_constant_command_matches_the_plant_stepped_directly(scenario):
    vessel = FakeVessel(scenario, command_timeout_ns=10_000 * MS)
    tau = (10.0, -2.0, 0.5)
    vessel.hold.offer(0, tau, 0)
    applied = [vessel.step() for _ in range(1500)]
    assert applied == [tau] * 1500
    # Same plant, same order of operations: the same bits.
    assert vessel.state == _plant_states(scenario, tau, 1500)[-1]
    assert (vessel.steps, vessel.time_ns) == (1500, 1500 * MS)
    assert vessel.state[3] > 0.4  # 10 N of surge for 1.5 s from rest: it is moving


def test_core_applies_zero_after_the_command_timeout(scenario):
    vessel = FakeVessel(scenario, command_timeout_ns=200 * MS)
    vessel.hold.offer(0, (10.0, 0.0, 0.0), 0)
    applied = [vessel.step() for _ in range(400)]
    # Held while now - received <= 200 ms: steps at t = 0..200 ms, then zero.
    assert applied[:201] == [(10.0, 0.0, 0.0)] * 201
    assert applied[201:] == [(0.0, 0.0, 0.0)] * 199
    assert vessel.hold.timeouts == 1


def test_sample_is_the_ned_pose_with_wrapped_yaw_and_body_velocities(scenario):
    moving = dataclasses.replace(scenario, initial_state=(3.0, -4.0, 7.0, 1.0, 2.0, 0.1))
    sample = FakeVessel(moving, command_timeout_ns=200 * MS).sample()
    u, v, r = body_from_earth(7.0, (1.0, 2.0, 0.1))
    assert sample == State(3.0, -4.0, wrap_to_pi(7.0), u, v, r)
    assert -math.pi <= sample.yaw < math.pi


class _RecordingLink:
    def __init__(self):
        self.sent = []

    def send(self, datagram):
        self.sent.append(datagram)
        return True


def test_fault_injection_sends_a_held_datagram_after_the_next_one():
    link = _RecordingLink()
    sender = FaultyStateSender(link, drop=0.0, reorder=1.0, rng=random.Random(0))
    for n in range(5):
        sender.send(bytes([n]))
    sender.discard_held()  # 4 was held back at the end
    assert link.sent == [bytes([1]), bytes([0]), bytes([3]), bytes([2])]
    assert sender.counters == {"states_sent": 4, "states_dropped": 1, "states_reordered": 2}


def test_fault_injection_drops_about_the_asked_fraction():
    link = _RecordingLink()
    sender = FaultyStateSender(link, drop=0.3, reorder=0.0, rng=random.Random(1))
    for n in range(10_000):
        sender.send(n.to_bytes(2, "little"))
    # Binomial(10000, 0.3): standard deviation 46, so +-250 is more than 5 sigma.
    assert 2750 <= sender.counters["states_dropped"] <= 3250
    assert len(link.sent) == 10_000 - sender.counters["states_dropped"]


@pytest.mark.parametrize(("rate_hz", "steps"), [(1000.0, 1), (100.0, 10), (50.0, 20),
                                                 (0.5, 2000)])
def test_steps_per_state(rate_hz, steps):
    assert steps_per_state(1 * MS, rate_hz) == steps


@pytest.mark.parametrize("rate_hz", [70.0, 300.0, 2000.0])
def test_a_state_rate_that_does_not_divide_the_integration_rate_is_refused(rate_hz):
    with pytest.raises(ValueError, match="does not divide the integration rate 1000 Hz"):
        steps_per_state(1 * MS, rate_hz)


# --- the process, behind a UdpLink on loopback ------------------------------------------------


@dataclasses.dataclass
class Run:
    """What the test's bridge saw of one fake_vessel run."""

    states: list  # (arrival monotonic ns, Datagram)
    heartbeats: list
    link_counters: dict
    returncode: int
    stdout: list
    stderr: str

    @property
    def summary(self):
        return json.loads(self.stdout[-1])


def _run_fake_vessel(keys, *args, answer=lambda datagram: None, duration_s):
    """Run fake_vessel against a UdpLink; ``answer(state datagram)`` -> (Command, flags), raw
    bytes to send from the link's socket, or None.

    ``keys``: (key file, KeyRing) for protocol v2, None for v1 (--allow-unauthenticated).
    The process is killed by PID if anything goes wrong or it overruns.
    """
    key_args = ["--allow-unauthenticated"] if keys is None else ["--key-file", str(keys[0])]
    with UdpLink(("127.0.0.1", 0), timeout_ns=1000 * MS,
                 keys=None if keys is None else keys[1]) as link:
        command = [sys.executable, "-m", "mass_control.bridge.fake_vessel", "--bridge",
                   f"127.0.0.1:{link.address[1]}", "--duration", str(duration_s), *key_args,
                   *args]
        process = subprocess.Popen(command, cwd=REPO, stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True)
        try:
            ready, _, _ = select.select([process.stdout], [], [], STARTUP_TIMEOUT_S)
            assert ready, "fake_vessel printed nothing"
            first = process.stdout.readline().strip()
            assert first.startswith("fake_vessel: listening on 127.0.0.1:"), first
            states, heartbeats = [], []
            deadline = time.monotonic() + duration_s + STARTUP_TIMEOUT_S
            while time.monotonic() < deadline:
                exited = process.poll() is not None
                now_ns = time.monotonic_ns()
                for datagram in link.receive(now_ns):
                    if datagram.kind == Kind.STATE:
                        states.append((now_ns, datagram))
                        reply = answer(datagram)
                        if isinstance(reply, bytes):
                            link.send(reply)
                        elif reply is not None:
                            link.send_command(datagram.stamp_ns, *reply)
                    else:
                        heartbeats.append(datagram)
                if exited:
                    break
                time.sleep(0.0005)
            stdout, stderr = process.communicate(timeout=STARTUP_TIMEOUT_S)
        finally:
            with contextlib.suppress(ProcessLookupError):
                process.kill()
            process.wait(timeout=STARTUP_TIMEOUT_S)
        counters = dict(link.counters)
    return Run(states, heartbeats, counters, process.returncode, [first, *stdout.splitlines()],
               stderr)


def test_states_arrive_in_real_time_and_a_surge_command_accelerates_the_vessel(
        scenario, tmp_path, vessel_keys):
    log_path = tmp_path / "vessel.npz"
    run = _run_fake_vessel(vessel_keys, "--state-rate", "50", "--summary", "--log", str(log_path),
                           answer=lambda datagram: (SURGE, 0), duration_s=2)
    assert run.returncode == 0, run.stderr
    stamps = np.array([datagram.stamp_ns for _, datagram in run.states])
    # 2000 steps of 1 ms, a STATE every 20th: samples 0, 20, ..., 1980. Loopback loses none.
    assert len(stamps) == 100
    assert set(np.diff(stamps)) == {20 * MS}  # nominal sample times, not wake-up times
    arrivals = np.array([arrival for arrival, _ in run.states])
    # The vessel's clock is this host's monotonic clock: a state never arrives before its
    # sample time, and normally within a few ms (10 ms allows for a loaded machine).
    assert np.all(arrivals >= stamps)
    assert np.median(arrivals - stamps) < 10 * MS
    assert abs((arrivals[-1] - arrivals[0]) / 1e9 - 1.98) < 0.15  # real time, not faster
    assert all(datagram.flags == 0 for _, datagram in run.states)
    # 10 N from (almost) t = 0: the surge speed at the last sample (t = 1.98 s) is the
    # offline one to within the 0-2 ms the first command takes to arrive (about 0.1 %).
    expected = _plant_states(scenario, (10.0, 0.0, 0.0), 1980)[-1]
    last = run.states[-1][1].payload
    assert last.u == pytest.approx(expected[3], rel=0.01)
    assert last.u > 0.65 and last.x == pytest.approx(expected[0], rel=0.01)
    summary = run.summary
    assert (summary["steps"], summary["states_sent"], summary["commands_accepted"]) == (
        2000, 100, 100)
    assert summary["command_timeouts"] == 0 and summary["link"]["accepted"] == 100
    log = np.load(log_path)
    # Seconds of the integer-ns vessel clock, as mass_sim.timing.stamp_to_seconds computes them.
    np.testing.assert_array_equal(log["t_s"], np.arange(100) * 20 * MS / 1e9)
    # The wrench held over the step after each sample: the surge command from sample 1 on.
    np.testing.assert_array_equal(log["tau_body"][1:], [[10.0, 0.0, 0.0]] * 99)
    # What was sent is the logged NED state: pose, yaw wrapped, body velocities.
    for (_, datagram), eta, eta_dot in zip(run.states, log["eta"], log["eta_dot"]):
        u, v, r = body_from_earth(eta[2], tuple(eta_dot))
        assert datagram.payload == State(eta[0], eta[1], wrap_to_pi(eta[2]), u, v, r)


def test_without_a_valid_command_the_vessel_stays_nearly_at_rest(vessel_keys):
    # Commands in the wrong frames (ENU/FLU flag to a NED vessel) are refused, not applied.
    run = _run_fake_vessel(vessel_keys, "--state-rate", "50", "--summary",
                           answer=lambda datagram: (SURGE, FLAG_ENU_FLU), duration_s=1)
    assert run.returncode == 0, run.stderr
    assert len(run.states) == 50
    # Only the Eq. 29 disturbance acts: offline it gives < 2e-4 m/s and 1.4e-3 rad/s in 1 s,
    # against 0.36 m/s that the refused 10 N would have given.
    for _, datagram in run.states:
        assert math.hypot(datagram.payload.u, datagram.payload.v) < 0.005
        assert abs(datagram.payload.r) < 0.005
    summary = run.summary
    assert (summary["frame_mismatch"], summary["commands_accepted"]) == (50, 0)
    # Heartbeats at t = 0, 0.2, ..., 0.8 s.
    assert len(run.heartbeats) == summary["heartbeats_sent"] == 5


def test_the_wrench_drops_to_zero_a_command_timeout_after_the_last_command(tmp_path, vessel_keys):
    log_path = tmp_path / "vessel.npz"
    first_stamp = {}

    def answer_for_half_a_second(datagram):
        first = first_stamp.setdefault("ns", datagram.stamp_ns)
        return (SURGE, 0) if datagram.stamp_ns - first < 500 * MS else None

    run = _run_fake_vessel(vessel_keys, "--state-rate", "50", "--summary", "--log", str(log_path),
                           "--command-timeout", "0.2", answer=answer_for_half_a_second,
                           duration_s=1.5)
    assert run.returncode == 0, run.stderr
    log = np.load(log_path)
    t_s, surge = log["t_s"], log["tau_body"][:, 0]
    # The last command answers the sample at 0.48 s and is held for 0.2 s after it arrives
    # (0.481 s on loopback; 0.72 s allows 40 ms for this test to answer on a busy machine).
    assert np.all(surge[(t_s > 0.0) & (t_s <= 0.68)] == 10.0)
    assert np.all(log["tau_body"][t_s >= 0.72] == 0.0)
    assert run.summary["command_timeouts"] == 1
    speed = np.array([datagram.payload.u for _, datagram in run.states])
    # Accelerating while commanded, then slowly decelerating under damping only.
    assert speed[34] > 0.25 and np.all(np.diff(speed[36:]) < 0.0)


def test_enu_frames_send_flag_bit_0_and_the_converted_pose(tmp_path, vessel_keys):
    log_path = tmp_path / "vessel.npz"
    # FLU: 10 N forward and +1 N m about up, i.e. turning to port (counter-clockwise).
    turn_left = Command(surge=10.0, sway=0.0, yaw=1.0)
    run = _run_fake_vessel(vessel_keys, "--state-rate", "50", "--frames", "enu", "--log",
                           str(log_path), answer=lambda datagram: (turn_left, FLAG_ENU_FLU),
                           duration_s=1)
    assert run.returncode == 0, run.stderr
    assert len(run.states) == 50
    assert all(datagram.flags == FLAG_ENU_FLU for _, datagram in run.states)
    assert run.heartbeats and all(datagram.flags == FLAG_ENU_FLU for datagram in run.heartbeats)
    first, last = run.states[0][1].payload, run.states[-1][1].payload
    # At rest at the NED origin heading north: ENU yaw pi/2 (north is 90 deg from east).
    assert first.yaw == pytest.approx(math.pi / 2.0, abs=1e-12)
    # It moved north (ENU y) and turned counter-clockwise (ENU yaw up, r > 0 about up).
    assert last.y > 0.1 and abs(last.x) < 0.01
    assert last.yaw > math.pi / 2.0 + 0.1 and last.r > 0.2
    log = np.load(log_path)
    # In NED/FRD the same run turns clockwise-negative and the wrench has N = -1.
    assert log["eta"][-1, 2] < -0.1
    np.testing.assert_array_equal(log["tau_body"][1:], [[10.0, 0.0, -1.0]] * 49)
    for (_, datagram), eta, eta_dot in zip(run.states, log["eta"], log["eta_dot"]):
        ned = State(eta[0], eta[1], eta[2], *body_from_earth(eta[2], tuple(eta_dot)))
        # The vessel wraps the NED yaw before converting: round-off of one subtraction.
        np.testing.assert_allclose(dataclasses.astuple(datagram.payload),
                                   dataclasses.astuple(swap_state_frames(ned)), rtol=0,
                                   atol=1e-12)


def test_fault_injection_drops_and_reorders_states_and_the_link_rejects_the_late_ones(vessel_keys):
    run = _run_fake_vessel(vessel_keys, "--state-rate", "100", "--drop", "0.2", "--reorder", "0.2",
                           "--seed", "3", "--summary", duration_s=1)
    assert run.returncode == 0, run.stderr
    summary = run.summary
    assert summary["states_sent"] + summary["states_dropped"] == 100
    assert 5 <= summary["states_dropped"] <= 40 and 5 <= summary["states_reordered"] <= 40
    # Every reordered state arrives after a newer one and is rejected as replayed.
    assert len(run.states) == summary["states_sent"] - summary["states_reordered"]
    assert run.link_counters["replayed"] == summary["states_reordered"]
    stamps = [datagram.stamp_ns for _, datagram in run.states]
    assert stamps == sorted(stamps) and len(set(stamps)) == len(stamps)


def test_a_bad_state_rate_exits_2_with_a_clear_message():
    result = subprocess.run(
        [sys.executable, "-m", "mass_control.bridge.fake_vessel", "--bridge", "127.0.0.1:9",
         "--state-rate", "70"], cwd=REPO, capture_output=True, text=True, timeout=60,
        check=False)
    assert result.returncode == 2
    assert "--state-rate 70 Hz does not divide the integration rate 1000 Hz" in result.stderr
    assert "Traceback" not in result.stderr and result.stdout == ""


# --- authentication and shutdown -------------------------------------------------------------


def _fake_vessel_exits(*args):
    return subprocess.run([sys.executable, "-m", "mass_control.bridge.fake_vessel", "--bridge",
                           "127.0.0.1:9", "--duration", "0.1", *args], cwd=REPO,
                          capture_output=True, text=True, timeout=60, check=False)


def test_unsigned_forged_and_bit_flipped_commands_are_counted_and_never_applied(vessel_keys):
    ring = vessel_keys[1]
    forger = Signer(Key(ring.signing.key_id, bytes(32)))  # the right key id, a guessed key
    genuine = Signer(ring.signing)
    sent = {"forged": 0, "unsigned": 0, "bit_flipped": 0}

    def attack(datagram):
        reason = list(sent)[datagram.sequence % 3]
        sent[reason] += 1
        if reason == "forged":
            return encode_command(0, datagram.stamp_ns, SURGE, 0, forger)
        if reason == "unsigned":
            return encode_command(0, datagram.stamp_ns, SURGE)
        flipped = bytearray(encode_command(0, datagram.stamp_ns, SURGE, 0, genuine))
        flipped[30] ^= 0x01  # a bit of the surge value (bytes 29-36), in transit
        return bytes(flipped)

    run = _run_fake_vessel(vessel_keys, "--state-rate", "50", "--summary", answer=attack,
                           duration_s=1)
    assert run.returncode == 0, run.stderr
    summary = run.summary
    assert len(run.states) == 50 and sum(sent.values()) == 50
    assert (summary["protocol"], summary["key_ids"]) == (2, [1])
    assert {reason: summary["rejected"][reason] for reason in sent} == sent
    assert summary["commands_received"] == summary["commands_accepted"] == 0
    assert summary["datagrams_received"] == 50  # the test sent nothing else
    assert max(abs(datagram.payload.u) for _, datagram in run.states) < 0.005  # not moved


def test_unauthenticated_speaks_version_1_and_warns():
    run = _run_fake_vessel(None, "--state-rate", "50", "--summary",
                           answer=lambda datagram: (SURGE, 0), duration_s=0.5)
    assert run.returncode == 0, run.stderr
    assert "fake_vessel: warning: running UNAUTHENTICATED (protocol v1)" in run.stderr
    assert len(run.states) == 25 and all(d.key_id is None for _, d in run.states)
    assert run.summary["protocol"] == 1 and run.summary["commands_accepted"] == 25


def test_no_key_is_refused_in_one_line(tmp_path, vessel_keys):
    readable = tmp_path / "shared.key"
    readable.write_text(vessel_keys[0].read_text())
    readable.chmod(0o644)
    cases = {(): "no key: give --key-file",
             ("--key-file", str(readable)): "accessible by group or others (mode 0644)",
             ("--key-file", str(tmp_path / "none")): "does not exist",
             ("--key-file", str(vessel_keys[0]), "--allow-unauthenticated"): "not both"}
    for args, message in cases.items():
        result = _fake_vessel_exits(*args)
        assert result.returncode == 2, (args, result.stderr)
        [line] = result.stderr.splitlines()
        assert line.startswith("fake_vessel: error: ") and message in line, line
        assert result.stdout == ""


@pytest.mark.parametrize("signals", [1, 2])
def test_sigint_once_or_twice_exits_cleanly_with_the_summary(vessel_keys, signals):
    process = subprocess.Popen(
        [sys.executable, "-m", "mass_control.bridge.fake_vessel", "--bridge", "127.0.0.1:9",
         "--key-file", str(vessel_keys[0]), "--summary"], cwd=REPO, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        ready, _, _ = select.select([process.stdout], [], [], STARTUP_TIMEOUT_S)
        assert ready and process.stdout.readline().startswith("fake_vessel: listening on")
        time.sleep(0.3)
        for _ in range(signals):
            process.send_signal(signal.SIGINT)
            time.sleep(0.001)
        stdout, stderr = process.communicate(timeout=STARTUP_TIMEOUT_S)
    finally:
        with contextlib.suppress(ProcessLookupError):
            process.kill()
        process.wait(timeout=STARTUP_TIMEOUT_S)
    assert process.returncode in (0, 130), stderr
    assert "Traceback" not in stderr and stderr == "", stderr
    [line] = stdout.splitlines()
    summary = json.loads(line)
    assert summary["steps"] > 200 and summary["protocol"] == 2
