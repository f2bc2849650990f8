"""The campaign statistics against values derived by hand or from published tables."""

import math

import numpy as np
import pytest

from mass_control.campaign.statistics import (
    bootstrap_interval,
    cell_statistics,
    comparisons,
    paired_failures,
    paired_wilcoxon,
    quantile_summary,
    run_quantities,
    verdict,
    wilson_interval,
)

Z = 1.959963984540054  # the standard normal's 97.5 % point


@pytest.mark.parametrize("k, n, expected", [
    (0, 10, (0.0, 0.2775)),     # Wilson (1927) / Newcombe (1998) Table I: 0/10 -> 0 - 0.2775
    (5, 10, (0.2366, 0.7634)),  # 5/10 -> 0.2366 - 0.7634
    (81, 263, (0.2553, 0.3662)),  # Newcombe (1998), example 81/263 -> 0.2553 - 0.3662
])
def test_wilson_interval_matches_published_values(k, n, expected):
    low, high = wilson_interval(k, n)
    assert low == pytest.approx(expected[0], abs=5e-5)
    assert high == pytest.approx(expected[1], abs=5e-5)


def test_wilson_interval_is_the_formula_by_hand():
    k, n = 3, 17
    p = k / n
    centre = (p + Z ** 2 / (2 * n)) / (1 + Z ** 2 / n)
    half = Z / (1 + Z ** 2 / n) * math.sqrt(p * (1 - p) / n + Z ** 2 / (4 * n * n))
    assert wilson_interval(k, n) == pytest.approx((centre - half, centre + half), rel=1e-12)
    assert wilson_interval(0, 0) is None


def test_wilcoxon_exact_p_value_by_hand():
    # Differences -1, 2..10: ranks 1..10, W- = 1. Of the 2^10 sign patterns, those with
    # W- <= 1 are {} and {1}: exact two-sided p = 2 * 2 / 1024.
    differences = [-1.0, *range(2, 11)]
    result = paired_wilcoxon(np.array(differences) + 3.0, [3.0] * 10, runs_repeat=False)
    assert result["p_value"] == pytest.approx(4 / 1024, rel=1e-12)
    assert result["median"] == pytest.approx(5.5)
    assert result["pairs"] == 10
    # Zeros are dropped: the same p with two zero differences added; none left: p = 1.
    with_zeros = [0.0, *differences, 0.0]
    assert paired_wilcoxon(with_zeros, [0.0] * 12, False)["p_value"] == pytest.approx(4 / 1024)
    assert paired_wilcoxon([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], False)["p_value"] == 1.0
    # All ten of one sign: p = 2 / 1024.
    assert paired_wilcoxon([-float(i) for i in range(1, 11)], [0.0] * 10, False)["p_value"] == \
        pytest.approx(2 / 1024)


def test_a_repeated_outcome_is_no_sample():
    # Ten seeds that change nothing (calm water): one outcome ten times, no p-value.
    result = paired_wilcoxon([2.0] * 10, [3.0] * 10, runs_repeat=True)
    assert result["repeated"] and result["p_value"] is None and result["median"] == -1.0
    assert verdict(result) == "lower in every run (one outcome)"
    assert paired_failures([True] * 5, [False] * 5, runs_repeat=True)["p_value"] is None


def test_failures_alike_in_every_pair_of_different_runs_are_a_sample():
    # Twenty seeds whose runs differ, each failing with the other law only: twenty
    # discordant pairs for the challenger, exact two-sided p = 2 * 0.5^20.
    result = paired_failures([False] * 20, [True] * 20, runs_repeat=False)
    assert not result["repeated"] and result["p_value"] == pytest.approx(2 * 0.5 ** 20,
                                                                          rel=1e-12)
    assert result["median"] == -1.0 and verdict(result) == "supported"


def test_mcnemar_exact_by_hand():
    # 8 discordant pairs, all against the challenger: two-sided p = 2 * 0.5^8.
    challenger = [True] * 8 + [False] * 4
    other = [False] * 8 + [False] * 4
    result = paired_failures(challenger, other, runs_repeat=False)
    assert result["p_value"] == pytest.approx(2 * 0.5 ** 8, rel=1e-12)
    assert result["median"] == pytest.approx(8 / 12)
    assert verdict(result) == "contradicted"
    assert paired_failures([True, False], [True, False], runs_repeat=False)["p_value"] == 1.0


def test_quantiles_and_bootstrap_intervals():
    values = np.arange(1.0, 101.0)  # 1..100
    summary = quantile_summary(values)
    assert summary["p50"]["value"] == pytest.approx(50.5)  # linear interpolation
    assert summary["p95"]["value"] == pytest.approx(95.05)
    assert summary["p99"]["value"] == pytest.approx(99.01)
    for entry in summary.values():
        low, high = entry["ci"]
        assert low <= entry["value"] <= high
    # P50 of 100 values: the order-statistic interval by the binomial (ranks 40..61 at
    # 95 %) is about 40-61; a percentile bootstrap lands close to it.
    low, high = summary["p50"]["ci"]
    assert 36.0 <= low <= 46.0 and 55.0 <= high <= 65.0
    assert summary == quantile_summary(values)  # seeded: reproducible
    assert bootstrap_interval([2.0, 2.0, 2.0], np.median) == (2.0, 2.0)
    assert bootstrap_interval([2.0], np.median) is None


def _row(law, seed, error, effort, bounded=True, saturated=0.0):
    return {"law": law, "seed": seed, "sea_state": 2, "bounded": bounded,
            "saturation_share": saturated, "duration_s": 30.0,
            "rms_error_after_10s_x": error * 0.6 if bounded else None,
            "rms_error_after_10s_y": error * 0.8 if bounded else None,
            "rms_error_after_10s_psi": 0.01 if bounded else None,
            "effort_eq32_x": effort / 2 if bounded else None,
            "effort_eq32_y": effort / 2 if bounded else None,
            "settling_time_s_x": 5.0 if bounded else None,
            "settling_time_s_y": None}  # never settles


def test_run_quantities_and_failure_rule():
    quantities = run_quantities(_row("cst", 0, 1.0, 10.0), saturation_share=0.1)
    assert quantities["tracking_error_m"] == pytest.approx(1.0)  # hypot(0.6, 0.8)
    assert quantities["effort_eq32_xy"] == pytest.approx(10.0)
    assert quantities["settling_time_s"] == 30.0  # y never settles: counted at the end
    assert not quantities["failed"]
    assert run_quantities(_row("cst", 0, 1.0, 10.0, saturated=0.2), 0.1)["failed"]
    assert run_quantities(_row("cst", 0, 1.0, 10.0, bounded=False), 0.1)["failed"]


def test_comparisons_pair_the_same_seeds():
    rows = [_row("ast_tde", seed, 1.0 + seed, 10.0 + seed) for seed in range(10)]
    rows += [_row("cst", seed, 2.0 + seed + seed * 0.1, 9.0 + seed) for seed in range(10)]
    result = {entry["claim"]: entry for entry in
              comparisons(rows, ["sea_state"], ["seed"], ["cst", "ast_tde"], 0.1)}
    tracking = result["tracking error"]
    assert tracking["pairs"] == 10
    assert tracking["median"] == pytest.approx(np.median([-1.0 - 0.1 * s for s in range(10)]))
    assert tracking["p_value"] == pytest.approx(2 / 1024)  # all ten in favour
    assert tracking["verdict"] == "supported"
    assert result["control effort"]["verdict"] == "contradicted"  # AST-TDE 1 higher at every seed
    assert result["robustness"]["verdict"] == "not shown"


def test_a_law_failing_at_every_seed_of_a_sea_is_compared_not_called_one_outcome():
    # CST saturated beyond the share at every seed, its runs different (the sea's seeds):
    # ten discordant pairs, p = 2 / 1024; the same runs repeated are one outcome.
    rows = [_row("ast_tde", seed, 1.0 + seed, 10.0) for seed in range(10)]
    rows += [_row("cst", seed, 2.0 + seed, 9.0, saturated=0.5) for seed in range(10)]
    robustness = {entry["claim"]: entry for entry in comparisons(
        rows, ["sea_state"], ["seed"], ["cst", "ast_tde"], 0.1)}["robustness"]
    assert robustness["p_value"] == pytest.approx(2 / 1024) and robustness["median"] == -1.0
    assert robustness["verdict"] == "supported"
    calm = [_row("ast_tde", seed, 1.0, 10.0) for seed in range(10)]
    calm += [_row("cst", seed, 2.0, 9.0, saturated=0.5) for seed in range(10)]
    repeated = {entry["claim"]: entry for entry in comparisons(
        calm, ["sea_state"], ["seed"], ["cst", "ast_tde"], 0.1)}["robustness"]
    assert repeated["p_value"] is None
    assert repeated["verdict"] == "lower in every run (one outcome)"


def test_a_quantity_alike_in_every_pair_of_different_runs_is_a_sample():
    # AST-TDE settles at 5 s at every seed, CST never (counted at 30 s), the runs different
    # (their errors): ten pairs of -25 s, exact two-sided p = 2 / 1024, not one outcome.
    rows = [{**_row("ast_tde", seed, 1.0 + seed, 10.0), "settling_time_s_y": 5.0}
            for seed in range(10)]
    rows += [_row("cst", seed, 2.0 + seed, 9.0) for seed in range(10)]
    transient = {entry["claim"]: entry for entry in comparisons(
        rows, ["sea_state"], ["seed"], ["cst", "ast_tde"], 0.1)}["transient"]
    assert transient["median"] == -25.0 and not transient["repeated"]
    assert transient["p_value"] == pytest.approx(2 / 1024)
    assert transient["verdict"] == "supported"
    assert paired_wilcoxon([5.0] * 10, [30.0] * 10, runs_repeat=False)["p_value"] == \
        pytest.approx(2 / 1024)


def test_list_valued_axes_make_cells():
    rows = [{**_row("cst", seed, 1.0, 9.0), "scenario.limits": [50.0, 60.0, 7.0]}
            for seed in range(3)]
    rows.append({**_row("cst", 0, 1.0, 9.0), "scenario.limits": [5.0, 6.0, 0.7]})
    cells = cell_statistics(rows, ["scenario.limits"], ["cst"], 0.1)
    assert [(cell["cell"]["scenario.limits"], cell["runs"]) for cell in cells] == [
        ((50.0, 60.0, 7.0), 3), ((5.0, 6.0, 0.7), 1)]
