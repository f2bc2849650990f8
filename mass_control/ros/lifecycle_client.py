"""Drive another node's lifecycle (configure, activate, deactivate) over its services.

A service's answer can be lost: Fast DDS (Jazzy's rmw_fastrtps) waits 100 ms for the
server to match the client's response reader and otherwise drops the response ("failed
to send response (timeout): client will not receive response"), and under load a node
that has just started can take longer than that. So a request that is not answered within
:data:`RETRY_S` is asked again: ``get_state`` as it is; a transition only after
``get_state`` has said that the node is still where it started (the first request may
have been carried out with its answer lost). docs/decisions.md, "Driving a lifecycle over DDS".
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager

import rclpy
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.client import Client
from rclpy.node import Node
from rclpy.task import Future

TRANSITIONS = {"configure": Transition.TRANSITION_CONFIGURE,
               "activate": Transition.TRANSITION_ACTIVATE,
               "deactivate": Transition.TRANSITION_DEACTIVATE,
               "cleanup": Transition.TRANSITION_CLEANUP}
#: Each transition's primary states: where it starts, where it ends.
PRIMARY_STATES = {"configure": ("unconfigured", "inactive"),
                  "activate": ("inactive", "active"),
                  "deactivate": ("active", "inactive"),
                  "cleanup": ("inactive", "unconfigured")}
TRANSITION_STATES = ("configuring", "cleaningup", "activating", "deactivating",
                     "shuttingdown", "errorprocessing")
# No answer for this long [s]: ask again. Under load a node still starting answered in up to
# 2.5 s; asking again then only costs one more answer.
RETRY_S = 2.0


def _wait_any(node: Node, futures: list[Future], until: float, spin: bool) -> bool:
    """Wait until one of ``futures`` is done or the monotonic time is ``until`` [s]; True
    if one is done."""
    while not any(future.done() for future in futures):
        if time.monotonic() > until:
            return False
        if spin:
            rclpy.spin_once(node, timeout_sec=0.05)
        else:
            time.sleep(0.01)
    return True


@contextmanager
def _client(node: Node, service_type: type, name: str, end: float,
            timeout_s: float) -> Iterator[Client]:
    """A client of service ``name``, found by the monotonic time ``end`` [s]; destroyed
    afterwards."""
    client = node.create_client(service_type, name)
    try:
        if not client.wait_for_service(timeout_sec=max(0.0, end - time.monotonic())):
            raise TimeoutError(f"service {name} not available within {timeout_s} s")
        yield client
    finally:
        node.destroy_client(client)


def _state(node: Node, client: Client, end: float, spin: bool) -> str | None:
    """The label of the current state, asking again every RETRY_S; None at ``end``."""
    sent: list[Future] = []
    while time.monotonic() < end:
        sent.append(client.call_async(GetState.Request()))
        if _wait_any(node, sent, min(end, time.monotonic() + RETRY_S), spin):
            return next(f for f in sent if f.done()).result().current_state.label
    return None


def current_state(node: Node, target: str, timeout_s: float = 10.0, spin: bool = True) -> str:
    """The label of ``target``'s current lifecycle state (e.g. ``active``).

    ``spin=False`` when ``node`` is already spun by an executor in another thread.
    """
    end = time.monotonic() + timeout_s
    name = f"/{target}/get_state"
    with _client(node, GetState, name, end, timeout_s) as client:
        state = _state(node, client, end, spin)
    if state is None:
        raise TimeoutError(f"service {name} did not answer within {timeout_s} s")
    return state


def change_state(node: Node, target: str, transition: str, timeout_s: float = 10.0,
                 spin: bool = True) -> bool:
    """Ask node ``target`` (its name, e.g. ``controller``) to take ``transition``; True if
    it ends in the transition's goal state.

    ``spin=False`` when ``node`` is already spun by an executor in another thread.
    """
    end = time.monotonic() + timeout_s
    name = f"/{target}/change_state"
    start, goal = PRIMARY_STATES[transition]
    request = ChangeState.Request()
    request.transition.id = TRANSITIONS[transition]
    with _client(node, ChangeState, name, end, timeout_s) as changer, \
            _client(node, GetState, f"/{target}/get_state", end, timeout_s) as asker:
        sent = [changer.call_async(request)]
        while True:
            if _wait_any(node, sent, min(end, time.monotonic() + RETRY_S), spin):
                if any(f.done() and f.result().success for f in sent):
                    return True
                return _state(node, asker, end, spin) == goal  # a repeat refused: where now?
            state = _state(node, asker, end, spin)  # unanswered: lost, or still at work?
            if state == goal:
                return True
            if state is None or time.monotonic() > end:
                raise TimeoutError(f"service {name} did not answer within {timeout_s} s"
                                   + ("" if state is None else f" (state {state!r})"))
            if state == start:
                sent.append(changer.call_async(request))  # the request or its answer lost
            elif state not in TRANSITION_STATES:
                return False  # neither where it started nor on its way
