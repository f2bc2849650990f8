"""``simulate``: the offline closed loop of one or all laws for a scenario preset, no ROS.

    python -m mass_control.simulate --law all --preset paper --duration 100 [--json] [--out DIR]
        [--sea-state N] [--seed K] [--inertia-scale A] [--damping-scale B]

Prints a table (or, with ``--json``, exactly one JSON object, docs/metrics.md). ``--out``
writes each run's samples as ``<law>.npz`` (keys: the fields of RunSeries), the JSON document
as ``summary.json`` and the figures as PNG.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from mass_control.analysis.plots import run_figures
from mass_control.analysis.summary import comparison_document
from mass_control.analysis.tables import comparison_table
from mass_control.laws import LAW_NAMES
from mass_control.offline.closed_loop import ClosedLoopRun, run_closed_loop
from mass_control.offline.sampling import SampleSchedule
from mass_control.scenario import (
    Scenario,
    add_override_arguments,
    load_scenario,
    override_values,
    scenario_names,
)
from mass_sim.interrupt import interruptible
from mass_sim.validation import ConfigurationError, finite_float


def simulate_law(scenario: Scenario, law: str, duration_s: float | None = None,
                 dt_s: float | None = None,
                 schedule: SampleSchedule | None = None) -> ClosedLoopRun:
    """One offline run of ``law`` in ``scenario`` (its duration and dt unless given; the law
    sampled at every step unless ``schedule`` says otherwise, on the scenario's sensors)."""
    dt_s = scenario.plant.dt_s if dt_s is None else dt_s
    return run_closed_loop(
        scenario.plant.build_plant(), scenario.make_law(law), scenario.trajectory,
        scenario.plant.initial_state,
        duration_s=scenario.duration_s if duration_s is None else duration_s,
        dt_s=dt_s,
        limits=scenario.limits,
        command_limits=scenario.command_limits,
        schedule=schedule,
        sensor=scenario.make_sensor(dt_s),
    )


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="simulate", description="Offline closed-loop simulation of the MASS laws (no ROS).")
    parser.add_argument("--law", default="all", choices=[*LAW_NAMES, "all"],
                        help="law to run, or all three (default: all)")
    parser.add_argument("--preset", default="paper",
                        help=f"scenario preset {scenario_names()} or a scenario YAML path")
    parser.add_argument("--duration", type=float, default=None,
                        help="simulated time [s] (default: the scenario's, 100 s)")
    parser.add_argument("--dt", type=float, default=None,
                        help="integration and control step [s] (default: the scenario's, 0.001)")
    add_override_arguments(parser)
    parser.add_argument("--json", action="store_true",
                        help="print exactly one JSON object instead of the table")
    parser.add_argument("--out", type=Path, default=None,
                        help="directory for <law>.npz time series, summary.json and PNG figures")
    return parser


@interruptible("simulate")
def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; returns the process exit code."""
    args = _parser().parse_args(argv)
    try:
        scenario = load_scenario(args.preset, override_values(args))
        duration_s = scenario.duration_s if args.duration is None else finite_float(
            args.duration, "--duration", strictly_positive=True)
        dt_s = scenario.plant.dt_s if args.dt is None else finite_float(
            args.dt, "--dt", strictly_positive=True)
        laws = LAW_NAMES if args.law == "all" else (args.law,)
        runs = [simulate_law(scenario, law, duration_s, dt_s) for law in laws]
    except ConfigurationError as error:
        print(f"simulate: error: {error}", file=sys.stderr)
        return 2
    document = comparison_document(scenario.name, duration_s, dt_s, runs,
                                   scenario.environment.sea_state, scenario.environment.seed)
    if args.out is not None:
        _write_outputs(args.out, runs, document)
    if args.json:
        print(json.dumps(document))
    else:
        print(comparison_table(document))
        if args.out is not None:
            print(f"\ntime series, summary.json and figures in {args.out}")
    return 0


def _write_outputs(directory: Path, runs: list[ClosedLoopRun], document: dict) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    for run in runs:
        run.series.save_npz(directory / f"{run.law}.npz")
        if run.steps > 1:
            run_figures(run.series, run.law, directory)
    (directory / "summary.json").write_text(json.dumps(document, indent=2) + "\n")


if __name__ == "__main__":
    sys.exit(main())
