"""The control loop with and without a Foxglove viewer attached: realtime runs over DDS.

    python -m bench.foxglove_viewer [--duration 20] [--law ast_tde] [--pairs 1]

Runs plant (realtime, 1 kHz), reference and controller as node processes ``--pairs`` times
each way, alternating: without a viewer, and with the viz node, the Foxglove server and a
client (bench/foxglove_client.py) subscribed to every channel for the whole run (what
``sil --foxglove`` adds, without the recorder). Prints a markdown table for
docs/visualization.md: per run the plant's same-step closure (the share of samples whose
wrench was applied in their own 1 ms step), its period error p99 and missed ticks (its
summary line), and what the client received per second on ``/odom`` and in total. Every
process is stopped by pid at the end (SIGINT, then SIGKILL); every wait is bounded.
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import sys
import tempfile
import threading
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from bench.foxglove_client import FoxgloveClient
from mass_control.ros.processes import NodeGroup

START_MARGIN_S = 40.0  # wall seconds from launch to the run's first step


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _plant_summary(log_dir: Path) -> dict[str, Any]:
    for line in (log_dir / "plant.log").read_text().splitlines():
        if "summary {" in line:
            return json.loads(line.split("summary ", 1)[1])
    raise RuntimeError(f"no plant summary in {log_dir}/plant.log")


def _cpu_s(pid: int) -> float:
    """User + system CPU time [s] of a running process so far (/proc/<pid>/stat)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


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


def run(law: str, duration: float, viewer: bool, index: int) -> dict[str, Any]:
    """One realtime run of plant, reference and controller (and, with ``viewer``, the viz
    node, the Foxglove server and a client); the plant's figures and the client's.

    Every node is started at once and the run begins at a wall time ``START_MARGIN_S`` ahead
    (plant and reference ``start_time``): under load the nodes' start-up takes tens of
    seconds, and a start time already passed would leave the reference behind the odometry.
    """
    domain = 10 + (os.getpid() * 7 + index * 13) % 90
    log_dir = Path(tempfile.mkdtemp(prefix="bench-foxglove-"))
    group = NodeGroup(domain, log_dir)
    start_wall = round(time.time() + START_MARGIN_S, 3)
    start = ["-p", f"start_time:={start_wall}"]
    client: dict[str, Any] = {}
    done = threading.Event()
    watcher = None
    try:
        group.start("controller", "controller", "-p", f"law:={law}", "-p", "autostart:=true")
        group.start("reference", "reference", *start)
        if viewer:
            port = _free_port()
            group.start("viz", "viz")
            group.start("foxglove", "foxglove", "-p", f"port:={port}")
            watcher = threading.Thread(target=_watch, args=(port, done, client), daemon=True)
            watcher.start()
        plant = group.start("plant", "plant", "-p", "mode:=realtime", "-p",
                            f"duration:={duration}", "-p",
                            f"wait_for_subscribers:={2 if viewer else 1}", *start)
        time.sleep(max(0.0, start_wall - time.time()))  # CPU from the run's first step on
        started = time.monotonic()
        cpu_before = {label: _cpu_s(process.pid) for label, process in group.processes.items()
                      if label != "plant"}
        plant.wait(timeout=START_MARGIN_S + duration + 60.0)
        wall = time.monotonic() - started
        cpu = {label: 100.0 * (_cpu_s(group.processes[label].pid) - before) / wall
               for label, before in cpu_before.items()}
    finally:
        done.set()
        if watcher is not None:
            watcher.join(timeout=30)
        group.stop_all()
    plant_summary = _plant_summary(log_dir)
    return {"viewer": viewer, "same_step": plant_summary["same_step_fraction"],
            "p99_us": plant_summary["period_error_us"]["p99"],
            "missed": plant_summary["missed"], "cpu": cpu, **client}


def main(argv: list[str] | None = None) -> int:
    """Alternate runs without and with a viewer; print the table."""
    parser = argparse.ArgumentParser(prog="foxglove_viewer", description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--law", default="ast_tde")
    parser.add_argument("--pairs", type=int, default=1)
    args = parser.parse_args(argv)
    load = os.getloadavg()[0]
    rows = [run(args.law, args.duration, viewer, 2 * pair + viewer)
            for pair in range(args.pairs) for viewer in (False, True)]
    print(f"{datetime.now(UTC):%Y-%m-%d}, {args.law}, realtime 1 kHz, {args.duration:g} s, "
          f"load average before {load:.1f}\n")
    print("| viewer | same-step closure | period error p99 [us] | missed ticks | "
          "CPU controller / viz / foxglove [% of a core] | /odom at the client [msg/s] | "
          "channels, messages received |")
    print("|---|---|---|---|---|---|---|")
    for row in rows:
        cpu = row["cpu"]
        client = (f"{row['odom_per_s']:.1f} | {row['channels']}, {row['total']}"
                  if row["viewer"] else "- | -")
        print(f"| {'Foxglove client, every channel' if row['viewer'] else 'none'} | "
              f"{100 * row['same_step']:.1f} % | {row['p99_us']:.1f} | {row['missed']} | "
              f"{cpu['controller']:.0f} / {cpu.get('viz', 0.0):.0f} / "
              f"{cpu.get('foxglove', 0.0):.0f} | {client} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
