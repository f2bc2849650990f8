"""Between the vessel's datagrams and the ROS contract, without ROS: frames and clocks.

Frames: a vessel speaking ENU/FLU (flag bit 0) has its STATE converted to ``world_ned`` /
``base_link_frd`` before it becomes odometry, and the controller's FRD wrench converted to
FLU before it leaves (mass_sim/frames.py). A datagram in the other convention than the one
the bridge was told to expect is refused, not guessed at.

Clocks: STATE stamps are the vessel's clock. The bridge maps them onto its ROS clock with
one offset, taken at the first STATE after the link came up (ROS now - vessel stamp) and
kept until the link times out; the controller thus sees the vessel's own sample intervals,
on the time base of the reference. A COMMAND echoes the vessel stamp of the STATE it
answers: ROS stamp - the same offset, exact in integer nanoseconds.
"""

from __future__ import annotations

from mass_control.bridge.protocol import (
    FLAG_ENU_FLU,
    Command,
    State,
    swap_command_frames,
    swap_state_frames,
)
from mass_sim.kinematics import Vec3, yaw_to_quaternion
from mass_sim.measurement import OdometrySample

VESSEL_FRAMES = ("ned_frd", "enu_flu")


class FrameMismatchError(ValueError):
    """A datagram's frame flag is not the convention the bridge expects."""


def vessel_flags(vessel_frames: str) -> int:
    """The flags of datagrams in the vessel's convention (``ned_frd`` or ``enu_flu``)."""
    return FLAG_ENU_FLU if vessel_frames == "enu_flu" else 0


def odometry_sample(state: State, flags: int, expected_flags: int) -> OdometrySample:
    """The odometry fields (NED pose, FRD body velocities) of a vessel STATE."""
    if flags & FLAG_ENU_FLU != expected_flags & FLAG_ENU_FLU:
        raise FrameMismatchError(f"STATE flags {flags:#x}, expected {expected_flags:#x}")
    ned = swap_state_frames(state) if flags & FLAG_ENU_FLU else state
    qx, qy, qz, qw = yaw_to_quaternion(ned.yaw)
    return OdometrySample(ned.x, ned.y, qx, qy, qz, qw, ned.u, ned.v, ned.r)


def vessel_command(tau_body_frd: Vec3, flags: int) -> Command:
    """The COMMAND payload for the controller's FRD wrench, in the vessel's convention."""
    command = Command(*tau_body_frd)
    return swap_command_frames(command) if flags & FLAG_ENU_FLU else command


class VesselClock:
    """vessel ns <-> ROS ns with one offset, set at the first STATE after :meth:`reset`."""

    def __init__(self) -> None:
        self.offset_ns: int | None = None

    def reset(self) -> None:
        """The link went down: the next STATE sets a new offset (the vessel may have restarted)."""
        self.offset_ns = None

    def to_ros(self, vessel_ns: int, ros_now_ns: int) -> int:
        """The ROS stamp of a vessel stamp received at ``ros_now_ns``."""
        if self.offset_ns is None:
            self.offset_ns = ros_now_ns - vessel_ns
        return vessel_ns + self.offset_ns

    def to_vessel(self, ros_ns: int) -> int | None:
        """The vessel stamp of a ROS stamp (None before the first STATE)."""
        return None if self.offset_ns is None else ros_ns - self.offset_ns
