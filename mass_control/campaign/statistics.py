"""The statistics of a campaign: quantiles with bootstrap intervals, failure rates with Wilson
intervals, paired Wilcoxon comparisons and the verdicts on the paper's claims.

Per run (a result row) the quantities are: ``tracking_error_m``, the planar RMS error after
the 10 s transient sqrt(rms_x^2 + rms_y^2) [m]; ``yaw_error_rad``, its yaw RMS [rad];
``effort_eq32_xy``, Eq. 32 summed over the earth x and y axes [N + m]; ``settling_time_s``,
the later of the x and y settling times [s] (a run that never settles counts at its duration).
A run *fails* when it diverged or its body wrench sat at a saturation limit on more than the
spec's share of its samples (default 10 %); quantiles are over the bounded runs.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from scipy import stats

CONFIDENCE = 0.95
RESAMPLES = 2000
BOOTSTRAP_SEED = 20261215
QUANTILES = {"p50": 0.50, "p95": 0.95, "p99": 0.99}
QUANTITIES = ("tracking_error_m", "yaw_error_rad", "effort_eq32_xy", "settling_time_s")
QUANTILE_QUANTITIES = ("tracking_error_m", "yaw_error_rad", "effort_eq32_xy")
ALPHA = 0.05
CHALLENGER = "ast_tde"
CLAIMS = {  # claim -> quantity (lower is better) it is judged on
    "tracking error": "tracking_error_m",
    "control effort": "effort_eq32_xy",
    "transient": "settling_time_s",
    "robustness": "failed",
}

Interval = tuple[float, float] | None


def wilson_interval(failures: int, runs: int, confidence: float = CONFIDENCE) -> Interval:
    """Wilson score interval of the proportion failures / runs (None without runs)."""
    if runs == 0:
        return None
    z = stats.norm.ppf(0.5 + confidence / 2.0)
    share = failures / runs
    denominator = 1.0 + z * z / runs
    centre = (share + z * z / (2.0 * runs)) / denominator
    half = z / denominator * math.sqrt(share * (1.0 - share) / runs + z * z / (4.0 * runs ** 2))
    return (max(0.0, centre - half), min(1.0, centre + half))


def bootstrap_interval(values: Sequence[float], statistic: Callable[[np.ndarray], Any],
                       seed: int = BOOTSTRAP_SEED, confidence: float = CONFIDENCE) -> Interval:
    """Percentile bootstrap interval of ``statistic(sample, axis=-1)`` (seeded); None with
    fewer than two values, the value itself when they are all equal."""
    sample = np.asarray(values, dtype=float)
    if len(sample) < 2:
        return None
    if np.all(sample == sample[0]):
        point = float(statistic(sample, axis=-1))
        return (point, point)
    result = stats.bootstrap((sample,), statistic, n_resamples=RESAMPLES, method="percentile",
                             confidence_level=confidence, vectorized=True,
                             rng=np.random.default_rng(seed))
    return (float(result.confidence_interval.low), float(result.confidence_interval.high))


def quantile_summary(values: Sequence[float]) -> dict[str, dict[str, Any]]:
    """P50, P95, P99 (linear interpolation) of ``values``, each with its bootstrap interval."""
    sample = np.asarray(values, dtype=float)
    summary = {}
    for name, q in QUANTILES.items():
        summary[name] = {"value": float(np.quantile(sample, q)) if len(sample) else None,
                         "ci": bootstrap_interval(sample, _quantile(q))}
    return summary


def _quantile(q: float) -> Callable[..., Any]:
    def statistic(sample: np.ndarray, axis: int = -1) -> Any:
        return np.quantile(sample, q, axis=axis)
    return statistic


def paired_wilcoxon(challenger: Sequence[float], other: Sequence[float],
                    runs_repeat: bool) -> dict[str, Any]:
    """Median of the paired differences challenger - other with its bootstrap interval and
    the two-sided Wilcoxon signed-rank p-value (exact for small samples; zero differences
    dropped; p = 1 when all are zero). ``runs_repeat``: every pair's runs are the same runs
    (the seeds change nothing, e.g. in calm water): then the pairs are one outcome
    repeated, not a sample, and a difference gets no p-value (``repeated``). A quantity
    alike in every pair of different runs (a settling time at the same sample, say) is a
    sample: its runs differ, so each pair is evidence."""
    a, b = np.asarray(challenger, dtype=float), np.asarray(other, dtype=float)
    sample = a - b
    if not len(sample):
        return {"pairs": 0, "median": None, "ci": None, "p_value": None, "repeated": False}
    nonzero = sample[sample != 0.0]
    repeated = runs_repeat and len(sample) > 1 and len(nonzero) > 0
    p_value = None if repeated else (1.0 if not len(nonzero) else
                                     float(stats.wilcoxon(nonzero).pvalue))
    return {"pairs": len(sample), "median": float(np.median(sample)),
            "ci": bootstrap_interval(sample, np.median), "p_value": p_value,
            "repeated": repeated}


def paired_failures(challenger: Sequence[bool], other: Sequence[bool],
                    runs_repeat: bool) -> dict[str, Any]:
    """Paired failure comparison: difference of the failure rates (challenger - other) with
    its bootstrap interval, and the exact McNemar p-value (binomial test on the discordant
    pairs; 1 when there are none). ``runs_repeat``: every pair's runs are the same runs
    (the seeds change nothing): then the pairs are one outcome, p is None. A failure flag
    alike in every pair is no such sign (it is one bit): twenty seeds whose runs differ and
    each fail with one law only are twenty discordant pairs."""
    a, b = np.asarray(challenger, dtype=bool), np.asarray(other, dtype=bool)
    only_challenger, only_other = int(np.sum(a & ~b)), int(np.sum(~a & b))
    discordant = only_challenger + only_other
    repeated = runs_repeat and len(a) > 1 and discordant > 0
    p_value = None if repeated else (1.0 if discordant == 0 else float(
        stats.binomtest(only_challenger, discordant, 0.5).pvalue))
    difference = a.astype(float) - b.astype(float)
    return {"pairs": len(a), "median": float(difference.mean()) if len(a) else None,
            "ci": bootstrap_interval(difference, np.mean), "p_value": p_value,
            "repeated": repeated}


def verdict(comparison: Mapping[str, Any], alpha: float = ALPHA) -> str:
    """"supported" (the challenger lower, p < alpha), "contradicted" (higher, p < alpha) or
    "not shown"; for a repeated outcome "lower/higher in every run (one outcome)"."""
    p_value, effect = comparison["p_value"], comparison["median"]
    if comparison.get("repeated") and effect:
        return f"{'lower' if effect < 0.0 else 'higher'} in every run (one outcome)"
    if p_value is None or effect is None or p_value >= alpha or effect == 0.0:
        return "not shown"
    return "supported" if effect < 0.0 else "contradicted"


def run_quantities(row: Mapping[str, Any], saturation_share: float) -> dict[str, Any]:
    """The quantities of one result row (module docstring) and whether it failed."""
    failed = not row["bounded"] or row["saturation_share"] > saturation_share
    if not row["bounded"]:
        return {"failed": failed, "bounded": False, **dict.fromkeys(QUANTITIES)}
    settling = [row["settling_time_s_x"], row["settling_time_s_y"]]
    rms_x, rms_y = row["rms_error_after_10s_x"], row["rms_error_after_10s_y"]
    return {
        "failed": failed, "bounded": True,
        "tracking_error_m": None if rms_x is None else math.hypot(rms_x, rms_y),
        "yaw_error_rad": row["rms_error_after_10s_psi"],
        "effort_eq32_xy": row["effort_eq32_x"] + row["effort_eq32_y"],
        "settling_time_s": max(row["duration_s"] if s is None else s for s in settling),
    }


def _present(values: Sequence[Any]) -> list[float]:
    return [value for value in values if value is not None and not _is_nan(value)]


def _is_nan(value: Any) -> bool:
    return isinstance(value, float) and math.isnan(value)


def cell_statistics(rows: Sequence[Mapping[str, Any]], axes: Sequence[str], laws: Sequence[str],
                    saturation_share: float) -> list[dict[str, Any]]:
    """Per cell (a combination of ``axes`` values, in order of appearance) and law: runs,
    failures with the Wilson interval, and the quantiles of the quantities."""
    result = []
    for cell, members in group_by(rows, axes).items():
        for law in laws:
            own = [run_quantities(row, saturation_share) for row in members
                   if row["law"] == law]
            failures = sum(item["failed"] for item in own)
            result.append({
                "cell": dict(zip(axes, cell)), "law": law, "runs": len(own),
                "bounded": sum(item["bounded"] for item in own),
                "failures": failures,
                "failure_rate": failures / len(own) if own else None,
                "failure_ci": wilson_interval(failures, len(own)),
                "quantiles": {name: quantile_summary(_present([item[name] for item in own]))
                              for name in QUANTILE_QUANTITIES},
            })
    return result


def group_by(rows: Sequence[Mapping[str, Any]], axes: Sequence[str]) -> dict[tuple, list]:
    """Rows grouped by their values of ``axes`` (one group without axes)."""
    groups: dict[tuple, list] = {}
    for row in rows:
        groups.setdefault(axis_key(row, axes), []).append(row)
    return groups


def axis_key(row: Mapping[str, Any], axes: Sequence[str]) -> tuple:
    """The row's values of ``axes`` as a hashable key (a list value, e.g. of a
    ``scenario.*`` axis, as a tuple)."""
    return tuple(tuple(row[axis]) if isinstance(row[axis], list) else row[axis]
                 for axis in axes)


def comparisons(rows: Sequence[Mapping[str, Any]], axes: Sequence[str],
                pair_axes: Sequence[str], laws: Sequence[str],
                saturation_share: float) -> list[dict[str, Any]]:
    """Per cell, claim and other law: the challenger (AST-TDE) against it on the same seeds
    and design points (``pair_axes``), with the verdict."""
    if CHALLENGER not in laws:
        return []
    result = []
    for cell, members in group_by(rows, axes).items():
        by_law = {law: {axis_key(row, pair_axes):
                        run_quantities(row, saturation_share)
                        for row in members if row["law"] == law} for law in laws}
        for other in (law for law in laws if law != CHALLENGER):
            shared = sorted(set(by_law[CHALLENGER]) & set(by_law[other]), key=repr)
            pairs = [(by_law[CHALLENGER][key], by_law[other][key]) for key in shared]
            runs_repeat = all(pair == pairs[0] for pair in pairs)
            for claim, quantity in CLAIMS.items():
                if quantity == "failed":
                    comparison = paired_failures([a["failed"] for a, _ in pairs],
                                                 [b["failed"] for _, b in pairs], runs_repeat)
                else:
                    both = [(a[quantity], b[quantity]) for a, b in pairs
                            if a[quantity] is not None and b[quantity] is not None]
                    comparison = paired_wilcoxon([a for a, _ in both], [b for _, b in both],
                                                 runs_repeat)
                result.append({"cell": dict(zip(axes, cell)), "claim": claim,
                               "quantity": quantity, "against": other, **comparison,
                               "verdict": verdict(comparison)})
    return result
