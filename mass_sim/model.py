"""The earth-frame 3-DOF ship model of Eq. 2-3: M(eta) eta_ddot + C eta_dot + D eta_dot = U.

State convention: eta = (x, y, psi) in the earth frame (NED, m, m, rad), eta_dot its time
derivative. Forces are earth-frame generalized forces U = (F_x [N], F_y [N], tau_psi [N m]).

Two forms of the same equations live here:

- the matrices of Eq. 3 (:meth:`ShipModel.inertia_matrix`, ``coriolis_matrix``,
  ``damping_matrix``) as numpy arrays, transcribed from the paper for review and analysis;
- scalar fast paths (:meth:`ShipModel.nominal_forces`, ``inertia_times``, ``acceleration``)
  used in the 1 kHz loops. They use M(eta) = J M_sym J^T, C eta_dot = J M_sym dJ^T/dt eta_dot
  and D eta_dot = J D_b nu, with nu = J^T eta_dot; the tests check them against the matrices.
  ``nominal_forces`` and ``acceleration`` are compiled (numba: :func:`nominal_forces_of`,
  :func:`acceleration_of` on :attr:`ShipModel.parameters`), so that the plant's RK4 step
  (:mod:`mass_sim.plant`) runs without the interpreter; the methods call them.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from mass_sim.kinematics import Vec3
from mass_sim.validation import one_of
from mass_sim.vessel import VesselParameters

CORIOLIS_FORMS = ("derived", "printed")
# The layout of ShipModel.parameters, as the compiled paths read it.
_M11, _M22, _M23, _M33, _INV_M11, _INV_22, _INV_23, _INV_33 = range(8)
_D11, _D22, _D23, _D32, _D33 = 8, 11, 14, 17, 20  # three coefficients each (Eq. 30)
_PRINTED = 23  # 1.0: the printed Coriolis entry (1, 2)
PARAMETERS = 24


class ShipModel:
    """Eq. 2-3 for one set of vessel parameters.

    ``coriolis='derived'`` (default) uses C = J M_sym dJ^T/dt; ``'printed'`` flips the sign of
    entry (1, 2) as the paper prints it (docs/model-and-laws.md).
    """

    def __init__(self, vessel: VesselParameters, coriolis: str = "derived") -> None:
        self.vessel = vessel
        self.coriolis = one_of(coriolis, "coriolis", CORIOLIS_FORMS)
        self._printed = coriolis == "printed"
        determinant = vessel.m22 * vessel.m33 - vessel.m23 * vessel.m23
        # Inverse of M_sym = [[m11, 0, 0], [0, m22, m23], [0, m23, m33]].
        self.parameters = np.array([
            vessel.m11, vessel.m22, vessel.m23, vessel.m33, 1.0 / vessel.m11,
            vessel.m33 / determinant, -vessel.m23 / determinant, vessel.m22 / determinant,
            *vessel.d11, *vessel.d22, *vessel.d23, *vessel.d32, *vessel.d33,
            float(self._printed)])
        """M_sym, its inverse, Eq. 30's coefficients and the Coriolis form, for the
        compiled paths (:data:`PARAMETERS` doubles)."""
        # Load the compiled paths now (about 0.2 s once a process, from numba's cache), so
        # that no sample of a realtime controller pays it.
        self.nominal_forces(0.0, (0.0, 0.0, 0.0))
        self.inertia_times(0.0, (0.0, 0.0, 0.0))
        self.acceleration(0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))

    def damping_coefficients(self, u: float, v: float, r: float) -> tuple[float, ...]:
        """(d11, d22, d23, d32, d33) of Eq. 30 at the body velocities u, v [m/s], r [rad/s]."""
        return damping_coefficients_of(self.parameters, u, v, r)

    # --- Eq. 3 as matrices --------------------------------------------------------------

    def inertia_matrix(self, psi: float) -> np.ndarray:
        """M(eta) of Eq. 3 [kg, kg m], 3x3."""
        p = self.vessel
        c, s = math.cos(psi), math.sin(psi)
        return np.array([
            [p.m11 * c * c + p.m22 * s * s, (p.m11 - p.m22) * s * c, -p.m23 * s],
            [(p.m11 - p.m22) * s * c, p.m11 * s * s + p.m22 * c * c, p.m23 * c],
            [-p.m23 * s, p.m23 * c, p.m33],
        ])

    def coriolis_matrix(self, psi: float, eta_dot: Vec3) -> np.ndarray:
        """C(eta, eta_dot) of Eq. 3, in the form selected by ``coriolis``."""
        p = self.vessel
        c, s = math.cos(psi), math.sin(psi)
        r = eta_dot[2]
        entry_12 = r * (p.m11 * c * c + p.m22 * s * s)
        return np.array([
            [r * (p.m22 - p.m11) * s * c, -entry_12 if self._printed else entry_12, 0.0],
            [-r * (p.m11 * s * s + p.m22 * c * c), r * (p.m11 - p.m22) * s * c, 0.0],
            [-r * p.m23 * c, -r * p.m23 * s, 0.0],
        ])

    def damping_matrix(self, psi: float, eta_dot: Vec3) -> np.ndarray:
        """D(eta, eta_dot) of Eq. 3 = J D_b J^T, D_b from Eq. 30 at the body velocities."""
        c, s = math.cos(psi), math.sin(psi)
        u = c * eta_dot[0] + s * eta_dot[1]
        v = -s * eta_dot[0] + c * eta_dot[1]
        d11, d22, d23, d32, d33 = self.damping_coefficients(u, v, eta_dot[2])
        return np.array([
            [d11 * c * c + d22 * s * s, (d11 - d22) * s * c, -d23 * s],
            [(d11 - d22) * s * c, d11 * s * s + d22 * c * c, d23 * c],
            [-d32 * s, d32 * c, d33],
        ])

    # --- fast scalar paths --------------------------------------------------------------

    def nominal_forces(self, psi: float, eta_dot: Vec3,
                       current_earth: Vec3 | None = None) -> Vec3:
        """N = C(eta, eta_dot) eta_dot + D(eta, eta_dot) eta_dot (Eq. 5), earth frame [N, N m].

        ``current_earth`` (V_c north, V_c east [m/s], 0) makes the damping act on the velocity
        relative to the water, D(nu_r) nu_r with nu_r = nu - J(psi)^T v_c (Fossen 2021,
        sec. 10.3, relative motion in an irrotational current; the Coriolis term keeps nu, since
        this model does not split rigid-body from added mass: docs/decisions.md).
        """
        return nominal_forces_of(self.parameters, psi, eta_dot[0], eta_dot[1], eta_dot[2],
                                 *current_arguments(current_earth))

    def inertia_times(self, psi: float, a: Vec3) -> Vec3:
        """M(eta) @ a = J M_sym J^T a, for an earth-frame acceleration-like vector ``a``."""
        return inertia_times_of(self.parameters, psi, a[0], a[1], a[2])

    def acceleration(self, psi: float, eta_dot: Vec3, force: Vec3,
                     current_earth: Vec3 | None = None) -> Vec3:
        """eta_ddot = M(eta)^-1 (force - N(eta, eta_dot)) [m/s^2, rad/s^2] (Eq. 2).

        ``force`` is the earth-frame sum U_c + U_d [N, N m]; ``current_earth``: see
        :meth:`nominal_forces`.
        """
        return acceleration_of(self.parameters, psi, eta_dot[0], eta_dot[1], eta_dot[2],
                               force[0], force[1], force[2], *current_arguments(current_earth))


def current_arguments(current_earth: Vec3 | None) -> tuple[float, float, bool]:
    """What the compiled paths take for a current: (north, east [m/s], present), from the
    water's velocity (north, east, 0) or None in calm water."""
    if current_earth is None:
        return 0.0, 0.0, False
    return current_earth[0], current_earth[1], True


_compiled = numba.njit(cache=True, nogil=True)


@_compiled
def damping_coefficients_of(p: np.ndarray, u: float, v: float, r: float) -> tuple[float, ...]:
    """(d11, d22, d23, d32, d33) of Eq. 30 for :attr:`ShipModel.parameters` ``p``."""
    au, av, ar = abs(u), abs(v), abs(r)
    return (
        p[_D11] + p[_D11 + 1] * au + p[_D11 + 2] * u * u,
        p[_D22] + p[_D22 + 1] * av + p[_D22 + 2] * ar,
        p[_D23] + p[_D23 + 1] * av + p[_D23 + 2] * ar,
        p[_D32] + p[_D32 + 1] * av + p[_D32 + 2] * ar,
        p[_D33] + p[_D33 + 1] * av + p[_D33 + 2] * ar,
    )


@_compiled
def nominal_forces_of(p: np.ndarray, psi: float, xd: float, yd: float, r: float,
                      current_north: float, current_east: float, with_current: bool) -> Vec3:
    """:meth:`ShipModel.nominal_forces` for :attr:`ShipModel.parameters` ``p``: earth
    velocities (``xd``, ``yd``, ``r``), the current (north, east) [m/s] where
    ``with_current``."""
    c, s = math.cos(psi), math.sin(psi)
    u = c * xd + s * yd
    v = -s * xd + c * yd
    if with_current:
        u_r = u - (c * current_north + s * current_east)
        v_r = v - (-s * current_north + c * current_east)
    else:
        u_r, v_r = u, v
    d11, d22, d23, d32, d33 = damping_coefficients_of(p, u_r, v_r, r)
    # Body frame: M_sym (dJ^T/dt eta_dot) = M_sym (r v, -r u, 0), plus D_b nu_r.
    bx = p[_M11] * r * v + d11 * u_r
    by = -p[_M22] * r * u + d22 * v_r + d23 * r
    bn = -p[_M23] * r * u + d32 * v_r + d33 * r
    fx = c * bx - s * by
    fy = s * bx + c * by
    if p[_PRINTED] != 0.0:
        fx -= 2.0 * r * (p[_M11] * c * c + p[_M22] * s * s) * yd
    return (fx, fy, bn)


@_compiled
def _turned_symmetric(p: np.ndarray, k11: int, k22: int, k23: int, k33: int, psi: float,
                      a_x: float, a_y: float, a_n: float) -> Vec3:
    """J(psi) S J(psi)^T a for the symmetric S = [[s11, 0, 0], [0, s22, s23], [0, s23, s33]]
    held in ``p`` at the indices ``k11`` .. ``k33`` (M_sym or its inverse)."""
    c, s = math.cos(psi), math.sin(psi)
    ab_x = c * a_x + s * a_y
    ab_y = -s * a_x + c * a_y
    fb_x = p[k11] * ab_x
    fb_y = p[k22] * ab_y + p[k23] * a_n
    fb_n = p[k23] * ab_y + p[k33] * a_n
    return (c * fb_x - s * fb_y, s * fb_x + c * fb_y, fb_n)


@_compiled
def inertia_times_of(p: np.ndarray, psi: float, a_x: float, a_y: float, a_n: float) -> Vec3:
    """:meth:`ShipModel.inertia_times` for :attr:`ShipModel.parameters` ``p``."""
    return _turned_symmetric(p, _M11, _M22, _M23, _M33, psi, a_x, a_y, a_n)


@_compiled
def acceleration_of(p: np.ndarray, psi: float, xd: float, yd: float, r: float, force_x: float,
                    force_y: float, force_n: float, current_north: float, current_east: float,
                    with_current: bool) -> Vec3:
    """:meth:`ShipModel.acceleration` for :attr:`ShipModel.parameters` ``p``."""
    nx, ny, nn = nominal_forces_of(p, psi, xd, yd, r, current_north, current_east,
                                   with_current)
    # M(eta)^-1 = J M_sym^-1 J^T.
    return _turned_symmetric(p, _INV_M11, _INV_22, _INV_23, _INV_33, psi, force_x - nx,
                             force_y - ny, force_n - nn)
