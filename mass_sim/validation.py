"""Validation helpers shared by every parameter set: one clear error per bad value."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any


class ConfigurationError(ValueError):
    """A parameter has a value that is not allowed; the message names it and what is allowed."""


def require_keys(mapping: Mapping[str, Any], allowed: Sequence[str], where: str) -> None:
    """Reject keys that no parameter set knows (typos must not be ignored silently)."""
    unknown = sorted(set(mapping) - set(allowed))
    if unknown:
        raise ConfigurationError(
            f"{where}: unknown parameter(s) {unknown}; allowed: {sorted(allowed)}"
        )


def finite_float(value: Any, name: str, *, minimum: float | None = None,
                 strictly_positive: bool = False) -> float:
    """Return ``value`` as a finite float, or raise naming ``name`` and the allowed range."""
    allowed = "a finite number"
    if strictly_positive:
        allowed += " > 0"
    elif minimum is not None:
        allowed += f" >= {minimum}"
    if isinstance(value, bool):
        raise ConfigurationError(f"parameter '{name}' must be {allowed}, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ConfigurationError(
            f"parameter '{name}' must be {allowed}, got {value!r}"
        ) from None
    if not math.isfinite(number):
        raise ConfigurationError(f"parameter '{name}' must be {allowed}, got {value!r}")
    if strictly_positive and number <= 0.0:
        raise ConfigurationError(f"parameter '{name}' must be {allowed}, got {value!r}")
    if minimum is not None and number < minimum:
        raise ConfigurationError(f"parameter '{name}' must be {allowed}, got {value!r}")
    return number


def finite_vector(value: Any, name: str, length: int = 3, *, minimum: float | None = None,
                  strictly_positive: bool = False) -> tuple[float, ...]:
    """Return ``value`` as a tuple of ``length`` finite floats (one per axis), or raise."""
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) \
            or len(value) != length:
        raise ConfigurationError(
            f"parameter '{name}' must be a list of {length} numbers, got {value!r}"
        )
    return tuple(
        finite_float(item, f"{name}[{index}]", minimum=minimum,
                     strictly_positive=strictly_positive)
        for index, item in enumerate(value)
    )


def one_of(value: Any, name: str, choices: Sequence[str]) -> str:
    """Return ``value`` if it is one of ``choices``, else raise listing them."""
    if value not in choices:
        raise ConfigurationError(
            f"parameter '{name}' must be one of {list(choices)}, got {value!r}"
        )
    return value


def sub_mapping(mapping: Mapping[str, Any], key: str, where: str,
                default: Mapping[str, Any] | None = None) -> Mapping[str, Any]:
    """``mapping[key]`` if it is a mapping (``default`` or {} if absent), else raise."""
    value = mapping.get(key, {} if default is None else default)
    if not isinstance(value, Mapping):
        raise ConfigurationError(f"parameter '{where}.{key}' must be a mapping, got {value!r}")
    return value
