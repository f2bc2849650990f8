"""The environmental load on the hull, in one call per evaluation: :class:`HullLoads`.

U_env = J(psi) (tau_1 + tau_2 + tau_wind), earth frame [N, N, N m], from the first-order wave
force, the slow drift (:mod:`.wave_loads`) and the wind (:mod:`.wind_loads`), at (t, x, y,
psi) and the body velocities over ground (u, v). The same call gives the wave elevation at
the body origin and the wind speed, so a loop calls it instead of ``Environment.at``.

Per call the cost is the phases, not the tables: each wave component's phase (a row of
``WaveField.harmonics`` times (t, x, y, 1)), its cosine and sine, and each gust's cosine.
Because beta_j depends on the heading, the RAO and drift coefficients are precomputed on a
grid of headings (360 nodes, every 1 deg) and interpolated linearly in psi
(:mod:`.heading_grid`, compiled), so the cost does not depend on the grid, only the memory
(7 MB with the drift, 3.5 MB without, for 200 components). Interpolating the coefficients
interpolates the first-order force, and the drift node by node, so the drift's time mean at
any heading is sum a^2 D with D interpolated the same way. Cost and error measured:
docs/environment.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mass_sim.environment.directions import going_to
from mass_sim.environment.loads.heading_grid import PARTS, harmonic_rows, tabulate, wave_parts
from mass_sim.environment.loads.tables import TWO_PI, DriftTable, ForceRaoTable
from mass_sim.environment.loads.wave_loads import drift_coefficients, first_order_coefficients
from mass_sim.environment.loads.wind_loads import WINDAGE_VALUES, Windage, wind_force_body
from mass_sim.environment.realization import Environment
from mass_sim.environment.waves import WaveField
from mass_sim.environment.wind import WindField
from mass_sim.kinematics import Vec3, earth_from_body
from mass_sim.validation import ConfigurationError

HEADING_NODES = 360  # every 1 deg
ZERO: Vec3 = (0.0, 0.0, 0.0)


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
        nodes_psi = np.arange(heading_nodes + 1) * (TWO_PI / heading_nodes)
        first_order = None if force_rao is None or not n else \
            first_order_coefficients(waves, force_rao, nodes_psi)
        newman = None if drift is None or not n else drift_coefficients(waves, drift, nodes_psi)
        self._table = tabulate(first_order, newman, n, heading_nodes)
        self._harmonics = harmonic_rows(waves.harmonics.rows, waves.amplitude_m,
                                        wind.harmonics.rows, wind.amplitude_mps)
        self._parts = np.empty(PARTS)
        self._windage = windage
        self._wind_mean_mps = wind.mean_speed_mps
        self._wind_to_rad = going_to(wind.direction_from_rad)
        self._wind = np.concatenate([
            [self._wind_mean_mps, self._wind_to_rad, float(windage is not None)],
            np.zeros(WINDAGE_VALUES) if windage is None else windage.values])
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
        parts = self._parts
        self.parts_into(t_s, x_m, y_m, psi_rad, parts)
        x1, y1, n1, x2, y2, n2, zeta, gust = parts.tolist()
        wave, drift = (x1, y1, n1), (x2, y2, n2)
        return wave, drift, zeta, self._wind_mean_mps + gust

    def parts_into(self, t_s: float, x_m: float, y_m: float, psi_rad: float,
                   out: np.ndarray) -> None:
        """The same parts as :meth:`waves_at`, written into ``out`` (8,) as tau_1, tau_2,
        zeta and the gust alone (without the mean wind speed): for callers that keep arrays."""
        wave_parts(t_s, x_m, y_m, psi_rad, self._harmonics, self._table, out)

    @property
    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """What the compiled per-step load (:mod:`.sampled_loads`) reads: the harmonics
        (:func:`harmonic_rows`), the heading-grid table (:func:`tabulate`) and the wind
        (mean speed [m/s], direction TO [rad], 1 with windage or 0, then
        :attr:`Windage.values`)."""
        return self._harmonics, self._table, self._wind

    @property
    def wind_mean_mps(self) -> float:
        """The mean wind speed at the reference height [m/s]."""
        return self._wind_mean_mps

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
