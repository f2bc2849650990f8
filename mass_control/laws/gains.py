"""Super-twisting gain schedules: fixed (CST, ST-TDE) or adaptive (AST-TDE, Eq. 11)."""

from __future__ import annotations

import math

from mass_control.laws.parameters import AstTdeParameters, Vector
from mass_control.laws.super_twisting import sign


class FixedGains:
    """Constant k1, k2 per axis."""

    def __init__(self, k1: Vector, k2: Vector) -> None:
        self.k1 = k1
        self.k2 = k2

    def reset(self) -> None:
        """Nothing to forget."""

    def advance(self, dt_s: float, s: Vector) -> None:
        """Constant gains do not move."""


class AdaptiveGains:
    """k1 adapted per axis, k2 = 2 eps k1 (Eq. 11).

    ``shtessel`` (default, Shtessel et al. 2010): while k1 > k1_min,
    dk1/dt = phi sqrt(theta/2) sign(|s| - mu); at or below k1_min, dk1/dt = eta_m.
    ``paper`` (Eq. 11 as printed): dk1/dt = phi sqrt(theta/2) whenever s != 0.
    """

    def __init__(self, params: AstTdeParameters) -> None:
        self.params = params
        self._rate = tuple(phi * math.sqrt(0.5 * theta)
                           for phi, theta in zip(params.phi, params.theta))
        self.k1: Vector = params.k1_initial
        self.k2: Vector = self._k2_of(self.k1)

    def _k2_of(self, k1: Vector) -> Vector:
        return tuple(2.0 * eps * k for eps, k in zip(self.params.eps, k1))

    def reset(self) -> None:
        """k1 back to k1(0)."""
        self.k1 = self.params.k1_initial
        self.k2 = self._k2_of(self.k1)

    def advance(self, dt_s: float, s: Vector) -> None:
        """Forward-Euler step of dk1/dt over ``dt_s`` [s], driven by the previous surface ``s``."""
        p = self.params
        if p.adaptation == "paper":
            k1 = tuple(k + dt_s * rate * abs(sign(si))
                       for k, rate, si in zip(self.k1, self._rate, s))
        else:
            k1 = tuple(
                k + dt_s * (rate * sign(abs(si) - mu) if k > k_min else eta_m)
                for k, rate, si, mu, k_min, eta_m
                in zip(self.k1, self._rate, s, p.mu, p.k1_min, p.eta_m)
            )
        self.k1 = k1
        self.k2 = self._k2_of(k1)
