"""``sil``: the main job. For each law, plant + reference + controller + recorder as separate
processes on a DDS domain of their own (this host only), the controller activated over its
lifecycle services, the run recorded to a rosbag2 bag, then every bag evaluated.

    python -m mass_control.sil --laws cst,st_tde,ast_tde --mode lockstep --duration 100 \\
        --out runs/NAME [--odometry-rate HZ] [--scenario NAME] [--json] [--foxglove [PORT]]

Every node gets the scenario (``-p scenario:=NAME``) and nothing else of it: each builds its
own part through :mod:`mass_control.scenario`, so a lockstep run is the offline ``simulate``
run of the same scenario and odometry rate.

Writes ``<out>/<law>/`` (bag), ``<out>/logs/<law>/*.log`` (node output), and the report
(``<out>/report/report.md``, ``report.html``, figures, ``summary.json``); prints the
comparison table (or the ``simulate --json`` schema). Ctrl-C stops every process cleanly,
every bag finalized.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from mass_control.analysis.tables import comparison_table
from mass_control.bag.reader import BagError
from mass_control.evaluate import evaluate_to_report
from mass_control.laws import LAW_NAMES
from mass_control.ros.dds_profile import with_realtime_profile
from mass_control.ros.processes import NodeGroup, port_unavailable
from mass_control.ros.progress import progress_bar, show
from mass_control.ros.run_monitor import SilMonitor
from mass_control.scenario import add_override_arguments, load_scenario, override_values
from mass_sim.config_files import available
from mass_sim.interrupt import interruptible
from mass_sim.validation import ConfigurationError

STARTUP_TIMEOUT_S = 60.0
LOCKSTEP_MIN_RATE = 300.0  # steps per wall second below which a lockstep run is called stuck


def domain_for(index: int) -> int:
    """A DDS domain id per run (10..99), different for each law and each concurrent sil."""
    return 10 + (os.getpid() * 7 + index * 13) % 90


def reference_arguments(args: argparse.Namespace) -> list[str]:
    """Lockstep: one horizon covering the whole run, published at start-up.

    A lockstep plant runs as fast as the loop allows (ten times real time with 50 Hz
    odometry) and waits for the controller only; a reference node starved of CPU then fell
    behind sim time and its 3 s horizon ran out under test load. The points are the same
    0.1 s grid either way, so the numbers do not change.
    """
    if args.mode != "lockstep":
        return []
    return ["-p", f"horizon:={args.duration + 1.0}",
            "-p", f"publish_rate_hz:={1.0 / (args.duration + 2.0)}"]


# Controller active -> t = 0 of a realtime run; 8 s ran out once under a full test suite.
REALTIME_START_MARGIN_S = 15.0


def run_law(law: str, index: int, args: argparse.Namespace) -> Path:
    """One recorded SIL run; returns the bag directory."""
    bag = args.out / law
    domain_id = domain_for(index)
    group = NodeGroup(domain_id, args.out / "logs" / law)
    monitor = SilMonitor(domain_id)
    lockstep = args.mode == "lockstep"
    if not lockstep:
        group.env = with_realtime_profile(group.env)
    clock = ["-p", f"use_sim_time:={'true' if lockstep else 'false'}"]
    progress = progress_bar(args.duration, f"{law:<8}", "s", log_interval_s=10.0)
    try:
        group.start("recorder", "recorder", "-p", f"output:={bag}")
        scenario = ["-p", f"scenario:={args.scenario}"]
        group.start("controller", "controller", *clock, *scenario, "-p", f"law:={law}")
        monitor.activate("controller", STARTUP_TIMEOUT_S)
        # Realtime: t = 0 of reference and plant is set once the controller is up, with
        # REALTIME_START_MARGIN_S for the rest of the start-up (a start time taken at launch
        # ran out under load, and a plant started late never got a reference: issue 12).
        start = [] if lockstep else ["-p", "start_time:="
                                     f"{round(time.time() + REALTIME_START_MARGIN_S, 3)}"]
        group.start("reference", "reference", *clock, *scenario, *start,
                    *reference_arguments(args))
        # The recorder subscribes a topic once it sees a publisher: the controller's now, the
        # plant's once it starts, which then waits for both odometry subscribers.
        monitor.wait_for_graph({("publishers", "wrench"): 1, ("subscribers", "wrench"): 1,
                                ("subscribers", "odom"): 1,
                                ("publishers", "reference"): 1}, STARTUP_TIMEOUT_S)
        if args.foxglove is not None:  # the viz node's odometry subscription: a third one
            group.start("viz", "viz", *scenario)
        odometry_subscribers = 2 if args.foxglove is None else 3
        plant = group.start("plant", "plant", "-p", f"mode:={args.mode}",
                            "-p", f"duration:={args.duration}", *scenario,
                            *plant_override_arguments(args),
                            "-p", f"wait_for_subscribers:={odometry_subscribers}",
                            "-p", f"odometry_rate_hz:={args.odometry_rate}", *start)
        if args.foxglove is not None:  # after the plant saw the recorder: no race for it
            monitor.wait_for_graph({("subscribers", "odom"): 3}, STARTUP_TIMEOUT_S)
            group.start("foxglove", "foxglove", "-p", f"port:={args.foxglove}")
        limit_s = STARTUP_TIMEOUT_S + (args.duration / LOCKSTEP_MIN_RATE * 1000.0 if lockstep
                                       else args.duration + 10.0)
        deadline = time.monotonic() + limit_s
        while plant.poll() is None:
            if time.monotonic() > deadline:
                raise RuntimeError(f"{law}: the plant did not finish within {limit_s:.0f} s; "
                                   f"see {group.log_dir}")
            show(progress, monitor.plant_steps / 1000.0)
            time.sleep(0.25)
        if plant.returncode != 0:
            raise RuntimeError(f"{law}: the plant exited with code {plant.returncode}:\n"
                               f"{group.log('plant')[-2000:]}")
        show(progress, args.duration)
        progress.close()
        time.sleep(1.0)  # the last messages reach the recorder (0.5 s lost one under load)
        if group.stop("recorder") != 0:
            raise RuntimeError(f"{law}: the recorder failed:\n{group.log('recorder')[-2000:]}")
    finally:
        group.stop_all()
        monitor.close()
    return bag


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="sil", description=__doc__.splitlines()[0])
    parser.add_argument("--laws", default=",".join(LAW_NAMES),
                        help="comma-separated laws (default: all three)")
    parser.add_argument("--mode", choices=("lockstep", "realtime"), default="lockstep")
    parser.add_argument("--duration", type=float, default=100.0, help="simulated seconds")
    parser.add_argument("--scenario", default="paper", help=f"one of {available('scenarios')}")
    parser.add_argument("--odometry-rate", type=float, default=0.0,
                        help="plant odometry rate [Hz], dividing its 1 kHz (0: every step)")
    parser.add_argument("--out", type=Path, default=Path("runs") / "sil",
                        help="run directory (must not hold bags of the same laws)")
    add_override_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print the JSON document only")
    parser.add_argument("--foxglove", type=int, nargs="?", const=8765, metavar="PORT",
                        help="serve each run live to Foxglove on ws://127.0.0.1:PORT (8765), "
                             "with the viz node's markers and tracks (docs/visualization.md)")
    return parser


def plant_override_arguments(args: argparse.Namespace) -> list[str]:
    """``-p name:=value`` for the overrides given on the command line (the plant's alone:
    the controller keeps the nominal model, and the sea is the plant's)."""
    return [argument for name, value in override_values(args).items() if value is not None
            for argument in ("-p", f"{name}:={value}")]


@interruptible("sil", "interrupted; every process stopped, bags finalized")
def main(argv: list[str] | None = None) -> int:
    """Entry point of ``sil``."""
    args = _parser().parse_args(argv)
    laws = [law.strip() for law in args.laws.split(",") if law.strip()]
    unknown = [law for law in laws if law not in LAW_NAMES]
    if unknown or not laws or args.duration <= 0.0:
        print(f"sil: error: --laws must name some of {list(LAW_NAMES)} (got {args.laws!r}) "
              f"and --duration must be > 0 (got {args.duration})", file=sys.stderr)
        return 2
    if args.foxglove is not None and (reason := port_unavailable(args.foxglove)):
        print(f"sil: error: --foxglove {args.foxglove}: {reason}", file=sys.stderr)
        return 2
    try:
        loaded = load_scenario(args.scenario, override_values(args))  # refused here, first
    except ConfigurationError as error:
        print(f"sil: error: {error}", file=sys.stderr)
        return 2
    if Path(args.scenario).is_file():  # the nodes run elsewhere: give them the whole path
        args.scenario = str(Path(args.scenario).resolve())
    taken = [law for law in laws if (args.out / law).exists()]
    if taken:
        print(f"sil: error: {args.out} already holds bags for {taken}; choose another --out",
              file=sys.stderr)
        return 2
    try:
        bags = [run_law(law, index, args) for index, law in enumerate(laws)]
    except (RuntimeError, TimeoutError) as error:
        print(f"sil: error: {error}", file=sys.stderr)
        return 1
    try:
        document = evaluate_to_report(bags, args.out / "report", preset=args.scenario,
                                      environment=loaded.environment)
    except BagError as error:
        print(f"sil: error: evaluating the bags: {error}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(document))
    else:
        print(comparison_table(document))
        print(f"\nbags in {args.out}/<law>/, report in {args.out / 'report' / 'report.md'} "
              f"and report.html")
    return 0


if __name__ == "__main__":
    sys.exit(main())
