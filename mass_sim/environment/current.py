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

import numba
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
    bounds), so a run has no start-up transient. Each step costs one normal, drawn in blocks
    of 1024 from ``rng``; the values are computed a block at a time by a compiled loop
    (:func:`_advance`, the recursion and the reflection in the order of their Python form),
    so a step costs the interpreter a list pop.
    """

    def __init__(self, parameters: GaussMarkovParameters, dt_s: float,
                 rng: np.random.Generator) -> None:
        finite_float(dt_s, "dt_s", strictly_positive=True)
        self.parameters = parameters
        self.dt_s = dt_s
        self._rng = rng
        self._decay, self._noise = exact_discretisation(parameters.mu_per_s, parameters.sigma,
                                                        dt_s)
        normals = rng.standard_normal(_NORMALS_PER_BLOCK)
        deviation = parameters.sigma * float(normals[0])
        value = parameters.mean + deviation
        if not parameters.lower <= value <= parameters.upper:
            value = reflect(value, parameters.lower, parameters.upper)
            deviation = value - parameters.mean
        self.value = value
        self._deviation = deviation  # at the last value computed (the end of the block ahead)
        self._normals = normals[1:]  # not yet used
        self._ahead: list[float] = []  # the next values, reversed (pop() takes them in order)

    def take(self, count: int) -> np.ndarray:
        """The values after each of the next ``count`` steps (consumed: :attr:`value` is the
        last), as :meth:`step` would give them one by one."""
        values = np.empty(count)
        done = min(count, len(self._ahead))
        if done:
            values[:done] = self._ahead[:-done - 1:-1]
            del self._ahead[-done:]
        p = self.parameters
        while done < count:
            if not len(self._normals):
                self._normals = self._rng.standard_normal(_NORMALS_PER_BLOCK)
            used = min(count - done, len(self._normals))
            self._deviation = _advance(self._deviation, self._decay, self._noise,
                                       self._normals[:used], p.mean, p.lower, p.upper,
                                       values[done:done + used])
            self._normals = self._normals[used:]
            done += used
        if count:
            self.value = float(values[-1])
        return values

    def step(self) -> float:
        """Advance one ``dt_s`` and return the new value."""
        ahead = self._ahead
        if not ahead:
            self._ahead = ahead = self.take(_NORMALS_PER_BLOCK)[::-1].tolist()
        self.value = ahead.pop()
        return self.value

    def series(self, samples: int) -> np.ndarray:
        """The current value followed by ``samples - 1`` steps, as an array."""
        if not samples:
            return np.empty(0)
        return np.concatenate(([self.value], self.take(samples - 1)))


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

    ``rngs`` are two independent generators (speed, direction). The velocity is computed a
    block of steps at a time with the processes' values (:meth:`take_velocities`), so that
    :meth:`step` costs a list pop (``python -m bench.environment_step``).
    """

    def __init__(self, conditions: CurrentConditions, dt_s: float,
                 rngs: tuple[np.random.Generator, np.random.Generator]) -> None:
        self.conditions = conditions
        self.speed = GaussMarkovProcess(conditions.speed, dt_s, rngs[0])
        self.direction = GaussMarkovProcess(conditions.direction, dt_s, rngs[1])
        self._now = tuple(_velocities(np.array([self.speed.value]),
                                      np.array([self.direction.value]))[0].tolist())
        self._ahead: list[tuple[float, float]] = []  # reversed, as the processes'

    def take_velocities(self, count: int) -> np.ndarray:
        """(north, east) [m/s] after each of the next ``count`` steps, (count, 2), consumed
        (a caller that steps many currents together, ``mass_control.batch``, takes them in
        blocks; :meth:`velocity_ned` then lags behind: do not mix the two)."""
        return _velocities(self.speed.take(count), self.direction.take(count))

    def step(self) -> None:
        """Advance one step."""
        ahead = self._ahead
        if not ahead:
            block = self.take_velocities(_NORMALS_PER_BLOCK)[::-1]
            self._ahead = ahead = list(map(tuple, block.tolist()))
        self._now = ahead.pop()

    def velocity_ned(self) -> tuple[float, float]:
        """(north, east) current velocity [m/s] now: V_c (cos beta_c, sin beta_c)."""
        return self._now

    def series(self, samples: int) -> tuple[np.ndarray, np.ndarray]:
        """(speed, direction) over ``samples`` steps, the first being the current values (of
        a field not stepped yet)."""
        return self.speed.series(samples), self.direction.series(samples)


_compiled = numba.njit(cache=True, nogil=True)
_reflect = _compiled(reflect)  # the same source, compiled


@_compiled
def _advance(deviation: float, decay: float, noise: float, normals: np.ndarray, mean: float,
             lower: float, upper: float, values: np.ndarray) -> float:
    """``values[k]``: the process after the step taking ``normals[k]``, from ``deviation``;
    the deviation after the last."""
    for k in range(normals.shape[0]):
        # x_{k+1} = e^{-mu h} x_k + sqrt(sigma^2 (1 - e^{-2 mu h})) n_k (Fossen sec. 10.3, exact)
        deviation = decay * deviation + noise * normals[k]
        value = mean + deviation
        if not lower <= value <= upper:
            value = _reflect(value, lower, upper)
            deviation = value - mean
        values[k] = value
    return deviation


@_compiled
def _velocities(speeds: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """(north, east) = V_c (cos beta_c, sin beta_c) of each pair, (count, 2) [m/s]."""
    out = np.empty((speeds.shape[0], 2))
    for k in range(speeds.shape[0]):
        out[k, 0] = speeds[k] * math.cos(directions[k])
        out[k, 1] = speeds[k] * math.sin(directions[k])
    return out
