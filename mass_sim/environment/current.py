"""Two-dimensional current: speed and direction, each a bounded first-order Gauss-Markov
process (Fossen 2021, sec. 10.3: x_dot + mu x = w, with a saturating element keeping
V_min <= V_c <= V_max).

For a quantity X with mean m we let the deviation x = X - m follow x_dot = -mu x + w, w white
noise of intensity 2 mu sigma^2, so that sigma^2 is the stationary variance of the unbounded
process and its autocorrelation is exp(-mu |tau|). Over a step h this is discretised exactly:

    x_{k+1} = e^{-mu h} x_k + sqrt(sigma^2 (1 - e^{-2 mu h})) n_k,   n_k ~ N(0, 1).

Bounds are enforced by reflection at [lower, upper] (not by clipping as Fossen's saturating
integrator does): reflection keeps a continuous density with no atom at the bounds (a clipped
process sits exactly on a bound for whole stretches, a flat current with zero derivative),
and it leaves every step that stays inside untouched. A final clamp guards against rounding.

The current's direction is the direction it flows TO (oceanographic convention), NED [rad],
continuous (not wrapped) around its mean.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from mass_sim.environment.scaling import FroudeScale
from mass_sim.validation import ConfigurationError, finite_float

_NORMALS_PER_BLOCK = 1024


def reflect(value: float, lower: float, upper: float) -> float:
    """``value`` folded into [lower, upper] by mirror reflection at the bounds."""
    width = upper - lower
    if width <= 0.0:
        return lower
    folded = (value - lower) % (2.0 * width)
    if folded > width:
        folded = 2.0 * width - folded
    return min(max(lower + folded, lower), upper)


def exact_discretisation(mu_per_s: float, sigma: float, dt_s: float) -> tuple[float, float]:
    """(e^{-mu h}, sqrt(sigma^2 (1 - e^{-2 mu h}))): the step h = ``dt_s`` of a first-order
    Gauss-Markov process of rate mu [1/s] and stationary std ``sigma``, discretised exactly
    (x_{k+1} = e^{-mu h} x_k + sqrt(sigma^2 (1 - e^{-2 mu h})) n_k). expm1 keeps the noise gain
    accurate when mu h is small (a 1 kHz step against a time constant of minutes)."""
    decay = math.exp(-mu_per_s * dt_s)
    noise = sigma * math.sqrt(-math.expm1(-2.0 * mu_per_s * dt_s))
    return decay, noise


@dataclass(frozen=True)
class GaussMarkovParameters:
    """A bounded Gauss-Markov quantity: mean, stationary std sigma (unbounded process),
    time constant 1/mu [s] and the bounds [lower, upper] (same unit as the mean)."""

    mean: float
    sigma: float
    time_constant_s: float
    lower: float
    upper: float

    def __post_init__(self) -> None:
        """Validate: sigma >= 0, 1/mu > 0, lower <= mean <= upper."""
        finite_float(self.mean, "mean")
        finite_float(self.sigma, "sigma", minimum=0.0)
        finite_float(self.time_constant_s, "time_constant_s", strictly_positive=True)
        lower = finite_float(self.lower, "lower")
        upper = finite_float(self.upper, "upper")
        if not lower <= self.mean <= upper:
            raise ConfigurationError(
                f"parameters 'lower' <= 'mean' <= 'upper' must hold, got {lower!r}, "
                f"{self.mean!r}, {upper!r}")

    @property
    def mu_per_s(self) -> float:
        """mu = 1 / time constant [1/s]."""
        return 1.0 / self.time_constant_s

    def scaled(self, scale: FroudeScale, quantity: Callable[[float], float]) -> \
            GaussMarkovParameters:
        """At model scale: the time constant / sqrt(lambda); mean, sigma and bounds scaled
        by ``quantity`` (e.g. ``scale.speed``; an angle passes ``float``, unchanged)."""
        return GaussMarkovParameters(quantity(self.mean), quantity(self.sigma),
                                     scale.time(self.time_constant_s),
                                     quantity(self.lower), quantity(self.upper))


class GaussMarkovProcess:
    """One realisation of :class:`GaussMarkovParameters` sampled every ``dt_s`` [s].

    The first value is drawn from the stationary N(mean, sigma^2) (reflected into the
    bounds), so a run has no start-up transient. One :meth:`step` costs one normal (drawn in
    blocks of 1024 from ``rng``).
    """

    def __init__(self, parameters: GaussMarkovParameters, dt_s: float,
                 rng: np.random.Generator) -> None:
        finite_float(dt_s, "dt_s", strictly_positive=True)
        self.parameters = parameters
        self.dt_s = dt_s
        self._rng = rng
        self._decay, self._noise = exact_discretisation(parameters.mu_per_s, parameters.sigma,
                                                        dt_s)
        self._normals: list[float] = []
        self._deviation = parameters.sigma * self._normal()
        self.value = self._bounded()

    def _refill(self) -> None:
        """The next block of normals, kept reversed so that pop() takes them in order."""
        self._normals = self._rng.standard_normal(_NORMALS_PER_BLOCK)[::-1].tolist()

    def _normal(self) -> float:
        if not self._normals:
            self._refill()
        return self._normals.pop()

    @property
    def deviation(self) -> float:
        """x = value - mean now (same unit as the mean)."""
        return self._deviation

    @property
    def decay_and_noise(self) -> tuple[float, float]:
        """(e^{-mu h}, sqrt(sigma^2 (1 - e^{-2 mu h}))): one step's decay and noise gain."""
        return self._decay, self._noise

    def take_normals(self, count: int) -> list[float]:
        """The next ``count`` normals, in the order :meth:`step` would use them, consumed:
        a caller that steps many processes together (``mass_control.batch``) draws the
        same sequence. The process itself is not advanced."""
        taken: list[float] = []
        while len(taken) < count:
            if not self._normals:
                self._refill()
            block = self._normals[-(count - len(taken)):]
            del self._normals[-len(block):]
            taken.extend(reversed(block))
        return taken

    def _bounded(self) -> float:
        p = self.parameters
        value = p.mean + self._deviation
        if not p.lower <= value <= p.upper:
            value = reflect(value, p.lower, p.upper)
            self._deviation = value - p.mean
        return value

    def step(self) -> float:
        """Advance one ``dt_s`` and return the new value. Pure Python, no numpy call."""
        normals = self._normals
        normal = normals.pop() if normals else self._normal()
        # x_{k+1} = e^{-mu h} x_k + sqrt(sigma^2 (1 - e^{-2 mu h})) n_k (Fossen sec. 10.3, exact)
        self._deviation = self._decay * self._deviation + self._noise * normal
        self.value = self._bounded()
        return self.value

    def series(self, samples: int) -> np.ndarray:
        """The current value followed by ``samples - 1`` steps, as an array."""
        out = np.empty(samples)
        if samples:
            out[0] = self.value
        for k in range(1, samples):
            out[k] = self.step()
        return out


@dataclass(frozen=True)
class CurrentConditions:
    """The current's speed [m/s] and direction (going TO, NED) [rad] processes."""

    speed: GaussMarkovParameters
    direction: GaussMarkovParameters

    def __post_init__(self) -> None:
        """Validate: speeds are never negative."""
        if self.speed.lower < 0.0:
            raise ConfigurationError(
                f"parameter 'speed.lower' must be >= 0, got {self.speed.lower!r}")

    def scaled(self, scale: FroudeScale) -> CurrentConditions:
        """The same current at model scale (speeds and times Froude-scaled, angles kept)."""
        return CurrentConditions(self.speed.scaled(scale, scale.speed),
                                 self.direction.scaled(scale, float))


class CurrentField:
    """A realised current: speed and direction advanced together every ``dt_s`` [s].

    ``rngs`` are two independent generators (speed, direction). :meth:`step` costs 0.45 us
    (min of 7 x 20000 steps, ``python -m bench.environment_step``, 2026-12-14).
    """

    def __init__(self, conditions: CurrentConditions, dt_s: float,
                 rngs: tuple[np.random.Generator, np.random.Generator]) -> None:
        self.conditions = conditions
        self.speed = GaussMarkovProcess(conditions.speed, dt_s, rngs[0])
        self.direction = GaussMarkovProcess(conditions.direction, dt_s, rngs[1])

    def step(self) -> tuple[float, float]:
        """Advance one step: (speed [m/s], direction going to [rad])."""
        return self.speed.step(), self.direction.step()

    def velocity_ned(self) -> tuple[float, float]:
        """(north, east) current velocity [m/s] now."""
        speed, direction = self.speed.value, self.direction.value
        return (speed * math.cos(direction), speed * math.sin(direction))

    def series(self, samples: int) -> tuple[np.ndarray, np.ndarray]:
        """(speed, direction) over ``samples`` steps, the first being the current values."""
        return self.speed.series(samples), self.direction.series(samples)
