"""N plants (:class:`mass_sim.plant.Plant`) stepped together: each column by the scalar
plant's own compiled RK4 step (:func:`mass_sim.plant.advance_of`), with the command (and, in
a sea, the current and the load) held over the step. State (6, N): rows x, y, psi, x_dot,
y_dot, psi_dot (earth, NED, SI).

One source of truth: a column runs the very kernel the scalar plant runs, on the scalar
model's and disturbance's parameter arrays, so it equals the scalar step bit for bit; the
loop over the columns is compiled too, so a batch step costs the interpreter one call.
"""

from __future__ import annotations

from collections.abc import Sequence

import numba
import numpy as np

from mass_sim.disturbance import Disturbance, NoDisturbance, force_of
from mass_sim.model import ShipModel
from mass_sim.plant import advance_of

_compiled = numba.njit(cache=True, nogil=True)


class BatchPlant:
    """M(eta) eta_ddot = U_c + U_d - N (Eq. 2) per column, with each scenario's true
    ``models[j]`` and ``disturbances[j]`` (none or Eq. 29).

    In a sea, as :class:`mass_sim.plant.Plant`: ``current`` (north, east) (2, N) [m/s]
    (``with_current``: the columns whose scenario has one) and ``load`` U_env (3, N)
    [N, N, N m, earth] are held over a step (None: calm everywhere).
    """

    def __init__(self, models: Sequence[ShipModel], disturbances: Sequence[Disturbance]) -> None:
        self.models = np.stack([model.parameters for model in models])
        self.disturbances = np.stack([disturbance.parameters for disturbance in disturbances])
        self.has_disturbance = not all(isinstance(d, NoDisturbance) for d in disturbances)
        n = len(self.models)
        self.current: np.ndarray | None = None
        self.with_current = np.zeros(n, dtype=bool)
        self.load: np.ndarray | None = None
        self._zeros = np.zeros((3, n))
        self._all = np.ones(n, dtype=bool)

    def disturbance_earth(self, t_s: float, psi: np.ndarray,
                          eta_dot: np.ndarray) -> np.ndarray | None:
        """U_d (3, N) [N, N, N m, earth] at ``t_s`` [s] for the yaws ``psi`` (N,) [rad] and
        the earth velocities ``eta_dot`` (3, N); None when no column has a disturbance."""
        if not self.has_disturbance:
            return None
        return _disturbance_columns(self.disturbances, t_s, psi, eta_dot)

    def advance(self, t_s: float, state: np.ndarray, u_earth: np.ndarray, dt_s: float,
                alive: np.ndarray | None = None) -> np.ndarray:
        """The (6, N) state at ``t_s + dt_s`` with the earth command ``u_earth`` (3, N) and
        the held current and load; the columns not ``alive`` keep their state."""
        return _advance_columns(
            self.models, self.disturbances, t_s, state, u_earth,
            self._zeros if self.load is None else self.load,
            self._zeros if self.current is None else self.current, self.with_current, dt_s,
            self._all if alive is None else alive)


@_compiled
def _advance_columns(models: np.ndarray, disturbances: np.ndarray, t_s: float,
                     state: np.ndarray, u_earth: np.ndarray, load: np.ndarray,
                     current: np.ndarray, with_current: np.ndarray, dt_s: float,
                     alive: np.ndarray) -> np.ndarray:
    """:func:`advance_of` of every ``alive`` column; the others are copied."""
    following = state.copy()
    for j in range(state.shape[1]):
        if alive[j]:
            column = advance_of(
                models[j], disturbances[j], t_s,
                (state[0, j], state[1, j], state[2, j], state[3, j], state[4, j], state[5, j]),
                (u_earth[0, j], u_earth[1, j], u_earth[2, j]),
                (load[0, j], load[1, j], load[2, j]), current[0, j], current[1, j],
                with_current[j], dt_s)
            for i in range(6):
                following[i, j] = column[i]
    return following


@_compiled
def _disturbance_columns(disturbances: np.ndarray, t_s: float, psi: np.ndarray,
                         eta_dot: np.ndarray) -> np.ndarray:
    """:func:`force_of` of every column, (3, N)."""
    force = np.empty((3, psi.shape[0]))
    for j in range(psi.shape[0]):
        f = force_of(disturbances[j], t_s, psi[j], eta_dot[0, j], eta_dot[1, j], eta_dot[2, j])
        force[0, j], force[1, j], force[2, j] = f
    return force
