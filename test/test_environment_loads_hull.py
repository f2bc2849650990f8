"""HullLoads, the one entry point: the earth-frame total is the body-frame parts summed and
rotated, the elevation and wind speed are the fields' own, missing tables add nothing, and
headings wrap."""

import math

import numpy as np
import pytest
from loads_doubles import SyntheticDrift, SyntheticRao

from mass_sim.environment.loads.hull_loads import HullLoads
from mass_sim.environment.loads.wave_loads import drift_force_body, first_order_force_body
from mass_sim.environment.loads.wind_loads import Windage, blendermann_vessel, wind_force_body
from mass_sim.environment.realization import build_environment
from mass_sim.environment.scaling import FroudeScale
from mass_sim.kinematics import earth_from_body
from mass_sim.validation import ConfigurationError

SCALE = FroudeScale(70.0)
WINDAGE = Windage(300.0, 1200.0, 88.0, 8.0,
                  blendermann_vessel("offshore_supply_vessel")).scaled(SCALE)
STATES = [(12.3, 1.5, -0.7, 0.4, 0.9, 0.05), (80.0, -3.0, 2.0, -2.9, 1.1, -0.1),
          (199.9, 10.0, 10.0, 6.2, 0.0, 0.0)]


@pytest.fixture(scope="module")
def environment():
    return build_environment(4, 11, 0.001, scale=SCALE.scale, direction_from_rad=0.5)


@pytest.fixture(scope="module")
def loads(environment):
    return HullLoads.from_environment(environment, force_rao=SyntheticRao(),
                                      drift=SyntheticDrift(), windage=WINDAGE)


@pytest.mark.parametrize("state", STATES)
def test_total_is_the_body_parts_summed_and_rotated_to_earth(loads, state):
    sample = loads.sample(*state)
    body = np.sum([sample.wave_first_order_body, sample.wave_drift_body, sample.wind_body],
                  axis=0)
    assert sample.total_earth == pytest.approx(earth_from_body(state[3], tuple(body)))
    assert loads.force_earth(*state) == sample.total_earth


@pytest.mark.parametrize("state", STATES)
def test_parts_are_the_wave_and_wind_loads_of_the_fields(environment, loads, state):
    """At a heading of the grid (here 23 deg) the wave parts are the exact-heading ones."""
    t, x, y, _, u, v = state
    psi = math.radians(23.0)
    sample = loads.sample(t, x, y, psi, u, v)
    waves, wind = environment.waves, environment.wind
    first = first_order_force_body(waves, SyntheticRao(), t, x, y, psi)
    drift = drift_force_body(waves, SyntheticDrift(), t, x, y, psi)
    assert sample.wave_first_order_body == pytest.approx(tuple(first),
                                                         abs=1e-12 * np.abs(first).max())
    assert sample.wave_drift_body == pytest.approx(tuple(drift), abs=1e-12 * np.abs(drift).max())
    assert sample.wave_elevation_m == pytest.approx(waves.elevation_at(t, x, y), abs=1e-15)
    assert sample.wind_speed_mps == pytest.approx(wind.speed_at(t), abs=1e-12)
    assert sample.wind_body == pytest.approx(wind_force_body(
        u, v, psi, sample.wind_speed_mps, wind.direction_from_rad + math.pi, WINDAGE))


def test_missing_tables_and_windage_add_nothing(environment):
    bare = HullLoads.from_environment(environment)
    for state in STATES:
        sample = bare.sample(*state)
        assert sample.total_earth == (0.0, 0.0, 0.0)
        assert sample.wave_elevation_m == pytest.approx(
            environment.waves.elevation_at(*state[:3]), abs=1e-15)


def test_calm_water_without_wind_gives_no_load():
    calm = build_environment(0, 1, 0.001, scale=SCALE.scale)
    loads = HullLoads.from_environment(calm, SyntheticRao(), SyntheticDrift(), WINDAGE)
    sample = loads.sample(*STATES[0][:4], 0.0, 0.0)  # at rest: no relative wind either
    assert sample.total_earth == pytest.approx((0.0, 0.0, 0.0))
    assert (sample.wave_elevation_m, sample.wind_speed_mps) == (0.0, 0.0)


def test_headings_a_turn_apart_give_the_same_load(loads):
    t, x, y, psi, u, v = STATES[0]
    once = np.array(loads.force_earth(t, x, y, psi, u, v))
    for turns in (-3, 1, 5):
        again = loads.force_earth(t, x, y, psi + 2 * math.pi * turns, u, v)
        np.testing.assert_allclose(again, once, rtol=1e-9, atol=1e-12 * np.abs(once).max())
    just_below = loads.force_earth(t, x, y, -1e-17, u, v)  # psi % 2 pi rounds to 2 pi
    np.testing.assert_allclose(just_below, loads.force_earth(t, x, y, 0.0, u, v), rtol=1e-12)


def test_bad_heading_grids_are_refused(environment):
    with pytest.raises(ConfigurationError, match="heading_nodes"):
        HullLoads.from_environment(environment, heading_nodes=2)


def test_a_hull_without_a_drift_table_has_the_same_first_order_force_and_no_drift(
        environment, loads):
    first_only = HullLoads.from_environment(environment, force_rao=SyntheticRao())
    for t, x, y, psi, _, _ in STATES:
        wave, drift, zeta, wind_speed = first_only.waves_at(t, x, y, psi)
        expected = loads.waves_at(t, x, y, psi)
        np.testing.assert_allclose(wave, expected[0], rtol=1e-13, atol=0.0)
        assert drift == (0.0, 0.0, 0.0)
        assert (zeta, wind_speed) == (expected[2], expected[3])


def test_the_array_parts_are_the_tuple_parts_without_the_mean_wind(loads, environment):
    out = np.empty(8)
    for t, x, y, psi, _, _ in STATES:
        wave, drift, zeta, wind_speed = loads.waves_at(t, x, y, psi)
        loads.parts_into(t, x, y, psi, out)
        assert out[:7].tolist() == [*wave, *drift, zeta]
        assert loads.wind_mean_mps + out[7] == wind_speed
    assert loads.wind_mean_mps == environment.wind.mean_speed_mps
