"""``python -m mass_control.campaign bench``: scenario-steps per second of the batch core
against the scalar offline loop, in the same process (docs/performance.md, "Batch core").

The batch runs N copies of the scenario with the plant's inertia spread over 0.7..1.3
(every column a different plant) and, with ``--sea-state``, each its own seed of the sea
(in the batches :func:`batches_of` gives, as :class:`BatchEngine` runs them); the scalar
figure is ``simulate_law`` of the scenario itself. A scenario-step is one plant step (RK4)
of one scenario with its law sampled at the odometry rate. ``--end-to-end`` also times
:class:`BatchEngine.run_chunk` on the same cases built from a campaign case each (loading
and validating every scenario, building the rows).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Iterator, Sequence

import numpy as np

from mass_control.batch.closed_loop import run_batch
from mass_control.campaign.design import Case
from mass_control.campaign.engine import BatchEngine, batches_of, sample_schedule
from mass_control.scenario import Scenario, load_scenario
from mass_control.simulate import simulate_law

TARGET_RATE = 2_000_000  # scenario-steps/s end to end (issue 11), 100x the scalar loop
INERTIA_RANGE = (0.7, 1.3)
WARM_UP_S = 0.05  # a short run first: loading the compiled wave kernels costs ~0.2 s once


def spread(scenario: Scenario, n: int) -> list[Scenario]:
    """``n`` copies of ``scenario`` with the plant's inertia factor spread over the range,
    copy j with seed j of the scenario's sea."""
    return [dataclasses.replace(scenario, plant=dataclasses.replace(
        scenario.plant, inertia_factor=float(factor),
        environment=dataclasses.replace(scenario.plant.environment, seed=seed)))
        for seed, factor in enumerate(np.linspace(*INERTIA_RANGE, n))]


def scalar_rate(scenario: Scenario, law: str, duration_s: float,
                rate_hz: float | None) -> float:
    """Plant steps per second of one ``simulate_law`` run."""
    schedule = sample_schedule(rate_hz, scenario.plant.dt_s)
    started = time.perf_counter()
    run = simulate_law(scenario, law, duration_s=duration_s, schedule=schedule)
    wall_s = time.perf_counter() - started
    return round(run.duration_s / run.dt_s) / wall_s


def batch_rate(scenario: Scenario, law: str, n: int, duration_s: float,
               rate_hz: float | None) -> float:
    """Scenario-steps per second of one :func:`run_batch` of ``n`` scenarios."""
    scenarios = spread(scenario, n)
    schedule = sample_schedule(rate_hz, scenario.plant.dt_s)
    started = time.perf_counter()
    for batch in batches_of(scenarios, not scenario.environment.is_calm):
        run_batch(batch, law, duration_s, schedule)
    wall_s = time.perf_counter() - started
    return n * round(duration_s / scenario.plant.dt_s) / wall_s


def end_to_end_rate(preset: str, law: str, n: int, duration_s: float, dt_s: float,
                    rate_hz: float | None, sea_state: int | None,
                    sensors: str | None = None) -> float:
    """Scenario-steps per second of ``BatchEngine.run_chunk`` on ``n`` campaign cases."""
    settings = () if sensors is None else (("scenario.sensors.preset", sensors),)
    cases = [Case(index, preset, duration_s, law, index, sea_state=sea_state,
                  inertia_scale=float(factor), odometry_rate_hz=rate_hz, settings=settings)
             for index, factor in enumerate(np.linspace(*INERTIA_RANGE, n))]
    started = time.perf_counter()
    BatchEngine().run_chunk(cases)
    wall_s = time.perf_counter() - started
    return n * round(duration_s / dt_s) / wall_s


def bench(preset: str, law: str, sizes: Sequence[int], duration_s: float,
          rate_hz: float | None, end_to_end: bool,
          sea_state: int | None = None, sensors: str | None = None) -> Iterator[str]:
    """The report's lines, each as soon as measured: the scalar rate, then per size the
    batch rate and its ratio to the scalar one; ``sensors``: a preset for every run."""
    scenario = load_scenario(preset, {"sea_state": sea_state, "sensors": sensors})
    scalar_rate(scenario, law, WARM_UP_S, rate_hz)  # the compiled kernels load once a process
    batch_rate(scenario, law, 2, WARM_UP_S, rate_hz)  # and the batch's (its typed lists 0.8 s)
    scalar = scalar_rate(scenario, law, duration_s, rate_hz)
    rate = "every step" if rate_hz is None else f"{rate_hz:g} Hz"
    sea = "calm" if sea_state is None else f"sea state {sea_state}"
    sensed = ("perfect sensors" if scenario.sensors.is_perfect
              else f"sensors {sensors or 'of the scenario'}")
    yield from [f"preset {preset}, law {law}, {duration_s:g} s at dt = {scenario.plant.dt_s:g} s, "
             f"odometry {rate}, {sea}, {sensed}",
             f"scalar loop (simulate_law): {scalar:,.0f} scenario-steps/s",
             f"target end to end: {TARGET_RATE:,} scenario-steps/s",
             "N | batch core scenario-steps/s | x scalar"
             + (" | end to end (BatchEngine.run_chunk) | x scalar" if end_to_end else "")]
    for n in sizes:
        batch = batch_rate(scenario, law, n, duration_s, rate_hz)
        line = f"{n} | {batch:,.0f} | {batch / scalar:.1f}"
        if end_to_end:
            whole = end_to_end_rate(preset, law, n, duration_s, scenario.plant.dt_s, rate_hz,
                                    sea_state, sensors)
            line += f" | {whole:,.0f} | {whole / scalar:.1f}"
        yield line
