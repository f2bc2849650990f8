"""Ctrl-C for every executable (issue 12): exit 0 or 130, no traceback, nothing left running.

Each executable is started as a user starts it (the colcon-installed executable, or
``python -m``), in a session of its own, on a DDS domain of its own (this host only). Once it
is up and working, the whole process group gets SIGINT, as a terminal sends it: once, or
twice 30 ms apart (a launcher forwarding it again). Both variants of one executable run at
the same time. Node executables exit 0 (a stop is their normal end), commands 130 (they were
interrupted mid-run); neither stream may hold a traceback, a KeyboardInterrupt or rclpy's
"context is invalid" (a log after shutdown), and no process of the group may outlive it.
"""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest
from bag_damage import mcap_file, sil_messages, write_bag
from ros_harness import (
    REPO,
    ROSBAG2_BAGS,
    child_env,
    executable,
    installed_env,
    unique_domain_id,
)

from mass_control.bag.reader import read_messages
from mass_control.ros.background_node import BackgroundNode

TALKER = ROSBAG2_BAGS / "talker.mcap"
FORBIDDEN = ("Traceback", "KeyboardInterrupt", "context is invalid", "Failed to publish")
SECOND_SIGNAL_AFTER_S = 0.03
READY_TIMEOUT_S = 150.0
EXIT_TIMEOUT_S = 90.0
MAIN_CPU_S = 3.0  # CPU seconds after which a command is past its imports, whatever the load
SIGTERM_BIT = 1 << (signal.SIGTERM - 1)


def free_udp_port() -> int:
    """A UDP port on 127.0.0.1 that nothing listens on now."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _proc_fields(pid: int) -> tuple[float, int]:
    """(CPU seconds used, mask of caught signals) of ``pid``, from /proc."""
    stat = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    cpu_s = (int(stat[11]) + int(stat[12])) / os.sysconf("SC_CLK_TCK")
    status = dict(line.split(":\t", 1) for line in
                  Path(f"/proc/{pid}/status").read_text().splitlines() if ":\t" in line)
    return cpu_s, int(status["SigCgt"], 16)


def group_members(pgid: int) -> list[str]:
    """``pid command`` of every process still in process group ``pgid``."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:  # it ended while we looked
            continue
        fields = text.rsplit(")", 1)[1].split()
        if int(fields[2]) == pgid:
            found.append(f"{stat.parent.name} {text.split(' (', 1)[1].split(')')[0]}")
    return found


@dataclass
class Run:
    """One started executable: its process, output files and what the test saw."""

    process: subprocess.Popen
    work: Path
    running_at_signal: bool = False
    leftovers: tuple[str, ...] = ()
    error: str = ""

    def text(self) -> str:
        """What it printed: stdout, then stderr."""
        return "".join((self.work / name).read_text(errors="replace")
                       for name in ("stdout.txt", "stderr.txt"))


@dataclass(frozen=True)
class Case:
    """How to start one executable, how to tell it is up, and its exit code when stopped."""

    name: str
    argv: Callable[[Path, dict], list[str]]  # (work dir, inputs) -> command line
    installed: bool  # the colcon-installed executable (else python -m, from the repo)
    ready: str  # "node:<name>", "out:<text>", "main" (a command's main is running), "sil"
    code: int

    def start(self, work: Path, inputs: dict, domain_id: int) -> Run:
        work.mkdir(parents=True)
        env = (installed_env(inputs["install"], domain_id) if self.installed
               else child_env(domain_id))
        stdout, stderr = work / "stdout.txt", work / "stderr.txt"
        with open(stdout, "w") as out, open(stderr, "w") as err:
            process = subprocess.Popen(self.argv(work, inputs), cwd=work if self.installed
                                       else REPO, env=env, stdout=out, stderr=err,
                                       stdin=subprocess.DEVNULL, start_new_session=True)
        return Run(process, work)

    def wait_until_up(self, run: Run, work: Path, domain_id: int) -> None:
        """Block until the executable is up and at work (AssertionError after a timeout)."""
        deadline = time.monotonic() + READY_TIMEOUT_S
        probe = BackgroundNode("shutdown_probe", domain_id) if self.ready.startswith(
            "node:") else None
        try:
            while not self._is_up(run, work, probe):
                if run.process.poll() is not None:
                    raise AssertionError(f"{self.name} exited by itself "
                                         f"({run.process.returncode}):\n{run.text()[-3000:]}")
                if time.monotonic() > deadline:
                    raise AssertionError(f"{self.name} not up within {READY_TIMEOUT_S} s:\n"
                                         f"{run.text()[-3000:]}")
                time.sleep(0.1)
        finally:
            if probe is not None:
                probe.close()
        time.sleep(1.0)  # from start-up into its loop: spinning, computing, recording

    def _is_up(self, run: Run, work: Path, probe: BackgroundNode | None) -> bool:
        kind, _, what = self.ready.partition(":")
        if kind == "node":
            return what in probe.node.get_node_names()
        if kind == "out":
            return what in run.text()
        if kind == "sil":  # the recorder has flushed some chunks of the run's bag
            return sum(f.stat().st_size for f in (work / "out" / "cst").glob("*.mcap")) > 200_000
        try:  # "main": its handlers installed (SIGTERM caught), or well past its imports
            cpu_s, caught = _proc_fields(run.process.pid)
        except OSError:
            return False
        return bool(caught & SIGTERM_BIT) or cpu_s >= MAIN_CPU_S


def _installed(name: str) -> Callable[..., list[str]]:
    def argv(inputs: dict, *args: str) -> list[str]:
        return [str(executable(inputs["install"], name)), *args]
    return argv


def _module(name: str) -> Callable[..., list[str]]:
    def argv(inputs: dict, *args: str) -> list[str]:
        return [sys.executable, "-m", name, *args]
    return argv


def _command_cases(name: str, module: str, args: Callable[[Path, dict], list[str]],
                   ready: str = "main", console: bool = True) -> list[Case]:
    """The command as its installed executable (if it has one) and as ``python -m``."""
    cases = [Case(f"-m {module}", lambda w, i: _module(module)(i, *args(w, i)), False, ready,
                  130)]
    if console:
        cases.insert(0, Case(name, lambda w, i: _installed(name)(i, *args(w, i)), True, ready,
                             130))
    return cases


def _node_case(name: str, args: Callable[[Path, dict], list[str]], ready: str = "") -> Case:
    return Case(name, lambda w, i: _installed(name)(i, *args(w, i)), True,
                ready or f"node:{name}", 0)


CASES = [
    _node_case("plant", lambda w, i: ["--ros-args", "-p", "mode:=realtime",
                                      "-p", "duration:=0.0"]),
    _node_case("controller", lambda w, i: ["--ros-args", "-p", "autostart:=true"]),
    _node_case("recorder", lambda w, i: ["--ros-args", "-p", f"output:={w / 'bag'}"]),
    Case("recorder, its topics not yet published",
         lambda w, i: _installed("recorder")(i, "--ros-args", "-p", f"output:={w / 'bag'}",
                                             "-p", "topics:=[odom]"), True, "node:recorder", 0),
    _node_case("reference", lambda w, i: []),
    _node_case("frame_adapter", lambda w, i: []),
    _node_case("vessel_bridge", lambda w, i: ["--ros-args", "-p",
                                              f"bind_port:={free_udp_port()}",
                                              "-p", "allow_unauthenticated:=true"]),
    _node_case("fake_vessel", lambda w, i: ["--bridge", f"127.0.0.1:{free_udp_port()}",
                                            "--allow-unauthenticated"],
               ready="out:listening on"),
    Case("replay", lambda w, i: _installed("replay")(i, str(TALKER), "--loop", "--wait", "0"),
         True, "out:subscriber(s)", 130),
    *_command_cases("simulate", "mass_control.simulate", lambda w, i: ["--duration", "100000"]),
    *_command_cases("evaluate", "mass_control.evaluate",
                    lambda w, i: [str(i["bag"])] * 3 + ["--out", str(w / "report")]),
    *_command_cases("sil", "mass_control.sil",
                    lambda w, i: ["--laws", "cst,ast_tde", "--duration", "100",
                                  "--out", str(w / "out")], ready="sil"),
    *_command_cases("reproduce", "mass_control.reproduce",
                    lambda w, i: ["--docs", str(w)], console=False),
    *_command_cases("environment", "mass_control.environment",
                    lambda w, i: ["realize", "--sea-state", "4", "--seed", "7", "--duration",
                                  "900000", "--dt", "0.25", "--out", str(w / "sea.csv")],
                    console=False),
    *_command_cases("recover", "mass_control.bag.recover",
                    lambda w, i: [str(i["damaged"](w))], console=False),
]


def signal_group(run: Run, times: int) -> None:
    """SIGINT to the whole group, ``times`` times; then wait for the exit (hard timeout)
    and note what of the group is left."""
    pgid = run.process.pid
    run.running_at_signal = run.process.poll() is None
    for index in range(times):
        if index:
            time.sleep(SECOND_SIGNAL_AFTER_S)
        try:
            os.killpg(pgid, signal.SIGINT)
        except ProcessLookupError:
            break
    try:
        run.process.wait(timeout=EXIT_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        run.error = f"still running {EXIT_TIMEOUT_S} s after SIGINT"
    run.leftovers = tuple(group_members(pgid))


def stop_everything(run: Run) -> None:
    """Whatever a failed test left of the group: SIGKILL, by group id."""
    if run.process.poll() is None or group_members(run.process.pid):
        with contextlib.suppress(ProcessLookupError):
            os.killpg(run.process.pid, signal.SIGKILL)
        run.process.wait(timeout=10)


@pytest.fixture(scope="module")
def inputs(colcon_install, tmp_path_factory):
    """The install, a recorded 20 s SIL bag, and a way to get a damaged copy of it."""
    base = tmp_path_factory.mktemp("shutdown_inputs")
    bag = write_bag(base / "bag", sil_messages(20.0))

    def damaged(work: Path) -> Path:
        copy = work / "damaged"
        copy.mkdir()
        data = mcap_file(bag).read_bytes()
        (copy / mcap_file(bag).name).write_bytes(data[:-2000])  # summary and footer lost
        return copy

    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"  # for the graph probes
    return {"install": colcon_install, "bag": bag, "damaged": damaged}


@pytest.fixture(scope="module")
def stopped(inputs, tmp_path_factory):
    """``stopped(case)``: {1: Run, 2: Run}, the case signalled once and twice, run side by
    side; computed once per case."""
    done: dict[str, dict[int, Run]] = {}

    def get(case: Case) -> dict[int, Run]:
        if case.name not in done:
            base = tmp_path_factory.mktemp("shutdown")
            domains = {times: unique_domain_id() for times in (1, 2)}
            runs = {times: case.start(base / f"x{times}", inputs, domains[times])
                    for times in (1, 2)}
            try:
                def stop(times: int) -> None:
                    try:
                        case.wait_until_up(runs[times], base / f"x{times}", domains[times])
                        signal_group(runs[times], times)
                    except AssertionError as error:
                        runs[times].error = str(error)

                threads = [threading.Thread(target=stop, args=(t,)) for t in runs]
                for thread in threads:
                    thread.start()
                for thread in threads:
                    thread.join()
            finally:
                for run in runs.values():
                    stop_everything(run)
            done[case.name] = runs
        return done[case.name]

    return get


def _params():
    for case in CASES:
        for times in (1, 2):
            yield pytest.param(case, times, id=f"{case.name}-{'once' if times == 1 else 'twice'}")


@pytest.mark.parametrize(("case", "times"), list(_params()))
def test_sigint_to_the_group_stops_it_cleanly(case, times, stopped):
    run = stopped(case)[times]
    assert not run.error, run.error
    text = run.text()
    if case.ready == "sil":  # the nodes' own output is in their log files
        text += "".join(log.read_text(errors="replace")
                        for log in sorted((run.work / "out" / "logs").rglob("*.log")))
    assert run.running_at_signal, f"{case.name} had finished before the signal"
    assert run.process.returncode == case.code, text[-3000:]
    assert [word for word in FORBIDDEN if word in text] == [], text[-3000:]
    assert run.leftovers == (), run.leftovers


@pytest.mark.parametrize("times", [1, 2])
def test_the_recorder_closes_its_bag_on_sigint(times, stopped):
    run = stopped(next(case for case in CASES if case.name == "recorder"))[times]
    assert (run.work / "bag" / "metadata.yaml").is_file()
    topics = {message[0] for message in read_messages(run.work / "bag")}
    assert "/rosout" in topics  # it records the graph's log, its own lines included


@pytest.mark.parametrize("times", [1, 2])
def test_an_interrupted_sil_keeps_a_readable_bag(times, stopped):
    """The law being run when Ctrl-C came: its recorder closed the bag (metadata.yaml,
    summary); the laws not started have no directory."""
    run = stopped(next(case for case in CASES if case.name == "sil"))[times]
    out = run.work / "out"
    assert (out / "cst" / "metadata.yaml").is_file()
    odometry = list(read_messages(out / "cst", ["odom"]))
    assert len(odometry) > 100
    assert not (out / "ast_tde").exists()
