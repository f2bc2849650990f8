"""``evaluate``: the metrics of recorded runs, from their rosbag2 bags alone.

    python -m mass_control.evaluate BAG... [--json] [--out DIR] [--preset NAME]

Each BAG (a rosbag2 directory or a bare ``.mcap``) becomes one run
(:mod:`mass_control.bag.run`) of the comparison document that ``simulate --json`` prints
(docs/metrics.md): exactly one JSON object with ``--json``, otherwise the text table.
``--out DIR`` also writes the report of :mod:`mass_control.analysis.report`: per-run figures,
``comparison.png``, ``report.md`` (the laws side by side against the paper's Table 2) and a
self-contained ``report.html``.

Exit codes: 0 success, 1 a bag lacks a required topic (``odom``, ``wrench``, ``reference``),
2 a bag cannot be used (missing path, empty directory, truncated or corrupt file, a topic of
the wrong type, unknown message types). Errors are one line on stderr.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from mass_control.analysis.report import write_report
from mass_control.analysis.summary import comparison_document
from mass_control.analysis.tables import comparison_table
from mass_control.bag.reader import BagError
from mass_control.bag.run import BagRun, MissingTopicsError, read_bag_run
from mass_sim.environment.settings import EnvironmentSettings
from mass_sim.interrupt import interruptible
from mass_sim.timing import NANOSECONDS

DEFAULT_PRESET = "bag"


def bags_document(runs: Sequence[BagRun], preset: str | None = None,
                  environment: EnvironmentSettings | None = None) -> dict:
    """The comparison document of the bags: the preset, the median sample interval as dt,
    the longest run's samples x dt as the duration, and the sea when the caller knows it."""
    presets = sorted({run.preset for run in runs if run.preset})
    name = preset or ("+".join(presets) if presets else DEFAULT_PRESET)
    intervals = np.concatenate([np.diff(run.stamps_ns) for run in runs])
    dt_ns = float(np.median(intervals)) if intervals.size else 0.0
    duration_s = max(run.steps * dt_ns for run in runs) / NANOSECONDS
    sea_state, seed = (None, None) if environment is None else (environment.sea_state,
                                                                environment.seed)
    return comparison_document(name, duration_s, dt_ns / NANOSECONDS, runs, sea_state, seed)


def evaluate_bags(bags: Sequence[Path | str], preset: str | None = None,
                  environment: EnvironmentSettings | None = None
                  ) -> tuple[dict, list[BagRun]]:
    """Read every bag; the comparison document and the runs. Raises BagError."""
    if not bags:
        raise BagError("no bag given")
    runs = [read_bag_run(Path(bag), preset) for bag in bags]
    return bags_document(runs, preset, environment), runs


def evaluate_to_report(bags: Sequence[Path | str], out: Path, preset: str | None = None,
                       environment: EnvironmentSettings | None = None) -> dict:
    """Evaluate the bags and write the report into ``out``; the comparison document.

    Raises BagError (MissingTopicsError for a missing required topic).
    """
    document, runs = evaluate_bags(bags, preset, environment)
    write_report(document, runs, Path(out))
    return document



def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="evaluate", description="Metrics of recorded runs from their rosbag2 bags.")
    parser.add_argument("bags", nargs="+", type=Path, metavar="BAG",
                        help="rosbag2 directory or bare .mcap, one run each")
    parser.add_argument("--json", action="store_true",
                        help="print exactly one JSON object instead of the table")
    parser.add_argument("--out", type=Path, default=None,
                        help="directory for figures, summary.json, report.md and report.html")
    parser.add_argument("--preset", default=None,
                        help="preset name for the document (default: from the bag's metadata, "
                             "else 'bag')")
    return parser


@interruptible("evaluate")
def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; returns the process exit code."""
    args = _parser().parse_args(argv)
    try:
        document, runs = evaluate_bags(args.bags, args.preset)
        if args.out is not None:
            write_report(document, runs, args.out)
    except MissingTopicsError as error:
        print(f"evaluate: error: {error}", file=sys.stderr)
        return 1
    except BagError as error:
        print(f"evaluate: error: {error}", file=sys.stderr)
        return 2
    for run in runs:
        for note in run.notes:
            print(f"evaluate: note: {run.bag}: {note}", file=sys.stderr)
    if args.json:
        print(json.dumps(document))
    else:
        print(comparison_table(document))
        if args.out is not None:
            print(f"\nreport in {args.out / 'report.md'} and {args.out / 'report.html'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
