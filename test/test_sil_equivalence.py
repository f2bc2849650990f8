"""Lockstep over DDS equals the offline ``simulate``: all three laws, both presets, whole runs.

Each test runs ``sil`` as a user does (separate node processes, a recorded bag, the
evaluation from the bag alone) and compares it with the offline loop of the same scenario,
computed here. Tolerances: 1e-9 relative on every metric (1e-12 absolute near zero), the
CST chattering index 1e-7 over short runs (docs/bags.md: one-ulp changes of the interpolated
reference move it by up to 7e-9); a divergence time within one step (1 ms) and the same
reason. Over 100 s CST's discrete sliding mode (k1 |s|^1/2 sign(s) with |s| ~ 1e-6) carries
the ulp-level differences of the ROS path (interpolated reference, quaternion yaw, body
velocities) further: measured 2026-12-15, 4.7e-5 on its chattering index and 3.6e-9 on its
mean |e|; it is held to 1e-4 and 1e-8 there, the TDE laws to 1e-9 (they agree to 4e-12).
"""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from ros_harness import REPO, child_env

from mass_control.analysis.summary import run_summary
from mass_control.bag.run import read_bag_run
from mass_control.laws import LAW_NAMES
from mass_control.scenario import load_scenario
from mass_control.simulate import simulate_law

YAW_ACROSS_PI = REPO / "test" / "data" / "yaw_across_pi.yaml"


def sil(*args, timeout):
    return subprocess.run([sys.executable, "-m", "mass_control.sil", *args], cwd=REPO,
                          env=child_env(), capture_output=True, text=True, timeout=timeout,
                          stdin=subprocess.DEVNULL, check=False)


def assert_metrics_equal(run, offline, rel_all=1e-9, rel_chattering=1e-7):
    assert run["bounded"] == offline["bounded"] and run["steps"] == offline["steps"]
    for key, block in offline.items():
        if isinstance(block, dict):
            rel = rel_chattering if key == "chattering" else rel_all
            for axis, value in block.items():
                if value is None:
                    assert run[key][axis] is None, (run["law"], key, axis)
                else:
                    assert run[key][axis] == pytest.approx(value, rel=rel, abs=1e-12), \
                        (run["law"], key, axis)


@pytest.mark.slow
@pytest.mark.timeout(1500)
def test_lockstep_equals_simulate_for_every_law_over_100_s_of_preset_paper(tmp_path):
    result = sil("--laws", ",".join(LAW_NAMES), "--duration", "100", "--out",
                 str(tmp_path / "run"), "--json", timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    runs = {run["law"]: run for run in json.loads(result.stdout)["runs"]}
    scenario = load_scenario("paper")
    for law in LAW_NAMES:
        offline = run_summary(simulate_law(scenario, law, duration_s=100.0))
        assert offline["bounded"] and offline["steps"] == 100_000
        if law == "cst":
            assert_metrics_equal(runs[law], offline, rel_all=1e-8, rel_chattering=1e-4)
        else:
            assert_metrics_equal(runs[law], offline)


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_preset_paper_literal_diverges_in_lockstep_when_and_why_simulate_does(tmp_path):
    """Found by a user: the diverged run's evaluation ended in a traceback (NaN odometry)."""
    result = sil("--laws", ",".join(LAW_NAMES), "--scenario", "paper_literal", "--duration",
                 "100", "--out", str(tmp_path / "run"), "--json", timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "Traceback" not in result.stderr
    runs = {run["law"]: run for run in json.loads(result.stdout)["runs"]}
    scenario = load_scenario("paper_literal")
    for law in LAW_NAMES:
        offline = simulate_law(scenario, law)
        assert not offline.bounded
        assert runs[law]["bounded"] is False
        assert runs[law]["diverged_at_s"] == pytest.approx(offline.diverged_at_s, abs=1e-3)
        assert runs[law]["divergence_reason"].split(" = ")[0] == \
            offline.divergence_reason.split(" = ")[0]
        # The plant published no non-finite state, and said why it stopped.
        bag = read_bag_run(tmp_path / "run" / law, "paper_literal")
        assert np.isfinite(bag.series.eta).all() and np.isfinite(bag.series.eta_dot).all()


def test_yaw_error_across_pi_is_continuous_and_equal_in_lockstep_and_offline(tmp_path):
    """Found by reading: the ROS path moved psi_d next to the measured yaw, so once
    |e_psi| > pi its error jumped by 2 pi and lockstep no longer equalled offline."""
    laws = ("st_tde", "ast_tde")
    result = sil("--laws", ",".join(laws), "--scenario", str(YAW_ACROSS_PI), "--duration",
                 "12", "--out", str(tmp_path / "run"), "--json", timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    runs = {run["law"]: run for run in json.loads(result.stdout)["runs"]}
    scenario = load_scenario(str(YAW_ACROSS_PI))
    for law in laws:
        offline = simulate_law(scenario, law)
        offline_error = offline.series.tracking_error()[:, 2]
        assert offline_error.max() > np.pi + 0.1  # the scenario does what it is meant to
        assert_metrics_equal(runs[law], run_summary(offline))
        recorded = read_bag_run(tmp_path / "run" / law).series.tracking_error()[:, 2]
        assert np.abs(np.diff(recorded)).max() < 0.01  # no 2 pi jump
        np.testing.assert_allclose(recorded, offline_error, rtol=0, atol=1e-9)


@pytest.mark.slow
def test_realtime_sil_metrics_are_on_the_run_time_axis_and_agree_with_offline(tmp_path):
    """Found by a user: realtime bags are stamped with wall time and the "after 10 s" window
    was counted from 1970, so RMS e after 10 s held the whole transient (3-9 times the
    offline value). On the run's own axis (t = 0 at the plant's first step) a realtime CST
    run agrees with offline within what timing jitter allows: Eq. 32 within 1 %, RMS error
    after 10 s within 10 %, max |U| within 2 % (issue bounds; the wrench of a late answer is
    applied one step later than offline, so the runs are not equal)."""
    result = sil("--laws", "cst", "--mode", "realtime", "--duration", "30", "--out",
                 str(tmp_path / "run"), "--json", timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    [run] = json.loads(result.stdout)["runs"]
    bag = read_bag_run(tmp_path / "run" / "cst", "paper")
    assert bag.series.t_s[0] == pytest.approx(0.0, abs=2e-3)
    assert bag.series.t_s[-1] == pytest.approx(30.0, abs=0.1)
    offline = run_summary(simulate_law(load_scenario("paper"), "cst", duration_s=30.0))
    for axis in ("x", "y", "psi"):
        assert run["effort_eq32"][axis] == pytest.approx(offline["effort_eq32"][axis], rel=0.01)
        assert run["rms_error_after_10s"][axis] == pytest.approx(
            offline["rms_error_after_10s"][axis], rel=0.10, abs=1e-3)
        assert run["max_abs_u"][axis] == pytest.approx(offline["max_abs_u"][axis], rel=0.02)


SEA_AND_SENSORS = REPO / "test" / "data" / "sea_rtk_late_lossy.yaml"


def _noise_of_every_step(scenario, steps):
    """The sensors' noise per step, independently of any run: the model fed the zero state
    (x_m = 0 + w + b exactly, psi_m the heading noise, u_m the body noise)."""
    sensor = scenario.make_sensor()
    zero = (0.0,) * 6
    noise = {}
    for step in range(steps):
        sample = sensor.measure(step, zero)
        if sample is not None:
            noise[step] = (sample.x, sample.y, sample.u, sample.v, sample.r)
    return noise


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_lockstep_in_a_sea_with_late_lossy_noisy_sensors_equals_simulate_noise_for_noise(
        tmp_path):
    """Sea state 4, RTK noise, 3 steps latency, 5 % dropouts: the SIL's bags hold the truth,
    the evaluation uses it, its metrics equal the offline run's, and the published odometry
    minus the truth of 3 steps earlier is the seeded noise of each step (nothing of the
    sensors depends on the path)."""
    result = sil("--laws", "cst,ast_tde", "--scenario", str(SEA_AND_SENSORS), "--duration", "5",
                 "--out", str(tmp_path / "run"), "--json", timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    runs = {run["law"]: run for run in json.loads(result.stdout)["runs"]}
    scenario = load_scenario(str(SEA_AND_SENSORS))
    for law in ("cst", "ast_tde"):
        assert runs[law]["measured_on"] == "truth"
        offline = run_summary(simulate_law(scenario, law, duration_s=5.0))
        assert offline["disturbance_rms"]["x"] > 1.0  # the sea acts (calm: 0.5 N)
        assert_metrics_equal(runs[law], offline, rel_all=1e-9, rel_chattering=1e-6)

    from mass_control.bag.reader import BagReader
    from mass_control.messages.convert import ns_from_time, odometry_sample
    noise = _noise_of_every_step(scenario, 5000)
    with BagReader(tmp_path / "run" / "ast_tde") as bag:
        samples = {"odom": {}, "plant/ground_truth": {}}
        for item in bag.messages([bag.find_topic(t).name for t in samples]):
            stamp = ns_from_time(item.message.header.stamp)
            samples[item.topic.lstrip("/")].setdefault(stamp // 1_000_000,
                                                       odometry_sample(item.message))
    odom, truth = samples["odom"], samples["plant/ground_truth"]
    _assert_the_bag_holds_the_sea(tmp_path / "run" / "ast_tde", scenario)
    _assert_the_plant_reports_what_it_applied(tmp_path / "run" / "ast_tde")
    assert len(truth) == 5000
    assert set(odom) == set(noise)  # the same steps lost (3 for latency, ~5 % dropped)
    assert 0.03 * 5000 < 5000 - len(odom) < 0.07 * 5000
    for step, (dx, dy, *_rest) in noise.items():
        delayed = truth[step - 3]
        assert odom[step].x - delayed.x == pytest.approx(dx, abs=1e-12)
        assert odom[step].y - delayed.y == pytest.approx(dy, abs=1e-12)


def _assert_the_bag_holds_the_sea(bag_path, scenario):
    """The environment topics at 50 Hz; environment/wrench + Eq. 29 at the recorded truth is
    plant/disturbance; wind and current flow downwind (waves and wind from the north, so to
    the south: north component < 0), at the sea state's scaled means."""
    from mass_control.bag.reader import BagReader
    from mass_control.messages.convert import ns_from_time, odometry_sample
    from mass_sim.environment.sea_state import sea_state
    from mass_sim.measurement import measurement_from_odometry
    topics = {"environment/wrench": {}, "environment/wind": {}, "environment/current": {},
              "environment/wave_elevation": {}, "plant/disturbance": {},
              "plant/ground_truth": {}}
    with BagReader(bag_path) as bag:
        assert bag.find_topic("environment/wave_elevation").msgtype == \
            "geometry_msgs/msg/PointStamped"
        for item in bag.messages([bag.find_topic(t).name for t in topics]):
            stamp = ns_from_time(item.message.header.stamp)
            topics[item.topic.lstrip("/")].setdefault(stamp, item.message)
    assert len(topics["environment/wrench"]) == pytest.approx(5 * 50, abs=2)
    disturbance = scenario.plant.build_plant().disturbance
    for stamp, message in topics["environment/wrench"].items():
        eta, eta_dot = measurement_from_odometry(
            odometry_sample(topics["plant/ground_truth"][stamp]), None)
        eq29 = disturbance.force_earth(stamp / 1e9, eta[2], eta_dot)
        total = topics["plant/disturbance"][stamp].wrench
        assert message.wrench.force.x + eq29[0] == pytest.approx(total.force.x, abs=1e-9)
        assert message.wrench.torque.z + eq29[2] == pytest.approx(total.torque.z, abs=1e-9)
    state = sea_state(4)
    scale = math.sqrt(scenario.plant.vessel.scale)
    wind = np.array([[m.vector.x, m.vector.y] for m in topics["environment/wind"].values()])
    current = np.array([[m.vector.x, m.vector.y]
                        for m in topics["environment/current"].values()])
    assert np.all(wind[:, 0] < 0.0) and np.all(current[:, 0] < 0.0)
    assert np.mean(np.hypot(*current.T)) == pytest.approx(state.current_speed_mps / scale,
                                                          rel=0.5)
    elevation = [m.point.z for m in topics["environment/wave_elevation"].values()]
    assert 0.0 < np.std(elevation) < state.hs_m / scenario.plant.vessel.scale


def _assert_the_plant_reports_what_it_applied(bag_path):
    """plant/applied_wrench only where the plant held something else than the answer to the
    previous sample: in lockstep never (every wrench answers its own sample, across lost
    samples too), so the bags carry no extra 1 kHz stream."""
    from mass_control.bag.reader import BagReader
    with BagReader(bag_path) as bag:
        summary = bag.find_topic("plant/applied_wrench")
        assert summary is None or summary.count == 0
