"""The controller of every column: its own law behind its own limits, columns grouped by law
(one :class:`BatchLimitedLaw` per law over its columns), so that one batch of plants can mix
CST, ST-TDE and AST-TDE scenarios. The plant, which costs the most, is stepped for all."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mass_control.batch.laws import BatchLaw, Reference
from mass_control.batch.limits import BatchLimitedLaw
from mass_control.batch.model import BatchShipModel
from mass_control.controller.limits import CommandLimits
from mass_control.laws.parameters import LawParameters
from mass_sim.vessel import VesselParameters


def _columns(array: np.ndarray, index: np.ndarray | None) -> np.ndarray:
    """``array``'s columns ``index`` (all for None; a (3, 1) array broadcasts as it is)."""
    return array if index is None or array.shape[-1] == 1 else array[..., index]


class BatchController:
    """Per column: law ``params[j]`` on the nominal ``vessels[j]`` and ``coriolis[j]``,
    behind ``limits[j]``."""

    def __init__(self, params: Sequence[LawParameters], vessels: Sequence[VesselParameters],
                 coriolis: Sequence[str], limits: Sequence[CommandLimits]) -> None:
        self.n = len(params)
        laws = sorted({p.law for p in params})
        self.groups: list[tuple[np.ndarray | None, BatchLimitedLaw]] = []
        for law in laws:
            index = np.asarray([j for j, p in enumerate(params) if p.law == law])
            pick = [int(j) for j in index]
            model = BatchShipModel([vessels[j] for j in pick], [coriolis[j] for j in pick])
            limited = BatchLimitedLaw(BatchLaw([params[j] for j in pick], model),
                                      [limits[j] for j in pick])
            self.groups.append((None if len(laws) == 1 else index, limited))

    def step(self, stamp_ns: int, c: np.ndarray, s: np.ndarray, eta: np.ndarray,
             eta_dot: np.ndarray, reference: Reference,
             active: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(tau applied, U_c = J(psi) tau), both (3, N), for the sample at ``stamp_ns``,
        taken by the ``active`` columns (None: all; the others' values are not to be used)."""
        if len(self.groups) == 1:
            return self.groups[0][1].step(stamp_ns, c, s, eta, eta_dot, reference, active)
        tau, u_earth = np.empty((3, self.n)), np.empty((3, self.n))
        for index, limited in self.groups:
            tau[:, index], u_earth[:, index] = limited.step(
                stamp_ns, c[index], s[index], eta[:, index], eta_dot[:, index],
                tuple(_columns(r, index) for r in reference),
                None if active is None else active[index])
        return tau, u_earth
