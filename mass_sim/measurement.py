"""The arithmetic of the odometry and wrench contract (docs/ros-interfaces.md), without ROS.

Odometry carries the earth-frame pose (x, y, yaw quaternion) and the BODY velocities
(u, v, r); the wrench carries the body-frame force tau = J(psi)^T U_c. These functions are
what the plant, a vessel bridge and the controller compute on either side of the messages.
"""

from __future__ import annotations

from typing import NamedTuple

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
    yaw = quaternion_to_yaw((sample.qx, sample.qy, sample.qz, sample.qw))
    psi = yaw if previous_yaw is None else unwrap_yaw(previous_yaw, yaw)
    eta_dot = earth_from_body(psi, (sample.u, sample.v, sample.r))
    return (sample.x, sample.y, psi), eta_dot


def body_wrench_from_command(psi: float, u_earth: Vec3) -> Vec3:
    """tau = J(psi)^T U_c: surge X [N], sway Y [N], yaw N [N m] for the wrench message."""
    return body_from_earth(psi, u_earth)


def command_from_body_wrench(psi: float, tau_body: Vec3) -> Vec3:
    """U_c = J(psi) tau: the earth-frame command the plant integrates."""
    return earth_from_body(psi, tau_body)
