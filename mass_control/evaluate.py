"""``evaluate``: the metrics of recorded runs, from their rosbag2 bags alone.

    python -m mass_control.evaluate BAG... [--json] [--out DIR] [--preset NAME]

Each BAG (a rosbag2 directory or a bare ``.mcap``) becomes one run of the comparison document
that ``simulate --json`` prints (docs/metrics.md): exactly one JSON object with ``--json``,
otherwise the table of ``mass_control.report_table``. ``--out DIR`` also writes the per-run
figures, ``comparison.png``, ``report.md`` (the laws side by side against the paper's
Table 2) and a self-contained ``report.html`` (figures embedded as base64 PNG).

How a bag becomes a :class:`RunSeries` (docs/ros-interfaces.md, docs/nodes.md):

- samples: the ``odom`` stamps that have a ``wrench`` with the same stamp, in stamp order
  (a repeated stamp counts once, its first message);
- eta, eta_dot [m, m, rad; m/s, m/s, rad/s]: ``measurement_from_odometry``, yaw unwrapped
  against the previous sample; U = J(psi) tau [N, N, N m] from the body wrench;
- eta_d, eta_d_dot: the recorded ``reference`` horizons evaluated at each stamp, from the
  newest horizon (by header stamp) that covers it, psi_d next to the measured yaw;
  samples no horizon covers are left out (and reported);
- ``controller/sliding_surface``, ``controller/gains/k1``, ``k2``, ``controller/tde_estimate``
  and ``plant/disturbance`` matched by stamp: a missing topic gives zeros (s, k1, k2) or None
  (TDE estimate, disturbance); a sample missing on a present topic gives NaN;
- law: the value ``law`` of the controller's ``/diagnostics`` status, else the bag's name;
  preset: ``--preset``, else ``custom_data`` ``preset``/``scenario`` of metadata.yaml, else
  ``bag``; the divergence limits are that preset's when it names a scenario, else defaults;
- ``dt_s``: the median sample interval; ``duration_s``: samples x dt_s; ``wall_s``: the
  span of the samples' log times [s] (how long the recording took).

Exit codes: 0 success, 1 a bag lacks a required topic (``odom``, ``wrench``, ``reference``),
2 a bag cannot be used (missing path, empty directory, truncated or corrupt file, a topic of
the wrong type, unknown message types). Errors are one line on stderr.
"""

from __future__ import annotations

import argparse
import base64
import html
import json
import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from mass_control.bag.reader import BagError, BagReader
from mass_control.divergence import DivergenceLimits
from mass_control.plots import comparison_figure, run_figures
from mass_control.reference_horizon import ReferenceHorizon
from mass_control.report_table import comparison_table
from mass_control.report_tables import (
    WHY_TABLE_2_DIFFERS,
    effort_table,
    law_title,
    parts_table,
    response_table,
)
from mass_control.ros.messages import ns_from_time, odometry_sample, reference_points
from mass_control.run_outcome import RunOutcome
from mass_control.scenario import load_scenario, scenario_names
from mass_control.series import RunSeries
from mass_control.summary import run_summary
from mass_sim.measurement import command_from_body_wrench, measurement_from_odometry

NANOSECONDS = 1_000_000_000
ODOM, WRENCH, REFERENCE = "odom", "wrench", "reference"
SLIDING, K1, K2, TDE = ("controller/sliding_surface", "controller/gains/k1",
                        "controller/gains/k2", "controller/tde_estimate")
DISTURBANCE, DIAGNOSTICS = "plant/disturbance", "diagnostics"
VECTOR3 = "geometry_msgs/msg/Vector3Stamped"
WRENCH_TYPE = "geometry_msgs/msg/WrenchStamped"
TOPIC_TYPES = {
    ODOM: "nav_msgs/msg/Odometry",
    WRENCH: WRENCH_TYPE,
    REFERENCE: "trajectory_msgs/msg/MultiDOFJointTrajectory",
    SLIDING: VECTOR3, K1: VECTOR3, K2: VECTOR3, TDE: VECTOR3,
    DISTURBANCE: WRENCH_TYPE,
    DIAGNOSTICS: "diagnostic_msgs/msg/DiagnosticArray",
}
REQUIRED_TOPICS = (ODOM, WRENCH, REFERENCE)
DEFAULT_PRESET = "bag"


class MissingTopicsError(BagError):
    """A bag lacks topics the evaluation needs (exit code 1)."""


@dataclass(kw_only=True)
class BagRun(RunOutcome):
    """One bag turned into a run: its outcome and what the comparison document needs."""

    bag: Path
    preset: str | None
    stamps_ns: np.ndarray
    notes: list[str] = field(default_factory=list)

    def summary(self) -> dict:
        """The run's entry of the comparison document (the schema of ``simulate --json``)."""
        return run_summary(self)


# --- reading a bag ---------------------------------------------------------------------


def _vector(message: object) -> tuple[float, float, float]:
    vector = message.vector
    return (float(vector.x), float(vector.y), float(vector.z))


def _wrench(message: object) -> tuple[float, float, float]:
    wrench = message.wrench
    return (float(wrench.force.x), float(wrench.force.y), float(wrench.torque.z))


def _diagnostic_law(message: object) -> str | None:
    """The ``law`` value of a DiagnosticArray (a controller's status first), or None."""
    found = None
    for status in message.status:
        for pair in status.values:
            if pair.key == "law" and pair.value:
                if "controller" in status.name:
                    return pair.value
                found = found or pair.value
    return found


def _check_topics(bag: BagReader, notes: list[str]) -> dict[str, str]:
    """{our topic name: the bag's} for the usable topics present.

    Raises BagError for a required topic of the wrong type, MissingTopicsError for required
    topics that are absent or empty; an optional topic of the wrong type is left out, with a
    note in ``notes``.
    """
    present: dict[str, str] = {}
    wrong, missing = [], []
    for name, msgtype in TOPIC_TYPES.items():
        summary = bag.find_topic(name)
        if summary is None:
            if name in REQUIRED_TOPICS:
                missing.append(name)
        elif summary.msgtype != msgtype:
            problem = f"{summary.name!r} is {summary.msgtype}, expected {msgtype}"
            if name in REQUIRED_TOPICS:
                wrong.append(problem)
            else:
                notes.append(f"topic {problem}: ignored")
        elif summary.count == 0 and name in REQUIRED_TOPICS:
            missing.append(f"{name} (no messages)")
        else:
            present[name] = summary.name
    if wrong:
        raise BagError(f"{bag.path}: wrong topic type: {'; '.join(wrong)}")
    if missing:
        raise MissingTopicsError(
            f"{bag.path}: missing required topic(s): {', '.join(missing)} (the bag has: "
            f"{', '.join(sorted(bag.topics)) or 'no topics'})")
    return present


def _bag_name(path: Path) -> str:
    return path.stem if path.is_file() else path.resolve().name


def _select_horizon(horizons: list[ReferenceHorizon], firsts: list[int], start: int,
                    stamp_ns: int) -> tuple[ReferenceHorizon | None, int]:
    """The newest horizon starting at or before ``stamp_ns`` that covers it (and the index
    to start the next, later, search from)."""
    index = start
    while index + 1 < len(firsts) and firsts[index + 1] <= stamp_ns:
        index += 1
    for candidate in range(index, -1, -1):
        horizon = horizons[candidate]
        if horizon.first_ns <= stamp_ns <= horizon.last_ns:
            return horizon, index
    return None, index


@dataclass
class _Recorded:
    """The messages of one bag that the series needs, keyed by header stamp [ns]."""

    odometry: dict[int, tuple[object, int]] = field(default_factory=dict)  # (sample, log ns)
    wrenches: dict[int, tuple[float, float, float]] = field(default_factory=dict)
    debug: dict[str, dict[int, tuple[float, float, float]]] = field(
        default_factory=lambda: {SLIDING: {}, K1: {}, K2: {}, TDE: {}, DISTURBANCE: {}})
    horizons: dict[int, ReferenceHorizon] = field(default_factory=dict)  # by first point
    law: str | None = None
    custom_data: dict[str, str] = field(default_factory=dict)


def _collect(path: Path, notes: list[str]) -> _Recorded:
    """One pass over the bag's topics; a repeated stamp keeps its first message."""
    recorded = _Recorded()
    duplicates = bad_references = 0
    with BagReader(path) as bag:
        notes.extend(bag.notes)
        present = _check_topics(bag, notes)
        recorded.custom_data = bag.custom_data
        by_recorded = {topic: name for name, topic in present.items()}
        for item in bag.messages(present.values()):
            name, message = by_recorded[item.topic], item.message
            if name == DIAGNOSTICS:
                recorded.law = _diagnostic_law(message) or recorded.law
                continue
            if name == REFERENCE:
                try:
                    horizon = ReferenceHorizon(reference_points(message))
                except ValueError:
                    bad_references += 1
                    continue
                recorded.horizons[horizon.first_ns] = horizon  # a later one replaces it
                continue
            stamp_ns = ns_from_time(message.header.stamp)
            if name == ODOM:
                if stamp_ns in recorded.odometry:
                    duplicates += 1
                    continue
                recorded.odometry[stamp_ns] = (odometry_sample(message), item.log_time_ns)
            elif name == WRENCH:
                recorded.wrenches.setdefault(stamp_ns, _wrench(message))
            elif name == DISTURBANCE:
                recorded.debug[name].setdefault(stamp_ns, _wrench(message))
            else:
                recorded.debug[name].setdefault(stamp_ns, _vector(message))
    if duplicates:
        notes.append(f"{duplicates} repeated odometry stamps counted once")
    if bad_references:
        notes.append(f"{bad_references} reference messages without pose, velocity and "
                     "acceleration ignored")
    return recorded


def read_bag_run(path: Path | str, preset: str | None = None) -> BagRun:
    """The run recorded in one bag (see the module docstring); raises BagError."""
    path = Path(path)
    notes: list[str] = []
    recorded = _collect(path, notes)
    odometry, wrenches = recorded.odometry, recorded.wrenches
    custom = recorded.custom_data
    preset = preset or custom.get("preset") or custom.get("scenario") or None
    law = recorded.law or _bag_name(path)
    matched = sorted(set(odometry) & set(wrenches))
    if len(odometry) > len(matched):
        notes.append(f"{len(odometry) - len(matched)} odometry samples without a wrench of "
                     "the same stamp left out")
    if not matched:
        raise BagError(f"{path}: no odometry stamp has a wrench with the same stamp "
                       f"({len(odometry)} odometry, {len(wrenches)} wrench messages)")
    firsts = sorted(recorded.horizons)
    horizons = [recorded.horizons[first] for first in firsts]
    columns: dict[str, list] = {key: [] for key in ("stamp", "eta", "eta_dot", "eta_d",
                                                    "eta_d_dot", "u")}
    previous_yaw, search_from, uncovered = None, 0, 0
    for stamp_ns in matched:
        eta, eta_dot = measurement_from_odometry(odometry[stamp_ns][0], previous_yaw)
        horizon, search_from = _select_horizon(horizons, firsts, search_from, stamp_ns)
        reference = None if horizon is None else horizon.sample(stamp_ns, eta[2])
        if reference is None:
            uncovered += 1
            continue
        previous_yaw = eta[2]
        columns["stamp"].append(stamp_ns)
        columns["eta"].append(eta)
        columns["eta_dot"].append(eta_dot)
        columns["eta_d"].append(reference[0])
        columns["eta_d_dot"].append(reference[1])
        columns["u"].append(command_from_body_wrench(eta[2], wrenches[stamp_ns]))
    if uncovered:
        notes.append(f"{uncovered} samples that no recorded reference horizon covers left out")
    if not columns["stamp"]:
        raise BagError(f"{path}: no recorded reference horizon covers any of the "
                       f"{len(matched)} samples")
    stamps = np.array(columns["stamp"], dtype=np.int64)

    def matched_topic(name: str, zeros_if_absent: bool) -> np.ndarray | None:
        values = recorded.debug[name]
        if not values:
            return np.zeros((len(stamps), 3)) if zeros_if_absent else None
        missing = [stamp for stamp in columns["stamp"] if stamp not in values]
        if missing:
            notes.append(f"{len(missing)} samples without {name} (NaN there)")
        nan3 = (np.nan, np.nan, np.nan)
        return np.array([values.get(stamp, nan3) for stamp in columns["stamp"]], dtype=float)

    series = RunSeries(
        t_s=stamps / NANOSECONDS,
        eta=np.array(columns["eta"], dtype=float),
        eta_dot=np.array(columns["eta_dot"], dtype=float),
        eta_d=np.array(columns["eta_d"], dtype=float),
        eta_d_dot=np.array(columns["eta_d_dot"], dtype=float),
        u_earth=np.array(columns["u"], dtype=float),
        sliding_surface=matched_topic(SLIDING, True),
        k1=matched_topic(K1, True), k2=matched_topic(K2, True),
        tde_estimate=matched_topic(TDE, False),
        disturbance_earth=matched_topic(DISTURBANCE, False),
    )
    log_times = [odometry[stamp][1] for stamp in columns["stamp"]]
    run = BagRun(bag=path, law=law, preset=preset, series=series, stamps_ns=stamps,
                 wall_s=(max(log_times) - min(log_times)) / NANOSECONDS, notes=notes)
    _detect_divergence(run, _limits(preset))
    return run


def _limits(preset: str | None) -> DivergenceLimits:
    """The scenario's divergence limits when ``preset`` names a shipped scenario."""
    if preset is not None and preset in scenario_names():
        return load_scenario(preset).limits
    return DivergenceLimits()


def _detect_divergence(run: BagRun, limits: DivergenceLimits) -> None:
    series = run.series
    error = series.tracking_error()
    index = limits.first_violation_index(error, series.eta_dot, series.u_earth)
    if index is None:
        return
    run.diverged_at_s = float(series.t_s[index])
    run.divergence_reason = limits.violation(tuple(error[index]), tuple(series.eta_dot[index]),
                                             tuple(series.u_earth[index]))


# --- the document ----------------------------------------------------------------------


def comparison_document(runs: Sequence[BagRun], preset: str | None = None) -> dict:
    """The comparison document of the bags (the schema of ``simulate --json``)."""
    presets = sorted({run.preset for run in runs if run.preset})
    name = preset or ("+".join(presets) if presets else DEFAULT_PRESET)
    intervals = np.concatenate([np.diff(run.stamps_ns) for run in runs])
    dt_ns = float(np.median(intervals)) if intervals.size else 0.0
    duration_s = max(run.steps * dt_ns for run in runs) / NANOSECONDS
    return {"preset": name, "duration_s": duration_s, "dt_s": dt_ns / NANOSECONDS,
            "runs": [run.summary() for run in runs]}


def evaluate_bags(bags: Sequence[Path | str], preset: str | None = None
                  ) -> tuple[dict, list[BagRun]]:
    """Read every bag; the comparison document and the runs. Raises BagError."""
    if not bags:
        raise BagError("no bag given")
    runs = [read_bag_run(Path(bag), preset) for bag in bags]
    return comparison_document(runs, preset), runs


# --- figures and report ----------------------------------------------------------------


def _run_labels(runs: Sequence[BagRun]) -> list[str]:
    """File-name-safe labels, the law where it is unique, else law plus bag name."""
    counts: dict[str, int] = {}
    for run in runs:
        counts[run.law] = counts.get(run.law, 0) + 1
    labels, used = [], set()
    for run in runs:
        label = run.law if counts[run.law] == 1 else f"{run.law}-{_bag_name(run.bag)}"
        label = re.sub(r"[^A-Za-z0-9_.-]+", "_", label)
        base, suffix = label, 2
        while label in used:
            label, suffix = f"{base}-{suffix}", suffix + 1
        used.add(label)
        labels.append(label)
    return labels


def tde_disturbance_figure(series: RunSeries, title: str, path: Path) -> Path:
    """TDE estimate P~ per axis against the true disturbance U_d where recorded.

    P~ estimates the whole perturbation P of Eq. 4 (U_d plus the model mismatch), so the
    curves need not coincide; [N, N, N m] over t [s].
    """
    figure, axes = plt.subplots(3, 1, figsize=(9, 6), sharex=True)
    labels = ("F_x [N]", "F_y [N]", "tau_psi [N m]")
    for axis, ax in enumerate(axes):
        if series.disturbance_earth is not None:
            ax.plot(series.t_s, series.disturbance_earth[:, axis], "k", lw=1.4,
                    label="true U_d (plant/disturbance)")
        ax.plot(series.t_s, series.tde_estimate[:, axis], "C1--", lw=1, label="TDE estimate")
        ax.set_ylabel(labels[axis])
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[-1].set_xlabel("t [s]")
    figure.suptitle(f"{title}: TDE estimate P~ (of all of P) and the recorded U_d")
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def _figures(run: BagRun, label: str, directory: Path) -> list[Path]:
    """The run's figures (up to its divergence sample): tracking, commands, gains, TDE."""
    series = run.series
    if not run.bounded:
        end = int(np.searchsorted(series.t_s, run.diverged_at_s)) + 1
        series = RunSeries(**{f.name: (None if getattr(series, f.name) is None
                                       else getattr(series, f.name)[:end])
                              for f in fields(series)})
    if len(series) < 2:
        return []
    # run_figures' TDE figure needs the true P, which a bag does not hold: drawn here.
    written = run_figures(replace(series, tde_estimate=None), label, directory)
    if series.tde_estimate is not None:
        written.append(tde_disturbance_figure(series, law_title(run.law),
                                              directory / f"{label}_tde.png"))
    return written


def report_lines(document: dict, runs: Sequence[BagRun], labels: Sequence[str],
                 figures: dict[str, list[Path]], comparison: Path | None,
                 out: Path) -> list[str]:
    """report.md as lines: the runs, Eq. 32 body/earth beside Table 2, the other metrics."""
    summaries = document["runs"]
    titles = [law_title(run.law) if label == run.law else f"{law_title(run.law)} ({label})"
              for run, label in zip(runs, labels, strict=True)]
    lines = ["# Evaluation of recorded runs", "",
             "Generated by `python -m mass_control.evaluate` from the bags alone; every "
             "number comes from the recorded messages (docs/metrics.md).", "",
             f"Preset `{document['preset']}`, dt = {document['dt_s'] * 1e3:g} ms (median "
             f"sample interval), duration {document['duration_s']:g} s.", "",
             "| run | law | bag | samples | recorded over [s] | status |",
             "|---|---|---|---|---|---|"]
    for run, title, summary in zip(runs, titles, summaries, strict=True):
        status = ("bounded" if run.bounded else
                  f"diverged at t = {run.diverged_at_s:.3f} s ({run.divergence_reason})")
        lines.append(f"| {title} | `{run.law}` | `{run.bag}` | {summary['steps']} | "
                     f"{run.wall_s:.3f} | {status} |")
    lines += ["", "## Eq. 32 in the body frame (the frame of Table 2: surge, sway, yaw)", "",
              *effort_table(summaries, "body", titles), "",
              "## Eq. 32 in the earth frame (x, y, psi) against the same Table 2 columns", "",
              *effort_table(summaries, "earth", titles), "", WHY_TABLE_2_DIFFERS, ""]
    if any(run.bounded for run in runs):
        lines += ["## The two parts of Eq. 32 and the other metrics", "",
                  *parts_table(summaries, titles), "",
                  "## Overshoot and settling (bands 0.1 m, 0.01 rad)", "",
                  *response_table(summaries, titles), ""]
    notes = [f"- {title}: {note}" for run, title in zip(runs, titles, strict=True)
             for note in run.notes]
    if notes:
        lines += ["## Notes on the recordings", "", *notes, ""]
    lines += ["## Figures", ""]
    if comparison is not None:
        lines += [f"![all runs]({comparison.relative_to(out)})", ""]
    for title, label in zip(titles, labels, strict=True):
        if figures.get(label):
            lines += [f"### {title}", ""]
            lines += [f"![{path.stem}]({path.relative_to(out)})" for path in figures[label]]
            lines.append("")
    return lines


_IMAGE = re.compile(r"^!\[(?P<alt>[^\]]*)\]\((?P<src>[^)]+)\)$")
_CODE = re.compile(r"`([^`]+)`")
CSS = """body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;
color:#222;line-height:1.45}table{border-collapse:collapse;margin:1em 0;font-size:.9em}
th,td{border:1px solid #ccc;padding:.3em .6em;text-align:left}th{background:#f2f2f2}
code{background:#f4f4f4;padding:0 .2em}img{max-width:100%;display:block;margin:.5em 0}"""


def _inline(text: str) -> str:
    return _CODE.sub(r"<code>\1</code>", html.escape(text, quote=False))


def markdown_to_html(lines: Sequence[str], base: Path, title: str) -> str:
    """The subset of Markdown that :func:`report_lines` writes (headings, tables, lists,
    paragraphs, images) as one HTML page; images are read from ``base`` and embedded."""
    body: list[str] = []
    index = 0
    while index < len(lines):
        line = lines[index]
        if not line.strip():
            index += 1
        elif line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            body.append(f"<h{level}>{_inline(line[level:].strip())}</h{level}>")
            index += 1
        elif line.startswith("|"):
            rows = []
            while index < len(lines) and lines[index].startswith("|"):
                rows.append([cell.strip() for cell in lines[index].strip().strip("|").split("|")])
                index += 1
            header, data = rows[0], [row for row in rows[1:] if not set("".join(row)) <= {"-"}]
            body.append("<table><tr>" + "".join(f"<th>{_inline(c)}</th>" for c in header)
                        + "</tr>" + "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>"
                                                             for c in row) + "</tr>"
                                            for row in data) + "</table>")
        elif match := _IMAGE.match(line.strip()):
            data = base64.b64encode((base / match["src"]).read_bytes()).decode("ascii")
            body.append(f'<img alt="{html.escape(match["alt"])}" '
                        f'src="data:image/png;base64,{data}">')
            index += 1
        elif line.startswith("- "):
            items = []
            while index < len(lines) and lines[index].startswith("- "):
                items.append(f"<li>{_inline(lines[index][2:])}</li>")
                index += 1
            body.append("<ul>" + "".join(items) + "</ul>")
        else:
            paragraph = []
            while (index < len(lines) and lines[index].strip()
                   and not lines[index].startswith(("#", "|", "- ", "!["))):
                paragraph.append(lines[index])
                index += 1
            body.append(f"<p>{_inline(' '.join(paragraph))}</p>")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{html.escape(title)}</title><style>{CSS}</style></head><body>\n"
            + "\n".join(body) + "\n</body></html>\n")


def write_report(document: dict, runs: Sequence[BagRun], out: Path) -> dict[str, Path]:
    """Figures, ``summary.json``, ``report.md`` and ``report.html`` in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    labels = _run_labels(runs)
    figures = {label: _figures(run, label, out) for run, label in zip(runs, labels, strict=True)}
    plotted = {label: run.series for run, label in zip(runs, labels, strict=True)
               if len(run.series) > 1}
    comparison = (comparison_figure(plotted, out / "comparison.png",
                                    f"preset {document['preset']}: tracking errors and paths")
                  if plotted else None)
    lines = report_lines(document, runs, labels, figures, comparison, out)
    markdown = out / "report.md"
    markdown.write_text("\n".join(lines).rstrip() + "\n")
    page = out / "report.html"
    page.write_text(markdown_to_html(lines, out, "Evaluation of recorded runs"))
    summary = out / "summary.json"
    summary.write_text(json.dumps(document, indent=2) + "\n")
    return {"report.md": markdown, "report.html": page, "summary.json": summary}


def evaluate_to_report(bags: Sequence[Path | str], out: Path, preset: str | None = None) -> dict:
    """Evaluate the bags and write the report into ``out``; the comparison document.

    Raises BagError (MissingTopicsError for a missing required topic).
    """
    document, runs = evaluate_bags(bags, preset)
    write_report(document, runs, Path(out))
    return document


# --- command line ----------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="evaluate", description="Metrics of recorded runs from their rosbag2 bags.")
    parser.add_argument("bags", nargs="+", type=Path, metavar="BAG",
                        help="rosbag2 directory or bare .mcap, one run each")
    parser.add_argument("--json", action="store_true",
                        help="print exactly one JSON object instead of the table")
    parser.add_argument("--out", type=Path, default=None,
                        help="directory for figures, summary.json, report.md and report.html")
    parser.add_argument("--preset", default=None,
                        help="preset name for the document (default: from the bag's metadata, "
                             "else 'bag')")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; returns the process exit code."""
    args = _parser().parse_args(argv)
    try:
        document, runs = evaluate_bags(args.bags, args.preset)
        if args.out is not None:
            write_report(document, runs, args.out)
    except MissingTopicsError as error:
        print(f"evaluate: error: {error}", file=sys.stderr)
        return 1
    except BagError as error:
        print(f"evaluate: error: {error}", file=sys.stderr)
        return 2
    for run in runs:
        for note in run.notes:
            print(f"evaluate: note: {run.bag}: {note}", file=sys.stderr)
    if args.json:
        print(json.dumps(document))
    else:
        print(comparison_table(document))
        if args.out is not None:
            print(f"\nreport in {args.out / 'report.md'} and {args.out / 'report.html'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
