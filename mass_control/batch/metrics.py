"""The metrics of a run (:func:`mass_control.analysis.metrics.run_metrics` and
:func:`saturation_shares`) accumulated sample by sample for N scenarios, so that no series
is kept: sums, maxima and the last sample outside the settling band, per axis and scenario.

The definitions are those of docs/metrics.md; sums are sequential where numpy's means of a
series may sum pairwise, which differs in the last bits only (relative 1e-13 over 10^5
samples). A diverged scenario's metrics are None, as in the scalar summary; its saturation
shares and sample count stop at the sample that diverged.
"""

from __future__ import annotations

import numpy as np

from mass_control.analysis.metrics import (
    BODY_AXES,
    SETTLE_AFTER_S,
    SettlingBands,
    null_metrics,
    per_axis,
)
from mass_sim.kinematics import TWO_PI

SATURATION_TOLERANCE = 1e-9  # as saturation_shares


class BatchMetrics:
    """Accumulators of the metrics of N runs; :meth:`add` one sample, :meth:`summary` one
    scenario's block (the keys of ``run_summary`` without law, outcome and wall time)."""

    def __init__(self, n: int, max_abs: np.ndarray, bands: SettlingBands | None = None,
                 settle_after_s: float = SETTLE_AFTER_S) -> None:
        self.bands = (bands or SettlingBands()).per_axis()[:, None]
        self.settle_after_s = settle_after_s
        self.at_limit = max_abs * (1.0 - SATURATION_TOLERANCE)
        zeros = np.zeros((3, n))
        self.sums = {name: zeros.copy() for name in (
            "u", "e", "tau_body", "e_body", "e_late_sq", "chattering", "d_sq")}
        self.max_u, self.max_e_late, self.overshoot = zeros.copy(), zeros.copy(), zeros.copy()
        self.last_outside = np.full((3, n), -1)
        self.saturated = np.zeros((3, n), dtype=np.int64)
        self.saturated_any = np.zeros(n, dtype=np.int64)
        self.samples = np.zeros(n, dtype=np.int64)  # samples recorded per scenario
        self.t_s: list[float] = []
        self.late = 0
        self._yaw_turns: np.ndarray | None = None
        self._initial_sign: np.ndarray | None = None
        self._previous: tuple[float, np.ndarray] | None = None

    def add(self, t_s: float, recorded: np.ndarray, c: np.ndarray, s: np.ndarray,
            eta: np.ndarray, eta_d: np.ndarray, u: np.ndarray,
            disturbance: np.ndarray | None) -> None:
        """One sample at ``t_s`` [s] of the scenarios where ``recorded`` (N,): the law's eta
        (3, N) and its yaw's cos and sin, the reference, the earth command, U_d (or None)."""
        e = eta - eta_d
        if self._yaw_turns is None:  # RunSeries.tracking_error: the first yaw error's turns
            self._yaw_turns = TWO_PI * np.round(e[2] / TWO_PI)
        e[2] -= self._yaw_turns
        abs_e, abs_u = np.abs(e), np.abs(u)
        e_body = np.stack((c * e[0] + s * e[1], -s * e[0] + c * e[1], e[2]))
        tau_body = np.stack((c * u[0] + s * u[1], -s * u[0] + c * u[1], u[2]))
        sums = self.sums
        sums["u"] += abs_u
        sums["e"] += abs_e
        sums["tau_body"] += np.abs(tau_body)
        sums["e_body"] += np.abs(e_body)
        if t_s >= self.settle_after_s:
            sums["e_late_sq"] += e ** 2
            np.maximum(self.max_e_late, abs_e, out=self.max_e_late)
            self.late += 1
        np.maximum(self.max_u, abs_u, out=self.max_u)
        if self._previous is not None:
            t_previous, u_previous = self._previous
            sums["chattering"] += np.abs(u - u_previous) / (t_s - t_previous)
        self._previous = (t_s, u)
        if self._initial_sign is None:
            self._initial_sign = np.sign(e)
        against = np.where(self._initial_sign != 0, -self._initial_sign * e, abs_e)
        np.maximum(self.overshoot, against, out=self.overshoot)
        index = len(self.t_s)
        self.last_outside[abs_e > self.bands] = index
        if disturbance is not None:
            sums["d_sq"] += disturbance ** 2
        at_limit = (np.abs(tau_body) >= self.at_limit) & recorded
        self.saturated += at_limit
        self.saturated_any += at_limit.any(axis=0)
        self.samples += recorded
        self.t_s.append(t_s)

    def summary(self, j: int, bounded: bool) -> dict:
        """Scenario ``j``'s metrics, keyed as ``run_metrics`` (all None when diverged)."""
        if not bounded:
            return null_metrics()
        n = len(self.t_s)
        sums = {name: value[:, j] for name, value in self.sums.items()}
        mean_u, mean_e = sums["u"] / n, sums["e"] / n
        mean_tau, mean_e_body = sums["tau_body"] / n, sums["e_body"] / n
        late = self.late > 0
        none3 = [None] * 3
        settling = []
        for last in self.last_outside[:, j]:
            settling.append(self.t_s[0] if last < 0 else None if last == n - 1
                            else self.t_s[last + 1])
        return {
            "effort_eq32": per_axis(mean_u + mean_e),
            "effort_eq32_body": per_axis(mean_tau + mean_e_body, BODY_AXES),
            "mean_abs_u": per_axis(mean_u),
            "mean_abs_e": per_axis(mean_e),
            "mean_abs_tau_body": per_axis(mean_tau, BODY_AXES),
            "mean_abs_e_body": per_axis(mean_e_body, BODY_AXES),
            "rms_error_after_10s": per_axis(np.sqrt(sums["e_late_sq"] / self.late)
                                            if late else none3),
            "max_abs_error_after_10s": per_axis(self.max_e_late[:, j] if late else none3),
            "max_abs_u": per_axis(self.max_u[:, j]),
            "chattering": per_axis(sums["chattering"] / (n - 1) if n > 1 else [0.0] * 3),
            "overshoot": per_axis(np.maximum(self.overshoot[:, j], 0.0)),
            "settling_time_s": per_axis(settling),
            "disturbance_rms": per_axis(np.sqrt(sums["d_sq"] / n)),
        }

    def saturation_shares(self, j: int) -> dict:
        """``saturation_shares`` of scenario ``j``: per body axis and ``any``."""
        n = int(self.samples[j])
        if n == 0:
            return {**per_axis([0.0] * 3, BODY_AXES), "any": 0.0}
        return {**per_axis(self.saturated[:, j] / n, BODY_AXES),
                "any": float(self.saturated_any[j] / n)}
