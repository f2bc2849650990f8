"""A campaign spec: the YAML file that says which runs a campaign is made of (docs/campaigns.md).

Keys: ``name``, ``scenario`` (a preset of ``config/scenarios`` or a path, relative to the spec
file), ``duration_s`` (simulated seconds per run), ``laws`` (list, or ``all``), ``seeds`` (a
count n for 0..n-1, or a list), ``axes`` (a full grid: axis -> list of values), ``design`` (a
seeded Sobol or Latin-hypercube sample over ranges), ``chunk_size`` (runs per task) and
``failure`` (when a bounded run still counts as failed). An axis is one of
:data:`NAMED_AXES`, ``law.<parameter>`` (a gain of each law; ``law.k1_x`` is the x entry of
the vector ``k1``) or ``scenario.<dotted.path>`` (any key of the scenario file). Every
error is one :class:`ConfigurationError` naming the key.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mass_control.laws import LAW_NAMES
from mass_sim.config_files import config_file, load_yaml_mapping
from mass_sim.validation import ConfigurationError, finite_float, one_of, require_keys

NAMED_AXES = ("sea_state", "inertia_scale", "damping_scale", "odometry_rate_hz")
AXIS_PREFIXES = ("law.", "scenario.")
DESIGN_METHODS = ("sobol", "lhs")
KEYS = ("name", "scenario", "duration_s", "laws", "seeds", "axes", "design", "chunk_size",
        "failure")
DEFAULT_CHUNK_SIZE = 4
DEFAULT_SATURATION_SHARE = 0.1


@dataclass(frozen=True)
class RandomDesign:
    """``samples`` points of a seeded Sobol or Latin-hypercube design over ``ranges``
    (axis -> (low, high)); ``sea_state`` is drawn as an integer in [low, high]."""

    method: str
    samples: int
    seed: int
    ranges: tuple[tuple[str, tuple[float, float]], ...]


@dataclass(frozen=True)
class CampaignSpec:
    """A validated campaign: what to run, how to chunk it, and what counts as a failure."""

    name: str
    scenario: str
    duration_s: float
    laws: tuple[str, ...]
    seeds: tuple[int, ...]
    axes: tuple[tuple[str, tuple[Any, ...]], ...]
    design: RandomDesign | None = None
    chunk_size: int = DEFAULT_CHUNK_SIZE
    saturation_share: float = DEFAULT_SATURATION_SHARE

    @property
    def grid_axes(self) -> tuple[str, ...]:
        """The names of the grid's axes, in the spec's order."""
        return tuple(name for name, _ in self.axes)

    @property
    def design_axes(self) -> tuple[str, ...]:
        """The names of the random design's axes (none without a design)."""
        return () if self.design is None else tuple(name for name, _ in self.design.ranges)

    def to_mapping(self) -> dict[str, Any]:
        """The spec as a mapping that :func:`spec_from_mapping` reads back (for campaign.json)."""
        document: dict[str, Any] = {
            "name": self.name, "scenario": self.scenario, "duration_s": self.duration_s,
            "laws": list(self.laws), "seeds": list(self.seeds),
            "axes": {name: list(values) for name, values in self.axes},
            "chunk_size": self.chunk_size, "failure": {"saturation_share": self.saturation_share}}
        if self.design is not None:
            document["design"] = {"method": self.design.method, "samples": self.design.samples,
                                  "seed": self.design.seed,
                                  "ranges": {name: list(bounds)
                                             for name, bounds in self.design.ranges}}
        return document


def axis_name(name: Any, where: str) -> str:
    """``name`` if it is a known axis (:data:`NAMED_AXES`, ``law.*``, ``scenario.*``)."""
    if not isinstance(name, str) or not (name in NAMED_AXES or any(
            name.startswith(prefix) and len(name) > len(prefix) for prefix in AXIS_PREFIXES)):
        raise ConfigurationError(f"{where}: unknown axis {name!r}; allowed: {list(NAMED_AXES)}, "
                                 "law.<parameter>, scenario.<path>")
    return name


def _integer(value: Any, name: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ConfigurationError(f"parameter '{name}' must be an integer >= {minimum}, "
                                 f"got {value!r}")
    return value


def _laws(value: Any) -> tuple[str, ...]:
    if value == "all":
        return LAW_NAMES
    if not isinstance(value, list) or not value:
        raise ConfigurationError(f"parameter 'laws' must be 'all' or a non-empty list of "
                                 f"{list(LAW_NAMES)}, got {value!r}")
    laws = tuple(one_of(law, "laws", LAW_NAMES) for law in value)
    if len(set(laws)) != len(laws):
        raise ConfigurationError(f"parameter 'laws' names a law twice: {value!r}")
    return laws


def _seeds(value: Any) -> tuple[int, ...]:
    if isinstance(value, list):
        seeds = tuple(_integer(seed, "seeds[]", 0) for seed in value)
        if not seeds or len(set(seeds)) != len(seeds):
            raise ConfigurationError(f"parameter 'seeds' must be distinct integers >= 0, "
                                     f"got {value!r}")
        return seeds
    return tuple(range(_integer(value, "seeds", 1)))


def _axes(value: Any) -> tuple[tuple[str, tuple[Any, ...]], ...]:
    if not isinstance(value, Mapping):
        raise ConfigurationError(f"parameter 'axes' must be a mapping, got {value!r}")
    axes = []
    for name, values in value.items():
        axis_name(name, "axes")
        if not isinstance(values, list) or not values:
            raise ConfigurationError(f"parameter 'axes.{name}' must be a non-empty list, "
                                     f"got {values!r}")
        if len({repr(item) for item in values}) != len(values):
            raise ConfigurationError(f"parameter 'axes.{name}' repeats a value: {values!r}")
        axes.append((name, tuple(values)))
    return tuple(axes)


def _design(value: Any, grid: tuple[str, ...]) -> RandomDesign:
    if not isinstance(value, Mapping):
        raise ConfigurationError(f"parameter 'design' must be a mapping, got {value!r}")
    require_keys(value, ("method", "samples", "seed", "ranges"), "design")
    method = one_of(value.get("method"), "design.method", DESIGN_METHODS)
    samples = _integer(value.get("samples"), "design.samples", 1)
    if method == "sobol" and samples & (samples - 1):
        raise ConfigurationError(f"parameter 'design.samples' must be a power of 2 for a Sobol "
                                 f"design (its balance needs it), got {samples}")
    ranges = value.get("ranges")
    if not isinstance(ranges, Mapping) or not ranges:
        raise ConfigurationError(f"parameter 'design.ranges' must be a non-empty mapping "
                                 f"axis: [low, high], got {ranges!r}")
    bounds = []
    for name, pair in ranges.items():
        where = f"design.ranges.{name}"
        if axis_name(name, "design.ranges") in grid:
            raise ConfigurationError(f"parameter '{where}': {name} is also a grid axis")
        if not isinstance(pair, list) or len(pair) != 2:
            raise ConfigurationError(f"parameter '{where}' must be [low, high], got {pair!r}")
        low, high = (finite_float(item, where) for item in pair)
        if not low < high:
            raise ConfigurationError(f"parameter '{where}' must have low < high, got {pair!r}")
        bounds.append((name, (low, high)))
    return RandomDesign(method, samples, _integer(value.get("seed", 0), "design.seed", 0),
                        tuple(bounds))


def spec_from_mapping(document: Mapping[str, Any], base: Path | None = None) -> CampaignSpec:
    """Validate a spec document; a relative scenario path is taken from ``base``."""
    require_keys(document, KEYS, "campaign spec")
    for key in ("name", "scenario", "duration_s", "laws", "seeds"):
        if key not in document:
            raise ConfigurationError(f"campaign spec: missing parameter '{key}'")
    name = document["name"]
    if not isinstance(name, str) or not name:
        raise ConfigurationError(f"parameter 'name' must be a non-empty string, got {name!r}")
    scenario = document["scenario"]
    if not isinstance(scenario, str) or not scenario:
        raise ConfigurationError(f"parameter 'scenario' must be a preset name or a path, "
                                 f"got {scenario!r}")
    if scenario.endswith((".yaml", ".yml")) and base is not None:
        scenario = str((base / scenario).resolve())
    config_file("scenarios", scenario)  # an unknown preset or a missing file, named now
    axes = _axes(document.get("axes", {}))
    failure = document.get("failure", {})
    if not isinstance(failure, Mapping):
        raise ConfigurationError(f"parameter 'failure' must be a mapping, got {failure!r}")
    require_keys(failure, ("saturation_share",), "failure")
    share = finite_float(failure.get("saturation_share", DEFAULT_SATURATION_SHARE),
                         "failure.saturation_share", minimum=0.0)
    if share > 1.0:
        raise ConfigurationError(f"parameter 'failure.saturation_share' must be <= 1, "
                                 f"got {share}")
    return CampaignSpec(
        name=name, scenario=scenario,
        duration_s=finite_float(document["duration_s"], "duration_s", strictly_positive=True),
        laws=_laws(document["laws"]), seeds=_seeds(document["seeds"]), axes=axes,
        design=(None if document.get("design") is None
                else _design(document["design"], tuple(name for name, _ in axes))),
        chunk_size=_integer(document.get("chunk_size", DEFAULT_CHUNK_SIZE), "chunk_size", 1),
        saturation_share=share)


def load_spec(path: Path) -> CampaignSpec:
    """Read and validate a spec file."""
    return spec_from_mapping(load_yaml_mapping(path), path.resolve().parent)
