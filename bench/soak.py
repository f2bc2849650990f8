"""Soak: a long realtime SIL run with the recorder, its processes' memory sampled.

    python -m bench.soak --duration 900 [--law ast_tde] [--period 5] [--out runs/soak]

Runs ``python -m mass_control.sil --mode realtime`` for one law as a child in a session of
its own, samples every ``--period`` s the resident memory (VmRSS) of each node process of
that session, then reads the plant's summary (samples published, late and missed ticks,
faults), the controller's last ``/diagnostics`` and the bag (odometry kept; the same-step
closure as the recorder saw it: each wrench logged before the next sample). Prints one JSON
object and writes ``<out>/soak_memory.png``: per process the RSS over time and the slope of a
line fitted over the run after its first minute, in MB per 10 minutes (the issue's goal: at
most 1 MB per 10 min, no odometry lost from the bag, no fault). Ctrl-C stops the run, keeps
what it measured.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from mass_control.bag.reader import BagReader
from mass_control.messages.convert import ns_from_time

WARM_UP_S = 60.0


def _session_processes(session_id: int) -> dict[int, str]:
    """{pid: node name} of the processes of ``session_id`` that are mass_control nodes."""
    found = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            if os.getsid(int(entry.name)) != session_id:
                continue
            command = (entry / "cmdline").read_bytes().split(b"\0")
        except (OSError, ProcessLookupError):
            continue
        text = " ".join(part.decode(errors="replace") for part in command)
        match = re.search(r"mass_control[./](?:nodes\.)?(plant|controller|reference|recorder)"
                          r"\b|lib/mass_control/(plant|controller|reference|recorder)\b", text)
        if match:
            found[int(entry.name)] = match.group(1) or match.group(2)
    return found


def _rss_mb(pid: int) -> float | None:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0  # VmRSS is in kB
    except OSError:
        return None
    return None


def _slope_mb_per_10_min(times: list[float], values: list[float]) -> float | None:
    t, v = np.asarray(times), np.asarray(values)
    keep = t >= min(WARM_UP_S, t[-1] / 3.0) if len(t) else t
    if keep.sum() < 3:
        return None
    return float(np.polyfit(t[keep], v[keep], 1)[0] * 600.0)


def _steal_s() -> float | None:
    """CPU time the hypervisor gave to others since boot [s, all cores] (/proc/stat 'steal'):
    a stall no scheduling policy inside this machine can prevent."""
    try:
        fields = Path("/proc/stat").read_text().splitlines()[0].split()
        return int(fields[8]) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return None


def _plant_summary(log: Path) -> dict:
    for line in reversed(log.read_text(errors="replace").splitlines()):
        if "summary {" in line:
            return json.loads(line[line.index("summary ") + len("summary "):])
    return {}


def _from_bag(bag: Path) -> tuple[int, float | None, dict[str, str]]:
    """(odometry messages, same-step closure as the recorder saw it, the controller's last
    diagnostics values) of the bag. The recorder's closure is the share of samples whose
    wrench it logged before the next sample: an outside view of the plant's own count."""
    odometry: dict[int, int] = {}  # stamp -> log time [ns]
    wrenches: dict[int, int] = {}
    values: dict[str, str] = {}
    with BagReader(bag) as reader:
        odom, wrench, diagnostics = (reader.find_topic(name).name
                                     for name in ("odom", "wrench", "diagnostics"))
        for item in reader.messages([odom, wrench, diagnostics]):
            if item.topic == diagnostics:
                for status in item.message.status:
                    if "controller" in status.name:
                        values = {pair.key: pair.value for pair in status.values}
                continue
            stamps = odometry if item.topic == odom else wrenches
            stamps.setdefault(ns_from_time(item.message.header.stamp), item.log_time_ns)
    order = sorted(odometry)
    closed = [wrenches.get(stamp, next_log) < next_log
              for stamp, next_log in zip(order, (odometry[later] for later in order[1:]))]
    return len(odometry), (sum(closed) / len(closed) if closed else None), values


def main() -> int:
    """Run, sample, report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=900.0)
    parser.add_argument("--law", default="ast_tde")
    parser.add_argument("--period", type=float, default=5.0)
    parser.add_argument("--out", type=Path, default=Path("runs") / "soak")
    args = parser.parse_args()
    out = args.out / f"run-{int(time.time())}"
    run = subprocess.Popen([sys.executable, "-m", "mass_control.sil", "--laws", args.law,
                            "--mode", "realtime", "--duration", str(args.duration),
                            "--out", str(out), "--json"], stdout=subprocess.PIPE,
                           stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL,
                           start_new_session=True, text=True)
    samples: dict[str, tuple[list[float], list[float]]] = {}
    steal_before = _steal_s()
    started = time.monotonic()
    try:
        while run.poll() is None:
            now = time.monotonic() - started
            for pid, name in _session_processes(run.pid).items():
                rss = _rss_mb(pid)
                if rss is not None:
                    times, values = samples.setdefault(name, ([], []))
                    times.append(now)
                    values.append(rss)
            time.sleep(args.period)
    except KeyboardInterrupt:
        os.killpg(run.pid, signal.SIGINT)
    document_text, _ = run.communicate(timeout=120)
    steal_after = _steal_s()
    plant = _plant_summary(out / "logs" / args.law / "plant.log") \
        if (out / "logs" / args.law / "plant.log").is_file() else {}
    odometry_in_bag, recorder_closure, controller = _from_bag(out / args.law) \
        if (out / args.law).is_dir() else (0, None, {})
    published = plant.get("samples", 0) + plant.get("sensor_lost", 0)
    report = {
        "duration_s": args.duration, "law": args.law, "sil_exit": run.returncode,
        "memory_mb_per_10_min": {name: _slope_mb_per_10_min(*series)
                                 for name, series in samples.items()},
        "rss_mb_last": {name: series[1][-1] for name, series in samples.items()},
        "odometry_published": plant.get("samples"), "odometry_in_bag": odometry_in_bag,
        "odometry_lost_from_bag": None if not plant else published - odometry_in_bag,
        "plant_late_ticks": plant.get("late"), "plant_missed_ticks": plant.get("missed"),
        "plant_period_error_us": plant.get("period_error_us"),
        "same_step_fraction": plant.get("same_step_fraction"),
        "same_step_fraction_at_recorder": recorder_closure,
        "plant_faults": {key: plant.get(key) for key in ("lockstep_timeouts", "bad_messages",
                                                         "wrench_timeouts",
                                                         "non_finite_wrenches")},
        "controller_faults": {key: value for key, value in controller.items()
                              if key.startswith("fault_")},
        "applied_corrections": controller.get("applied_corrections"),
        "steal_s": None if steal_before is None or steal_after is None
        else steal_after - steal_before,
        "run_document": json.loads(document_text) if document_text.strip() else None,
    }
    _figure(samples, out / "soak_memory.png", report["memory_mb_per_10_min"])
    print(json.dumps(report))
    return 0


def _figure(samples: dict, path: Path, slopes: dict) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    path.parent.mkdir(parents=True, exist_ok=True)
    figure, axis = plt.subplots(figsize=(8, 4))
    for name, (times, values) in sorted(samples.items()):
        slope = slopes.get(name)
        label = name if slope is None else f"{name} ({slope:+.2f} MB / 10 min)"
        axis.plot(np.asarray(times) / 60.0, values, label=label)
    axis.set_xlabel("time [min]")
    axis.set_ylabel("resident memory [MB]")
    axis.legend()
    axis.grid(True, alpha=0.3)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


if __name__ == "__main__":
    sys.exit(main())
