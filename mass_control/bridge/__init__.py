"""The vessel side of the bridge: the UDP datagram protocol, its signing and key files, its
socket link, a fake vessel.

Pure Python (no ROS import): the ``vessel_bridge`` node wires :mod:`.udp_link` to topics, and
:mod:`.fake_vessel` stands in for the ship behind the same protocol (docs/vessel-bridge.md).
"""
