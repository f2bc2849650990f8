"""What a viewer shows of a recorded run, drawn from the bag's viz topics with matplotlib.

    python -m bench.viz_figure runs/viz/ast_tde --out docs/figures/viz_markers.png [--every 10]

Reads ``/viz/markers``, ``/viz/track`` and ``/viz/reference_path`` (the viz node's output,
recorded by ``sil --foxglove``) and draws them north up, east to the right, as the 3D panel
of config/foxglove/mass_control.json shows them from above: the last reference path and
track, the hull outline and its arrows every ``--every`` seconds of stamp time (and the
last), each arrow in its marker's colour.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib.pyplot as plt

from mass_control.bag.reader import BagError, read_messages
from mass_control.messages.convert import ns_from_time
from mass_sim.timing import NANOSECONDS

TOPICS = ["/viz/markers", "/viz/track", "/viz/reference_path"]


def main(argv: list[str] | None = None) -> int:
    """Draw the figure; exit 2 with one line if the bag has no viz topics."""
    parser = argparse.ArgumentParser(prog="viz_figure", description=__doc__.splitlines()[0])
    parser.add_argument("bag", type=Path)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--every", type=float, default=10.0, help="seconds between hulls")
    args = parser.parse_args(argv)
    latest: dict[str, object] = {}
    snapshots = []
    next_ns = 0
    try:
        for topic, _, _, message in read_messages(args.bag, TOPICS):
            latest[topic] = message
            if topic == "/viz/markers" and message.markers:
                stamp_ns = ns_from_time(message.markers[0].header.stamp)
                if stamp_ns >= next_ns:
                    snapshots.append(message)
                    next_ns = stamp_ns + round(args.every * NANOSECONDS)
    except BagError as error:
        print(f"viz_figure: error: {error}", file=sys.stderr)
        return 2
    if "/viz/markers" not in latest:
        print(f"viz_figure: error: {args.bag} has no /viz/markers (record a run with "
              "sil --foxglove)", file=sys.stderr)
        return 2
    snapshots.append(latest["/viz/markers"])
    figure, axes = plt.subplots(figsize=(7, 7))
    for topic, style, label in (("/viz/reference_path", "--", "reference path"),
                                ("/viz/track", "-", "track")):
        if topic in latest:  # NED (x north, y east) drawn as east right, north up
            poses = latest[topic].poses
            axes.plot([p.pose.position.y for p in poses], [p.pose.position.x for p in poses],
                      style, color="tab:green" if "reference" in topic else "tab:blue",
                      linewidth=1.0, label=label)
    for array in snapshots:
        for marker in array.markers:
            ys = [p.x for p in marker.points]
            xs = [p.y for p in marker.points]
            color = (marker.color.r, marker.color.g, marker.color.b)
            if marker.ns == "hull":
                axes.fill(xs, ys, color=color, alpha=0.6)
            elif len(xs) == 2:
                axes.annotate("", xy=(xs[1], ys[1]), xytext=(xs[0], ys[0]),
                              arrowprops={"arrowstyle": "->", "color": color, "lw": 1.2})
    for marker in snapshots[-1].markers:  # a legend entry per arrow, in its colour
        if marker.ns != "hull":
            axes.plot([], [], color=(marker.color.r, marker.color.g, marker.color.b),
                      label=f"arrow: {marker.ns}")
    last = ns_from_time(snapshots[-1].markers[0].header.stamp) / NANOSECONDS
    axes.set_title(f"{args.bag.name}: viz topics from the bag, t = 0..{last:.0f} s, "
                   f"hull every {args.every:g} s")
    axes.set_xlabel("east y [m]")
    axes.set_ylabel("north x [m]")
    axes.set_aspect("equal")
    axes.grid(True, linewidth=0.3)
    axes.legend(loc="lower right", fontsize=8)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(args.out, dpi=110, bbox_inches="tight")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
