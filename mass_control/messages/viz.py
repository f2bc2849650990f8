"""What the viewers draw, as standard messages: the hull at its pose, arrows, decimated tracks.

Everything is in the earth frame ``world_ned`` (x north, y east, z down; z = 0 is the sea
surface) and in metres: the hull outline from the vessel's length and beam, the commanded
wrench (body frame, turned into the earth frame), the environmental force (earth frame) and
the wind and current velocities (earth frame) as arrows from the ship, each vector times a
scale [m per N, m per m/s]. Viewers that expect REP 103 (ENU) get the static transform
``map`` -> ``world_ned`` (:data:`MAP_FROM_NED`; docs/decisions.md, "Viewers").
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from mass_control.messages.cdr import PathEncoder
from mass_control.messages.convert import time_from_ns
from mass_sim.frames import NED_FROM_ENU_Q
from mass_sim.kinematics import Vec3, earth_from_body, wrap_to_pi

Point2 = tuple[float, float]
# The static transform of the viewers: world_ned in the ENU frame map (rotation pi about
# (1, 1, 0)/sqrt(2): north -> y, east -> x, down -> -z), no translation.
MAP_FROM_NED = ("map", "world_ned", (0.0, 0.0, 0.0), NED_FROM_ENU_Q)
HULL_LINE_WIDTH_M = 0.05


def hull_outline(length_m: float, beam_m: float) -> list[Point2]:
    """A closed plan-view outline in the body frame FRD [m]: a pointed bow from a quarter
    length ahead of midships, a square stern at -L/2; the first point repeated last."""
    half_l, half_b = 0.5 * length_m, 0.5 * beam_m
    bow = (half_l, 0.0)
    return [bow, (0.5 * half_l, half_b), (-half_l, half_b), (-half_l, -half_b),
            (0.5 * half_l, -half_b), bow]


def outline_at(pose: Vec3, outline: Sequence[Point2]) -> list[Point2]:
    """The body-frame ``outline`` placed at ``pose`` (x, y [m], psi [rad]) in the earth frame."""
    x, y, psi = pose
    placed = []
    for xb, yb in outline:
        dx, dy, _ = earth_from_body(psi, (xb, yb, 0.0))
        placed.append((x + dx, y + dy))
    return placed


@dataclass(frozen=True)
class Arrow:
    """An arrow from the ship: a planar earth-frame vector, its scale and colour (r, g, b)."""

    vector: Point2
    scale: float  # [m per unit of the vector]
    color: tuple[float, float, float]


def marker_array(stamp_ns: int, frame_id: str, pose: Vec3, outline: Sequence[Point2],
                 arrows: Mapping[str, Arrow]) -> MarkerArray:
    """The hull (namespace ``hull``, a line strip) at ``pose`` and one arrow per entry of
    ``arrows`` (its key the namespace), all from the ship's position; id 0 in each, so that
    each message replaces the last."""
    stamp = time_from_ns(stamp_ns)
    hull = _marker(stamp, frame_id, "hull", Marker.LINE_STRIP, (0.1, 0.3, 0.9))
    hull.scale.x = HULL_LINE_WIDTH_M
    hull.points = [Point(x=px, y=py, z=0.0) for px, py in outline_at(pose, outline)]
    markers = [hull]
    x, y, _ = pose
    for name, arrow in arrows.items():
        marker = _marker(stamp, frame_id, name, Marker.ARROW, arrow.color)
        marker.scale.x, marker.scale.y, marker.scale.z = 0.06, 0.15, 0.2  # shaft, head [m]
        end = (x + arrow.scale * arrow.vector[0], y + arrow.scale * arrow.vector[1])
        marker.points = [Point(x=x, y=y, z=0.0), Point(x=end[0], y=end[1], z=0.0)]
        markers.append(marker)
    return MarkerArray(markers=markers)


def _marker(stamp: object, frame_id: str, namespace: str, kind: int,
            color: tuple[float, float, float]) -> Marker:
    marker = Marker(ns=namespace, id=0, type=kind, action=Marker.ADD)
    marker.header.stamp, marker.header.frame_id = stamp, frame_id
    marker.pose.orientation.w = 1.0
    marker.color = ColorRGBA(r=color[0], g=color[1], b=color[2], a=1.0)
    return marker


def tracking_error(pose: Vec3, desired: Vec3) -> Vec3:
    """(x - x_d, y - y_d, psi - psi_d wrapped to [-pi, pi)) [m, m, rad], for plotting."""
    return (pose[0] - desired[0], pose[1] - desired[1], wrap_to_pi(pose[2] - desired[2]))


def commanded_force_earth(psi: float, tau_body: Vec3) -> Point2:
    """The planar force (X, Y) [N] of a body-frame wrench, in the earth frame."""
    fx, fy, _ = earth_from_body(psi, tau_body)
    return (fx, fy)


class DecimatedPath:
    """A nav_msgs/Path of poses at least ``spacing_ns`` apart, at most ``max_points`` long.

    When it is full, every second pose is dropped and the spacing doubled, so the path keeps
    its whole history at a coarser grain. A stamp earlier than the last pose (a replay
    looped, a new run) starts it again.
    """

    def __init__(self, frame_id: str, spacing_ns: int, max_points: int) -> None:
        self.encoder = PathEncoder(frame_id)
        self.initial_spacing_ns = self.spacing_ns = spacing_ns
        self.max_points = max_points
        self.poses: list[tuple[int, float, float, float]] = []

    def offer(self, stamp_ns: int, pose: Vec3) -> bool:
        """Add the pose (x, y [m], yaw [rad]) if it is ``spacing_ns`` after the last one;
        whether the path changed."""
        if self.poses and stamp_ns < self.poses[-1][0]:
            self.poses, self.spacing_ns = [], self.initial_spacing_ns
            self.encoder.clear()
        if self.poses and stamp_ns < self.poses[-1][0] + self.spacing_ns:
            return False
        self.poses.append((stamp_ns, *pose))
        self.encoder.append(stamp_ns, *pose)
        if len(self.poses) > self.max_points:
            self.poses, self.spacing_ns = self.poses[::2], 2 * self.spacing_ns
            self.encoder.clear()
            for entry in self.poses:
                self.encoder.append(*entry)
        return True

    def encode(self, stamp_ns: int) -> bytes:
        """The serialized Path, stamped ``stamp_ns``."""
        return self.encoder.encode(stamp_ns)
