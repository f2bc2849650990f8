"""What the three laws share: sample timing, the compiled sample, and the logged signals.

A law is stepped once per measurement with the measurement's own stamp [ns]; the interval
dt_k is the real time since the previous sample (never an assumed period). The first sample
has no predecessor: the law treats it as preceded by samples at spacing ``L`` on a
constant-velocity history (the rest state when the ship starts at rest, as the paper does).
The equations of a sample are in :mod:`mass_control.laws.sample`.
"""

from __future__ import annotations

import numpy as np

from mass_control.laws.parameters import LawParameters
from mass_control.laws.sample import (
    K1,
    K2,
    MEMORY,
    S,
    law_sample,
    parameters_of,
    reset_memory,
)
from mass_control.reference.trajectory import ReferenceSample
from mass_sim.kinematics import Vec3
from mass_sim.model import ShipModel
from mass_sim.timing import NANOSECONDS


class ControlLaw:
    """A sampled trajectory-tracking law producing the earth-frame command U_c [N, N, N m].

    After each :meth:`step`, ``sliding_surface``, ``gains`` and ``tde_estimate`` hold the
    signals the paper plots (Figs. 3-5).
    """

    def __init__(self, params: LawParameters, model: ShipModel) -> None:
        self.params = params
        self.model = model
        #: The law's parameters and its state, as :func:`law_sample` takes them.
        self.sample_parameters = parameters_of(params)
        self.sample_state = np.zeros(MEMORY)
        self._previous_stamp_ns: int | None = None
        # Load the compiled sample now (once a process, from numba's cache) on scratch
        # memory, so that no sample of a realtime controller pays it.
        zero = (0.0, 0.0, 0.0)
        law_sample(self.sample_parameters, np.zeros(MEMORY), model.parameters, True, params.L, zero,
                   zero, zero, zero, zero)
        self.reset()

    @property
    def name(self) -> str:
        """The law's registry name (``cst``, ``st_tde``, ``ast_tde``), from its parameters."""
        return self.params.law

    def reset(self) -> None:
        """Forget all history: the next sample is treated as the first one."""
        reset_memory(self.sample_parameters, self.sample_state)
        self._previous_stamp_ns = None

    @property
    def sliding_surface(self) -> Vec3:
        """s of the last sample, per axis [m/s, m/s, rad/s]."""
        return self._vector(S)

    @property
    def gains(self) -> tuple[Vec3, Vec3]:
        """(k1, k2) used at the last sample."""
        return self._vector(K1), self._vector(K2)

    @property
    def tde_estimate(self) -> Vec3 | None:
        """The TDE perturbation estimate P~ of Eq. 12 [N, N, N m], or None without TDE."""
        return None

    def step(self, stamp_ns: int, eta: Vec3, eta_dot: Vec3,
             reference: ReferenceSample) -> Vec3:
        """The command U_c for the measurement (eta, eta_dot) taken at ``stamp_ns``.

        ``eta`` carries the unwrapped yaw. Raises ValueError if the stamp does not advance.
        """
        first, dt_s = self.interval_to(stamp_ns)
        eta_d, eta_d_dot, eta_d_ddot = reference
        return law_sample(self.sample_parameters, self.sample_state, self.model.parameters,
                          first, dt_s, eta, eta_dot, eta_d, eta_d_dot, eta_d_ddot)

    def interval_to(self, stamp_ns: int) -> tuple[bool, float]:
        """Take a sample at ``stamp_ns``: (whether it is the first since a reset, dt_k [s], L
        for the first). Raises ValueError if the stamp does not advance."""
        previous = self._previous_stamp_ns
        if previous is None:
            self._previous_stamp_ns = stamp_ns
            return True, self.params.L
        if stamp_ns <= previous:
            raise ValueError(
                f"{self.name}: sample stamp {stamp_ns} ns does not advance past "
                f"{previous} ns")
        self._previous_stamp_ns = stamp_ns
        return False, (stamp_ns - previous) / NANOSECONDS

    def set_applied_command(self, u_applied: Vec3) -> None:
        """Tell the law the earth-frame command really applied after the last :meth:`step`
        (e.g. saturated). Laws without memory of their command ignore it."""

    def _vector(self, at: int) -> Vec3:
        """Three doubles of the law's state from index ``at``."""
        return tuple(self.sample_state[at:at + 3].tolist())
