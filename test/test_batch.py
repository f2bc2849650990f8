"""The batch core against the scalar code: the plant's step and Eq. 29 are the scalar
plant's own compiled kernels run per column (checked bit for bit, each column with its own
scenario's plant, a diverged column frozen); the model as the laws use it and each law behind
its limits are numpy transcriptions checked on random states to 1e-12; and whole runs of a
seeded random mix of cases (laws, mismatch, law parameters, limits, odometry rates, a
diverging preset), batched by BatchEngine, equal the scalar loop's rows to 1e-9 relative on
every metric.

The expected values are the scalar classes' own results (mass_sim.model, mass_sim.plant,
mass_control.laws, mass_control.controller.limits, run_closed_loop)."""

from __future__ import annotations

import numpy as np
import pytest
from campaign_harness import run_campaign
from row_equality import assert_rows_equal

from mass_control.batch.closed_loop import run_batch, unsupported_reason
from mass_control.batch.controller import BatchController
from mass_control.batch.plant import BatchPlant
from mass_control.campaign.design import Case
from mass_control.campaign.engine import BatchEngine, ScalarEngine
from mass_control.controller.limits import CommandLimits, LimitedLaw
from mass_control.laws import LAW_NAMES, make_law
from mass_control.laws.registry import law_entry
from mass_control.scenario import law_parameters, load_scenario
from mass_sim.disturbance import disturbance_from_mapping
from mass_sim.measurement import command_from_body_wrench
from mass_sim.model import CORIOLIS_FORMS, ShipModel
from mass_sim.plant import Plant
from mass_sim.validation import ConfigurationError

N = 24
BASE = load_scenario("paper").plant.vessel


def assert_close(actual, expected, tolerance=1e-12):
    """Elementwise |a - b| <= tolerance (|b| + the array's scale 1e-300 floor)."""
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    scale = np.abs(expected) + 1e-12 * np.abs(expected).max()
    assert actual.shape == expected.shape
    assert (np.abs(actual - expected) <= tolerance * scale).all(), \
        np.abs(actual - expected).max()


def col(array, j):
    """Column ``j`` of a (k, N) array as a tuple of Python floats, as the scalar code has."""
    return tuple(np.asarray(array)[:, j].tolist())


def random_plants(rng):
    """N true vessels, Coriolis forms and disturbance sections, every option drawn."""
    vessels = [BASE.scaled(*rng.uniform(0.6, 1.4, 2)) for _ in range(N)]
    forms = [str(form) for form in rng.choice(CORIOLIS_FORMS, N)]
    sections = [{"model": "none"} if rng.random() < 0.2 else
                {"model": "paper_eq29", "inertia_scaling": bool(rng.random() < 0.5),
                 "frame": str(rng.choice(["transpose", "body"]))} for _ in range(N)]
    return vessels, forms, sections


def random_state(rng):
    """(6, N): positions, yaws over several turns, velocities."""
    return np.vstack((rng.normal(0.0, 20.0, (2, N)), rng.uniform(-15.0, 15.0, (1, N)),
                      rng.normal(0.0, 2.0, (2, N)), rng.normal(0.0, 0.5, (1, N))))


def _batch_and_scalar_plants(rng):
    """A batch plant of N random plants and the N scalar plants it holds, in a sea for
    about two thirds of them (a random current and load each), calm for the others."""
    vessels, forms, sections = random_plants(rng)
    models = [ShipModel(vessel, form) for vessel, form in zip(vessels, forms, strict=True)]
    disturbances = [disturbance_from_mapping(section, vessel)
                    for section, vessel in zip(sections, vessels, strict=True)]
    batch = BatchPlant(models, disturbances)
    scalar = [Plant(model, disturbance) for model, disturbance in zip(models, disturbances,
                                                                      strict=True)]
    batch.with_current = rng.random(N) < 0.66
    batch.current = rng.normal(0.0, 0.3, (2, N)) * batch.with_current
    batch.load = rng.normal(0.0, 5.0, (3, N))
    for j, plant in enumerate(scalar):
        if batch.with_current[j]:
            plant.current_earth = (*col(batch.current, j), 0.0)
        plant.load_earth = col(batch.load, j)
    return batch, scalar


def test_each_column_of_a_batch_step_is_its_scalar_plants_step_bit_for_bit():
    rng = np.random.default_rng(4)
    batch, scalar = _batch_and_scalar_plants(rng)
    state, u_earth = random_state(rng), rng.normal(0.0, 100.0, (3, N))
    alive = rng.random(N) < 0.8
    following = batch.advance(3.7, state, u_earth, 0.001, alive)
    assert alive.any() and not alive.all()
    for j in range(N):
        expected = (scalar[j].advance(3.7, col(state, j), col(u_earth, j), 0.001) if alive[j]
                    else col(state, j))  # a diverged column is frozen
        assert col(following, j) == expected
    # The columns are the scenarios': another column's plant gives another step.
    assert col(following, 1) != scalar[0].advance(3.7, col(state, 1), col(u_earth, 1), 0.001)


def test_eq29_in_every_option_equals_the_scalar_disturbance():
    rng = np.random.default_rng(2)
    vessels, _, sections = random_plants(rng)
    assert {str(sorted(section.items())) for section in sections} >= {
        str(sorted({"model": "paper_eq29", "inertia_scaling": scaling, "frame": frame}.items()))
        for scaling in (False, True) for frame in ("transpose", "body")}
    disturbances = [disturbance_from_mapping(section, vessel)
                    for section, vessel in zip(sections, vessels, strict=True)]
    plant = BatchPlant([ShipModel(vessel) for vessel in vessels], disturbances)
    state = random_state(rng)
    for t_s in (0.0, 1.234, 77.5):
        force = plant.disturbance_earth(t_s, state[2], state[3:])
        for j in range(N):
            assert col(force, j) == disturbances[j].force_earth(t_s, float(state[2, j]),
                                                                col(state[3:], j))
    calm = BatchPlant([ShipModel(vessel) for vessel in vessels],
                      [disturbance_from_mapping({"model": "none"}, vessel) for vessel in vessels])
    assert calm.disturbance_earth(1.0, state[2], state[3:]) is None


def random_parameters(rng, law):
    """The law's config with every gain scaled at random and every option drawn."""
    parameters = law_parameters(law)
    for name, value in list(parameters.items()):
        if isinstance(value, list) and name not in ("k1_initial",):
            parameters[name] = [float(x * rng.uniform(0.5, 2.0)) for x in value]
    parameters["L"] = float(rng.choice([0.001, 0.002]))
    if law != "cst":
        parameters["mbar_scaling"] = str(rng.choice(["interval", "constant"]))
        for option in ("tde_filter_hz", "state_filter_hz"):  # each on in about half
            parameters[option] = float(rng.uniform(1.0, 50.0) * (rng.random() < 0.5))
    if law == "ast_tde":
        parameters["adaptation"] = str(rng.choice(["shtessel", "paper"]))
        parameters["k1_initial"] = [float(x) for x in rng.uniform(0.0, 0.05, 3)]
    return parameters


def test_each_column_of_the_batch_controller_is_its_scalar_limited_law_bit_for_bit():
    """N columns of the three laws with random gains, every option, both Coriolis forms,
    tight and rate limits, each taking its own random subset of the samples (its own first
    sample and intervals): every applied wrench, U_c and the whole state of each law and
    limiter equal the scalar LimitedLaw's stepped on that column's samples, to the bit."""
    rng = np.random.default_rng(3)
    laws = [LAW_NAMES[j % 3] for j in range(N)]
    forms = [str(form) for form in rng.choice(CORIOLIS_FORMS, N)]
    parameters = [random_parameters(rng, law) for law in laws]
    # Tight limits on some columns, rate limits on others: both act on some samples.
    limits = [CommandLimits(tuple(rng.uniform(5.0, 400.0, 3)),
                            tuple(rng.uniform(0.0, 2e4, 3) * (rng.random(3) < 0.5)))
              for _ in range(N)]
    models = [ShipModel(BASE, form) for form in forms]
    batch = BatchController([law_entry(law).parameters.from_mapping(p)
                             for law, p in zip(laws, parameters, strict=True)], models, limits)
    scalar = [LimitedLaw(make_law(law, p, model), lim)
              for law, p, model, lim in zip(laws, parameters, models, limits, strict=True)]
    stamp_ns = 0
    for _ in range(40):
        state = random_state(rng) * 0.2
        eta, eta_dot = state[:3], state[3:]
        reference = tuple(rng.normal(0.0, 1.0, (3, N)) for _ in range(3))
        active = rng.random(N) < 0.7
        tau, u_earth = batch.step(stamp_ns, eta, eta_dot, reference, active)
        for j in np.flatnonzero(active):
            limited = scalar[j]
            expected = limited.step(stamp_ns, col(eta, j), col(eta_dot, j),
                                    tuple(col(r, j) for r in reference))
            assert tuple(tau[:, j].tolist()) == expected
            assert tuple(u_earth[:, j].tolist()) == command_from_body_wrench(
                float(eta[2, j]), expected)
        for j, limited in enumerate(scalar):
            assert np.array_equal(batch.states[j], limited.law.sample_state)
            assert np.array_equal(batch.last[j], limited.limiter.last)
        stamp_ns += int(rng.choice([1, 2, 5])) * 1_000_000
    assert sum(limited.limiter.saturated_samples for limited in scalar) > 0  # limits acted
    assert any(limited.law.gains[0] != limited.law.params.k1_initial for limited in scalar
               if limited.law.name == "ast_tde")  # the gains adapted


def mixed_cases():
    """A seeded random mix: three laws, mismatch, gains, command limits, odometry rates, the
    diverging literal preset, a sea, sensor noise with a latency and with the TDE's
    filters, and a case the batch core leaves to the scalar loop."""
    rng = np.random.default_rng(2026)
    cases = []
    for index in range(14):
        law = LAW_NAMES[index % 3]
        settings = []
        if rng.random() < 0.5:
            settings.append(("law.lambda", [float(x) for x in rng.uniform(0.2, 2.5, 3)]))
        if rng.random() < 0.3:
            settings.append(("scenario.control.command_limits.max_abs",
                             [float(rng.uniform(20.0, 150.0)), 200.0, 30.0]))
        if index == 7:  # a run that leaves its bounds mid-way while the others go on
            settings.append(("scenario.run.divergence.max_speed_m_s", 1.2))
        cases.append(Case(index, "paper_literal" if index == 4 else "paper", 12.0, law,
                          int(rng.integers(0, 5)),
                          inertia_scale=float(rng.uniform(0.7, 1.3)),
                          damping_scale=float(rng.uniform(0.7, 1.3)),
                          odometry_rate_hz=[None, 100.0][index % 2],
                          settings=tuple(settings)))
    cases.append(Case(14, "paper", 12.0, "st_tde", 1, sea_state=3))  # batched since the sea
    cases.append(Case(15, "paper", 12.0, "ast_tde", 2,
                      settings=(("scenario.sensors.preset", "gnss"),
                                ("scenario.sensors.latency_steps", 2))))
    cases.append(Case(16, "paper", 12.0, "ast_tde", 2,
                      settings=(("scenario.sensors.preset", "gnss"), ("law.tde_filter_hz", 5.0),
                                ("law.state_filter_hz", 10.0))))
    cases.append(Case(17, "paper", 12.0, "cst", 3, sea_state=2,  # left to the scalar loop
                      settings=(("scenario.environment.load_interval_s", 0.0),)))
    return cases


def test_batch_engine_rows_equal_the_scalar_engine_rows_on_a_random_mix():
    cases = mixed_cases()
    batched = BatchEngine(min_batch=1).run_chunk(cases)
    scalar = ScalarEngine().run_chunk(cases)
    assert [row["case_index"] for row in batched] == list(range(len(cases)))
    assert not batched[7]["bounded"] and 0.0 < batched[7]["diverged_at_s"] < 12.0
    assert sum(row["saturation_share"] > 0 for row in scalar) >= 2
    assert_rows_equal(batched, scalar)


def test_a_case_outside_the_batch_core_is_named_and_refused():
    every_step = load_scenario("paper", {"sea_state": 2},
                               settings={"environment.load_interval_s": 0.0})
    assert unsupported_reason(every_step) == "load_interval_s 0 (the waves at every step)"
    with pytest.raises(ConfigurationError, match="cannot run st_tde here: load_interval_s 0"):
        run_batch([every_step], "st_tde", 1.0)


def test_bench_prints_rates_and_refuses_bad_sizes():
    done = run_campaign("bench", "--sizes", "1,3", "--duration", "0.05", "--end-to-end")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[-2].startswith("1 | ") and lines[-1].startswith("3 | ")
    assert "scalar loop (simulate_law)" in done.stdout
    assert "calm, perfect sensors" in done.stdout
    noisy = run_campaign("bench", "--sizes", "2", "--duration", "0.05", "--sea-state", "2",
                         "--sensors", "gnss")
    assert noisy.returncode == 0, noisy.stderr
    assert "sea state 2, sensors gnss" in noisy.stdout and noisy.stdout.endswith("\n")
    assert noisy.stdout.splitlines()[-1].startswith("2 | ")
    bad = run_campaign("bench", "--sizes", "0")
    assert bad.returncode == 2
    assert bad.stderr.strip().splitlines() == [
        "campaign: error: --sizes must be integers >= 1 separated by commas, got '0'"]


def test_batches_under_min_batch_and_unsupported_cases_run_in_the_scalar_loop(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("no batch expected")

    monkeypatch.setattr("mass_control.campaign.engine.run_batch", refuse)
    cases = [Case(0, "paper", 0.5, "cst", 0),
             Case(1, "paper", 0.5, "ast_tde", 0, sea_state=2,
                  settings=(("scenario.environment.load_interval_s", 0.0),))]
    rows = BatchEngine(min_batch=2).run_chunk(cases)
    assert [row["case_index"] for row in rows] == [0, 1]
    assert [row["bounded"] for row in rows] == [True, True]
