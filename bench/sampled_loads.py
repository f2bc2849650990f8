"""How far the sampled sea load is from the load evaluated at every step, in closed loop.

    python -m bench.sampled_loads [--duration 20] [--interval 0.005] [--seed 1]

For sea states 1, 2, 4 and 6 and the laws CST and AST-TDE, the ``paper`` scenario runs
offline with the plant's loads sampled every ``--interval`` seconds (``SampledLoads``); at
every step the same state is also given to an unsampled ``SampledLoads`` (interval 0: the
wave part at the step's midpoint), and the two loads are compared: the RMS of the difference
over the RMS of the load, and its largest value over the largest load, per degree of freedom
(earth frame x, y, psi), over the whole run and after the first 5 s. The last columns are the
wave-part evaluations per step and the CPU time per step of each (the two in turn, min of 5
over 2000 steps of the recorded states).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from collections.abc import Sequence

import numpy as np

from mass_control.offline.closed_loop import run_closed_loop
from mass_control.scenario import Scenario, load_scenario
from mass_sim.environment.loads.hull_loads import HullLoads
from mass_sim.environment.loads.sampled_loads import SampledLoads
from mass_sim.kinematics import Vec3

SEA_STATES = (1, 2, 4, 6)
LAWS = ("cst", "ast_tde")
SETTLED_STEPS = 5000


class ComparedLoads:
    """The plant's loads, sampled, with the unsampled load of every step recorded beside."""

    def __init__(self, sampled: SampledLoads) -> None:
        self.sampled = sampled
        self.exact = SampledLoads(sampled.loads, 0.0)
        self.applied: list[Vec3] = []
        self.unsampled: list[Vec3] = []
        self.states: list[Sequence[float]] = []

    def for_step(self, t_s: float, state: Sequence[float], dt_s: float) -> Vec3:
        """The sampled load (applied), recording the unsampled one and the state."""
        load = self.sampled.for_step(t_s, state, dt_s)
        self.applied.append(load)
        self.unsampled.append(self.exact.for_step(t_s, state, dt_s))
        self.states.append(state)
        return load


def _scenario(sea_state: int, seed: int, interval_s: float) -> Scenario:
    scenario = load_scenario("paper", {"sea_state": sea_state, "seed": seed})
    environment = dataclasses.replace(scenario.plant.environment, load_interval_s=interval_s)
    return dataclasses.replace(scenario, plant=dataclasses.replace(scenario.plant,
                                                                   environment=environment))


def _us_per_step(hull_loads: HullLoads, interval_s: float, states: list, dt_s: float) -> float:
    best = float("inf")
    for _ in range(5):
        loads = SampledLoads(hull_loads, interval_s)
        started = time.process_time()
        for step, state in enumerate(states):
            loads.for_step(step * dt_s, state, dt_s)
        best = min(best, (time.process_time() - started) / len(states) * 1e6)
    return best


def _relative(applied: np.ndarray, unsampled: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    difference = applied - unsampled
    rms = np.sqrt(np.mean(difference**2, axis=0)) / np.sqrt(np.mean(unsampled**2, axis=0))
    largest = np.max(np.abs(difference), axis=0) / np.max(np.abs(unsampled), axis=0)
    return rms, largest


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--interval", type=float, default=0.005)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    if not args.duration > SETTLED_STEPS * 0.001:
        parser.error(f"--duration must be more than {SETTLED_STEPS * 0.001:g} s (the RMS after "
                     f"5 s needs steps after 5 s), got {args.duration:g}")
    if not args.interval > 0.0 or math.isinf(args.interval):
        parser.error(f"--interval must be a finite number > 0 [s], got {args.interval:g}")
    print(f"interval {args.interval * 1e3:g} ms, {args.duration:g} s, seed {args.seed}; "
          "relative to the load's RMS / largest value, per dof (x, y, psi)")
    print("| sea state | law | RMS, whole run | largest, whole run | RMS after 5 s | "
          "evaluations per step | us per step sampled / every step |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for sea_state in SEA_STATES:
        for law in LAWS:
            scenario = _scenario(sea_state, args.seed, args.interval)
            plant = scenario.plant.build_plant()
            compared = ComparedLoads(plant.loads)
            plant.loads = compared
            run_closed_loop(plant, scenario.make_law(law), scenario.trajectory,
                            scenario.plant.initial_state, args.duration, scenario.plant.dt_s,
                            scenario.limits, scenario.command_limits)
            applied, unsampled = np.array(compared.applied), np.array(compared.unsampled)
            rms, largest = _relative(applied, unsampled)
            settled, _ = _relative(applied[SETTLED_STEPS:], unsampled[SETTLED_STEPS:])
            states = compared.states[:2000]
            costs = [_us_per_step(compared.sampled.loads, interval, states, scenario.plant.dt_s)
                     for interval in (args.interval, 0.0)]
            per_step = compared.sampled.evaluations / len(applied)

            def fmt(values: np.ndarray) -> str:
                return " / ".join(f"{value:.1e}" for value in values)

            print(f"| {sea_state} | {law} | {fmt(rms)} | {fmt(largest)} | {fmt(settled)} | "
                  f"{per_step:.3f} | {costs[0]:.1f} / {costs[1]:.1f} |")


if __name__ == "__main__":
    main()
