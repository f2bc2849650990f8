"""The environmental load of N scenarios' steps (:class:`mass_sim.environment.loads.
sampled_loads.SampledLoads`), stepped together: U_env = J(psi) (tau_1 + tau_2 + tau_wind),
earth frame (NED) [N, N, N m], held over each plant step.

One source of truth: each scenario's step load is the scalar one's own compiled call
(:func:`load_of_step`: its stencil of grid nodes every ``interval_s``, the Lagrange cubic,
the wind load of Blendermann (1994) on the relative wind, J(psi)) on the scenario's own
stencil memory and hull arrays, in a compiled loop over the columns, so a column equals the
scalar load bit for bit and a batch step costs the interpreter one call. A step costs one
wave evaluation per scenario every interval_s / dt steps: docs/performance.md.
"""

from __future__ import annotations

from collections.abc import Sequence

import numba
import numpy as np
from numba.typed import List

from mass_sim.environment.loads.sampled_loads import (
    MEMORY,
    SampledLoads,
    evaluations_in,
    load_of_step,
)
from mass_sim.validation import ConfigurationError


class BatchHullLoads:
    """U_env of each step for the scenarios whose ``loads`` are given (None: no load there),
    all sampled on one grid of ``interval_s`` > 0 [s]."""

    def __init__(self, loads: Sequence[SampledLoads | None]) -> None:
        present = [load for load in loads if load is not None]
        intervals = {load.interval_s for load in present}
        if len(intervals) != 1 or 0.0 in intervals:
            raise ConfigurationError(f"the scenarios of a batch must share one load_interval_s "
                                     f"> 0, got {sorted(intervals)}")
        self.interval_s = intervals.pop()
        self.n = len(loads)
        self.members = np.asarray([j for j, load in enumerate(loads) if load is not None],
                                  dtype=np.int64)
        self.hulls = [load.loads for load in present]  # each member's HullLoads
        self._memories = np.zeros((len(present), MEMORY))  # each member's stencil
        arrays = [hull.arrays for hull in self.hulls]
        self._harmonics = List([harmonics for harmonics, _, _ in arrays])
        self._tables = List([table for _, table, _ in arrays])
        self._winds = List([wind for _, _, wind in arrays])

    @property
    def evaluations(self) -> int:
        """The grid nodes evaluated so far (by every member alive then)."""
        return max(evaluations_in(memory) for memory in self._memories)

    def for_step(self, t_s: float, state: np.ndarray, dt_s: float,
                 alive: np.ndarray) -> np.ndarray:
        """The load (3, N) [N, N, N m, earth] held over the step from ``t_s`` [s] of length
        ``dt_s`` [s] from the (6, N) ``state``; zero where no load or not ``alive`` (a
        frozen column's stencil is not moved)."""
        load = np.zeros((3, self.n))
        _loads_of_columns(t_s, state, dt_s, self.interval_s, self.members, alive,
                          self._memories, self._harmonics, self._tables, self._winds, load)
        return load


@numba.njit(cache=True, nogil=True)
def _loads_of_columns(t_s: float, state: np.ndarray, dt_s: float, interval_s: float,
                      members: np.ndarray, alive: np.ndarray, memories: np.ndarray,
                      harmonics: List, tables: List, winds: List, load: np.ndarray) -> None:
    """:func:`load_of_step` of member i (column ``members[i]``) into ``load``'s column,
    for every member alive."""
    for i in range(members.shape[0]):
        j = members[i]
        if alive[j]:
            load[0, j], load[1, j], load[2, j] = load_of_step(
                t_s, state[0, j], state[1, j], state[2, j], state[3, j], state[4, j],
                state[5, j], dt_s, interval_s, memories[i], harmonics[i], tables[i], winds[i])
