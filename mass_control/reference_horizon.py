"""A reference given as samples over a short horizon, evaluated at any time in between.

The ``reference`` node publishes points (t, eta_d, eta_d_dot, eta_d_ddot) every
``point_spacing`` over ``horizon``; the controller evaluates them at each odometry stamp with
the quintic Hermite interpolant through both neighbouring points' position, velocity and
acceleration. Its error is O(h^6 max |eta_d^(6)|): for Eq. 31 with h = 10 ms about 1e-18 m,
i.e. exact to round-off, and a stamp that falls on a point returns that point itself.
Yaw in the points is unwrapped along the horizon, then moved by whole turns next to the
measured yaw (``near_yaw``), so e_psi never sees a 2 pi jump.
"""

from __future__ import annotations

import bisect
import itertools
from collections.abc import Sequence
from dataclasses import dataclass

from mass_control.reference import ReferenceSample, Trajectory
from mass_sim.kinematics import TWO_PI, Vec3, unwrap_yaw

NANOSECONDS = 1_000_000_000


@dataclass(frozen=True)
class ReferencePoint:
    """One horizon sample at ``stamp_ns`` (earth frame; yaw in [rad], maybe wrapped)."""

    stamp_ns: int
    position: Vec3
    velocity: Vec3
    acceleration: Vec3


def horizon_points(trajectory: Trajectory, first_ns: int, spacing_ns: int,
                   count: int) -> list[ReferencePoint]:
    """``count`` samples of ``trajectory`` at ``first_ns + i * spacing_ns``."""
    points = []
    for index in range(count):
        stamp_ns = first_ns + index * spacing_ns
        position, velocity, acceleration = trajectory.sample(stamp_ns / NANOSECONDS)
        points.append(ReferencePoint(stamp_ns, position, velocity, acceleration))
    return points


def _hermite5(p0: float, v0: float, a0: float, p1: float, v1: float, a1: float,
              h: float, s: float) -> tuple[float, float, float]:
    """Quintic Hermite on [0, h] at s in [0, 1]: value, first and second time derivative."""
    s2, s3 = s * s, s * s * s
    s4, s5 = s3 * s, s3 * s2
    # Basis polynomials and their derivatives in s.
    h00 = 1 - 10 * s3 + 15 * s4 - 6 * s5
    h10 = s - 6 * s3 + 8 * s4 - 3 * s5
    h20 = 0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5
    h01 = 10 * s3 - 15 * s4 + 6 * s5
    h11 = -4 * s3 + 7 * s4 - 3 * s5
    h21 = 0.5 * s3 - s4 + 0.5 * s5
    d00 = -30 * s2 + 60 * s3 - 30 * s4
    d10 = 1 - 18 * s2 + 32 * s3 - 15 * s4
    d20 = s - 4.5 * s2 + 6 * s3 - 2.5 * s4
    d11 = -12 * s2 + 28 * s3 - 15 * s4
    d21 = 1.5 * s2 - 4 * s3 + 2.5 * s4
    e00 = -60 * s + 180 * s2 - 120 * s3
    e10 = -36 * s + 96 * s2 - 60 * s3
    e20 = 1 - 9 * s + 18 * s2 - 10 * s3
    e11 = -24 * s + 84 * s2 - 60 * s3
    e21 = 3 * s - 12 * s2 + 10 * s3
    value = (h00 * p0 + h10 * h * v0 + h20 * h * h * a0
             + h01 * p1 + h11 * h * v1 + h21 * h * h * a1)
    rate = (d00 * (p0 - p1) + d10 * h * v0 + d20 * h * h * a0
            + d11 * h * v1 + d21 * h * h * a1) / h
    curvature = (e00 * (p0 - p1) + e10 * h * v0 + e20 * h * h * a0
                 + e11 * h * v1 + e21 * h * h * a1) / (h * h)
    return value, rate, curvature


class ReferenceHorizon:
    """Points sorted by time; :meth:`sample` interpolates, None outside their span."""

    def __init__(self, points: Sequence[ReferencePoint]) -> None:
        if not points:
            raise ValueError("a reference horizon needs at least one point")
        ordered = sorted(points, key=lambda point: point.stamp_ns)
        if any(a.stamp_ns == b.stamp_ns for a, b in itertools.pairwise(ordered)):
            raise ValueError("reference points must have distinct stamps")
        unwrapped, yaw = [], None
        for point in ordered:
            yaw = point.position[2] if yaw is None else unwrap_yaw(yaw, point.position[2])
            unwrapped.append(ReferencePoint(point.stamp_ns, (*point.position[:2], yaw),
                                            point.velocity, point.acceleration))
        self.points = unwrapped
        self._stamps = [point.stamp_ns for point in unwrapped]

    @property
    def first_ns(self) -> int:
        """Stamp of the first point."""
        return self._stamps[0]

    @property
    def last_ns(self) -> int:
        """Stamp of the last point."""
        return self._stamps[-1]

    def sample(self, stamp_ns: int, near_yaw: float | None = None) -> ReferenceSample | None:
        """(eta_d, eta_d_dot, eta_d_ddot) at ``stamp_ns``, or None outside the horizon.

        ``near_yaw`` [rad]: move psi_d by whole turns to within pi of it (the measured yaw).
        """
        index = bisect.bisect_left(self._stamps, stamp_ns)
        if index < len(self._stamps) and self._stamps[index] == stamp_ns:
            point = self.points[index]
            sample = (point.position, point.velocity, point.acceleration)
        elif index == 0 or index == len(self._stamps):
            return None
        else:
            before, after = self.points[index - 1], self.points[index]
            h = (after.stamp_ns - before.stamp_ns) / NANOSECONDS
            s = (stamp_ns - before.stamp_ns) / (after.stamp_ns - before.stamp_ns)
            axes = [_hermite5(before.position[i], before.velocity[i], before.acceleration[i],
                              after.position[i], after.velocity[i], after.acceleration[i], h, s)
                    for i in range(3)]
            sample = (tuple(a[0] for a in axes), tuple(a[1] for a in axes),
                      tuple(a[2] for a in axes))
        if near_yaw is None:
            return sample
        position, velocity, acceleration = sample
        turns = round((near_yaw - position[2]) / TWO_PI)
        if turns:
            position = (position[0], position[1], position[2] + turns * TWO_PI)
        return position, velocity, acceleration

