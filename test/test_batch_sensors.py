"""The batch core through sensor noise: the odometry and the closed loop against the scalar
code (SensorModel.measure read back by HeadingContinuity, one scenario at a time, Python
floats), on mixes of presets, laws, sea states, seeds and odometry rates."""

from __future__ import annotations

import math

import numpy as np
from row_equality import assert_rows_equal

from mass_control.batch.closed_loop import unsupported_reason
from mass_control.batch.sensors import BatchSensors
from mass_control.campaign.design import Case
from mass_control.campaign.engine import BatchEngine, ScalarEngine, case_scenario
from mass_control.controller.heading import HeadingContinuity
from mass_control.scenario import load_scenario
from mass_sim.measurement import odometry_from_state
from mass_sim.sensors.model import BLOCK_STEPS

DT_S = 0.001
# A heading noise of 90 deg white makes the measured yaw cross +-pi and jump by turns, so
# that both unwraps (measured against the last measured, desired against the last desired)
# take their turns; the others are the presets.
WILD = {"sensors.preset": "gnss", "sensors.heading_white_sigma_deg": 90.0}


# Latency and dropouts: independent losses, bursts, a latency longer than the sample period.
LATE = {"sensors.preset": "gnss", "sensors.latency_steps": 12}
LOSSY = {"sensors.preset": "rtk", "sensors.dropout_probability": 0.3}
BURSTS = {"sensors.preset": "gnss", "sensors.latency_steps": 3, "sensors.dropout_model": "burst",
          "sensors.dropout_probability": 0.2, "sensors.dropout_mean_burst_s": 0.6}


def test_batch_odometry_equals_each_scalar_sensor_read_back():
    """Every step recorded, every 7th measured, into the third noise block: the same bits;
    a lost sample (None from the scalar model) must be one the batch did not receive, and
    the heading continues from the last received one in both."""
    scenarios = [load_scenario("paper", {"seed": 3, "sensors": "gnss"}),
                 load_scenario("paper", {"seed": 4}),
                 load_scenario("paper", {"seed": 5, "sensors": "rtk"}),
                 load_scenario("paper", {"seed": 6}, settings=WILD),
                 load_scenario("paper", {"seed": 7}, settings=LATE),
                 load_scenario("paper", {"seed": 8}, settings=LOSSY),
                 load_scenario("paper", {"seed": 9}, settings={**BURSTS, **WILD})]
    n = len(scenarios)
    batch = BatchSensors(scenarios, DT_S)
    models = [scenario.make_sensor() for scenario in scenarios]
    headings = [HeadingContinuity() for _ in scenarios]
    rng = np.random.default_rng(2)
    state = np.zeros((6, n))
    state[2] = rng.uniform(-3.0, 3.0, n)
    turns, lost = 0, np.zeros(n, dtype=int)
    for step in range(2 * BLOCK_STEPS + 500):
        batch.record(step, state)
        if step % 7:
            for j, model in enumerate(models):
                if model is not None:
                    model.record(step, tuple(state[:, j].tolist()))
        else:
            desired = 0.01 * step + rng.uniform(-0.1, 0.1, n)  # turns past 2 pi
            eta, eta_dot, psi_d, received = batch.measure(step, state, desired)
            received = np.ones(n, dtype=bool) if received is None else received
            for j, (model, heading) in enumerate(zip(models, headings, strict=True)):
                true = tuple(state[:, j].tolist())
                # perfect: the true state through the same round trip
                sample = odometry_from_state(true) if model is None else model.measure(step,
                                                                                       true)
                assert received[j] == (sample is not None), (step, j)
                if sample is None:
                    lost[j] += 1
                    continue
                expected_eta, expected_eta_dot, expected_psi_d = heading.measure(
                    sample, float(desired[j]))
                heading.commit(expected_eta[2], expected_psi_d)
                assert tuple(eta[:, j].tolist()) == expected_eta  # the same kernels: bits
                assert tuple(eta_dot[:, j].tolist()) == expected_eta_dot
                assert psi_d[j] == expected_psi_d
            turns += int(abs(eta[2, 3] - state[2, 3]) > math.pi)
        state[:3] += DT_S * state[3:]
        state[3:] = rng.normal(0.0, [[0.5], [0.5], [0.3]], (3, n))
    assert turns > 10  # the wild heading took whole turns
    samples = len(range(0, 2 * BLOCK_STEPS + 500, 7))
    assert lost[:4].tolist() == [0, 0, 0, 0] and lost[4] == 2  # steps 0 and 7 < latency 12
    assert 0.25 < lost[5] / samples < 0.35 and 0.1 < lost[6] / samples < 0.3


def sensor_cases(duration_s: float) -> list[Case]:
    """Three laws, gnss and rtk (and one perfect case in the same batch), calm and seas."""
    rng = np.random.default_rng(9)
    laws = ["cst", "st_tde", "ast_tde"]
    presets = ["gnss", "rtk"]
    cases = [Case(index, "paper", duration_s, laws[index % 3], int(rng.integers(0, 100)),
                  sea_state=[0, 4, 6, 2, 0, 5][index],
                  inertia_scale=float(rng.uniform(0.8, 1.2)),
                  settings=(("scenario.sensors.preset", presets[index % 2]),))
             for index in range(6)]
    return [*cases, Case(6, "paper", duration_s, "st_tde", 1, sea_state=4)]


def test_batch_runs_through_sensor_noise_equal_the_scalar_runs_on_every_metric():
    cases = sensor_cases(12.0)
    batched = BatchEngine(min_batch=1).run_chunk(cases)
    scalar = ScalarEngine().run_chunk(cases)
    assert_rows_equal(batched, scalar)
    calm = [row for row in scalar if row["sea_state"] is None or row["sea_state"] == 0]
    assert calm  # noise alone moves a calm run: the rows differ from a perfect-sensor run
    perfect = ScalarEngine().run_chunk([Case(0, "paper", 12.0, calm[0]["law"], 0,
                                             sea_state=calm[0]["sea_state"],
                                             inertia_scale=calm[0]["inertia_scale"])])[0]
    assert perfect["rms_error_after_10s_x"] != calm[0]["rms_error_after_10s_x"]


def test_batch_runs_through_sensor_noise_at_a_low_odometry_rate_equal_the_scalar_runs():
    cases = [Case(index, "paper", 8.0, law, seed, sea_state=4, odometry_rate_hz=20,
                  settings=(("scenario.sensors.preset", "gnss"),))
             for index, (law, seed) in enumerate([("cst", 1), ("st_tde", 2), ("ast_tde", 3)])]
    assert_rows_equal(BatchEngine(min_batch=1).run_chunk(cases), ScalarEngine().run_chunk(cases))


def test_batch_runs_with_late_and_lost_odometry_equal_the_scalar_runs():
    """Latency, independent losses and bursts (a column's first sample late, a law skipping
    samples, intervals of its own) with both TDE filters and a rate limit, at 1 kHz and 50
    Hz, in calm water and a sea, perfect columns in the same batch."""
    limits = ("scenario.control.command_limits.max_rate", [2000.0, 0.0, 500.0])
    mixes = [(LATE, ()), (LOSSY, (("law.state_filter_hz", 5.0),)),
             (BURSTS, (("law.tde_filter_hz", 20.0), limits)),
             ({"sensors.latency_steps": 40}, ()), ({}, (limits,))]
    cases = []
    for rate in (None, 50):
        for index, (sensors, extra) in enumerate(mixes):
            settings = tuple((f"scenario.{key}", value) for key, value in sensors.items())
            law = ["cst", "st_tde", "ast_tde"][index % 3]
            if law == "cst":
                extra = tuple(item for item in extra if not item[0].startswith("law."))
            cases.append(Case(len(cases), "paper", 12.0, law, index, sea_state=[None, 4][index % 2],
                              odometry_rate_hz=rate, settings=settings + extra))
    assert all(unsupported_reason(case_scenario(case)) is None for case in cases)
    scalar = ScalarEngine().run_chunk(cases)
    assert sum(row["saturation_share"] > 0 for row in scalar) >= 2
    assert_rows_equal(BatchEngine(min_batch=1).run_chunk(cases), scalar)
