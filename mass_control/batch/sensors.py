"""The odometry each column's law receives, through its scenario's seeded sensor noise.

Per column, what :meth:`mass_sim.sensors.model.SensorModel.measure` publishes and the
controller core reads back (the offline loop's ``_step_on_odometry``), at a sample step k:

    x_m = x_k + w_N,k,  y_m = y_k + w_E,k,  psi_m = psi_k + w_psi,k     (NED, white + bias)
    (u_m, v_m, r_m) = J(psi_m)^T eta_dot_k + (w_u, w_v, w_r)_k          (body FRD)

then the odometry round trip: psi_m to the quaternion (0, 0, sin psi_m/2, cos psi_m/2) and
back by atan2, unwrapped against the previous measured yaw (at the first sample, against
the desired yaw), eta_dot_m = J(psi)(u_m, v_m, r_m); the desired yaw unwrapped against the
previous desired one (:class:`mass_control.controller.heading.HeadingContinuity`).

The noise of a column is its own scalar sensor model's (:meth:`Scenario.make_sensor`), drawn
in the same blocks of :data:`~mass_sim.sensors.model.BLOCK_STEPS` steps, so a column's
odometry is the scalar run's, seed for seed; a perfect column is marked (:attr:`perfect`),
its law reads the true state, as in the scalar loop. Latency and dropouts are not here
(:func:`unsupported_sensors`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mass_control.scenario import Scenario
from mass_sim.kinematics import TWO_PI
from mass_sim.sensors.model import BLOCK_STEPS
from mass_sim.sensors.parameters import SensorParameters


def unsupported_sensors(sensors: SensorParameters) -> str | None:
    """Why the batch core cannot measure through ``sensors`` (None: it can): a latency or
    dropouts would let a column's law skip samples the others take."""
    if sensors.latency_steps:
        return "sensors with latency"
    if sensors.dropout_probability > 0.0:
        return "sensors with dropouts"
    return None


def _unwrap(previous: np.ndarray, measured: np.ndarray) -> np.ndarray:
    """:func:`mass_sim.kinematics.unwrap_yaw` per column [rad]."""
    return measured + TWO_PI * np.round((previous - measured) / TWO_PI)


class BatchSensors:
    """The measured (eta, eta_dot) of N scenarios, sensor noise per column."""

    def __init__(self, scenarios: Sequence[Scenario], dt_s: float) -> None:
        models = [scenario.make_sensor(dt_s) for scenario in scenarios]
        self._sources = [(j, model.noise) for j, model in enumerate(models)
                         if model is not None and model.noise is not None]
        perfect = np.asarray([model is None for model in models])
        #: Columns whose law reads the true state as the scalar loop does (None: no column).
        self.perfect = perfect if perfect.any() else None
        self._block = np.zeros((len(scenarios), BLOCK_STEPS, 6))  # column, step, channel
        self._block_start = -BLOCK_STEPS
        self._measured_yaw: np.ndarray | None = None
        self._desired_yaw: np.ndarray | None = None

    @staticmethod
    def of(scenarios: Sequence[Scenario], dt_s: float) -> BatchSensors | None:
        """The sensors of ``scenarios``, or None when every one is perfect (the law then
        reads the true state, as the scalar loop does)."""
        if all(scenario.sensors.is_perfect for scenario in scenarios):
            return None
        return BatchSensors(scenarios, dt_s)

    def _noise(self, step: int) -> np.ndarray:
        """The noise (6, N) of plant step ``step`` (non-decreasing from call to call)."""
        while step - self._block_start >= BLOCK_STEPS:
            self._block_start += BLOCK_STEPS
            for j, source in self._sources:
                self._block[j] = source.block(BLOCK_STEPS)
        return np.ascontiguousarray(self._block[:, step - self._block_start].T)

    def measure(self, step: int, state: np.ndarray,
                desired_yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(eta, eta_dot, psi_d), each (3, N) but psi_d (N,), the law reads at plant step
        ``step`` of the true ``state`` (6, N), for the reference's yaw ``desired_yaw`` [rad]."""
        noise = self._noise(step)
        psi_m = state[2] + noise[2]
        c, s = np.cos(psi_m), np.sin(psi_m)
        u = c * state[3] + s * state[4] + noise[3]
        v = -s * state[3] + c * state[4] + noise[4]
        r = state[5] + noise[5]
        half = 0.5 * psi_m
        qz, qw = np.sin(half), np.cos(half)
        yaw = np.arctan2(2.0 * (qw * qz + 0.0), 1.0 - 2.0 * (0.0 + qz * qz))
        psi_d = (desired_yaw if self._desired_yaw is None
                 else _unwrap(self._desired_yaw, desired_yaw))
        psi = _unwrap(psi_d if self._measured_yaw is None else self._measured_yaw, yaw)
        self._measured_yaw, self._desired_yaw = psi, psi_d
        c, s = np.cos(psi), np.sin(psi)
        eta = np.stack((state[0] + noise[0], state[1] + noise[1], psi))
        return eta, np.stack((c * u - s * v, s * u + c * v, r)), psi_d
