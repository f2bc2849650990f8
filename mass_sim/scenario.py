"""The plant side of a scenario file (``config/scenarios/<name>.yaml``, section ``plant``).

It names the vessel, the Coriolis form, the disturbance, the plant-model mismatch, the
initial state and the integration step, and carries the scenario's sea
(:class:`EnvironmentSettings`, section ``environment``); :meth:`PlantScenario.build_plant`
turns it into a :class:`Plant`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from mass_sim.config_files import config_file, load_yaml_mapping
from mass_sim.disturbance import disturbance_from_mapping
from mass_sim.environment.loads.hull_description import HullDescription
from mass_sim.environment.loads.sampled_loads import SampledLoads
from mass_sim.environment.settings import EnvironmentSettings
from mass_sim.integrator import State
from mass_sim.model import CORIOLIS_FORMS, ShipModel
from mass_sim.plant import Plant
from mass_sim.validation import (
    finite_float,
    finite_vector,
    one_of,
    require_keys,
    sub_mapping,
)
from mass_sim.vessel import VesselParameters

CALM = EnvironmentSettings()  # no sea: what a scenario without an environment section has
NO_HULL = HullDescription()  # no windage, no wave tables: no loads but the current
PLANT_KEYS = ("dt_s", "vessel", "coriolis", "disturbance", "mismatch", "initial_state")


@dataclass(frozen=True)
class PlantScenario:
    """Everything the plant needs: vessel, model options, disturbance, x0 and dt [s]."""

    vessel: VesselParameters
    coriolis: str
    disturbance: Mapping[str, Any]
    inertia_factor: float
    damping_factor: float
    initial_state: State
    dt_s: float
    environment: EnvironmentSettings = CALM
    hull: HullDescription = NO_HULL

    def nominal_model(self) -> ShipModel:
        """The model as the controller knows it (no mismatch)."""
        return ShipModel(self.vessel, self.coriolis)

    def build_plant(self) -> Plant:
        """The simulated ship: vessel scaled by the mismatch factors, with its disturbance
        and, in a sea, the environment's current and the loads on its hull (the hull's loads
        are not scaled by the mismatch: they come from its shape, not its model)."""
        true_vessel = self.vessel.scaled(self.inertia_factor, self.damping_factor)
        environment = self.environment.build(self.vessel.scale, self.dt_s)
        hull_loads = None if environment is None else self.hull.loads(environment,
                                                                      self.environment.loads)
        loads = None if hull_loads is None else SampledLoads(hull_loads,
                                                             self.environment.load_interval_s)
        return Plant(ShipModel(true_vessel, self.coriolis),
                     disturbance_from_mapping(self.disturbance, true_vessel), environment, loads)


def plant_scenario_from_mapping(mapping: Mapping[str, Any],
                                where: str = "plant") -> PlantScenario:
    """Validate the ``plant`` section of a scenario file."""
    require_keys(mapping, PLANT_KEYS, where)
    vessel_name = mapping.get("vessel", "paper_mass")
    vessel_path = config_file("vessels", vessel_name)
    vessel_file = load_yaml_mapping(vessel_path)
    vessel = VesselParameters.from_mapping(vessel_file, where=str(vessel_path))
    mismatch = sub_mapping(mapping, "mismatch", where)
    require_keys(mismatch, ("inertia_factor", "damping_factor"), f"{where}.mismatch")
    initial = sub_mapping(mapping, "initial_state", where)
    require_keys(initial, ("eta", "eta_dot"), f"{where}.initial_state")
    eta = finite_vector(initial.get("eta", [0.0, 0.0, 0.0]), f"{where}.initial_state.eta")
    eta_dot = finite_vector(initial.get("eta_dot", [0.0, 0.0, 0.0]),
                            f"{where}.initial_state.eta_dot")
    disturbance = sub_mapping(mapping, "disturbance", where, {"model": "paper_eq29"})
    scenario = PlantScenario(
        vessel=vessel,
        coriolis=one_of(mapping.get("coriolis", "derived"), f"{where}.coriolis",
                        CORIOLIS_FORMS),
        disturbance=disturbance,
        inertia_factor=finite_float(mismatch.get("inertia_factor", 1.0),
                                    f"{where}.mismatch.inertia_factor", strictly_positive=True),
        damping_factor=finite_float(mismatch.get("damping_factor", 1.0),
                                    f"{where}.mismatch.damping_factor", strictly_positive=True),
        initial_state=eta + eta_dot,
        dt_s=finite_float(mapping.get("dt_s", 0.001), f"{where}.dt_s", strictly_positive=True),
        hull=HullDescription.from_mapping(vessel_file, vessel_path.parent, str(vessel_path)),
    )
    scenario.build_plant()  # validates the disturbance section now, not mid-run
    return scenario
