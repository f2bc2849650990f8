"""The currents of N scenarios (:class:`mass_sim.environment.current.CurrentField`), stepped
together: each column's velocities are its own scalar field's, taken a block of steps at a
time (:meth:`CurrentField.take_velocities`: the bounded Gauss-Markov recursion and the
reflection of the scalar code, compiled), so a column equals the scalar current bit for bit
and a step costs two column copies.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mass_sim.environment.current import CurrentField

_BLOCK = 1024  # steps of velocities taken at once


class BatchCurrent:
    """The water's velocity over ground of N scenarios (north, east) [m/s], stepped
    together; scenarios without a current have ``None`` in ``fields`` and a zero column."""

    def __init__(self, fields: Sequence[CurrentField | None]) -> None:
        self.fields = [field for field in fields if field is not None]
        self.members = np.asarray([j for j, field in enumerate(fields) if field is not None],
                                  dtype=int)
        self.present = np.zeros(len(fields), dtype=bool)
        self.present[self.members] = True
        self.velocity = np.zeros((2, len(fields)))  # (north, east) [m/s], zero without one
        self.velocity[:, self.members] = np.asarray([field.velocity_ned()
                                                     for field in self.fields]).T
        self._block = np.empty((2, len(self.members), 0))  # (north, east), member, step
        self._next = 0

    @property
    def north(self) -> np.ndarray:
        """The current's north velocity [m/s] (N,)."""
        return self.velocity[0]

    @property
    def east(self) -> np.ndarray:
        """The current's east velocity [m/s] (N,)."""
        return self.velocity[1]

    def step(self) -> None:
        """Advance every current one step (after the plant's step, as the scalar plant)."""
        if self._next == self._block.shape[2]:
            self._block = np.stack([field.take_velocities(_BLOCK).T for field in self.fields],
                                   axis=1)
            self._next = 0
        self.velocity[:, self.members] = self._block[:, :, self._next]
        self._next += 1
