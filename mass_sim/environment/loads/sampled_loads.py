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
order (offline, the plant node, lockstep or realtime) applies the same loads. A step is
one compiled call (numba: :func:`load_of_step`, which keeps the stencil in a small array),
so the interpreter pays one call per step, not the arithmetic. Errors and cost measured:
docs/environment.md, "Sampled, not per step".
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numba
import numpy as np

from mass_sim.environment.loads.heading_grid import PARTS, wave_parts
from mass_sim.environment.loads.hull_loads import HullLoads
from mass_sim.environment.loads.wind_loads import force_of
from mass_sim.kinematics import Vec3
from mass_sim.validation import finite_float

DEFAULT_INTERVAL_S = 0.005
_WINDOW = 4  # the stencil: 4 nodes
_BEHIND = 2  # the step lies between the stencil's nodes 2 and 3: nodes n - 2 .. n + 1
_CHANNELS = 4  # tau_1 + tau_2 (body: surge, sway, yaw) [N, N, N m], wind speed [m/s]
Cubic = tuple[float, float, float, float]  # c0 .. c3 of c0 + c1 p + c2 p^2 + c3 p^3

# The layout of a SampledLoads' memory (one float array, so that a step is one cheap call):
_SEGMENT = 0  # n: the grid interval [t_n, t_n+1) of the held stencil
_HELD = 1  # 1.0 once a stencil is held
_EVALUATIONS = 2  # wave-part evaluations so far
_NODES = 3  # node k (n - 2 + k), channel c at _NODES + _CHANNELS k + c
_CUBICS = _NODES + _WINDOW * _CHANNELS  # channel c, coefficient i at _CUBICS + 4 c + i
_PARTS = _CUBICS + 4 * _CHANNELS  # the wave kernel's output (heading_grid.PARTS)
MEMORY = _PARTS + PARTS
# The layout of HullLoads.arrays' wind array:
_WIND_MEAN, _WIND_TO, _HAS_WINDAGE, _WINDAGE = 0, 1, 2, 3


class SampledLoads:
    """U_env of each plant step [N, N, N m, earth frame (NED)], from ``loads`` sampled every
    ``interval_s`` [s] (0: evaluated at every step's midpoint).

    Not re-entrant, and stateful: call :meth:`for_step` for the steps of one run in order.
    ``evaluations`` counts the evaluations of the wave part.
    """

    def __init__(self, loads: HullLoads, interval_s: float = DEFAULT_INTERVAL_S) -> None:
        self.loads = loads
        self.interval_s = finite_float(interval_s, "load_interval_s", minimum=0.0)
        self._memory = np.zeros(MEMORY)
        self._harmonics, self._table, self._wind = loads.arrays
        # Load the compiled step now (once a process, from numba's cache) on a scratch
        # stencil, so that no step of a realtime run pays it.
        load_of_step(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1e-3, self.interval_s, np.zeros(MEMORY),
                     self._harmonics, self._table, self._wind)

    @property
    def evaluations(self) -> int:
        """The wave part's evaluations so far (grid nodes, or steps with interval 0)."""
        return evaluations_in(self._memory)

    def for_step(self, t_s: float, state: Sequence[float], dt_s: float) -> Vec3:
        """The load held over the step from ``t_s`` [s] of length ``dt_s`` [s], the step
        starting in ``state`` (x, y, psi, x_dot, y_dot, psi_dot), earth frame (NED)."""
        return load_of_step(t_s, state[0], state[1], state[2], state[3], state[4], state[5],
                            dt_s, self.interval_s, self._memory, self._harmonics, self._table,
                            self._wind)


def evaluations_in(memory: np.ndarray) -> int:
    """The wave part's evaluations recorded in a step load's ``memory`` (:data:`MEMORY`)."""
    return int(memory[_EVALUATIONS])


@numba.njit(cache=True, nogil=True)
def load_of_step(t_s: float, x: float, y: float, psi: float, x_dot: float, y_dot: float,
                 r: float, dt_s: float, interval_s: float, memory: np.ndarray,
                 harmonics: np.ndarray, table: np.ndarray, wind: np.ndarray) -> Vec3:
    """:meth:`SampledLoads.for_step` on the stencil held in ``memory`` (:data:`MEMORY`) and
    the hull's :attr:`HullLoads.arrays`; the state (x, y, psi, x_dot, y_dot, psi_dot) is
    [m, m, rad, m/s, m/s, rad/s], NED."""
    half = 0.5 * dt_s
    midpoint_s = t_s + half
    psi_mid = psi + half * r
    if interval_s == 0.0:
        _node_into(memory, _NODES, midpoint_s, half, x, y, psi, x_dot, y_dot, r, harmonics,
                   table, wind[_WIND_MEAN])
        surge, sway, yaw = memory[_NODES], memory[_NODES + 1], memory[_NODES + 2]
        wind_speed = memory[_NODES + 3]
    else:
        position = midpoint_s / interval_s
        segment = math.floor(position)
        if memory[_HELD] == 0.0 or segment != memory[_SEGMENT]:
            _move_to(memory, segment, t_s, interval_s, x, y, psi, x_dot, y_dot, r, harmonics,
                     table, wind[_WIND_MEAN])
        p = position - segment  # in [0, 1): nodes at p = -2, -1, 0, 1
        surge = _horner(memory, 0, p)
        sway = _horner(memory, 1, p)
        yaw = _horner(memory, 2, p)
        wind_speed = _horner(memory, 3, p)
    if wind[_HAS_WINDAGE] != 0.0:
        c, s = math.cos(psi), math.sin(psi)
        u = c * x_dot + s * y_dot  # J(psi)^T eta_dot: the body velocities over ground
        v = -s * x_dot + c * y_dot
        w_x, w_y, w_n = force_of(u, v, psi_mid, wind_speed, wind[_WIND_TO], wind[_WINDAGE:])
        surge, sway, yaw = surge + w_x, sway + w_y, yaw + w_n
    c_mid, s_mid = math.cos(psi_mid), math.sin(psi_mid)
    # J(psi) (tau_1 + tau_2 + tau_wind), Eq. 1
    return (c_mid * surge - s_mid * sway, s_mid * surge + c_mid * sway, yaw)


@numba.njit(cache=True, nogil=True)
def _horner(memory: np.ndarray, channel: int, p: float) -> float:
    """The held cubic of ``channel`` at ``p``."""
    k = _CUBICS + 4 * channel
    return ((memory[k + 3] * p + memory[k + 2]) * p + memory[k + 1]) * p + memory[k]


@numba.njit(cache=True, nogil=True)
def _move_to(memory: np.ndarray, segment: int, t_s: float, interval_s: float, x: float,
             y: float, psi: float, x_dot: float, y_dot: float, r: float,
             harmonics: np.ndarray, table: np.ndarray, wind_mean_mps: float) -> None:
    """Hold the stencil of ``segment`` (its nodes n - 2 .. n + 1, evaluating only those
    not held) and the cubic through it of every channel."""
    keep = 0
    if memory[_HELD] != 0.0:
        shift = segment - int(memory[_SEGMENT])
        if 0 < shift < _WINDOW:
            keep = _WINDOW - shift
    for k in range(keep):  # the held nodes n - 2 + shift .. move down
        for channel in range(_CHANNELS):
            memory[_NODES + _CHANNELS * k + channel] = \
                memory[_NODES + _CHANNELS * (k + _WINDOW - keep) + channel]
    first = segment - _BEHIND
    for k in range(keep, _WINDOW):
        at_s = (first + k) * interval_s
        _node_into(memory, _NODES + _CHANNELS * k, at_s, at_s - t_s, x, y, psi, x_dot, y_dot,
                   r, harmonics, table, wind_mean_mps)
    memory[_SEGMENT] = segment
    memory[_HELD] = 1.0
    for channel in range(_CHANNELS):
        node = _NODES + channel
        cubic = cubic_through(memory[node], memory[node + _CHANNELS],
                              memory[node + 2 * _CHANNELS], memory[node + 3 * _CHANNELS])
        for i in range(4):
            memory[_CUBICS + 4 * channel + i] = cubic[i]


@numba.njit(cache=True, nogil=True)
def _node_into(memory: np.ndarray, offset: int, at_s: float, lead_s: float, x: float,
               y: float, psi: float, x_dot: float, y_dot: float, r: float,
               harmonics: np.ndarray, table: np.ndarray, wind_mean_mps: float) -> None:
    """The node at ``at_s`` [s] into ``memory[offset:offset + 4]``: tau_1 + tau_2 (body)
    [N, N, N m] and the wind speed [m/s], at the pose predicted ``lead_s`` [s] ahead of
    the state at constant velocity."""
    memory[_EVALUATIONS] += 1.0
    parts = memory[_PARTS:_PARTS + PARTS]
    wave_parts(at_s, x + lead_s * x_dot, y + lead_s * y_dot, psi + lead_s * r, harmonics,
               table, parts)
    memory[offset] = parts[0] + parts[3]
    memory[offset + 1] = parts[1] + parts[4]
    memory[offset + 2] = parts[2] + parts[5]
    memory[offset + 3] = wind_mean_mps + parts[7]


@numba.njit(cache=True, nogil=True)
def cubic_through(f_m2: float, f_m1: float, f_0: float, f_1: float) -> Cubic:
    """(c0, c1, c2, c3) of the cubic c0 + c1 p + c2 p^2 + c3 p^3 through the values at
    p = -2, -1, 0, 1: the 4-point Lagrange interpolant in power form (floats, or arrays
    elementwise)."""
    c2 = 0.5 * (f_1 + f_m1) - f_0  # P(1) + P(-1) = 2 c0 + 2 c2
    c3 = (f_0 + 4.0 * c2 - f_m2 - f_1 + f_m1) / 6.0  # from P(-2), with c1 + c3 = (f_1 - f_m1) / 2
    return f_0, 0.5 * (f_1 - f_m1) - c3, c2, c3
