"""The plant, reference and controller executables from a colcon install, over real DDS."""

import time

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros_harness import TopicRecorder, output, run_installed, series_from_messages

from mass_control.analysis.metrics import run_metrics
from mass_control.scenario import load_scenario
from mass_control.simulate import simulate_law

KEEP_ALL = QoSProfile(depth=20000, reliability=ReliabilityPolicy.RELIABLE)


@pytest.mark.parametrize("law", ["cst", "st_tde", "ast_tde"])
def test_lockstep_run_equals_the_offline_simulation(nodes, domain_id, law):
    """10 simulated seconds across three processes: same states and Eq. 32 as simulate."""
    recorder = TopicRecorder(domain_id, {"odom": (Odometry, KEEP_ALL),
                                         "wrench": (WrenchStamped, KEEP_ALL)})
    try:
        # One horizon for the whole run, as sil does: a starved reference node cannot fall
        # behind the lockstep plant.
        nodes.start("reference", "reference", "--ros-args", "-p", "use_sim_time:=true",
                    "-p", "horizon:=11.0", "-p", "publish_rate_hz:=0.05")
        nodes.start("controller", "controller", "--ros-args", "-p", "use_sim_time:=true",
                    "-p", f"law:={law}", "-p", "autostart:=true")
        recorder.wait_for_publishers("wrench", 1, timeout=30)
        nodes.start("plant", "plant", "--ros-args", "-p", "mode:=lockstep",
                    "-p", "duration:=10.0", "-p", "wait_for_subscribers:=2")
        assert nodes.wait("plant", timeout=240) == 0, nodes.log("plant")
        recorder.wait_for("wrench", 10_000, timeout=10)
    finally:
        recorder.close()
    scenario = load_scenario("paper")
    stamps, ros = series_from_messages(recorder.messages["odom"], recorder.messages["wrench"],
                                       scenario.trajectory)
    offline = simulate_law(scenario, law, duration_s=10.0).series
    assert stamps == [k * 1_000_000 for k in range(10_000)]
    # Round-off only: the messages carry doubles exactly; yaw goes through a quaternion and
    # the reference through a quintic Hermite interpolant (<= 2.6e-12 m/s^2, docs/bags.md).
    assert np.abs(ros.eta - offline.eta).max() < 1e-9
    assert np.abs(ros.eta_dot - offline.eta_dot).max() < 1e-9
    ros_metrics, offline_metrics = run_metrics(ros), run_metrics(offline)
    for key in ("effort_eq32", "effort_eq32_body", "mean_abs_u", "mean_abs_e"):
        for axis, value in offline_metrics[key].items():
            assert ros_metrics[key][axis] == pytest.approx(value, rel=1e-9), (key, axis)


@pytest.mark.parametrize(("executable", "arguments", "named"), [
    ("controller", ["-p", "law:=pid"], "law"),
    ("controller", ["-p", "law:=cst", "-p", "k1:=[-1.0, 1.0, 1.0]"], "k1"),
    ("controller", ["-p", "law:=st_tde", "-p", "Mbar:=[0.07, 0.0, 0.06]"], "Mbar"),
    ("controller", ["-p", "law:=ast_tde", "-p", "adaptation:=magic"], "adaptation"),
    ("plant", ["-p", "rate_hz:=0.0"], "rate_hz"),
    ("plant", ["-p", "rate_hz:=-5.0"], "rate_hz"),
    ("plant", ["-p", "mode:=fast"], "mode"),
    ("plant", ["-p", "answer_grace:=-0.001"], "answer_grace"),
    ("controller", ["-p", "law:=cst", "-p", "realtime_priority:=-1"], "realtime_priority"),
    ("plant", ["-p", "initial_eta:=[1.0, 2.0]"], "initial_eta"),
    ("reference", ["-p", "point_spacing:=0.0"], "point_spacing"),
])
def test_bad_parameter_exits_non_zero_naming_it(colcon_install, domain_id, executable,
                                                arguments, named):
    result = run_installed(colcon_install, executable, "--ros-args", *arguments,
                           domain_id=domain_id)
    assert result.returncode == 2, output(result)
    assert f"{named}" in result.stderr and "error" in result.stderr, output(result)
    assert "Traceback" not in result.stderr, output(result)


def test_params_file_reaches_the_controller(colcon_install, domain_id, tmp_path):
    params = tmp_path / "bad_gains.yaml"
    params.write_text("/**:\n  ros__parameters:\n    law: st_tde\n"
                      "    Mbar: [0.07, -0.1, 0.06]\n")
    result = run_installed(colcon_install, "controller", "--ros-args", "--params-file",
                           str(params), domain_id=domain_id)
    assert result.returncode == 2, output(result)
    assert "st_tde.Mbar[1]" in result.stderr, output(result)


def test_a_realtime_plant_started_after_its_start_time_refuses_to_run(colcon_install,
                                                                       domain_id):
    """Found under load (issue 12): a plant that came up after the run's t = 0 published
    stamps behind every reference horizon, and no wrench ever answered them."""
    past = round(time.time() - 5.0, 3)
    result = run_installed(colcon_install, "plant", "--ros-args", "-p", "mode:=realtime",
                           "-p", "duration:=1.0", "-p", f"start_time:={past}",
                           "-p", "realtime_priority:=0", domain_id=domain_id)
    assert result.returncode == 1, output(result)
    assert "after start_time" in result.stderr and "Traceback" not in result.stderr, \
        output(result)
