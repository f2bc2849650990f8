"""The ship model of Eq. 2-3 (:class:`mass_sim.model.ShipModel`) for N vessels at once, as the
batch laws use it (the nominal forces and the inertia; the plant runs the scalar kernels).

Every method takes cos and sin of the yaw (computed once by the caller) and (N,) columns,
and repeats the scalar fast paths' operations in their order, so a column equals the scalar
result bit for bit. Vessels and Coriolis forms may differ per scenario.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mass_sim.vessel import VesselParameters

Columns = tuple[np.ndarray, np.ndarray, np.ndarray]


def _column(values: Sequence[float]) -> np.ndarray:
    return np.asarray(values, dtype=float)


class BatchShipModel:
    """N :class:`ShipModel` s: inertia, damping coefficients and Coriolis form per column."""

    def __init__(self, vessels: Sequence[VesselParameters], coriolis: Sequence[str]) -> None:
        self.m11 = _column([p.m11 for p in vessels])
        self.m22 = _column([p.m22 for p in vessels])
        self.m23 = _column([p.m23 for p in vessels])
        self.m33 = _column([p.m33 for p in vessels])
        self.neg_m22 = -self.m22
        self.neg_m23 = -self.m23
        # The a, b, c of d11 (3, N), and of d22, d23, d32, d33 stacked (each (4, N)): the
        # four coefficients linear in |v| and |r| are evaluated in one pass.
        self.d11 = np.asarray([p.d11 for p in vessels], dtype=float).T.copy()
        linear = np.asarray([[getattr(p, name) for name in ("d22", "d23", "d32", "d33")]
                             for p in vessels], dtype=float)  # (N, 4, 3)
        self.d_linear = linear.transpose(2, 1, 0).copy()  # (3 coefficients, 4, N)
        printed = np.asarray([form == "printed" for form in coriolis])
        self.printed = printed if printed.any() else None

    def nominal_forces(self, c: np.ndarray, s: np.ndarray, xd: np.ndarray, yd: np.ndarray,
                       r: np.ndarray, u: np.ndarray, v: np.ndarray,
                       current: tuple[np.ndarray, np.ndarray] | None = None) -> Columns:
        """N = C eta_dot + D eta_dot [N, N, N m], earth frame; ``u``, ``v`` are the body
        velocities c xd + s yd, -s xd + c yd [m/s]. ``current`` (north, east) [m/s]: the
        damping acts on nu_r = nu - J(psi)^T v_c (Fossen 2021 sec. 10.3), as
        :meth:`ShipModel.nominal_forces`."""
        if current is None:
            u_r, v_r = u, v
        else:
            u_r = u - (c * current[0] + s * current[1])
            v_r = v - (-s * current[0] + c * current[1])
        au, av, ar = np.abs(u_r), np.abs(v_r), np.abs(r)
        d11_a, d11_b, d11_c = self.d11
        d11 = d11_a + d11_b * au + d11_c * u_r * u_r
        a, b, c_r = self.d_linear
        d22, d23, d32, d33 = a + b * av + c_r * ar
        bx = self.m11 * r * v + d11 * u_r
        by = self.neg_m22 * r * u + d22 * v_r + d23 * r
        bn = self.neg_m23 * r * u + d32 * v_r + d33 * r
        fx = c * bx - s * by
        fy = s * bx + c * by
        if self.printed is not None:
            fx = np.where(self.printed,
                          fx - 2.0 * r * (self.m11 * c * c + self.m22 * s * s) * yd, fx)
        return fx, fy, bn

    def inertia_times(self, c: np.ndarray, s: np.ndarray, a: Columns) -> Columns:
        """M(eta) @ a = J M_sym J^T a for earth-frame columns ``a``."""
        return _rotated_symmetric_times(c, s, a, self.m11, self.m22, self.m23, self.m33)


def _rotated_symmetric_times(c: np.ndarray, s: np.ndarray, a: Columns, d11: np.ndarray,
                             d22: np.ndarray, d23: np.ndarray, d33: np.ndarray) -> Columns:
    """J(psi) D J(psi)^T a for the body-frame symmetric D = [[d11, 0, 0], [0, d22, d23],
    [0, d23, d33]] and earth-frame columns ``a`` (c, s: cos and sin of psi)."""
    body_x = c * a[0] + s * a[1]
    body_y = -s * a[0] + c * a[1]
    out_x = d11 * body_x
    out_y = d22 * body_y + d23 * a[2]
    out_n = d23 * body_y + d33 * a[2]
    return c * out_x - s * out_y, s * out_x + c * out_y, out_n


def body_velocities(c: np.ndarray, s: np.ndarray, xd: np.ndarray,
                    yd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(u, v) = the planar part of J(psi)^T eta_dot [m/s]."""
    return c * xd + s * yd, -s * xd + c * yd
