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


# --- 3-D: whole odometry and wrench messages (the frame_adapter node) -------------------
# A signed permutation (index, sign) per output axis: output[i] = sign * input[index].
SignedPermutation = tuple[tuple[int, float], tuple[int, float], tuple[int, float]]
NED_FROM_ENU: SignedPermutation = ((1, 1.0), (0, 1.0), (2, -1.0))  # its own inverse
FRD_FROM_FLU: SignedPermutation = ((0, 1.0), (1, -1.0), (2, -1.0))  # its own inverse
_SQRT_HALF = math.sqrt(0.5)
# The same two maps as rotations (x, y, z, w): pi about (1, 1, 0)/sqrt(2), and pi about x.
NED_FROM_ENU_Q = (_SQRT_HALF, _SQRT_HALF, 0.0, 0.0)
FLU_FROM_FRD_Q = (1.0, 0.0, 0.0, 0.0)


def permute(vector: Vec3, permutation: SignedPermutation) -> Vec3:
    """A 3-vector in the other frame: positions ENU <-> NED, body vectors FLU <-> FRD."""
    return tuple(sign * vector[index] for index, sign in permutation)


def permute_covariance(covariance: list[float], permutation: SignedPermutation) -> list[float]:
    """A row-major 6x6 covariance (two 3-blocks, e.g. linear and angular) in the other
    frame: C' = B C B^T with B = diag(P, P)."""
    six = [(index, sign) for index, sign in permutation]
    six += [(index + 3, sign) for index, sign in permutation]
    return [si * sj * covariance[6 * pi + pj] for pi, si in six for pj, sj in six]


def quaternion_product(a: tuple[float, float, float, float],
                       b: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    """Hamilton product a b of (x, y, z, w) quaternions."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def ned_frd_orientation(q_enu_flu: tuple[float, float, float, float],
                        ) -> tuple[float, float, float, float]:
    """The body's orientation in NED/FRD from the same orientation given in ENU/FLU:
    R_ned_frd = R_NED<-ENU R_enu_flu R_FLU<-FRD (an involution too, up to sign)."""
    return quaternion_product(quaternion_product(NED_FROM_ENU_Q, q_enu_flu), FLU_FROM_FRD_Q)
