"""The offline closed loop (:func:`mass_control.offline.closed_loop.run_closed_loop`) for N
scenarios, in calm water or a sea, on the true state or through sensor noise, stepped
together, each with its own law.

What the scalar loop does per scenario, this does per column: RK4 at dt with the body wrench
held between samples (U_c = J(psi) tau at each step), in a sea with the step's current and
load held too (:class:`BatchSea`: the scalar plant's ``prepare_step``, then its
current steps after the step), the law behind its limits at the
schedule's sample steps (the same steps for all N) on the true state with the initial whole
turn of the yaw or, with sensors, on the odometry of :class:`BatchSensors` (a column
whose sample is lost or not yet due keeps its law's state and its held wrench), the
metrics accumulated on the fly, and the divergence check of every sample with the scenario's
own limits and the scalar loop's reason. A diverged scenario is frozen (its state no longer
advances, its metrics are None); the others go on. Scenarios may differ in vessel, Coriolis
form, mismatch, disturbance options, sea state and seed, reference, initial state, law and
its parameters, command and divergence limits, sensors (noise, latency, dropouts); they
share dt, duration, schedule and the load interval.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mass_control.batch.controller import BatchController, Reference, keep
from mass_control.batch.metrics import BatchMetrics
from mass_control.batch.plant import BatchPlant
from mass_control.batch.sea import BatchSea
from mass_control.batch.sensors import BatchSensors
from mass_control.controller.heading import initial_turn
from mass_control.laws.parameters import LawParameters
from mass_control.laws.registry import law_entry
from mass_control.offline.sampling import SampleSchedule
from mass_control.scenario import Scenario
from mass_sim.timing import NANOSECONDS, stamp_to_seconds
from mass_sim.validation import ConfigurationError


@dataclass(frozen=True)
class BatchRun:
    """One scenario's result: ``summary`` as :func:`mass_control.analysis.summary.run_summary`
    gives it (``wall_s``: the batch's wall time / N) and its saturation shares."""

    summary: dict
    saturation: dict


def law_parameters(scenarios: Sequence[Scenario], law: str) -> list[LawParameters]:
    """The validated parameters of ``law`` in each scenario, read once per distinct set of
    the scenario's overrides (reading the law's file is most of a batch's set-up)."""
    parsed: dict[str, LawParameters] = {}
    result = []
    for scenario in scenarios:
        key = repr(scenario.law_overrides.get(law, {}))
        if key not in parsed:
            parsed[key] = law_entry(law).parameters.from_mapping(scenario.law_parameters(law))
        result.append(parsed[key])
    return result


def unsupported_reason(scenario: Scenario) -> str | None:
    """Why the batch core cannot run ``scenario`` (None: it can, with any law)."""
    if not scenario.environment.is_calm and scenario.environment.load_interval_s == 0.0:
        return "load_interval_s 0 (the waves at every step)"
    return None


def _column_limits(scenarios: Sequence[Scenario]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each scenario's divergence bounds: error (3, N), velocity (3, N), command (N,)."""
    limits = [sc.limits for sc in scenarios]
    error = np.asarray([[lim.max_position_error_m, lim.max_position_error_m,
                         lim.max_yaw_error_rad] for lim in limits]).T
    speed = np.asarray([[lim.max_speed_m_s, lim.max_speed_m_s, lim.max_yaw_rate_rad_s]
                        for lim in limits]).T
    return error, speed, np.asarray([lim.max_command for lim in limits])


class _References:
    """The reference of every scenario at a time, sampled once per distinct trajectory."""

    def __init__(self, scenarios: Sequence[Scenario]) -> None:
        self.trajectories = list(dict.fromkeys(sc.trajectory for sc in scenarios))
        position = {trajectory: i for i, trajectory in enumerate(self.trajectories)}
        index = np.asarray([position[sc.trajectory] for sc in scenarios])
        self.index = None if len(self.trajectories) == 1 else index

    def sample(self, t_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(eta_d, eta_d_dot, eta_d_ddot), each (3, N) or (3, 1) to broadcast."""
        values = np.asarray([trajectory.sample(t_s) for trajectory in self.trajectories])
        columns = values.transpose(1, 2, 0)  # (3 quantities, 3 axes, distinct)
        if self.index is not None:
            columns = columns[:, :, self.index]
        return columns[0], columns[1], columns[2]


def _parameters(scenarios: Sequence[Scenario], laws: Sequence[str]) -> list[LawParameters]:
    """Each scenario's law parameters; a scenario the batch cannot run is refused with the
    reason."""
    for scenario, law in zip(scenarios, laws, strict=True):
        reason = unsupported_reason(scenario)
        if reason is not None:
            raise ConfigurationError(f"the batch core cannot run {law} here: {reason}")
    params: list[LawParameters | None] = [None] * len(scenarios)
    for law in set(laws):
        members = [j for j, name in enumerate(laws) if name == law]
        for j, parameters in zip(members, law_parameters([scenarios[j] for j in members], law),
                                 strict=True):
            params[j] = parameters
    return [p for p in params if p is not None]


def earth_from_body(c: np.ndarray, s: np.ndarray, body: np.ndarray) -> np.ndarray:
    """J(psi) @ body for (3, N) columns of the yaw's cos ``c`` and sin ``s``
    (``mass_sim.kinematics.earth_from_body``)."""
    return np.stack((c * body[0] - s * body[1], s * body[0] + c * body[1], body[2]))


def _sum(disturbance: np.ndarray | None, load: np.ndarray | None) -> np.ndarray | None:
    """U_d of a sample (3, N): the disturbance plus the step's load, as the scalar row."""
    if disturbance is None or load is None:
        return load if disturbance is None else disturbance
    return disturbance + load


def _law_on_odometry(controller: BatchController, sensors: BatchSensors, stamp_ns: int,
                     step: int, state: np.ndarray, eta_true: np.ndarray,
                     reference: Reference, held: np.ndarray) -> np.ndarray:
    """The body wrench tau (3, N) of a sample from the laws on the measured odometry and
    the desired yaw continued (:class:`BatchSensors`), as the scalar loop's
    ``_step_on_odometry``: where no sample arrived, the ``held`` wrench, the law untouched;
    a perfect column's law reads ``eta_true`` (its yaw turned) and the true velocity, as
    the scalar loop without a sensor."""
    eta, eta_dot, psi_d, received = sensors.measure(step, state, reference[0][2])
    eta_d = np.broadcast_to(reference[0], eta.shape).copy()
    if sensors.perfect is not None:
        eta = np.where(sensors.perfect, eta_true, eta)
        eta_dot = np.where(sensors.perfect, state[3:], eta_dot)
        psi_d = np.where(sensors.perfect, eta_d[2], psi_d)
    eta_d[2] = psi_d
    tau = controller.step(stamp_ns, eta, eta_dot, (eta_d, *reference[1:]), received)[0]
    return keep(received, tau, held)


def run_batch(scenarios: Sequence[Scenario], laws: str | Sequence[str], duration_s: float,
              schedule: SampleSchedule | None = None) -> list[BatchRun]:
    """Run ``laws`` (one per scenario, or one name for all) for n = round(duration / dt)
    steps, each law sampled at ``schedule``'s steps (every one by default); one
    :class:`BatchRun` per scenario."""
    n = len(scenarios)
    laws = [laws] * n if isinstance(laws, str) else list(laws)
    dt_s = scenarios[0].plant.dt_s
    if any(scenario.plant.dt_s != dt_s for scenario in scenarios) or len(laws) != n:
        raise ConfigurationError("the scenarios of a batch must share dt_s, one law each")
    params = _parameters(scenarios, laws)
    scalar_plants = [sc.plant.build_plant() for sc in scenarios]  # true model, disturbance, sea
    plant = BatchPlant([p.model for p in scalar_plants], [p.disturbance for p in scalar_plants])
    sea = BatchSea.of(scalar_plants)
    sensors = BatchSensors.of(scenarios, dt_s)
    controller = BatchController(params, [sc.plant.nominal_model() for sc in scenarios],
                                 [sc.command_limits for sc in scenarios])
    references = _References(scenarios)
    error_limit, speed_limit, command_limit = _column_limits(scenarios)
    metrics = BatchMetrics(n, np.asarray([sc.command_limits.max_abs for sc in scenarios]).T)
    state = np.asarray([sc.plant.initial_state for sc in scenarios], dtype=float).T.copy()
    dt_ns = round(dt_s * NANOSECONDS)
    steps = round(duration_s / dt_s)
    sample_steps = set((schedule or SampleSchedule()).steps(steps))
    tau = np.zeros((3, n))
    alive = np.ones(n, dtype=bool)
    diverged_at: list[float | None] = [None] * n
    reasons: list[str | None] = [None] * n
    turn: np.ndarray | None = None
    started = time.perf_counter()
    with np.errstate(all="ignore"):  # a diverging scenario may overflow; it is judged below
        for step in range(steps):
            stamp_ns = step * dt_ns
            t_s = stamp_to_seconds(stamp_ns)
            load = None if sea is None else sea.prepare_step(plant, t_s, state, dt_s, alive)
            if sensors is not None:
                sensors.record(step, state)
            if step in sample_steps:
                reference = references.sample(t_s)
                eta = state[:3].copy()
                if turn is None:
                    psi_d = np.broadcast_to(reference[0][2], (n,))
                    turn = np.asarray([initial_turn(psi, desired) for psi, desired
                                       in zip(eta[2].tolist(), psi_d.tolist())])
                eta[2] = np.where(turn != 0.0, eta[2] + turn, eta[2])
                eta_dot = state[3:]
                c, s = np.cos(eta[2]), np.sin(eta[2])
                if sensors is None:
                    tau, u = controller.step(stamp_ns, eta, eta_dot, reference)
                else:
                    tau = _law_on_odometry(controller, sensors, stamp_ns, step, state, eta,
                                           reference, tau)
                    trig = (np.cos(state[2]), np.sin(state[2]))
                    held = trig if sensors.perfect is None else (
                        np.where(sensors.perfect, c, trig[0]),
                        np.where(sensors.perfect, s, trig[1]))
                    u = earth_from_body(*held, tau)  # at the true yaw (perfect: the law's)
                d = plant.disturbance_earth(t_s, eta[2], eta_dot)
                metrics.add(t_s, alive, c, s, eta, reference[0], u, _sum(d, load))
                error = eta - reference[0]
                inside = ((np.abs(error) <= error_limit).all(axis=0)
                          & (np.abs(eta_dot) <= speed_limit).all(axis=0)
                          & (np.abs(u) <= command_limit).all(axis=0))
                newly = alive & ~inside
                for j in np.flatnonzero(newly):
                    diverged_at[j] = t_s
                    reasons[j] = scenarios[j].limits.violation(
                        tuple(error[:, j].tolist()), tuple(eta_dot[:, j].tolist()),
                        tuple(u[:, j].tolist()))
                    alive[j] = False
                if not alive.any():
                    break
            else:
                c, s = np.cos(state[2]), np.sin(state[2])
                u = earth_from_body(c, s, tau)
            state = plant.advance(t_s, state, u, dt_s, alive)
            if sea is not None:
                sea.after_step()
    wall_s = (time.perf_counter() - started) / n
    return [BatchRun(
        summary={"law": laws[j], "bounded": diverged_at[j] is None, "diverged_at_s": diverged_at[j],
                 "divergence_reason": reasons[j], "steps": int(metrics.samples[j]),
                 "wall_s": wall_s, "measured_on": "truth",
                 **metrics.summary(j, diverged_at[j] is None)},
        saturation=metrics.saturation_shares(j)) for j in range(n)]
