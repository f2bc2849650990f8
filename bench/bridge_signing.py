"""What signing costs per datagram: encode and decode of a STATE, protocol v1 against v2.

    python -m bench.bridge_signing [--count 20000]

Prints microseconds per encode and per decode (median of 5 rounds of ``--count`` each) for
an unsigned (v1) and a signed (v2) STATE, and per refused forgery (v2: crc32 right, MAC
wrong: what a flood of forgeries costs a receiver).
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

from mass_control.bridge.protocol import DatagramError, State, decode, encode_state
from mass_control.bridge.signing import Key, KeyRing, Signer

STATE = State(12.5, -3.25, -2.9, 1.5, -0.25, 0.0625)
ROUNDS = 5


def microseconds_per_call(call: Callable[[], object], count: int) -> float:
    """Median over ROUNDS of the mean time of ``count`` calls [us]."""
    rounds = []
    for _ in range(ROUNDS):
        start = time.perf_counter()
        for _ in range(count):
            call()
        rounds.append((time.perf_counter() - start) / count * 1e6)
    return statistics.median(rounds)


def refuse(datagram: bytes, keys: KeyRing) -> None:
    """Decode a datagram that must be refused."""
    try:
        decode(datagram, keys)
    except DatagramError:
        return
    raise AssertionError("a forgery was accepted")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=20_000)
    count = parser.parse_args().count
    key = Key(1, bytes(range(32)))
    keys, signer = KeyRing((key,)), Signer(key)
    unsigned = encode_state(1, 2, STATE)
    signed = encode_state(1, 2, STATE, 0, signer)
    forged = encode_state(1, 2, STATE, 0, Signer(Key(1, bytes(32))))
    rows = [
        ("v1 encode", microseconds_per_call(lambda: encode_state(1, 2, STATE), count)),
        ("v2 encode", microseconds_per_call(lambda: encode_state(1, 2, STATE, 0, signer),
                                            count)),
        ("v1 decode", microseconds_per_call(lambda: decode(unsigned), count)),
        ("v2 decode", microseconds_per_call(lambda: decode(signed, keys), count)),
        ("v2 forged, refused", microseconds_per_call(lambda: refuse(forged, keys), count)),
    ]
    for name, us in rows:
        print(f"{name:20s} {us:7.2f} us")


if __name__ == "__main__":
    main()
