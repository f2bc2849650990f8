"""Declared, described and validated node parameters (docs/ros-interfaces.md, Parameters).

Each node lists :class:`ParameterSpec` entries; :func:`declare_parameters` declares them
with a descriptor (description, read-only flag, range where one applies) and validates the
values it got from the command line or a ``--params-file``. A bad value raises
ConfigurationError naming the node, the parameter, the value and what is allowed; the node's
``main`` turns that into a message and exit code 2. Every parameter here is read-only, so
rclpy itself refuses any live change.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterException,
)
from rclpy.node import Node

from mass_sim.validation import ConfigurationError, finite_float, finite_vector, one_of


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter: name, default, description and the rule its value must obey.

    ``kind``: ``float`` (int accepted), ``int``, ``str``, ``bool``, ``float3`` (3 numbers).
    ``minimum`` / ``strictly_positive`` bound numbers; ``choices`` restricts strings.
    """

    name: str
    default: Any
    description: str
    kind: str = "float"
    minimum: float | None = None
    strictly_positive: bool = False
    choices: Sequence[str] = field(default_factory=tuple)

    def descriptor(self) -> ParameterDescriptor:
        """The ROS descriptor: description, read-only, numeric range where one applies."""
        descriptor = ParameterDescriptor(description=self.description, read_only=True)
        if self.choices:
            descriptor.additional_constraints = f"one of {list(self.choices)}"
        if self.kind in ("float", "float3"):
            descriptor.dynamic_typing = True  # accept 1000 for 1000.0 from the command line
            lower = self.minimum if self.minimum is not None else (
                0.0 if self.strictly_positive else None)
            if lower is not None and self.kind == "float":
                descriptor.floating_point_range = [FloatingPointRange(
                    from_value=lower, to_value=math.inf, step=0.0)]
        return descriptor

    def validate(self, value: Any, node_name: str) -> Any:
        """The value converted to its Python type, or ConfigurationError."""
        label = f"{node_name}.{self.name}"
        if self.kind == "float":
            return finite_float(value, label, minimum=self.minimum,
                                strictly_positive=self.strictly_positive)
        if self.kind == "float3":
            return finite_vector(list(value) if not isinstance(value, str) else value, label,
                                 minimum=self.minimum, strictly_positive=self.strictly_positive)
        if self.kind == "int":
            if isinstance(value, bool) or not isinstance(value, int):
                raise ConfigurationError(f"parameter '{label}' must be an integer, got {value!r}")
            return int(finite_float(value, label, minimum=self.minimum,
                                    strictly_positive=self.strictly_positive))
        if self.kind == "bool":
            if not isinstance(value, bool):
                raise ConfigurationError(f"parameter '{label}' must be true or false, "
                                         f"got {value!r}")
            return value
        if self.choices:
            return one_of(value, label, self.choices)
        if not isinstance(value, str):
            raise ConfigurationError(f"parameter '{label}' must be a string, got {value!r}")
        return value


def declare_parameters(node: Node, specs: Sequence[ParameterSpec]) -> dict[str, Any]:
    """Declare every spec on ``node`` and return the validated values by name."""
    values = {}
    for spec in specs:
        try:
            parameter = node.declare_parameter(spec.name, spec.default, spec.descriptor())
        except (InvalidParameterTypeException, InvalidParameterValueException,
                ParameterException) as error:
            raise ConfigurationError(
                f"parameter '{node.get_name()}.{spec.name}': {error}") from None
        values[spec.name] = spec.validate(parameter.value, node.get_name())
    return values


def scenario_parameter() -> ParameterSpec:
    """``scenario``: the one scenario every node builds its part from (mass_control.scenario)."""
    return ParameterSpec("scenario", "paper", "scenario preset name (config/scenarios) or path "
                         "to a scenario YAML file", kind="str")


def scenario_override_parameters() -> list[ParameterSpec]:
    """``sea_state``, ``seed``, ``inertia_scale``, ``damping_scale``, ``sensors``: what the
    commands' flags
    of the same names change in the scenario (-1 or 0: the scenario's own value)."""
    return [
        ParameterSpec("sea_state", -1, "sea state 0..6 of the scenario's environment "
                      "(-1: the scenario's)", kind="int", minimum=-1),
        ParameterSpec("seed", -1, "scenario seed (-1: the scenario's)", kind="int",
                      minimum=-1),
        ParameterSpec("inertia_scale", 0.0, "plant inertia / nominal, a model mismatch the "
                      "controller does not know (0: the scenario's)", minimum=0.0),
        ParameterSpec("damping_scale", 0.0, "plant damping / nominal (0: the scenario's)",
                      minimum=0.0),
        ParameterSpec("sensors", "", "sensor preset of the odometry (perfect, gnss, rtk; "
                      "empty: the scenario's)", kind="str"),
    ]


def scenario_overrides(values: dict[str, Any]) -> dict[str, Any]:
    """The declared override parameters as :func:`mass_control.scenario.load_scenario`
    overrides (the 'scenario's own' values left out)."""
    unset = {spec.name: spec.default for spec in scenario_override_parameters()}
    return {name: (None if values[name] == unset[name] else values[name]) for name in unset}


@dataclass(frozen=True)
class StringListSpec(ParameterSpec):
    """A string-array parameter (absent or ``[]``: the empty list)."""

    def validate(self, value: Any, node_name: str) -> list[str]:
        """The list of non-empty, stripped strings, or ConfigurationError."""
        if value is None:
            return []
        if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
            raise ConfigurationError(f"parameter '{node_name}.{self.name}' must be a list of "
                                     f"strings, got {value!r}")
        names = [v.strip() for v in value]
        if any(not v for v in names):
            raise ConfigurationError(f"parameter '{node_name}.{self.name}' has an empty "
                                     f"topic name: {list(value)!r}")
        return names
