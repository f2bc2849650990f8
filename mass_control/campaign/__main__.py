"""``python -m mass_control.campaign``: run a campaign spec on Dask, or re-make its report.

    python -m mass_control.campaign run SPEC.yaml --out DIR [--scheduler tcp://HOST:8786]
        [--workers N] [--no-progress] [--engine batch|scalar]
    python -m mass_control.campaign report DIR
    python -m mass_control.campaign bench [--sizes 1,64,1024,4096] [--law ast_tde]

``run`` starts a local Dask cluster (one single-threaded worker process per core) unless
``--scheduler`` names a running one, skips the chunks already in DIR, and writes
``DIR/results.parquet``, ``DIR/summary.json`` and ``DIR/report/``; ``--engine`` chooses what
runs a chunk (``batch``, the default: the batch core where it applies, docs/campaigns.md).
``bench`` prints the batch core's scenario-steps per second against the scalar loop's.
Exit codes: 0 done, 1 a failure while running, 2 bad input, 130 interrupted (Ctrl-C; run
again to resume).
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import os
import shlex
import signal
import sys
from collections.abc import Iterator
from pathlib import Path
from types import FrameType

from distributed import Client, LocalCluster

from mass_control.campaign.bench import bench
from mass_control.campaign.engine import BatchEngine, ScalarEngine
from mass_control.campaign.report import write_report
from mass_control.campaign.results import RESULTS, read_results
from mass_control.campaign.runner import (
    CAMPAIGN_FILE,
    CampaignError,
    check_spec,
    run_campaign,
)
from mass_control.campaign.spec import load_spec, spec_from_mapping
from mass_control.laws import LAW_NAMES
from mass_sim.config_files import load_yaml_mapping
from mass_sim.validation import ConfigurationError, finite_float

CONNECT_TIMEOUT_S = 30.0
ENGINES = {"batch": BatchEngine, "scalar": ScalarEngine}


def _leave(signum: int, frame: FrameType | None) -> None:
    sys.stderr.write("\ncampaign: interrupted again; leaving now (finished chunks are kept)\n")
    os._exit(130)


def _interrupted(signum: int, frame: FrameType | None) -> None:
    signal.signal(signal.SIGINT, _leave)  # a second Ctrl-C does not wait for the clean-up
    raise KeyboardInterrupt


@contextlib.contextmanager
def _sigint_ignored() -> Iterator[None]:
    """Worker processes started in here ignore SIGINT (they inherit it): a Ctrl-C at the
    terminal reaches this process, which then stops them, and none prints a traceback."""
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def _client(scheduler: str | None, workers: int | None) -> Iterator[Client]:
    for name in ("distributed", "tornado"):
        logging.getLogger(name).setLevel(logging.ERROR)
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as error:
            raise ConfigurationError(f"cannot reach the scheduler {scheduler}: {error}") from None
        with client:
            yield client
        return
    with _sigint_ignored():
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, processes=True,
                               threads_per_worker=1, dashboard_address=":0",
                               silence_logs=logging.ERROR)
    with cluster, Client(cluster) as client:
        yield client


def _run(args: argparse.Namespace) -> int:
    spec = load_spec(args.spec)
    engine = ENGINES[args.engine]()
    check_spec(spec, engine)
    if args.workers is not None and args.workers < 1:
        raise ConfigurationError(f"--workers must be >= 1, got {args.workers}")
    progress = run_campaign(spec, args.out, lambda: _client(args.scheduler, args.workers),
                            engine, progress=not args.no_progress)
    rows = read_results(args.out).to_pylist()
    paths = write_report(spec, rows, args.out, args.command_line)
    print(f"{progress.computed} chunks computed, {progress.skipped} skipped; "
          f"{args.out / RESULTS}, {paths['summary.json']}, {paths['report.md']}")
    return 0


def _report(args: argparse.Namespace) -> int:
    campaign = args.directory / CAMPAIGN_FILE
    if not campaign.is_file() or not (args.directory / RESULTS).is_file():
        raise ConfigurationError(f"{args.directory} holds no finished campaign "
                                 f"({CAMPAIGN_FILE} and {RESULTS})")
    spec = spec_from_mapping(load_yaml_mapping(campaign)["spec"])
    paths = write_report(spec, read_results(args.directory).to_pylist(), args.directory)
    print(f"{paths['summary.json']}, {paths['report.md']}, {paths['report.html']}")
    return 0


def _sizes(text: str) -> list[int]:
    """``--sizes``: comma-separated integers >= 1."""
    try:
        sizes = [int(item) for item in text.split(",")]
    except ValueError:
        sizes = []
    if not sizes or min(sizes) < 1:
        raise ConfigurationError(f"--sizes must be integers >= 1 separated by commas, "
                                 f"got {text!r}")
    return sizes


def _bench(args: argparse.Namespace) -> int:
    duration_s = finite_float(args.duration, "--duration", strictly_positive=True)
    rate_hz = None if args.odometry_rate is None else finite_float(
        args.odometry_rate, "--odometry-rate", strictly_positive=True)
    if args.sea_state is not None and not 0 <= args.sea_state <= 6:
        raise ConfigurationError(f"--sea-state must be 0..6, got {args.sea_state}")
    for line in bench(args.preset, args.law, _sizes(args.sizes), duration_s, rate_hz,
                      args.end_to_end, args.sea_state, args.sensors):
        print(line, flush=True)
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m mass_control.campaign",
                                     description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="run a campaign spec (resumes in the same DIR)")
    run.add_argument("spec", type=Path, help="campaign spec YAML (docs/campaigns.md)")
    run.add_argument("--out", type=Path, required=True, help="campaign directory")
    run.add_argument("--scheduler", default=None,
                     help="address of a running Dask scheduler, e.g. tcp://HOST:8786 "
                          "(default: a local cluster)")
    run.add_argument("--workers", type=int, default=None,
                     help="local worker processes (default: one per core)")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.add_argument("--engine", choices=sorted(ENGINES), default="batch",
                     help="what runs a chunk: batch (default; the batch core where it "
                          "covers the case, the scalar loop for the rest) or scalar")
    run.set_defaults(handler=_run)
    report = commands.add_parser("report", help="re-make summary.json and the report of DIR")
    report.add_argument("directory", type=Path)
    report.set_defaults(handler=_report)
    timing = commands.add_parser("bench", help="scenario-steps/s of the batch core and the "
                                               "scalar loop")
    timing.add_argument("--sizes", default="1,64,1024,4096",
                        help="batch sizes N, comma-separated (default 1,64,1024,4096)")
    timing.add_argument("--law", default="ast_tde", choices=LAW_NAMES)
    timing.add_argument("--preset", default="paper", help="scenario preset or path")
    timing.add_argument("--sea-state", type=int, default=None,
                        help="sea state 0..6, each run its own seed (default: calm)")
    timing.add_argument("--sensors", default=None, metavar="PRESET",
                        help="sensor preset (perfect, gnss, rtk; default: the scenario's)")
    timing.add_argument("--duration", type=float, default=2.0,
                        help="simulated seconds per run (default 2)")
    timing.add_argument("--odometry-rate", type=float, default=None,
                        help="law sample rate [Hz] (default: every step)")
    timing.add_argument("--end-to-end", action="store_true",
                        help="also time BatchEngine.run_chunk on campaign cases")
    timing.set_defaults(handler=_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    args = _parser().parse_args(argv)
    args.command_line = shlex.join(["python", "-m", "mass_control.campaign",
                                    *(sys.argv[1:] if argv is None else argv)])
    signal.signal(signal.SIGINT, _interrupted)
    try:
        return args.handler(args)
    except ConfigurationError as error:
        print(f"campaign: error: {error}", file=sys.stderr)
        return 2
    except CampaignError as error:
        print(f"campaign: error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("\ncampaign: interrupted; the finished chunks are kept: run the same command "
              "to resume", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
