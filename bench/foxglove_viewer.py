"""The control loop with and without a Foxglove viewer attached: realtime ``sil`` runs.

    python -m bench.foxglove_viewer [--duration 20] [--law ast_tde] [--pairs 1]

Runs ``sil --mode realtime`` ``--pairs`` times each way, alternating: without a viewer, and
with ``--foxglove`` and a client (bench/foxglove_client.py) subscribed to every channel for
the whole run. Prints a markdown table for docs/visualization.md: per run the plant's
same-step closure (the share of samples whose wrench was applied in their own 1 ms step),
its period error p99 and missed ticks (its summary line), and what the client received per
second on ``/odom`` and in total. Every process runs under sil's own deadlines; the client's
waits are bounded.
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import subprocess
import sys
import tempfile
import threading
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from bench.foxglove_client import FoxgloveClient

REPO = Path(__file__).resolve().parents[1]


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _plant_summary(out: Path, law: str) -> dict[str, Any]:
    for line in (out / "logs" / law / "plant.log").read_text().splitlines():
        if "summary {" in line:
            return json.loads(line.split("summary ", 1)[1])
    raise RuntimeError(f"no plant summary in {out}/logs/{law}/plant.log")


def _watch(port: int, until: threading.Event, result: dict[str, Any]) -> None:
    """Subscribe to every channel once advertised; count what arrives until the run ends."""
    client = FoxgloveClient(port, timeout_s=120.0)
    subscribed: dict[str, int] = {}
    started = None
    while not until.is_set() and not client.closed:
        client.pump(0.2)
        for topic in client.topics() - set(subscribed):
            subscribed[topic] = client.subscribe(topic)
        if started is None and client.received.get(subscribed.get("/odom", -1)):
            started = time.monotonic()
    elapsed = time.monotonic() - started if started else float("nan")
    counts = {topic: len(client.received.get(sid, [])) for topic, sid in subscribed.items()}
    client.close()
    result.update(odom_per_s=counts.get("/odom", 0) / elapsed, total=sum(counts.values()),
                  channels=len(subscribed), seconds=elapsed)


def run(law: str, duration: float, viewer: bool) -> dict[str, Any]:
    """One realtime sil run; the plant's figures and, with ``viewer``, the client's."""
    out = Path(tempfile.mkdtemp(prefix="bench-foxglove-")) / "run"
    port = _free_port()
    command = [sys.executable, "-m", "mass_control.sil", "--laws", law, "--mode", "realtime",
               "--duration", str(duration), "--out", str(out), "--json"]
    client: dict[str, Any] = {}
    done = threading.Event()
    watcher = None
    if viewer:
        command += ["--foxglove", str(port)]
        watcher = threading.Thread(target=_watch, args=(port, done, client), daemon=True)
        watcher.start()
    result = subprocess.run(command, cwd=REPO, capture_output=True, text=True,
                            timeout=duration + 300, stdin=subprocess.DEVNULL, check=False,
                            env={**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"})
    done.set()
    if watcher is not None:
        watcher.join(timeout=30)
    if result.returncode != 0:
        raise RuntimeError(f"sil failed ({result.returncode}): {result.stderr[-2000:]}")
    plant = _plant_summary(out, law)
    return {"viewer": viewer, "same_step": plant["same_step_fraction"],
            "p99_us": plant.get("period_error_us", {}).get("p99"), "missed": plant["missed"],
            **client}


def main(argv: list[str] | None = None) -> int:
    """Alternate runs without and with a viewer; print the table."""
    parser = argparse.ArgumentParser(prog="foxglove_viewer", description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--law", default="ast_tde")
    parser.add_argument("--pairs", type=int, default=1)
    args = parser.parse_args(argv)
    load = os.getloadavg()[0]
    rows = [run(args.law, args.duration, viewer) for _ in range(args.pairs)
            for viewer in (False, True)]
    print(f"{datetime.now(UTC):%Y-%m-%d}, {args.law}, realtime {args.duration:g} s, "
          f"load average before {load:.1f}\n")
    print("| viewer | same-step closure | period error p99 [us] | missed ticks | "
          "/odom at the client [msg/s] | channels, messages received |")
    print("|---|---|---|---|---|---|")
    for row in rows:
        client = (f"{row['odom_per_s']:.1f} | {row['channels']}, {row['total']}"
                  if row["viewer"] else "- | -")
        print(f"| {'Foxglove client, every channel' if row['viewer'] else 'none'} | "
              f"{100 * row['same_step']:.1f} % | {row['p99_us']:.0f} | {row['missed']} | "
              f"{client} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
