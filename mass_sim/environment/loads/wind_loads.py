"""Wind loads on the hull above water: Blendermann's (1994) coefficients on the relative wind.

tau_wind = q [C_X A_F, C_Y A_L, C_N A_L L_oa], q = rho_a V_rw^2 / 2, body frame (FRD),
with V_rw and the angle of attack gamma_rw of the relative wind (:mod:`.relative_motion`)
and, in the compact form of Fossen 2021 sec. 10.1.2 (as MSS ``blendermann94`` writes it),

    C_X = -CD_l,AF(gamma) cos(gamma) / den,   C_Y = CD_t sin(gamma) / den,
    C_N = (s_L / L_oa - 0.18 (gamma - pi/2)) C_Y,
    den = 1 - delta/2 (1 - CD_l / CD_t) sin^2(2 gamma),   CD_l = CD_l,AF(gamma) A_F / A_L,

CD_l,AF(gamma) = CD_l,AF(0) for |gamma| <= pi/2 (wind from ahead) and CD_l,AF(pi) beyond.
The formulas hold for gamma in [0, pi] (wind from port); a wind from starboard is their
mirror image, C_Y and C_N odd and C_X even in gamma. Blendermann's kappa enters only the
roll moment C_K, which a 3-DOF model has not, so it is not transcribed.

s_L is the longitudinal position of the centroid of A_L, forward of the main section
(midships) positive: in a beam wind C_N = (s_L / L_oa) CD_t, the moment of the side force
acting at s_L, and the centre of effort moves to the windward end as the wind turns ahead
(the -0.18 (gamma - pi/2) term).

Compiled (numba), so that the plant's per-step load (:mod:`.sampled_loads`) calls it
without the interpreter; :class:`Windage` hands the kernels its numbers as one array
(:attr:`Windage.values`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from mass_sim.environment.loads.relative_motion import relative_wind
from mass_sim.environment.scaling import FroudeScale
from mass_sim.kinematics import Vec3
from mass_sim.validation import ConfigurationError, finite_float

AIR_DENSITY_KG_M3 = 1.225
HALF_PI = 0.5 * math.pi


@dataclass(frozen=True)
class BlendermannCoefficients:
    """Blendermann's (1994) parameters of a vessel type (dimensionless).

    ``cd_t``: transverse drag CD_t (beam wind, on A_L); ``cd_l_af_0``, ``cd_l_af_pi``: the
    longitudinal drag on A_F in head (gamma = 0) and following (gamma = pi) wind;
    ``delta``: the cross-force parameter.
    """

    cd_t: float
    cd_l_af_0: float
    cd_l_af_pi: float
    delta: float

    def __post_init__(self) -> None:
        """Validate: every parameter > 0."""
        for name in ("cd_t", "cd_l_af_0", "cd_l_af_pi", "delta"):
            finite_float(getattr(self, name), name, strictly_positive=True)


# Blendermann (1994), Table 1, as Fossen 2021 sec. 10.1.2 tabulates it and MSS
# blendermann94.m (BDATA, rows 6, 9, 11, 13, 17) transcribes it: CD_t, CD_l,AF(0),
# CD_l,AF(pi), delta. No tug is among Blendermann's vessel types.
BLENDERMANN_VESSELS = {
    "diving_support_vessel": BlendermannCoefficients(0.90, 0.60, 0.80, 0.55),
    "fishing_vessel": BlendermannCoefficients(0.95, 0.70, 0.70, 0.40),
    "offshore_supply_vessel": BlendermannCoefficients(0.90, 0.55, 0.80, 0.55),
    "research_vessel": BlendermannCoefficients(0.85, 0.55, 0.65, 0.60),
    "tender": BlendermannCoefficients(0.85, 0.55, 0.55, 0.65),
}


def blendermann_vessel(name: str) -> BlendermannCoefficients:
    """The coefficients of the vessel type ``name`` (a key of :data:`BLENDERMANN_VESSELS`)."""
    if name not in BLENDERMANN_VESSELS:
        raise ConfigurationError(f"parameter 'vessel_type' must be one of "
                                 f"{sorted(BLENDERMANN_VESSELS)}, got {name!r}")
    return BLENDERMANN_VESSELS[name]


@dataclass(frozen=True)
class Windage:
    """The hull above water: projected areas, length and the lateral centroid.

    ``frontal_area_m2`` A_F and ``lateral_area_m2`` A_L [m^2], ``length_overall_m`` L_oa
    [m], ``lateral_centroid_m`` s_L [m] (forward of midships positive) and the vessel
    type's :class:`BlendermannCoefficients`. At the run's scale (:meth:`scaled`).
    """

    frontal_area_m2: float
    lateral_area_m2: float
    length_overall_m: float
    lateral_centroid_m: float
    coefficients: BlendermannCoefficients

    def __post_init__(self) -> None:
        """Validate: areas and length > 0, a finite centroid."""
        for name in ("frontal_area_m2", "lateral_area_m2", "length_overall_m"):
            finite_float(getattr(self, name), name, strictly_positive=True)
        finite_float(self.lateral_centroid_m, "lateral_centroid_m")

    def scaled(self, scale: FroudeScale) -> Windage:
        """The same hull at model scale: areas / lambda^2, lengths / lambda (with the
        Froude-scaled wind, forces then scale as lambda^-3 and the moment as lambda^-4; the
        coefficients are kept, Reynolds effects ignored)."""
        return Windage(self.frontal_area_m2 / scale.scale**2,
                       self.lateral_area_m2 / scale.scale**2,
                       scale.length(self.length_overall_m), scale.length(self.lateral_centroid_m),
                       self.coefficients)

    @property
    def values(self) -> np.ndarray:
        """A_F, A_L, L_oa, s_L and CD_t, CD_l,AF(0), CD_l,AF(pi), delta as one array, in
        the order the compiled kernels read (:data:`WINDAGE_VALUES` long)."""
        c = self.coefficients
        return np.array([self.frontal_area_m2, self.lateral_area_m2, self.length_overall_m,
                         self.lateral_centroid_m, c.cd_t, c.cd_l_af_0, c.cd_l_af_pi, c.delta])


# The order of Windage.values, as the kernels read it.
_FRONTAL, _LATERAL, _LENGTH, _CENTROID, _CD_T, _CD_L_AF_0, _CD_L_AF_PI, _DELTA = range(8)
WINDAGE_VALUES = 8


def wind_coefficients(gamma_rw: float, windage: Windage) -> Vec3:
    """(C_X, C_Y, C_N) of Blendermann (1994) at the angle of attack ``gamma_rw`` [rad]."""
    return coefficients_of(gamma_rw, windage.values)


def wind_force_body(u_mps: float, v_mps: float, psi_rad: float, wind_speed_mps: float,
                    wind_direction_to_rad: float, windage: Windage) -> Vec3:
    """tau_wind = q (C_X A_F, C_Y A_L, C_N A_L L_oa), body frame (FRD) [N, N, N m].

    q = rho_a V_rw^2 / 2 with rho_a = 1.225 kg/m^3 and the relative wind of a vessel with
    velocities ``u_mps``, ``v_mps`` over ground and heading ``psi_rad`` in a wind of
    ``wind_speed_mps`` blowing TO ``wind_direction_to_rad`` (NED).
    """
    return force_of(u_mps, v_mps, psi_rad, wind_speed_mps, wind_direction_to_rad,
                    windage.values)


@numba.njit(cache=True, nogil=True)
def coefficients_of(gamma_rw: float, values: np.ndarray) -> Vec3:
    """:func:`wind_coefficients` of the windage ``values`` (:attr:`Windage.values`)."""
    angle = abs(gamma_rw)  # the formulas are for [0, pi]; starboard is their mirror
    cd_l_af = values[_CD_L_AF_0] if angle <= HALF_PI else values[_CD_L_AF_PI]
    cd_l = cd_l_af * values[_FRONTAL] / values[_LATERAL]  # CD_l = CD_l,AF A_F/A_L
    sin_2g = math.sin(2.0 * angle)
    den = 1.0 - 0.5 * values[_DELTA] * (1.0 - cd_l / values[_CD_T]) * sin_2g * sin_2g
    cx = -cd_l_af * math.cos(angle) / den  # C_X = -CD_l,AF cos(gamma) / den
    cy = values[_CD_T] * math.sin(angle) / den  # C_Y = CD_t sin(gamma) / den
    cn = (values[_CENTROID] / values[_LENGTH]
          - 0.18 * (angle - HALF_PI)) * cy  # C_N = (s_L/L_oa - 0.18 (gamma - pi/2)) C_Y
    if gamma_rw < 0.0:
        return (cx, -cy, -cn)
    return (cx, cy, cn)


@numba.njit(cache=True, nogil=True)
def force_of(u_mps: float, v_mps: float, psi_rad: float, wind_speed_mps: float,
             wind_direction_to_rad: float, values: np.ndarray) -> Vec3:
    """:func:`wind_force_body` of the windage ``values`` (:attr:`Windage.values`)."""
    speed, gamma = relative_wind(u_mps, v_mps, psi_rad, wind_speed_mps, wind_direction_to_rad)
    cx, cy, cn = coefficients_of(gamma, values)
    q = 0.5 * AIR_DENSITY_KG_M3 * speed * speed  # q = rho_a V_rw^2 / 2
    side = q * values[_LATERAL]
    return (q * cx * values[_FRONTAL], side * cy, side * cn * values[_LENGTH])
