"""The odometry each column's law receives, through its scenario's seeded sensor model.

Per column, what :meth:`mass_sim.sensors.model.SensorModel.measure` publishes and the
controller core reads back (the offline loop's ``_step_on_odometry``), at a sample step k
with the column's latency d:

    x_m = x_{k-d} + w_N,k,  y_m = y_{k-d} + w_E,k,  psi_m = psi_{k-d} + w_psi,k  (NED)
    (u_m, v_m, r_m) = J(psi_m)^T eta_dot_{k-d} + (w_u, w_v, w_r)_k               (body FRD)

or nothing: the sample is lost (the column's dropout process at step k) or k < d. Then the
odometry round trip: psi_m to the quaternion (0, 0, sin psi_m/2, cos psi_m/2) and back by
atan2, unwrapped against the column's last received measured yaw (before its first sample,
against the desired yaw), eta_dot_m = J(psi)(u_m, v_m, r_m); the desired yaw unwrapped
against the last received sample's (:class:`mass_control.controller.heading.HeadingContinuity`,
committed only where a sample arrived).

A column's noise and losses are its own scalar sensor model's (:meth:`Scenario.make_sensor`),
drawn in the same blocks of :data:`~mass_sim.sensors.model.BLOCK_STEPS` steps, so its
odometry is the scalar run's, seed for seed; a perfect column is marked (:attr:`perfect`),
its law reads the true state, as in the scalar loop.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mass_control.scenario import Scenario
from mass_sim.kinematics import TWO_PI
from mass_sim.sensors.model import BLOCK_STEPS


def _unwrap(previous: np.ndarray, measured: np.ndarray) -> np.ndarray:
    """:func:`mass_sim.kinematics.unwrap_yaw` per column [rad]."""
    return measured + TWO_PI * np.round((previous - measured) / TWO_PI)


class BatchSensors:
    """The measured (eta, eta_dot) of N scenarios, and which columns received a sample."""

    def __init__(self, scenarios: Sequence[Scenario], dt_s: float) -> None:
        n = len(scenarios)
        models = [scenario.make_sensor(dt_s) for scenario in scenarios]
        self._noises = [(j, model.noise) for j, model in enumerate(models)
                        if model is not None and model.noise is not None]
        self._losses = [(j, model.losses) for j, model in enumerate(models)
                        if model is not None and model.losses is not None]
        perfect = np.asarray([model is None for model in models])
        #: Columns whose law reads the true state as the scalar loop does (None: no column).
        self.perfect = perfect if perfect.any() else None
        self._noise = np.zeros((n, BLOCK_STEPS, 6))  # column, step, channel
        self._lost = np.zeros((n, BLOCK_STEPS), dtype=bool)
        self._block_start = -BLOCK_STEPS
        self.latency = np.asarray([0 if model is None else model.parameters.latency_steps
                                   for model in models])
        self._longest = int(self.latency.max())
        # The true states of the last ``longest`` + 1 steps, for the delayed columns.
        self._history = np.zeros((self._longest + 1, 6, n)) if self._longest else None
        self._columns = np.arange(n)
        self._measured_yaw = np.zeros(n)
        self._desired_yaw = np.zeros(n)
        self._received_any = np.zeros(n, dtype=bool)

    @staticmethod
    def of(scenarios: Sequence[Scenario], dt_s: float) -> BatchSensors | None:
        """The sensors of ``scenarios``, or None when every one is perfect (the law then
        reads the true state, as the scalar loop does)."""
        if all(scenario.sensors.is_perfect for scenario in scenarios):
            return None
        return BatchSensors(scenarios, dt_s)

    def record(self, step: int, state: np.ndarray) -> None:
        """Keep the true ``state`` (6, N) of plant step ``step`` (every step, before any
        :meth:`measure` of it) for the columns with a latency."""
        if self._history is not None:
            self._history[step % (self._longest + 1)] = state

    def _offset(self, step: int) -> int:
        """Draw the blocks up to the one holding ``step`` (non-decreasing); its offset."""
        while step - self._block_start >= BLOCK_STEPS:
            self._block_start += BLOCK_STEPS
            for j, noise in self._noises:
                self._noise[j] = noise.block(BLOCK_STEPS)
            for j, losses in self._losses:
                self._lost[j] = losses.block(BLOCK_STEPS)
        return step - self._block_start

    def measure(self, step: int, state: np.ndarray, desired_yaw: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
        """(eta, eta_dot, psi_d, received) the laws read at plant step ``step`` of the true
        ``state`` (6, N), for the reference's yaw ``desired_yaw`` [rad]: eta and eta_dot
        (3, N), psi_d (N,), and ``received`` (N,), the columns whose sample arrived (None:
        all of them). Where nothing arrived, the values are not to be used."""
        offset = self._offset(step)
        noise = np.ascontiguousarray(self._noise[:, offset].T)
        if self._history is not None:
            rows = (step - self.latency) % (self._longest + 1)
            state = self._history[rows, :, self._columns].T
        received = None
        if self._losses or step < self._longest:
            received = ~self._lost[:, offset] & (step >= self.latency)
        psi_m = state[2] + noise[2]
        c, s = np.cos(psi_m), np.sin(psi_m)
        u = c * state[3] + s * state[4] + noise[3]
        v = -s * state[3] + c * state[4] + noise[4]
        r = state[5] + noise[5]
        half = 0.5 * psi_m
        qz, qw = np.sin(half), np.cos(half)
        yaw = np.arctan2(2.0 * (qw * qz + 0.0), 1.0 - 2.0 * (0.0 + qz * qz))
        desired_yaw = np.broadcast_to(desired_yaw, yaw.shape)
        before = self._received_any
        psi_d = np.where(before, _unwrap(self._desired_yaw, desired_yaw), desired_yaw)
        psi = _unwrap(np.where(before, self._measured_yaw, psi_d), yaw)
        if received is None:
            self._measured_yaw, self._desired_yaw = psi, psi_d
            self._received_any = np.ones_like(before)
        else:
            self._measured_yaw = np.where(received, psi, self._measured_yaw)
            self._desired_yaw = np.where(received, psi_d, self._desired_yaw)
            self._received_any = before | received
        c, s = np.cos(psi), np.sin(psi)
        eta = np.stack((state[0] + noise[0], state[1] + noise[1], psi))
        return eta, np.stack((c * u - s * v, s * u + c * v, r)), psi_d, received
