"""The offline closed loop: plant (RK4 at dt) and a law stepped at the sampled steps, no ROS.

At a sample step i (every step by default, see :class:`SampleSchedule`): measure
(eta, eta_dot) at t_i = i dt, sample the reference at t_i, compute U_c, limit the body
wrench tau = J^T U_c (:class:`LimitedLaw`), then hold tau in the body frame (the thrusters
turn with the ship) while the plant integrates, U_c = J(psi) tau at each step, until the next
sample: exactly what the plant node does with a wrench message. Times are integer
nanoseconds, as ROS stamps carry them, so a lockstep ROS run sees the same dt to the last
bit. Rows are recorded at the sample steps. The law sees the plant's yaw moved by the whole
turns that put the first yaw error within pi, as the controller does with a quaternion's yaw
(:mod:`mass_control.controller.heading`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numba
import numpy as np

from mass_control.analysis.divergence import DivergenceLimits
from mass_control.analysis.run_outcome import RunOutcome
from mass_control.analysis.series import RunSeries
from mass_control.controller.heading import (
    HeadingContinuity,
    continued_noisy_pose,
    initial_turn,
)
from mass_control.controller.limits import (
    DEFAULT_LIMITS,
    CommandLimits,
    LimitedLaw,
    limited_sample,
)
from mass_control.laws import ControlLaw
from mass_control.laws.tde import TimeDelayEstimationLaw
from mass_control.offline.sampling import SampleSchedule
from mass_control.reference.trajectory import Trajectory
from mass_sim.integrator import State
from mass_sim.kinematics import Vec3
from mass_sim.measurement import command_from_body_wrench, odometry_from_state
from mass_sim.plant import Plant
from mass_sim.sensors.model import SensorModel
from mass_sim.timing import NANOSECONDS, stamp_to_seconds


@dataclass(kw_only=True)
class ClosedLoopRun(RunOutcome):
    """An offline run: its outcome, with the step and duration it was asked for [s]."""

    dt_s: float
    duration_s: float


def run_closed_loop(plant: Plant, law: ControlLaw, trajectory: Trajectory,
                    initial_state: State, duration_s: float, dt_s: float,
                    limits: DivergenceLimits | None = None,
                    command_limits: CommandLimits = DEFAULT_LIMITS,
                    schedule: SampleSchedule | None = None,
                    sensor: SensorModel | None = None) -> ClosedLoopRun:
    """Integrate n = round(duration / dt) steps, stepping the law at ``schedule``'s steps
    (every one by default) on the odometry of ``sensor`` (None: the true state); stop at the
    first divergent sample."""
    limits = limits or DivergenceLimits()
    dt_ns = round(dt_s * NANOSECONDS)
    steps = round(duration_s / dt_s)
    sample_steps = set((schedule or SampleSchedule()).steps(steps))
    with_tde = isinstance(law, TimeDelayEstimationLaw)
    limited = LimitedLaw(law, command_limits)
    heading = HeadingContinuity()
    rows: list[tuple] = []
    state = tuple(initial_state)
    tau: tuple[float, ...] = (0.0, 0.0, 0.0)
    diverged_at_s = reason = None
    turn: float | None = None  # the true yaw's whole turns, chosen at the first sample
    limited.reset()
    started = time.perf_counter()
    for step in range(steps):
        stamp_ns = step * dt_ns
        t_s = stamp_to_seconds(stamp_ns)
        load = plant.prepare_step(t_s, state, dt_s)
        if step in sample_steps:
            eta, eta_dot = state[:3], state[3:]
            reference = trajectory.sample(t_s)
            if turn is None:
                turn = initial_turn(eta[2], reference[0][2])
            if turn:
                eta = (eta[0], eta[1], eta[2] + turn)
            if sensor is None:
                tau = limited.step(stamp_ns, eta, eta_dot, reference)
            else:
                tau = _step_on_odometry(limited, heading, sensor, step, state, stamp_ns,
                                        reference, tau)
            u = command_from_body_wrench(state[2], tau) if sensor else \
                command_from_body_wrench(eta[2], tau)
            k1, k2 = law.gains
            d = plant.disturbance.force_earth(t_s, eta[2], eta_dot)
            row = (t_s, eta, eta_dot, reference[0], reference[1], u, law.sliding_surface, k1,
                   k2, (d[0] + load[0], d[1] + load[1], d[2] + load[2]))
            if with_tde:
                eta_ddot = plant.acceleration(t_s, state, u)
                row += (law.tde_estimate, law.perturbation(eta, eta_dot, eta_ddot, u))
            rows.append(row)
            error = tuple(a - b for a, b in zip(eta, reference[0], strict=True))
            reason = limits.violation(error, eta_dot, u)
            if reason is not None:
                diverged_at_s = t_s
                break
        else:
            if sensor is not None:
                sensor.record(step, state)
            u = command_from_body_wrench(state[2], tau)
        state = plant.advance(t_s, state, u, dt_s)
    wall_s = time.perf_counter() - started
    return ClosedLoopRun(law=law.name, dt_s=dt_s, duration_s=duration_s,
                         series=_series_from_rows(rows, with_tde), wall_s=wall_s,
                         diverged_at_s=diverged_at_s, divergence_reason=reason)


def _step_on_odometry(limited: LimitedLaw, heading: HeadingContinuity, sensor: SensorModel,
                      step: int, state: State, stamp_ns: int, reference: tuple,
                      tau: tuple[float, ...]) -> tuple[float, ...]:
    """The body wrench on the odometry ``sensor`` publishes at ``step``, as the controller
    core computes it (the yaw continued by :class:`HeadingContinuity`); a noisy sample is
    made and read and the limited law stepped on it in one compiled call
    (:func:`_noisy_limited_sample`, the same bits as the message's round trip and
    :meth:`LimitedLaw.step`); a lost sample keeps the held ``tau``."""
    inputs = sensor.inputs(step, state)
    if inputs is None:
        return tau
    measured, row = inputs
    if row is None:
        eta, eta_dot, psi_d = heading.measure(odometry_from_state(measured), reference[0][2])
        position_d = reference[0]
        if psi_d != position_d[2]:  # the desired yaw continued by whole turns
            reference = ((position_d[0], position_d[1], psi_d), *reference[1:])
        tau = limited.step(stamp_ns, eta, eta_dot, reference)
        heading.commit(eta[2], psi_d)
        return tau
    law, limiter = limited.law, limited.limiter
    first, dt_s, limiter_dt_s = limited.clock(stamp_ns)
    x, y, n, changed, psi, psi_d = _noisy_limited_sample(
        measured, sensor.noise_rows, row, *heading.held_yaws(), law.sample_parameters,
        law.sample_state, law.model.parameters, first, dt_s, *reference, limiter.bounds,
        limiter.last, limiter_dt_s)
    limiter.count(changed)
    heading.commit(psi, psi_d)
    return (x, y, n)


@numba.njit(cache=True, nogil=True)
def _noisy_limited_sample(state: State, noise_rows: np.ndarray, row: int,
                          previous_desired: float, has_desired: bool,
                          previous_measured: float, has_measured: bool, p: np.ndarray,
                          memory: np.ndarray, model: np.ndarray, first: bool, dt_s: float,
                          eta_d: Vec3, eta_d_dot: Vec3, eta_d_ddot: Vec3, bounds: np.ndarray,
                          last: np.ndarray,
                          limiter_dt_s: float) -> tuple[float, float, float, bool, float, float]:
    """:func:`continued_noisy_pose` and, on its reading with the desired yaw continued,
    :func:`limited_sample`: the applied (X, Y, N) [N, N, N m], whether a limit acted, and
    the measured and desired yaws to commit [rad]. One call, because each of numba's
    dispatches costs the loop 1.5-3 us in place."""
    x, y, psi, x_dot, y_dot, r, psi_d = continued_noisy_pose(
        state, noise_rows, row, eta_d[2], previous_desired, has_desired, previous_measured,
        has_measured)
    tau_x, tau_y, tau_n, changed = limited_sample(
        p, memory, model, first, dt_s, (x, y, psi), (x_dot, y_dot, r), (eta_d[0], eta_d[1], psi_d),
        eta_d_dot, eta_d_ddot, bounds, last, limiter_dt_s)
    return tau_x, tau_y, tau_n, changed, psi, psi_d


_VECTOR_FIELDS = ("eta", "eta_dot", "eta_d", "eta_d_dot", "u_earth", "sliding_surface", "k1",
                  "k2", "disturbance_earth")
_TDE_FIELDS = ("tde_estimate", "perturbation_true")


def _series_from_rows(rows: list[tuple], with_tde: bool) -> RunSeries:
    names = _VECTOR_FIELDS + (_TDE_FIELDS if with_tde else ())
    columns = list(zip(*rows, strict=True)) if rows else [()] * (1 + len(names))
    arrays = {name: np.asarray(column, dtype=float).reshape(-1, 3)
              for name, column in zip(names, columns[1:], strict=True)}
    return RunSeries(t_s=np.asarray(columns[0], dtype=float), **arrays)
