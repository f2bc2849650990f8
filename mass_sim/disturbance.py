"""External disturbances U_d acting on the ship, as earth-frame generalized forces.

Any model implements :class:`Disturbance`: ``force_earth(t_s, psi, eta_dot)`` returns
U_d = (F_x [N], F_y [N], tau_psi [N m]) in the earth frame at time ``t_s`` [s]. The plant
evaluates it at every RK4 stage, compiled: each model also describes itself as the array
:attr:`Disturbance.parameters` that :func:`force_of` (numba) reads, so a new model is a new
kind there. The sea's loads are not disturbances: the plant holds them over each step
(:mod:`mass_sim.plant`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Protocol

import numba
import numpy as np

from mass_sim.kinematics import Vec3
from mass_sim.validation import ConfigurationError, one_of, require_keys
from mass_sim.vessel import VesselParameters

# The layout of Disturbance.parameters, as force_of reads it.
_KIND, _INERTIA_SCALING, _ROTATION_SIGN, _M11, _M22, _M23, _M32, _M33 = range(8)
NONE_KIND, PAPER_KIND = 0.0, 1.0
PARAMETERS = 8


class Disturbance(Protocol):
    """An earth-frame disturbance force model."""

    parameters: np.ndarray  # what force_of reads (PARAMETERS doubles)

    def force_earth(self, t_s: float, psi: float, eta_dot: Vec3) -> Vec3:
        """U_d [N, N, N m] at time ``t_s`` [s], yaw ``psi`` [rad], earth velocity ``eta_dot``."""
        ...


class NoDisturbance:
    """U_d = 0: calm water, for tests of the nominal closed loop."""

    parameters = np.zeros(PARAMETERS)  # kind NONE_KIND

    def force_earth(self, t_s: float, psi: float, eta_dot: Vec3) -> Vec3:
        """Always zero."""
        return (0.0, 0.0, 0.0)


class PaperDisturbance:
    """Eq. 29: Gamma from the body velocities, mapped to U_d as docs/model-and-laws.md says.

    Gamma_u = 0.1 v^3 + 0.06 u + 0.01 sin t, Gamma_v = u v + 0.1 u + 0.01 sin t,
    Gamma_r = 0.4 u r + v^2 + 0.01 sin t.

    ``inertia_scaling=False`` (preset ``paper``): U_d = R Gamma (Gamma read as a force).
    ``inertia_scaling=True`` (preset ``paper_literal``): U_d = M R Gamma with the
    constant, non-symmetric M of Sec. 6 (the only place m32 enters).

    ``frame`` chooses R: ``transpose`` (default): R = J(psi)^T, exactly as Eq. 2 and the spec
    print it; ``body``: R = J(psi), Gamma taken as the body-frame quantity it is computed from
    (body velocities) and rotated into the earth frame (docs/decisions.md).
    """

    def __init__(self, vessel: VesselParameters, inertia_scaling: bool,
                 frame: str = "transpose") -> None:
        self.inertia_scaling = inertia_scaling
        self.frame = one_of(frame, "disturbance.frame", DISTURBANCE_FRAMES)
        rotation_sign = 1.0 if frame == "transpose" else -1.0
        m = vessel
        self.parameters = np.array([PAPER_KIND, float(inertia_scaling), rotation_sign, m.m11,
                                    m.m22, m.m23, m.m32, m.m33])

    def gamma(self, t_s: float, u: float, v: float, r: float) -> Vec3:
        """Gamma of Eq. 29 at body velocities u, v [m/s], r [rad/s] and time ``t_s`` [s]."""
        return gamma_of(t_s, u, v, r)

    def force_earth(self, t_s: float, psi: float, eta_dot: Vec3) -> Vec3:
        """U_d = R Gamma, or M R Gamma with ``inertia_scaling`` (R: see ``frame``)."""
        return force_of(self.parameters, t_s, psi, eta_dot[0], eta_dot[1], eta_dot[2])


_compiled = numba.njit(cache=True, nogil=True)


@_compiled
def gamma_of(t_s: float, u: float, v: float, r: float) -> Vec3:
    """Gamma of Eq. 29 at body velocities u, v [m/s], r [rad/s] and time ``t_s`` [s]."""
    wave = 0.01 * math.sin(t_s)
    return (0.1 * v * v * v + 0.06 * u + wave,
            u * v + 0.1 * u + wave,
            0.4 * u * r + v * v + wave)


@_compiled
def force_of(parameters: np.ndarray, t_s: float, psi: float, xd: float, yd: float,
             r: float) -> Vec3:
    """U_d [N, N, N m, earth] of the model described by ``parameters``
    (:attr:`Disturbance.parameters`) at time ``t_s`` [s], yaw ``psi`` [rad] and earth
    velocities (``xd``, ``yd`` [m/s], ``r`` [rad/s])."""
    if parameters[_KIND] == NONE_KIND:
        return (0.0, 0.0, 0.0)
    c, s = math.cos(psi), math.sin(psi)
    u = c * xd + s * yd
    v = -s * xd + c * yd
    g_u, g_v, g_r = gamma_of(t_s, u, v, r)
    # J(psi)^T Gamma, exactly as Eq. 2 prints it; J(psi) Gamma with frame "body".
    s_r = parameters[_ROTATION_SIGN] * s
    jx = c * g_u + s_r * g_v
    jy = -s_r * g_u + c * g_v
    if parameters[_INERTIA_SCALING] == 0.0:
        return (jx, jy, g_r)
    return (parameters[_M11] * jx, parameters[_M22] * jy + parameters[_M23] * g_r,
            parameters[_M32] * jy + parameters[_M33] * g_r)


DISTURBANCE_MODELS = ("none", "paper_eq29")
DISTURBANCE_FRAMES = ("transpose", "body")


def disturbance_from_mapping(mapping: Mapping[str, Any], vessel: VesselParameters,
                             where: str = "disturbance") -> Disturbance:
    """Build the disturbance named by ``mapping['model']`` (see :data:`DISTURBANCE_MODELS`)."""
    require_keys(mapping, ("model", "inertia_scaling", "frame"), where)
    model = one_of(mapping.get("model", "paper_eq29"), f"{where}.model", DISTURBANCE_MODELS)
    if model == "none":
        return NoDisturbance()
    scaling = mapping.get("inertia_scaling", False)
    if not isinstance(scaling, bool):
        raise ConfigurationError(
            f"parameter '{where}.inertia_scaling' must be true or false, got {scaling!r}"
        )
    frame = one_of(mapping.get("frame", "transpose"), f"{where}.frame", DISTURBANCE_FRAMES)
    return PaperDisturbance(vessel, inertia_scaling=scaling, frame=frame)
