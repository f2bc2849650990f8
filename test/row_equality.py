"""The equality of two engines' result rows (docs/campaigns.md, "The engines")."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any


def assert_rows_equal(rows: Sequence[dict[str, Any]], expected_rows: Sequence[dict[str, Any]],
                      rel_tol: float = 1e-9) -> None:
    """Row by row: the same columns, every float within ``rel_tol`` relative of the
    expected (None where it is None), every other value equal; ``wall_s`` is not compared."""
    assert len(rows) == len(expected_rows)
    for row, expected in zip(rows, expected_rows, strict=True):
        assert row.keys() == expected.keys()
        for key, value in expected.items():
            if key == "wall_s":
                continue
            if isinstance(value, float):
                assert row[key] is not None and math.isclose(
                    row[key], value, rel_tol=rel_tol, abs_tol=1e-300), \
                    (row["case_index"], key, row[key], value)
            else:
                assert row[key] == value, (row["case_index"], key, row[key], value)
