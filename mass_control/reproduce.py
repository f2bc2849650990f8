"""``reproduce``: regenerate docs/reproduction.md and its figures from the offline loop.

    python -m mass_control.reproduce [--docs DIR]

Runs both presets (paper, paper_literal) for all three laws over the scenario duration,
writes the Eq. 32 tables beside the paper's Table 2 with ratios, the checks of the paper's
qualitative claims, divergence times, and the figures in ``<docs>/figures/``. Every number
in the page comes from this run; nothing is fitted to the paper.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from mass_control.analysis.metrics import run_metrics
from mass_control.analysis.plots import comparison_figure, run_figures
from mass_control.analysis.summary import run_summary
from mass_control.analysis.tables import WHY_TABLE_2_DIFFERS, effort_table, parts_table
from mass_control.laws import LAW_NAMES
from mass_control.laws.registry import law_title
from mass_control.offline.closed_loop import ClosedLoopRun
from mass_control.scenario import Scenario, load_scenario
from mass_control.simulate import simulate_law
from mass_sim.interrupt import interruptible

PRESETS = ("paper", "paper_literal")
DEFAULT_DOCS = Path(__file__).resolve().parents[1] / "docs"


def _summaries(runs: dict[str, ClosedLoopRun]) -> list[dict]:
    """The comparison-document entries of the runs, in the order of ``runs``."""
    return [run_summary(run) for run in runs.values()]


def _claims(runs: dict[str, ClosedLoopRun]) -> list[str]:
    """The paper's qualitative claims, each checked against this run's numbers."""
    if not all(run.bounded for run in runs.values()):
        return ["Not checked: a run diverged."]
    metrics = {law: run_metrics(run.series) for law, run in runs.items()}
    effort = {law: sum(m["effort_eq32_body"].values()) for law, m in metrics.items()}
    early_peak = {}
    for law, run in runs.items():
        first = run.series.t_s < 5.0
        early_peak[law] = float(np.abs(run.series.to_body(run.series.u_earth)[first]).max())
    overshoot_y = {law: m["overshoot"]["y"] for law, m in metrics.items()}

    def verdict(holds: bool) -> str:
        return "holds" if holds else "does not hold"

    def listing(values: dict[str, float], unit: str) -> str:
        return ", ".join(f"{law_title(law)} {value:.3f}{unit}" for law, value in values.items())

    order = effort["cst"] > effort["st_tde"] > effort["ast_tde"]
    return [
        "| claim of the paper | our numbers | verdict |", "|---|---|---|",
        f"| Table 2: total effort CST > ST-TDE > AST-TDE | sum of the three body-frame Eq. 32 "
        f"values: {listing(effort, '')} | {verdict(order)} |",
        f"| Fig. 3-5 (a): CST overshoots more than the TDE laws | y-error overshoot: "
        f"{listing(overshoot_y, ' m')} | "
        f"{verdict(overshoot_y['cst'] > max(overshoot_y['st_tde'], overshoot_y['ast_tde']))} |",
        f"| Fig. 3-5 (b): smaller initial commands with TDE | peak body-frame command in the "
        f"first 5 s: {listing(early_peak, ' N')} | "
        f"{verdict(early_peak['cst'] > max(early_peak['st_tde'], early_peak['ast_tde']))} |",
    ]


def _tde_accuracy(runs: dict[str, ClosedLoopRun]) -> list[str]:
    lines = []
    for law, run in runs.items():
        series = run.series
        if series.tde_estimate is None or not run.bounded:
            continue
        late = series.t_s[1:] >= 10.0
        error = np.abs(series.tde_estimate[1:] - series.perturbation_true[:-1])[late].max(0)
        peak = np.abs(series.perturbation_true[:-1][late]).max(0)
        lines.append(f"- {law_title(law)}: max |P~_k - P(t_(k-1))| after 10 s = "
                     + ", ".join(f"{e:.2e}" for e in error)
                     + " (x, y, psi; N, N, N m) against peaks of "
                     + ", ".join(f"{p:.2f}" for p in peak) + ".")
    return lines


def _preset_section(preset: str, runs: dict[str, ClosedLoopRun], figures: Path,
                    docs: Path) -> list[str]:
    scenario = load_scenario(preset)
    lines = [f"## Preset `{preset}`", "", scenario.description, ""]
    summaries = _summaries(runs)
    lines += ["### Eq. 32 in the body frame (the frame of Table 2: surge, sway, yaw)", ""]
    lines += [*effort_table(summaries, "body"), ""]
    lines += ["### Eq. 32 in the earth frame (x, y, psi) against the same Table 2 columns", ""]
    lines += [*effort_table(summaries, "earth"), ""]
    bounded = {law: run for law, run in runs.items() if run.bounded}
    if bounded:
        lines += ["### The two parts of Eq. 32 and the other metrics", ""]
        lines += [*parts_table(summaries), ""]
        lines += ["### The paper's qualitative claims", "", *_claims(runs), ""]
        tde = _tde_accuracy(runs)
        if tde:
            lines += ["### TDE estimate against the true perturbation", "", *tde, ""]
    comparison = comparison_figure({law: run.series for law, run in runs.items()},
                                   figures / f"{preset}_comparison.png",
                                   f"preset {preset}: tracking errors and paths")
    lines += [f"![{preset}: all laws]({comparison.relative_to(docs)})", ""]
    if preset == "paper":
        for law, run in bounded.items():
            lines.append(f"#### {law_title(law)}")
            lines.append("")
            for path in run_figures(run.series, law, figures):
                lines.append(f"![{path.stem}]({path.relative_to(docs)})")
            lines.append("")
    return lines


HEADER = """# Reproduction of the paper's simulation study

Generated by `make reproduce` (`python -m mass_control.reproduce`); do not edit by hand.
Model, disturbance, reference and laws as in the shared `model-and-laws.md` and
`docs/decisions.md`; RK4 at dt = 1 ms, 100 s, the paper's Table 1 gains, no parameter fitted.
"""

WHY_LITERAL_DIVERGES = """Read literally (U_d = M J^T Gamma), Gamma_v = u v multiplied by m22
acts as a negative sway damping of rate u: the spec predicts that the closed loops are not
stable, and a diverged run gets no metric (its numbers would look fine and mean nothing).
The last table shows which of the literal options does it, each alone."""


def _summary(results: dict[str, dict[str, ClosedLoopRun]]) -> list[str]:
    """What reproduces and what does not, stated from this run's numbers."""
    lines = ["## Summary", ""]
    for preset, runs in results.items():
        bounded = [law_title(law) for law, run in runs.items() if run.bounded]
        diverged = [f"{law_title(law)} at {run.diverged_at_s:.3f} s"
                    for law, run in runs.items() if not run.bounded]
        lines.append(f"- Preset `{preset}`: bounded: {', '.join(bounded) or 'none'}; "
                     f"diverged: {', '.join(diverged) or 'none'}.")
    lines += ["", WHY_TABLE_2_DIFFERS, "", WHY_LITERAL_DIVERGES, ""]
    return lines


LITERAL_OPTIONS = (
    ("U_d = M J^T Gamma (inertia scaling)",
     lambda sc: replace(sc, plant=replace(sc.plant, disturbance={
         "model": "paper_eq29", "inertia_scaling": True}))),
    ("Coriolis entry (1,2) as printed",
     lambda sc: replace(sc, plant=replace(sc.plant, coriolis="printed"))),
    ("Eq. 11 adaptation as printed (AST-TDE only)",
     lambda sc: replace(sc, law_overrides={"ast_tde": {"adaptation": "paper"}})),
)


def _ablation(paper: Scenario, literal: Scenario) -> list[str]:
    """Which literal reading breaks the loop: each option alone on top of preset paper, with
    the literal preset's (absent) output limits, as the paper has none."""
    paper = replace(paper, command_limits=literal.command_limits)
    lines = ["## Which literal reading causes the divergence", "",
             "Each option of `paper_literal` alone, on top of preset `paper` without output "
             "limits (the paper has none; with the controller's default limits, 500 N and "
             "100 N m, the clipped commands keep CST and ST-TDE bounded under inertia "
             "scaling):", "",
             "| option alone | " + " | ".join(law_title(law) for law in LAW_NAMES) + " |",
             "|---" * (len(LAW_NAMES) + 1) + "|"]
    for label, apply in LITERAL_OPTIONS:
        scenario = apply(paper)
        cells = []
        for law in LAW_NAMES:
            run = simulate_law(scenario, law)
            cells.append("bounded" if run.bounded else f"diverged at {run.diverged_at_s:.3f} s")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return [*lines, ""]


def write_reproduction(docs: Path) -> Path:
    """Run everything and write ``<docs>/reproduction.md`` with ``<docs>/figures/*.png``."""
    figures = docs / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    results = {}
    for preset in PRESETS:
        scenario = load_scenario(preset)
        results[preset] = {law: simulate_law(scenario, law) for law in LAW_NAMES}
        print(f"reproduce: preset {preset} simulated", file=sys.stderr)
    lines = [HEADER, *_summary(results)]
    for preset, runs in results.items():
        lines += _preset_section(preset, runs, figures, docs)
    lines += _ablation(load_scenario("paper"), load_scenario("paper_literal"))
    page = docs / "reproduction.md"
    page.write_text("\n".join(lines).rstrip() + "\n")
    return page


@interruptible("reproduce")
def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(prog="reproduce", description=__doc__.splitlines()[0])
    parser.add_argument("--docs", type=Path, default=DEFAULT_DOCS,
                        help="documentation directory to write into (default: the repo's docs/)")
    args = parser.parse_args(argv)
    print(f"wrote {write_reproduction(args.docs)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
