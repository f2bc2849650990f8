"""The lifecycle client over real DDS against a server whose answers are lost or late.

A lost answer is what Fast DDS does when the server has not yet matched the client's
response reader ("failed to send response (timeout): client will not receive response":
it failed CI, 2026-12-23). The server here holds the answers it is told to lose until the
client has asked again, then sends them: to the client, a lost answer and a late one look
the same until the later one is taken.
"""

from __future__ import annotations

import threading
import time

import pytest
from lifecycle_msgs.msg import State
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.callback_groups import ReentrantCallbackGroup
from ros_harness import TopicRecorder, unique_domain_id

from mass_control.ros.background_node import BackgroundNode
from mass_control.ros.lifecycle_client import RETRY_S, change_state, current_state

IDS = {"unconfigured": State.PRIMARY_STATE_UNCONFIGURED,
       "inactive": State.PRIMARY_STATE_INACTIVE, "active": State.PRIMARY_STATE_ACTIVE}
GOALS = {1: "inactive", 3: "active", 4: "inactive", 2: "unconfigured"}  # transition -> state


class ForgetfulServer(BackgroundNode):
    """``/target``'s get_state and change_state in a context of their own; the first
    ``lose`` answers of each service are held until that service's next request."""

    def __init__(self, domain_id: int, lose: dict[str, int], carry_out_lost: bool,
                 refuse: bool = False) -> None:
        self.state = "unconfigured"
        self.refuse = refuse  # every transition fails (the state stays)
        self.requests = {"get_state": 0, "change_state": 0}
        self.carry_out_lost = carry_out_lost  # a lost transition request was carried out
        self._lose = dict(lose)
        self._next = {name: threading.Event() for name in self.requests}
        super().__init__("target", domain_id, threads=4)
        group = ReentrantCallbackGroup()
        self.node.create_service(GetState, "/target/get_state", self._get_state,
                                 callback_group=group)
        self.node.create_service(ChangeState, "/target/change_state", self._change_state,
                                 callback_group=group)
        self.start()

    def _hold_if_lost(self, name: str) -> None:
        """Count the request; if its answer is to be lost, hold it until the next request
        of the same service (at most 20 s)."""
        self.requests[name] += 1
        self._next[name].set()
        self._next[name] = threading.Event()
        if self._lose.get(name, 0) > 0:
            self._lose[name] -= 1
            self._next[name].wait(timeout=20.0)

    def _get_state(self, request, response):
        response.current_state.label = self.state
        response.current_state.id = IDS[self.state]
        self._hold_if_lost("get_state")
        return response

    def _change_state(self, request, response):
        goal = GOALS[request.transition.id]
        lose = self._lose.get("change_state", 0) > 0
        if (not lose or self.carry_out_lost) and not self.refuse:
            response.success = self.state != goal
            self.state = goal
        self._hold_if_lost("change_state")
        return response


@pytest.fixture
def link():
    """(client node spun in a thread, a server factory); both closed afterwards."""
    domain_id = unique_domain_id()
    client = TopicRecorder(domain_id, {})
    servers = []

    def server(**kwargs) -> ForgetfulServer:
        servers.append(ForgetfulServer(domain_id, **kwargs))
        return servers[-1]

    yield client.node, server
    client.close()
    for each in servers:
        each.close()


def test_a_lost_state_answer_is_asked_again(link):
    node, server = link
    target = server(lose={"get_state": 1}, carry_out_lost=False)
    started = time.monotonic()
    assert current_state(node, "target", timeout_s=20, spin=False) == "unconfigured"
    assert target.requests["get_state"] == 2
    assert RETRY_S <= time.monotonic() - started < RETRY_S + 5.0


@pytest.mark.parametrize("carried_out, requests_sent", [(True, 1), (False, 2)])
def test_a_lost_transition_is_sent_again_only_if_not_carried_out(link, carried_out,
                                                                 requests_sent):
    """Carried out with its answer lost: the state says it is done, no second request. Not
    carried out (the request lost): the state says so; sent again, done once."""
    node, server = link
    target = server(lose={"change_state": 1}, carry_out_lost=carried_out)
    assert change_state(node, "target", "configure", timeout_s=20, spin=False)
    assert target.state == "inactive"
    assert target.requests == {"get_state": 1, "change_state": requests_sent}


def test_answers_that_come_are_taken_at_once(link):
    node, server = link
    target = server(lose={}, carry_out_lost=False)
    started = time.monotonic()
    assert change_state(node, "target", "configure", timeout_s=20, spin=False)
    assert change_state(node, "target", "activate", timeout_s=20, spin=False)
    assert current_state(node, "target", timeout_s=20, spin=False) == "active"
    assert target.requests == {"get_state": 1, "change_state": 2}
    assert time.monotonic() - started < RETRY_S
    # Refused because it is done already: it is where it was asked to go.
    assert change_state(node, "target", "activate", timeout_s=20, spin=False)
    assert target.requests == {"get_state": 2, "change_state": 3}


def test_a_refused_transition_is_false(link):
    node, server = link
    target = server(lose={}, carry_out_lost=False, refuse=True)
    assert not change_state(node, "target", "configure", timeout_s=20, spin=False)
    assert target.state == "unconfigured"
    assert target.requests == {"get_state": 1, "change_state": 1}


def test_no_server_is_a_timeout_in_time(link):
    node, _ = link
    started = time.monotonic()
    with pytest.raises(TimeoutError, match=r"not available within 1\.0 s"):
        current_state(node, "nobody", timeout_s=1.0, spin=False)
    assert time.monotonic() - started < 3.0
