"""The three laws at sea states 0, 2, 4, 6 and under model mismatch: the closing table of
docs/environment.md.

    python -m bench.sea_state_table [--duration 40] [--seeds 3] [--sensors perfect]

Offline runs of the ``paper`` scenario, per law and cell the mean over seeds 0..n-1 of the
RMS tracking error after 10 s (on the truth), Eq. 32 effort and the share of saturated
samples, and how many of the seeds stayed bounded. Cells: sea states 0, 2, 4, 6 with the
exact model, then sea state 4 with the plant's inertia scaled by 0.7 and 1.3 and its damping
by 0.7 and 1.3 (the controllers keep the nominal model). A few seeds, not statistics: the
campaign tool (docs/campaigns.md) gives those.
"""

from __future__ import annotations

import argparse

import numpy as np

from mass_control.analysis.metrics import saturation_shares
from mass_control.analysis.summary import run_summary
from mass_control.laws import LAW_NAMES
from mass_control.scenario import load_scenario
from mass_control.simulate import simulate_law

CELLS = ([{"sea_state": level} for level in (0, 2, 4, 6)]
         + [{"sea_state": 4, "inertia_scale": scale} for scale in (0.7, 1.3)]
         + [{"sea_state": 4, "damping_scale": scale} for scale in (0.7, 1.3)])


def _cell_name(cell: dict) -> str:
    mismatch = [f"{name.split('_')[0]} x{value:g}" for name, value in cell.items()
                if name != "sea_state"]
    return f"{cell['sea_state']}" + (f", {mismatch[0]}" if mismatch else "")


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=40.0)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--sensors", default="perfect")
    args = parser.parse_args()
    print("| sea state, mismatch | law | RMS e after 10 s x / y / psi [m, m, rad] | "
          "Eq. 32 x / y / psi | saturated [%] | bounded |")
    print("| --- | --- | --- | --- | --- | --- |")
    for cell in CELLS:
        for law in LAW_NAMES:
            errors, efforts, saturated, bounded = [], [], [], 0
            for seed in range(args.seeds):
                scenario = load_scenario("paper", {**cell, "seed": seed,
                                                   "sensors": args.sensors})
                run = simulate_law(scenario, law, duration_s=args.duration)
                summary = run_summary(run)
                if not summary["bounded"]:
                    continue
                bounded += 1
                errors.append(list(summary["rms_error_after_10s"].values()))
                efforts.append(list(summary["effort_eq32"].values()))
                limits = scenario.command_limits.max_abs
                saturated.append(saturation_shares(run.series, limits)["any"])
            if not bounded:
                print(f"| {_cell_name(cell)} | {law} | | | | 0 / {args.seeds} |")
                continue
            error, effort = np.mean(errors, axis=0), np.mean(efforts, axis=0)
            print(f"| {_cell_name(cell)} | {law} | "
                  f"{error[0]:.4f} / {error[1]:.3f} / {error[2]:.4f} | "
                  f"{effort[0]:.1f} / {effort[1]:.1f} / {effort[2]:.1f} | "
                  f"{100 * np.mean(saturated):.1f} | {bounded} / {args.seeds} |", flush=True)


if __name__ == "__main__":
    main()
