"""What sensor noise does to the TDE laws in closed loop, and what the two remedies do.

    python -m bench.tde_noise_remedies [--duration 30] [--sea-state 0] [--seed 1]
        [--sensors perfect,rtk,gnss] [--filter-hz 5,2]

For each sensor preset, ST-TDE and AST-TDE as the paper has them, with the low-pass
filtered estimate (``tde_filter_hz``) and with velocity and acceleration from the
alpha-beta-gamma filter (``state_filter_hz``), at each frequency of ``--filter-hz``: the
RMS tracking error after 10 s (on the truth), Eq. 32 effort, the chattering index and the
share of samples a command limit changed, or the divergence. CST is listed for comparison
(it has no TDE, so neither option applies). Offline, one seed: the campaign tool gives the
statistics.
"""

from __future__ import annotations

import argparse

from mass_control.analysis.metrics import saturation_shares
from mass_control.analysis.summary import run_summary
from mass_control.offline.closed_loop import run_closed_loop
from mass_control.scenario import Scenario, load_scenario


def _row(scenario: Scenario, law: str, options: dict, duration_s: float) -> str:
    parameters = {**scenario.law_parameters(law), **options}
    run = run_closed_loop(scenario.plant.build_plant(), scenario.make_law(law, parameters),
                          scenario.trajectory, scenario.plant.initial_state, duration_s,
                          scenario.plant.dt_s, scenario.limits, scenario.command_limits,
                          sensor=scenario.make_sensor())
    name = ", ".join(f"{k} {v:g}" for k, v in options.items()) or "as published"
    summary = run_summary(run)
    if not summary["bounded"]:
        return f"| {law} | {name} | diverged at {summary['diverged_at_s']:.2f} s " \
               f"({summary['divergence_reason']}) | | | |"
    saturated = saturation_shares(run.series, scenario.command_limits.max_abs)["any"]

    def fmt(block: dict, digits: int) -> str:
        return " / ".join(f"{v:.{digits}f}" for v in block.values())
    return (f"| {law} | {name} | {fmt(summary['rms_error_after_10s'], 4)} | "
            f"{fmt(summary['effort_eq32'], 1)} | {fmt(summary['chattering'], 0)} | "
            f"{100 * saturated:.1f} |")


def main() -> None:
    """Print one table per sensor preset."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0)
    parser.add_argument("--sea-state", type=int, default=0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--sensors", default="perfect,rtk,gnss")
    parser.add_argument("--filter-hz", default="5,2")
    args = parser.parse_args()
    frequencies = [float(f) for f in args.filter_hz.split(",")]
    for preset in args.sensors.split(","):
        scenario = load_scenario("paper", {"sea_state": args.sea_state, "seed": args.seed,
                                           "sensors": preset})
        print(f"\nsensors {preset}, sea state {args.sea_state}, seed {args.seed}, "
              f"{args.duration:g} s\n")
        print("| law | TDE | RMS e after 10 s x / y / psi [m, rad] | Eq. 32 x / y / psi | "
              "chattering x / y / psi | saturated [%] |")
        print("| --- | --- | --- | --- | --- | --- |")
        print(_row(scenario, "cst", {}, args.duration))
        for law in ("st_tde", "ast_tde"):
            print(_row(scenario, law, {}, args.duration))
            for hz in frequencies:
                print(_row(scenario, law, {"tde_filter_hz": hz}, args.duration))
                print(_row(scenario, law, {"state_filter_hz": hz}, args.duration))


if __name__ == "__main__":
    main()
