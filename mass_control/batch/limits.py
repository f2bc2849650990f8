"""The output limits for N scenarios (:class:`mass_control.controller.limits.LimitedLaw`):
saturation and optional rate limits of the body wrench, the law told the applied command."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mass_control.batch.laws import BatchLaw, Reference, keep
from mass_control.controller.limits import CommandLimits
from mass_sim.timing import NANOSECONDS


def earth_from_body(c: np.ndarray, s: np.ndarray, body: np.ndarray) -> np.ndarray:
    """J(psi) @ body for (3, N) columns (``mass_sim.kinematics.earth_from_body``)."""
    return np.stack((c * body[0] - s * body[1], s * body[0] + c * body[1], body[2]))


def body_from_earth(c: np.ndarray, s: np.ndarray, earth: np.ndarray) -> np.ndarray:
    """J(psi)^T @ earth for (3, N) columns (``mass_sim.kinematics.body_from_earth``)."""
    return np.stack((c * earth[0] + s * earth[1], -s * earth[0] + c * earth[1], earth[2]))


class BatchLimitedLaw:
    """``law`` behind each scenario's :class:`CommandLimits`; :meth:`step` gives the applied
    body wrench tau [N, N, N m] (3, N)."""

    def __init__(self, law: BatchLaw, limits: Sequence[CommandLimits]) -> None:
        self.law = law
        self.max_abs = np.asarray([lim.max_abs for lim in limits], dtype=float).T.copy()
        self.neg_max_abs = -self.max_abs
        self.max_rate = np.asarray([lim.max_rate for lim in limits], dtype=float).T.copy()
        self.rate_limited = bool(self.max_rate.any())
        n = self.max_abs.shape[1]
        self._last = np.zeros_like(self.max_abs)
        self._last_stamp_ns = np.zeros(n, dtype=np.int64)
        self._limited_before = np.zeros(n, dtype=bool)

    def _apply(self, stamp_ns: int, tau: np.ndarray, active: np.ndarray | None) -> np.ndarray:
        """``CommandLimiter.apply``: max(-m, min(m, tau)), then the rate limit (from a
        column's first sample on); the state moves in the ``active`` columns."""
        limited = np.where(tau < self.max_abs, tau, self.max_abs)
        limited = np.where(limited > self.neg_max_abs, limited, self.neg_max_abs)
        if self.rate_limited:
            dt_s = np.where(self._limited_before,
                            (stamp_ns - self._last_stamp_ns) / NANOSECONDS, 0.0)
            high = self._last + self.max_rate * dt_s
            low = self._last - self.max_rate * dt_s
            ramped = np.where(limited < high, limited, high)
            ramped = np.where(ramped > low, ramped, low)
            limited = np.where(self.max_rate == 0.0, limited, ramped)
            self._last = keep(active, limited, self._last)
            self._last_stamp_ns = keep(active, np.full_like(self._last_stamp_ns, stamp_ns),
                                       self._last_stamp_ns)
            self._limited_before = self._limited_before | (True if active is None else active)
        return limited

    def step(self, stamp_ns: int, c: np.ndarray, s: np.ndarray, eta: np.ndarray,
             eta_dot: np.ndarray, reference: Reference,
             active: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(tau applied (3, N), U_c = J(psi) tau (3, N)) for the sample at ``stamp_ns``, in
        the ``active`` columns (None: all; the others' values are not to be used)."""
        u_law = self.law.step(stamp_ns, c, s, eta, eta_dot, reference, active)
        tau = body_from_earth(c, s, u_law)
        applied = self._apply(stamp_ns, tau, active)
        u_earth = earth_from_body(c, s, applied)
        changed = (applied != tau).any(axis=0)
        if active is not None:
            changed &= active
        if changed.any():
            self.law.set_applied_command(changed, u_earth)
        return applied, u_earth
