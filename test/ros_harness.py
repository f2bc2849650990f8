"""Running the package the way a ROS user does: a colcon install, node processes, DDS.

Every process gets its own ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, runs
under a hard timeout, and is killed by PID when the test ends (SIGINT first, then SIGKILL:
rclpy processes may ignore SIGTERM).
"""

from __future__ import annotations

import itertools
import os
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from rclpy.serialization import deserialize_message

from mass_control.analysis.series import RunSeries
from mass_control.messages.convert import ns_from_time, odometry_sample, wrench_vector
from mass_control.reference.trajectory import Trajectory
from mass_control.ros.background_node import BackgroundNode
from mass_control.ros.processes import stop_process
from mass_sim.measurement import command_from_body_wrench, measurement_from_odometry

REPO = Path(__file__).resolve().parents[1]
PKG = "mass_control"
#: The bags the real rosbag2 wrote (its own test data): ../shared from the repo root, read
#: only (shared/README.md).
ROSBAG2_BAGS = REPO.parent / "shared" / "data" / "rosbag2"
VENV_BIN = Path(sys.executable).parent  # not resolved: the venv's bin/, where colcon is
COLCON = VENV_BIN / "colcon"
_domains = itertools.count()


def unique_domain_id() -> int:
    """A domain id in 10..99 that differs between calls and between concurrent test runs."""
    return 10 + (os.getpid() * 13 + next(_domains) * 7) % 90


def child_env(domain_id: int | None = None) -> dict[str, str]:
    """Environment for child processes: venv first on PATH, isolated DDS traffic."""
    env = dict(os.environ)
    env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)  # breaks imports without its LD path
    env["PATH"] = os.pathsep.join([str(VENV_BIN), env.get("PATH", "")])
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    return env


def output(proc: subprocess.CompletedProcess) -> str:
    """Exit code, stdout and stderr, for assertion messages."""
    return (f"exit code {proc.returncode}\n--- stdout ---\n{proc.stdout}\n"
            f"--- stderr ---\n{proc.stderr}")


def colcon_build(root: Path) -> Path:
    """Build the package with colcon in ``root``/ws (src/mass_control -> repo); install base."""
    ws = root / "ws"
    (ws / "src").mkdir(parents=True)
    (ws / "src" / PKG).symlink_to(REPO, target_is_directory=True)
    install = root / "install"
    cmd = [str(COLCON), "--log-base", str(root / "log"), "build", "--base-paths", "src",
           "--build-base", str(root / "build"), "--install-base", str(install),
           "--event-handlers", "console_cohesion+"]
    proc = subprocess.run(cmd, cwd=ws, env=child_env(), capture_output=True, text=True,
                          timeout=240, stdin=subprocess.DEVNULL, check=False)
    if proc.returncode != 0:
        raise RuntimeError(f"colcon build failed: {cmd}\n{output(proc)}")
    warm_up(install)
    return install


# Runs that call the compiled kernels of the plant (calm and at sea, with a sensor model)
# and of each law behind its limits, with the nodes' argument types (docs/nodes.md).
WARM_UP_RUNS = (("--duration", "0.1", "--sea-state", "4", "--sensors", "gnss"),
                ("--duration", "0.1"))


def warm_up(install: Path) -> None:
    """Compile the install's kernels into its numba cache once, as the first run after a
    build does (about 20 s here, docs/nodes.md): a node test then starts as every later
    start does, whichever test comes first."""
    for args in WARM_UP_RUNS:
        proc = run_installed(install, "simulate", "--law", "all", *args, "--json",
                             timeout=300)
        if proc.returncode != 0:
            raise RuntimeError(f"warm-up run of simulate {args} failed:\n{output(proc)}")


def installed_env(install: Path, domain_id: int | None = None) -> dict[str, str]:
    """What sourcing install/setup.bash gives: the package on PYTHONPATH and
    AMENT_PREFIX_PATH (the venv is on AMENT_PREFIX_PATH too, for the message packages)."""
    prefix = install / PKG
    env = child_env(domain_id)
    site = sorted(prefix.glob("lib/python3*/site-packages"))
    if not site:
        raise RuntimeError(f"no lib/python3*/site-packages under {prefix}")
    env["PYTHONPATH"] = os.pathsep.join(p for p in [str(site[0]), env.get("PYTHONPATH", "")]
                                        if p)
    env["AMENT_PREFIX_PATH"] = os.pathsep.join(
        p for p in [str(prefix), sys.prefix, env.get("AMENT_PREFIX_PATH", "")] if p)
    return env


def executable(install: Path, name: str) -> Path:
    """``install/mass_control/lib/mass_control/<name>``: what ``ros2 run`` executes."""
    return install / PKG / "lib" / PKG / name


def run_installed(install: Path, name: str, *args: str, domain_id: int | None = None,
                  timeout: float = 60) -> subprocess.CompletedProcess:
    """Run an installed executable to completion (hard timeout) and capture its output."""
    return subprocess.run([str(executable(install, name)), *args],
                          env=installed_env(install, domain_id), capture_output=True, text=True,
                          timeout=timeout, stdin=subprocess.DEVNULL, check=False)


class NodeProcesses:
    """Node processes of one test, all stopped by PID at the end."""

    def __init__(self, install: Path, domain_id: int, log_dir: Path) -> None:
        self.install, self.domain_id, self.log_dir = install, domain_id, log_dir
        self.procs: dict[str, subprocess.Popen] = {}

    def start(self, label: str, name: str, *args: str) -> subprocess.Popen:
        """Start ``name`` with ``args``; stdout+stderr go to ``<log_dir>/<label>.log``."""
        log = open(self.log_dir / f"{label}.log", "w")  # noqa: SIM115 (closed with the process)
        proc = subprocess.Popen([str(executable(self.install, name)), *args],
                                env=installed_env(self.install, self.domain_id), stdout=log,
                                stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        proc.log_file = log
        self.procs[label] = proc
        return proc

    def log(self, label: str) -> str:
        """What the process printed so far."""
        return (self.log_dir / f"{label}.log").read_text()

    def wait(self, label: str, timeout: float) -> int:
        """Wait for a process to exit by itself; kill it and fail after ``timeout``."""
        try:
            return self.procs[label].wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.stop(label)
            raise AssertionError(f"{label} did not exit within {timeout} s:\n"
                                 f"{self.log(label)}") from None

    def stop(self, label: str) -> None:
        """SIGINT, then SIGKILL after 5 s."""
        proc = self.procs[label]
        stop_process(proc, grace_s=5.0)
        proc.log_file.close()

    def stop_all(self) -> None:
        """Stop every process still running."""
        for label in list(self.procs):
            self.stop(label)


class ReceivedMessages(Sequence):
    """Messages kept as the serialized bytes that arrived, decoded when first read.

    Decoding in the subscription's callback cost the test process so much that, on a loaded
    CI machine, its reader fell more than the writers' 1000 samples behind a lockstep plant
    and lost 26 odometry samples (2026-12-15); taking bytes keeps it up."""

    def __init__(self, kind: type) -> None:
        self.kind = kind
        self.raw: list[bytes] = []
        self._decoded: list = []

    def __len__(self) -> int:
        return len(self.raw)

    def __getitem__(self, index: int | slice):  # as a list: a message or a list of them
        received = len(self.raw)  # the subscription may append meanwhile
        self._decoded.extend(deserialize_message(data, self.kind)
                             for data in self.raw[len(self._decoded):received])
        return self._decoded[index]

    def __eq__(self, other: object) -> bool:
        return list(self) == other

    __hash__ = None


class TopicRecorder(BackgroundNode):
    """An in-process rclpy node (own context and domain) keeping every message it receives."""

    def __init__(self, domain_id: int, topics: dict[str, tuple[type, object]]) -> None:
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        super().__init__("test_recorder", domain_id)
        self.messages = {topic: ReceivedMessages(kind) for topic, (kind, _) in topics.items()}
        for topic, (kind, qos) in topics.items():
            self.node.create_subscription(kind, topic, self.messages[topic].raw.append, qos,
                                          raw=True)
        self.start()

    def wait_for(self, topic: str, count: int, timeout: float) -> list:
        """Block until ``count`` messages arrived on ``topic`` (or ``timeout`` passed)."""
        end = time.monotonic() + timeout
        while len(self.messages[topic]) < count and time.monotonic() < end:
            time.sleep(0.02)
        return self.messages[topic]

    def wait_for_publishers(self, topic: str, count: int, timeout: float) -> None:
        """Block until ``count`` publishers of ``topic`` are known, then let matching settle."""
        end = time.monotonic() + timeout
        while self.node.count_publishers(topic) < count:
            if time.monotonic() > end:
                raise AssertionError(f"no {count} publisher(s) of {topic} within {timeout} s")
            time.sleep(0.05)
        time.sleep(0.5)  # the writer side matches the reader about as fast; give it margin



def statuses(recorder: TopicRecorder, name: str) -> list:
    """The DiagnosticStatus entries called ``name`` the recorder got on /diagnostics, in order."""
    return [status for array in recorder.messages["/diagnostics"] for status in array.status
            if status.name == name]


def latest_values(recorder: TopicRecorder, name: str) -> dict[str, str] | None:
    """The key/values of the newest status called ``name`` (None before the first)."""
    found = statuses(recorder, name)
    return {kv.key: kv.value for kv in found[-1].values} if found else None


def series_from_messages(odometry: list, wrenches: list,
                         trajectory: Trajectory) -> tuple[list[int], RunSeries]:
    """A RunSeries from recorded odometry and wrenches (matched by stamp, duplicates dropped)."""
    odom_by_stamp = {ns_from_time(m.header.stamp): m for m in odometry}
    wrench_by_stamp = {ns_from_time(m.header.stamp): m for m in wrenches}
    stamps = sorted(set(odom_by_stamp) & set(wrench_by_stamp))
    eta, eta_dot, u_earth, previous = [], [], [], None
    for stamp in stamps:
        position, velocity = measurement_from_odometry(
            odometry_sample(odom_by_stamp[stamp]), previous)
        previous = position[2]
        eta.append(position)
        eta_dot.append(velocity)
        u_earth.append(command_from_body_wrench(position[2],
                                                wrench_vector(wrench_by_stamp[stamp])))
    t_s = np.array(stamps) / 1e9
    references = [trajectory.sample(t) for t in t_s]
    zeros = np.zeros((len(stamps), 3))
    return stamps, RunSeries(t_s=t_s, eta=np.array(eta), eta_dot=np.array(eta_dot),
                             eta_d=np.array([r[0] for r in references]),
                             eta_d_dot=np.array([r[1] for r in references]),
                             u_earth=np.array(u_earth), sliding_surface=zeros, k1=zeros,
                             k2=zeros)
