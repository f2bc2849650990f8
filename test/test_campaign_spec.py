"""Campaign specs and designs: parsing, one-line errors, grid counts, Sobol/LHS ranges and
reproducibility, and law / scenario parameters as axes."""

import subprocess
import sys

import numpy as np
import pytest
from ros_harness import REPO

from mass_control.campaign.design import campaign_cases, chunks, design_points
from mass_control.campaign.engine import ScalarEngine, case_scenario, sample_schedule
from mass_control.campaign.runner import check_spec
from mass_control.campaign.spec import load_spec, spec_from_mapping
from mass_sim.validation import ConfigurationError

BASE = {"name": "t", "scenario": "paper", "duration_s": 5.0, "laws": ["cst", "st_tde"],
        "seeds": 3}


def spec(**changes):
    return spec_from_mapping({**BASE, **changes})


def test_grid_counts_and_order():
    grid = spec(axes={"sea_state": [0, 2], "inertia_scale": [0.7, 1.0, 1.3]})
    cases = campaign_cases(grid)
    assert len(cases) == 2 * 3 * 2 * 3  # laws x seeds x sea states x inertia scales
    assert [case.index for case in cases] == list(range(36))
    assert cases[0].law == "cst" and cases[1].law == "st_tde"  # law innermost, then seed
    assert [case.seed for case in cases[:6]] == [0, 0, 1, 1, 2, 2]
    assert {(c.sea_state, c.inertia_scale) for c in cases} == {
        (s, i) for s in (0, 2) for i in (0.7, 1.0, 1.3)}
    assert [len(part) for part in chunks(cases, 5)] == [5] * 7 + [1]


def test_seeds_as_list_and_all_laws():
    parsed = spec(seeds=[4, 9], laws="all")
    assert parsed.seeds == (4, 9)
    assert parsed.laws == ("cst", "st_tde", "ast_tde")
    assert len(campaign_cases(parsed)) == 6


@pytest.mark.parametrize("method", ["sobol", "lhs"])
def test_random_designs_in_range_and_reproducible(method):
    design = {"method": method, "samples": 16, "seed": 3,
              "ranges": {"damping_scale": [0.5, 1.5], "sea_state": [1, 4],
                         "law.k1_x": [0.1, 2.0]}}
    parsed = spec(design=design)
    points = design_points(parsed.design)
    assert len(points) == 16
    damping = np.array([p["damping_scale"] for p in points])
    gains = np.array([p["law.k1_x"] for p in points])
    assert np.all((damping >= 0.5) & (damping <= 1.5))
    assert np.all((gains >= 0.1) & (gains <= 2.0))
    assert {p["sea_state"] for p in points} <= {1, 2, 3, 4}
    # Stratified in each dimension: 16 points put 4 in each quarter of the damping range,
    # and 4 at each of the 4 sea states.
    assert np.histogram(damping, bins=4, range=(0.5, 1.5))[0].tolist() == [4, 4, 4, 4]
    assert sorted(p["sea_state"] for p in points) == [1] * 4 + [2] * 4 + [3] * 4 + [4] * 4
    assert points == design_points(spec(design=design).design)
    assert points != design_points(spec(design={**design, "seed": 4}).design)
    assert len(campaign_cases(parsed)) == 2 * 3 * 16


@pytest.mark.parametrize("changes, message", [
    ({"bogus": 1}, "unknown parameter(s) ['bogus']"),
    ({"laws": ["cst", "pid"]}, "'laws' must be one of"),
    ({"laws": []}, "'laws' must be 'all' or a non-empty list"),
    ({"seeds": 0}, "'seeds' must be an integer >= 1"),
    ({"seeds": [1, 1]}, "distinct"),
    ({"duration_s": -1}, "'duration_s' must be a finite number > 0"),
    ({"scenario": "nowhere"}, "unknown scenario 'nowhere'"),
    ({"axes": {"wind": [1]}}, "unknown axis 'wind'"),
    ({"axes": {"sea_state": []}}, "'axes.sea_state' must be a non-empty list"),
    ({"axes": {"sea_state": [1, 1]}}, "repeats a value"),
    ({"design": {"method": "grid", "samples": 4, "ranges": {"damping_scale": [0, 1]}}},
     "'design.method' must be one of"),
    ({"design": {"method": "sobol", "samples": 6, "ranges": {"damping_scale": [0, 1]}}},
     "power of 2"),
    ({"design": {"method": "lhs", "samples": 6, "ranges": {"damping_scale": [1, 0]}}},
     "low < high"),
    ({"axes": {"damping_scale": [1.0]},
      "design": {"method": "lhs", "samples": 6, "ranges": {"damping_scale": [0, 1]}}},
     "also a grid axis"),
    ({"failure": {"saturation_share": 2}}, "must be <= 1"),
    ({"chunk_size": 0}, "'chunk_size' must be an integer >= 1"),
])
def test_bad_specs_are_refused_by_name(changes, message):
    with pytest.raises(ConfigurationError) as error:
        spec(**changes)
    assert message in str(error.value)


@pytest.mark.parametrize("axes, message", [
    ({"sea_state": [9]}, "sea_state' must be one of"),
    ({"law.k9": [1.0]}, "law cst has no parameter 'k9'"),
    ({"scenario.plant.bogus": [1]}, "unknown parameter(s) ['bogus']"),
    ({"odometry_rate_hz": [30]}, "30 Hz does not divide the integration rate 1000 Hz"),
    ({"inertia_scale": ["big"]}, "inertia_factor"),
])
def test_bad_axis_values_are_refused_before_any_run(axes, message):
    with pytest.raises(ConfigurationError) as error:
        check_spec(spec(axes=axes), ScalarEngine())
    assert message in str(error.value)


def test_law_and_scenario_parameters_as_axes():
    parsed = spec(axes={"law.k1_x": [0.25], "scenario.control.command_limits.max_abs":
                        [[50.0, 60.0, 7.0]], "odometry_rate_hz": [12.5]})
    case = campaign_cases(parsed)[1]  # st_tde, seed 0
    scenario = case_scenario(case)
    gains = scenario.law_parameters("st_tde")
    default = case_scenario(campaign_cases(spec())[1]).law_parameters("st_tde")
    assert gains["k1"] == [0.25, *default["k1"][1:]]
    assert scenario.command_limits.max_abs == (50.0, 60.0, 7.0)
    assert sample_schedule(case.odometry_rate_hz, scenario.plant.dt_s).period_steps == 80


def test_cli_bad_spec_is_one_line_exit_2(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("name: x\nscenario: paper\nduration_s: 5\nlaws: all\nseeds: 2\n"
                    "axes: {inertia_scale: [0.5], colour: [1]}\n")
    result = subprocess.run([sys.executable, "-m", "mass_control.campaign", "run", str(path),
                             "--out", str(tmp_path / "out")], cwd=REPO, capture_output=True,
                            text=True, timeout=60, env={"PYTHONPATH": str(REPO), "PATH": ""})
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip().splitlines() == [
        "campaign: error: axes: unknown axis 'colour'; allowed: ['sea_state', "
        "'inertia_scale', 'damping_scale', 'odometry_rate_hz'], law.<parameter>, "
        "scenario.<path>"]
    assert not (tmp_path / "out").exists()


def test_spec_file_scenario_path_is_relative_to_the_spec(tmp_path):
    (tmp_path / "mine.yaml").write_text((REPO / "config/scenarios/paper.yaml").read_text())
    (tmp_path / "spec.yaml").write_text("name: x\nscenario: mine.yaml\nduration_s: 5\n"
                                        "laws: [cst]\nseeds: 1\n")
    assert load_spec(tmp_path / "spec.yaml").scenario == str(tmp_path / "mine.yaml")


def test_cli_report_of_a_directory_without_a_campaign_is_exit_2(tmp_path):
    result = subprocess.run([sys.executable, "-m", "mass_control.campaign", "report",
                             str(tmp_path)], cwd=REPO, capture_output=True, text=True,
                            timeout=60, env={"PYTHONPATH": str(REPO), "PATH": ""})
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        f"campaign: error: {tmp_path} holds no finished campaign (campaign.json and "
        "results.parquet)"]


@pytest.mark.parametrize("path", sorted((REPO / "config/campaigns").glob("*.yaml")),
                         ids=lambda path: path.stem)
def test_every_shipped_campaign_loads_and_its_first_cases_validate(path):
    spec = load_spec(path)
    cases = campaign_cases(spec)
    assert spec.name and len(cases) > 0
    check_spec(spec, ScalarEngine())  # the probe cases build their scenarios and laws
