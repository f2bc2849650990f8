"""The batch core in a sea: current, loads and the closed loop against the scalar code.

Expected values are the scalar classes' own (independent code paths: Python floats, one
scenario at a time), on random mixes of sea states, seeds, mismatch and laws.
"""

from __future__ import annotations

import numpy as np
import pytest
from row_equality import assert_rows_equal

from mass_control.batch.closed_loop import unsupported_reason
from mass_control.batch.current import BatchCurrent
from mass_control.batch.hull_loads import BatchHullLoads
from mass_control.campaign import engine as engine_module
from mass_control.campaign.design import Case
from mass_control.campaign.engine import BatchEngine, ScalarEngine
from mass_control.scenario import load_scenario
from mass_sim.environment.current import (
    CurrentConditions,
    CurrentField,
    GaussMarkovParameters,
)
from mass_sim.validation import ConfigurationError

DT_S = 0.001


def sea_plants(sea_states, seeds):
    return [load_scenario("paper", {"sea_state": sea_state, "seed": seed}).plant.build_plant()
            for sea_state, seed in zip(sea_states, seeds, strict=True)]


def test_batch_current_equals_each_scalar_current_step_by_step():
    """Four presets' currents, a calm column, and one current kept against tight bounds so
    that it is reflected often (the rarely taken branch): the same bits, step by step."""
    tight = CurrentConditions(GaussMarkovParameters(0.2, 0.3, 0.05, 0.15, 0.25),
                              GaussMarkovParameters(1.0, 2.0, 0.02, 0.5, 1.5))

    def currents():
        fields = [plant.environment.current for plant in sea_plants([1, 3, 5, 6], [4, 5, 6, 7])]
        return [*fields, CurrentField(tight, DT_S, (np.random.default_rng(1),
                                                    np.random.default_rng(2)))]

    fields, twins = currents(), currents()
    batch = BatchCurrent([*fields[:2], None, *fields[2:]])
    tight_speeds = []
    for _ in range(2500):  # past two blocks of 1024 steps
        expected = [twin.velocity_ned() for twin in twins]
        expected.insert(2, (0.0, 0.0))
        assert batch.north.tolist() == [e[0] for e in expected]
        assert batch.east.tolist() == [e[1] for e in expected]
        tight_speeds.append(float(np.hypot(batch.north[5], batch.east[5])))
        for twin in twins:
            twin.step()
        batch.step()
    # The tight current met both bounds (sigma 0.3 m/s against +-0.05) and stayed inside.
    assert 0.15 - 1e-12 <= min(tight_speeds) < 0.151 and 0.249 < max(tight_speeds) <= 0.25 + 1e-12


def test_batch_loads_equal_each_scalar_sampled_load_step_by_step():
    """The same random state sequence into SampledLoads and BatchHullLoads: every step's
    U_env is the same to the bit, calm columns are zero, frozen columns are skipped."""
    sea_states, seeds = [2, 4, 6, 4], [0, 1, 2, 3]
    scalar = [plant.loads for plant in sea_plants(sea_states, seeds)]
    columns = [plant.loads for plant in sea_plants(sea_states, seeds)]
    batch = BatchHullLoads([columns[0], None, *columns[1:]])
    rng = np.random.default_rng(11)
    state = np.zeros((6, 5))
    state[3:] = rng.normal(0.0, [[0.5], [0.5], [0.2]], (3, 5))
    alive = np.ones(5, dtype=bool)
    for step in range(1200):
        t_s = step * DT_S
        load = batch.for_step(t_s, state, DT_S, alive)
        assert not load[:, 1].any()
        for column, sampled in zip([0, 2, 3, 4], scalar, strict=True):
            expected = sampled.for_step(t_s, tuple(state[:, column].tolist()), DT_S)
            assert tuple(load[:, column].tolist()) == expected, (step, column)
        state[:3] += DT_S * state[3:]
        state[3:] += DT_S * rng.normal(0.0, [[0.3], [0.3], [0.1]], (3, 5))
    assert batch.evaluations == scalar[0].evaluations
    frozen = alive.copy()
    frozen[2] = False
    calls = batch.evaluations
    load = batch.for_step(1200 * DT_S + 0.05, state, DT_S, frozen)  # a new stencil
    assert batch.evaluations > calls and np.isfinite(load).all()
    assert not load[:, 2].any() and load[:, 3].any()


def test_a_batch_needs_one_load_interval():
    first = load_scenario("paper", {"sea_state": 2}).plant.build_plant().loads
    other = load_scenario("paper", {"sea_state": 2}, settings={
        "environment.load_interval_s": 0.01}).plant.build_plant().loads
    with pytest.raises(ConfigurationError, match="one load_interval_s"):
        BatchHullLoads([first, other])


def sea_cases(duration_s: float) -> list[Case]:
    """Three laws over sea states 0-6, seeds, mismatch, Eq. 29 on and off, and a calm case."""
    rng = np.random.default_rng(7)
    laws = ["cst", "st_tde", "ast_tde"]
    cases = []
    for index, sea_state in enumerate([6, 2, 4, 0, 5, 1]):
        settings = () if index % 2 else (("scenario.plant.disturbance.model", "none"),)
        cases.append(Case(index, "paper", duration_s, laws[index % 3], int(rng.integers(0, 100)),
                          sea_state=sea_state, inertia_scale=float(rng.uniform(0.7, 1.3)),
                          damping_scale=float(rng.uniform(0.7, 1.3)), settings=settings))
    cases.append(Case(6, "paper", duration_s, "ast_tde", 3))
    return cases


def test_batch_sea_runs_equal_the_scalar_runs_on_every_metric():
    cases = sea_cases(12.0)
    batched = BatchEngine(min_batch=1).run_chunk(cases)
    scalar = ScalarEngine().run_chunk(cases)
    assert all(row["bounded"] for row in scalar)
    assert_rows_equal(batched, scalar)


def test_what_the_batch_core_leaves_to_the_scalar_loop_in_a_sea():
    assert unsupported_reason(load_scenario("paper", {"sea_state": 4})) is None
    every_step = load_scenario("paper", {"sea_state": 4},
                               settings={"environment.load_interval_s": 0.0})
    assert unsupported_reason(every_step) == "load_interval_s 0 (the waves at every step)"
    noisy = load_scenario("paper", {"sea_state": 4, "sensors": "gnss"})
    assert unsupported_reason(noisy) is None  # test_batch_sensors.py


def test_sea_batches_are_split_to_bound_their_memory(monkeypatch):
    sizes = []
    real = engine_module.run_batch
    monkeypatch.setattr(engine_module, "run_batch",
                        lambda scenarios, *args: sizes.append(len(scenarios))
                        or real(scenarios, *args))
    cases = [Case(index, "paper", 0.05, "cst", index, sea_state=2) for index in range(5)]
    cases += [Case(5 + index, "paper", 0.05, "cst", 0) for index in range(3)]
    rows = BatchEngine(min_batch=2, max_sea_batch=2).run_chunk(cases)
    assert sorted(sizes) == [1, 2, 2, 3]  # the sea in 2 + 2 + 1, the calm cases together
    assert [row["case_index"] for row in rows] == list(range(8))
