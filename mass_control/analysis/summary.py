"""The comparison document of ``simulate --json``, ``sil --json`` and ``evaluate --json``.

Schema (docs/metrics.md): ``{"preset", "duration_s", "dt_s", "sea_state", "seed",
"runs": [run, ...]}`` (``sea_state`` null: calm; ``seed`` null: not known) with each
run ``{"law", "bounded", "diverged_at_s", "divergence_reason", "steps", "wall_s",
"measured_on", <metrics>}`` (``measured_on``: ``truth`` or ``odom``, :class:`RunOutcome`).
"""

from __future__ import annotations

from collections.abc import Sequence

from mass_control.analysis.metrics import null_metrics, run_metrics
from mass_control.analysis.run_outcome import RunOutcome


def run_summary(run: RunOutcome) -> dict:
    """One run's entry; a diverged run carries its time and reason, and null metrics."""
    metrics = run_metrics(run.series) if run.bounded else null_metrics()
    return {
        "law": run.law,
        "bounded": run.bounded,
        "diverged_at_s": run.diverged_at_s,
        "divergence_reason": run.divergence_reason,
        "steps": run.steps,
        "wall_s": run.wall_s,
        "measured_on": run.measured_on,
        **metrics,
    }


def comparison_document(preset: str, duration_s: float, dt_s: float,
                        runs: Sequence[RunOutcome], sea_state: int | None = None,
                        seed: int | None = None) -> dict:
    """The whole document for one preset: duration and step [s], the sea state (None: calm)
    and scenario seed of the runs, one entry per run."""
    return {"preset": preset, "duration_s": duration_s, "dt_s": dt_s, "sea_state": sea_state,
            "seed": seed, "runs": [run_summary(run) for run in runs]}
