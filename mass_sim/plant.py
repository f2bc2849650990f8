"""The simulated ship: model + disturbance, integrated with RK4 under a zero-order-hold input.

State: (x, y, psi, x_dot, y_dot, psi_dot), earth frame (NED), SI units, yaw unwrapped.
Input: U_c = (F_x, F_y, tau_psi) in the earth frame [N, N, N m] (Eq. 2). In a sea, two more
inputs are held over each step, like the command: the ocean current (earth-frame velocity
of the water [m/s]), which enters the damping through the relative velocity, never as a
force (:meth:`ShipModel.nominal_forces`), and the environmental load on the hull U_env
(waves, drift, wind: :class:`SampledLoads`, earth frame [N, N, N m]), added to U_d.

A step is :meth:`prepare_step` (the held current and load of the step, from the state at
its start) then :meth:`advance` (RK4 with them held; the current's process steps once);
:meth:`step` does both. Callers that log or publish the load call the two themselves.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from mass_sim.disturbance import Disturbance
from mass_sim.environment.directions import going_to
from mass_sim.environment.loads.sampled_loads import SampledLoads
from mass_sim.environment.realization import Environment
from mass_sim.integrator import State, rk4_step
from mass_sim.kinematics import Vec3
from mass_sim.model import ShipModel

ZERO: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class SeaAtVessel:
    """The sea a step's state meets, for logging: at the body origin, earth frame (NED).

    ``wave_elevation_m`` (up positive), the air's and the water's velocity over ground
    (north, east, 0) [m/s] (the direction they move TO), and the step's held load U_env
    [N, N, N m].
    """

    wave_elevation_m: float
    wind_velocity_ned: Vec3
    current_velocity_ned: Vec3
    load_earth: Vec3


class Plant:
    """M(eta) eta_ddot = U_c + U_d - C eta_dot - D eta_dot (Eq. 2), stepped by RK4.

    U_d = the ``disturbance`` (e.g. Eq. 29, evaluated at every RK4 stage) + U_env (the
    ``loads``, held over the step).
    """

    def __init__(self, model: ShipModel, disturbance: Disturbance,
                 environment: Environment | None = None,
                 loads: SampledLoads | None = None) -> None:
        self.model = model
        self.disturbance = disturbance
        self.environment = environment
        self.loads = loads
        self.current_earth: Vec3 | None = None  # the water's velocity (north, east, 0) [m/s]
        self.load_earth: Vec3 = ZERO  # U_env held over the step [N, N, N m]

    def acceleration(self, t_s: float, state: State, u_earth: Sequence[float]) -> Vec3:
        """eta_ddot [m/s^2, rad/s^2] at time ``t_s`` with the command ``u_earth`` applied
        (and the step's held current and load)."""
        psi = state[2]
        eta_dot = (state[3], state[4], state[5])
        d_x, d_y, d_n = self.disturbance.force_earth(t_s, psi, eta_dot)
        e_x, e_y, e_n = self.load_earth
        force = (u_earth[0] + d_x + e_x, u_earth[1] + d_y + e_y, u_earth[2] + d_n + e_n)
        return self.model.acceleration(psi, eta_dot, force, self.current_earth)

    def derivative(self, t_s: float, state: State, u_earth: Sequence[float]) -> State:
        """d/dt of the 6-state."""
        a_x, a_y, a_n = self.acceleration(t_s, state, u_earth)
        return (state[3], state[4], state[5], a_x, a_y, a_n)

    def disturbance_earth(self, t_s: float, state: State) -> Vec3:
        """The whole U_d at ``t_s`` in ``state``: the disturbance plus the held load."""
        d_x, d_y, d_n = self.disturbance.force_earth(t_s, state[2], state[3:])
        e_x, e_y, e_n = self.load_earth
        return (d_x + e_x, d_y + e_y, d_n + e_n)

    def prepare_step(self, t_s: float, state: State, dt_s: float) -> Vec3:
        """Hold the current and U_env for the step from ``t_s``; return U_env (earth).

        U_env is the ``loads``' value for the step (:class:`SampledLoads`: interpolated
        from its time grid, or evaluated at the step's midpoint t + h/2 with the pose
        predicted there by h/2 eta_dot), held over the four RK4 stages (docs/environment.md,
        "Once per step" and "Sampled, not per step").
        """
        environment = self.environment
        if environment is None:
            return ZERO
        north, east = environment.current.velocity_ned()
        self.current_earth = (north, east, 0.0)
        if self.loads is None:
            return ZERO
        self.load_earth = self.loads.for_step(t_s, state, dt_s)
        return self.load_earth

    def sea_at_vessel(self, t_s: float, state: State) -> SeaAtVessel | None:
        """What the prepared step's sea is at the vessel at ``t_s`` (None in calm water)."""
        environment = self.environment
        if environment is None:
            return None
        zeta, wind_speed = environment.at(t_s, state[0], state[1])
        wind_to = going_to(environment.wind.direction_from_rad)
        return SeaAtVessel(zeta, (wind_speed * math.cos(wind_to), wind_speed * math.sin(wind_to),
                                  0.0), self.current_earth or ZERO, self.load_earth)

    def advance(self, t_s: float, state: State, u_earth: Sequence[float], dt_s: float) -> State:
        """The state at ``t_s + dt_s`` with ``u_earth`` and the prepared inputs held; then
        the current's process steps once, so every path that steps the plant once per dt
        (offline, the plant node) sees the same current sequence under the same seed."""
        following = rk4_step(self.derivative, t_s, state, u_earth, dt_s)
        if self.environment is not None:
            self.environment.current.step()
        return following

    def step(self, t_s: float, state: State, u_earth: Sequence[float], dt_s: float) -> State:
        """:meth:`prepare_step` then :meth:`advance`."""
        self.prepare_step(t_s, state, dt_s)
        return self.advance(t_s, state, u_earth, dt_s)
