"""Key files of the signed vessel link, and ``python -m mass_control.bridge.keys new PATH``.

A key file is text: one key per line, ``KEY_ID HEX64`` (key id 0..255 in decimal, then the
32-byte key as 64 hex digits); blank lines and lines starting with ``#`` are ignored. One or
two keys (two during a rotation): the first signs, either is accepted. The file must be a
regular file that neither group nor others may read, write or execute (mode 0600 or 0400),
as ssh requires of a private key; anything else is refused with one line that says why.
"""

from __future__ import annotations

import argparse
import os
import secrets
import stat
import sys
from pathlib import Path

from mass_control.bridge.signing import KEY_BYTES, MAX_KEY_ID, Key, KeyRing
from mass_sim.validation import ConfigurationError

PROG = "python -m mass_control.bridge.keys"
MAX_KEYS = 2
UNAUTHENTICATED_WARNING = ("running UNAUTHENTICATED (protocol v1): anyone who can send a "
                           "datagram to this link can command the thrusters or feed a false "
                           "state; use a key file on any real vessel")


def _parse_line(path: Path, number: int, line: str) -> Key:
    where = f"key file {path} line {number}"
    fields = line.split()
    if len(fields) != 2 or not fields[0].isdigit():
        raise ConfigurationError(f"{where}: expected 'KEY_ID HEX64', got {len(fields)} field(s)")
    key_id = int(fields[0])
    if key_id > MAX_KEY_ID:
        raise ConfigurationError(f"{where}: key id {key_id} is not in 0..{MAX_KEY_ID}")
    try:
        secret = bytes.fromhex(fields[1])
    except ValueError:
        raise ConfigurationError(f"{where}: key {key_id} is not hexadecimal") from None
    if len(secret) != KEY_BYTES:
        raise ConfigurationError(f"{where}: key {key_id} is {len(secret)} bytes, expected "
                                 f"{KEY_BYTES} (64 hex digits)")
    return Key(key_id, secret)


def _check_private(path: Path) -> None:
    try:
        status = path.stat()
    except FileNotFoundError:
        raise ConfigurationError(f"key file {path} does not exist (make one with "
                                 f"{PROG} new {path})") from None
    except OSError as error:
        raise ConfigurationError(f"key file {path}: {error.strerror}") from None
    if not stat.S_ISREG(status.st_mode):
        raise ConfigurationError(f"key file {path} is not a regular file")
    mode = stat.S_IMODE(status.st_mode)
    if mode & 0o077:
        raise ConfigurationError(f"key file {path} is accessible by group or others (mode "
                                 f"{mode:04o}); refused: chmod 600 {path}")


def load_key_file(path: Path) -> KeyRing:
    """The key ring of a key file; ConfigurationError (one line) for anything wrong with it."""
    _check_private(path)
    try:
        text = path.read_text(encoding="ascii")
    except (OSError, UnicodeDecodeError) as error:
        raise ConfigurationError(f"key file {path} cannot be read: {error}") from None
    keys = [_parse_line(path, number, line) for number, line in enumerate(text.splitlines(), 1)
            if line.strip() and not line.lstrip().startswith("#")]
    if not 1 <= len(keys) <= MAX_KEYS:
        raise ConfigurationError(f"key file {path} holds {len(keys)} keys, expected 1 or "
                                 f"{MAX_KEYS} (two during a rotation)")
    try:
        return KeyRing(tuple(keys))
    except ValueError as error:
        raise ConfigurationError(f"key file {path}: {error}") from None


def link_keys(key_file: str, allow_unauthenticated: bool, *, key_file_name: str,
              allow_name: str) -> KeyRing | None:
    """The keys of a link end (None: unauthenticated, protocol v1); ConfigurationError unless
    exactly one of a key file and the explicit permission is given. ``*_name``: how the
    caller spells the two settings, for the message."""
    if key_file and allow_unauthenticated:
        raise ConfigurationError(f"give {key_file_name} or {allow_name}, not both")
    if allow_unauthenticated:
        return None
    if not key_file:
        raise ConfigurationError(f"no key: give {key_file_name} (make one with {PROG} new "
                                 f"PATH), or {allow_name} to run without authentication")
    return load_key_file(Path(key_file))


def write_new_key_file(path: Path, key_id: int) -> None:
    """Create ``path`` (mode 0600, never over an existing file) with one random key."""
    line = f"{key_id} {secrets.token_bytes(KEY_BYTES).hex()}\n"
    descriptor = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(descriptor, "w", encoding="ascii") as file:
        file.write(line)


def main(argv: list[str] | None = None) -> int:
    """``new PATH [--key-id N]``: write a new key file; exit 2 with one line on error."""
    parser = argparse.ArgumentParser(prog=PROG, description="Key files of the vessel link.")
    commands = parser.add_subparsers(dest="command", required=True)
    new = commands.add_parser("new", help="write a new key file (mode 0600) with one key")
    new.add_argument("path", type=Path, help="the file to create; an existing one is kept")
    new.add_argument("--key-id", type=int, default=1, choices=range(MAX_KEY_ID + 1),
                     metavar="N", help="its key id, 0..255 (default 1)")
    args = parser.parse_args(argv)
    try:
        write_new_key_file(args.path, args.key_id)
    except OSError as error:
        print(f"{PROG}: error: cannot create {args.path}: {error.strerror}", file=sys.stderr)
        return 2
    print(f"{args.path}: key id {args.key_id}, mode 0600")
    return 0


if __name__ == "__main__":
    sys.exit(main())
