"""Output limits applied to the body wrench before it leaves the controller (safety contract).

Per axis of tau = (surge X [N], sway Y [N], yaw N [N m]) in ``base_link_frd``: a saturation
|tau_i| <= max_abs_i and, optionally, a rate limit |tau_i(t_k) - tau_i(t_{k-1})| <=
max_rate_i (t_k - t_{k-1}) with the real sample interval from the stamps. The rate limit
starts from zero at start-up and after a fault: that first sample gets zero on every
rate-limited axis, and the command ramps from there.

:class:`LimitedLaw` puts a law behind the limits: when a limit acts, the law is told the
applied command J(psi) tau_limited, so that the TDE's U_{k-1} (Eq. 12) is what the ship got,
not what the law asked for (docs/reliability.md). The law's sample, J^T, the limits and
that report are one compiled call (:func:`limited_sample`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np

from mass_control.laws import ControlLaw
from mass_control.laws.sample import applied_into, law_sample
from mass_control.reference.trajectory import ReferenceSample
from mass_sim.kinematics import Vec3
from mass_sim.measurement import body_from_earth_of, earth_from_body_of
from mass_sim.timing import NANOSECONDS
from mass_sim.validation import finite_vector, require_keys

ZERO: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class CommandLimits:
    """Saturation [N, N, N m] (> 0) and rate limits [N/s, N/s, N m/s] (0: no rate limit)."""

    max_abs: Vec3
    max_rate: Vec3 = ZERO

    def __post_init__(self) -> None:
        finite_vector(self.max_abs, "max_abs", strictly_positive=True)
        finite_vector(self.max_rate, "max_rate", minimum=0.0)

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any], where: str) -> CommandLimits:
        """From ``{max_abs: [X, Y, N], max_rate: [X, Y, N]}`` (max_rate optional)."""
        require_keys(mapping, ("max_abs", "max_rate"), where)
        return cls(finite_vector(mapping.get("max_abs", DEFAULT_LIMITS.max_abs),
                                 f"{where}.max_abs", strictly_positive=True),
                   finite_vector(mapping.get("max_rate", ZERO), f"{where}.max_rate",
                                 minimum=0.0))


# Sized for the paper's 25.8 kg model ship: about 1.6x the largest |X|, |Y| and 3x the
# largest |N| any law commands in the paper scenario (docs/reliability.md), so they never
# act there; a real vessel sets its own thruster limits.
DEFAULT_LIMITS = CommandLimits(max_abs=(500.0, 500.0, 100.0))


class CommandLimiter:
    """Applies :class:`CommandLimits`; remembers the last applied wrench for the rate limit."""

    def __init__(self, limits: CommandLimits) -> None:
        self.limits = limits
        self.saturated_samples = 0  # samples where any axis was clipped
        #: max_abs and max_rate, as :func:`limit_of` takes them.
        self.bounds = np.array([*limits.max_abs, *limits.max_rate])
        self.last = np.zeros(3)  # the last applied wrench [N, N, N m]
        self._last_stamp_ns: int | None = None

    def reset(self) -> None:
        """After a fault: the next command ramps (if rate limited) from zero."""
        self.last[:] = 0.0
        self._last_stamp_ns = None

    def interval_to(self, stamp_ns: int) -> float:
        """The time [s] since the last applied wrench (0 at the first), now ``stamp_ns``."""
        last, self._last_stamp_ns = self._last_stamp_ns, stamp_ns
        return 0.0 if last is None else (stamp_ns - last) / NANOSECONDS

    def count(self, changed: bool) -> None:
        """Count a sample whose wrench a limit changed."""
        self.saturated_samples += changed

    def apply(self, stamp_ns: int, tau: Vec3) -> Vec3:
        """The wrench that may be applied at ``stamp_ns`` [ns] instead of ``tau``."""
        x, y, n, changed = limit_of(self.bounds, self.last, self.interval_to(stamp_ns),
                                    tau[0], tau[1], tau[2])
        self.count(changed)
        return (x, y, n)


class LimitedLaw:
    """``law`` + ``limits``: one step gives the applied body wrench [N, N, N m]."""

    def __init__(self, law: ControlLaw, limits: CommandLimits) -> None:
        self.law = law
        self.limiter = CommandLimiter(limits)
        # Load the compiled sample now (once a process), so that no realtime sample pays it.
        zero = (0.0, 0.0, 0.0)
        limited_sample(law.sample_parameters, np.zeros_like(law.sample_state),
                       law.model.parameters, True, law.params.L, zero, zero, zero, zero, zero,
                       self.limiter.bounds, np.zeros(3), 0.0)

    def reset(self) -> None:
        """Forget the law's history and the limiter's last output (start-up, fault)."""
        self.law.reset()
        self.limiter.reset()

    def step(self, stamp_ns: int, eta: Vec3, eta_dot: Vec3, reference: ReferenceSample) -> Vec3:
        """The applied body wrench for the measurement at ``stamp_ns`` (see ControlLaw.step)."""
        law, limiter = self.law, self.limiter
        first, dt_s, limiter_dt_s = self.clock(stamp_ns)
        eta_d, eta_d_dot, eta_d_ddot = reference
        x, y, n, changed = limited_sample(
            law.sample_parameters, law.sample_state, law.model.parameters, first, dt_s, eta,
            eta_dot, eta_d, eta_d_dot, eta_d_ddot, limiter.bounds, limiter.last, limiter_dt_s)
        limiter.count(changed)
        return (x, y, n)

    def clock(self, stamp_ns: int) -> tuple[bool, float, float]:
        """Take a sample at ``stamp_ns``: (whether it is the law's first since a reset, its
        dt_k [s], the limiter's interval [s]), as :func:`limited_sample` takes them."""
        first, dt_s = self.law.interval_to(stamp_ns)
        return first, dt_s, self.limiter.interval_to(stamp_ns)


@numba.njit(cache=True, nogil=True)
def limit_of(bounds: np.ndarray, last: np.ndarray, dt_s: float, x: float, y: float,
             n: float) -> tuple[float, float, float, bool]:
    """:meth:`CommandLimiter.apply` on its ``bounds`` and ``last`` wrench (updated), ``dt_s``
    [s] since it: the limited (X, Y, N) and whether a limit changed it. Each bound is Python's
    max(-m, min(m, value)) to the letter, so a NaN gives +m, as it did."""
    wrench = (x, y, n)
    changed = False
    for i in range(3):
        value, m = wrench[i], bounds[i]
        value = value if value < m else m  # min(m, value)
        value = value if value > -m else -m  # max(-m, value)
        rate = bounds[3 + i]
        if rate != 0.0:
            high = last[i] + rate * dt_s
            value = value if value < high else high
            low = last[i] - rate * dt_s
            value = value if value > low else low
        changed = changed or value != wrench[i]
        last[i] = value
    return last[0], last[1], last[2], changed


@numba.njit(cache=True, nogil=True)
def limited_sample(p: np.ndarray, memory: np.ndarray, model: np.ndarray, first: bool,
                   dt_s: float, eta: Vec3, eta_dot: Vec3, eta_d: Vec3, eta_d_dot: Vec3,
                   eta_d_ddot: Vec3, bounds: np.ndarray, last: np.ndarray,
                   limiter_dt_s: float) -> tuple[float, float, float, bool]:
    """:meth:`LimitedLaw.step` in one call: the law's U_c (:func:`law_sample`), tau = J^T U_c,
    the limits (:func:`limit_of`) and, where they acted, the applied J tau told to the law;
    the applied (X, Y, N) [N, N, N m, body FRD] and whether a limit acted."""
    u = law_sample(p, memory, model, first, dt_s, eta, eta_dot, eta_d, eta_d_dot, eta_d_ddot)
    tau = body_from_earth_of(eta[2], u)
    x, y, n, changed = limit_of(bounds, last, limiter_dt_s, tau[0], tau[1], tau[2])
    if changed:
        u_x, u_y, u_n = earth_from_body_of(eta[2], (x, y, n))
        applied_into(p, memory, u_x, u_y, u_n)
    return x, y, n, changed
