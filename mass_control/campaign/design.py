"""The cases of a campaign: laws x seeds x grid points x random-design points, and chunks.

The order is fixed by the spec alone (grid point, design point, seed, law, innermost last),
so a chunk of the same spec and code always holds the same cases, whatever cluster runs it.
Random designs use ``scipy.stats.qmc`` (scrambled Sobol or Latin hypercube) seeded by the
spec's ``design.seed``: the same spec gives the same points.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

from scipy.stats import qmc

from mass_control.campaign.spec import NAMED_AXES, CampaignSpec, RandomDesign


@dataclass(frozen=True)
class Case:
    """One run: law, scenario seed, the named axes (None: the scenario's own value), other
    settings as (axis, value) pairs (``law.*``, ``scenario.*``), duration [s], scenario."""

    index: int
    scenario: str
    duration_s: float
    law: str
    seed: int
    sea_state: int | None = None
    inertia_scale: float | None = None
    damping_scale: float | None = None
    odometry_rate_hz: float | None = None
    settings: tuple[tuple[str, Any], ...] = ()

    def key(self) -> dict[str, Any]:
        """Everything that defines the run, as plain JSON values (for content hashes)."""
        document = asdict(self)
        document["settings"] = [list(pair) for pair in self.settings]
        return document

    def axis_values(self) -> dict[str, Any]:
        """The values of the case's own axes: named ones given, and every setting."""
        named = {name: getattr(self, name) for name in NAMED_AXES
                 if getattr(self, name) is not None}
        return {**named, **dict(self.settings)}


def design_points(design: RandomDesign) -> list[dict[str, float | int]]:
    """The design's points, axis -> value, scaled from the unit cube to the ranges."""
    dimensions = len(design.ranges)
    sampler = (qmc.Sobol(dimensions, scramble=True, rng=design.seed) if design.method == "sobol"
               else qmc.LatinHypercube(dimensions, rng=design.seed))
    unit = sampler.random(design.samples)
    points = []
    for row in unit:
        point: dict[str, float | int] = {}
        for (name, (low, high)), u in zip(design.ranges, row):
            if name == "sea_state":  # integers low..high, each an equal share of the cube
                point[name] = min(int(low + math.floor(u * (high - low + 1))), int(high))
            else:
                point[name] = float(low + u * (high - low))
        points.append(point)
    return points


def grid_points(spec: CampaignSpec) -> list[dict[str, Any]]:
    """Every combination of the grid's axis values (one empty point without axes)."""
    names = spec.grid_axes
    return [dict(zip(names, values))
            for values in itertools.product(*(values for _, values in spec.axes))]


def with_axes(case: Case, values: dict[str, Any]) -> Case:
    """``case`` with named axes and settings taken from ``values``."""
    named = {name: value for name, value in values.items() if name in NAMED_AXES}
    settings = tuple((name, value) for name, value in values.items() if name not in NAMED_AXES)
    return replace(case, **named, settings=case.settings + settings)


def campaign_cases(spec: CampaignSpec) -> list[Case]:
    """All the campaign's cases, indexed 0..n-1 in the fixed order."""
    randoms = design_points(spec.design) if spec.design is not None else [{}]
    cases = []
    for grid, point, seed, law in itertools.product(grid_points(spec), randoms, spec.seeds,
                                                    spec.laws):
        base = Case(len(cases), spec.scenario, spec.duration_s, law, seed)
        cases.append(with_axes(base, {**grid, **point}))
    return cases


def chunks(cases: Sequence[Case], size: int) -> list[list[Case]]:
    """Consecutive chunks of ``size`` cases (the last may be shorter)."""
    return [list(cases[start:start + size]) for start in range(0, len(cases), size)]


def probe_cases(spec: CampaignSpec) -> list[Case]:
    """A few cases that together hold every law, axis value and design bound, to check a
    spec before any run (each value on its own, the others at the scenario's)."""
    values = [{}, *({name: value} for name, options in spec.axes for value in options)]
    if spec.design is not None:
        values += [{name: bound} for name, bounds in spec.design.ranges for bound in bounds]
    return [with_axes(Case(0, spec.scenario, spec.duration_s, law, spec.seeds[0]), point)
            for law in spec.laws for point in values]
