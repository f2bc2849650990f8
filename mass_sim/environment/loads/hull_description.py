"""What a vessel's config file says about its hull for the environmental loads.

Three optional sections of ``config/vessels/<name>.yaml``, every value at the vessel's own
scale (the scale of its inertia and damping; a model ship's file holds model-scale values):

    hull:                       # main dimensions [m]
      length_m: 1.255
      beam_m: 0.29
    windage:                    # the hull above water (Blendermann 1994, wind_loads.py)
      vessel_type: offshore_supply_vessel
      frontal_area_m2: 0.0612   # A_F
      lateral_area_m2: 0.245    # A_L
      length_overall_m: 1.255   # L_oa
      lateral_centroid_m: 0.114 # s_L, forward of midships positive
    wave_tables:                # CSV files beside the config (rao_table.py)
      force_rao: paper_mass_force_rao.csv
      drift: paper_mass_wave_drift.csv

A missing section contributes no load of its kind (no windage: no wind load; no tables: no
wave load), so a vessel without them sails in a sea that moves only its water (the current).
The tables are read once per file and process (they do not change during a run).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from mass_sim.environment.loads.hull_loads import HullLoads
from mass_sim.environment.loads.wind_loads import Windage, blendermann_vessel
from mass_sim.environment.rao_table import DriftTable, RaoTable
from mass_sim.environment.realization import Environment
from mass_sim.validation import ConfigurationError, finite_float, require_keys, sub_mapping

LOAD_KINDS = ("waves", "drift", "wind")  # first-order waves, slow drift, wind
_WINDAGE_KEYS = ("vessel_type", "frontal_area_m2", "lateral_area_m2", "length_overall_m",
                 "lateral_centroid_m")


@dataclass(frozen=True)
class HullDescription:
    """Dimensions [m], windage and wave tables of one vessel, each None when not given."""

    length_m: float | None = None
    beam_m: float | None = None
    windage: Windage | None = None
    force_rao: RaoTable | None = None
    drift: DriftTable | None = None

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any], directory: Path,
                     where: str = "vessel") -> HullDescription:
        """The three sections of a vessel file whose tables lie in ``directory``."""
        hull = sub_mapping(mapping, "hull", where)
        require_keys(hull, ("length_m", "beam_m"), f"{where}.hull")
        dimensions = {key: finite_float(hull[key], f"{where}.hull.{key}", strictly_positive=True)
                      if key in hull else None for key in ("length_m", "beam_m")}
        return cls(**dimensions, windage=_windage(sub_mapping(mapping, "windage", where),
                                                  f"{where}.windage"),
                   **_tables(sub_mapping(mapping, "wave_tables", where), directory,
                             f"{where}.wave_tables"))

    def loads(self, environment: Environment,
              kinds: tuple[str, ...] = LOAD_KINDS) -> HullLoads | None:
        """The loads of ``kinds`` (a subset of :data:`LOAD_KINDS`) in ``environment``; None
        when none of them is both chosen and described (nothing to evaluate per step)."""
        parts = (self.force_rao if "waves" in kinds else None,
                 self.drift if "drift" in kinds else None,
                 self.windage if "wind" in kinds else None)
        if all(part is None for part in parts):
            return None
        return HullLoads.from_environment(environment, *parts)


def _windage(section: Mapping[str, Any], where: str) -> Windage | None:
    if not section:
        return None
    require_keys(section, _WINDAGE_KEYS, where)
    missing = [key for key in _WINDAGE_KEYS if key not in section]
    if missing:
        raise ConfigurationError(f"{where}: missing parameter(s) {missing}")
    return Windage(*(finite_float(section[key], f"{where}.{key}") for key in _WINDAGE_KEYS[1:]),
                   coefficients=blendermann_vessel(section["vessel_type"]))


def _tables(section: Mapping[str, Any], directory: Path, where: str) -> dict[str, Any]:
    require_keys(section, ("force_rao", "drift"), where)
    return {"force_rao": _read(RaoTable, directory / section["force_rao"])
            if "force_rao" in section else None,
            "drift": _read(DriftTable, directory / section["drift"])
            if "drift" in section else None}


@lru_cache(maxsize=16)
def _read(kind: type, path: Path) -> RaoTable | DriftTable:
    """One table, read once per process (a campaign builds thousands of plants)."""
    if not path.is_file():
        raise ConfigurationError(f"wave table {path} does not exist")
    return kind.from_csv(path)
