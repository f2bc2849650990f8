"""N plants (:class:`mass_sim.plant.Plant`) stepped by one RK4 with the command (and, in a
sea, the current and the load) held over the step. State (6, N): rows x, y, psi, x_dot,
y_dot, psi_dot (earth, NED, SI)."""

from __future__ import annotations

import numpy as np

from mass_control.batch.disturbance import BatchDisturbance
from mass_control.batch.model import BatchShipModel, Columns, body_velocities


class BatchPlant:
    """M(eta) eta_ddot = U_c + U_d - N (Eq. 2) per column, with each scenario's true model.

    In a sea, as :class:`mass_sim.plant.Plant`: ``current`` (north, east) [m/s] and ``load``
    U_env (3, N) [N, N, N m, earth] are held over a step (None: calm everywhere).
    """

    def __init__(self, model: BatchShipModel, disturbance: BatchDisturbance) -> None:
        self.model = model
        self.disturbance = disturbance
        self.current: tuple[np.ndarray, np.ndarray] | None = None
        self.load: np.ndarray | None = None

    def acceleration(self, t_s: float, state: np.ndarray, u_earth: Columns,
                     trig: tuple[np.ndarray, np.ndarray] | None = None) -> Columns:
        """eta_ddot [m/s^2, rad/s^2] at ``t_s`` [s] with the earth command ``u_earth``;
        ``trig``: cos and sin of the state's yaw, if the caller has them."""
        psi, xd, yd, r = state[2], state[3], state[4], state[5]
        c, s = (np.cos(psi), np.sin(psi)) if trig is None else trig
        u, v = body_velocities(c, s, xd, yd)
        d = self.disturbance.force_earth(t_s, c, s, u, v, r)
        force = u_earth if d is None else (u_earth[0] + d[0], u_earth[1] + d[1],
                                           u_earth[2] + d[2])
        if self.load is not None:
            e = self.load
            force = (force[0] + e[0], force[1] + e[1], force[2] + e[2])
        n = self.model.nominal_forces(c, s, xd, yd, r, u, v, self.current)
        return self.model.inverse_inertia_times(
            c, s, (force[0] - n[0], force[1] - n[1], force[2] - n[2]))

    def derivative(self, t_s: float, state: np.ndarray, u_earth: Columns,
                   trig: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """d/dt of the (6, N) state."""
        rate = np.empty_like(state)
        rate[:3] = state[3:]
        rate[3], rate[4], rate[5] = self.acceleration(t_s, state, u_earth, trig)
        return rate

    def advance(self, t_s: float, state: np.ndarray, u_earth: Columns, dt_s: float,
                trig: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """The state at ``t_s + dt_s``: :func:`mass_sim.integrator.rk4_step`, column-wise;
        ``trig``: cos and sin of the state's yaw, if the caller has them."""
        half = 0.5 * dt_s
        k1 = self.derivative(t_s, state, u_earth, trig)
        k2 = self.derivative(t_s + half, state + half * k1, u_earth)
        k3 = self.derivative(t_s + half, state + half * k2, u_earth)
        k4 = self.derivative(t_s + dt_s, state + dt_s * k3, u_earth)
        sixth = dt_s / 6.0
        return state + sixth * (k1 + 2.0 * (k2 + k3) + k4)
