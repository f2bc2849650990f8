"""The controller of every column: its own law behind its own limits, as the scalar code's
compiled sample (:func:`mass_control.controller.limits.limited_sample`, what
:meth:`LimitedLaw.step` calls) per column in a compiled loop, so that one batch can mix CST,
ST-TDE and AST-TDE scenarios with their options and limits, and each column's command is the
scalar law's to the bit.

The scenarios of a batch are offered the same sample stamps; a column takes a sample only
where ``active`` says so (its odometry arrived), so its first sample, its intervals and its
state are its own, as the scalar law's that is stepped on the samples it receives.
"""

from __future__ import annotations

from collections.abc import Sequence

import numba
import numpy as np

from mass_control.controller.limits import CommandLimiter, CommandLimits, limited_sample
from mass_control.laws.parameters import LawParameters
from mass_control.laws.sample import MEMORY, parameters_of, reset_memory
from mass_sim.measurement import earth_from_body_of
from mass_sim.model import ShipModel

Reference = tuple[np.ndarray, np.ndarray, np.ndarray]  # eta_d, eta_d_dot, eta_d_ddot


def keep(mask: np.ndarray | None, new: np.ndarray, old: np.ndarray) -> np.ndarray:
    """``new`` in the columns of ``mask`` (N,), ``old`` elsewhere (None: ``new`` everywhere)."""
    return new if mask is None else np.where(mask, new, old)


class BatchController:
    """Per column j: law ``params[j]`` on the nominal ``models[j]``, behind ``limits[j]``;
    each column's parameters and state are the rows of arrays, as the scalar law's."""

    def __init__(self, params: Sequence[LawParameters], models: Sequence[ShipModel],
                 limits: Sequence[CommandLimits]) -> None:
        self.n = n = len(params)
        self.parameters = np.stack([parameters_of(p) for p in params])
        self.states = np.zeros((n, MEMORY))
        for row, state in zip(self.parameters, self.states, strict=True):
            reset_memory(row, state)
        self.models = np.stack([model.parameters for model in models])
        self.bounds = np.stack([CommandLimiter(lim).bounds for lim in limits])
        self.last = np.zeros((n, 3))  # each limiter's last applied wrench
        self.big_l = np.asarray([p.L for p in params])
        self.previous_ns = np.zeros(n, dtype=np.int64)
        self.started = np.zeros(n, dtype=bool)
        self._all = np.ones(n, dtype=bool)

    def step(self, stamp_ns: int, eta: np.ndarray, eta_dot: np.ndarray, reference: Reference,
             active: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(tau applied [N, N, N m, body], U_c = J(psi) tau [earth]), both (3, N), for the
        measurements (eta, eta_dot) (3, N) at ``stamp_ns``, taken by the ``active`` columns
        (None: all; the others keep their state, their values are not to be used)."""
        tau, u_earth = np.zeros((3, self.n)), np.zeros((3, self.n))
        shape = (3, self.n)
        _limited_columns(stamp_ns, self.parameters, self.states, self.models, self.bounds,
                         self.last, self.big_l, self.previous_ns, self.started, eta, eta_dot,
                         *(np.broadcast_to(r, shape) for r in reference),
                         self._all if active is None else active, tau, u_earth)
        return tau, u_earth


@numba.njit(cache=True, nogil=True)
def _limited_columns(stamp_ns: int, parameters: np.ndarray, states: np.ndarray,
                     models: np.ndarray, bounds: np.ndarray, last: np.ndarray,
                     big_l: np.ndarray, previous_ns: np.ndarray, started: np.ndarray,
                     eta: np.ndarray, eta_dot: np.ndarray, eta_d: np.ndarray,
                     eta_d_dot: np.ndarray, eta_d_ddot: np.ndarray, active: np.ndarray,
                     tau: np.ndarray, u_earth: np.ndarray) -> None:
    """Per active column j, :meth:`LimitedLaw.step`: the interval from the column's stamps
    (L and a limiter at rest at its first sample, as ``ControlLaw.interval_to`` and
    ``CommandLimiter.interval_to``), :func:`limited_sample`, and U_c = J(psi) tau."""
    for j in range(eta.shape[1]):
        if not active[j]:
            continue
        first = not started[j]
        dt_s = big_l[j] if first else (stamp_ns - previous_ns[j]) / 1_000_000_000
        x, y, n, _ = limited_sample(
            parameters[j], states[j], models[j], first, dt_s,
            (eta[0, j], eta[1, j], eta[2, j]), (eta_dot[0, j], eta_dot[1, j], eta_dot[2, j]),
            (eta_d[0, j], eta_d[1, j], eta_d[2, j]),
            (eta_d_dot[0, j], eta_d_dot[1, j], eta_d_dot[2, j]),
            (eta_d_ddot[0, j], eta_d_ddot[1, j], eta_d_ddot[2, j]), bounds[j], last[j],
            0.0 if first else dt_s)
        previous_ns[j], started[j] = stamp_ns, True
        tau[0, j], tau[1, j], tau[2, j] = x, y, n
        u_x, u_y, u_n = earth_from_body_of(eta[2, j], (x, y, n))
        u_earth[0, j], u_earth[1, j], u_earth[2, j] = u_x, u_y, u_n
