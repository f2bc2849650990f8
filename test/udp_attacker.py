"""A man in the middle of the vessel link, for test_vessel_bridge's attacker test.

``PYTHONPATH=. python test/udp_attacker.py --vessel-side PORT --bridge-side PORT --vessel HOST:PORT
--bridge HOST:PORT --key-id N [--attack-from S --attack-until S] [--rate HZ] [--seed N]``

The vessel sends to ``--vessel-side``, the bridge to ``--bridge-side``; every datagram is
forwarded to the other end from the other socket, so each end sees the attacker as its peer
(the strongest position on the network: no source check can stop it). Between
``--attack-from`` and ``--attack-until`` [s after the vessel's first datagram] it also
sends to each end, at ``--rate`` per kind and direction: forgeries (the real key id, a
guessed key), unsigned (v1) and unknown-key datagrams, replays (genuine datagrams seen at
least 0.1 s earlier) and genuine datagrams with one bit flipped after the header. It holds
no key. On SIGINT or SIGTERM it prints one JSON line: what it forwarded and sent, per
direction and reason.
"""

from __future__ import annotations

import argparse
import bisect
import json
import random
import select
import signal
import socket
import sys
import time
from collections.abc import Callable

from mass_control.bridge.protocol import (
    SIGNED_HEADER_BYTES,
    Command,
    Kind,
    State,
    encode_command,
    encode_state,
)
from mass_control.bridge.signing import Key, Signer

FORGED_STATE = State(4321.0, -4321.0, 1.0, 9.0, 9.0, 1.0)
FORGED_COMMAND = Command(4321.0, -4321.0, 432.1)
ATTACKS = ("forged", "unsigned", "unknown_key", "replayed", "bit_flipped")
REPLAY_AGE_NS = 100_000_000
KEPT = 500  # genuine datagrams kept for replay, per direction


def _address(text: str) -> tuple[str, int]:
    host, _, port = text.rpartition(":")
    return host, int(port)


class Direction:
    """One way through the attacker: what it received on ``inbound`` goes to ``target``
    from ``outbound``."""

    def __init__(self, inbound: socket.socket, outbound: socket.socket,
                 target: tuple[str, int], forge: Callable[[Signer | None], bytes]) -> None:
        self.inbound, self.outbound, self.target, self.forge = inbound, outbound, target, forge
        self.arrivals: list[int] = []  # monotonic ns of each genuine datagram in ``seen``
        self.seen: list[bytes] = []
        self.counts = {"forwarded": 0, "forwarded_states": 0, "forwarded_commands": 0,
                       **dict.fromkeys(ATTACKS, 0)}

    def forward(self) -> None:
        data = self.inbound.recv(4096)
        self.outbound.sendto(data, self.target)
        self.counts["forwarded"] += 1
        if len(data) > 5 and data[5] == Kind.STATE:
            self.counts["forwarded_states"] += 1
        elif len(data) > 5 and data[5] == Kind.COMMAND:
            self.counts["forwarded_commands"] += 1
        self.arrivals.append(time.monotonic_ns())
        self.seen.append(data)
        if len(self.seen) > 2 * KEPT:
            del self.arrivals[:-KEPT], self.seen[:-KEPT]

    def attack(self, reason: str, datagram: bytes | None) -> None:
        if datagram is None:
            return
        self.outbound.sendto(datagram, self.target)
        self.counts[reason] += 1

    def old_genuine(self, rng: random.Random) -> bytes | None:
        """A genuine datagram forwarded at least REPLAY_AGE_NS ago (cheap: the attacker must
        not delay what it forwards, or the comparison with a plain run measures that)."""
        old = bisect.bisect_right(self.arrivals, time.monotonic_ns() - REPLAY_AGE_NS)
        return self.seen[rng.randrange(old)] if old else None


def _flip(datagram: bytes | None, rng: random.Random) -> bytes | None:
    """One bit flipped after the signed header (so not magic, version or kind)."""
    if datagram is None:
        return None
    flipped = bytearray(datagram)
    bit = rng.randrange(8 * SIGNED_HEADER_BYTES, 8 * len(flipped))
    flipped[bit // 8] ^= 1 << (bit % 8)
    return bytes(flipped)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--vessel-side", type=int, required=True)
    parser.add_argument("--bridge-side", type=int, required=True)
    parser.add_argument("--vessel", type=_address, required=True)
    parser.add_argument("--bridge", type=_address, required=True)
    parser.add_argument("--key-id", type=int, required=True)
    parser.add_argument("--attack-from", type=float, default=0.0)
    parser.add_argument("--attack-until", type=float, default=0.0)
    parser.add_argument("--rate", type=float, default=20.0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    stopping = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stopping.append(True))
    rng = random.Random(args.seed)
    guessed = Key(args.key_id, rng.randbytes(32))
    forger, stranger = Signer(guessed), Signer(Key((args.key_id + 1) % 256, rng.randbytes(32)))
    vessel_side = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    vessel_side.bind(("127.0.0.1", args.vessel_side))
    bridge_side = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    bridge_side.bind(("127.0.0.1", args.bridge_side))
    to_bridge = Direction(vessel_side, bridge_side, args.bridge, lambda signer: encode_state(
        rng.randrange(2**32), 0, FORGED_STATE, 0, signer))
    to_vessel = Direction(bridge_side, vessel_side, args.vessel, lambda signer: encode_command(
        rng.randrange(2**32), 0, FORGED_COMMAND, 0, signer))
    print("attacker: ready", flush=True)
    start = next_attack = None  # from the vessel's first datagram on
    while not stopping:
        try:
            ready, _, _ = select.select([vessel_side, bridge_side], [], [], 0.002)
        except InterruptedError:
            continue
        for sock in ready:
            (to_bridge if sock is vessel_side else to_vessel).forward()
        now = time.monotonic()
        if start is None and vessel_side in ready:
            start = now
            next_attack = start + args.attack_from
        if start is not None and next_attack <= now < start + args.attack_until:
            next_attack += 1.0 / args.rate
            for direction in (to_bridge, to_vessel):
                direction.attack("forged", direction.forge(forger))
                direction.attack("unsigned", direction.forge(None))
                direction.attack("unknown_key", direction.forge(stranger))
                direction.attack("replayed", direction.old_genuine(rng))
                direction.attack("bit_flipped", _flip(direction.old_genuine(rng), rng))
    print(json.dumps({"to_bridge": to_bridge.counts, "to_vessel": to_vessel.counts}),
          flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
