"""The currents of N scenarios (:class:`mass_sim.environment.current.CurrentField`), stepped
together: each bounded Gauss-Markov process as a column, the same normals in the same order.

x_{k+1} = e^{-mu h} x_k + sqrt(sigma^2 (1 - e^{-2 mu h})) n_k (Fossen 2021 sec. 10.3, exact),
then reflection into [lower, upper] (:func:`mass_sim.environment.current.reflect`), with the
scalar process's operations in its order, so a column equals the scalar value bit for bit.
The normals are taken from each scalar process in blocks (:meth:`GaussMarkovProcess.take_normals`):
the scalar processes hand over their generators and are not stepped again.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mass_sim.environment.current import CurrentField, GaussMarkovProcess

_BLOCK = 1024  # steps of normals taken at once


class _ProcessColumns:
    """N :class:`GaussMarkovProcess` es as columns."""

    def __init__(self, processes: Sequence[GaussMarkovProcess]) -> None:
        self.processes = list(processes)
        params = [process.parameters for process in processes]
        self.mean = np.asarray([p.mean for p in params])
        self.lower = np.asarray([p.lower for p in params])
        self.upper = np.asarray([p.upper for p in params])
        self.decay, self.noise = np.asarray([process.decay_and_noise
                                             for process in processes]).T.copy()
        self.deviation = np.asarray([process.deviation for process in processes])
        self.value = np.asarray([process.value for process in processes])
        self._normals = np.empty((0, len(processes)))
        self._next = 0

    def step(self) -> None:
        """Advance every column one step."""
        if self._next == len(self._normals):
            self._normals = np.asarray([process.take_normals(_BLOCK)
                                        for process in self.processes]).T.copy()
            self._next = 0
        normal = self._normals[self._next]
        self._next += 1
        self.deviation = self.decay * self.deviation + self.noise * normal
        value = self.mean + self.deviation
        outside = (value < self.lower) | (value > self.upper)
        if outside.any():
            value = np.where(outside, _reflect(value, self.lower, self.upper), value)
            self.deviation = np.where(outside, value - self.mean, self.deviation)
        self.value = value


def _reflect(value: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """:func:`mass_sim.environment.current.reflect` per column."""
    width = upper - lower
    with np.errstate(divide="ignore", invalid="ignore"):
        folded = np.remainder(value - lower, 2.0 * width)
    folded = np.where(folded > width, 2.0 * width - folded, folded)
    inside = np.minimum(np.maximum(lower + folded, lower), upper)
    return np.where(width <= 0.0, lower, inside)


class BatchCurrent:
    """The water's velocity over ground of N scenarios (north, east) [m/s], stepped
    together; scenarios without a current have ``None`` in ``fields`` and a zero column."""

    def __init__(self, fields: Sequence[CurrentField | None]) -> None:
        self.members = np.asarray([j for j, field in enumerate(fields) if field is not None],
                                  dtype=int)
        self.all_members = len(self.members) == len(fields)
        present = [field for field in fields if field is not None]
        self.speed = _ProcessColumns([field.speed for field in present])
        self.direction = _ProcessColumns([field.direction for field in present])
        self.present = np.zeros(len(fields), dtype=bool)
        self.present[self.members] = True
        self.velocity = np.zeros((2, len(fields)))  # (north, east) [m/s], zero without one
        self._update()

    @property
    def north(self) -> np.ndarray:
        """The current's north velocity [m/s] (N,)."""
        return self.velocity[0]

    @property
    def east(self) -> np.ndarray:
        """The current's east velocity [m/s] (N,)."""
        return self.velocity[1]

    def _update(self) -> None:
        """(north, east) = V_c (cos beta_c, sin beta_c), beta_c the direction it flows TO."""
        speed, direction = self.speed.value, self.direction.value
        north, east = speed * np.cos(direction), speed * np.sin(direction)
        if self.all_members:
            self.velocity[0], self.velocity[1] = north, east
        else:
            self.velocity[0, self.members] = north
            self.velocity[1, self.members] = east

    def step(self) -> None:
        """Advance every current one step (after the plant's step, as the scalar plant)."""
        self.speed.step()
        self.direction.step()
        self._update()
