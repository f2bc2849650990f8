"""The one scenario loader: plant, reference, law parameter overrides and run settings.

Every command and every node takes a scenario (a preset name of ``config/scenarios`` or a
path to a YAML file) and loads it here; each builds its own part from the result: the plant
its vessel, model, disturbance and initial state, the controller its law, nominal model and
limits, the reference node its trajectory, the offline loop all of them (docs/architecture.md).

A scenario file has the keys ``description``, ``plant`` (validated by
:mod:`mass_sim.scenario`), ``control`` (the reference, per-law overrides and optionally the
``command_limits`` of :class:`CommandLimits`, default :data:`DEFAULT_LIMITS`), ``run``
(duration, divergence limits) and, optionally, ``environment`` (the seeded sea:
:class:`EnvironmentSettings`; absent: calm) and ``sensors`` (:class:`SensorParameters`;
absent: perfect measurements). :data:`OVERRIDES` names what the commands' flags and the
nodes' parameters may change in a loaded scenario (``--sea-state``, ``--seed``,
``--inertia-scale``, ``--damping-scale``, ``--sensors``). Law gains come from
``config/laws/<law>.yaml``, a ROS 2 parameter file (``/**: ros__parameters: ...``),
overridden by the scenario. Every section is validated when the file is loaded; an unknown
key is refused with its name.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mass_control.analysis.divergence import DivergenceLimits
from mass_control.controller.limits import DEFAULT_LIMITS, CommandLimits
from mass_control.laws import LAW_NAMES, ControlLaw, make_law
from mass_control.laws.registry import law_entry
from mass_control.reference.trajectory import CircleTrajectory, trajectory_from_mapping
from mass_sim.config_files import available, config_file, load_yaml_mapping
from mass_sim.environment.scaling import FroudeScale
from mass_sim.environment.seeds import stream_sequence
from mass_sim.environment.settings import EnvironmentSettings
from mass_sim.scenario import PlantScenario, plant_scenario_from_mapping
from mass_sim.sensors.model import SensorModel
from mass_sim.sensors.parameters import SensorParameters
from mass_sim.sensors.presets import PRESETS
from mass_sim.validation import (
    ConfigurationError,
    finite_float,
    require_keys,
    sub_mapping,
)


def ros_parameters(path: Path) -> dict[str, Any]:
    """The ``ros__parameters`` of the first node entry in a ROS 2 parameter file."""
    document = load_yaml_mapping(path)
    for node, entry in document.items():
        if isinstance(entry, Mapping) and isinstance(entry.get("ros__parameters"), Mapping):
            return dict(entry["ros__parameters"])
        raise ConfigurationError(f"{path}: entry {node!r} has no 'ros__parameters' mapping")
    raise ConfigurationError(f"{path}: no node entry with 'ros__parameters'")


def law_parameters(law: str, overrides: Mapping[str, Any] | None = None,
                   source: str | None = None) -> dict[str, Any]:
    """Parameters of ``law`` from ``config/laws/<law>.yaml`` (or ``source``), overridden."""
    law_entry(law)
    parameters = ros_parameters(config_file("laws", source or law))
    parameters.update(overrides or {})
    return parameters


# Override name -> the path of the key it replaces in the scenario file.
OVERRIDES: dict[str, tuple[str, ...]] = {
    "sea_state": ("environment", "sea_state"),
    "seed": ("environment", "seed"),
    "inertia_scale": ("plant", "mismatch", "inertia_factor"),
    "damping_scale": ("plant", "mismatch", "damping_factor"),
    "sensors": ("sensors", "preset"),
}


def add_override_arguments(parser: argparse.ArgumentParser) -> None:
    """The commands' flags for :data:`OVERRIDES` (absent: the scenario's own value)."""
    parser.add_argument("--sea-state", type=int, default=None,
                        help="sea state 0..6 of the scenario's environment (default: its own)")
    parser.add_argument("--seed", type=int, default=None, help="scenario seed (integer >= 0)")
    parser.add_argument("--inertia-scale", type=float, default=None,
                        help="plant inertia / nominal (model mismatch; controllers keep 1)")
    parser.add_argument("--damping-scale", type=float, default=None,
                        help="plant damping / nominal (model mismatch)")
    parser.add_argument("--sensors", default=None, metavar="PRESET",
                        help=f"sensor preset {list(PRESETS)} of the odometry the controller "
                             "receives (default: the scenario's)")


def override_values(args: argparse.Namespace) -> dict[str, Any]:
    """The :data:`OVERRIDES` that :func:`add_override_arguments` parsed (None: not given)."""
    return {name: getattr(args, name) for name in OVERRIDES}


def with_overrides(document: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict:
    """A copy of a scenario document with the :data:`OVERRIDES` in ``overrides`` applied
    (None values are left out); an unknown override name is a ConfigurationError."""
    require_keys(overrides, tuple(OVERRIDES), "scenario overrides")
    return with_settings(document, {".".join(OVERRIDES[name]): value
                                    for name, value in overrides.items() if value is not None})


def with_settings(document: Mapping[str, Any], settings: Mapping[str, Any]) -> dict:
    """A copy of a scenario document with each dotted key path of ``settings`` (e.g.
    ``"control.law_overrides.cst.k1"``) set to its value; missing sections are created, and
    :func:`load_scenario` then refuses any key that the scenario does not know."""
    result = copy.deepcopy(dict(document))
    for path, value in settings.items():
        *parents, key = path.split(".")
        section = result
        for parent in parents:
            section = section.setdefault(parent, {})
            if not isinstance(section, dict):
                raise ConfigurationError(f"parameter '{parent}' must be a mapping")
        section[key] = value
    return result


@dataclass(frozen=True)
class Scenario:
    """A named, validated scenario."""

    name: str
    description: str
    plant: PlantScenario
    trajectory: CircleTrajectory
    law_overrides: Mapping[str, Mapping[str, Any]]
    command_limits: CommandLimits
    duration_s: float
    limits: DivergenceLimits
    sensors: SensorParameters

    @property
    def environment(self) -> EnvironmentSettings:
        """The scenario's sea (calm when the file has none)."""
        return self.plant.environment

    def make_sensor(self, dt_s: float | None = None) -> SensorModel | None:
        """The seeded sensor model of a plant stepping every ``dt_s`` [s] (default: the
        scenario's step), from the scenario seed's sensors stream at the vessel's scale;
        None with perfect sensors (the odometry is then the true state, bit for bit)."""
        if self.sensors.is_perfect:
            return None
        return SensorModel(self.sensors, FroudeScale(self.plant.vessel.scale),
                           stream_sequence(self.environment.seed, "sensors"),
                           self.plant.dt_s if dt_s is None else dt_s)

    def law_parameters(self, law: str) -> dict[str, Any]:
        """The gains of ``law``: ``config/laws/<law>.yaml`` with this scenario's overrides."""
        return law_parameters(law, self.law_overrides.get(law, {}))

    def make_law(self, law: str, parameters: Mapping[str, Any] | None = None) -> ControlLaw:
        """The law on the nominal model, with ``parameters`` (default: :meth:`law_parameters`)."""
        chosen = self.law_parameters(law) if parameters is None else parameters
        return make_law(law, chosen, self.plant.nominal_model())


def load_scenario(name: str, overrides: Mapping[str, Any] | None = None,
                  settings: Mapping[str, Any] | None = None) -> Scenario:
    """Load ``config/scenarios/<name>.yaml`` (or a path to such a file) with ``overrides``
    (:data:`OVERRIDES`) and then ``settings`` (:func:`with_settings`) applied, and validate it."""
    path = config_file("scenarios", name)
    document = with_settings(with_overrides(load_yaml_mapping(path), overrides or {}),
                             settings or {})
    where = path.stem
    require_keys(document, ("description", "plant", "control", "run", "environment",
                            "sensors"), where)
    control = sub_mapping(document, "control", where)
    require_keys(control, ("reference", "law_overrides", "command_limits"), f"{where}.control")
    overrides = sub_mapping(control, "law_overrides", f"{where}.control")
    require_keys(overrides, LAW_NAMES, f"{where}.control.law_overrides")
    run = sub_mapping(document, "run", where)
    require_keys(run, ("duration_s", "divergence"), f"{where}.run")
    scenario = Scenario(
        name=where,
        description=str(document.get("description", "")),
        plant=dataclasses.replace(
            plant_scenario_from_mapping(sub_mapping(document, "plant", where), f"{where}.plant"),
            environment=EnvironmentSettings.from_mapping(
                sub_mapping(document, "environment", where), f"{where}.environment")),
        trajectory=trajectory_from_mapping(sub_mapping(control, "reference", f"{where}.control"),
                                           f"{where}.control.reference"),
        law_overrides=overrides,
        command_limits=CommandLimits.from_mapping(
            sub_mapping(control, "command_limits", f"{where}.control",
                        {"max_abs": list(DEFAULT_LIMITS.max_abs)}),
            f"{where}.control.command_limits"),
        duration_s=finite_float(run.get("duration_s", 100.0), f"{where}.run.duration_s",
                                strictly_positive=True),
        limits=DivergenceLimits.from_mapping(sub_mapping(run, "divergence", f"{where}.run")),
        sensors=SensorParameters.from_mapping(sub_mapping(document, "sensors", where),
                                              f"{where}.sensors"),
    )
    for law in overrides:  # validated now (a bad gain names itself), not when a node starts
        sub_mapping(overrides, law, f"{where}.control.law_overrides")
        law_entry(law).parameters.from_mapping(scenario.law_parameters(law))
    return scenario


def scenario_names() -> list[str]:
    """The scenario presets shipped in ``config/scenarios``."""
    return available("scenarios")
