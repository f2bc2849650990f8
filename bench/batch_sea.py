"""What a sea costs the batch core, per scenario-step: the whole batch, its set-up, and the
wave part (one ``HullLoads.parts_into`` per scenario at every node of the load grid).

    python -m bench.batch_sea [--sizes 16,64,128] [--duration 10] [--sea-state 4]

For each N: N scenarios of preset ``paper`` in the sea state, seeds 0..N-1, AST-TDE at
every step. Printed: the batch's scenario-steps/s with and without its set-up (building each
scenario's sea: ``BatchSea``, timed on its own), and ``parts_into`` (the compiled wave part
the batch calls) in microseconds per call on one hull and cycling through the N hulls (their
coefficients out of cache), times the nodes per step, against the run's microseconds per
scenario-step. Calm water at the same N for comparison. The kernels are loaded before the
first figure. Wall time, one run each: the figures move with other load.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from mass_control.batch.closed_loop import run_batch
from mass_control.batch.sea import BatchSea
from mass_control.scenario import Scenario, load_scenario

CALLS = 20  # parts_into calls per hull per measurement


def scenarios(n: int, sea_state: int | None) -> list[Scenario]:
    """``n`` scenarios of preset paper, seed j each (calm when ``sea_state`` is None)."""
    return [load_scenario("paper", None if sea_state is None else
                          {"sea_state": sea_state, "seed": seed}) for seed in range(n)]


def parts_us(hulls: list, cycled: bool) -> float:
    """Microseconds per ``parts_into`` call: on the first hull only, or cycling through all."""
    used = hulls if cycled else [hulls[0]] * len(hulls)
    out = np.empty((len(used), 8))
    started = time.perf_counter()
    for k in range(CALLS):
        for j, hull in enumerate(used):
            hull.parts_into(0.1 * k, 1.0, 2.0, 0.3 + 0.01 * k, out[j])
    return (time.perf_counter() - started) / (CALLS * len(used)) * 1e6


def main() -> None:
    """Print one block per N."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="16,64,128")
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--sea-state", type=int, default=4)
    args = parser.parse_args()
    sizes = [int(text) for text in args.sizes.split(",")]
    steps = round(args.duration / 0.001)
    print(f"AST-TDE, preset paper, {args.duration:g} s, sea state {args.sea_state}")
    print("N | calm scenario-steps/s | sea scenario-steps/s (with set-up) | set-up s | "
          "sea us/scenario-step (run only) | parts_into us one hull | cycling N hulls | "
          "nodes per step | wave part us/scenario-step")
    BatchSea([scenarios(1, args.sea_state)[0].plant.build_plant()])  # kernels load once
    for n in sizes:
        calm = scenarios(n, None)
        started = time.perf_counter()
        run_batch(calm, "ast_tde", args.duration)
        calm_rate = n * steps / (time.perf_counter() - started)
        sea = scenarios(n, args.sea_state)
        started = time.perf_counter()
        built = BatchSea([sc.plant.build_plant() for sc in sea])
        setup_s = time.perf_counter() - started
        parts_us(built.loads.hulls[:1], False)  # the compiled kernels load once a process
        one, cycling = parts_us(built.loads.hulls, False), parts_us(built.loads.hulls, True)
        nodes_per_step = 0.001 / built.loads.interval_s
        del built  # 7 MB a scenario: not twice at once
        started = time.perf_counter()
        run_batch(sea, "ast_tde", args.duration)
        wall_s = time.perf_counter() - started
        run_us = (wall_s - setup_s) / (n * steps) * 1e6
        print(f"{n} | {calm_rate:,.0f} | {n * steps / wall_s:,.0f} | {setup_s:.2f} | "
              f"{run_us:.2f} | {one:.1f} | {cycling:.1f} | {nodes_per_step:g} | "
              f"{cycling * nodes_per_step:.2f}", flush=True)


if __name__ == "__main__":
    main()
