"""Start-up and shutdown shared by every node executable.

``run_node(build, spin)`` initialises rclpy with the process arguments (so ``--ros-args``
reaches the node), builds the node, turns a ConfigurationError into one clear line on stderr
and exit code 2, spins, and shuts down cleanly on Ctrl-C, SIGTERM or an external shutdown.
"""

from __future__ import annotations

import sys
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from mass_sim.validation import ConfigurationError

EXIT_CONFIGURATION_ERROR = 2


def spin_plain(node: Node) -> None:
    """A plain single-threaded executor on the node's context, for nodes that handle a few
    hundred messages a second at most (reference, frame_adapter)."""
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    executor.spin()


def run_node(executable: str, build: Callable[[], Node],
             spin: Callable[[Node], int | None]) -> int:
    """Run one node process; returns the exit code."""
    rclpy.init(args=sys.argv)
    node = None
    try:
        node = build()
        return spin(node) or 0
    except ConfigurationError as error:
        print(f"{executable}: error: {error}", file=sys.stderr)
        return EXIT_CONFIGURATION_ERROR
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    except Exception:
        if rclpy.ok():
            raise
        return 0  # a signal shut the context down mid-call (e.g. inside spin_once): normal
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
