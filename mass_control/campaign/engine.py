"""What runs a chunk of cases: the :class:`Engine` interface, the scalar loop, the batch core.

An engine is any picklable object with ``run_chunk(cases) -> rows``: one row (a flat dict,
:func:`case_row`) per case, in the cases' order, and equal for equal cases whatever process
runs it. :class:`ScalarEngine` runs each case with :func:`mass_control.simulate.simulate_law`;
:class:`BatchEngine` (the default) steps the cases of a chunk that the batch core covers
together with :func:`mass_control.batch.closed_loop.run_batch` and gives the others to the
scalar loop; both give the same rows (``test/test_batch.py``).
"""

from __future__ import annotations

import functools
import hashlib
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Protocol

import mass_control
import mass_sim
from mass_control.analysis.metrics import saturation_shares
from mass_control.analysis.summary import run_summary
from mass_control.batch.closed_loop import run_batch, unsupported_reason
from mass_control.campaign.design import Case
from mass_control.laws.registry import law_entry
from mass_control.offline.sampling import SampleSchedule
from mass_control.scenario import Scenario, load_scenario
from mass_control.simulate import simulate_law
from mass_sim.config_files import config_directory
from mass_sim.validation import ConfigurationError

AXES = ("x", "y", "psi")
MIN_BATCH = 8  # BatchEngine: smaller batches run faster in the scalar loop (bench)
# BatchEngine: scenarios in a sea per batch at most. Each holds its hull's wave and drift
# coefficients on 360 headings, 7 MB at 200 components (HullLoads): a batch of 256 peaks at
# 2.1 GB (docs/performance.md).
MAX_SEA_BATCH = 256
VECTOR_SUFFIXES = {"_x": 0, "_y": 1, "_psi": 2}


class Engine(Protocol):
    """Runs cases; rows in the cases' order (:func:`case_row`)."""

    def run_chunk(self, cases: Sequence[Case]) -> list[dict[str, Any]]:
        """One result row per case."""
        ...


@functools.cache
def code_version() -> str:
    """SHA-256 of the package's source (mass_control, mass_sim) and config files (not the
    campaign specs in ``config/campaigns``): results are reused only by the same code."""
    digest = hashlib.sha256()
    roots = [Path(mass_control.__file__).parent, Path(mass_sim.__file__).parent,
             config_directory()]
    for root in roots:
        for path in sorted(root.rglob("*")):
            if path.is_file() and path.suffix in (".py", ".yaml", ".csv") \
                    and path.relative_to(root).parts[0] != "campaigns":
                digest.update(f"{root.name}/{path.relative_to(root)}\0".encode())
                digest.update(path.read_bytes())
    return digest.hexdigest()


def _law_settings(scenario: Scenario, law: str,
                  settings: Sequence[tuple[str, Any]]) -> dict[str, Any]:
    """``law.<name>`` settings as scenario paths ``control.law_overrides.<law>.<name>``;
    ``law.k1_x`` replaces the x entry of the vector ``k1`` of the law's parameters; an
    optional parameter the law's file leaves out (``tde_filter_hz``) is one too."""
    parameters = {**law_entry(law).parameters.optional_defaults(),
                  **scenario.law_parameters(law)}
    changed: dict[str, Any] = {}
    for axis, value in settings:
        name = axis.removeprefix("law.")
        base, index = name, None
        for suffix, position in VECTOR_SUFFIXES.items():
            if name not in parameters and name.endswith(suffix):
                base, index = name.removesuffix(suffix), position
        if base not in parameters:
            raise ConfigurationError(f"axis '{axis}': law {law} has no parameter {base!r}; "
                                     f"it has {sorted(parameters)}")
        if index is None:
            changed[base] = value
        else:
            vector = list(changed.get(base, parameters[base]))
            if len(vector) != 3:
                raise ConfigurationError(f"axis '{axis}': {law}.{base} is not a 3-vector")
            vector[index] = value
            changed[base] = vector
    return {f"control.law_overrides.{law}.{name}": value for name, value in changed.items()}


def case_scenario(case: Case) -> Scenario:
    """The validated scenario of ``case``: overrides, ``scenario.*`` and ``law.*`` settings."""
    overrides = {"sea_state": case.sea_state, "seed": case.seed,
                 "inertia_scale": case.inertia_scale, "damping_scale": case.damping_scale}
    paths = {axis.removeprefix("scenario."): value for axis, value in case.settings
             if axis.startswith("scenario.")}
    scenario = load_scenario(case.scenario, overrides, paths)
    laws = [(axis, value) for axis, value in case.settings if axis.startswith("law.")]
    if not laws:
        return scenario
    return load_scenario(case.scenario, overrides,
                         {**paths, **_law_settings(scenario, case.law, laws)})


def sample_schedule(rate_hz: float | None, dt_s: float) -> SampleSchedule:
    """Odometry every 1 / (rate dt) integration steps (every step for None); the rate must
    divide the integration rate 1 / dt, as the plant node requires."""
    if rate_hz is None:
        return SampleSchedule()
    if isinstance(rate_hz, bool) or not isinstance(rate_hz, int | float) or not rate_hz > 0:
        raise ConfigurationError(f"axis 'odometry_rate_hz' must be a number > 0, got {rate_hz!r}")
    period = 1.0 / (rate_hz * dt_s)
    steps = round(period)
    if steps < 1 or abs(period - steps) > 1e-9 * period:
        raise ConfigurationError(f"axis 'odometry_rate_hz': {rate_hz} Hz does not divide the "
                                 f"integration rate {1.0 / dt_s:g} Hz")
    return SampleSchedule(steps)


def case_row(case: Case, scenario: Scenario, schedule: SampleSchedule, summary: dict[str, Any],
             shares: dict[str, float]) -> dict[str, Any]:
    """The result row from a run's ``summary`` (:func:`run_summary`) and saturation
    ``shares`` (:func:`saturation_shares`): the case's axes (named ones as the scenario has
    them), the outcome, every metric of docs/metrics.md flattened as ``<metric>_<axis>``, the
    saturation shares (``saturation_share`` on any body axis,
    ``saturation_share_<surge|sway|yaw>``), wall time [s] and the code version."""
    row: dict[str, Any] = {
        "case_index": case.index, "law": case.law, "seed": case.seed,
        "sea_state": scenario.environment.sea_state,
        "inertia_scale": scenario.plant.inertia_factor,
        "damping_scale": scenario.plant.damping_factor,
        "odometry_rate_hz": 1.0 / (schedule.period_steps * scenario.plant.dt_s),
        **dict(case.settings), "duration_s": case.duration_s,
    }
    for key, value in summary.items():
        if isinstance(value, dict):
            row.update({f"{key}_{axis}": item for axis, item in value.items()})
        elif key != "law":
            row[key] = value
    row["saturation_share"] = shares["any"]
    row.update({f"saturation_share_{axis}": share for axis, share in shares.items()
                if axis != "any"})
    row["code_version"] = code_version()
    return row


class ScalarEngine:
    """Each case on its own with the scalar offline loop (``simulate_law``)."""

    def check(self, case: Case) -> None:
        """Build the case's scenario and schedule without running it (errors now, not on a
        worker)."""
        sample_schedule(case.odometry_rate_hz, case_scenario(case).plant.dt_s)

    def run_chunk(self, cases: Sequence[Case]) -> list[dict[str, Any]]:
        """One row per case, in order."""
        return [self.run_case(case, case_scenario(case)) for case in cases]

    def run_case(self, case: Case, scenario: Scenario) -> dict[str, Any]:
        """The row of ``case``, whose scenario is ``scenario`` (:func:`case_scenario`)."""
        schedule = sample_schedule(case.odometry_rate_hz, scenario.plant.dt_s)
        run = simulate_law(scenario, case.law, duration_s=case.duration_s, schedule=schedule)
        return case_row(case, scenario, schedule, run_summary(run),
                        saturation_shares(run.series, scenario.command_limits.max_abs))


def batches_of(members: Sequence[Any], in_sea: bool,
               limit: int = MAX_SEA_BATCH) -> list[Sequence[Any]]:
    """``members`` as the batches the batch core runs: all at once in calm water, at most
    ``limit`` at a time in a sea (:data:`MAX_SEA_BATCH`, for memory)."""
    size = limit if in_sea else max(len(members), 1)
    return [members[start:start + size] for start in range(0, len(members), size)]


class BatchEngine(ScalarEngine):
    """The cases of a chunk that the batch core covers (a sea's loads sampled on a grid:
    :func:`unsupported_reason`) stepped together, one
    batch per step, duration, odometry rate and load interval (laws mixed; batches in a
    sea split into ``max_sea_batch`` at most, for memory); the others, and batches of fewer
    than ``min_batch`` cases (where the batch's numpy calls per step make it slower than
    the scalar loop, docs/performance.md), one by one by the scalar loop. Rows in the cases'
    order; a batched row's ``wall_s`` is its batch's wall time divided by the batch's size."""

    def __init__(self, min_batch: int = MIN_BATCH, max_sea_batch: int = MAX_SEA_BATCH) -> None:
        self.min_batch = min_batch
        self.max_sea_batch = max_sea_batch

    def run_chunk(self, cases: Sequence[Case]) -> list[dict[str, Any]]:
        """One row per case, in order."""
        rows: dict[int, dict[str, Any]] = {}
        batches: dict[tuple, list[tuple[int, Scenario]]] = {}
        scalar: list[tuple[int, Scenario]] = []
        for position, case in enumerate(cases):
            scenario = case_scenario(case)
            if unsupported_reason(scenario) is not None:
                scalar.append((position, scenario))
                continue
            schedule = sample_schedule(case.odometry_rate_hz, scenario.plant.dt_s)
            sea = not scenario.environment.is_calm
            key = (scenario.plant.dt_s, case.duration_s, schedule,
                   scenario.environment.load_interval_s if sea else None)
            batches.setdefault(key, []).append((position, scenario))
        for (_, duration_s, schedule, interval), members in batches.items():
            if len(members) < self.min_batch:
                scalar.extend(members)
                continue
            for batch in batches_of(members, interval is not None, self.max_sea_batch):
                self._run_batch(cases, batch, duration_s, schedule, rows)
        for position, scenario in scalar:
            rows[position] = self.run_case(cases[position], scenario)
        return [rows[position] for position in range(len(cases))]

    @staticmethod
    def _run_batch(cases: Sequence[Case], members: Sequence[tuple[int, Scenario]],
                   duration_s: float, schedule: SampleSchedule,
                   rows: dict[int, dict[str, Any]]) -> None:
        """Run ``members`` (position in ``cases``, scenario) as one batch into ``rows``."""
        runs = run_batch([scenario for _, scenario in members],
                         [cases[position].law for position, _ in members], duration_s, schedule)
        for (position, scenario), run in zip(members, runs, strict=True):
            rows[position] = case_row(cases[position], scenario, schedule, run.summary,
                                      run.saturation)
