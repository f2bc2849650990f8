"""``vessel_bridge``: the ROS side of a vessel that speaks the UDP protocol (docs/vessel-bridge.md).

STATE datagrams from the vessel become ``odom`` (nav_msgs/Odometry in ``world_ned`` /
``base_link_frd``, stamped on this node's ROS clock with the vessel's sample intervals);
``wrench`` messages from the controller become COMMAND datagrams echoing the vessel stamp
they answer. HEARTBEATs go out every ``heartbeat_period``; the link is down after
``link_timeout`` without a valid datagram (no odometry then, so the controller's
``odom_timeout`` zeroes its command, and the vessel's own timeout zeroes what it applies).
The link is signed and authenticated (protocol v2) with the keys of ``key_file``; without
one the node refuses to start unless ``allow_unauthenticated`` is true (protocol v1, with a
warning at every start). Malformed, unsigned, forged, replayed or foreign datagrams are
counted by reason and dropped in :class:`UdpLink`; non-finite or wrongly framed wrenches
never leave. Everything is on ``/diagnostics``, link transitions at once. Listens on
loopback unless told otherwise.
"""

from __future__ import annotations

import math
import sys

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node

from mass_control.bridge.keys import UNAUTHENTICATED_WARNING, link_keys
from mass_control.bridge.protocol import Kind, State
from mass_control.bridge.signing import KeyRing
from mass_control.bridge.translation import (
    VESSEL_FRAMES,
    FrameMismatchError,
    VesselClock,
    odometry_sample,
    vessel_command,
    vessel_flags,
)
from mass_control.bridge.udp_link import UdpLink
from mass_control.messages.cdr import OdometryEncoder, decode_wrench
from mass_control.messages.diagnostics import ERROR, OK, diagnostic_array
from mass_control.ros.node_main import run_node
from mass_control.ros.parameters import ParameterSpec, declare_parameters
from mass_control.ros.qos import CONTROL_PUBLISHER_QOS, CONTROL_QOS
from mass_control.ros.wait_loop import spin_hot_subscription
from mass_sim.timing import NANOSECONDS
from mass_sim.validation import ConfigurationError

POLL_PERIOD_NS = 1_000_000  # the UDP socket is drained at least every 1 ms
SERVICE_PERIOD_NS = 20_000_000
BRIDGE_PARAMETERS = [
    ParameterSpec("bind_address", "127.0.0.1", "local IPv4 address to listen on (loopback by "
                  "default; the vessel network's interface on a ship)", kind="str"),
    ParameterSpec("bind_port", 47110, "local UDP port for STATE and HEARTBEAT", kind="int",
                  minimum=1),
    ParameterSpec("vessel_address", "127.0.0.1", "the vessel's IPv4 address", kind="str"),
    ParameterSpec("vessel_port", 47111, "the vessel's UDP port for COMMAND and HEARTBEAT (0: "
                  "learn address and port from the vessel's first valid datagram)", kind="int",
                  minimum=0),
    ParameterSpec("vessel_frames", "ned_frd", "the vessel's convention: ned_frd, or enu_flu "
                  "(REP 103), converted here", kind="str", choices=VESSEL_FRAMES),
    ParameterSpec("link_timeout", 0.5, "link down after this long [s] without a valid "
                  "datagram", strictly_positive=True),
    ParameterSpec("heartbeat_period", 0.2, "HEARTBEAT period [s]", strictly_positive=True),
    ParameterSpec("frame_id", "world_ned", "earth frame of the published odometry", kind="str"),
    ParameterSpec("child_frame_id", "base_link_frd", "body frame of odometry and wrench",
                  kind="str"),
    ParameterSpec("key_file", "", "key file of the signed link (protocol v2; lines 'KEY_ID "
                  "HEX64', mode 0600)", kind="str"),
    ParameterSpec("allow_unauthenticated", False, "run without a key: unsigned protocol v1, "
                  "with a warning", kind="bool"),
]


class VesselBridgeNode(Node):
    """UDP on one side, ``odom`` / ``wrench`` on the other."""

    def __init__(self) -> None:
        super().__init__("vessel_bridge")
        self.params = p = declare_parameters(self, BRIDGE_PARAMETERS)
        if p["heartbeat_period"] * 2 > p["link_timeout"]:
            raise ConfigurationError("parameter 'vessel_bridge.link_timeout' must be at least "
                                     f"twice heartbeat_period ({p['heartbeat_period']:g} s), "
                                     f"got {p['link_timeout']:g}")
        keys = self._keys()
        peer = None if p["vessel_port"] == 0 else (p["vessel_address"], p["vessel_port"])
        try:
            self.link = UdpLink((p["bind_address"], p["bind_port"]), peer, keys=keys,
                                timeout_ns=round(p["link_timeout"] * NANOSECONDS))
        except OSError as error:
            raise ConfigurationError(f"vessel_bridge: cannot listen on {p['bind_address']}:"
                                     f"{p['bind_port']}: {error}") from None
        self.flags = vessel_flags(p["vessel_frames"])
        self.clock = VesselClock()
        self.heartbeat_ns = round(p["heartbeat_period"] * NANOSECONDS)
        self.counters = {"odometry_published": 0, "commands_sent": 0, "frame_mismatch": 0,
                         "non_finite_wrenches": 0, "wrong_frame_wrenches": 0,
                         "bad_wrench_messages": 0, "wrenches_without_link": 0,
                         "link_losses": 0}
        self.link_up = False
        self._odometry = OdometryEncoder(p["frame_id"], p["child_frame_id"])
        self.odom_publisher = self.create_publisher(Odometry, "odom", CONTROL_PUBLISHER_QOS)
        self.diagnostics_publisher = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.wrench_subscription = self.create_subscription(
            WrenchStamped, "wrench", self.on_wrench, CONTROL_QOS, raw=True)
        self.create_timer(1.0, self.report)
        self.get_logger().info(f"listening on {self.link.address[0]}:{self.link.address[1]}, "
                               f"vessel {peer or 'learned from its first datagram'}, "
                               f"{self._protocol()}")

    def _keys(self) -> KeyRing | None:
        """The link's keys, or None (warned) if allowed; a fatal log and ConfigurationError
        (exit 2) for no key without permission or a bad key file."""
        try:
            keys = link_keys(self.params["key_file"], self.params["allow_unauthenticated"],
                             key_file_name="parameter 'key_file'",
                             allow_name="'allow_unauthenticated:=true'")
        except ConfigurationError as error:
            self.get_logger().fatal(str(error))
            raise
        if keys is None:
            self.get_logger().warning(UNAUTHENTICATED_WARNING)
        return keys

    def _protocol(self) -> str:
        """'protocol v2, key ids [..]' or 'protocol v1 (unauthenticated)'."""
        keys = self.link.keys
        return "protocol v1 (unauthenticated)" if keys is None else \
            f"protocol v2, key ids {keys.key_ids} (signing with {keys.signing.key_id})"

    # --- vessel -> ROS -----------------------------------------------------------------

    def poll_link(self, now_ns: int) -> None:
        """Publish every new STATE as odometry; heartbeat; track the link state."""
        for datagram in self.link.receive(now_ns):
            if datagram.kind == Kind.STATE:
                self.publish_state(datagram.stamp_ns, datagram.payload, datagram.flags)
        alive = self.link.peer_alive(now_ns)
        if alive != self.link_up:
            self.link_up = alive
            if not alive:
                self.counters["link_losses"] += 1
                self.clock.reset()
            self.report()
        if self.link.peer is not None and self.link.heartbeat_due(now_ns, self.heartbeat_ns):
            self.link.send_heartbeat(now_ns, self.flags)

    def publish_state(self, vessel_ns: int, state: State, flags: int) -> None:
        """One STATE as odometry, converted to NED/FRD and to the ROS clock."""
        try:
            sample = odometry_sample(state, flags, self.flags)
        except FrameMismatchError:
            self.counters["frame_mismatch"] += 1
            return
        stamp_ns = self.clock.to_ros(vessel_ns, self.get_clock().now().nanoseconds)
        self.odom_publisher.publish(self._odometry.encode(stamp_ns, sample))
        self.counters["odometry_published"] += 1

    # --- ROS -> vessel -----------------------------------------------------------------

    def on_wrench(self, data: bytes) -> None:
        """A wrench from the controller becomes a COMMAND, if it is fit to send."""
        try:
            stamp_ns, frame_id, tau = decode_wrench(data)
        except ValueError:
            self.counters["bad_wrench_messages"] += 1
            return
        if frame_id != self.params["child_frame_id"]:
            self.counters["wrong_frame_wrenches"] += 1
            return
        if not all(math.isfinite(value) for value in tau):
            self.counters["non_finite_wrenches"] += 1
            return
        vessel_ns = self.clock.to_vessel(stamp_ns)
        if vessel_ns is None or not self.link_up:
            self.counters["wrenches_without_link"] += 1
            return
        if self.link.send_command(vessel_ns, vessel_command(tau, self.flags), self.flags):
            self.counters["commands_sent"] += 1

    # --- reporting ---------------------------------------------------------------------

    def report(self) -> None:
        """/diagnostics: link state, clock offset, every counter (ours and the link's)."""
        level, message = (OK, "link up") if self.link_up else (
            ERROR, f"link down: no valid datagram for {self.params['link_timeout']:g} s")
        values = {"vessel_frames": self.params["vessel_frames"], "protocol": self._protocol(),
                  "link_up": self.link_up,
                  "peer": self.link.peer, "clock_offset_ns": self.clock.offset_ns,
                  **self.counters, **{f"link_{key}": value
                                      for key, value in self.link.counters.items()}}
        self.diagnostics_publisher.publish(diagnostic_array(
            self.get_clock().now().nanoseconds, "mass_control: vessel_bridge", self.get_name(),
            level, message, values))

    def destroy_node(self) -> None:
        """Close the socket with the node."""
        self.link.close()
        super().destroy_node()


def spin_bridge(node: VesselBridgeNode) -> None:
    """Wrenches as they come (wait set), the UDP socket every millisecond, services at 50 Hz."""
    spin_hot_subscription(node, lambda: node.wrench_subscription, node.on_wrench,
                          wait_ns=POLL_PERIOD_NS, service_period_ns=SERVICE_PERIOD_NS,
                          after_wake=node.poll_link)


def main() -> int:
    """Entry point of the ``vessel_bridge`` executable."""
    return run_node("vessel_bridge", VesselBridgeNode, spin_bridge)


if __name__ == "__main__":
    sys.exit(main())
