"""The batch core against the scalar loop over a whole run: the largest relative difference
of any metric, per law (docs/campaigns.md, "The engines").

    python -m bench.batch_vs_scalar [--preset paper] [--duration 100]

One batch holds the three laws in the same scenario (one column each); each is compared
with ``simulate_law`` of that law.
"""

from __future__ import annotations

import argparse

from mass_control.analysis.summary import run_summary
from mass_control.batch.closed_loop import run_batch
from mass_control.laws import LAW_NAMES
from mass_control.scenario import load_scenario
from mass_control.simulate import simulate_law


def main(argv: list[str] | None = None) -> int:
    """Print one line per law."""
    parser = argparse.ArgumentParser(prog="python -m bench.batch_vs_scalar")
    parser.add_argument("--preset", default="paper")
    parser.add_argument("--duration", type=float, default=100.0)
    args = parser.parse_args(argv)
    scenario = load_scenario(args.preset)
    runs = run_batch([scenario] * len(LAW_NAMES), list(LAW_NAMES), args.duration)
    for law, batched in zip(LAW_NAMES, runs, strict=True):
        expected = run_summary(simulate_law(scenario, law, duration_s=args.duration))
        worst = max((abs(value[axis] - batched.summary[key][axis]) / abs(value[axis])
                     for key, value in expected.items() if isinstance(value, dict)
                     for axis in value if value[axis]), default=0.0)
        print(f"{law}: bounded {batched.summary['bounded']} (scalar {expected['bounded']}), "
              f"largest relative difference of a metric {worst:.3g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
