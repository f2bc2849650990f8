"""Vessel parameters, plant scenarios and config files; plant equations and symmetries.

Spec: docs/model-and-laws.md, "Parameters" and "Disturbance (Eq. 29) and plant".
"""

import math

import numpy as np
import pytest

from mass_sim.config_files import config_file, load_yaml_mapping
from mass_sim.disturbance import NoDisturbance, PaperDisturbance
from mass_sim.integrator import rk4_step
from mass_sim.kinematics import earth_from_body
from mass_sim.model import ShipModel
from mass_sim.plant import ZERO, Plant
from mass_sim.scenario import plant_scenario_from_mapping
from mass_sim.validation import ConfigurationError
from mass_sim.vessel import VesselParameters

PAPER_VALUES = {
    "m11": 25.8, "m22": 33.8, "m23": 1.0115, "m32": -0.4087, "m33": 2.76,
    "d11": (0.72, 1.33, 5.87), "d22": (0.8896, 36.5, 0.805), "d23": (7.25, 0.8451, 3.45),
    "d32": (0.0313, 3.96, 0.13), "d33": (1.9, -0.08, 0.75),
    "scale": 70.0,  # the 1:70 model (the sea is Froude-scaled to it)
}


def _paper_mapping(**changes):
    mapping = {name: list(value) if isinstance(value, tuple) else value
               for name, value in PAPER_VALUES.items()}
    mapping.update(changes)
    return mapping


def _plant_section(name):
    return load_yaml_mapping(config_file("scenarios", name))["plant"]


# --- vessel parameters ---------------------------------------------------------------------

def test_shipped_vessel_file_holds_the_paper_values(paper_vessel):
    for name, value in PAPER_VALUES.items():
        # YAML decimals parse to the same doubles as the literals here.
        assert getattr(paper_vessel, name) == value, name


def test_vessel_from_mapping_accepts_the_paper_values():
    assert VesselParameters.from_mapping(_paper_mapping()) == VesselParameters(**PAPER_VALUES)


def test_vessel_from_mapping_rejects_a_missing_parameter():
    mapping = _paper_mapping()
    del mapping["d23"]
    with pytest.raises(ConfigurationError, match="d23"):
        VesselParameters.from_mapping(mapping)


def test_vessel_from_mapping_rejects_an_unknown_parameter():
    with pytest.raises(ConfigurationError, match="m12"):
        VesselParameters.from_mapping(_paper_mapping(m12=0.0))


def test_vessel_from_mapping_rejects_a_non_numeric_inertia():
    with pytest.raises(ConfigurationError, match=r"vessel\.m22"):
        VesselParameters.from_mapping(_paper_mapping(m22="heavy"))


def test_vessel_from_mapping_rejects_a_non_numeric_damping_coefficient():
    with pytest.raises(ConfigurationError, match=r"vessel\.d22\[1\]"):
        VesselParameters.from_mapping(_paper_mapping(d22=[0.8896, "x", 0.805]))


def test_vessel_from_mapping_rejects_a_damping_entry_of_wrong_length():
    with pytest.raises(ConfigurationError, match=r"vessel\.d11"):
        VesselParameters.from_mapping(_paper_mapping(d11=[0.72, 1.33]))


def test_vessel_from_mapping_rejects_nan():
    with pytest.raises(ConfigurationError, match=r"vessel\.m33"):
        VesselParameters.from_mapping(_paper_mapping(m33=float("nan")))


def test_vessel_from_mapping_rejects_nan_in_damping():
    with pytest.raises(ConfigurationError, match=r"vessel\.d33\[2\]"):
        VesselParameters.from_mapping(_paper_mapping(d33=[1.9, -0.08, float("nan")]))


def test_vessel_from_mapping_rejects_a_boolean_inertia():
    with pytest.raises(ConfigurationError, match=r"vessel\.m11"):
        VesselParameters.from_mapping(_paper_mapping(m11=True))


def test_vessel_rejects_inertia_that_is_not_positive_definite():
    # m22 m33 - m23^2 = 33.8 * 2.76 - 10^2 < 0.
    with pytest.raises(ConfigurationError, match=r"m23=10\.0"):
        VesselParameters.from_mapping(_paper_mapping(m23=10.0))


def test_vessel_rejects_non_positive_surge_inertia():
    with pytest.raises(ConfigurationError, match=r"m11=0\.0"):
        VesselParameters.from_mapping(_paper_mapping(m11=0.0))


def test_vessel_from_yaml_names_the_file_in_errors(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("m11: 25.8\n", encoding="utf-8")
    with pytest.raises(ConfigurationError, match=r"broken\.yaml.*missing"):
        VesselParameters.from_yaml(path)


def test_scaled_multiplies_every_inertia_and_damping_coefficient(paper_vessel):
    scaled = paper_vessel.scaled(1.5, 0.5)
    for name in ("m11", "m22", "m23", "m32", "m33"):
        # One multiplication: round-off only.
        assert getattr(scaled, name) == pytest.approx(1.5 * PAPER_VALUES[name], rel=1e-15)
    for name in ("d11", "d22", "d23", "d32", "d33"):
        expected = tuple(0.5 * c for c in PAPER_VALUES[name])
        assert getattr(scaled, name) == pytest.approx(expected, rel=1e-15)


def test_scaled_leaves_the_original_untouched(paper_vessel):
    paper_vessel.scaled(2.0, 3.0)
    assert paper_vessel == VesselParameters(**PAPER_VALUES)


# --- plant scenarios -----------------------------------------------------------------------

@pytest.mark.parametrize("name", ["paper", "paper_literal"])
def test_shipped_plant_presets_build_a_plant_at_rest_with_1_ms_step(name):
    scenario = plant_scenario_from_mapping(_plant_section(name))
    plant = scenario.build_plant()
    assert isinstance(plant, Plant)
    assert scenario.vessel == VesselParameters(**PAPER_VALUES)
    assert scenario.initial_state == (0.0,) * 6
    assert scenario.dt_s == 0.001
    assert (scenario.inertia_factor, scenario.damping_factor) == (1.0, 1.0)


def test_paper_preset_uses_derived_coriolis_and_disturbance_read_as_force():
    plant = plant_scenario_from_mapping(_plant_section("paper")).build_plant()
    assert plant.model.coriolis == "derived"
    assert isinstance(plant.disturbance, PaperDisturbance)
    assert plant.disturbance.inertia_scaling is False


def test_literal_preset_uses_printed_coriolis_and_inertia_scaling():
    plant = plant_scenario_from_mapping(_plant_section("paper_literal")).build_plant()
    assert plant.model.coriolis == "printed"
    assert isinstance(plant.disturbance, PaperDisturbance)
    assert plant.disturbance.inertia_scaling is True


def test_plant_mismatch_scales_the_plant_but_not_the_nominal_model():
    section = dict(_plant_section("paper"))
    section["mismatch"] = {"inertia_factor": 1.2, "damping_factor": 0.8}
    scenario = plant_scenario_from_mapping(section)
    # One multiplication: round-off only.
    assert scenario.build_plant().model.vessel.m22 == pytest.approx(1.2 * 33.8, rel=1e-15)
    assert scenario.build_plant().model.vessel.d22 == pytest.approx(
        tuple(0.8 * c for c in PAPER_VALUES["d22"]), rel=1e-15)
    assert scenario.nominal_model().vessel == VesselParameters(**PAPER_VALUES)


@pytest.mark.parametrize("factor", ["inertia_factor", "damping_factor"])
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_plant_mismatch_factor_not_above_zero_is_rejected(factor, value):
    section = dict(_plant_section("paper"))
    section["mismatch"] = {"inertia_factor": 1.0, "damping_factor": 1.0, factor: value}
    with pytest.raises(ConfigurationError, match=rf"plant\.mismatch\.{factor}"):
        plant_scenario_from_mapping(section)


def test_plant_scenario_rejects_an_unknown_coriolis_form():
    section = dict(_plant_section("paper"), coriolis="both")
    with pytest.raises(ConfigurationError, match=r"plant\.coriolis"):
        plant_scenario_from_mapping(section)


def test_plant_scenario_rejects_a_bad_disturbance_section_at_load_time():
    section = dict(_plant_section("paper"),
                   disturbance={"model": "paper_eq29", "inertia_scaling": "no"})
    with pytest.raises(ConfigurationError, match=r"disturbance\.inertia_scaling"):
        plant_scenario_from_mapping(section)


def test_plant_scenario_rejects_an_unknown_key():
    section = dict(_plant_section("paper"), dt_ms=1.0)
    with pytest.raises(ConfigurationError, match="dt_ms"):
        plant_scenario_from_mapping(section)


def test_plant_scenario_reads_the_initial_state():
    section = dict(_plant_section("paper"),
                   initial_state={"eta": [1.0, 2.0, 0.5], "eta_dot": [0.1, 0.0, -0.2]})
    scenario = plant_scenario_from_mapping(section)
    assert scenario.initial_state == (1.0, 2.0, 0.5, 0.1, 0.0, -0.2)


# --- config files --------------------------------------------------------------------------

def test_config_file_finds_a_shipped_preset():
    path = config_file("scenarios", "paper")
    assert path.name == "paper.yaml"
    assert path.is_file()


def test_config_file_rejects_an_unknown_preset_listing_the_available_ones():
    with pytest.raises(ConfigurationError, match="nope") as error:
        config_file("scenarios", "nope")
    assert "['paper', 'paper_literal']" in str(error.value)


def test_config_file_accepts_a_path_to_an_existing_yaml_file(tmp_path):
    path = tmp_path / "my_vessel.yaml"
    path.write_text("m11: 1.0\n", encoding="utf-8")
    assert config_file("vessels", str(path)) == path


def test_load_yaml_mapping_rejects_a_file_without_a_mapping(tmp_path):
    path = tmp_path / "list.yaml"
    path.write_text("- 1\n- 2\n", encoding="utf-8")
    with pytest.raises(ConfigurationError, match="mapping"):
        load_yaml_mapping(path)


# --- plant equations and symmetries --------------------------------------------------------

@pytest.mark.parametrize("coriolis", ["derived", "printed"])
def test_plant_acceleration_satisfies_eq2_with_disturbance(paper_vessel, coriolis):
    model = ShipModel(paper_vessel, coriolis)
    disturbance = PaperDisturbance(paper_vessel, inertia_scaling=True)
    plant = Plant(model, disturbance)
    state = (3.0, -1.0, 0.8, 0.6, -0.4, 0.3)
    u_c = (12.0, -7.0, 1.5)
    t = 4.0
    a = np.array(plant.acceleration(t, state, u_c))
    eta_dot = state[3:]
    lhs = model.inertia_matrix(state[2]) @ a
    rhs = (np.array(u_c) + disturbance.force_earth(t, state[2], eta_dot)
           - (model.coriolis_matrix(state[2], eta_dot)
              + model.damping_matrix(state[2], eta_dot)) @ np.array(eta_dot))
    # Forces ~ 10 N: round-off.
    np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-12)


def test_plant_derivative_evaluates_the_disturbance_at_the_stage_time(paper_vessel):
    plant = Plant(ShipModel(paper_vessel), PaperDisturbance(paper_vessel, False))
    rest = (0.0,) * 6
    # At rest only 0.01 sin t acts; t = pi/2 and t = 0 must give different accelerations.
    at_peak = plant.derivative(math.pi / 2.0, rest, (0.0, 0.0, 0.0))
    at_zero = plant.derivative(0.0, rest, (0.0, 0.0, 0.0))
    assert at_zero == (0.0,) * 6
    expected = ShipModel(paper_vessel).acceleration(0.0, (0.0, 0.0, 0.0), (0.01, 0.01, 0.01))
    # Same computation path: round-off only.
    assert at_peak[3:] == pytest.approx(expected, abs=1e-15)


@pytest.mark.parametrize("coriolis", ["derived", "printed"])
@pytest.mark.parametrize("disturbance", ["none", "paper", "paper_literal_body"])
def test_the_compiled_step_is_rk4_on_the_derivative_bit_for_bit(paper_vessel, coriolis,
                                                               disturbance):
    """Plant.advance (compiled) against the generic rk4_step on Plant.derivative, on random
    states, commands, held loads and currents, with a mismatched vessel: every bit."""
    vessel = paper_vessel.scaled(1.3, 0.7)
    kinds = {"none": NoDisturbance(), "paper": PaperDisturbance(vessel, False),
             "paper_literal_body": PaperDisturbance(vessel, True, "body")}
    plant = Plant(ShipModel(vessel, coriolis), kinds[disturbance])
    rng = np.random.default_rng(7)
    for trial in range(200):
        state = tuple(rng.normal(0.0, [5.0, 5.0, 3.0, 1.0, 1.0, 0.5]).tolist())
        u_earth = tuple(rng.normal(0.0, [30.0, 30.0, 20.0]).tolist())
        plant.load_earth = tuple(rng.normal(0.0, 2.0, 3).tolist()) if trial % 2 else ZERO
        plant.current_earth = (*rng.normal(0.0, 0.2, 2).tolist(), 0.0) if trial % 3 else None
        t_s = float(rng.uniform(0.0, 100.0))
        assert plant.advance(t_s, state, u_earth, 1e-3) == rk4_step(
            plant.derivative, t_s, state, u_earth, 1e-3)


def test_the_compiled_derivative_is_the_python_sum_of_its_forces(paper_vessel):
    """Plant.acceleration (compiled) is ShipModel.acceleration of U_c + U_d + U_env."""
    disturbance = PaperDisturbance(paper_vessel, True)
    plant = Plant(ShipModel(paper_vessel), disturbance)
    plant.load_earth, plant.current_earth = (0.5, -0.2, 0.1), (0.1, 0.05, 0.0)
    state, u_c, t_s = (1.0, 2.0, -0.4, 0.7, -0.2, 0.1), (10.0, -4.0, 2.0), 3.3
    d = disturbance.force_earth(t_s, state[2], state[3:])
    force = tuple(u + e + w for u, e, w in zip(u_c, d, plant.load_earth, strict=True))
    assert plant.acceleration(t_s, state, u_c) == ShipModel(paper_vessel).acceleration(
        state[2], state[3:], force, plant.current_earth)


def _rotate(alpha, vector):
    c, s = math.cos(alpha), math.sin(alpha)
    return (c * vector[0] - s * vector[1], s * vector[0] + c * vector[1], vector[2])


def _transform(alpha, offset, state):
    """Rotate a state by alpha about the origin, then translate the position by offset."""
    x, y, _ = _rotate(alpha, state[:3])
    xd, yd, r = _rotate(alpha, state[3:])
    return (x + offset[0], y + offset[1], state[2] + alpha, xd, yd, r)


def _run(plant, state, command, duration=5.0, dt=1e-3):
    """Trajectory under ``command(state)`` held over each step."""
    trajectory = [state]
    for k in range(round(duration / dt)):
        state = plant.step(k * dt, state, command(state), dt)
        trajectory.append(state)
    return np.array(trajectory)


START = (0.5, -1.0, 0.2, 0.3, 0.1, -0.05)


def _check_equivariance(plant, alpha, offset, command, rotated_command):
    base = _run(plant, START, command)
    moved = _run(plant, _transform(alpha, offset, START), rotated_command)
    expected = np.array([_transform(alpha, offset, tuple(state)) for state in base])
    # 5000 RK4 steps on states ~ 10: the two runs differ by round-off only.
    np.testing.assert_allclose(moved, expected, rtol=0, atol=1e-9)


@pytest.mark.parametrize("alpha", [0.7, -2.5, math.pi])
def test_plant_is_rotation_equivariant_under_a_constant_earth_force(paper_vessel, alpha):
    plant = Plant(ShipModel(paper_vessel, "derived"), NoDisturbance())
    force = (15.0, 6.0, 0.8)
    rotated = _rotate(alpha, force)  # tau_psi unchanged
    _check_equivariance(plant, alpha, (0.0, 0.0), lambda state: force,
                        lambda state: rotated)


def test_plant_is_rotation_equivariant_under_a_body_fixed_thrust(paper_vessel):
    # tau held in the body frame, sent as U_c = J(psi_k) tau each step: the rotated run
    # sees the same tau, so the same body motion.
    plant = Plant(ShipModel(paper_vessel, "derived"), NoDisturbance())
    tau = (20.0, -4.0, 1.2)

    def command(state):
        return earth_from_body(state[2], tau)

    _check_equivariance(plant, 1.3, (0.0, 0.0), command, command)


@pytest.mark.parametrize("coriolis", ["derived", "printed"])
def test_plant_is_translation_invariant(paper_vessel, coriolis):
    plant = Plant(ShipModel(paper_vessel, coriolis), NoDisturbance())
    force = (15.0, 6.0, 0.8)
    _check_equivariance(plant, 0.0, (40.0, -25.0), lambda state: force, lambda state: force)


def test_plant_is_rotation_and_translation_equivariant_together(paper_vessel):
    plant = Plant(ShipModel(paper_vessel, "derived"), NoDisturbance())
    force = (15.0, 6.0, 0.8)
    alpha = 0.9
    rotated = _rotate(alpha, force)
    _check_equivariance(plant, alpha, (40.0, -25.0), lambda state: force,
                        lambda state: rotated)
