"""The environmental load on the hull, in one call per evaluation: :class:`HullLoads`.

U_env = J(psi) (tau_1 + tau_2 + tau_wind), earth frame [N, N, N m], from the first-order wave
force, the slow drift (:mod:`.wave_loads`) and the wind (:mod:`.wind_loads`), at (t, x, y,
psi) and the body velocities over ground (u, v). The same call gives the wave elevation at
the body origin and the wind speed, so a loop calls it instead of ``Environment.at``.

Per step the cost is the phases, not the tables: the wave and gust phases are the rows of
``WaveField.harmonics`` and ``WindField.harmonics`` (each wave row once more a quarter period
later, for the sines) times (t, x, y, 1), one product and one cosine. Because beta_j depends
on the heading, the RAO and drift coefficient matrices are precomputed on a grid of headings
(360 nodes, every 1 deg) and interpolated linearly in psi: one product with the two nodes'
rows stacked, so the cost does not depend on the grid, only the memory (25 MB with the
drift, 7 MB without, for 200 components and 100 gusts). Interpolating the coefficients
interpolates the first-order force, and the drift node by node, so the drift's time mean at
any heading is sum a^2 D with D interpolated the same way. Cost and error measured:
docs/environment.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mass_sim.environment.directions import going_to
from mass_sim.environment.loads.tables import TWO_PI, DriftTable, ForceRaoTable
from mass_sim.environment.loads.wave_loads import drift_coefficients, first_order_coefficients
from mass_sim.environment.loads.wind_loads import Windage, wind_force_body
from mass_sim.environment.realization import Environment
from mass_sim.environment.waves import WaveField
from mass_sim.environment.wind import WindField
from mass_sim.kinematics import Vec3, earth_from_body
from mass_sim.validation import ConfigurationError

HEADING_NODES = 360  # every 1 deg
ZERO: Vec3 = (0.0, 0.0, 0.0)
_LINEAR_ROWS = 5  # zeta, gust, tau_1 surge, sway, yaw
_DRIFT_ROWS = 6  # P surge, sway, yaw, Q surge, sway, yaw


def _heading_matrix(waves: WaveField, wind: WindField, force_rao: ForceRaoTable | None,
                    drift: DriftTable | None, heading_nodes: int) -> np.ndarray:
    """Per heading node psi_m = 2 pi m / nodes (m = 0..nodes, the last repeating the first),
    the rows that, times [cos theta | sin theta | cos gust], give zeta, the gust, tau_1
    (surge, sway, yaw) and, with a drift table, the sums P cos, Q cos, P sin, Q sin."""
    n = len(waves)
    nodes_psi = np.arange(heading_nodes + 1) * (TWO_PI / heading_nodes)
    per_node = _LINEAR_ROWS + (0 if drift is None else 2 * _DRIFT_ROWS)
    matrix = np.zeros((heading_nodes + 1, per_node, 2 * n + len(wind.omega_rad_s)))
    matrix[:, 0, :n] = waves.amplitude_m  # zeta = sum a cos(theta)
    matrix[:, 1, 2 * n:] = wind.amplitude_mps  # gust = sum a cos(omega t + phi)
    if force_rao is not None and n:
        matrix[:, 2:_LINEAR_ROWS, :2 * n] = first_order_coefficients(waves, force_rao, nodes_psi)
    if drift is not None and n:
        newman = drift_coefficients(waves, drift, nodes_psi)  # (nodes, [P; Q], n)
        matrix[:, _LINEAR_ROWS:_LINEAR_ROWS + _DRIFT_ROWS, :n] = newman
        matrix[:, _LINEAR_ROWS + _DRIFT_ROWS:, n:2 * n] = newman
    return matrix


def _newman_signs(per_node: int) -> np.ndarray:
    """(6, 2 per_node): times the squared sums of two nodes, |P e^{i theta}|^2 -
    |Q e^{i theta}|^2 per dof, node 0 then node 1."""
    signs = np.zeros((2, 3, 2, per_node))  # (node, dof, node, row)
    for node in range(2):
        for dof in range(3):
            for start, sign in ((0, 1.0), (3, -1.0), (6, 1.0), (9, -1.0)):
                signs[node, dof, node, _LINEAR_ROWS + start + dof] = sign
    return signs.reshape(6, 2 * per_node)


def total_earth(psi_rad: float, wave: Vec3, drift: Vec3, wind: Vec3) -> Vec3:
    """J(psi) (tau_1 + tau_2 + tau_wind): the body-frame parts summed, in the earth frame."""
    return earth_from_body(psi_rad, (wave[0] + drift[0] + wind[0], wave[1] + drift[1] + wind[1],
                                     wave[2] + drift[2] + wind[2]))


@dataclass(frozen=True)
class LoadSample:
    """One evaluation, for logging: the parts (body frame, FRD) and their sum (earth, NED).

    Loads [N, N, N m]; ``wave_elevation_m`` at the body origin, ``wind_speed_mps`` at the
    wind reference height (over ground, not relative).
    """

    wave_first_order_body: Vec3
    wave_drift_body: Vec3
    wind_body: Vec3
    total_earth: Vec3
    wave_elevation_m: float
    wind_speed_mps: float


class HullLoads:
    """Waves, drift and wind on one hull in one realised environment, per step.

    ``force_rao``, ``drift`` (tables at the run's scale, :mod:`.tables`) and ``windage``
    (:class:`Windage`, at the run's scale) are each optional: a missing one contributes
    zero. Not re-entrant: each call reuses the object's buffers.
    """

    def __init__(self, waves: WaveField, wind: WindField, force_rao: ForceRaoTable | None = None,
                 drift: DriftTable | None = None, windage: Windage | None = None,
                 heading_nodes: int = HEADING_NODES) -> None:
        if isinstance(heading_nodes, bool) or not isinstance(heading_nodes, int) \
                or heading_nodes < 4:
            raise ConfigurationError(f"parameter 'heading_nodes' must be an integer >= 4, "
                                     f"got {heading_nodes!r}")
        n, gusts = len(waves), len(wind.omega_rad_s)
        wave_rows = waves.harmonics.rows
        sine_rows = wave_rows.copy()
        sine_rows[:, 3] -= 0.5 * math.pi  # sin(theta) = cos(theta - pi/2)
        rows = np.vstack((wave_rows, sine_rows, wind.harmonics.rows))
        # Stored as (4, columns): (t, x, y, 1) @ rows^T is twice as fast as rows @ (t, x, y, 1).
        self._rows_t = np.ascontiguousarray(rows.T)
        self._point = np.ones(4)  # (t, x, y, 1)
        self._phases = np.empty(len(rows))  # theta, then cos[theta; theta - pi/2; gust]

        matrix = _heading_matrix(waves, wind, force_rao, drift, heading_nodes)
        per_node = matrix.shape[1]
        # Two adjacent nodes' rows as one matrix (a view): one product per call.
        self._pairs = [matrix[m:m + 2].reshape(2 * per_node, -1) for m in range(heading_nodes)]
        self._rows_per_node = per_node
        self._sums = np.empty(2 * per_node)
        self._newman_signs = None if drift is None else _newman_signs(per_node)
        self._nodes_per_rad = heading_nodes / TWO_PI
        self._last_node = heading_nodes - 1
        self._windage = windage
        self._wind_mean_mps = wind.mean_speed_mps
        self._wind_to_rad = going_to(wind.direction_from_rad)
        self.components = n
        self.gusts = gusts

    @property
    def windage(self) -> Windage | None:
        """The hull above water (None: no wind load)."""
        return self._windage

    @property
    def wind_direction_to_rad(self) -> float:
        """The direction the mean wind blows TO (NED) [rad]."""
        return self._wind_to_rad

    @classmethod
    def from_environment(cls, environment: Environment, force_rao: ForceRaoTable | None = None,
                         drift: DriftTable | None = None, windage: Windage | None = None,
                         heading_nodes: int = HEADING_NODES) -> HullLoads:
        """The loads in the waves and wind of ``environment`` (its run's scale)."""
        return cls(environment.waves, environment.wind, force_rao, drift, windage, heading_nodes)

    def waves_at(self, t_s: float, x_m: float, y_m: float,
                 psi_rad: float) -> tuple[Vec3, Vec3, float, float]:
        """The parts that depend on time and pose only: tau_1, tau_2 (body, FRD) [N, N, N m],
        the wave elevation zeta [m] at the body origin and the wind speed [m/s] at the
        reference height (mean + gust), at time ``t_s`` [s], body origin (``x_m``, ``y_m``)
        [m, NED] and heading ``psi_rad``."""
        point = self._point
        point[0] = t_s
        point[1] = x_m
        point[2] = y_m
        phases = self._phases
        np.dot(point, self._rows_t, out=phases)
        np.cos(phases, out=phases)
        position = (psi_rad % TWO_PI) * self._nodes_per_rad
        node = min(int(position), self._last_node)  # psi % 2 pi may round up to 2 pi
        w = position - node
        v = 1.0 - w
        sums = self._sums
        np.dot(self._pairs[node], phases, out=sums)  # both nodes' rows
        values = sums.tolist()
        zeta, gust, x0, y0, n0 = values[:_LINEAR_ROWS]
        other = self._rows_per_node
        x1, y1, n1 = values[other + 2:other + _LINEAR_ROWS]
        wave = (v * x0 + w * x1, v * y0 + w * y1, v * n0 + w * n1)
        drift = ZERO
        if self._newman_signs is not None:
            np.multiply(sums, sums, out=sums)
            dx0, dy0, dn0, dx1, dy1, dn1 = (self._newman_signs @ sums).tolist()
            drift = (v * dx0 + w * dx1, v * dy0 + w * dy1, v * dn0 + w * dn1)
        return wave, drift, zeta, self._wind_mean_mps + gust

    def wind_at(self, u_mps: float, v_mps: float, psi_rad: float, wind_speed_mps: float) -> Vec3:
        """tau_wind (body, FRD) [N, N, N m] of the wind speed ``wind_speed_mps`` [m/s] (over
        ground) on a hull at heading ``psi_rad`` moving at ``u_mps``, ``v_mps`` [m/s]
        (zero without windage)."""
        if self._windage is None:
            return ZERO
        return wind_force_body(u_mps, v_mps, psi_rad, wind_speed_mps, self._wind_to_rad,
                               self._windage)

    def force_earth(self, t_s: float, x_m: float, y_m: float, psi_rad: float, u_mps: float,
                    v_mps: float) -> Vec3:
        """U_env = J(psi) (tau_1 + tau_2 + tau_wind), earth frame [N, N, N m].

        At time ``t_s`` [s], body origin (``x_m``, ``y_m``) [m, NED], heading ``psi_rad`` and
        body velocities over ground ``u_mps``, ``v_mps`` [m/s]: the plant's U_d.
        """
        wave, drift, _, wind_speed = self.waves_at(t_s, x_m, y_m, psi_rad)
        return total_earth(psi_rad, wave, drift, self.wind_at(u_mps, v_mps, psi_rad,
                                                               wind_speed))

    def sample(self, t_s: float, x_m: float, y_m: float, psi_rad: float, u_mps: float,
               v_mps: float) -> LoadSample:
        """The same evaluation as :meth:`force_earth`, with its parts, for logging."""
        wave, drift, zeta, wind_speed = self.waves_at(t_s, x_m, y_m, psi_rad)
        wind = self.wind_at(u_mps, v_mps, psi_rad, wind_speed)
        return LoadSample(wave, drift, wind, total_earth(psi_rad, wave, drift, wind), zeta,
                          wind_speed)
