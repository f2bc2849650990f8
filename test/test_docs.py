"""The documentation names what the code declares (so neither drifts from the other)."""

from ros_harness import REPO

from mass_control.nodes.controller import parameter_names
from mass_control.nodes.foxglove import FOXGLOVE_PARAMETERS
from mass_control.nodes.frame_adapter import ADAPTER_PARAMETERS
from mass_control.nodes.plant import plant_parameters
from mass_control.nodes.recorder import RECORDER_PARAMETERS
from mass_control.nodes.reference import REFERENCE_PARAMETERS
from mass_control.nodes.vessel_bridge import BRIDGE_PARAMETERS
from mass_control.nodes.viz import VIZ_PARAMETERS
from mass_control.scenario import load_scenario


def test_every_node_parameter_is_documented():
    page = (REPO / "docs" / "nodes.md").read_text()
    names = parameter_names(load_scenario("paper"))
    names |= {spec.name for spec in plant_parameters(1000.0)}
    names |= {spec.name for spec in REFERENCE_PARAMETERS}
    names |= {spec.name for spec in RECORDER_PARAMETERS}
    names |= {spec.name for spec in [*VIZ_PARAMETERS, *FOXGLOVE_PARAMETERS]}
    missing = sorted(name for name in names if f"`{name}`" not in page)
    assert not missing, f"docs/nodes.md does not mention {missing}"


def test_every_bridge_and_adapter_parameter_is_documented():
    page = (REPO / "docs" / "vessel-bridge.md").read_text()
    missing = sorted(spec.name for spec in [*BRIDGE_PARAMETERS, *ADAPTER_PARAMETERS]
                     if f"`{spec.name}`" not in page)
    assert not missing, f"docs/vessel-bridge.md does not mention {missing}"


def test_readme_links_every_page_of_docs():
    readme = (REPO / "README.md").read_text()
    missing = [page.name for page in sorted((REPO / "docs").glob("*.md"))
               if f"docs/{page.name}" not in readme]
    assert not missing, f"README.md does not link {missing}"


def test_readme_starts_with_the_two_commands():
    lines = (REPO / "README.md").read_text().splitlines()
    block = lines[lines.index("```bash") + 1: lines.index("```")]
    assert [line.split("#")[0].strip() for line in block] == ["make demo", "make test"]
