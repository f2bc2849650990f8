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

The RK4 step is compiled (numba: :func:`advance_of`, the stages of
:func:`mass_sim.integrator.rk4_step` in the same order, on the model's and the
disturbance's parameter arrays), so a step costs the interpreter one call; the test checks
it against ``rk4_step`` on :meth:`Plant.derivative` bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numba
import numpy as np

from mass_sim.disturbance import Disturbance, force_of
from mass_sim.environment.directions import going_to
from mass_sim.environment.loads.sampled_loads import SampledLoads
from mass_sim.environment.realization import Environment
from mass_sim.integrator import State
from mass_sim.kinematics import Vec3
from mass_sim.model import ShipModel, acceleration_of, current_arguments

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
        # Load the compiled step now (about 0.2 s once a process, from numba's cache), so
        # that no step of a realtime run pays it.
        advance_of(model.parameters, disturbance.parameters, 0.0, (0.0,) * 6, ZERO, ZERO, 0.0,
                   0.0, False, 1e-3)

    def acceleration(self, t_s: float, state: State, u_earth: Sequence[float]) -> Vec3:
        """eta_ddot [m/s^2, rad/s^2] at time ``t_s`` with the command ``u_earth`` applied
        (and the step's held current and load)."""
        return acceleration_at(self.model.parameters, self.disturbance.parameters, t_s,
                               state[2], state[3], state[4], state[5], u_earth[0], u_earth[1],
                               u_earth[2], self.load_earth, *current_arguments(self.current_earth))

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
        following = advance_of(self.model.parameters, self.disturbance.parameters, t_s,
                               tuple(state), (u_earth[0], u_earth[1], u_earth[2]),
                               self.load_earth, *current_arguments(self.current_earth), dt_s)
        if self.environment is not None:
            self.environment.current.step()
        return following

    def step(self, t_s: float, state: State, u_earth: Sequence[float], dt_s: float) -> State:
        """:meth:`prepare_step` then :meth:`advance`."""
        self.prepare_step(t_s, state, dt_s)
        return self.advance(t_s, state, u_earth, dt_s)


_compiled = numba.njit(cache=True, nogil=True)


@_compiled
def acceleration_at(model: np.ndarray, disturbance: np.ndarray, t_s: float, psi: float,
                    xd: float, yd: float, r: float, u_x: float, u_y: float, u_n: float,
                    load: Vec3, current_north: float, current_east: float,
                    with_current: bool) -> Vec3:
    """:meth:`Plant.acceleration` on the parameter arrays of the model
    (:attr:`ShipModel.parameters`) and the disturbance (:attr:`Disturbance.parameters`)."""
    d_x, d_y, d_n = force_of(disturbance, t_s, psi, xd, yd, r)
    return acceleration_of(model, psi, xd, yd, r, u_x + d_x + load[0], u_y + d_y + load[1],
                           u_n + d_n + load[2], current_north, current_east, with_current)


@_compiled
def advance_of(model: np.ndarray, disturbance: np.ndarray, t_s: float, state: State,
               u_earth: Vec3, load: Vec3, current_north: float, current_east: float,
               with_current: bool, dt_s: float) -> State:
    """:meth:`Plant.advance`'s RK4 step from ``t_s`` [s] by ``dt_s`` [s]: the stages and
    sums of :func:`mass_sim.integrator.rk4_step` in its order, ``u_earth``, ``load`` and the
    current held."""
    half = 0.5 * dt_s
    u_x, u_y, u_n = u_earth
    x0, y0, p0, xd0, yd0, r0 = state
    a1 = acceleration_at(model, disturbance, t_s, p0, xd0, yd0, r0, u_x, u_y, u_n, load,
                         current_north, current_east, with_current)
    k1 = (xd0, yd0, r0, a1[0], a1[1], a1[2])
    s2 = _moved(state, half, k1)
    a2 = acceleration_at(model, disturbance, t_s + half, s2[2], s2[3], s2[4], s2[5], u_x,
                         u_y, u_n, load, current_north, current_east, with_current)
    k2 = (s2[3], s2[4], s2[5], a2[0], a2[1], a2[2])
    s3 = _moved(state, half, k2)
    a3 = acceleration_at(model, disturbance, t_s + half, s3[2], s3[3], s3[4], s3[5], u_x,
                         u_y, u_n, load, current_north, current_east, with_current)
    k3 = (s3[3], s3[4], s3[5], a3[0], a3[1], a3[2])
    s4 = _moved(state, dt_s, k3)
    a4 = acceleration_at(model, disturbance, t_s + dt_s, s4[2], s4[3], s4[4], s4[5], u_x,
                         u_y, u_n, load, current_north, current_east, with_current)
    k4 = (s4[3], s4[4], s4[5], a4[0], a4[1], a4[2])
    sixth = dt_s / 6.0
    return (x0 + sixth * (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0]),
            y0 + sixth * (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1]),
            p0 + sixth * (k1[2] + 2.0 * (k2[2] + k3[2]) + k4[2]),
            xd0 + sixth * (k1[3] + 2.0 * (k2[3] + k3[3]) + k4[3]),
            yd0 + sixth * (k1[4] + 2.0 * (k2[4] + k3[4]) + k4[4]),
            r0 + sixth * (k1[5] + 2.0 * (k2[5] + k3[5]) + k4[5]))


@_compiled
def _moved(state: State, h: float, k: State) -> State:
    """state + h k, the 6-state of an RK4 stage."""
    return (state[0] + h * k[0], state[1] + h * k[1], state[2] + h * k[2],
            state[3] + h * k[3], state[4] + h * k[4], state[5] + h * k[5])
