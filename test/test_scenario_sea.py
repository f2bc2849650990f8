"""A scenario's sea, seed and model mismatch: loaded once, overridden by name, seeded.

The environment's own physics is tested in test_environment_*.py; here: what a scenario
makes of it. Expected values come from the loaded parts themselves (the nominal vessel file,
the factors given), never from a previous run.
"""

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest
import yaml
from ros_harness import REPO, child_env

from mass_control.analysis.summary import run_summary
from mass_control.scenario import OVERRIDES, load_scenario
from mass_control.simulate import simulate_law
from mass_sim.config_files import config_file, load_yaml_mapping
from mass_sim.validation import ConfigurationError

SHORT_S = 12.0


def test_without_an_environment_section_the_plant_is_calm_and_unchanged():
    scenario = load_scenario("paper")
    assert scenario.environment.is_calm and scenario.sensors.is_perfect
    plant = scenario.plant.build_plant()
    assert plant.environment is None and plant.current_earth is None


def test_the_same_seed_gives_the_same_run_and_another_seed_another():
    runs = [simulate_law(load_scenario("paper", {"sea_state": 4, "seed": seed}), "ast_tde",
                         duration_s=SHORT_S) for seed in (3, 3, 4)]
    np.testing.assert_array_equal(runs[0].series.eta, runs[1].series.eta)  # bit for bit
    assert not np.array_equal(runs[0].series.eta, runs[2].series.eta)


def test_a_sea_state_moves_the_ship_by_its_current():
    """Sea state 4 at 1:70 has a 3.2 cm/s current (environment targets): the calm and the
    seeded runs differ, both stay bounded."""
    calm = simulate_law(load_scenario("paper"), "cst", duration_s=SHORT_S)
    sea = simulate_law(load_scenario("paper", {"sea_state": 4, "seed": 1}), "cst",
                       duration_s=SHORT_S)
    assert calm.bounded and sea.bounded
    assert np.abs(calm.series.eta - sea.series.eta).max() > 1e-6


@pytest.mark.parametrize(("inertia", "damping"), [(0.7, 1.0), (1.3, 1.0), (1.0, 0.7),
                                                   (1.0, 1.3)])
def test_mismatch_scales_the_plant_only_and_every_law_stays_bounded(inertia, damping):
    nominal = load_yaml_mapping(config_file("vessels", "paper_mass"))
    scenario = load_scenario("paper", {"inertia_scale": inertia, "damping_scale": damping})
    plant = scenario.plant.build_plant().model.vessel
    assert plant.m11 == pytest.approx(nominal["m11"] * inertia)
    assert plant.m33 == pytest.approx(nominal["m33"] * inertia)
    assert plant.d22 == pytest.approx([c * damping for c in nominal["d22"]])
    for law in ("cst", "st_tde", "ast_tde"):
        controller_model = scenario.make_law(law).model.vessel
        assert controller_model.m11 == nominal["m11"] and controller_model.d22 == tuple(
            nominal["d22"])
        run = run_summary(simulate_law(scenario, law, duration_s=40.0))
        assert run["bounded"], (law, run["divergence_reason"])
        assert run["rms_error_after_10s"]["y"] < 5.0


def test_an_override_equals_the_same_value_written_in_the_file(tmp_path):
    document = load_yaml_mapping(config_file("scenarios", "paper"))
    document = {**document, "plant": {**document["plant"], "mismatch": {
        "inertia_factor": 1.3, "damping_factor": 0.7}}, "environment": {"sea_state": 2,
                                                                       "seed": 9}}
    path = tmp_path / "written.yaml"
    path.write_text(yaml.safe_dump(dict(document)))
    written = simulate_law(load_scenario(str(path)), "st_tde", duration_s=SHORT_S)
    overridden = simulate_law(load_scenario("paper", {
        "inertia_scale": 1.3, "damping_scale": 0.7, "sea_state": 2, "seed": 9}), "st_tde",
        duration_s=SHORT_S)
    np.testing.assert_array_equal(written.series.eta, overridden.series.eta)


@pytest.mark.parametrize(("overrides", "message"), [
    ({"sea_state": 9}, "sea_state"), ({"seed": -1}, "seed"), ({"seed": 1.5}, "seed"),
    ({"inertia_scale": 0.0}, "inertia_factor"), ({"damping_scale": float("nan")},
                                                  "damping_factor"),
    ({"wind": 3}, "wind"),
])
def test_a_bad_override_is_one_error_naming_it(overrides, message):
    with pytest.raises(ConfigurationError, match=message):
        load_scenario("paper", overrides)


def test_every_override_has_a_command_line_flag_and_the_json_says_which_sea():
    result = subprocess.run(
        [sys.executable, "-m", "mass_control.simulate", "--law", "cst", "--duration", "11",
         "--sea-state", "2", "--seed", "5", "--inertia-scale", "1.3", "--damping-scale", "0.9",
         "--sensors", "rtk", "--json"], cwd=REPO, env=child_env(), capture_output=True,
        text=True, timeout=120, stdin=subprocess.DEVNULL, check=False)
    assert result.returncode == 0, result.stderr
    document = json.loads(result.stdout)
    assert document["sea_state"] == 2 and document["seed"] == 5
    [run] = document["runs"]
    expected = run_summary(simulate_law(load_scenario("paper", {
        "sea_state": 2, "seed": 5, "inertia_scale": 1.3, "damping_scale": 0.9,
        "sensors": "rtk"}), "cst",
        duration_s=11.0))
    assert run["effort_eq32"] == expected["effort_eq32"]
    assert set(run["disturbance_rms"]) == {"x", "y", "psi"}
    assert all(value > 0.0 for value in run["disturbance_rms"].values())
    assert set(OVERRIDES) == {"sea_state", "seed", "inertia_scale", "damping_scale", "sensors"}


def test_disturbance_rms_is_the_rms_of_the_applied_force():
    run = simulate_law(load_scenario("paper"), "ast_tde", duration_s=SHORT_S)
    expected = np.sqrt(np.mean(run.series.disturbance_earth ** 2, axis=0))
    summary = run_summary(dataclasses.replace(run))
    assert [summary["disturbance_rms"][axis] for axis in ("x", "y", "psi")] == \
        pytest.approx(expected.tolist(), rel=1e-12)
