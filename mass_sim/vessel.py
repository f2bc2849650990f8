"""Vessel parameters (paper Sec. 6): the constant inertia, the damping coefficients and the
Froude scale of the vessel (``scale``: 70 for a 1:70 model, 1 at full scale; the stochastic
sea is scaled to it, docs/environment.md).

Damping coefficients (Eq. 30) are evaluated at the BODY velocities u [m/s], v [m/s],
r [rad/s]. Each ``d_ij`` is stored as three coefficients:

- ``d11 = (a, b, c)`` means d11 = a + b |u| + c u^2;
- ``d22, d23, d32, d33 = (a, b, c)`` mean d_ij = a + b |v| + c |r|.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

from mass_sim.config_files import load_yaml_mapping
from mass_sim.validation import ConfigurationError, finite_float, finite_vector, require_keys

Coefficients = tuple[float, float, float]
# Sections of a vessel file that describe the hull for the environmental loads, read by
# mass_sim.environment.loads.hull_description (not model parameters).
HULL_SECTIONS = ("hull", "windage", "wave_tables")


@dataclass(frozen=True)
class VesselParameters:
    """Rigid-body-plus-added inertia [kg, kg m] and damping coefficients of the 3-DOF ship."""

    m11: float
    m22: float
    m23: float
    m32: float
    m33: float
    d11: Coefficients
    d22: Coefficients
    d23: Coefficients
    d32: Coefficients
    d33: Coefficients
    scale: float = 1.0  # Froude scale factor lambda of this vessel (1: full scale)

    def __post_init__(self) -> None:
        """Reject an inertia whose symmetric part M_sym is not positive definite."""
        if self.m11 <= 0.0 or self.m22 <= 0.0 or self.m33 <= 0.0 \
                or self.m22 * self.m33 - self.m23 * self.m23 <= 0.0:
            raise ConfigurationError(
                "vessel inertia must make M_sym = [[m11,0,0],[0,m22,m23],[0,m23,m33]] positive "
                f"definite, got m11={self.m11}, m22={self.m22}, m23={self.m23}, m33={self.m33}"
            )

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any], where: str = "vessel") -> VesselParameters:
        """Build from a mapping with exactly the dataclass fields, validating every value."""
        names = [f.name for f in fields(cls)]
        require_keys(mapping, [*names, *HULL_SECTIONS], where)
        missing = [name for name in names if name not in mapping and name != "scale"]
        if missing:
            raise ConfigurationError(f"{where}: missing parameter(s) {missing}")
        values: dict[str, Any] = {"scale": finite_float(mapping.get("scale", 1.0),
                                                         f"{where}.scale",
                                                         strictly_positive=True)}
        for name in names:
            if name == "scale":
                continue
            if name.startswith("m"):
                values[name] = finite_float(mapping[name], f"{where}.{name}")
            else:
                values[name] = finite_vector(mapping[name], f"{where}.{name}")
        return cls(**values)

    @classmethod
    def from_yaml(cls, path: Path) -> VesselParameters:
        """Load from a YAML file holding the mapping of :meth:`from_mapping`."""
        return cls.from_mapping(load_yaml_mapping(path), where=str(path))

    def scaled(self, inertia_factor: float, damping_factor: float) -> VesselParameters:
        """A copy with every inertia and damping coefficient multiplied (plant-model mismatch)."""
        inertia = {name: getattr(self, name) * inertia_factor
                   for name in ("m11", "m22", "m23", "m32", "m33")}
        damping = {name: tuple(c * damping_factor for c in getattr(self, name))
                   for name in ("d11", "d22", "d23", "d32", "d33")}
        return replace(self, **inertia, **damping)
