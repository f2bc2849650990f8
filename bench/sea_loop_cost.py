"""What the sea and the sensors add per step to the offline closed loop, per component.

    python -m bench.sea_loop_cost [--steps 4096] [--repeats 20] [--law ast_tde]

``simulate_law`` of the ``paper`` scenario (logging, divergence checks, everything), calm
with perfect sensors, then sea state 4 with one more part switched on per row: the current
alone (``environment.loads: []``), the first-order waves, the slow drift, the wind, and then
the ``gnss`` and the ``rtk`` sensor model; one row runs the sensor path with a noise so
small (1e-12 m/s on the surge velocity alone) that the law behaves as with perfect sensors,
which is what the path itself costs; one more row evaluates the whole sea's wave part at
every step (``load_interval_s: 0``) instead of on its 5 ms grid. CPU time of the process
per step, the minimum over the repeats, the rows run in turn in every repeat (so all meet
the same load from other work); the building of the plant (tables, heading grid) is outside
the timing. The excess over calm is set against the 10 us budget of issue 10, as the
difference of the minima and as the median of the differences paired within a repeat (the
less sensitive to a slow stretch of the machine). Many short runs (4096 steps, one block of
the sensor model's noise) gave steadier minima on this machine than a few long ones.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import statistics
import time

from mass_control.offline.closed_loop import run_closed_loop
from mass_control.scenario import Scenario, load_scenario

BUDGET_US = 10.0
SEA = ["waves", "drift", "wind"]
ROWS = [
    ("calm, perfect sensors", {}, None),
    ("sea 4: current only", {"sea_state": 4}, []),
    ("+ first-order waves", {"sea_state": 4}, ["waves"]),
    ("+ slow drift", {"sea_state": 4}, ["waves", "drift"]),
    ("+ wind (the whole sea)", {"sea_state": 4}, SEA),
    ("+ gnss sensors", {"sea_state": 4, "sensors": "gnss"}, SEA),
    ("the whole sea + rtk sensors", {"sea_state": 4, "sensors": "rtk"}, SEA),
    ("the whole sea + the sensor path alone", {"sea_state": 4}, SEA, None,
     {"surge_sigma_mps": 1e-12}),
    ("the whole sea, wave part at every step", {"sea_state": 4}, SEA, 0.0),
]


def _scenario(overrides: dict, loads: list[str] | None, interval_s: float | None = None,
              sensors: dict | None = None) -> Scenario:
    scenario = load_scenario("paper", overrides)
    if sensors is not None:
        scenario = dataclasses.replace(scenario,
                                       sensors=dataclasses.replace(scenario.sensors, **sensors))
    if loads is None:
        return scenario
    environment = dataclasses.replace(scenario.plant.environment, loads=tuple(loads))
    if interval_s is not None:
        environment = dataclasses.replace(environment, load_interval_s=interval_s)
    return dataclasses.replace(scenario, plant=dataclasses.replace(scenario.plant,
                                                                   environment=environment))


def _cpu_us_per_step(scenario: Scenario, law: str, steps: int) -> float:
    plant, sensor = scenario.plant.build_plant(), scenario.make_sensor()
    controller = scenario.make_law(law)
    started = time.process_time()
    run_closed_loop(plant, controller, scenario.trajectory, scenario.plant.initial_state,
                    steps * scenario.plant.dt_s, scenario.plant.dt_s, scenario.limits,
                    scenario.command_limits, sensor=sensor)
    return (time.process_time() - started) / steps * 1e6


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=4_096)
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--law", default="ast_tde")
    args = parser.parse_args()
    scenarios = [(row[0], _scenario(*row[1:])) for row in ROWS]
    runs: list[list[float]] = [[] for _ in scenarios]
    for _ in range(args.repeats):
        for index, (_, scenario) in enumerate(scenarios):
            runs[index].append(_cpu_us_per_step(scenario, args.law, args.steps))
    print(f"python {platform.python_version()}, {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.2f}; {args.law}, {args.steps} steps, CPU time, min of "
          f"{args.repeats}; the last column: the median over the repeats of the row's excess "
          "over the calm run of the same repeat")
    print("| loop | us per step | over calm | over calm / 10 us budget | median paired excess |")
    print("| --- | --- | --- | --- | --- |")
    for (name, _), times in zip(scenarios, runs, strict=True):
        extra = min(times) - min(runs[0])
        paired = statistics.median(t - calm for t, calm in zip(times, runs[0], strict=True))
        print(f"| {name} | {min(times):.2f} | {extra:+.2f} | {extra / BUDGET_US:.2f} | "
              f"{paired:+.2f} |")


if __name__ == "__main__":
    main()
