"""Drive another node's lifecycle (configure, activate, deactivate) over its services."""

from __future__ import annotations

import time

from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.node import Node

TRANSITIONS = {"configure": Transition.TRANSITION_CONFIGURE,
               "activate": Transition.TRANSITION_ACTIVATE,
               "deactivate": Transition.TRANSITION_DEACTIVATE,
               "cleanup": Transition.TRANSITION_CLEANUP}


def _call(node: Node, service_type: type, name: str, request: object, timeout_s: float,
          spin: bool) -> object:
    client = node.create_client(service_type, name)
    try:
        if not client.wait_for_service(timeout_sec=timeout_s):
            raise TimeoutError(f"service {name} not available within {timeout_s} s")
        future = client.call_async(request)
        end = time.monotonic() + timeout_s
        while not future.done():
            if time.monotonic() > end:
                raise TimeoutError(f"service {name} did not answer within {timeout_s} s")
            if spin:
                import rclpy
                rclpy.spin_once(node, timeout_sec=0.05)
            else:
                time.sleep(0.01)
        return future.result()
    finally:
        node.destroy_client(client)


def change_state(node: Node, target: str, transition: str, timeout_s: float = 10.0,
                 spin: bool = True) -> bool:
    """Ask node ``target`` (its name, e.g. ``controller``) to take ``transition``.

    ``spin=False`` when ``node`` is already spun by an executor in another thread.
    """
    request = ChangeState.Request()
    request.transition.id = TRANSITIONS[transition]
    return bool(_call(node, ChangeState, f"/{target}/change_state", request, timeout_s,
                      spin).success)


def current_state(node: Node, target: str, timeout_s: float = 10.0, spin: bool = True) -> str:
    """The label of ``target``'s current lifecycle state (e.g. ``active``)."""
    return _call(node, GetState, f"/{target}/get_state", GetState.Request(), timeout_s,
                 spin).current_state.label
