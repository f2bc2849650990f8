"""The three laws for N scenarios (:mod:`mass_control.laws`): the super-twisting surface and
bracket (Eq. 6-10), fixed or adaptive gains (Eq. 11, both rules), CST (Eq. 10) and the TDE
laws (Eq. 12-15, both ``mbar_scaling`` options). Every vector is (3, N), axes x, y, psi.

All scenarios of a batch are sampled at the same stamps; only L (the first interval) and the
parameters differ per column. The TDE's ``tde_filter_hz`` and ``state_filter_hz`` are not
here: :func:`unsupported_parameters` names them and the scalar loop runs those cases.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from mass_control.batch.model import BatchShipModel, Columns, body_velocities
from mass_control.laws.parameters import AstTdeParameters, LawParameters, StTdeParameters
from mass_sim.timing import NANOSECONDS

Reference = tuple[np.ndarray, np.ndarray, np.ndarray]  # eta_d, eta_d_dot, eta_d_ddot


def unsupported_parameters(params: LawParameters) -> str | None:
    """Why the batch core cannot run a law with ``params`` (None: it can)."""
    for name in ("tde_filter_hz", "state_filter_hz"):
        if getattr(params, name, 0.0) > 0.0:
            return f"{params.law}.{name} > 0"
    return None


def vectors(params: Sequence[LawParameters], name: str) -> np.ndarray:
    """The 3-vector parameter ``name`` of each scenario, as a (3, N) array."""
    return np.asarray([getattr(p, name) for p in params], dtype=float).T.copy()


def nominal_forces(model: BatchShipModel, c: np.ndarray, s: np.ndarray,
                   eta_dot: np.ndarray) -> Columns:
    """N(eta, eta_dot) of the nominal model at the yaw of cos ``c``, sin ``s``."""
    u, v = body_velocities(c, s, eta_dot[0], eta_dot[1])
    return model.nominal_forces(c, s, eta_dot[0], eta_dot[1], eta_dot[2], u, v)


class BatchGains:
    """k1, k2 per axis and scenario: fixed, or adapted (``ast_tde``: Eq. 11, per-scenario
    rule ``shtessel`` or ``paper``, k2 = 2 eps k1)."""

    def __init__(self, params: Sequence[LawParameters]) -> None:
        self.adaptive = isinstance(params[0], AstTdeParameters)
        if not self.adaptive:
            self.k1, self.k2 = vectors(params, "k1"), vectors(params, "k2")
            return
        self.eps = vectors(params, "eps")
        self.rate = np.asarray([[phi * math.sqrt(0.5 * theta)
                                 for phi, theta in zip(p.phi, p.theta)] for p in params]).T
        self.mu, self.k1_min = vectors(params, "mu"), vectors(params, "k1_min")
        self.eta_m = vectors(params, "eta_m")
        paper = np.asarray([p.adaptation == "paper" for p in params])
        self.paper = None if not paper.any() else paper
        self.all_paper = bool(paper.all())
        self.k1 = vectors(params, "k1_initial")
        self.k2 = 2.0 * self.eps * self.k1

    def advance(self, dt_s: float, s: np.ndarray) -> None:
        """Forward-Euler step of dk1/dt over ``dt_s`` [s] from the previous surface ``s``."""
        if not self.adaptive:
            return
        if self.all_paper:
            k1 = self.k1 + dt_s * self.rate * np.abs(np.sign(s))
        else:
            k1 = self.k1 + dt_s * np.where(self.k1 > self.k1_min,
                                           self.rate * np.sign(np.abs(s) - self.mu), self.eta_m)
            if self.paper is not None:
                k1 = np.where(self.paper, self.k1 + dt_s * self.rate * np.abs(np.sign(s)), k1)
        self.k1 = k1
        self.k2 = 2.0 * self.eps * k1


class BatchLaw:
    """CST or a TDE law for N scenarios; :meth:`step` gives U_c (earth, (3, N) columns)."""

    def __init__(self, params: Sequence[LawParameters], model: BatchShipModel) -> None:
        self.model = model
        self.lam = vectors(params, "lam")
        self.big_l = np.asarray([p.L for p in params])
        self.gains = BatchGains(params)
        self.tde = isinstance(params[0], StTdeParameters | AstTdeParameters)
        if self.tde:
            self.mbar_nominal = vectors(params, "Mbar")
            self.mbar = self.mbar_nominal
            self.scale_with_interval = np.asarray([p.mbar_scaling == "interval"
                                                   for p in params])
        n = len(params)
        self.s = np.zeros((3, n))
        self.integral = np.zeros((3, n))
        self.estimate = np.zeros((3, n))
        self._previous_stamp_ns: int | None = None

    def step(self, stamp_ns: int, c: np.ndarray, s: np.ndarray, eta: np.ndarray,
             eta_dot: np.ndarray, reference: Reference) -> np.ndarray:
        """U_c [N, N, N m] for the measurements (eta, eta_dot) (3, N) at ``stamp_ns``;
        ``c``, ``s``: cos and sin of eta's yaw row."""
        if self._previous_stamp_ns is None:
            dt_s: float | np.ndarray = self.big_l
            if self.tde:
                self._start_history(eta, eta_dot)
        else:
            dt_s = (stamp_ns - self._previous_stamp_ns) / NANOSECONDS
            self.gains.advance(dt_s, self.s)
        self._previous_stamp_ns = stamp_ns
        eta_d, eta_d_dot, eta_d_ddot = reference
        e = eta - eta_d
        e_dot = eta_dot - eta_d_dot
        surface = e_dot + self.lam * e
        sg = np.sign(surface)
        self.integral = self.integral + sg * dt_s
        self.s = surface
        v = (eta_d_ddot - self.lam * e_dot - self.gains.k1 * np.sqrt(np.abs(surface)) * sg
             - self.gains.k2 * self.integral)
        n = nominal_forces(self.model, c, s, eta_dot)
        if not self.tde:
            m_v = self.model.inertia_times(c, s, (v[0], v[1], v[2]))
            return np.stack((m_v[0] + n[0], m_v[1] + n[1], m_v[2] + n[2]))
        return self._tde_command(dt_s, eta, v, np.stack(n))

    def _start_history(self, eta: np.ndarray, eta_dot: np.ndarray) -> None:
        """Constant-velocity history at spacing L in steady state (laws/tde.py)."""
        self._eta_1 = eta - self.big_l * eta_dot
        self._eta_2 = eta - 2.0 * self.big_l * eta_dot
        self._h_1 = self.big_l
        psi_1 = self._eta_1[2]
        self._n_1 = np.stack(nominal_forces(self.model, np.cos(psi_1), np.sin(psi_1), eta_dot))
        self._u_1 = self._n_1

    def _tde_command(self, h_0: float | np.ndarray, eta: np.ndarray, v: np.ndarray,
                     n: np.ndarray) -> np.ndarray:
        """Eq. 12-14 with the second divided difference over the real intervals."""
        h_1 = self._h_1
        ratio = h_0 / self.big_l
        self.mbar = np.where(self.scale_with_interval, self.mbar_nominal * ratio,
                             self.mbar_nominal)
        acc_hat = 2.0 * ((eta - self._eta_1) / h_0 - (self._eta_1 - self._eta_2) / h_1) / (
            h_0 + h_1)
        self.estimate = self._u_1 - self._n_1 - self.mbar * acc_hat
        u = self.mbar * v + n + self.estimate
        self._eta_2, self._eta_1, self._h_1 = self._eta_1, eta, h_0
        self._u_1, self._n_1 = u, n
        return u

    def set_applied_command(self, changed: np.ndarray, u_applied: np.ndarray) -> None:
        """Where ``changed`` (N,), U_{k-1} of the TDE is the applied command ``u_applied``."""
        if self.tde:
            self._u_1 = np.where(changed, u_applied, self._u_1)
