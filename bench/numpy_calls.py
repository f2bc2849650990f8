"""What one numpy call costs at the batch core's sizes: microseconds per call and
nanoseconds per element of an add, a product, abs, sin, and a chain of the model's products
allocated fresh or computed in place (docs/performance.md, "Batch core").

    python -m bench.numpy_calls [--sizes 1,1024,4096,16384]
"""

from __future__ import annotations

import argparse
import timeit
from collections.abc import Callable

import numpy as np


def _per_call_us(call: Callable[[], object], number: int) -> float:
    """Best of 5 repeats of ``number`` calls, in microseconds per call."""
    return min(timeit.repeat(call, number=number, repeat=5)) / number * 1e6


def _calls(n: int) -> dict[str, Callable[[], object]]:
    rng = np.random.default_rng(0)
    a, b, c, u, v, r = (rng.random(n) + 0.5 for _ in range(6))

    def chain() -> np.ndarray:  # bx = m11 r v + d11 u, as the model writes it
        return a * r * v + b * u + c * r * u - a * v

    def chain_in_place() -> np.ndarray:
        t = a * r
        t *= v
        w = b * u
        t += w
        w = c * r
        w *= u
        t += w
        w = a * v
        t -= w
        return t

    return {"add": lambda: a + b, "multiply": lambda: a * b, "abs": lambda: np.abs(a),
            "sin": lambda: np.sin(a), "chain of 7": chain, "chain of 7 in place": chain_in_place}


def main(argv: list[str] | None = None) -> int:
    """Print one line per operation and size."""
    parser = argparse.ArgumentParser(prog="python -m bench.numpy_calls")
    parser.add_argument("--sizes", default="1,1024,4096,16384")
    sizes = [int(item) for item in parser.parse_args(argv).sizes.split(",")]
    print("operation | N | us per call | ns per element")
    for n in sizes:
        for name, call in _calls(n).items():
            us = _per_call_us(call, max(200, 2_000_000 // (n * 50)))
            print(f"{name} | {n} | {us:.2f} | {us * 1e3 / n:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
