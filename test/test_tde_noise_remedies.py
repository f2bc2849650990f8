"""The TDE laws' options against sensor noise (laws/tde.py, docs/sensors.md).

Measured claims, in closed loop on the truth (the numbers of ``python -m
bench.tde_noise_remedies``): with GNSS-grade noise the published law saturates its
commands most of the time, and velocity and acceleration from the alpha-beta-gamma filter
(poles at 5 Hz) bring it back to the noise-free tracking.
"""

import math

import pytest

from mass_control.analysis.metrics import saturation_shares
from mass_control.analysis.summary import run_summary
from mass_control.laws import make_law
from mass_control.offline.closed_loop import run_closed_loop
from mass_control.scenario import load_scenario
from mass_sim.validation import ConfigurationError

DURATION_S = 20.0


def _run(law, sensors, options):
    scenario = load_scenario("paper", {"sensors": sensors})
    parameters = {**scenario.law_parameters(law), **options}
    run = run_closed_loop(scenario.plant.build_plant(), scenario.make_law(law, parameters),
                          scenario.trajectory, scenario.plant.initial_state, DURATION_S,
                          scenario.plant.dt_s, scenario.limits, scenario.command_limits,
                          sensor=scenario.make_sensor())
    shares = saturation_shares(run.series, scenario.command_limits.max_abs)
    return run, run_summary(run), shares["any"]


@pytest.mark.parametrize("law", ["st_tde", "ast_tde"])
def test_gnss_noise_saturates_the_published_tde_and_the_state_filter_restores_tracking(law):
    _, _, raw_saturated = _run(law, "gnss", {})
    _, filtered, filtered_saturated = _run(law, "gnss", {"state_filter_hz": 5.0})
    _, clean, _ = _run(law, "perfect", {})
    assert raw_saturated > 0.3  # measured 0.94 (ST-TDE), 0.73 (AST-TDE) over 30 s
    assert filtered_saturated < 0.01  # measured 0
    for axis in ("x", "y"):
        # near the noise-free run (measured within 0.05 m over 30 s, 0.1 m with RTK)
        assert abs(filtered["rms_error_after_10s"][axis]
                   - clean["rms_error_after_10s"][axis]) < 0.15
    assert filtered["rms_error_after_10s"]["psi"] < 0.2  # measured 0.03 / 0.14 rad


def test_the_state_filter_sees_a_parabola_exactly():
    """Noise-free positions on a parabola: the filtered acceleration is the parabola's, so
    the law's estimate of eta_ddot is exact once the filter's start has faded."""
    scenario = load_scenario("paper")
    law = scenario.make_law("st_tde", {**scenario.law_parameters("st_tde"),
                                       "state_filter_hz": 5.0})
    acceleration = (0.2, -0.1, 0.01)
    reference = scenario.trajectory.sample(0.0)
    for k in range(4000):  # 4 s at 1 ms; the filter's start decays as e^{-2 pi 5 t} t^2
        t = k * 1e-3
        eta = tuple(0.5 * a * t * t for a in acceleration)
        eta_dot = tuple(a * t for a in acceleration)
        law.step(k * 1_000_000, eta, eta_dot, reference)
    filtered_acceleration = [axis[2] for axis in law.pose_estimate]
    for estimated, exact in zip(filtered_acceleration, acceleration, strict=True):
        assert estimated == pytest.approx(exact, rel=1e-6)


@pytest.mark.parametrize("name", ["tde_filter_hz", "state_filter_hz"])
@pytest.mark.parametrize("value", [-1.0, math.nan, "fast"])
def test_a_bad_filter_frequency_is_refused_by_name(name, value):
    scenario = load_scenario("paper")
    with pytest.raises(ConfigurationError, match=name):
        make_law("ast_tde", {**scenario.law_parameters("ast_tde"), name: value},
                 scenario.plant.nominal_model())


def test_both_options_are_off_by_default_and_then_the_law_is_the_papers():
    scenario = load_scenario("paper")
    published = scenario.law_parameters("ast_tde")
    assert "state_filter_hz" not in published and "tde_filter_hz" not in published
    default, explicit = (_run("ast_tde", "perfect", options)[1]
                         for options in ({}, {"tde_filter_hz": 0.0, "state_filter_hz": 0.0}))
    assert default["effort_eq32"] == explicit["effort_eq32"]
