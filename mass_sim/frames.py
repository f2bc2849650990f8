"""Planar conversions between ENU/FLU (REP 103, what ROS INS drivers default to) and NED/FRD.

This project's frames are earth NED (``world_ned``) and body FRD (``base_link_frd``); a vessel
or an INS may report earth ENU and body FLU instead. In the plane:

- earth pose: x_n = y_e, y_n = x_e (north and east swap), yaw_n = pi/2 - yaw_e (NED yaw is
  clockwise from north, ENU yaw counter-clockwise from east), wrapped by
  :func:`mass_sim.kinematics.wrap_to_pi` into [-pi, pi);
- body vectors, velocities (u, v, r) and wrenches (X, Y, N) alike: forward stays, the lateral
  axis (right vs. left) and the yaw axis (down vs. up) flip, so v, r and Y, N change sign.

Every conversion here is an involution (its own inverse; for the pose up to yaw wrapping);
both directions still have their own name so that a call site reads in one direction.
"""

from __future__ import annotations

import math

from mass_sim.kinematics import Vec3, wrap_to_pi

HALF_PI = 0.5 * math.pi


def ned_pose_from_enu(pose_enu: Vec3) -> Vec3:
    """(x_n [m], y_n [m], yaw_n [rad] in [-pi, pi)) of an ENU pose (x_e, y_e, yaw_e)."""
    x_e, y_e, yaw_e = pose_enu
    return (y_e, x_e, wrap_to_pi(HALF_PI - yaw_e))


def enu_pose_from_ned(pose_ned: Vec3) -> Vec3:
    """(x_e [m], y_e [m], yaw_e [rad] in [-pi, pi)) of a NED pose: the same map as above."""
    return ned_pose_from_enu(pose_ned)


def frd_from_flu(body_flu: Vec3) -> Vec3:
    """A body vector, (u, v, r) [m/s, m/s, rad/s] or (X, Y, N) [N, N, N m], from FLU to FRD."""
    forward, left, up = body_flu
    return (forward, -left, -up)


def flu_from_frd(body_frd: Vec3) -> Vec3:
    """A body vector from FRD to FLU: the same map as :func:`frd_from_flu`."""
    return frd_from_flu(body_frd)
