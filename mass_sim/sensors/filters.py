"""Remedies for measurement noise in the TDE's differencing, as pure per-sample filters.

- :class:`LowPassFilter`: first order, y_dot = omega_c (x - y), omega_c = 2 pi f_c, exact for
  an input held over each step: y_k = a y_{k-1} + (1 - a) x_k, a = e^{-omega_c h}. Its gain at
  f_c is 1/sqrt(2) to O((omega_c h)^2); on white input of variance s^2 its output variance
  is s^2 (1 - a) / (1 + a).
- :class:`AlphaBetaGammaFilter`: position, velocity and acceleration from positions alone,
  the critically damped (fading-memory) alpha-beta-gamma filter (Brookner 1998, sec. 1.3;
  Morrison 1969): a constant-acceleration predictor corrected by the residual with gains
  alpha = 1 - theta^3, beta = 1.5 (1 - theta^2)(1 - theta), gamma = 0.5 (1 - theta)^3, which
  put all three poles at z = theta. Here theta = e^{-2 pi f_p h}: the poles of a continuous
  filter with a triple pole at s = -2 pi f_p. It is exactly the least-squares parabola through
  the past positions weighted by theta^j, so it tracks a parabola without error.

Scalar filters, one per axis; h is the (constant) sample interval ``dt_s``.
"""

from __future__ import annotations

import math

import numba

from mass_sim.validation import finite_float


def low_pass_step(a: float, b: float, previous: float, x: float) -> float:
    """One sample of :class:`LowPassFilter`: y_k = a y_{k-1} + (1 - a) x_k, ``b`` = 1 - a."""
    return a * previous + b * x


def alpha_beta_gamma_step(alpha: float, beta: float, gamma: float, h: float, x: float,
                          v: float, a: float, z: float) -> tuple[float, float, float]:
    """One position ``z`` into :class:`AlphaBetaGammaFilter`'s state (x, v, a) at interval
    ``h`` [s]: the constant-acceleration prediction corrected by the residual."""
    x_p = x + h * v + 0.5 * h * h * a  # constant-acceleration prediction
    v_p = v + h * a
    residual = z - x_p
    return (x_p + alpha * residual,
            v_p + beta / h * residual,
            a + 2.0 * gamma / (h * h) * residual)


# The same sources compiled, for the laws' compiled sample (mass_control/laws/sample.py).
low_pass_step_of = numba.njit(cache=True, nogil=True)(low_pass_step)
alpha_beta_gamma_step_of = numba.njit(cache=True, nogil=True)(alpha_beta_gamma_step)


class LowPassFilter:
    """First-order low-pass with cut-off ``cutoff_hz`` [Hz], one sample every ``dt_s`` [s].

    The first sample passes unchanged (the filter starts in steady state on it).
    """

    def __init__(self, cutoff_hz: float, dt_s: float) -> None:
        finite_float(cutoff_hz, "cutoff_hz", strictly_positive=True)
        finite_float(dt_s, "dt_s", strictly_positive=True)
        omega_h = 2.0 * math.pi * cutoff_hz * dt_s
        self.a = math.exp(-omega_h)  # e^{-omega_c h}
        self.b = -math.expm1(-omega_h)  # 1 - a, accurate for small omega_c h
        self.value: float | None = None

    def update(self, x: float) -> float:
        """Filter one sample: y_k = a y_{k-1} + (1 - a) x_k."""
        self.value = x if self.value is None else low_pass_step(self.a, self.b, self.value, x)
        return self.value

    def reset(self) -> None:
        """Forget the past: the next sample passes unchanged."""
        self.value = None


class AlphaBetaGammaFilter:
    """Critically damped alpha-beta-gamma filter: the three poles at z = e^{-2 pi f_p h},
    ``pole_frequency_hz`` = f_p [Hz], one position every ``dt_s`` = h [s].

    The first position starts it at rest there (velocity and acceleration 0) unless
    :meth:`reset` gave another state.
    """

    def __init__(self, pole_frequency_hz: float, dt_s: float) -> None:
        finite_float(pole_frequency_hz, "pole_frequency_hz", strictly_positive=True)
        self.dt_s = finite_float(dt_s, "dt_s", strictly_positive=True)
        m = -math.expm1(-2.0 * math.pi * pole_frequency_hz * dt_s)  # 1 - theta
        self.alpha = m * (3.0 - 3.0 * m + m * m)  # 1 - theta^3
        self.beta = 1.5 * m * m * (2.0 - m)  # 1.5 (1 - theta^2)(1 - theta)
        self.gamma = 0.5 * m**3  # 0.5 (1 - theta)^3
        self.state: tuple[float, float, float] | None = None

    def reset(self, position: float, velocity: float = 0.0, acceleration: float = 0.0) -> None:
        """Start from this position [unit], velocity [unit/s] and acceleration [unit/s^2]."""
        self.state = (position, velocity, acceleration)

    def update(self, z: float) -> tuple[float, float, float]:
        """Take one position; (position, velocity, acceleration) estimated now."""
        if self.state is None:
            self.reset(z)
            return self.state
        self.state = alpha_beta_gamma_step(self.alpha, self.beta, self.gamma, self.dt_s,
                                           *self.state, z)
        return self.state
