"""The ship side of mass_control: the 3-DOF MASS model, its disturbances and integrator.

Everything in this package is Python, numpy and numba kernels (no ROS import), so the same
numbers come out of an offline simulation, a unit test and the ``plant`` node.
"""
