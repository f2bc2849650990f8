"""Campaign commands and Dask processes for the tests: own sessions, hard timeouts, stopped
by process group id."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

from ros_harness import REPO


def campaign_env() -> dict[str, str]:
    """The environment of a child that imports this worktree's package."""
    return {**os.environ, "PYTHONPATH": str(REPO)}


def start(args: list[str], log: Path | None = None) -> subprocess.Popen:
    """``python -m <args>`` from the repository, in a session of its own."""
    out = subprocess.PIPE if log is None else open(log, "w")  # noqa: SIM115 (child's)
    return subprocess.Popen([sys.executable, "-m", *args], cwd=REPO, env=campaign_env(),
                            stdout=out, stderr=subprocess.PIPE if log is None else out,
                            stdin=subprocess.DEVNULL, text=True, start_new_session=True)


def stop(process: subprocess.Popen) -> None:
    """Kill the process's whole group (its session) if it still runs."""
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGKILL)
    process.wait(timeout=10)


def run_campaign(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    """``python -m mass_control.campaign <args>`` to the end, killed after ``timeout``."""
    process = start(["mass_control.campaign", *args])
    try:
        stdout, stderr = process.communicate(timeout=timeout)
    finally:
        stop(process)
    return subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr)


def free_port() -> int:
    """A TCP port free on this host now."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def write_spec(path: Path, text: str) -> Path:
    """A spec file with ``text``."""
    path.write_text(text)
    return path
