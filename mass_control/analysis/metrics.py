"""The metrics of docs/model-and-laws.md, computed from a :class:`RunSeries`.

Per axis (earth x, y, psi; body surge, sway, yaw for the second Eq. 32 table):

- Eq. 32 effort: mean_k |U_k| + mean_k |e_k| over the n samples k = 0..n-1;
- mean |U| and mean |e| separately; RMS and max |e| after ``settle_after_s`` (10 s);
- max |U|; chattering = mean_k |U_k - U_{k-1}| / (t_k - t_{k-1}) [N/s, N m/s];
- overshoot and settling time of the tracking error (definitions in docs/metrics.md).

Errors are in m and rad (yaw wrapped); commands in N and N m. A diverged run gets None for
every metric: its numbers would look fine and mean nothing.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mass_control.analysis.series import RunSeries

EARTH_AXES = ("x", "y", "psi")
BODY_AXES = ("surge", "sway", "yaw")
SETTLE_AFTER_S = 10.0


@dataclass(frozen=True)
class SettlingBands:
    """|e| bands for the settling time: planar [m] and yaw [rad]."""

    position_m: float = 0.1
    yaw_rad: float = 0.01

    def per_axis(self) -> np.ndarray:
        """(x, y, psi) bands."""
        return np.array([self.position_m, self.position_m, self.yaw_rad])


def per_axis(values: Sequence[float | None], axes: Sequence[str] = EARTH_AXES) -> dict:
    """{axis: value} with plain floats (or None) for JSON."""
    return {axis: (None if value is None else float(value)) for axis, value in zip(
        axes, values, strict=True)}


def effort_eq32(u: np.ndarray, e: np.ndarray) -> np.ndarray:
    """Eq. 32 per axis: mean |u| + mean |e| over all samples."""
    return np.abs(u).mean(axis=0) + np.abs(e).mean(axis=0)


def chattering_index(t_s: np.ndarray, u: np.ndarray) -> np.ndarray:
    """mean_k |U_k - U_{k-1}| / (t_k - t_{k-1}), per axis (rate of command change)."""
    if len(t_s) < 2:
        return np.zeros(u.shape[1])
    return (np.abs(np.diff(u, axis=0)) / np.diff(t_s)[:, None]).mean(axis=0)


def overshoot(e: np.ndarray) -> np.ndarray:
    """Per axis: the largest excursion of e beyond zero against the initial error's sign.

    For an axis whose initial error is zero, the largest |e| (any excursion is overshoot).
    """
    initial_sign = np.sign(e[0])
    against = np.where(initial_sign != 0, -initial_sign * e, np.abs(e))
    return np.maximum(against.max(axis=0), 0.0)


def settling_time(t_s: np.ndarray, e: np.ndarray, bands: np.ndarray) -> list[float | None]:
    """Per axis: the time from which |e| stays within its band to the end; None if never."""
    result: list[float | None] = []
    for axis in range(e.shape[1]):
        outside = np.flatnonzero(np.abs(e[:, axis]) > bands[axis])
        if outside.size == 0:
            result.append(float(t_s[0]))
        elif outside[-1] == len(t_s) - 1:
            result.append(None)
        else:
            result.append(float(t_s[outside[-1] + 1]))
    return result


def run_metrics(series: RunSeries, bands: SettlingBands | None = None,
                settle_after_s: float = SETTLE_AFTER_S) -> dict:
    """Every metric of one bounded run, keyed as in ``simulate --json`` (docs/metrics.md)."""
    bands = bands or SettlingBands()
    e = series.tracking_error()
    u = series.u_earth
    tau_body = series.to_body(u)
    e_body = series.to_body(e)
    late = series.t_s >= settle_after_s
    e_late = e[late]
    after = (per_axis(np.sqrt((e_late ** 2).mean(axis=0))),
             per_axis(np.abs(e_late).max(axis=0))) if late.any() else (
        per_axis([None] * 3), per_axis([None] * 3))  # a run shorter than 10 s
    return {
        "effort_eq32": per_axis(effort_eq32(u, e)),
        "effort_eq32_body": per_axis(effort_eq32(tau_body, e_body), BODY_AXES),
        "mean_abs_u": per_axis(np.abs(u).mean(axis=0)),
        "mean_abs_e": per_axis(np.abs(e).mean(axis=0)),
        "mean_abs_tau_body": per_axis(np.abs(tau_body).mean(axis=0), BODY_AXES),
        "mean_abs_e_body": per_axis(np.abs(e_body).mean(axis=0), BODY_AXES),
        "rms_error_after_10s": after[0],
        "max_abs_error_after_10s": after[1],
        "max_abs_u": per_axis(np.abs(u).max(axis=0)),
        "chattering": per_axis(chattering_index(series.t_s, u)),
        "overshoot": per_axis(overshoot(e)),
        "settling_time_s": per_axis(settling_time(series.t_s, e, bands.per_axis())),
        "disturbance_rms": per_axis([None] * 3 if series.disturbance_earth is None else
                                    np.sqrt(np.nanmean(series.disturbance_earth ** 2, axis=0))),
    }


def saturation_shares(series: RunSeries, max_abs: Sequence[float],
                      tolerance: float = 1e-9) -> dict:
    """Share of the samples whose body wrench tau = J^T U is at its saturation ``max_abs``
    [N, N, N m] (within ``tolerance`` relative), per body axis and on ``any`` axis."""
    at_limit = np.abs(series.to_body(series.u_earth)) >= np.asarray(max_abs) * (1.0 - tolerance)
    if not len(at_limit):
        return {**per_axis([0.0] * 3, BODY_AXES), "any": 0.0}
    return {**per_axis(at_limit.mean(axis=0), BODY_AXES), "any": float(at_limit.any(axis=1).mean())}


METRIC_KEYS = ("effort_eq32", "effort_eq32_body", "mean_abs_u", "mean_abs_e",
               "mean_abs_tau_body", "mean_abs_e_body", "rms_error_after_10s",
               "max_abs_error_after_10s", "max_abs_u", "chattering", "overshoot",
               "settling_time_s", "disturbance_rms")


def null_metrics() -> dict:
    """The metrics block of a diverged run: every value None, same keys."""
    return {key: per_axis([None] * 3, BODY_AXES if "body" in key else EARTH_AXES)
            for key in METRIC_KEYS}
