"""SampledLoads: the wave part of U_env on a time grid, interpolated to each step.

Expected values are independent of the interpolation: a cubic it must reproduce, the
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
from mass_sim.environment.loads.sampled_loads import DEFAULT_INTERVAL_S, SampledLoads
from mass_sim.environment.loads.wave_loads import first_order_coefficients
from mass_sim.environment.settings import EnvironmentSettings
from mass_sim.kinematics import body_from_earth
from mass_sim.validation import ConfigurationError

DT_S = 0.001
# max over p in [0, 1] of |(p + 2) (p + 1) p (p - 1)| / 4!: the 4-point Lagrange remainder
# factor between the stencil's last two nodes (at p = 0.5)
REMAINDER = 2.5 * 1.5 * 0.5 * 0.5 / 24.0


class CubicSea:
    """A stand-in for HullLoads whose wave part is a cubic in time (and the wind speed too),
    and whose wind load is the wind speed along x: what an exact-for-cubics rule returns."""

    @staticmethod
    def cubic(t_s: float) -> float:
        return 1.5 - 0.7 * t_s + 0.3 * t_s**2 - 0.05 * t_s**3

    def waves_at(self, t_s, x_m, y_m, psi_rad):
        c = self.cubic(t_s)
        return (c, 2.0 * c, -c), (0.5 * c, 0.0, 0.0), 0.0, 3.0 * c

    def wind_at(self, u_mps, v_mps, psi_rad, wind_speed_mps):
        return (wind_speed_mps, 0.0, 0.0)


def test_a_cubic_load_is_reproduced_at_every_step():
    sampled = SampledLoads(CubicSea(), 0.005)
    state = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # heading 0: the earth frame is the body frame
    worst = 0.0
    for step in range(3000):
        t_s = step * DT_S
        c = CubicSea.cubic(t_s + 0.5 * DT_S)
        expected = (c + 0.5 * c + 3.0 * c, 2.0 * c, -c)
        got = sampled.for_step(t_s, state, DT_S)
        worst = max(worst, *(abs(g - e) for g, e in zip(got, expected, strict=True)))
    assert worst < 1e-12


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
