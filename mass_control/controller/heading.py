"""One continuous yaw for the law: the turn of the measured and the desired heading.

Odometry and reference messages carry yaw as a quaternion, so each only knows it to within
whole turns. The law must see continuous yaws and a yaw error without 2 pi jumps
(docs/model-and-laws.md, Frames), so:

- the measured yaw is unwrapped against the previous measured sample;
- the desired yaw is unwrapped against the previous desired sample (a new reference horizon
  is continued from the last one, never moved next to the measurement);
- at the first sample, and after every restart of the law, the measured yaw takes the whole
  turn that puts it within pi of the desired yaw: the initial yaw error is the short way
  round, and from then on it is continuous, so it may grow past pi (docs/decisions.md).

The offline loop applies the same rule to the plant's continuous yaw (:func:`initial_turn`),
so that offline, lockstep and a bag give the same errors.
"""

from __future__ import annotations

import numba
import numpy as np

from mass_sim.integrator import State
from mass_sim.kinematics import TWO_PI, Vec3, unwrap_yaw
from mass_sim.measurement import (
    OdometrySample,
    measurement_from_odometry,
    noisy_pose,
    unwrap_yaw_of,
)


def initial_turn(measured_yaw: float, desired_yaw: float) -> float:
    """The multiple of 2 pi [rad] that puts ``measured_yaw`` within pi of ``desired_yaw``."""
    return TWO_PI * round((desired_yaw - measured_yaw) / TWO_PI)


class HeadingContinuity:
    """Continuous measured and desired yaw [rad] across samples and reference horizons."""

    def __init__(self) -> None:
        self._measured: float | None = None
        self._desired: float | None = None
        # Load the compiled reading now (once a process, from numba's cache), so that no
        # sample of a realtime controller pays it.
        continued_noisy_pose((0.0,) * 6, np.zeros((1, 6)), 0, 0.0, 0.0, False, 0.0, False)
        measurement_from_odometry(OdometrySample(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0),
                                  0.0)

    def restart(self) -> None:
        """The next measured yaw starts a new turn choice (law restart); the desired yaw
        stays continuous (the reference does not restart)."""
        self._measured = None

    def desired(self, yaw: float) -> float:
        """``yaw`` of the reference, unwrapped against the previous desired yaw."""
        return yaw if self._desired is None else unwrap_yaw(self._desired, yaw)

    def anchor(self, desired_yaw: float) -> float:
        """The yaw [rad] a measured yaw is unwrapped against: the previous measured yaw, or,
        at a (re)start, ``desired_yaw`` (the initial error is then within pi)."""
        return desired_yaw if self._measured is None else self._measured

    def measure(self, sample: OdometrySample, desired_yaw: float) -> tuple[Vec3, Vec3, float]:
        """(eta, eta_dot) of ``sample`` with its yaw continued (:meth:`anchor`), and the
        desired yaw continued (:meth:`desired`) [rad]; :meth:`commit` them once used."""
        psi_d = self.desired(desired_yaw)
        eta, eta_dot = measurement_from_odometry(sample, self.anchor(psi_d))
        return eta, eta_dot, psi_d

    def held_yaws(self) -> tuple[float, bool, float, bool]:
        """(previous desired yaw, whether one is held, previous measured yaw, whether one is
        held) [rad], as :func:`continued_noisy_pose` takes them."""
        measured, desired = self._measured, self._desired
        return (0.0 if desired is None else desired, desired is not None,
                0.0 if measured is None else measured, measured is not None)

    def commit(self, measured_yaw: float, desired_yaw: float) -> None:
        """Remember the yaws of a sample that was used."""
        self._measured, self._desired = measured_yaw, desired_yaw


@numba.njit(cache=True, nogil=True)
def continued_noisy_pose(state: State, noise_rows: np.ndarray, row: int, desired_yaw: float,
                          previous_desired: float, has_desired: bool,
                          previous_measured: float,
                          has_measured: bool) -> tuple[float, ...]:
    """:meth:`HeadingContinuity.measure` of the odometry a sensor model makes from the true
    ``state`` and the noise ``noise_rows[row]`` (:meth:`SensorModel.inputs`), on the held
    yaws (:meth:`HeadingContinuity.held_yaws`), without building the sample: the same bits
    (:meth:`desired`, :meth:`anchor` and :func:`noisy_pose`), flat (x, y, psi, x_dot,
    y_dot, psi_dot, psi_d). The offline loop calls it with the law's sample in one call,
    the batch core per column."""
    psi_d = unwrap_yaw_of(previous_desired, desired_yaw) if has_desired else desired_yaw
    anchor = previous_measured if has_measured else psi_d
    n = noise_rows[row]
    (x, y, psi), (x_dot, y_dot, r) = noisy_pose(state, (n[0], n[1], n[2], n[3], n[4], n[5]),
                                                anchor)
    return x, y, psi, x_dot, y_dot, r, psi_d
