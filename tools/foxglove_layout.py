"""Write the Foxglove layout of a run, ``config/foxglove/mass_control.json``.

    .venv/bin/python -m tools.foxglove_layout [--out config/foxglove/mass_control.json]

Built with the Foxglove SDK's layout classes (``foxglove.layouts``), so its structure is the
SDK's. Left: a 3D panel in the ENU frame ``map`` seen from above (the viz node's hull,
arrows, track and reference path). Right, top to bottom: the tracking errors, the commanded
wrench, the AST-TDE gains k1 and k2, the sliding surface, and the diagnostics. Every plot
takes its time from the header stamps (simulated time in lockstep). The topics it names are
checked against a recorded run and the live server (test/test_foxglove_live.py).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import foxglove.layouts as fl

DEFAULT_OUT = Path("config") / "foxglove" / "mass_control.json"
DISPLAY_FRAME = "map"
VIEW_DISTANCE_M = 70.0  # the paper's circle has a radius of 20 m


def _plot(title: str, series: list[tuple[str, str]]) -> fl.PlotPanel:
    """A plot of (label, message path) series against their header stamps."""
    return fl.PlotPanel(title=title, config=fl.PlotConfig(
        paths=[fl.PlotSeries(value=path, label=label, timestamp_method="headerStamp")
               for label, path in series],
        show_legend=True, is_synced=True))


def _xyz(topic: str, field: str, labels: tuple[str, str, str]) -> list[tuple[str, str]]:
    return [(label, f"{topic}.{field}.{axis}") for label, axis in zip(labels, "xyz")]


def layout() -> fl.Layout:
    """The layout: 3D view beside a column of plots and the diagnostics."""
    three_d = fl.ThreeDeePanel(title="ship (north up)", config=fl.ThreeDeeConfig(
        follow_tf=DISPLAY_FRAME,
        camera_state=fl.ThreeDeeCameraState(perspective=False, phi=0.0, distance=VIEW_DISTANCE_M,
                                            target=(0.0, 0.0, 0.0)),
        topics={"/viz/markers": fl.BaseRendererRosMarkerTopicSettings(visible=True),
                "/viz/track": fl.BaseRendererPosesTopicSettings(
                    visible=True, type="line", line_width=0.1, gradient=("#1f4fe6", "#1f4fe6")),
                "/viz/reference_path": fl.BaseRendererPosesTopicSettings(
                    visible=True, type="line", line_width=0.05,
                    gradient=("#2ca02c", "#2ca02c"))}))
    wrench = [("X [N]", "/wrench.wrench.force.x"), ("Y [N]", "/wrench.wrench.force.y"),
              ("N [N m]", "/wrench.wrench.torque.z")]
    gains = (_xyz("/controller/gains/k1", "vector", ("k1 x", "k1 y", "k1 psi"))
             + _xyz("/controller/gains/k2", "vector", ("k2 x", "k2 y", "k2 psi")))
    column = [
        _plot("tracking error e_x, e_y [m], e_psi [rad]",
              _xyz("/viz/tracking_error", "vector", ("e_x", "e_y", "e_psi"))),
        _plot("commanded wrench (body frame)", wrench),
        _plot("AST-TDE gains k1, k2", gains),
        _plot("sliding surface s", _xyz("/controller/sliding_surface", "vector",
                                        ("s_x", "s_y", "s_psi"))),
        fl.DiagnosticsSummaryPanel(title="diagnostics", config=fl.DiagnosticsSummaryConfig(
            topic_to_render="/diagnostics")),
    ]
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=3, content=three_d),
        fl.SplitItem(proportion=2, content=fl.SplitContainer(
            direction="column", items=[fl.SplitItem(proportion=1, content=panel)
                                       for panel in column])),
    ]))


def main(argv: list[str] | None = None) -> int:
    """Write the layout as JSON."""
    parser = argparse.ArgumentParser(prog="foxglove_layout", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = parser.parse_args(argv)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(layout().to_json() + "\n", encoding="utf-8")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
