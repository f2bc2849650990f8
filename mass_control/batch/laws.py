"""The three laws for N scenarios (:mod:`mass_control.laws`): the super-twisting surface and
bracket (Eq. 6-10), fixed or adaptive gains (Eq. 11, both rules), CST (Eq. 10) and the TDE
laws (Eq. 12-15, both ``mbar_scaling`` options). Every vector is (3, N), axes x, y, psi.

The scenarios of a batch are offered the same sample stamps; a column takes a sample only
where ``active`` says so (its odometry arrived), so its first sample, its intervals and its
state are its own, as the scalar law's that is stepped on the samples it receives. L, the
parameters and the TDE's two noise options (``tde_filter_hz``, ``state_filter_hz``) differ
per column: :class:`BatchLowPass` and :class:`BatchAlphaBetaGamma` are
:mod:`mass_sim.sensors.filters` per column, off (the paper's law) where a column's
frequency is 0.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from mass_control.batch.model import BatchShipModel, Columns, body_velocities
from mass_control.laws.parameters import AstTdeParameters, LawParameters, StTdeParameters
from mass_sim.timing import NANOSECONDS

Reference = tuple[np.ndarray, np.ndarray, np.ndarray]  # eta_d, eta_d_dot, eta_d_ddot


def vectors(params: Sequence[LawParameters], name: str) -> np.ndarray:
    """The 3-vector parameter ``name`` of each scenario, as a (3, N) array."""
    return np.asarray([getattr(p, name) for p in params], dtype=float).T.copy()


def nominal_forces(model: BatchShipModel, c: np.ndarray, s: np.ndarray,
                   eta_dot: np.ndarray) -> Columns:
    """N(eta, eta_dot) of the nominal model at the yaw of cos ``c``, sin ``s``."""
    u, v = body_velocities(c, s, eta_dot[0], eta_dot[1])
    return model.nominal_forces(c, s, eta_dot[0], eta_dot[1], eta_dot[2], u, v)


def keep(mask: np.ndarray | None, new: np.ndarray, old: np.ndarray) -> np.ndarray:
    """``new`` in the columns of ``mask`` (N,), ``old`` elsewhere (None: ``new`` everywhere)."""
    return new if mask is None else np.where(mask, new, old)


def _frequencies(params: Sequence[LawParameters], name: str) -> np.ndarray | None:
    """The TDE option ``name`` [Hz] of each column (N,), None where no column has it on."""
    frequency = np.asarray([getattr(p, name, 0.0) for p in params], dtype=float)
    return frequency if frequency.any() else None


class BatchLowPass:
    """:class:`~mass_sim.sensors.filters.LowPassFilter` of cut-off ``cutoff_hz`` (N,) per
    column at one sample every ``dt_s`` (N,) [s], on (3, N) columns; 0 Hz passes unchanged."""

    def __init__(self, cutoff_hz: np.ndarray, dt_s: np.ndarray) -> None:
        omega_h = 2.0 * np.pi * cutoff_hz * dt_s
        self.on = cutoff_hz > 0.0
        self.a = np.exp(-omega_h)  # e^{-omega_c h}
        self.b = -np.expm1(-omega_h)  # 1 - a
        self.value = np.zeros((3, len(cutoff_hz)))

    def update(self, x: np.ndarray, fresh: np.ndarray, active: np.ndarray | None) -> np.ndarray:
        """y_k = a y_{k-1} + (1 - a) x_k where ``active`` (None: everywhere); a column's
        first sample (``fresh``) passes unchanged."""
        filtered = np.where(self.on & ~fresh, self.a * self.value + self.b * x, x)
        self.value = keep(active, filtered, self.value)
        return filtered


class BatchAlphaBetaGamma:
    """:class:`~mass_sim.sensors.filters.AlphaBetaGammaFilter` with its poles at
    ``pole_hz`` (N,) per column, one position every ``dt_s`` (N,) [s], on (3, N) columns;
    started at the first sample at the measured position and velocity, at rest."""

    def __init__(self, pole_hz: np.ndarray, dt_s: np.ndarray) -> None:
        m = -np.expm1(-2.0 * np.pi * pole_hz * dt_s)  # 1 - theta
        self.on = pole_hz > 0.0
        self.h = dt_s
        self.alpha = m * (3.0 - 3.0 * m + m * m)  # 1 - theta^3
        self.beta_h = 1.5 * m * m * (2.0 - m) / dt_s  # 1.5 (1 - theta^2)(1 - theta) / h
        self.gamma_2_h2 = 2.0 * (0.5 * m**3) / (dt_s * dt_s)  # 2 gamma / h^2
        zeros = np.zeros((3, len(pole_hz)))
        self.state = (zeros, zeros, zeros)

    def update(self, z: np.ndarray, z_dot: np.ndarray, fresh: np.ndarray,
               active: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """(velocity, acceleration) (3, N) estimated from the position ``z`` where
        ``active`` (None: everywhere), a column's first sample (``fresh``) starting it; where
        a column's filter is off, its ``z_dot`` and the acceleration is not to be used."""
        h = self.h
        x, v, a = self.state
        x_p = x + h * v + 0.5 * h * h * a  # constant-acceleration prediction
        v_p = v + h * a
        residual = z - x_p
        following = (np.where(fresh, z, x_p + self.alpha * residual),
                     np.where(fresh, z_dot, v_p + self.beta_h * residual),
                     np.where(fresh, 0.0, a + self.gamma_2_h2 * residual))
        self.state = tuple(keep(active, new, old) for new, old in zip(following, self.state,
                                                                       strict=True))
        return np.where(self.on, following[1], z_dot), following[2]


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

    def advance(self, dt_s: np.ndarray, s: np.ndarray, advancing: np.ndarray | None) -> None:
        """Forward-Euler step of dk1/dt over ``dt_s`` (N,) [s] from the previous surface
        ``s``, in the columns ``advancing`` (None: all)."""
        if not self.adaptive:
            return
        if self.all_paper:
            k1 = self.k1 + dt_s * self.rate * np.abs(np.sign(s))
        else:
            k1 = self.k1 + dt_s * np.where(self.k1 > self.k1_min,
                                           self.rate * np.sign(np.abs(s) - self.mu), self.eta_m)
            if self.paper is not None:
                k1 = np.where(self.paper, self.k1 + dt_s * self.rate * np.abs(np.sign(s)), k1)
        self.k1 = keep(advancing, k1, self.k1)
        self.k2 = 2.0 * self.eps * self.k1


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
            cutoff = _frequencies(params, "tde_filter_hz")
            self.estimate_filter = None if cutoff is None else BatchLowPass(cutoff,
                                                                            self.big_l)
            pole = _frequencies(params, "state_filter_hz")
            self.state_filter = None if pole is None else BatchAlphaBetaGamma(pole,
                                                                              self.big_l)
        n = len(params)
        self.s = np.zeros((3, n))
        self.integral = np.zeros((3, n))
        self.estimate = np.zeros((3, n))
        if self.tde:
            self._eta_1 = self._eta_2 = self._u_1 = self._n_1 = np.zeros((3, n))
            self._h_1 = self.big_l
        self._previous_stamp_ns = np.zeros(n, dtype=np.int64)
        self._started = np.zeros(n, dtype=bool)
        self._all_started = False

    def step(self, stamp_ns: int, c: np.ndarray, s: np.ndarray, eta: np.ndarray,
             eta_dot: np.ndarray, reference: Reference,
             active: np.ndarray | None = None) -> np.ndarray:
        """U_c [N, N, N m] for the measurements (eta, eta_dot) (3, N) at ``stamp_ns``;
        ``c``, ``s``: cos and sin of eta's yaw row; with ``state_filter_hz`` a column's
        velocity and acceleration are its filter's. ``active`` (N,): the columns that take
        this sample (None: all); the others keep their state, their U_c is not to be used."""
        started = self._started
        fresh = ~started  # a column's first sample: no interval, no gain step, new history
        first = None if self._all_started else (fresh if active is None else active & fresh)
        advancing = active if self._all_started else (
            started if active is None else active & started)
        filtered_acceleration = None
        if self.tde and self.state_filter is not None:
            eta_dot, filtered_acceleration = self.state_filter.update(eta, eta_dot, fresh,
                                                                      active)
        dt_s = (stamp_ns - self._previous_stamp_ns) / NANOSECONDS
        if first is not None:
            dt_s = np.where(started, dt_s, self.big_l)
            if self.tde:
                self._start_history(eta, eta_dot, first)
        if advancing is None or advancing.any():
            self.gains.advance(dt_s, self.s, advancing)
        self._previous_stamp_ns = keep(active, np.full_like(self._previous_stamp_ns, stamp_ns),
                                       self._previous_stamp_ns)
        self._started = started | (True if active is None else active)
        self._all_started = self._all_started or bool(self._started.all())
        eta_d, eta_d_dot, eta_d_ddot = reference
        e = eta - eta_d
        e_dot = eta_dot - eta_d_dot
        surface = e_dot + self.lam * e
        sg = np.sign(surface)
        integral = self.integral + sg * dt_s
        self.integral = keep(active, integral, self.integral)
        self.s = keep(active, surface, self.s)
        v = (eta_d_ddot - self.lam * e_dot - self.gains.k1 * np.sqrt(np.abs(surface)) * sg
             - self.gains.k2 * integral)
        n = nominal_forces(self.model, c, s, eta_dot)
        if not self.tde:
            m_v = self.model.inertia_times(c, s, (v[0], v[1], v[2]))
            return np.stack((m_v[0] + n[0], m_v[1] + n[1], m_v[2] + n[2]))
        return self._tde_command(dt_s, eta, v, np.stack(n), filtered_acceleration, fresh,
                                 active)

    def _start_history(self, eta: np.ndarray, eta_dot: np.ndarray, first: np.ndarray) -> None:
        """Constant-velocity history at spacing L in steady state (laws/tde.py), in the
        columns taking their ``first`` sample."""
        eta_1 = eta - self.big_l * eta_dot
        psi_1 = eta_1[2]
        n_1 = np.stack(nominal_forces(self.model, np.cos(psi_1), np.sin(psi_1), eta_dot))
        self._eta_1 = np.where(first, eta_1, self._eta_1)
        self._eta_2 = np.where(first, eta - 2.0 * self.big_l * eta_dot, self._eta_2)
        self._h_1 = np.where(first, self.big_l, self._h_1)
        self._n_1 = np.where(first, n_1, self._n_1)
        self._u_1 = np.where(first, n_1, self._u_1)

    def _tde_command(self, h_0: np.ndarray, eta: np.ndarray, v: np.ndarray, n: np.ndarray,
                     filtered_acceleration: np.ndarray | None, fresh: np.ndarray,
                     active: np.ndarray | None) -> np.ndarray:
        """Eq. 12-14 with the second divided difference over the real intervals (or, in
        a column with a state filter, its acceleration), P~ low-passed where asked; the
        history moves in the ``active`` columns."""
        h_1 = self._h_1
        ratio = h_0 / self.big_l
        mbar = np.where(self.scale_with_interval, self.mbar_nominal * ratio,
                        self.mbar_nominal)
        acc_hat = 2.0 * ((eta - self._eta_1) / h_0 - (self._eta_1 - self._eta_2) / h_1) / (
            h_0 + h_1)
        if filtered_acceleration is not None:
            acc_hat = np.where(self.state_filter.on, filtered_acceleration, acc_hat)
        estimate = self._u_1 - self._n_1 - mbar * acc_hat
        if self.estimate_filter is not None:
            estimate = self.estimate_filter.update(estimate, fresh, active)
        u = mbar * v + n + estimate
        self.mbar = keep(active, mbar, self.mbar)
        self.estimate = keep(active, estimate, self.estimate)
        self._eta_2 = keep(active, self._eta_1, self._eta_2)
        self._eta_1 = keep(active, eta, self._eta_1)
        self._h_1 = keep(active, h_0, self._h_1)
        self._u_1 = keep(active, u, self._u_1)
        self._n_1 = keep(active, n, self._n_1)
        return u

    def set_applied_command(self, changed: np.ndarray, u_applied: np.ndarray) -> None:
        """Where ``changed`` (N,), U_{k-1} of the TDE is the applied command ``u_applied``."""
        if self.tde:
            self._u_1 = np.where(changed, u_applied, self._u_1)
