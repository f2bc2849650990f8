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


@pytest.hookimpl(wrapper=True, tryfirst=True)
def pytest_runtest_makereport(item, call):
    """Keep each phase's report on the item, for fixtures that act on a failure."""
    report = yield
    setattr(item, f"report_{report.when}", report)
    return report


LOG_TAIL_LINES = 40


@pytest.fixture
def nodes(request, colcon_install, domain_id, tmp_path):
    """Start installed executables on this test's domain; all are stopped afterwards. When
    the test failed, the end of each node's log is printed (shown with the failure, so that
    a CI log says what the nodes said)."""
    processes = NodeProcesses(colcon_install, domain_id, tmp_path)
    yield processes
    processes.stop_all()
    report = getattr(request.node, "report_call", None)
    if report is not None and report.failed:
        for label in processes.procs:
            tail = processes.log(label).splitlines()[-LOG_TAIL_LINES:]
            print(f"--- {label}.log (last {LOG_TAIL_LINES} lines) ---", *tail, sep="\n")


@pytest.fixture(scope="session")
def vessel_keys(tmp_path_factory):
    """(path, KeyRing) of a fresh key file, mode 0600, as a sea trial would make it."""
    from mass_control.bridge.keys import load_key_file, write_new_key_file
    path = tmp_path_factory.mktemp("keys") / "vessel.key"
    write_new_key_file(path, key_id=1)
    return path, load_key_file(path)
