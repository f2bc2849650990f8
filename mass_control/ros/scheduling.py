"""Realtime scheduling of a node's process (Linux ``SCHED_FIFO``): asked for, never required.

Every thread of the process is moved, not only the caller: the samples a node waits for are
delivered by the middleware's own receive threads, and a receive thread left at the default
policy waits behind any other process (the recorder, the reference) on a 2-core machine.
Threads started later inherit the policy of the thread that starts them.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from mass_control.ros.parameters import ParameterSpec

TASKS = Path("/proc/self/task")


def request_fifo(priority: int, logger: Any) -> bool:
    """Put every thread of this process under ``SCHED_FIFO`` ``priority`` (1-99; 0: do not
    ask); whether it was granted. A refusal (no privilege, not Linux) is logged at info level
    and changes nothing when the first thread is refused."""
    if priority <= 0:
        return False
    try:
        threads = sorted(int(entry.name) for entry in TASKS.iterdir())
    except OSError:
        threads = [0]  # no /proc: the calling thread only
    try:
        for thread in threads:
            try:
                os.sched_setscheduler(thread, os.SCHED_FIFO, os.sched_param(priority))
            except ProcessLookupError:
                continue  # the thread ended since the listing
    except (AttributeError, OSError) as error:
        logger.info(f"SCHED_FIFO {priority} not granted ({error}); running with the default "
                    "scheduler")
        return False
    return True


def priority_parameter(when: str) -> ParameterSpec:
    """The ``realtime_priority`` parameter of a node that asks for ``SCHED_FIFO`` ``when``."""
    return ParameterSpec("realtime_priority", 50, f"{when}: SCHED_FIFO priority of every "
                         "thread (0: do not ask; refused quietly without the privilege)",
                         kind="int", minimum=0)
