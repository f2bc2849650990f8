"""The load of each plant step, from U_env sampled on a time grid: :class:`SampledLoads`.

U_env = J(psi) (tau_1 + tau_2 + tau_wind) varies at the waves' encounter frequencies and
the gusts', below about 20 Hz at 1:70 for a vessel at 1 m/s (the highest components of sea
state 2 meet it at 120 rad/s), while a plant step is 1 ms; evaluating :class:`HullLoads`'
wave part (200 components, 100 gusts) at every step costs about 9 us. So the wave part
(tau_1 + tau_2 and the wind speed, which depend on time and pose only) is evaluated on a grid
t_n = n Delta and interpolated; the wind load, which depends on the hull's velocity, is
evaluated at every step from the interpolated wind speed (a vessel's velocity changes
within a step, at the control rate). For the midpoint t in [t_n, t_n + Delta) of a step, the
stencil is the nodes n - 2 .. n + 1 and the load the cubic through them, at p = (t - t_n) /
Delta in [0, 1) with the nodes at p = -2, -1, 0, 1: the 4-point Lagrange interpolant
(Abramowitz and Stegun 1964, sec. 25.2), kept in power form per grid interval
(:func:`cubic_through`) so that a step costs one Horner evaluation per channel. Exact for
cubics, its error on a harmonic of encounter frequency omega_e is at most
max |(p + 2)(p + 1) p (p - 1)| / 4! (omega_e Delta)^4 = 0.039 (omega_e Delta)^4 times the
harmonic's amplitude. Each node is evaluated once, when a step first needs it, at the pose
predicted from that step's state at constant velocity: at most Delta + h/2 ahead, because the
stencil ends at the node after the step (a centred stencil, n - 1 .. n + 2, predicts 3 Delta
ahead and was 3 times less accurate in closed loop). With Delta = 0 the wave part too is
evaluated at every step, at its midpoint (t + h/2, pose + h/2 eta_dot): the midpoint rule
for the load's impulse. The heading and body velocities of the wind load and of J(psi) are
the midpoint's (psi + h/2 r, the velocities at the step's start), in both cases. Both are
deterministic functions of the sequence of steps, so every path that steps one plant in
order (offline, the plant node, lockstep or realtime) applies the same loads. Errors and
cost measured: docs/environment.md, "Sampled, not per step".
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from mass_sim.environment.loads.hull_loads import ZERO, HullLoads, total_earth
from mass_sim.kinematics import Vec3, body_from_earth
from mass_sim.validation import finite_float

DEFAULT_INTERVAL_S = 0.005
_WINDOW = 4  # the stencil: 4 nodes
_BEHIND = 2  # the step lies between the stencil's nodes 2 and 3: nodes n - 2 .. n + 1
Node = tuple[float, float, float, float]  # tau_1 + tau_2 (body) [N, N, N m], wind speed [m/s]
Cubic = tuple[float, float, float, float]  # c0 .. c3 of c0 + c1 p + c2 p^2 + c3 p^3


class SampledLoads:
    """U_env of each plant step [N, N, N m, earth frame (NED)], from ``loads`` sampled every
    ``interval_s`` [s] (0: evaluated at every step's midpoint).

    Not re-entrant, and stateful: call :meth:`for_step` for the steps of one run in order.
    ``evaluations`` counts the evaluations of the wave part.
    """

    def __init__(self, loads: HullLoads, interval_s: float = DEFAULT_INTERVAL_S) -> None:
        self.loads = loads
        self.interval_s = finite_float(interval_s, "load_interval_s", minimum=0.0)
        self.evaluations = 0
        self._segment: int | None = None  # n: the grid interval [t_n, t_n+1) of _cubics
        self._nodes: list[Node] = []  # the stencil n - 2 .. n + 1
        self._cubics: tuple[Cubic, ...] = ()  # per channel (tau x, y, n, wind speed)

    def for_step(self, t_s: float, state: Sequence[float], dt_s: float) -> Vec3:
        """The load held over the step from ``t_s`` [s] of length ``dt_s`` [s], the step
        starting in ``state`` (x, y, psi, x_dot, y_dot, psi_dot), earth frame (NED)."""
        half = 0.5 * dt_s
        midpoint_s = t_s + half
        psi_mid = state[2] + half * state[5]
        u, v, _ = body_from_earth(state[2], (state[3], state[4], state[5]))
        if self.interval_s == 0.0:
            first, drift, wind_speed = self._waves(midpoint_s, half, state)
            waves = (first[0] + drift[0], first[1] + drift[1], first[2] + drift[2])
        else:
            position = midpoint_s / self.interval_s
            segment = math.floor(position)
            if segment != self._segment:
                self._move_to(segment, t_s, state)
            p = position - segment  # in [0, 1): nodes at p = -2, -1, 0, 1
            (a0, a1, a2, a3), (b0, b1, b2, b3), (c0, c1, c2, c3), (d0, d1, d2, d3) = \
                self._cubics
            waves = (((a3 * p + a2) * p + a1) * p + a0, ((b3 * p + b2) * p + b1) * p + b0,
                     ((c3 * p + c2) * p + c1) * p + c0)
            wind_speed = ((d3 * p + d2) * p + d1) * p + d0
        return total_earth(psi_mid, waves, ZERO, self.loads.wind_at(u, v, psi_mid, wind_speed))

    def _move_to(self, segment: int, t_s: float, state: Sequence[float]) -> None:
        """Hold the stencil of ``segment`` (its nodes n - 2 .. n + 1, evaluating only those
        not held) and the cubic through it of every channel."""
        first, held = segment - _BEHIND, self._segment
        shift = None if held is None else segment - held
        keep = self._nodes[shift:] if shift is not None and 0 < shift < _WINDOW else []
        self._nodes = keep + [self._node((first + k) * self.interval_s, t_s, state)
                              for k in range(len(keep), _WINDOW)]
        self._segment = segment
        self._cubics = tuple(cubic_through(*values) for values in zip(*self._nodes,
                                                                       strict=True))

    def _node(self, at_s: float, t_s: float, state: Sequence[float]) -> Node:
        """The node at ``at_s`` [s], predicted from ``state`` at ``t_s``: tau_1 + tau_2
        (body) [N, N, N m] and the wind speed [m/s]."""
        first, drift, wind_speed = self._waves(at_s, at_s - t_s, state)
        return first[0] + drift[0], first[1] + drift[1], first[2] + drift[2], wind_speed

    def _waves(self, at_s: float, lead_s: float, state: Sequence[float]) -> tuple:
        """tau_1, tau_2 (body) and the wind speed at time ``at_s`` [s], at the pose predicted
        ``lead_s`` [s] ahead of ``state`` at constant velocity."""
        self.evaluations += 1
        first, drift, _, wind_speed = self.loads.waves_at(
            at_s, state[0] + lead_s * state[3], state[1] + lead_s * state[4],
            state[2] + lead_s * state[5])
        return first, drift, wind_speed


def cubic_through(f_m2: float, f_m1: float, f_0: float, f_1: float) -> Cubic:
    """(c0, c1, c2, c3) of the cubic c0 + c1 p + c2 p^2 + c3 p^3 through the values at
    p = -2, -1, 0, 1: the 4-point Lagrange interpolant in power form."""
    c2 = 0.5 * (f_1 + f_m1) - f_0  # P(1) + P(-1) = 2 c0 + 2 c2
    c3 = (f_0 + 4.0 * c2 - f_m2 - f_1 + f_m1) / 6.0  # from P(-2), with c1 + c3 = (f_1 - f_m1) / 2
    return f_0, 0.5 * (f_1 - f_m1) - c3, c2, c3
