"""Ctrl-C and SIGTERM for every process of the package: the first signal stops, repeats are
ignored.

A terminal sends SIGINT to the whole process group and a launcher may forward it once more,
so a process often gets two in a row. The second one must not interrupt the teardown the
first one started (closing a bag, destroying a node, the interpreter's own exit, which joins
threads): after the first SIGINT or SIGTERM both are ignored for the rest of the process.
What the first one does is the caller's: commands raise KeyboardInterrupt and exit 130
(:func:`interruptible`); rclpy nodes set a flag their loops poll (``mass_control.ros``).

It sits at the bottom layer because every command uses it, ``mass_control.bag.recover``
included; it knows nothing of the ship.
"""

from __future__ import annotations

import functools
import signal
import sys
from collections.abc import Callable
from types import FrameType
from typing import Any

EXIT_INTERRUPTED = 130  # 128 + SIGINT, what a shell reports for a Ctrl-C
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)

Handlers = dict[int, Any]


def on_first_signal(action: Callable[[int], None]) -> Handlers:
    """Handle SIGINT and SIGTERM: the first one sets both to ignored, then calls
    ``action(signum)`` (which may raise). Returns the handlers it replaced."""

    def handle(signum: int, frame: FrameType | None) -> None:
        for stop_signal in STOP_SIGNALS:
            signal.signal(stop_signal, signal.SIG_IGN)
        action(signum)

    return {stop_signal: signal.signal(stop_signal, handle) for stop_signal in STOP_SIGNALS}


def restore(handlers: Handlers) -> None:
    """Put back handlers that :func:`on_first_signal` returned."""
    for stop_signal, handler in handlers.items():
        signal.signal(stop_signal, handler)


class Interrupted(KeyboardInterrupt):
    """The KeyboardInterrupt of :func:`interruptible`, with the signal that raised it."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _raise(signum: int) -> None:
    raise Interrupted(signum)


def interruptible(prog: str, message: str = "interrupted",
                  sigterm_code: int = EXIT_INTERRUPTED
                  ) -> Callable[[Callable[..., int]], Callable[..., int]]:
    """Decorate a command's ``main(argv)``: SIGINT or SIGTERM anywhere in it prints
    ``<prog>: <message>`` on stderr and returns 130 (``sigterm_code`` for SIGTERM), no
    traceback. Without a signal the previous handlers are restored on return; after one,
    repeats stay ignored until the process exits."""

    def decorate(main: Callable[..., int]) -> Callable[..., int]:
        @functools.wraps(main)
        def wrapped(*args: Any, **kwargs: Any) -> int:
            previous = on_first_signal(_raise)
            interrupted = False
            try:
                return main(*args, **kwargs)
            except KeyboardInterrupt as error:
                interrupted = True
                print(f"\n{prog}: {message}", file=sys.stderr)
                signum = getattr(error, "signum", signal.SIGINT)
                return sigterm_code if signum == signal.SIGTERM else EXIT_INTERRUPTED
            finally:
                if not interrupted:
                    restore(previous)

        return wrapped

    return decorate
