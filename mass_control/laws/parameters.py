"""Gains and options of the three laws (Table 1), validated in one place.

Every vector has one entry per axis (x, y, psi), i.e. the diagonal of the paper's matrix.
Units: lambda [1/s]; k1 [sqrt(m)/s^1.5 per axis, as the super-twisting term is k1 |s|^1/2];
k2 [m/s^3]; Mbar [kg, kg, kg m^2]; L [s]; phi, theta, eps dimensionless in the paper.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any, ClassVar

from mass_sim.validation import (
    ConfigurationError,
    finite_float,
    finite_vector,
    one_of,
    require_keys,
)

Vector = tuple[float, float, float]
ADAPTATION_RULES = ("shtessel", "paper")
MBAR_SCALINGS = ("interval", "constant")


def _vector(mapping: Mapping[str, Any], name: str, law: str, **rule: Any) -> Vector:
    return finite_vector(mapping[name], f"{law}.{name}", **rule)


@dataclass(frozen=True)
class LawParameters:
    """What every law has: the surface gain lambda and the assumed pre-start interval L."""

    law: ClassVar[str]
    lam: Vector
    L: float

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any]) -> LawParameters:
        """Validate ``mapping`` (YAML names: ``lambda``, ``k1``, ``Mbar``, ...) into ``cls``."""
        names = [_yaml_name(f.name) for f in fields(cls)]
        require_keys(mapping, [*names, "law"], f"law '{cls.law}'")
        missing = [name for name in names
                   if name not in mapping and name not in cls.optional_defaults()]
        if missing:
            raise ConfigurationError(f"law '{cls.law}': missing parameter(s) {missing}")
        merged = {**cls.optional_defaults(), **mapping}
        return cls(**{f.name: cls.validate(f.name, merged, cls.law) for f in fields(cls)})

    @classmethod
    def optional_defaults(cls) -> dict[str, Any]:
        """Parameters that may be left out of the YAML, with their defaults."""
        return {"L": 0.001}

    @classmethod
    def validate(cls, name: str, mapping: Mapping[str, Any], law: str) -> Any:
        """One field from ``mapping``, checked; subclasses add their own fields."""
        if name == "lam":
            return _vector(mapping, "lambda", law, strictly_positive=True)
        if name == "L":
            return finite_float(mapping["L"], f"{law}.L", strictly_positive=True)
        raise KeyError(name)


def _yaml_name(field_name: str) -> str:
    return "lambda" if field_name == "lam" else field_name


@dataclass(frozen=True)
class FixedGainParameters(LawParameters):
    """CST and the fixed part of ST-TDE: constant super-twisting gains k1, k2 > 0."""

    k1: Vector
    k2: Vector

    @classmethod
    def validate(cls, name: str, mapping: Mapping[str, Any], law: str) -> Any:
        """k1 and k2 must be > 0 on every axis."""
        if name in ("k1", "k2"):
            return _vector(mapping, name, law, strictly_positive=True)
        return super().validate(name, mapping, law)


@dataclass(frozen=True)
class CstParameters(FixedGainParameters):
    """Conventional super-twisting (Eq. 10 with P unknown): U = M(eta) v + N."""

    law: ClassVar[str] = "cst"


@dataclass(frozen=True)
class StTdeParameters(FixedGainParameters):
    """Super-twisting with time-delay estimation (Eq. 12-15), fixed gains."""

    law: ClassVar[str] = "st_tde"
    Mbar: Vector
    mbar_scaling: str
    tde_filter_hz: float
    state_filter_hz: float

    @classmethod
    def optional_defaults(cls) -> dict[str, Any]:
        """Mbar follows the sample interval unless told otherwise (laws/tde.py)."""
        return {**super().optional_defaults(), **TDE_DEFAULTS}

    @classmethod
    def validate(cls, name: str, mapping: Mapping[str, Any], law: str) -> Any:
        """Mbar must be > 0 on every axis."""
        tde = _validate_tde(name, mapping, law)
        return super().validate(name, mapping, law) if tde is None else tde


@dataclass(frozen=True)
class AstTdeParameters(LawParameters):
    """Adaptive super-twisting with TDE (Eq. 11-15): k1 adapted, k2 = 2 eps k1."""

    law: ClassVar[str] = "ast_tde"
    Mbar: Vector
    mbar_scaling: str
    tde_filter_hz: float
    state_filter_hz: float
    phi: Vector
    theta: Vector
    eps: Vector
    adaptation: str
    mu: Vector
    k1_min: Vector
    eta_m: Vector
    k1_initial: Vector

    @classmethod
    def optional_defaults(cls) -> dict[str, Any]:
        """Shtessel et al. (2010) defaults from docs/model-and-laws.md."""
        return {**super().optional_defaults(), **TDE_DEFAULTS, "adaptation": "shtessel",
                "mu": [0.5] * 3, "k1_min": [0.01] * 3, "eta_m": [0.1] * 3,
                "k1_initial": [0.0] * 3}

    @classmethod
    def validate(cls, name: str, mapping: Mapping[str, Any], law: str) -> Any:
        """Positive Mbar, phi, theta, eps, eta_m; non-negative mu, k1_min, k1_initial."""
        tde = _validate_tde(name, mapping, law)
        if tde is not None:
            return tde
        if name in ("phi", "theta", "eps", "eta_m"):
            return _vector(mapping, name, law, strictly_positive=True)
        if name in ("mu", "k1_min", "k1_initial"):
            return _vector(mapping, name, law, minimum=0.0)
        if name == "adaptation":
            return one_of(mapping[name], f"{law}.adaptation", ADAPTATION_RULES)
        return super().validate(name, mapping, law)


# The TDE's options against sensor noise (laws/tde.py, docs/sensors.md), off by default:
# tde_filter_hz: first-order low-pass on the estimate P~; state_filter_hz: velocity and
# acceleration from an alpha-beta-gamma filter on the measured pose (its pole frequency).
TDE_DEFAULTS = {"mbar_scaling": "interval", "tde_filter_hz": 0.0, "state_filter_hz": 0.0}


def _validate_tde(name: str, mapping: Mapping[str, Any], law: str) -> Any:
    """The TDE fields (Mbar > 0 per axis, mbar_scaling, the filters' frequencies >= 0 [Hz],
    0: off), or None for any other field."""
    if name == "Mbar":
        return _vector(mapping, name, law, strictly_positive=True)
    if name == "mbar_scaling":
        return one_of(mapping[name], f"{law}.mbar_scaling", MBAR_SCALINGS)
    if name in ("tde_filter_hz", "state_filter_hz"):
        return finite_float(mapping[name], f"{law}.{name}", minimum=0.0)
    return None

