"""The odometry each column's law receives, through its scenario's seeded sensor model.

Per column, what :meth:`mass_sim.sensors.model.SensorModel.measure` publishes and the
controller core reads back (the offline loop's ``_step_on_odometry``), at a sample step k
with the column's latency d:

    x_m = x_{k-d} + w_N,k,  y_m = y_{k-d} + w_E,k,  psi_m = psi_{k-d} + w_psi,k  (NED)
    (u_m, v_m, r_m) = J(psi_m)^T eta_dot_{k-d} + (w_u, w_v, w_r)_k               (body FRD)

or nothing: the sample is lost (the column's dropout process at step k) or k < d. Then the
odometry round trip and the heading's continuity, per column with the scalar code's own
compiled kernel (:func:`mass_control.controller.heading.continued_noisy_pose`): psi_m to the
quaternion and back, unwrapped against the column's last received measured yaw (before its
first sample, against the desired yaw), eta_dot_m = J(psi)(u_m, v_m, r_m); the desired yaw
unwrapped against the last received sample's
(:class:`mass_control.controller.heading.HeadingContinuity`, committed only where a sample
arrived). A column's odometry is thus the scalar loop's to the bit.

A column's noise and losses are its own scalar sensor model's (:meth:`Scenario.make_sensor`),
drawn in the same blocks of :data:`~mass_sim.sensors.model.BLOCK_STEPS` steps, so its
odometry is the scalar run's, seed for seed; a perfect column is marked (:attr:`perfect`),
its law reads the true state, as in the scalar loop.
"""

from __future__ import annotations

from collections.abc import Sequence

import numba
import numpy as np

from mass_control.controller.heading import continued_noisy_pose
from mass_control.scenario import Scenario
from mass_sim.sensors.model import BLOCK_STEPS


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
        self._n = n
        self._all = np.ones(n, dtype=bool)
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
        if self._history is not None:
            rows = (step - self.latency) % (self._longest + 1)
            state = self._history[rows, :, self._columns].T
        received = None
        if self._losses or step < self._longest:
            received = ~self._lost[:, offset] & (step >= self.latency)
        eta, eta_dot, psi_d = np.empty((3, self._n)), np.empty((3, self._n)), np.empty(self._n)
        _odometry_columns(state, self._noise, offset,
                          np.broadcast_to(desired_yaw, (self._n,)),
                          self._all if received is None else received, self._measured_yaw,
                          self._desired_yaw, self._received_any, eta, eta_dot, psi_d)
        return eta, eta_dot, psi_d, received


@numba.njit(cache=True, nogil=True)
def _odometry_columns(state: np.ndarray, noise: np.ndarray, row: int, desired_yaw: np.ndarray,
                      received: np.ndarray, measured_yaws: np.ndarray,
                      desired_yaws: np.ndarray, received_any: np.ndarray, eta: np.ndarray,
                      eta_dot: np.ndarray, psi_d: np.ndarray) -> None:
    """Per column j, the controller core's reading (:func:`continued_noisy_pose`, both yaws
    held once the column received a sample) of the noisy odometry of ``state[:, j]`` with
    ``noise[j, row]`` into ``eta``, ``eta_dot``, ``psi_d``; where ``received``, both yaws
    committed."""
    for j in range(state.shape[1]):
        held = received_any[j]
        x, y, psi, x_dot, y_dot, r, desired = continued_noisy_pose(
            (state[0, j], state[1, j], state[2, j], state[3, j], state[4, j], state[5, j]),
            noise[j], row, desired_yaw[j], desired_yaws[j], held, measured_yaws[j], held)
        eta[0, j], eta[1, j], eta[2, j] = x, y, psi
        eta_dot[0, j], eta_dot[1, j], eta_dot[2, j] = x_dot, y_dot, r
        psi_d[j] = desired
        if received[j]:
            measured_yaws[j], desired_yaws[j], received_any[j] = psi, desired, True
