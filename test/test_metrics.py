"""Metric code on synthetic signals whose answers are known in closed form."""

import math

import numpy as np
import pytest

from mass_control.analysis.metrics import (
    METRIC_KEYS,
    chattering_index,
    effort_eq32,
    null_metrics,
    overshoot,
    run_metrics,
    saturation_shares,
    settling_time,
)
from mass_control.analysis.series import RunSeries

DT = 0.001


def synthetic_series(t, eta, eta_d, u):
    zeros = np.zeros_like(eta)
    return RunSeries(t_s=t, eta=eta, eta_dot=zeros, eta_d=eta_d, eta_d_dot=zeros,
                     u_earth=u, sliding_surface=zeros, k1=zeros, k2=zeros)


def test_effort_eq32_is_mean_abs_command_plus_mean_abs_error():
    t = np.arange(0.0, 10.0, DT)  # 10 whole periods of sin(2 pi t)
    u = np.column_stack([np.full_like(t, -2.0), np.sin(2 * math.pi * t), np.zeros_like(t)])
    e = np.column_stack([np.sin(2 * math.pi * t), np.zeros_like(t), np.full_like(t, 0.5)])
    # mean |sin| over whole periods = 2 / pi; sampled at 1000 points a period the rectangle
    # rule is low by about (pi / 1000)^2 / 3 relative, 2e-6 here: allow 1e-5.
    expected = [2.0 + 2.0 / math.pi, 2.0 / math.pi, 0.5]
    assert effort_eq32(u, e) == pytest.approx(expected, abs=1e-5)


def test_chattering_of_a_ramp_is_its_slope_and_of_a_flip_flop_is_two_over_dt():
    t = np.arange(0.0, 1.0, DT)
    flip = np.where(np.arange(len(t)) % 2 == 0, 1.0, -1.0)
    u = np.column_stack([3.0 * t, flip, np.zeros_like(t)])
    assert chattering_index(t, u) == pytest.approx([3.0, 2.0 / DT, 0.0], rel=1e-9)


def test_chattering_uses_the_real_sample_intervals():
    t = np.array([0.0, 0.001, 0.003, 0.004])  # a 2 ms gap
    u = np.column_stack([np.array([0.0, 1.0, 3.0, 4.0])] * 3)  # slope 1000 everywhere
    assert chattering_index(t, u) == pytest.approx([1000.0] * 3)


def test_overshoot_is_the_excursion_past_zero_against_the_initial_error():
    e = np.array([[-20.0, 0.0, 1.0], [-10.0, 0.5, 0.2], [0.0, -0.7, -0.05], [3.0, 0.1, 0.0],
                  [1.0, 0.0, 0.0]])
    # y starts at zero: its overshoot is its largest |e|; psi starts positive, dips to -0.05.
    assert overshoot(e) == pytest.approx([3.0, 0.7, 0.05])


def test_overshoot_is_zero_for_a_monotone_approach():
    e = np.column_stack([-20.0 * np.exp(-np.linspace(0, 5, 50))] * 3)
    assert overshoot(e) == pytest.approx([0.0, 0.0, 0.0])


def test_settling_time_of_an_exponential_is_where_it_enters_the_band():
    t = np.arange(0.0, 10.0, DT)
    e = np.column_stack([np.exp(-t), np.exp(-t), np.full_like(t, 0.5)])
    times = settling_time(t, e, np.array([0.1, 0.01, 0.1]))
    assert times[0] == pytest.approx(math.log(10.0), abs=DT)
    assert times[1] == pytest.approx(math.log(100.0), abs=DT)
    assert times[2] is None  # never inside its band


def test_rms_and_max_after_10_s_ignore_the_transient():
    t = np.arange(0.0, 30.0, DT)
    wave = 0.2 * np.sin(2 * math.pi * t)
    error = np.where(t < 10.0, 50.0, wave)  # a huge transient, then a 0.2 amplitude wave
    eta = np.column_stack([error, error, error])
    metrics = run_metrics(synthetic_series(t, eta, np.zeros_like(eta), np.zeros_like(eta)))
    assert metrics["rms_error_after_10s"]["x"] == pytest.approx(0.2 / math.sqrt(2), rel=1e-4)
    assert metrics["max_abs_error_after_10s"]["y"] == pytest.approx(0.2, rel=1e-4)


def test_yaw_error_drops_whole_turns_of_the_first_sample_only():
    t = np.arange(0.0, 1.0, DT)
    eta = np.zeros((len(t), 3))
    eta[:, 2] = 2 * math.pi + 0.1  # one full turn ahead of the reference, plus 0.1 rad
    metrics = run_metrics(synthetic_series(t, eta, np.zeros_like(eta), np.zeros_like(eta)))
    assert metrics["mean_abs_e"]["psi"] == pytest.approx(0.1)


def test_yaw_error_that_grows_past_pi_is_continuous():
    # The error ramps from 3.0 to 3.3 rad and back: wrapped to [-pi, pi) it would jump to
    # about -2.98 rad in the middle; as the controller sees it, it stays continuous.
    t = np.arange(0.0, 1.0, DT)
    eta = np.zeros((len(t), 3))
    eta[:, 2] = 3.0 + 0.3 * np.sin(math.pi * t)
    error = synthetic_series(t, eta, np.zeros_like(eta), np.zeros_like(eta)).tracking_error()
    assert np.max(np.abs(np.diff(error[:, 2]))) < 1e-2
    assert error[:, 2].max() == pytest.approx(3.3, abs=1e-5)


def test_body_frame_effort_rotates_the_command_into_the_ship():
    t = np.arange(0.0, 1.0, DT)
    eta = np.zeros((len(t), 3))
    eta[:, 2] = math.pi / 2  # heading east
    u = np.tile([3.0, 4.0, 1.0], (len(t), 1))  # 3 N north, 4 N east
    metrics = run_metrics(synthetic_series(t, eta, eta.copy(), u))
    # Heading east, 4 N east is 4 N surge and 3 N north is 3 N to port (sway -3).
    assert metrics["effort_eq32_body"]["surge"] == pytest.approx(4.0)
    assert metrics["effort_eq32_body"]["sway"] == pytest.approx(3.0)
    assert metrics["mean_abs_tau_body"]["yaw"] == pytest.approx(1.0)


def test_diverged_runs_get_every_metric_key_with_null_values():
    t = np.arange(0.0, 1.0, DT)
    eta = np.zeros((len(t), 3))
    real = run_metrics(synthetic_series(t, eta, eta, eta))
    empty = null_metrics()
    assert set(real) == set(empty) == set(METRIC_KEYS)
    for key in METRIC_KEYS:
        assert set(real[key]) == set(empty[key])
        assert all(value is None for value in empty[key].values())


def test_saturation_shares_count_samples_at_the_body_limits():
    # Heading pi/2: body surge = earth y, body sway = -earth x. Limits 500 N, 500 N, 100 N m.
    t = np.arange(4) * DT
    eta = np.column_stack([np.zeros(4), np.zeros(4), np.full(4, math.pi / 2)])
    u = np.array([[0.0, 500.0, 0.0],      # surge at its limit
                  [-500.0, 100.0, 100.0],  # sway (+500) and yaw at theirs
                  [0.0, 0.0, 0.0],
                  [0.0, -499.0, -99.0]])   # inside
    shares = saturation_shares(synthetic_series(t, eta, eta, u), (500.0, 500.0, 100.0))
    assert shares == pytest.approx({"surge": 0.25, "sway": 0.25, "yaw": 0.25, "any": 0.5})
