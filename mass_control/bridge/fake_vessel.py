"""``fake_vessel``: the simulated ship behind the vessel UDP protocol, standing in for a real one.

``python -m mass_control.bridge.fake_vessel --bridge HOST:PORT [options]`` (docs/vessel-bridge.md).
The scenario's plant is integrated with RK4 at its dt on absolute monotonic deadlines, under
the latest valid COMMAND's body wrench (zero-order hold, zero after ``--command-timeout``,
re-rotated into the earth frame at every step). A STATE goes out every 1/``--state-rate``,
stamped with the vessel's monotonic clock at the sample; a HEARTBEAT every
``--heartbeat-period``. The link is signed (protocol v2) with the keys of ``--key-file``, or
unsigned (v1) with ``--allow-unauthenticated``, one of which must be given.
:class:`FakeVessel` is the simulation core, without socket or clock.
"""

from __future__ import annotations

import argparse
import json
import math
import random
import signal
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mass_control.bridge.keys import UNAUTHENTICATED_WARNING, link_keys
from mass_control.bridge.protocol import (
    FLAG_ENU_FLU,
    Command,
    Datagram,
    Kind,
    State,
    swap_command_frames,
    swap_state_frames,
)
from mass_control.bridge.udp_link import Address, UdpLink
from mass_sim.command_hold import CommandHold
from mass_sim.config_files import config_file, load_yaml_mapping
from mass_sim.kinematics import Vec3, body_from_earth, wrap_to_pi
from mass_sim.measurement import command_from_body_wrench
from mass_sim.scenario import PlantScenario, plant_scenario_from_mapping
from mass_sim.timing import NANOSECONDS, sleep_until
from mass_sim.validation import ConfigurationError

PROG = "fake_vessel"
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class FakeVessel:
    """The scenario's plant stepped by dt under a held body wrench (FRD); no socket, no clock.

    Its clock is ``time_ns`` = steps * dt since the start; step k integrates t_k -> t_{k+1}.
    """

    def __init__(self, scenario: PlantScenario, command_timeout_ns: int) -> None:
        self.plant = scenario.build_plant()
        self.dt_s = scenario.dt_s
        self.dt_ns = round(scenario.dt_s * NANOSECONDS)
        self.state = scenario.initial_state  # (x, y, psi, x_dot, y_dot, psi_dot), NED
        self.hold = CommandHold(command_timeout_ns)
        self.steps = 0

    @property
    def time_ns(self) -> int:
        """The vessel clock [ns since the start]: the time of the current state."""
        return self.steps * self.dt_ns

    def step(self) -> Vec3:
        """Integrate one dt with the held wrench; returns that body wrench [N, N, N m]."""
        tau_body = self.hold.command(self.time_ns)
        u_earth = command_from_body_wrench(self.state[2], tau_body)
        self.state = self.plant.step(self.steps * self.dt_s, self.state, u_earth, self.dt_s)
        self.steps += 1
        return tau_body

    def sample(self) -> State:
        """The current state as a NED/FRD STATE payload: yaw wrapped, body velocities."""
        x, y, psi = self.state[:3]
        u, v, r = body_from_earth(psi, self.state[3:])
        return State(x, y, wrap_to_pi(psi), u, v, r)


class FaultyStateSender:
    """Sends STATE datagrams through a link, dropping or reordering some on purpose.

    Each datagram is dropped with ``drop``; otherwise, if none is held, it is held back with
    ``reorder`` and sent right after the next datagram that is sent.
    """

    def __init__(self, link: UdpLink, drop: float, reorder: float, rng: random.Random) -> None:
        self.link, self.drop, self.reorder, self.rng = link, drop, reorder, rng
        self.counters = {"states_sent": 0, "states_dropped": 0, "states_reordered": 0}
        self._held: bytes | None = None

    def send(self, datagram: bytes) -> None:
        """Send (or drop, or hold back) one encoded STATE."""
        if self.rng.random() < self.drop:
            self.counters["states_dropped"] += 1
            return
        if self._held is None and self.rng.random() < self.reorder:
            self._held = datagram
            self.counters["states_reordered"] += 1
            return
        self._transmit(datagram)
        if self._held is not None:
            self._transmit(self._held)
            self._held = None

    def discard_held(self) -> None:
        """At the end of a run: a datagram still held back counts as dropped."""
        if self._held is not None:
            self._held = None
            self.counters["states_reordered"] -= 1
            self.counters["states_dropped"] += 1

    def _transmit(self, datagram: bytes) -> None:
        self.counters["states_sent"] += 1
        self.link.send(datagram)


@dataclass(frozen=True)
class LoopSettings:
    """The real-time loop's rates and frames; ``steps`` None runs until stopped."""

    steps: int | None
    steps_per_state: int
    heartbeat_period_ns: int
    enu_flu: bool


@dataclass
class SampleLog:
    """One row per STATE sample: t [s since start], eta, eta_dot (NED), the tau_body held."""

    rows: list[tuple[float, Vec3, Vec3, Vec3]] = field(default_factory=list)

    def write(self, path: Path) -> None:
        """np.savez: t_s (n,), eta (n, 3), eta_dot (n, 3), tau_body (n, 3)."""
        columns = list(zip(*self.rows)) if self.rows else [(), (), (), ()]
        t_s, eta, eta_dot, tau_body = (np.asarray(column, dtype=float) for column in columns)
        np.savez(path, t_s=t_s, eta=eta.reshape(-1, 3), eta_dot=eta_dot.reshape(-1, 3),
                 tau_body=tau_body.reshape(-1, 3))


def run_realtime(vessel: FakeVessel, link: UdpLink, sender: FaultyStateSender,
                 settings: LoopSettings, stopping: Callable[[], bool],
                 log: SampleLog) -> dict[str, int]:
    """Step, send, sleep to the next deadline, take commands; returns the loop's counters."""
    counters = {"late_steps": 0, "heartbeats_sent": 0, "commands_received": 0,
                "commands_accepted": 0, "heartbeats_received": 0, "frame_mismatch": 0,
                "unexpected_kind": 0}
    flags = FLAG_ENU_FLU if settings.enu_flu else 0
    start_ns = time.monotonic_ns()
    while not stopping() and (settings.steps is None or vessel.steps < settings.steps):
        stamp_ns = start_ns + vessel.time_ns
        sampled = vessel.steps % settings.steps_per_state == 0
        if sampled:
            state = vessel.sample()
            payload = swap_state_frames(state) if settings.enu_flu else state
            sender.send(link.encode_state(stamp_ns, payload, flags))
        if link.heartbeat_due(stamp_ns, settings.heartbeat_period_ns):
            link.send_heartbeat(stamp_ns, flags)
            counters["heartbeats_sent"] += 1
        if sleep_until(stamp_ns + vessel.dt_ns) > vessel.dt_ns:
            counters["late_steps"] += 1
        for datagram in link.receive(time.monotonic_ns()):
            _take(vessel, datagram, settings.enu_flu, counters)
        t_s, eta, eta_dot = vessel.time_ns / NANOSECONDS, vessel.state[:3], vessel.state[3:]
        tau_body = vessel.step()
        if sampled:
            log.rows.append((t_s, eta, eta_dot, tau_body))
    sender.discard_held()
    return counters


def _take(vessel: FakeVessel, datagram: Datagram, enu_flu: bool,
          counters: dict[str, int]) -> None:
    """Hand a COMMAND in the vessel's frames to the hold; count everything else.

    ``commands_received``: every COMMAND the link accepted; ``commands_accepted``: those
    applied (handed to the hold), i.e. less the ``frame_mismatch`` ones.
    """
    payload = datagram.payload
    if datagram.kind == Kind.HEARTBEAT:
        counters["heartbeats_received"] += 1
        return
    if not isinstance(payload, Command):
        counters["unexpected_kind"] += 1
        return
    counters["commands_received"] += 1
    if bool(datagram.flags & FLAG_ENU_FLU) != enu_flu:
        counters["frame_mismatch"] += 1
    else:
        command = swap_command_frames(payload) if enu_flu else payload
        vessel.hold.offer(datagram.stamp_ns, (command.surge, command.sway, command.yaw),
                          vessel.time_ns)
        counters["commands_accepted"] += 1


# --- command line ------------------------------------------------------------------------


def _address(text: str) -> Address:
    host, colon, port = text.rpartition(":")
    if not colon or not host or not port.isdigit() or int(port) > 65535:
        raise argparse.ArgumentTypeError(f"expected HOST:PORT, got {text!r}")
    return host, int(port)


def _float_type(allowed: str, ok: Callable[[float], bool]) -> Callable[[str], float]:
    """An argparse type: a float for which ``ok`` holds (NaN never does), else ``allowed``."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and ok(value)):
            raise argparse.ArgumentTypeError(f"expected {allowed}, got {text!r}")
        return value

    return parse


_POSITIVE = _float_type("a number > 0", lambda value: value > 0.0)
_NON_NEGATIVE = _float_type("a number >= 0", lambda value: value >= 0.0)
_PROBABILITY = _float_type("a probability in [0, 1]", lambda value: 0.0 <= value <= 1.0)


def build_parser() -> argparse.ArgumentParser:
    """The command line of ``fake_vessel``."""
    parser = argparse.ArgumentParser(
        prog=PROG, description="The simulated ship behind the vessel UDP protocol (no ROS).")
    parser.add_argument("--bind", type=_address, default=("127.0.0.1", 0), metavar="HOST:PORT",
                        help="local address (port 0: any free one; the first stdout line "
                             "says which); default 127.0.0.1:0")
    parser.add_argument("--bridge", type=_address, required=True, metavar="HOST:PORT",
                        help="where STATE and HEARTBEAT go; COMMANDs from elsewhere are dropped")
    parser.add_argument("--key-file", default="", metavar="PATH",
                        help="sign and authenticate the link (protocol v2) with these keys "
                             "(lines 'KEY_ID HEX64', mode 0600; python -m "
                             "mass_control.bridge.keys new PATH makes one)")
    parser.add_argument("--allow-unauthenticated", action="store_true",
                        help="run without a key: unsigned protocol v1, with a warning")
    parser.add_argument("--scenario", default="paper",
                        help="scenario preset or YAML path (its plant section); default paper")
    parser.add_argument("--state-rate", type=_POSITIVE, default=100.0,
                        metavar="HZ", help="STATE rate; must divide 1/dt exactly (default 100)")
    parser.add_argument("--duration", type=_NON_NEGATIVE, default=0.0,
                        metavar="S", help="run time [s]; 0: until SIGINT/SIGTERM (default)")
    parser.add_argument("--frames", choices=("ned", "enu"), default="ned",
                        help="ned: NED/FRD; enu: ENU pose, FLU velocities and commands, "
                             "flag bit 0 set (default ned)")
    parser.add_argument("--command-timeout", type=_POSITIVE, default=0.2, metavar="S",
                        help="zero wrench after this long without a valid COMMAND (0.2)")
    parser.add_argument("--heartbeat-period", type=_POSITIVE, default=0.2,
                        metavar="S", help="HEARTBEAT period [s] (default 0.2)")
    parser.add_argument("--link-timeout", type=_POSITIVE, default=0.5, metavar="S",
                        help="the bridge counts as gone after this long without a valid "
                             "datagram; in v1 the next one resyncs the sequence (default 0.5)")
    parser.add_argument("--drop", type=_PROBABILITY, default=0.0, metavar="P",
                        help="drop each outgoing STATE with probability P")
    parser.add_argument("--reorder", type=_PROBABILITY, default=0.0, metavar="P",
                        help="hold an outgoing STATE back behind the next with probability P")
    parser.add_argument("--seed", type=int, default=None, help="seed of the fault injection")
    parser.add_argument("--log", type=Path, default=None, metavar="PATH.npz",
                        help="write t_s, eta, eta_dot, tau_body (NED/FRD) of every STATE sample")
    parser.add_argument("--summary", action="store_true",
                        help="print one JSON line of counters at exit (datagrams and "
                             "commands received, applied, rejected by reason)")
    return parser


def steps_per_state(dt_ns: int, rate_hz: float) -> int:
    """Integration steps per STATE; ValueError unless ``rate_hz`` divides 1/dt exactly."""
    ratio = NANOSECONDS / (rate_hz * dt_ns)
    steps = round(ratio)
    if steps < 1 or abs(ratio - steps) > 1e-9 * ratio:
        integration_hz = NANOSECONDS / dt_ns
        examples = ", ".join(f"{integration_hz / n:g}" for n in (1, 2, 5, 10, 20))
        raise ValueError(f"--state-rate {rate_hz:g} Hz does not divide the integration rate "
                         f"{integration_hz:g} Hz (1/dt) exactly; use {integration_hz:g}/n Hz "
                         f"for a whole n >= 1, e.g. {examples}")
    return steps


class _StopFlag:
    """Set by SIGINT/SIGTERM (any number of them); the loop polls it once a step."""

    def __init__(self) -> None:
        self.raised = False

    def __call__(self) -> bool:
        return self.raised

    def handle(self, signum: int, frame: object) -> None:
        self.raised = True


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (2 for a bad option or key file, 1 if the socket
    cannot bind, 0 after the duration or a signal)."""
    stop = _StopFlag()
    for signum in STOP_SIGNALS:
        signal.signal(signum, stop.handle)
    try:
        return _run(argv, stop)
    finally:
        # Exiting: ignore further signals. Python's finalization would otherwise put back
        # SIG_DFL, and a second Ctrl-C during it would kill the process (exit -2).
        for signum in STOP_SIGNALS:
            signal.signal(signum, signal.SIG_IGN)


def _run(argv: list[str] | None, stop: _StopFlag) -> int:
    """:func:`main` once ``stop`` takes SIGINT and SIGTERM."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.bridge[1] == 0:
        parser.error("--bridge needs a port in 1..65535")
    try:
        scenario = plant_scenario_from_mapping(
            load_yaml_mapping(config_file("scenarios", args.scenario)).get("plant", {}),
            f"{args.scenario}.plant")
    except ConfigurationError as error:
        parser.error(str(error))
    vessel = FakeVessel(scenario, round(args.command_timeout * NANOSECONDS))
    try:
        per_state = steps_per_state(vessel.dt_ns, args.state_rate)
    except ValueError as error:
        parser.error(str(error))
    settings = LoopSettings(
        steps=round(args.duration / vessel.dt_s) if args.duration > 0.0 else None,
        steps_per_state=per_state,
        heartbeat_period_ns=round(args.heartbeat_period * NANOSECONDS),
        enu_flu=args.frames == "enu")
    try:
        keys = link_keys(args.key_file, args.allow_unauthenticated, key_file_name="--key-file",
                         allow_name="--allow-unauthenticated")
    except ConfigurationError as error:
        print(f"{PROG}: error: {error}", file=sys.stderr)
        return 2
    if keys is None:
        print(f"{PROG}: warning: {UNAUTHENTICATED_WARNING}", file=sys.stderr, flush=True)
    try:
        link = UdpLink(args.bind, args.bridge, keys=keys,
                       timeout_ns=round(args.link_timeout * NANOSECONDS))
    except OSError as error:
        print(f"{PROG}: error: cannot open the link (--bind {args.bind[0]}:{args.bind[1]}, "
              f"--bridge {args.bridge[0]}:{args.bridge[1]}): {error}", file=sys.stderr)
        return 1
    with link:
        host, port = link.address
        print(f"{PROG}: listening on {host}:{port}", flush=True)
        sender = FaultyStateSender(link, args.drop, args.reorder, random.Random(args.seed))
        log = SampleLog()
        counters = run_realtime(vessel, link, sender, settings, stop, log)
        if args.log is not None:
            log.write(args.log)
        if args.summary:
            print(json.dumps({"steps": vessel.steps, **counters, **sender.counters,
                              "command_timeouts": vessel.hold.timeouts,
                              "protocol": 1 if keys is None else 2,
                              "key_ids": [] if keys is None else keys.key_ids,
                              "datagrams_received": link.counters["received"],
                              "rejected": link.rejected(), "link": link.counters}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
