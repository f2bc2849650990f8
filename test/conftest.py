"""Shared fixtures: the paper's vessel, a colcon install of the package, node processes."""

import pytest
from ros_harness import COLCON, NodeProcesses, colcon_build, unique_domain_id

from mass_sim.config_files import config_file
from mass_sim.vessel import VesselParameters


@pytest.fixture
def paper_vessel():
    """VesselParameters of config/vessels/paper_mass.yaml."""
    return VesselParameters.from_yaml(config_file("vessels", "paper_mass"))


@pytest.fixture(scope="session")
def colcon_install(tmp_path_factory):
    """The package built by colcon in a temporary workspace, once per session."""
    if not COLCON.exists():
        pytest.fail(f"colcon is not installed beside the running python ({COLCON}); "
                    "run make setup")
    return colcon_build(tmp_path_factory.mktemp("colcon"))


@pytest.fixture
def domain_id():
    """A DDS domain of this test's own."""
    return unique_domain_id()


@pytest.fixture
def nodes(colcon_install, domain_id, tmp_path):
    """Start installed executables on this test's domain; all are stopped afterwards."""
    processes = NodeProcesses(colcon_install, domain_id, tmp_path)
    yield processes
    processes.stop_all()


@pytest.fixture(scope="session")
def vessel_keys(tmp_path_factory):
    """(path, KeyRing) of a fresh key file, mode 0600, as a sea trial would make it."""
    from mass_control.bridge.keys import load_key_file, write_new_key_file
    path = tmp_path_factory.mktemp("keys") / "vessel.key"
    write_new_key_file(path, key_id=1)
    return path, load_key_file(path)
