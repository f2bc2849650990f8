"""The sea of N scenarios' plants, stepped together: the current and the load each step
holds (:meth:`mass_sim.plant.Plant.prepare_step`), then the current's step after it.

Built from each scenario's own scalar plant (:meth:`PlantScenario.build_plant`), so the
realised sea of a column is the scalar run's, seed for seed; calm scenarios get zero columns.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mass_control.batch.current import BatchCurrent
from mass_control.batch.hull_loads import BatchHullLoads
from mass_control.batch.plant import BatchPlant
from mass_sim.plant import Plant


class BatchSea:
    """Current and U_env of the scenarios in a sea (the others calm)."""

    def __init__(self, plants: Sequence[Plant]) -> None:
        self.current = BatchCurrent([None if p.environment is None else p.environment.current
                                     for p in plants])
        loads = [p.loads for p in plants]
        self.loads = None if all(load is None for load in loads) else BatchHullLoads(loads)

    @staticmethod
    def of(plants: Sequence[Plant]) -> BatchSea | None:
        """The sea of the scenarios' scalar ``plants``, or None when every one is calm."""
        if all(p.environment is None for p in plants):
            return None
        return BatchSea(plants)

    def prepare_step(self, plant: BatchPlant, t_s: float, state: np.ndarray, dt_s: float,
                     alive: np.ndarray) -> np.ndarray | None:
        """Hold the current and U_env (3, N) [N, N, N m, earth] of the step from ``t_s``
        [s] in ``plant``; return U_env (None without loads)."""
        plant.current, plant.with_current = self.current.velocity, self.current.present
        if self.loads is not None:
            plant.load = self.loads.for_step(t_s, state, dt_s, alive)
        return plant.load

    def after_step(self) -> None:
        """The current's step, once per plant step."""
        self.current.step()
