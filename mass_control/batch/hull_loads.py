"""The environmental load of N scenarios' steps (:class:`mass_sim.environment.loads.
sampled_loads.SampledLoads`), stepped together: U_env = J(psi) (tau_1 + tau_2 + tau_wind),
earth frame (NED) [N, N, N m], held over each plant step.

The wave part (tau_1 + tau_2 and the wind speed) is each scenario's own
:meth:`HullLoads.waves_at` in its array form (``parts_into``), called at the grid nodes
t_n = n Delta (every ``interval_s``, the same for all: the stencil moves at the same steps)
at the pose predicted from the step's
state at constant velocity; the 4-point Lagrange cubic through the nodes n - 2 .. n + 1
(Abramowitz and Stegun 1964, sec. 25.2, in power form: :func:`cubic_through`) and its Horner
evaluation, the wind load of Blendermann (1994) on the relative wind (Fossen 2021 sec. 10.1,
:func:`wind_force_body`) and J(psi) are column operations in the scalar code's order, so a
column equals the scalar load to rounding of the trigonometric functions. A step costs one
wave evaluation per scenario every interval_s / dt steps: docs/performance.md.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from mass_sim.environment.loads.heading_grid import PARTS
from mass_sim.environment.loads.sampled_loads import SampledLoads, cubic_through
from mass_sim.environment.loads.wind_loads import AIR_DENSITY_KG_M3, HALF_PI
from mass_sim.validation import ConfigurationError

_WINDOW = 4  # the stencil: nodes n - 2 .. n + 1, as SampledLoads
_BEHIND = 2
_CHANNELS = 4  # tau x, y, n (body) [N, N, N m], wind speed [m/s]


class _BatchWindage:
    """The windage of each scenario as columns (zero load where a scenario has none)."""

    def __init__(self, loads: Sequence[SampledLoads]) -> None:
        windages = [load.loads.windage for load in loads]
        self.present = np.asarray([w is not None for w in windages])
        self.any = bool(self.present.any())
        self.all = bool(self.present.all())
        if not self.any:
            return
        filler = next(w for w in windages if w is not None)
        used = [w if w is not None else filler for w in windages]
        self.frontal = np.asarray([w.frontal_area_m2 for w in used])
        self.lateral = np.asarray([w.lateral_area_m2 for w in used])
        self.length = np.asarray([w.length_overall_m for w in used])
        self.centroid_over_length = np.asarray([w.lateral_centroid_m / w.length_overall_m
                                                for w in used])
        self.cd_t = np.asarray([w.coefficients.cd_t for w in used])
        self.cd_l_af_0 = np.asarray([w.coefficients.cd_l_af_0 for w in used])
        self.cd_l_af_pi = np.asarray([w.coefficients.cd_l_af_pi for w in used])
        self.half_delta = np.asarray([0.5 * w.coefficients.delta for w in used])
        self.wind_to = np.asarray([load.loads.wind_direction_to_rad for load in loads])

    def force_body(self, u: np.ndarray, v: np.ndarray, psi: np.ndarray,
                   wind_speed: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """tau_wind (body, FRD) [N, N, N m] per column (:func:`wind_force_body`), None when
        no scenario has windage."""
        if not self.any:
            return None
        relative_direction = self.wind_to - psi
        u_rw = u - wind_speed * np.cos(relative_direction)  # u_rw = u - u_w
        v_rw = v - wind_speed * np.sin(relative_direction)  # v_rw = v - v_w
        speed, gamma = np.hypot(u_rw, v_rw), -np.arctan2(v_rw, u_rw)  # V_rw, gamma_rw
        angle = np.abs(gamma)
        cd_l_af = np.where(angle <= HALF_PI, self.cd_l_af_0, self.cd_l_af_pi)
        cd_l = cd_l_af * self.frontal / self.lateral  # CD_l = CD_l,AF A_F / A_L
        sin_2g = np.sin(2.0 * angle)
        den = 1.0 - self.half_delta * (1.0 - cd_l / self.cd_t) * sin_2g * sin_2g
        cx = -cd_l_af * np.cos(angle) / den  # C_X = -CD_l,AF cos(gamma) / den
        cy = self.cd_t * np.sin(angle) / den  # C_Y = CD_t sin(gamma) / den
        cn = (self.centroid_over_length - 0.18 * (angle - HALF_PI)) * cy  # C_N
        port = gamma >= 0.0  # starboard: C_Y and C_N odd in gamma
        cy, cn = np.where(port, cy, -cy), np.where(port, cn, -cn)
        q = 0.5 * AIR_DENSITY_KG_M3 * speed * speed  # q = rho_a V_rw^2 / 2
        side = q * self.lateral
        force = (q * cx * self.frontal, side * cy, side * cn * self.length)
        if self.all:
            return force
        return tuple(np.where(self.present, f, 0.0) for f in force)


class BatchHullLoads:
    """U_env of each step for the scenarios whose ``loads`` are given (None: no load there),
    all sampled on one grid of ``interval_s`` > 0 [s]."""

    def __init__(self, loads: Sequence[SampledLoads | None]) -> None:
        present = [load for load in loads if load is not None]
        intervals = {load.interval_s for load in present}
        if len(intervals) != 1 or 0.0 in intervals:
            raise ConfigurationError(f"the scenarios of a batch must share one load_interval_s "
                                     f"> 0, got {sorted(intervals)}")
        self.interval_s = intervals.pop()
        self.n = len(loads)
        self.members = np.asarray([j for j, load in enumerate(loads) if load is not None])
        self.hulls = [load.loads for load in present]
        self.windage = _BatchWindage(present)
        self._segment: int | None = None
        self._nodes = np.zeros((_WINDOW, _CHANNELS, len(present)))
        self._cubics = np.zeros((_CHANNELS, 4, len(present)))
        self._parts = np.zeros((len(present), PARTS))  # one hull's kernel output per row
        self._wind_mean = np.asarray([hull.wind_mean_mps for hull in self.hulls])
        self.evaluations = 0  # grid nodes evaluated (each: one parts_into per live scenario)

    def for_step(self, t_s: float, state: np.ndarray, dt_s: float,
                 alive: np.ndarray) -> np.ndarray:
        """The load (3, N) [N, N, N m, earth] held over the step from ``t_s`` [s] of length
        ``dt_s`` [s] from the (6, N) ``state``; the waves are evaluated where ``alive``."""
        members = self.members
        own = state[:, members]
        half = 0.5 * dt_s
        midpoint_s = t_s + half
        psi_mid = own[2] + half * own[5]
        c, s = np.cos(own[2]), np.sin(own[2])
        u, v = c * own[3] + s * own[4], -s * own[3] + c * own[4]
        position = midpoint_s / self.interval_s
        segment = math.floor(position)
        if segment != self._segment:
            self._move_to(segment, t_s, own, alive[members])
        p = position - segment  # in [0, 1): nodes at p = -2, -1, 0, 1
        k = self._cubics
        waves = ((k[:, 3] * p + k[:, 2]) * p + k[:, 1]) * p + k[:, 0]  # (channels, members)
        wind = self.windage.force_body(u, v, psi_mid, waves[3])
        body = waves[:3] if wind is None else (waves[0] + wind[0], waves[1] + wind[1],
                                               waves[2] + wind[2])
        cm, sm = np.cos(psi_mid), np.sin(psi_mid)
        load = np.zeros((3, self.n))
        load[0, members] = cm * body[0] - sm * body[1]  # J(psi) (tau_1 + tau_2 + tau_wind)
        load[1, members] = sm * body[0] + cm * body[1]
        load[2, members] = body[2]
        return load

    def _move_to(self, segment: int, t_s: float, state: np.ndarray, alive: np.ndarray) -> None:
        """Hold the stencil of ``segment`` (evaluating only the nodes not held) and each
        channel's cubic through it."""
        first, held = segment - _BEHIND, self._segment
        shift = None if held is None else segment - held
        keep = _WINDOW - shift if shift is not None and 0 < shift < _WINDOW else 0
        nodes = self._nodes
        nodes[:keep] = nodes[_WINDOW - keep:]
        for k in range(keep, _WINDOW):
            nodes[k] = self._node((first + k) * self.interval_s, t_s, state, alive)
        self._segment = segment
        self._cubics = np.stack(cubic_through(nodes[0], nodes[1], nodes[2], nodes[3]), axis=1)

    def _node(self, at_s: float, t_s: float, state: np.ndarray,
              alive: np.ndarray) -> np.ndarray:
        """The node at ``at_s`` [s] (channels, members), each scenario's pose predicted from
        ``state`` at ``t_s`` [s] at constant velocity; zero where not ``alive``."""
        self.evaluations += 1
        lead_s = at_s - t_s
        x = (state[0] + lead_s * state[3]).tolist()
        y = (state[1] + lead_s * state[4]).tolist()
        psi = (state[2] + lead_s * state[5]).tolist()
        parts = self._parts
        parts.fill(0.0)
        for j in np.flatnonzero(alive).tolist():
            self.hulls[j].parts_into(at_s, x[j], y[j], psi[j], parts[j])
        node = np.empty((_CHANNELS, len(self.hulls)))
        node[:3] = (parts[:, :3] + parts[:, 3:6]).T  # tau_1 + tau_2
        node[3] = np.where(alive, self._wind_mean + parts[:, 7], 0.0)
        return node
