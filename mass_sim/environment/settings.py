"""The ``environment:`` section of a scenario file: which sea, from which seed.

    environment:
      sea_state: 4            # 0..6 (sea_state.py); absent or null: calm water, no sea
      seed: 7                 # integer >= 0: the scenario seed (seeds.py)
      gamma: 1.0              # JONSWAP peak enhancement (1: Pierson-Moskowitz)
      direction_from_rad: 0.0 # where waves and wind come from (NED); the current flows downwind
      loads: [waves, drift, wind]  # the loads on the hull to apply (default: all three)
      load_interval_s: 0.005  # their time grid (interpolated between); 0: at every step

The Froude scale is the vessel's (``scale`` in its config file), so the sea is the vessel's
sea. An absent section, or ``sea_state: null``, is calm: no environment is built and the
plant is exactly the one without this section. ``loads`` chooses among the first-order wave
force, the slow drift and the wind load (the current always acts, through the damping);
what the vessel's file does not describe (windage, wave tables) is not applied either.
``load_interval_s`` is the grid on which those loads are evaluated and interpolated
(:mod:`.loads.sampled_loads`; 0 evaluates them at every plant step's midpoint).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from mass_sim.environment.loads.hull_description import LOAD_KINDS
from mass_sim.environment.loads.sampled_loads import DEFAULT_INTERVAL_S
from mass_sim.environment.realization import Environment, build_environment
from mass_sim.environment.sea_state import LEVELS
from mass_sim.validation import ConfigurationError, finite_float, require_keys

KEYS = ("sea_state", "seed", "gamma", "direction_from_rad", "loads", "load_interval_s")


@dataclass(frozen=True)
class EnvironmentSettings:
    """A sea state (None: calm), the scenario seed and the sea's shape."""

    sea_state: int | None = None
    seed: int = 0
    gamma: float = 1.0
    direction_from_rad: float = 0.0
    loads: tuple[str, ...] = LOAD_KINDS
    load_interval_s: float = DEFAULT_INTERVAL_S

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any],
                     where: str = "environment") -> EnvironmentSettings:
        """Validate the section; one ConfigurationError naming the key otherwise."""
        require_keys(mapping, KEYS, where)
        level = mapping.get("sea_state")
        if level is not None and (isinstance(level, bool) or level not in LEVELS):
            raise ConfigurationError(f"parameter '{where}.sea_state' must be one of "
                                     f"{list(LEVELS)} or null (calm), got {level!r}")
        seed = mapping.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ConfigurationError(f"parameter '{where}.seed' must be an integer >= 0, "
                                     f"got {seed!r}")
        gamma = finite_float(mapping.get("gamma", 1.0), f"{where}.gamma", minimum=1.0)
        direction = finite_float(mapping.get("direction_from_rad", 0.0),
                                 f"{where}.direction_from_rad")
        loads = mapping.get("loads", list(LOAD_KINDS))
        if not isinstance(loads, list | tuple) or any(kind not in LOAD_KINDS for kind in loads):
            raise ConfigurationError(f"parameter '{where}.loads' must be a list of "
                                     f"{list(LOAD_KINDS)}, got {loads!r}")
        interval = finite_float(mapping.get("load_interval_s", DEFAULT_INTERVAL_S),
                                f"{where}.load_interval_s", minimum=0.0)
        return cls(level, seed, gamma, direction, tuple(dict.fromkeys(loads)), interval)

    @property
    def is_calm(self) -> bool:
        """True when no sea is to be built."""
        return self.sea_state is None

    def build(self, scale: float, dt_s: float) -> Environment | None:
        """The realised sea at 1 : ``scale`` for steps of ``dt_s`` [s], or None when calm."""
        if self.is_calm:
            return None
        return build_environment(self.sea_state, self.seed, dt_s, scale, self.gamma,
                                 self.direction_from_rad)
