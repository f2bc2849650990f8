"""``environment``: realise the stochastic sea of a sea state as a CSV time series, no ROS.

    python -m mass_control.environment realize --sea-state 4 --seed 7 --duration 1800 \\
        --dt 0.25 [--scale 70] [--gamma 3.3] --out FILE.csv

Writes the columns ``t_s, wave_elevation_m, wind_speed_mps, wind_direction_rad,
current_speed_mps, current_direction_rad`` (header line, comma-separated) and prints ONE
JSON object with the targets: hs_m, tp_s, spectrum, gamma, wind_mean_mps, current_mean_mps,
scale. Bad input is one line ``error: ...`` on stderr and exit status 2. Conventions and
equations: docs/environment.md.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import NoReturn

import numpy as np

from mass_sim.environment.realization import SERIES, Realization, realize
from mass_sim.environment.sea_state import LEVELS
from mass_sim.interrupt import interruptible
from mass_sim.validation import ConfigurationError, finite_float


class _OneLineParser(argparse.ArgumentParser):
    """argparse whose errors are the single line ``error: ...`` and exit status 2."""

    def error(self, message: str) -> NoReturn:
        """Print ``error: message`` on stderr and exit 2 (no usage block)."""
        self.exit(2, f"error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    parser = _OneLineParser(prog="environment",
                            description="The stochastic sea environment (no ROS).")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_OneLineParser)
    run = commands.add_parser("realize", help="realise a sea state as a CSV time series")
    run.add_argument("--sea-state", type=int, required=True,
                     help=f"sea-state level, one of {list(LEVELS)}")
    run.add_argument("--seed", type=int, required=True, help="scenario seed (integer >= 0)")
    run.add_argument("--duration", type=float, required=True, help="duration [s], scaled time")
    run.add_argument("--dt", type=float, required=True, help="sample interval [s], scaled time")
    run.add_argument("--scale", type=float, default=1.0,
                     help="Froude scale factor lambda (1 = full scale; the paper's vessel: 70)")
    run.add_argument("--gamma", type=float, default=1.0,
                     help="JONSWAP gamma (default 1: Pierson-Moskowitz, a fully developed sea)")
    run.add_argument("--out", type=Path, required=True, help="CSV file to write")
    return parser


def write_csv(path: Path, realization: Realization) -> None:
    """The series as CSV with the header of :data:`SERIES` (17 significant digits)."""
    np.savetxt(path, realization.columns(), delimiter=",", header=",".join(SERIES),
               comments="", fmt="%.17g")


@interruptible("environment")
def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; returns the process exit code."""
    args = _parser().parse_args(argv)
    try:
        realization = realize(args.sea_state, args.seed,
                              finite_float(args.duration, "--duration", strictly_positive=True),
                              finite_float(args.dt, "--dt", strictly_positive=True),
                              scale=args.scale, gamma=args.gamma)
        write_csv(args.out, realization)
    except ConfigurationError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        print(f"error: cannot write {args.out}: {error.strerror or error}", file=sys.stderr)
        return 2
    print(json.dumps(realization.targets))
    return 0


if __name__ == "__main__":
    sys.exit(main())
