"""Trajectory-tracking control of a MASS: laws, references, offline simulation and tooling.

The control laws (:mod:`mass_control.laws`), the references and the metrics are pure Python
(no ROS import); ROS nodes and command-line tools are thin shells around them.
"""
