"""The bounded Gauss-Markov current: exact discretisation, autocorrelation, bounds."""

import math

import numpy as np
import pytest
from environment_statistics import bartlett_ar1_std, sample_autocorrelation

from mass_sim.environment.current import (
    CurrentConditions,
    CurrentField,
    GaussMarkovParameters,
    GaussMarkovProcess,
    reflect,
)
from mass_sim.environment.scaling import FroudeScale
from mass_sim.environment.seeds import generator, stream_sequence
from mass_sim.validation import ConfigurationError

UNBOUNDED = 1e6  # bounds a million sigma away: the reflection never acts


def process(sigma=0.1, time_constant_s=20.0, dt_s=1.0, lower=-UNBOUNDED, upper=UNBOUNDED,
            seed=0):
    parameters = GaussMarkovParameters(0.0, sigma, time_constant_s, lower, upper)
    return GaussMarkovProcess(parameters, dt_s, generator(stream_sequence(seed, "current")))


def test_unbounded_autocorrelation_lies_in_the_bartlett_band_of_exp_minus_mu_tau():
    # 200 000 samples at h = 1 s, 1/mu = 20 s: r_k against exp(-k h / 20) for k = 1..60
    # (three time constants), each within 1.96 Bartlett standard deviations (AR(1) closed
    # form with phi = exp(-mu h)).
    samples, lags = 200_000, np.arange(1, 61)
    r = sample_autocorrelation(process().series(samples), lags)
    phi = math.exp(-1.0 / 20.0)
    band = 1.96 * bartlett_ar1_std(phi, lags, samples)
    assert np.all(np.abs(r - phi**lags) < band), np.abs(r - phi**lags) / band


def test_discretisation_is_exact_even_for_a_step_of_one_time_constant():
    # h = 1/mu: exact gives r_1 = e^-1 and variance sigma^2; Euler would give r_1 = 1 - mu h = 0.
    # 100 000 samples: std of r_1 about 0.003 (Bartlett), of the variance about 0.5 %.
    series = process(sigma=0.2, time_constant_s=5.0, dt_s=5.0, seed=1).series(100_000)
    assert sample_autocorrelation(series, [1])[0] == pytest.approx(math.exp(-1.0), abs=0.012)
    assert np.var(series) == pytest.approx(0.04, rel=0.03)


def test_bounded_process_never_leaves_its_bounds_and_never_sticks_to_them():
    # Bounds at +-0.5 sigma are hit on most steps; one million steps of 1/100 time constant.
    bounded = process(sigma=1.0, time_constant_s=10.0, dt_s=0.1, lower=-0.5, upper=0.5, seed=2)
    series = bounded.series(1_000_000)
    assert series.min() >= -0.5 and series.max() <= 0.5
    assert series.min() < -0.499 and series.max() > 0.499  # it does reach both
    assert np.count_nonzero(np.abs(series) == 0.5) == 0  # reflection: no mass at a bound


def test_reflection_folds_values_back_into_the_interval():
    assert reflect(1.3, 0.0, 1.0) == pytest.approx(0.7)
    assert reflect(-0.2, 0.0, 1.0) == pytest.approx(0.2)
    assert reflect(2.5, 0.0, 1.0) == pytest.approx(0.5)  # folded twice
    assert reflect(-3.25, 0.0, 1.0) == pytest.approx(0.75)
    assert reflect(0.4, 0.0, 1.0) == 0.4
    assert reflect(7.0, 2.0, 2.0) == 2.0  # an empty interval


def test_the_first_value_is_drawn_from_the_stationary_distribution():
    first = [process(sigma=0.3, seed=seed).value for seed in range(2000)]
    # mean 0 +- 3 sigma / sqrt(2000); variance within 3 x its std sqrt(2/2000).
    assert abs(np.mean(first)) < 3 * 0.3 / math.sqrt(2000)
    assert np.var(first) == pytest.approx(0.09, rel=3 * math.sqrt(2 / 2000))


def test_current_velocity_points_where_the_current_goes():
    conditions = CurrentConditions(GaussMarkovParameters(0.5, 0.0, 100.0, 0.5, 0.5),
                                   GaussMarkovParameters(math.pi / 2, 0.0, 100.0,
                                                         math.pi / 2, math.pi / 2))
    rngs = stream_sequence(0, "current").spawn(2)
    field = CurrentField(conditions, 1.0, (generator(rngs[0]), generator(rngs[1])))
    north, east = field.velocity_ned()
    assert (north, east) == pytest.approx((0.0, 0.5))  # flowing east


def test_model_scale_current_is_the_full_scale_one_froude_scaled():
    speed = GaussMarkovParameters(0.3, 0.03, 600.0, 0.15, 0.45)
    direction = GaussMarkovParameters(3.0, 0.1, 1800.0, 2.7, 3.3)
    full_conditions = CurrentConditions(speed, direction)
    model_conditions = full_conditions.scaled(FroudeScale(70.0))

    def run(conditions, dt_s):
        rngs = stream_sequence(9, "current").spawn(2)
        return CurrentField(conditions, dt_s, (generator(rngs[0]), generator(rngs[1]))).series(500)

    full_speed, full_direction = run(full_conditions, 1.0)
    model_speed, model_direction = run(model_conditions, 1.0 / math.sqrt(70.0))
    np.testing.assert_allclose(model_speed, full_speed / math.sqrt(70.0), rtol=1e-9)
    np.testing.assert_allclose(model_direction, full_direction, rtol=1e-9)


@pytest.mark.parametrize("kwargs", [dict(mean=1.0, sigma=0.1, time_constant_s=10.0, lower=2.0,
                                         upper=3.0),
                                    dict(mean=0.0, sigma=-0.1, time_constant_s=10.0,
                                         lower=-1.0, upper=1.0),
                                    dict(mean=0.0, sigma=0.1, time_constant_s=0.0, lower=-1.0,
                                         upper=1.0)])
def test_bad_gauss_markov_parameters_are_refused(kwargs):
    with pytest.raises(ConfigurationError):
        GaussMarkovParameters(**kwargs)


def _python_process(parameters, dt_s, rng, samples):
    """The bounded recursion in plain Python, one normal at a time from blocks of 1024 (the
    first normal the stationary start), reflected by the Python ``reflect``."""
    decay = math.exp(-parameters.mu_per_s * dt_s)
    gain = parameters.sigma * math.sqrt(-math.expm1(-2.0 * parameters.mu_per_s * dt_s))
    normals = []
    values, deviation, reflections = [], None, 0
    while len(values) < samples:
        if not normals:
            normals = rng.standard_normal(1024).tolist()[::-1]
        normal = normals.pop()
        deviation = parameters.sigma * normal if deviation is None else (
            decay * deviation + gain * normal)
        value = parameters.mean + deviation
        if not parameters.lower <= value <= parameters.upper:
            value = reflect(value, parameters.lower, parameters.upper)
            deviation = value - parameters.mean
            reflections += 1
        values.append(value)
    return values, reflections


def test_the_compiled_blocks_are_the_python_recursion_bit_for_bit():
    """Steps, takes of odd sizes and a series across block ends, against the recursion in
    Python: every value equal, reflections included (tight bounds reflect most steps)."""
    parameters = GaussMarkovParameters(0.2, 0.3, 0.05, 0.15, 0.25)
    expected, reflections = _python_process(parameters, 0.001, np.random.default_rng(4), 5000)
    compiled = GaussMarkovProcess(parameters, 0.001, np.random.default_rng(4))
    got = [compiled.value] + [compiled.step() for _ in range(700)]
    got += compiled.take(1500).tolist() + [compiled.step() for _ in range(3)]
    got += compiled.series(5000 - len(got) + 1)[1:].tolist()
    assert got == expected
    assert reflections > 1000
