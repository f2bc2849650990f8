"""Shared fixtures: the paper's vessel (Sec. 6) loaded from the shipped YAML file."""

import pytest

from mass_sim.config_files import config_file
from mass_sim.vessel import VesselParameters


@pytest.fixture
def paper_vessel():
    """VesselParameters of config/vessels/paper_mass.yaml."""
    return VesselParameters.from_yaml(config_file("vessels", "paper_mass"))
