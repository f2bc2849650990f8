"""Realtime SIL against the offline run of the same scenario, per law: issue 12's bounds.

    python -m bench.realtime_agreement [--duration 30] [--laws cst,st_tde,ast_tde]

Runs ``python -m mass_control.sil --mode realtime`` for the laws (one after the other, the
recorder on, as a user runs it), and ``simulate_law`` of the ``paper`` scenario for the same
duration, and prints per law and axis the relative difference of Eq. 32 effort (bound 1 %),
RMS tracking error after 10 s (10 %) and max |U| (2 %), with the plant's same-step closure.
A timing figure, so a benchmark: the late answers (1 - closure) are what makes the two runs
differ, and they depend on the machine's load. ``test/test_sil_equivalence.py`` asserts the
bounds for CST.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

from mass_control.analysis.summary import run_summary
from mass_control.bag.reader import read_messages
from mass_control.scenario import load_scenario
from mass_control.simulate import simulate_law

BOUNDS = {"effort_eq32": 0.01, "rms_error_after_10s": 0.10, "max_abs_u": 0.02}


def _closure(bag: Path) -> float | None:
    """The plant's last same-step fraction in the bag's /diagnostics."""
    fraction = None
    for item in read_messages(bag, ["/diagnostics"]):
        for status in item.message.status:
            if status.name == "mass_control: plant":
                values = {pair.key: pair.value for pair in status.values}
                fraction = float(values.get("same_step_fraction", "nan"))
    return fraction


def main() -> int:
    """Run, compare, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0)
    parser.add_argument("--laws", default="cst,st_tde,ast_tde")
    args = parser.parse_args()
    laws = args.laws.split(",")
    with tempfile.TemporaryDirectory() as directory:
        out = Path(directory) / "run"
        result = subprocess.run([sys.executable, "-m", "mass_control.sil", "--laws", args.laws,
                                 "--mode", "realtime", "--duration", str(args.duration),
                                 "--out", str(out), "--json"], capture_output=True, text=True,
                                check=False, stdin=subprocess.DEVNULL)
        if result.returncode != 0:
            print(f"sil failed ({result.returncode}): {result.stderr[-2000:]}", file=sys.stderr)
            return 1
        runs = {run["law"]: run for run in json.loads(result.stdout)["runs"]}
        closures = {law: _closure(out / law) for law in laws}
    print(f"realtime sil {args.duration:g} s against simulate, relative differences "
          f"(bounds: {', '.join(f'{k} {v:.0%}' for k, v in BOUNDS.items())})")
    print("| law | closure | " + " | ".join(f"{key} x / y / psi" for key in BOUNDS) + " |")
    print("| --- | --- |" + " --- |" * len(BOUNDS))
    for law in laws:
        offline = run_summary(simulate_law(load_scenario("paper"), law,
                                           duration_s=args.duration))
        cells = []
        for key, bound in BOUNDS.items():
            differences = [runs[law][key][axis] / offline[key][axis] - 1.0
                           for axis in ("x", "y", "psi")]
            flag = "" if all(abs(d) <= bound for d in differences) else " (over)"
            cells.append(" / ".join(f"{d:+.2%}" for d in differences) + flag)
        closure = closures[law]
        print(f"| {law} | {'-' if closure is None else f'{closure:.2%}'} | "
              + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
