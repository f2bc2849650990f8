"""SampledLoads: the wave part of U_env on a time grid, interpolated to each step.

Expected values are independent of the interpolation: the cubic through the hull's own
nodes fitted by numpy, a cubic the power form must reproduce, the
Lagrange remainder bound computed from the realised components' amplitudes and encounter
frequencies, the load evaluated at every step along the same closed-loop states, and the
count of nodes a run needs.
"""

import dataclasses
import math
import re

import numpy as np
import pytest

from bench.sampled_loads import ComparedLoads
from mass_control.offline.closed_loop import run_closed_loop
from mass_control.scenario import load_scenario
from mass_sim.environment.loads.hull_loads import HullLoads
from mass_sim.environment.loads.sampled_loads import (
    DEFAULT_INTERVAL_S,
    SampledLoads,
    cubic_through,
)
from mass_sim.environment.loads.wave_loads import first_order_coefficients
from mass_sim.environment.settings import EnvironmentSettings
from mass_sim.kinematics import body_from_earth, earth_from_body
from mass_sim.validation import ConfigurationError

DT_S = 0.001
# max over p in [0, 1] of |(p + 2) (p + 1) p (p - 1)| / 4!: the 4-point Lagrange remainder
# factor between the stencil's last two nodes (at p = 0.5)
REMAINDER = 2.5 * 1.5 * 0.5 * 0.5 / 24.0


def test_the_cubic_through_four_values_of_a_cubic_is_that_cubic():
    def cubic(p):
        return 1.5 - 0.7 * p + 0.3 * p**2 - 0.05 * p**3

    assert cubic_through(*(cubic(p) for p in (-2.0, -1.0, 0.0, 1.0))) == pytest.approx(
        (1.5, -0.7, 0.3, -0.05), abs=1e-14)
    columns = np.array([[1.0, -3.0], [0.5, 2.0], [0.0, 4.0], [-1.0, 8.0]])  # two cubics
    expected = np.polynomial.polynomial.polyfit([-2.0, -1.0, 0.0, 1.0], columns, 3)
    np.testing.assert_allclose(np.array(cubic_through(*columns)), expected, atol=1e-13)


def test_a_step_is_the_lagrange_cubic_through_the_nodes_plus_the_wind_on_its_speed():
    """Along a turning, moving state at constant velocities (so a node's predicted pose is
    the same from whichever step first needs it), each step's load equals the expected
    value built from the hull's own evaluations: the nodes t_n = n Delta, n - 2 .. n + 1
    around the step's midpoint at the pose of the motion at t_n, the cubic through
    them (numpy's least-squares fit of degree 3, exact on 4 points), the wind load on the
    interpolated wind speed at the midpoint heading, turned by J(psi)."""
    scenario = load_scenario("paper", {"sea_state": 4, "seed": 5})
    hull_loads: HullLoads = scenario.plant.build_plant().loads.loads
    sampled = SampledLoads(hull_loads)
    delta = DEFAULT_INTERVAL_S
    for step in range(40):
        t_s = step * DT_S
        state = (1.0 + 0.4 * t_s, -0.5 + 0.1 * t_s, 0.2 + 0.3 * t_s, 0.4, 0.1, 0.3)
        got = sampled.for_step(t_s, state, DT_S)
        mid_s = t_s + 0.5 * DT_S
        n = math.floor(mid_s / delta)
        nodes = []
        for k in range(n - 2, n + 2):
            at_s = k * delta
            wave, drift, _, speed = hull_loads.waves_at(
                at_s, 1.0 + 0.4 * at_s, -0.5 + 0.1 * at_s, 0.2 + 0.3 * at_s)
            nodes.append([wave[0] + drift[0], wave[1] + drift[1], wave[2] + drift[2], speed])
        fit = np.polynomial.polynomial.polyfit([-2.0, -1.0, 0.0, 1.0], np.array(nodes), 3)
        at = np.polynomial.polynomial.polyval(mid_s / delta - n, fit)
        psi_mid = state[2] + 0.5 * DT_S * state[5]
        u, v, _ = body_from_earth(state[2], state[3:])
        wind = hull_loads.wind_at(u, v, psi_mid, at[3])
        expected = earth_from_body(psi_mid, tuple(at[:3] + np.array(wind)))
        scale = max(abs(value) for value in expected)
        assert got == pytest.approx(expected, abs=1e-11 * scale)
    assert any(abs(value) > 0.0 for value in hull_loads.wind_at(0.4, 0.1, 0.3, 2.0))


def test_interval_zero_is_the_midpoint_evaluation_bit_for_bit():
    scenario = load_scenario("paper", {"sea_state": 4, "seed": 3})
    hull_loads = scenario.plant.build_plant().loads.loads
    exact = SampledLoads(hull_loads, 0.0)
    state = (3.0, -1.0, 0.4, 0.8, 0.3, 0.05)
    for t_s in (0.0, 1.234, 17.5):
        half = 0.5 * DT_S
        u, v, _ = body_from_earth(state[2], state[3:])
        expected = hull_loads.force_earth(t_s + half, state[0] + half * state[3],
                                          state[1] + half * state[4],
                                          state[2] + half * state[5], u, v)
        assert exact.for_step(t_s, state, DT_S) == expected


@pytest.mark.parametrize("sea_state", [2, 4, 6])
def test_head_seas_at_constant_speed_stay_within_the_lagrange_remainder(sea_state):
    """First-order waves only, heading 0 (a grid node, so the load is exactly a sum of
    harmonics at the encounter frequencies), 1 m/s into the waves: |error| <= REMAINDER
    Delta^4 sum_j |A_j| omega_e,j^4 per dof, with A_j, omega_e,j from the realised sea.
    Sea state 1 has no first-order load (its waves, 32-231 rad/s at 1:70, lie above the
    force RAO table's 1-20 rad/s); its load is the wind's, tested in closed loop below."""
    scenario = load_scenario("paper", {"sea_state": sea_state, "seed": 2})
    environment = scenario.plant.environment.build(scenario.plant.vessel.scale, DT_S)
    hull_loads = scenario.plant.hull.loads(environment, ("waves",))
    waves, speed = environment.waves, 1.0
    # The sea comes from north: a vessel heading north (psi = 0) at x_dot > 0 meets it.
    assert scenario.plant.environment.direction_from_rad == 0.0
    rao = scenario.plant.hull.force_rao
    coefficients = first_order_coefficients(waves, rao, np.array([0.0]))[0]
    n = len(waves)
    amplitude = np.hypot(coefficients[:, :n], coefficients[:, n:])  # (3, n)
    omega_e = waves.harmonics.rows[:, 0] + waves.harmonics.rows[:, 1] * speed
    bound = REMAINDER * DEFAULT_INTERVAL_S**4 * (amplitude * omega_e**4).sum(axis=1)

    sampled, exact = SampledLoads(hull_loads), SampledLoads(hull_loads, 0.0)
    errors, loads = [], []
    for step in range(4000):
        t_s = step * DT_S
        state = (speed * t_s, 0.0, 0.0, speed, 0.0, 0.0)
        reference = exact.for_step(t_s, state, DT_S)
        errors.append(np.subtract(sampled.for_step(t_s, state, DT_S), reference))
        loads.append(reference)
    worst = np.abs(errors).max(axis=0)
    assert np.all(worst <= bound + 1e-12 * np.abs(loads).max())
    assert np.all(bound[:2] < 0.01 * np.abs(loads).max(axis=0)[:2])  # not a vacuous bound


@pytest.mark.parametrize("sea_state", [1, 6])
@pytest.mark.parametrize("law", ["cst", "ast_tde"])
def test_in_closed_loop_the_sampled_load_is_the_per_step_load_within_3e_4(sea_state, law):
    """Along the run's own states (transient, chattering, turns), the sampled load differs
    from the load evaluated at every step by < 3e-4 of its RMS, < 1e-3 of its largest value
    (measured up to 9e-5 and 4e-4 at sea states 1-6: bench.sampled_loads)."""
    scenario = load_scenario("paper", {"sea_state": sea_state, "seed": 1})
    plant = scenario.plant.build_plant()
    compared = ComparedLoads(plant.loads)
    plant.loads = compared
    run_closed_loop(plant, scenario.make_law(law), scenario.trajectory,
                    scenario.plant.initial_state, 8.0, DT_S, scenario.limits,
                    scenario.command_limits)
    applied, every_step = np.array(compared.applied), np.array(compared.unsampled)
    difference = applied - every_step
    rms = np.sqrt((difference**2).mean(axis=0)) / np.sqrt((every_step**2).mean(axis=0))
    largest = np.abs(difference).max(axis=0) / np.abs(every_step).max(axis=0)
    assert np.all(rms < 3e-4), rms
    assert np.all(largest < 1e-3), largest


def test_a_run_evaluates_one_node_per_interval_plus_the_first_stencil():
    scenario = load_scenario("paper", {"sea_state": 4, "seed": 1})
    sampled = scenario.plant.build_plant().loads
    steps = 10_000
    state = (0.0, 0.0, 0.0, 0.5, 0.0, 0.0)
    for step in range(steps):
        sampled.for_step(step * DT_S, state, DT_S)
    assert sampled.evaluations == round(steps * DT_S / DEFAULT_INTERVAL_S) + 3


def test_a_jump_in_time_starts_the_stencil_again():
    scenario = load_scenario("paper", {"sea_state": 4, "seed": 1})
    hull_loads: HullLoads = scenario.plant.build_plant().loads.loads
    state = (1.0, 2.0, 0.3, 0.5, -0.1, 0.02)
    stepped = SampledLoads(hull_loads)
    for step in range(5000):
        stepped.for_step(step * DT_S, state, DT_S)
    fresh = SampledLoads(hull_loads)
    assert stepped.for_step(1.0, state, DT_S) == fresh.for_step(1.0, state, DT_S)


def test_the_default_interval_is_the_scenarios_and_zero_is_allowed():
    scenario = load_scenario("paper", {"sea_state": 4})
    assert scenario.plant.build_plant().loads.interval_s == DEFAULT_INTERVAL_S
    settings = EnvironmentSettings.from_mapping({"sea_state": 4, "load_interval_s": 0})
    assert settings.load_interval_s == 0.0
    environment = dataclasses.replace(scenario.plant.environment, load_interval_s=0.0)
    plant = dataclasses.replace(scenario.plant, environment=environment).build_plant()
    assert plant.loads.interval_s == 0.0


@pytest.mark.parametrize("bad", [-0.001, math.nan, math.inf, "fast", True, None])
def test_a_bad_interval_is_one_error_naming_it(bad):
    with pytest.raises(ConfigurationError, match=re.escape("environment.load_interval_s")):
        EnvironmentSettings.from_mapping({"sea_state": 4, "load_interval_s": bad})
