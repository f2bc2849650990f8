"""An rclpy node in a context of its own on a chosen DDS domain, spun in a thread.

For tools that run nodes of their own beside the ones they start (``sil``, tests): the
node's callbacks run in the thread; :meth:`BackgroundNode.close` shuts it down.
"""

from __future__ import annotations

import threading

import rclpy
from rclpy.executors import (
    ExternalShutdownException,
    MultiThreadedExecutor,
    SingleThreadedExecutor,
)
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.signals import SignalHandlerOptions


class BackgroundNode:
    """``self.node`` on ``domain_id``; no signal handlers (the owning program keeps its own).
    With ``threads`` > 1 the callbacks of a reentrant group may run at the same time."""

    def __init__(self, name: str, domain_id: int, threads: int = 1) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context) if threads == 1 else \
            MultiThreadedExecutor(num_threads=threads, context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)

    def start(self) -> None:
        """Start spinning (after the subscriptions are created)."""
        self._thread.start()

    def _spin(self) -> None:
        try:
            while self.context.ok():
                self.executor.spin_once(timeout_sec=0.05)
        except ExternalShutdownException:
            pass  # close() shut the context down while the executor waited
        except rclpy_implementation.RCLError:
            if self.context.ok():
                raise
            # close() shut the context down after the loop's check, before the wait set

    def close(self) -> None:
        """Shut the context down and join the thread."""
        self.context.try_shutdown()
        if self._thread.is_alive():
            self._thread.join(timeout=5.0)
