"""Fault injection over DDS, against installed executables (docs/reliability.md).

Each case asserts what must happen (zero wrench, a fault with its reason on /diagnostics,
a clean recovery) and what must not (a non-finite or stale command, a jump on recovery).
The controller is driven sample by sample by the test, which plays the vessel.
"""

import math
import signal
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros_harness import NodeProcesses, TopicRecorder, latest_values, statuses, unique_domain_id
from trajectory_msgs.msg import MultiDOFJointTrajectory

from mass_control.controller.core import ControllerCore
from mass_control.controller.guard import OdometryGuard
from mass_control.controller.limits import DEFAULT_LIMITS
from mass_control.messages.cdr import OdometryEncoder
from mass_control.messages.convert import ns_from_time, reference_points, trajectory_message
from mass_control.reference.horizon import ReferenceHorizon, horizon_points
from mass_control.ros.qos import CONTROL_QOS, REFERENCE_QOS
from mass_control.scenario import load_scenario
from mass_sim.measurement import OdometrySample

KEEP_ALL = QoSProfile(depth=20000, reliability=ReliabilityPolicy.RELIABLE)
MS = 1_000_000
ODOM_TIMEOUT_S = 0.3
FRAMES = ("world_ned", "base_link_frd")
FIELDS = ("x", "y", "qx", "qy", "qz", "qw", "u", "v", "r")
CONTROLLER, PLANT = "mass_control: controller", "mass_control: plant"


def good_sample(k: int) -> OdometrySample:
    """A ship moving along x at 0.5 m/s, heading 0.1 rad, near the reference's start."""
    qz, qw = math.sin(0.05), math.cos(0.05)
    return OdometrySample(0.005 * k, 1.0, 0.0, 0.0, qz, qw, 0.5, 0.0, 0.01)


class Vessel:
    """The test's side of the controller: reference, odometry in, wrenches and status out."""

    def __init__(self, processes: NodeProcesses, domain_id: int, law: str) -> None:
        self.recorder = TopicRecorder(domain_id, {"wrench": (WrenchStamped, KEEP_ALL),
                                                  "/diagnostics": (DiagnosticArray, KEEP_ALL)})
        node = self.recorder.node
        self.odom = node.create_publisher(Odometry, "odom", CONTROL_QOS)
        reference = node.create_publisher(MultiDOFJointTrajectory, "reference", REFERENCE_QOS)
        self.scenario = load_scenario("paper")
        points = horizon_points(self.scenario.trajectory, 0, 100 * MS, 1200)
        message = trajectory_message(points, *FRAMES)
        reference.publish(message)
        self.horizon_points = reference_points(message)
        self.encoder = OdometryEncoder(*FRAMES)
        self.law = law
        self.stamp_ns = 1_000 * MS
        processes.start("controller", "controller", "--ros-args", "-p", f"law:={law}",
                        "-p", "autostart:=true", "-p", f"odom_timeout:={ODOM_TIMEOUT_S}")
        self.recorder.wait_for_publishers("wrench", 1, timeout=40)
        deadline = time.monotonic() + 30
        while self.odom.get_subscription_count() < 1:
            assert time.monotonic() < deadline, processes.log("controller")
            time.sleep(0.05)
        time.sleep(0.5)

    def send(self, sample: OdometrySample, encoder: OdometryEncoder | None = None,
             stamp_ns: int | None = None) -> WrenchStamped:
        """Publish one odometry, return the wrench answering it (by stamp)."""
        if stamp_ns is None:
            self.stamp_ns += 10 * MS
            stamp_ns = self.stamp_ns
        self.odom.publish((encoder or self.encoder).encode(stamp_ns, sample))
        deadline = time.monotonic() + 10
        while True:
            for wrench in reversed(self.recorder.messages["wrench"]):
                if ns_from_time(wrench.header.stamp) == stamp_ns:
                    return wrench
            assert time.monotonic() < deadline, f"no wrench answered stamp {stamp_ns}"
            time.sleep(0.002)

    def fresh_answer(self, sample: OdometrySample, stamp_ns: int):
        """What a controller starting at this sample commands: the no-jump reference."""
        core = ControllerCore(self.scenario.make_law(self.law), DEFAULT_LIMITS,
                              OdometryGuard(*FRAMES, round(ODOM_TIMEOUT_S * 1e9)))
        core.horizon = ReferenceHorizon(self.horizon_points)
        return core.on_odometry(stamp_ns, *FRAMES, sample, 0).tau_body

    def mark(self) -> int:
        """The number of controller statuses so far: :meth:`wait_status` looks after it."""
        return len(statuses(self.recorder, CONTROLLER))

    def wait_status(self, predicate, since: int, timeout: float = 5.0):
        """The first status published after ``since`` that satisfies ``predicate``."""
        deadline = time.monotonic() + timeout
        while True:
            for status in statuses(self.recorder, CONTROLLER)[since:]:
                if predicate(status):
                    return status
            assert time.monotonic() < deadline, [s.message for s in
                                                 statuses(self.recorder, CONTROLLER)[-5:]]
            time.sleep(0.02)

    def warm_up(self, samples: int = 5) -> None:
        for k in range(samples):
            self.send(good_sample(k))


def wrench_tuple(wrench: WrenchStamped):
    return (wrench.wrench.force.x, wrench.wrench.force.y, wrench.wrench.torque.z)


@pytest.fixture(scope="module")
def vessel(colcon_install, tmp_path_factory):
    processes = NodeProcesses(colcon_install, unique_domain_id(),
                              tmp_path_factory.mktemp("faults"))
    link = Vessel(processes, processes.domain_id, "ast_tde")
    yield link
    link.recorder.close()
    processes.stop_all()


def assert_recovers_without_a_jump(vessel: Vessel) -> None:
    mark = vessel.mark()
    sample = good_sample(40)
    wrench = vessel.send(sample)
    expected = vessel.fresh_answer(sample, vessel.stamp_ns)
    assert wrench_tuple(wrench) == pytest.approx(expected, rel=1e-12, abs=1e-12)
    assert any(abs(value) > 0 for value in expected)
    vessel.wait_status(lambda s: s.level == b"\x00" and s.message == "active", mark)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("field", FIELDS)
def test_non_finite_odometry_gives_zero_and_a_named_fault(vessel, field, bad):
    vessel.warm_up()
    mark = vessel.mark()
    fields = {name: getattr(good_sample(5), name) for name in FIELDS}
    wrench = vessel.send(OdometrySample(**{**fields, field: bad}))
    assert wrench_tuple(wrench) == (0.0, 0.0, 0.0)
    status = vessel.wait_status(lambda s: s.level == b"\x02", mark)
    assert f"non-finite {field}" in status.message
    assert_recovers_without_a_jump(vessel)


@pytest.mark.parametrize(("fault", "sample"), [
    ("stamp_backwards", lambda v: dict(stamp_ns=v.stamp_ns - 5 * MS)),
    ("wrong_frame", lambda v: dict(encoder=OdometryEncoder("map", "base_link"))),
])
def test_stamp_backwards_or_wrong_frame_gives_zero_and_recovers(vessel, fault, sample):
    vessel.warm_up()
    mark = vessel.mark()
    wrench = vessel.send(good_sample(6), **sample(vessel))
    assert wrench_tuple(wrench) == (0.0, 0.0, 0.0)
    assert fault in vessel.wait_status(lambda s: s.level == b"\x02", mark).message
    assert_recovers_without_a_jump(vessel)


def test_odometry_stopped_for_twice_the_timeout_then_resumed(vessel):
    vessel.warm_up()
    mark = vessel.mark()
    stopped_at = time.monotonic()
    last_command = len(vessel.recorder.messages["wrench"])
    time.sleep(2 * ODOM_TIMEOUT_S)
    status = vessel.wait_status(lambda s: "odometry_timeout" in s.message, mark)
    zeros = vessel.recorder.messages["wrench"][last_command:]
    assert zeros and all(wrench_tuple(w) == (0.0, 0.0, 0.0) for w in zeros)
    assert status.level == b"\x02" and time.monotonic() - stopped_at < 10
    vessel.stamp_ns += 2 * round(ODOM_TIMEOUT_S * 1e9)  # the stamps show the gap as well
    assert_recovers_without_a_jump(vessel)


def test_no_command_is_ever_non_finite(vessel):
    """Over every case of this module (runs last): every published wrench is finite."""
    wrenches = vessel.recorder.messages["wrench"]
    assert len(wrenches) > 100
    assert all(math.isfinite(v) for w in wrenches for v in wrench_tuple(w))


# --- whole processes dying ---------------------------------------------------------------


def first_command_after(recorder: TopicRecorder, index: int, timeout: float) -> int | None:
    """The index of the first non-zero wrench at or after ``index`` (waiting up to
    ``timeout`` [s] for it), or None."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        wrenches = recorder.messages["wrench"]
        for k in range(index, len(wrenches)):
            if any(abs(v) > 0 for v in wrench_tuple(wrenches[k])):
                return k
        time.sleep(0.02)
    return None


def test_plant_killed_then_restarted(nodes, domain_id):
    """Kill -9 the plant: zero wrench within odom_timeout + one watchdog period (+ scheduling
    margin); a new plant: the controller recovers and commands again.

    The starts are waited for with deadlines, not fixed sleeps: under load a plant's start
    (imports, discovery) took more than 3 s, and a machine stall can make the controller
    answer a burst of late samples with zero (each has passed its reference horizon)."""
    recorder = TopicRecorder(domain_id, {"wrench": (WrenchStamped, KEEP_ALL),
                                         "/diagnostics": (DiagnosticArray, KEEP_ALL)})
    try:
        nodes.start("reference", "reference")
        nodes.start("controller", "controller", "--ros-args", "-p", "law:=st_tde",
                    "-p", "autostart:=true", "-p", f"odom_timeout:={ODOM_TIMEOUT_S}")
        recorder.wait_for_publishers("wrench", 1, timeout=40)
        nodes.start("plant", "plant", "--ros-args", "-p", "mode:=realtime")
        commanding = first_command_after(recorder, 0, timeout=40)
        assert commanding is not None, nodes.log("controller") + nodes.log("plant")
        recorder.wait_for("wrench", commanding + 500, timeout=40)
        nodes.procs["plant"].send_signal(signal.SIGKILL)
        killed_at = time.monotonic()
        count = len(recorder.messages["wrench"])
        deadline = killed_at + 10
        zero_at = zero_index = None
        while zero_at is None and time.monotonic() < deadline:
            for k in range(count, len(recorder.messages["wrench"])):
                if wrench_tuple(recorder.messages["wrench"][k]) == (0.0, 0.0, 0.0):
                    zero_at, zero_index = time.monotonic(), k
                    break
            time.sleep(0.002)
        nodes.stop("plant")
        assert zero_at is not None, "the controller never zeroed its command"
        nodes.start("plant2", "plant", "--ros-args", "-p", "mode:=realtime")
        recovered = first_command_after(recorder, zero_index, timeout=40)
        deadline = time.monotonic() + 10
        while (statuses(recorder, CONTROLLER)[-1].message != "active"
               and time.monotonic() < deadline):
            time.sleep(0.05)
    finally:
        recorder.close()
    print(f"plant killed: zero wrench after {zero_at - killed_at:.3f} s")  # docs/reliability
    assert zero_at - killed_at < ODOM_TIMEOUT_S + 0.02 + 0.15
    assert recovered is not None, nodes.log("controller") + nodes.log("plant2")
    seen = statuses(recorder, CONTROLLER)
    assert any("odometry_timeout" in s.message for s in seen)
    assert seen[-1].message == "active", [s.message for s in seen[-5:]]


def test_controller_killed_plant_applies_zero(nodes, domain_id):
    recorder = TopicRecorder(domain_id, {"odom": (Odometry, KEEP_ALL),
                                         "/diagnostics": (DiagnosticArray, KEEP_ALL)})
    try:
        nodes.start("reference", "reference")
        nodes.start("controller", "controller", "--ros-args", "-p", "law:=cst",
                    "-p", "autostart:=true")
        nodes.start("plant", "plant", "--ros-args", "-p", "mode:=realtime",
                    "-p", "wait_for_subscribers:=2")
        recorder.wait_for("odom", 2000, timeout=40)
        assert latest_values(recorder, PLANT)["wrench_timeouts"] == "0"
        nodes.procs["controller"].send_signal(signal.SIGKILL)
        time.sleep(2.5)
        status = latest_values(recorder, PLANT)
        odometry = recorder.messages["odom"]
    finally:
        recorder.close()
    assert status["wrench_timeouts"] == "1" and status["command"] == "zero (wrench timed out)"
    assert all(math.isfinite(o.twist.twist.linear.x) for o in odometry)


def test_nan_wrench_flood_leaves_the_plant_finite_and_counted(nodes, domain_id):
    recorder = TopicRecorder(domain_id, {"odom": (Odometry, KEEP_ALL),
                                         "/diagnostics": (DiagnosticArray, KEEP_ALL)})
    flood = recorder.node.create_publisher(WrenchStamped, "wrench", KEEP_ALL)
    try:
        nodes.start("plant", "plant", "--ros-args", "-p", "mode:=realtime",
                    "-p", "wait_for_subscribers:=1")
        recorder.wait_for("odom", 200, timeout=40)
        bad = WrenchStamped()
        bad.header.frame_id = "base_link_frd"
        sent = 0
        for k in range(2000):  # about 1 kHz, as fast as a controller would publish
            bad.wrench.force.x = math.nan if k % 2 else math.inf
            bad.wrench.torque.z = -math.inf
            flood.publish(bad)
            sent += 1
            time.sleep(0.001)
        time.sleep(2.5)  # two more plant reports
        counted = int(latest_values(recorder, PLANT)["non_finite_wrenches"])
        odometry = list(recorder.messages["odom"])
    finally:
        recorder.close()
    values = np.array([[o.pose.pose.position.x, o.pose.pose.position.y,
                        o.twist.twist.linear.x, o.twist.twist.angular.z] for o in odometry])
    assert len(values) > 1000 and np.isfinite(values).all()
    # Keep-last 10 on the plant's wrench subscription drops most of a burst (653 of 3000
    # sent in bursts of 100 in one run); at 1 kHz nearly all arrive, and all that arrive
    # are counted.
    assert 0.9 * sent <= counted <= sent, (counted, sent)
