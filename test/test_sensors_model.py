"""The sensor model against the statistics it claims: white noise, Gauss-Markov bias,
latency, dropouts, Froude scaling, determinism and the perfect preset.

Targets are computed here from the textbook definitions (chi-square and Bartlett bands,
binomial and geometric laws, exp(-h/T)); every band is a 99 % family-wise one, Bonferroni
over the quantities a test checks at once.
"""

import math

import numpy as np
import pytest
from environment_statistics import bartlett_ar1_std, chi_square_band, sample_autocorrelation
from scipy import stats

from mass_sim.environment.scaling import FroudeScale
from mass_sim.environment.seeds import STREAMS, generator, stream_sequence
from mass_sim.kinematics import (
    body_from_earth,
    earth_from_body,
    quaternion_to_yaw,
    unwrap_yaw,
    yaw_to_quaternion,
)
from mass_sim.measurement import (
    OdometrySample,
    measurement_from_odometry,
    noisy_fields,
    noisy_pose,
    odometry_from_state,
)
from mass_sim.sensors.model import SensorModel
from mass_sim.sensors.parameters import SensorParameters

ZERO_STATE = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
FIELDS = ("x", "y", "psi", "u", "v", "r")


def sensor(overrides, seed=0, scale=1.0, dt_s=0.001, preset="perfect"):
    parameters = SensorParameters.from_mapping({"preset": preset, **overrides})
    return SensorModel(parameters, FroudeScale(scale), stream_sequence(seed, "sensors"), dt_s)


EXTRACT = {"x": lambda s: s.x, "y": lambda s: s.y,
           "psi": lambda s: quaternion_to_yaw((s.qx, s.qy, s.qz, s.qw)),
           "u": lambda s: s.u, "v": lambda s: s.v, "r": lambda s: s.r}


def noise_series(model, steps, fields=FIELDS):
    """Fields of the odometry of a vessel at rest at the origin: the noise itself."""
    rows = [model.measure(k, ZERO_STATE) for k in range(steps)]
    return {name: np.array([EXTRACT[name](s) for s in rows]) for name in fields}


def bits(sample):
    """Every field's exact bits (float.hex tells -0.0 from 0.0)."""
    return None if sample is None else tuple(float(getattr(sample, f)).hex()
                                             for f in ("x", "y", "qx", "qy", "qz", "qw",
                                                       "u", "v", "r"))


def moving_states(steps):
    return [(0.5e-3 * k, -0.2e-3 * k, 3.0 + 1e-3 * k, 0.5, -0.2, 1.0) for k in range(steps)]


WHITE = {"position_white_sigma_m": 0.5, "heading_white_sigma_deg": 2.0, "surge_sigma_mps": 0.3,
         "sway_sigma_mps": 0.2, "yaw_rate_sigma_deg_s": 4.0}
WHITE_SIGMAS = {"x": 0.5, "y": 0.5, "psi": math.radians(2.0), "u": 0.3, "v": 0.2,
                "r": math.radians(4.0)}


def test_white_noise_has_its_sigma_and_no_lag_one_correlation():
    # 60 000 steps: the sample variance / sigma^2 of each of the six fields inside the 99 %
    # chi-square band (N - 1 dof, Bonferroni over 6); r_1 inside Bartlett's band for white
    # noise, +-z / sqrt(N) with z the two-sided 99 % / 6 normal quantile.
    steps = 60_000
    series = noise_series(sensor(WHITE, seed=3), steps)
    low, high = chi_square_band(steps - 1, bins=6)
    z = stats.norm.ppf(1 - 0.01 / 12)
    for name in FIELDS:
        ratio = np.var(series[name], ddof=1) / WHITE_SIGMAS[name] ** 2
        assert low < ratio < high, (name, ratio, low, high)
        r1 = sample_autocorrelation(series[name], [1])[0]
        assert abs(r1) < z / math.sqrt(steps), (name, r1)


@pytest.mark.parametrize("field, overrides", [
    ("x", {"position_bias_sigma_m": 0.8, "position_bias_time_constant_s": 0.02}),
    ("psi", {"heading_bias_sigma_deg": 1.5, "heading_bias_time_constant_s": 0.02}),
])
def test_gauss_markov_bias_has_its_variance_and_exp_minus_h_over_t_autocorrelation(field,
                                                                                  overrides):
    # T = 20 steps of 1 ms, 300 000 steps (15 000 time constants). Variance: chi-square band
    # with the AR(1) equivalent dof N (1 - phi^2) / (1 + phi^2), phi = exp(-h/T) (Bartlett);
    # r_k against phi^k for k = 1..60, each within the Bartlett AR(1) std times the 99 %
    # two-sided normal quantile, Bonferroni over the 60 lags and the variance.
    steps, lags = 300_000, np.arange(1, 61)
    sigma = (0.8 if field == "x" else math.radians(1.5))
    series = noise_series(sensor(overrides, seed=4), steps, [field])[field]
    phi = math.exp(-0.001 / 0.02)
    low, high = chi_square_band(steps * (1 - phi**2) / (1 + phi**2), bins=61)
    assert low < np.var(series) / sigma**2 < high, np.var(series) / sigma**2
    r = sample_autocorrelation(series, lags)
    band = stats.norm.ppf(1 - 0.01 / 122) * bartlett_ar1_std(phi, lags, steps)
    assert np.all(np.abs(r - phi**lags) < band), np.max(np.abs(r - phi**lags) / band)


def test_latency_publishes_the_exact_state_of_d_steps_before():
    # perfect noise, d = 3: nothing before step 3, then exactly the odometry of step k - 3.
    states = moving_states(50)
    model = sensor({"latency_steps": 3})
    samples = [model.measure(k, state) for k, state in enumerate(states)]
    assert samples[:3] == [None, None, None]
    for k in range(3, 50):
        assert bits(samples[k]) == bits(odometry_from_state(states[k - 3]))


def test_latency_with_noise_delays_the_state_and_keeps_the_noise_of_the_publication_step():
    # The noise belongs to the step that publishes: a delayed sensor at step k gives what an
    # undelayed one of the same seed gives for the state of step k - d.
    states = moving_states(9000)
    delayed, prompt = sensor({"latency_steps": 5}, preset="gnss"), sensor({}, preset="gnss")
    for k in range(9000):
        sample = delayed.measure(k, states[k])
        if k >= 5:
            assert bits(sample) == bits(prompt.measure(k, states[k - 5]))


def test_latency_at_a_lower_publication_rate_needs_the_steps_in_between_recorded():
    states = moving_states(100)
    model = sensor({"latency_steps": 4})
    for k, state in enumerate(states):
        if k % 10 == 0:
            sample = model.measure(k, state)
            assert k < 4 or bits(sample) == bits(odometry_from_state(states[k - 4]))
        else:
            model.record(k, state)
    unrecorded = sensor({"latency_steps": 4})
    unrecorded.measure(0, states[0])
    with pytest.raises(ValueError, match="state of step 6 was not recorded"):
        unrecorded.measure(10, states[10])


def test_independent_dropouts_lose_a_binomial_fraction():
    # 100 000 steps, p = 0.1: the count of None inside the 99 % binomial interval.
    steps, p = 100_000, 0.1
    model = sensor({"dropout_probability": p}, seed=5)
    lost = sum(model.measure(k, ZERO_STATE) is None for k in range(steps))
    low, high = stats.binom.interval(0.99, steps, p)
    assert low <= lost <= high, lost


def test_burst_dropouts_have_the_geometric_mean_burst_and_gap_and_the_loss_fraction():
    # Simple Gilbert model, P = 0.2, mean burst 10 steps (10 ms at 1 ms): r = 0.1,
    # p = r P / (1 - P) = 0.025. 300 000 steps, about 6 000 bursts. Burst lengths geometric
    # on {1, 2, ...} with mean 1/r and variance (1 - r)/r^2, gaps with mean 1/p: each sample
    # mean within the 99 % / 3 normal band. The loss fraction of the two-state chain has
    # variance P (1 - P) / N (1 + lam) / (1 - lam), lam = 1 - p - r (its second eigenvalue).
    steps, fraction, r = 300_000, 0.2, 0.1
    p = r * fraction / (1 - fraction)
    model = sensor({"dropout_model": "burst", "dropout_probability": fraction,
                    "dropout_mean_burst_s": 0.01}, seed=6)
    lost = np.array([model.measure(k, ZERO_STATE) is None for k in range(steps)])
    edges = np.flatnonzero(np.diff(lost.astype(int)))
    runs = np.diff(edges)  # lengths of the complete runs between the first and last switch
    starts_lost = lost[edges[:-1] + 1]
    bursts, gaps = runs[starts_lost], runs[~starts_lost]
    z = stats.norm.ppf(1 - 0.01 / 6)
    assert abs(bursts.mean() - 1 / r) < z * math.sqrt((1 - r) / r**2 / len(bursts))
    assert abs(gaps.mean() - 1 / p) < z * math.sqrt((1 - p) / p**2 / len(gaps))
    lam = 1 - p - r
    spread = math.sqrt(fraction * (1 - fraction) / steps * (1 + lam) / (1 - lam))
    assert abs(lost.mean() - fraction) < z * spread


def test_model_scale_noise_is_the_full_scale_noise_froude_scaled_sample_for_sample():
    # The same seed at 1:70 with dt / sqrt(70): every position / 70, heading the same,
    # speeds / sqrt(70), yaw rate * sqrt(70) (same normals, same exp(-h/T)).
    mapping = {"position_bias_sigma_m": 1.0, "position_bias_time_constant_s": 2.0,
               "heading_bias_sigma_deg": 0.5, "heading_bias_time_constant_s": 3.0, **WHITE}
    full = noise_series(sensor(mapping, seed=7, dt_s=0.1), 5000)
    model = noise_series(sensor(mapping, seed=7, scale=70.0, dt_s=0.1 / math.sqrt(70)), 5000)
    factor = {"x": 70.0, "y": 70.0, "psi": 1.0, "u": math.sqrt(70), "v": math.sqrt(70),
              "r": 1 / math.sqrt(70)}
    for name in FIELDS:
        np.testing.assert_allclose(model[name] * factor[name], full[name], rtol=1e-9,
                                   atol=1e-15)


def test_the_same_seed_gives_the_same_bits_and_other_seeds_differ():
    mapping = {"latency_steps": 2, "dropout_probability": 0.1}
    states = moving_states(10_000)

    def run(seed):
        model = sensor(mapping, seed=seed, preset="gnss")
        return [bits(model.measure(k, state)) for k, state in enumerate(states)]

    first = run(11)
    assert run(11) == first
    other = run(12)
    assert sum(a != b for a, b in zip(first, other)) > 9000


def test_the_noise_of_a_step_does_not_depend_on_which_steps_are_published():
    states = moving_states(20_000)
    every = sensor({}, seed=13, preset="rtk")
    tenth = sensor({}, seed=13, preset="rtk")
    all_samples = [bits(every.measure(k, s)) for k, s in enumerate(states)]
    assert [bits(tenth.measure(k, states[k])) for k in range(0, 20_000, 10)] == \
        all_samples[::10]


def test_the_sensors_draw_from_stream_3_only_and_independently_of_the_others():
    # Stream 3 is SeedSequence(seed).spawn(4)[3]; the sensor's north noise is uncorrelated
    # with the first normals of the waves, wind and current streams of the same seed
    # (|correlation| < z / sqrt(N), 99 % / 3).
    seed, steps = 21, 20_000
    parameters = SensorParameters.from_mapping({"position_white_sigma_m": 1.0})
    spawned = np.random.SeedSequence(seed).spawn(4)[STREAMS.index("sensors")]
    a = SensorModel(parameters, FroudeScale(), spawned, 0.001)
    b = SensorModel(parameters, FroudeScale(), stream_sequence(seed, "sensors"), 0.001)
    assert [bits(a.measure(k, ZERO_STATE)) for k in range(100)] == \
        [bits(b.measure(k, ZERO_STATE)) for k in range(100)]
    north = noise_series(sensor({"position_white_sigma_m": 1.0}, seed=seed), steps, "x")["x"]
    z = stats.norm.ppf(1 - 0.01 / 6)
    for stream in ("waves", "wind", "current"):
        other = generator(stream_sequence(seed, stream)).standard_normal(steps)
        assert abs(np.corrcoef(north, other)[0, 1]) < z / math.sqrt(steps), stream


def test_the_perfect_preset_is_odometry_from_state_in_every_bit():
    rng = np.random.default_rng(0)
    states = [tuple(rng.normal(0.0, 10.0, 6)) for _ in range(2000)]
    states += [(-0.0, -0.0, -0.0, -0.0, -0.0, -0.0), ZERO_STATE, (1e300, -1e-300, 40.0, 1, 2, 3)]
    for model in (sensor({}), SensorModel(SensorParameters.from_mapping({}), FroudeScale(70.0),
                                          stream_sequence(0, "sensors"), 0.001)):
        assert model.parameters.is_perfect
        for k, state in enumerate(states):
            assert bits(model.measure(k, state)) == bits(odometry_from_state(state))


def test_steps_may_not_go_back_past_a_block():
    model = sensor({}, preset="gnss")
    model.measure(10_000, ZERO_STATE)
    with pytest.raises(ValueError, match="goes forward only"):
        model.measure(10, ZERO_STATE)


def _python_round_trip(state, noise, previous_yaw):
    """The message path in plain Python: the sensor's fields from the kinematics helpers,
    then the controller's reading of them (the helpers uncompiled, one by one)."""
    psi = state[2] + noise[2]
    u, v, r = body_from_earth(psi, (state[3], state[4], state[5]))
    qz, qw = yaw_to_quaternion(psi)[2:]
    fields = (state[0] + noise[0], state[1] + noise[1], 0.0, 0.0, qz, qw, u + noise[3],
              v + noise[4], r + noise[5])
    yaw = unwrap_yaw(previous_yaw, quaternion_to_yaw(fields[2:6]))
    return fields, ((fields[0], fields[1], yaw), earth_from_body(yaw, fields[6:]))


def test_the_compiled_sample_and_its_reading_are_the_python_helpers_bit_for_bit():
    """noisy_fields (the plant's sample), measurement_from_odometry (the controller's
    reading) and noisy_pose (both in one call, the offline loop) against the uncompiled
    kinematics helpers composed in Python, on 20,000 random states, noises and previous
    yaws, whole turns included: every bit equal."""
    rng = np.random.default_rng(11)
    for _ in range(20_000):
        state = tuple(rng.normal(0.0, [50.0, 50.0, 20.0, 1.0, 1.0, 0.3]).tolist())
        noise = tuple(rng.normal(0.0, [1.0, 1.0, 0.05, 0.05, 0.05, 0.01]).tolist())
        previous = float(state[2] + rng.normal(0.0, 10.0))
        fields, pose = _python_round_trip(state, noise, previous)
        assert noisy_fields(state, noise) == fields
        assert measurement_from_odometry(OdometrySample(*fields), previous) == pose
        assert noisy_pose(state, noise, previous) == pose
