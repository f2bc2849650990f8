"""The arithmetic of the odometry and wrench contract (docs/ros-interfaces.md), without ROS.

Odometry carries the earth-frame pose (x, y, yaw quaternion) and the BODY velocities
(u, v, r); the wrench carries the body-frame force tau = J(psi)^T U_c. These functions are
what the plant, a vessel bridge and the controller compute on either side of the messages.

The noisy sample's fields and the controller's round trip are also compiled (numba) from the
kinematics helpers' own source: :func:`noisy_pose` is both halves in one call, what the
offline loop does where the plant node publishes a message and the controller reads it, with
the same operations, so the two paths give the same bits.
"""

from __future__ import annotations

from typing import NamedTuple

import numba

from mass_sim.integrator import State
from mass_sim.kinematics import (
    Vec3,
    body_from_earth,
    earth_from_body,
    quaternion_to_yaw,
    unwrap_yaw,
    yaw_to_quaternion,
)


class OdometrySample(NamedTuple):
    """What one nav_msgs/Odometry holds here: pose in ``world_ned``, twist in ``base_link_frd``.

    x, y [m]; orientation quaternion (qx, qy, qz, qw); u, v [m/s], r [rad/s]. A named
    tuple, not a frozen dataclass: one is built per sample on every path, and it builds in
    0.36 us instead of 1.3.
    """

    x: float
    y: float
    qx: float
    qy: float
    qz: float
    qw: float
    u: float
    v: float
    r: float

    def is_finite(self) -> bool:
        """False if any field is NaN or infinite."""
        return all(value - value == 0.0 for value in (
            self.x, self.y, self.qx, self.qy, self.qz, self.qw, self.u, self.v, self.r))


def odometry_from_state(state: State) -> OdometrySample:
    """Encode the plant state (earth frame, unwrapped yaw) as odometry fields."""
    x, y, psi = state[0], state[1], state[2]
    u, v, r = body_from_earth(psi, (state[3], state[4], state[5]))
    qx, qy, qz, qw = yaw_to_quaternion(psi)
    return OdometrySample(x, y, qx, qy, qz, qw, u, v, r)


def measurement_from_odometry(sample: OdometrySample,
                              previous_yaw: float | None) -> tuple[Vec3, Vec3]:
    """(eta, eta_dot) for a law: yaw unwrapped against ``previous_yaw`` (None: first sample)."""
    x, y, qx, qy, qz, qw, u, v, r = sample
    if previous_yaw is None:
        return pose_of_fields(x, y, qx, qy, qz, qw, u, v, r, 0.0, False)
    return pose_of_fields(x, y, qx, qy, qz, qw, u, v, r, previous_yaw, True)


_compiled = numba.njit(cache=True, nogil=True)
_quaternion_to_yaw = _compiled(quaternion_to_yaw)  # the same source, compiled
unwrap_yaw_of = _compiled(unwrap_yaw)  # the same source, compiled (the heading kernel calls it)
earth_from_body_of = _compiled(earth_from_body)
body_from_earth_of = _compiled(body_from_earth)
_yaw_to_quaternion = _compiled(yaw_to_quaternion)


@_compiled
def pose_of_fields(x: float, y: float, qx: float, qy: float, qz: float, qw: float, u: float,
                   v: float, r: float, previous_yaw: float,
                   unwrap: bool) -> tuple[Vec3, Vec3]:
    """:func:`measurement_from_odometry` of an odometry's fields; ``unwrap`` False: the yaw
    as the quaternion gives it (``previous_yaw`` unused)."""
    yaw = _quaternion_to_yaw((qx, qy, qz, qw))
    psi = unwrap_yaw_of(previous_yaw, yaw) if unwrap else yaw
    return (x, y, psi), earth_from_body_of(psi, (u, v, r))


@_compiled
def noisy_fields(state: State, noise: tuple[float, ...]) -> tuple[float, ...]:
    """The odometry fields (x, y, qx, qy, qz, qw, u, v, r) of the true ``state`` (x, y, psi,
    x_dot, y_dot, psi_dot; NED) with ``noise`` (north, east [m], heading [rad], surge, sway
    [m/s], yaw rate [rad/s]) added: the body velocities are the true earth velocities turned
    by the MEASURED heading (docs/sensors.md)."""
    psi = state[2] + noise[2]
    u, v, r = body_from_earth_of(psi, (state[3], state[4], state[5]))
    qx, qy, qz, qw = _yaw_to_quaternion(psi)
    return (state[0] + noise[0], state[1] + noise[1], qx, qy, qz, qw, u + noise[3],
            v + noise[4], r + noise[5])


@_compiled
def noisy_pose(state: State, noise: tuple[float, ...],
               previous_yaw: float) -> tuple[Vec3, Vec3]:
    """(eta, eta_dot) that a controller reads from the odometry of :func:`noisy_fields`, its
    yaw unwrapped against ``previous_yaw``: both sides of the message in one call."""
    x, y, qx, qy, qz, qw, u, v, r = noisy_fields(state, noise)
    return pose_of_fields(x, y, qx, qy, qz, qw, u, v, r, previous_yaw, True)


def body_wrench_from_command(psi: float, u_earth: Vec3) -> Vec3:
    """tau = J(psi)^T U_c: surge X [N], sway Y [N], yaw N [N m] for the wrench message."""
    return body_from_earth(psi, u_earth)


def command_from_body_wrench(psi: float, tau_body: Vec3) -> Vec3:
    """U_c = J(psi) tau: the earth-frame command the plant integrates."""
    return earth_from_body(psi, tau_body)
