"""Planar kinematics: the rotation J(psi), body/earth conversions, yaw unwrapping, quaternions.

Frames (docs/model-and-laws.md): earth NED (``world_ned``), body FRD (``base_link_frd``).
A 3-vector here is ``(x, y, psi)``-like: two planar components and one yaw component.
"""

from __future__ import annotations

import math

Vec3 = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]  # (x, y, z, w), as geometry_msgs orders it

TWO_PI = 2.0 * math.pi


def rotation_matrix(psi: float) -> tuple[Vec3, Vec3, Vec3]:
    """J(psi), body to earth (Eq. 1): rows of [[c, -s, 0], [s, c, 0], [0, 0, 1]]."""
    c, s = math.cos(psi), math.sin(psi)
    return ((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0))


def earth_from_body(psi: float, body: Vec3) -> Vec3:
    """J(psi) @ body: a body-frame vector (e.g. nu = [u, v, r]) expressed in the earth frame."""
    c, s = math.cos(psi), math.sin(psi)
    return (c * body[0] - s * body[1], s * body[0] + c * body[1], body[2])


def body_from_earth(psi: float, earth: Vec3) -> Vec3:
    """J(psi)^T @ earth: an earth-frame vector (e.g. eta_dot, U_c) in the body frame."""
    c, s = math.cos(psi), math.sin(psi)
    return (c * earth[0] + s * earth[1], -s * earth[0] + c * earth[1], earth[2])


def wrap_to_pi(angle: float) -> float:
    """Wrap an angle [rad] into [-pi, pi); works elementwise on numpy arrays too."""
    wrapped = (angle + math.pi) % TWO_PI - math.pi
    # Just below -pi the float modulo rounds up to 2 pi, which would give +pi.
    return wrapped - TWO_PI * (wrapped >= math.pi)


def unwrap_yaw(previous_unwrapped: float, measured: float) -> float:
    """Continuous yaw [rad]: ``measured`` moved by whole turns to lie within pi of the previous.

    Exactly ``measured`` when no turn is added, so that the result does not depend on the
    chain of earlier samples (replays and repeated horizons give the same bits).
    """
    return measured + TWO_PI * round((previous_unwrapped - measured) / TWO_PI)


def yaw_to_quaternion(psi: float) -> Quaternion:
    """Quaternion (x, y, z, w) of a rotation by ``psi`` [rad] about the frame's z axis."""
    half = 0.5 * psi
    return (0.0, 0.0, math.sin(half), math.cos(half))


def quaternion_to_yaw(q: Quaternion) -> float:
    """Yaw [rad] in [-pi, pi] of a quaternion (x, y, z, w) (ZYX convention, any roll/pitch)."""
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
