"""Start-up and shutdown shared by every node executable.

``run_node(build, spin)`` installs the stop handlers first, initialises rclpy with the
process arguments (so ``--ros-args`` reaches the node), builds the node, turns a
ConfigurationError into one clear line on stderr and exit code 2, spins, and exits 0 on
Ctrl-C or SIGTERM.

The first SIGINT or SIGTERM only asks the node to stop (:func:`running` turns false; the
loops poll it at least every 0.1 s); repeats are ignored (``mass_sim.interrupt``). rclpy's
own handlers are not installed: they shut the context down at once, so the node's last
words (a bag's summary, final diagnostics) failed with "publisher's context is invalid"
and a second Ctrl-C raised KeyboardInterrupt inside ``destroy_node`` or the interpreter's
exit. Here the context lives until the node has finished and been destroyed.
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from mass_sim.interrupt import on_first_signal
from mass_sim.validation import ConfigurationError

EXIT_CONFIGURATION_ERROR = 2
POLL_PERIOD_S = 0.1  # longest wait of a loop before it looks at running() again

_stop_requested = threading.Event()


def running(node: Node) -> bool:
    """False once a stop signal arrived or the node's context was shut down."""
    return not _stop_requested.is_set() and node.context.ok()


def spin_plain(node: Node) -> None:
    """A plain single-threaded executor on the node's context, for nodes that handle a few
    hundred messages a second at most (reference, frame_adapter)."""
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    while running(node):
        executor.spin_once(timeout_sec=POLL_PERIOD_S)


def run_node(executable: str, build: Callable[[], Node],
             spin: Callable[[Node], int | None]) -> int:
    """Run one node process; returns the exit code. The stop handlers stay installed until
    the process exits (a signal after teardown must not interrupt the interpreter's exit)."""
    on_first_signal(lambda signum: _stop_requested.set())
    rclpy.init(args=sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    try:
        node = build()
        return spin(node) or 0
    except ConfigurationError as error:
        print(f"{executable}: error: {error}", file=sys.stderr)
        return EXIT_CONFIGURATION_ERROR
    except ExternalShutdownException:
        return 0
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
