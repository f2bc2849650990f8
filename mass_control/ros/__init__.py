"""The ROS 2 shell: message conversions, parameters, QoS, diagnostics, node start-up.

Only the nodes and tools import this package; the core (laws, model) never does.
"""
