"""LatenessRecord: quantiles of wake-up lateness in constant memory, against exact order
statistics of the same ticks."""

import math

import numpy as np
import pytest

from mass_sim.timing import LatenessRecord

RELATIVE = 10.0 ** (1 / LatenessRecord.BINS_PER_DECADE) - 1.0  # 3.7 %


def exact(values: np.ndarray, fraction: float) -> float:
    """The order statistic of rank ceil(fraction * n), 1-based."""
    return float(np.sort(values)[max(1, math.ceil(fraction * len(values))) - 1])


@pytest.mark.parametrize("seed", range(5))
def test_quantiles_are_the_exact_ones_within_a_bin(seed):
    rng = np.random.default_rng(seed)
    # A realtime loop's shape: most ticks within a microsecond, a tail up to tens of ms.
    values = np.concatenate((rng.exponential(250.0, 20_000), rng.exponential(2e5, 200),
                             rng.uniform(1e6, 5e7, 5), [0.0, 1.0])).round().astype(int)
    record = LatenessRecord()
    for value in values.tolist():
        record.add(value)
    assert record.count == len(values) and record.max_ns == values.max()
    for fraction in (0.01, 0.5, 0.9, 0.99, 0.999, 1.0):
        truth = exact(values, fraction)
        got = record.quantile_ns(fraction)
        assert truth * (1 - 1e-12) <= got <= max(truth * (1 + RELATIVE), 1.0), (fraction, got,
                                                                                 truth)


def test_memory_does_not_grow_and_extremes_are_kept():
    record = LatenessRecord()
    bins = len(record.counts)
    for value in (0, 1, 10**12, 5 * 10**14):  # beyond 100 s: the last bin, max exact
        record.add(value)
    assert len(record.counts) == bins
    assert record.quantile_ns(0.5) == 1.0 and record.quantile_ns(1.0) == 5 * 10**14
    with pytest.raises(ValueError, match="no tick"):
        LatenessRecord().quantile_ns(0.5)
