"""The campaign report: ``DIR/summary.json``, ``DIR/report/report.md`` and ``report.html``
(rendered like the evaluation report, :func:`mass_control.analysis.report.html_page`), with
heatmaps over two axes per law and box plots per cell (matplotlib, Agg)."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from mass_control.analysis.report import html_page  # its plots module chose the Agg backend
from mass_control.campaign.spec import CampaignSpec
from mass_control.campaign.statistics import (
    CHALLENGER,
    QUANTILE_QUANTITIES,
    QUANTILES,
    cell_statistics,
    comparisons,
    group_by,
    run_quantities,
)
from mass_control.laws.registry import law_title

UNITS = {"tracking_error_m": "m", "yaw_error_rad": "rad", "effort_eq32_xy": "N + m",
         "settling_time_s": "s"}
TITLE = "Campaign report"


def campaign_summary(spec: CampaignSpec, rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """summary.json: the spec, the failure rule, per-cell statistics and the comparisons."""
    pair_axes = ("seed", *spec.design_axes)
    return {
        "spec": spec.to_mapping(), "runs": len(rows),
        "failure": {"diverged": True, "saturation_share_above": spec.saturation_share},
        "cells": cell_statistics(rows, spec.grid_axes, spec.laws, spec.saturation_share),
        "comparisons": comparisons(rows, spec.grid_axes, pair_axes, spec.laws,
                                   spec.saturation_share),
    }


def _number(value: float | None, digits: int = 4) -> str:
    return "-" if value is None else f"{value:.{digits}g}"


def _with_ci(value: float | None, ci: Sequence[float] | None) -> str:
    if ci is None:
        return _number(value)
    return f"{_number(value)} [{_number(ci[0])}, {_number(ci[1])}]"


def _cell_label(cell: Mapping[str, Any]) -> str:
    return ", ".join(f"{axis} {value}" for axis, value in cell.items()) or "all"


def failure_table(cells: Sequence[Mapping[str, Any]]) -> list[str]:
    """Per cell and law: runs, failures, failure rate with its Wilson interval."""
    lines = ["| cell | law | runs | failures | failure rate [95 % CI] |", "|---" * 5 + "|"]
    for entry in cells:
        lines.append(f"| {_cell_label(entry['cell'])} | {law_title(entry['law'])} | "
                     f"{entry['runs']} | {entry['failures']} | "
                     f"{_with_ci(entry['failure_rate'], entry['failure_ci'])} |")
    return lines


def quantile_table(cells: Sequence[Mapping[str, Any]], quantity: str) -> list[str]:
    """Per cell and law: P50, P95, P99 of ``quantity`` with their bootstrap intervals."""
    columns = " | ".join(f"{name.upper()} [95 % CI]" for name in QUANTILES)
    lines = [f"| cell | law | bounded runs | {columns} |",
             "|---" * (3 + len(QUANTILES)) + "|"]
    for entry in cells:
        quantiles = entry["quantiles"][quantity]
        lines.append(f"| {_cell_label(entry['cell'])} | {law_title(entry['law'])} | "
                     f"{entry['bounded']} | "
                     + " | ".join(_with_ci(q["value"], q["ci"]) for q in quantiles.values())
                     + " |")
    return lines


def verdict_table(results: Sequence[Mapping[str, Any]]) -> list[str]:
    """The paper's claims for AST-TDE, per cell and other law."""
    lines = [f"| cell | claim | {law_title(CHALLENGER)} against | pairs | "
             "median difference [95 % CI] | p | verdict |", "|---" * 7 + "|"]
    for entry in results:
        p_value = "-" if entry["p_value"] is None else f"{entry['p_value']:.3g}"
        lines.append(f"| {_cell_label(entry['cell'])} | {entry['claim']} "
                     f"({entry['quantity']}) | {law_title(entry['against'])} | "
                     f"{entry['pairs']} | {_with_ci(entry['median'], entry['ci'])} | "
                     f"{p_value} | {entry['verdict']} |")
    return lines


def heatmap_axes(spec: CampaignSpec) -> tuple[str, str] | None:
    """The first two grid axes with at least two values each (None if there are not two)."""
    chosen = [name for name, values in spec.axes if len(values) > 1]
    return (chosen[0], chosen[1]) if len(chosen) >= 2 else None


def heatmap_figure(spec: CampaignSpec, rows: Sequence[Mapping[str, Any]], axes: tuple[str, str],
                   path: Path) -> Path:
    """Per law: P95 of the tracking error and the failure rate over two axes (pooled over
    the others), each cell annotated."""
    values = {name: list(dict(spec.axes)[name]) for name in axes}
    entries = cell_statistics(rows, axes, spec.laws, spec.saturation_share)
    figure, grid = plt.subplots(2, len(spec.laws), figsize=(4.2 * len(spec.laws), 7),
                                squeeze=False)
    for column, law in enumerate(spec.laws):
        p95 = np.full((len(values[axes[0]]), len(values[axes[1]])), np.nan)
        failure = np.full_like(p95, np.nan)
        for entry in (item for item in entries if item["law"] == law):
            i = _position(values[axes[0]], entry["cell"][axes[0]])
            j = _position(values[axes[1]], entry["cell"][axes[1]])
            value = entry["quantiles"]["tracking_error_m"]["p95"]["value"]
            p95[i, j] = np.nan if value is None else value
            failure[i, j] = entry["failure_rate"]
        for row, (data, label) in enumerate(((p95, "P95 tracking error [m]"),
                                             (failure, "failure rate"))):
            ax = grid[row][column]
            image = ax.imshow(data, origin="lower", aspect="auto", cmap="viridis",
                              vmin=0.0 if row else None, vmax=1.0 if row else None)
            for (i, j), value in np.ndenumerate(data):
                ax.text(j, i, "-" if np.isnan(value) else f"{value:.3g}", ha="center",
                        va="center", color="w", fontsize=8)
            ax.set_xticks(range(len(values[axes[1]])), [str(v) for v in values[axes[1]]])
            ax.set_yticks(range(len(values[axes[0]])), [str(v) for v in values[axes[0]]])
            ax.set_xlabel(axes[1])
            ax.set_ylabel(axes[0])
            ax.set_title(f"{law_title(law)}: {label}")
            figure.colorbar(image, ax=ax)
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path


def _position(options: Sequence[Any], value: Any) -> int:
    return next(index for index, option in enumerate(options) if option == value)


def box_figure(spec: CampaignSpec, rows: Sequence[Mapping[str, Any]], quantity: str,
               path: Path) -> Path:
    """Box plots of ``quantity`` per grid cell, one box per law (bounded runs)."""
    groups = group_by(rows, spec.grid_axes)
    figure, ax = plt.subplots(figsize=(max(6.0, 1.4 * len(groups) * len(spec.laws) / 2), 4.5))
    width = 0.8 / len(spec.laws)
    for offset, law in enumerate(spec.laws):
        data = [[value for row in members if row["law"] == law
                 if (value := run_quantities(row, spec.saturation_share)[quantity]) is not None]
                for members in groups.values()]
        positions = [index + (offset - (len(spec.laws) - 1) / 2) * width
                     for index in range(len(groups))]
        colour = f"C{offset}"
        ax.boxplot([sample or [np.nan] for sample in data], positions=positions,
                   widths=width * 0.9, manage_ticks=False, showfliers=False,
                   boxprops={"color": colour}, whiskerprops={"color": colour},
                   capprops={"color": colour}, medianprops={"color": colour, "linewidth": 2})
        for position, sample in zip(positions, data):  # every run, beside its box
            ax.plot([position] * len(sample), sample, "o", color=colour, markersize=3,
                    alpha=0.6)
        ax.plot([], [], "o-", color=colour, label=law_title(law))
    ax.set_xticks(range(len(groups)),
                  [_cell_label(dict(zip(spec.grid_axes, cell))) for cell in groups],
                  rotation=30, ha="right", fontsize=8)
    ax.set_ylabel(f"{quantity} [{UNITS[quantity]}]")
    ax.legend()
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path


def write_report(spec: CampaignSpec, rows: Sequence[Mapping[str, Any]], out: Path,
                 command: str = "") -> dict[str, Path]:
    """summary.json in ``out``; report.md, report.html and the figures in ``out/report``."""
    summary = campaign_summary(spec, rows)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    directory = out / "report"
    directory.mkdir(parents=True, exist_ok=True)
    lines = [f"# {TITLE}: {spec.name}", "",
             f"Scenario `{Path(spec.scenario).name}`, {spec.duration_s:g} s per run, laws "
             f"{', '.join(law_title(law) for law in spec.laws)}, seeds "
             f"{list(spec.seeds)}, {len(rows)} runs."]
    if command:
        lines += ["", f"Command: `{command}`"]
    lines += ["", f"A run fails when it diverges or its body wrench sits at a saturation "
              f"limit on more than {spec.saturation_share:.0%} of its samples. Quantiles are "
              "over the bounded runs with 95 % percentile-bootstrap intervals; failure rates "
              "with 95 % Wilson intervals.", "", "## Failures per cell and law", "",
              *failure_table(summary["cells"]), ""]
    for quantity in QUANTILE_QUANTITIES:
        lines += [f"## {quantity} [{UNITS[quantity]}] per cell and law", "",
                  *quantile_table(summary["cells"], quantity), ""]
    lines += ["## The paper's claims for "
              f"{law_title(CHALLENGER)}", "",
              f"Paired on the same seeds: the median of {law_title(CHALLENGER)} minus the "
              "other law (negative: in favour of the claim) with its bootstrap interval, and "
              "the two-sided Wilcoxon signed-rank p-value; for robustness the difference of "
              "the failure rates and the exact McNemar p-value. \"supported\" / "
              "\"contradicted\": p < 0.05. Where the seeds change nothing (every run of "
              "both laws alike, as in calm water) the pairs are one outcome repeated, not a "
              "sample: no p-value, \"lower / higher in every run (one outcome)\".", "",
              *verdict_table(summary["comparisons"]), "", "## Figures", ""]
    axes = heatmap_axes(spec)
    if axes is not None:
        heatmap_figure(spec, rows, axes, directory / "heatmaps.png")
        lines += [f"P95 tracking error and failure rate over {axes[0]} x {axes[1]} (pooled "
                  "over the other axes):", "", "![heatmaps](heatmaps.png)", ""]
    for quantity in UNITS:
        box_figure(spec, rows, quantity, directory / f"box_{quantity}.png")
        lines += [f"![{quantity}](box_{quantity}.png)", ""]
    text = "\n".join(lines)
    (directory / "report.md").write_text(text)
    (directory / "report.html").write_text(html_page(text, directory, f"{TITLE}: {spec.name}"))
    return {"summary.json": out / "summary.json", "report.md": directory / "report.md",
            "report.html": directory / "report.html"}
