"""Node processes started and stopped by PID: what ``sil`` (and benchmarks) run.

A node is started as the installed executable next to the running one when there is one
(``<prefix>/lib/mass_control/<exe>``, as ``ros2 run`` would), else as ``python -m <module>``.
Each process logs to a file; stopping sends SIGINT (a node ignores it if a terminal's Ctrl-C
already stopped it: docs/nodes.md, "Stopping"), then SIGKILL after a grace period.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import signal
import socket
import subprocess
import sys
from pathlib import Path
from typing import IO

from mass_sim.interrupt import STOP_SIGNALS

MODULES = {
    "plant": "mass_control.nodes.plant",
    "controller": "mass_control.nodes.controller",
    "reference": "mass_control.nodes.reference",
    "recorder": "mass_control.nodes.recorder",
    "foxglove": "mass_control.nodes.foxglove",
    "viz": "mass_control.nodes.viz",
}


def node_command(executable: str) -> list[str]:
    """The command that starts ``executable`` (installed sibling, or the module)."""
    sibling = Path(sys.argv[0]).resolve().parent / executable
    if sibling.is_file() and os.access(sibling, os.X_OK):
        return [str(sibling)]
    return [sys.executable, "-m", MODULES[executable]]


def isolated_environment(domain_id: int) -> dict[str, str]:
    """This process's environment on DDS domain ``domain_id``, discovery on this host only."""
    env = dict(os.environ)
    env.pop("_ROS_WHEELS_BOOTSTRAP_COMPLETE", None)  # breaks imports without its LD path
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    return env


PR_SET_PDEATHSIG = 1  # linux/prctl.h


def _prepare_child() -> None:
    """In the child, before exec: take the stop signals again (the parent blocks them while
    it starts a child), and SIGINT it (a clean node shutdown) if the process that started it
    dies, so that a killed ``sil`` leaves no node behind (Linux; elsewhere the caller's own
    stop is all there is)."""
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGINT)
    except (OSError, AttributeError):
        pass


def port_unavailable(port: int) -> str | None:
    """Why the Foxglove server could not listen on 127.0.0.1:``port`` (None: it can)."""
    if not 0 < port < 65536:
        return "a TCP port is 1..65535"
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind(("127.0.0.1", port))
        except OSError as error:
            return f"cannot listen there ({error.strerror})"
    return None


def stop_process(process: subprocess.Popen, grace_s: float = 10.0) -> int | None:
    """SIGINT, then SIGKILL after ``grace_s``; returns the exit code."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=grace_s)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=5.0)
    return process.returncode


class NodeGroup:
    """The node processes of one run; :meth:`stop_all` leaves none behind."""

    def __init__(self, domain_id: int, log_dir: Path) -> None:
        self.env = isolated_environment(domain_id)
        self.log_dir = log_dir
        self.processes: dict[str, subprocess.Popen] = {}
        self._logs: dict[str, IO[str]] = {}

    def start(self, label: str, executable: str, *ros_args: str) -> subprocess.Popen:
        """Start ``executable --ros-args <ros_args>``; output to ``<log_dir>/<label>.log``."""
        self.log_dir.mkdir(parents=True, exist_ok=True)
        log = open(self.log_dir / f"{label}.log", "w")  # noqa: SIM115 (closed in stop())
        command = [*node_command(executable), "--ros-args", *ros_args]
        # A Ctrl-C while Popen runs would leave a started child that stop_all() does not
        # know: the signal waits until the child is in self.processes.
        blocked = signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
        try:
            process = subprocess.Popen(command, env=self.env, stdout=log,
                                       stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                       preexec_fn=_prepare_child)
            self.processes[label], self._logs[label] = process, log
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        return process

    def log(self, label: str) -> str:
        """What the process printed so far."""
        return (self.log_dir / f"{label}.log").read_text(errors="replace")

    def stop(self, label: str, grace_s: float = 10.0) -> int | None:
        """SIGINT, then SIGKILL after ``grace_s``; returns the exit code."""
        code = stop_process(self.processes[label], grace_s)
        self._logs[label].close()
        return code

    def stop_all(self) -> None:
        """Stop every process still running, the last started first."""
        for label in reversed(list(self.processes)):
            self.stop(label)
