"""Super-twisting with time-delay estimation: ST-TDE and AST-TDE (Eq. 12-15).

P~_k = U_{k-1} - N_{k-1} - Mbar eta_ddot_hat_k                      (Eq. 12)
eta_ddot_hat_k = second divided difference of eta_k, eta_{k-1}, eta_{k-2} (Eq. 13; with equal
                 intervals L it is (eta_k - 2 eta_{k-1} + eta_{k-2}) / L^2)
U_k = Mbar v_k + N_k + P~_k                                          (Eq. 14)
    = U_{k-1} + Mbar (v_k - eta_ddot_hat_k) + N_k - N_{k-1}          (Eq. 15)

Sample intervals (docs/decisions.md, "TDE at other sample rates"): with
``mbar_scaling: interval`` (the default) the Mbar of sample k is Mbar h_k / L, h_k = t_k -
t_{k-1} from the stamps. The TDE loop then keeps the time constant L M / Mbar the paper
tuned at L = 1 ms whatever the odometry rate (at h_k = L it is the paper's Mbar exactly);
``constant`` keeps Mbar, which makes the TDE ten times slower at 100 Hz and loses tracking.

Two options against sensor noise (docs/sensors.md, "What noise does to the TDE"; both off by
default, i.e. the paper's law): ``tde_filter_hz`` f_c > 0 passes P~ through a first-order
low-pass before Eq. 14 (the low-pass filtered TDE: U_k = Mbar v_k + N_k + P~f_k, P~f_k =
a P~f_{k-1} + (1 - a) P~_k, a = e^{-2 pi f_c L}), and ``state_filter_hz`` f_p > 0 takes the
velocity and the acceleration of the law (the surface, N and eta_ddot_hat of Eq. 12) from a
critically damped alpha-beta-gamma filter on the measured pose with its poles at f_p
(:class:`mass_sim.sensors.filters.AlphaBetaGammaFilter`) instead of the odometry's twist and
the second difference. Both filters assume samples every L (their corner frequencies scale
with the sample rate otherwise).

U_{k-1} is the command that was really applied (:meth:`TimeDelayEstimationLaw.step` stores
its own output; a caller that limits the command reports the applied one with
:meth:`TimeDelayEstimationLaw.set_applied_command`).
"""

from __future__ import annotations

from mass_control.laws.base import ControlLaw
from mass_control.laws.gains import AdaptiveGains, FixedGains
from mass_control.laws.parameters import AstTdeParameters, StTdeParameters
from mass_control.laws.super_twisting import ZERO3
from mass_control.reference.trajectory import ReferenceSample
from mass_sim.kinematics import Vec3
from mass_sim.model import ShipModel
from mass_sim.sensors.filters import AlphaBetaGammaFilter, LowPassFilter


class TimeDelayEstimationLaw(ControlLaw):
    """The TDE law around a super-twisting bracket; the gain schedule tells ST from AST."""

    def __init__(self, params: StTdeParameters | AstTdeParameters, model: ShipModel,
                 gains: FixedGains | AdaptiveGains) -> None:
        super().__init__(params, model, gains)
        self.mbar = params.Mbar  # of the last sample (scaled by h_k / L under "interval")
        self._scale_with_interval = params.mbar_scaling == "interval"
        self._estimate_filters = ([LowPassFilter(params.tde_filter_hz, params.L)
                                   for _ in range(3)] if params.tde_filter_hz > 0.0 else None)
        self._state_filters = ([AlphaBetaGammaFilter(params.state_filter_hz, params.L)
                                for _ in range(3)] if params.state_filter_hz > 0.0 else None)
        self._filtered_acceleration: Vec3 | None = None
        self._reset_history()

    def _reset_history(self) -> None:
        self._eta_1: Vec3 = ZERO3  # eta_{k-1}
        self._eta_2: Vec3 = ZERO3  # eta_{k-2}
        self._h_1 = self.params.L  # t_{k-1} - t_{k-2} [s]
        self._u_1: Vec3 = ZERO3  # U_{k-1}, applied
        self._n_1: Vec3 = ZERO3  # N_{k-1}
        self._estimate: Vec3 = ZERO3
        for low_pass in self._estimate_filters or ():
            low_pass.reset()
        for state_filter in self._state_filters or ():
            state_filter.state = None  # started again at the next sample

    def _start_history(self, eta: Vec3, eta_dot: Vec3) -> None:
        """Constant-velocity history at spacing L, in steady state (U_{-1} = N_{-1}, P~_0 = 0)."""
        big_l = self.params.L
        self._eta_1 = tuple(p - big_l * q for p, q in zip(eta, eta_dot))
        self._eta_2 = tuple(p - 2.0 * big_l * q for p, q in zip(eta, eta_dot))
        self._h_1 = big_l
        self._n_1 = self.model.nominal_forces(self._eta_1[2], eta_dot)
        self._u_1 = self._n_1

    @property
    def tde_estimate(self) -> Vec3:
        """P~ of the last sample [N, N, N m]."""
        return self._estimate

    def step(self, stamp_ns: int, eta: Vec3, eta_dot: Vec3,
             reference: ReferenceSample) -> Vec3:
        """As :meth:`ControlLaw.step`; with ``state_filter_hz`` the velocity is the filter's."""
        if self._state_filters is not None:
            estimates = [f.update(z) if f.state is not None else _started(f, z, z_dot)
                         for f, z, z_dot in zip(self._state_filters, eta, eta_dot)]
            eta_dot = tuple(estimate[1] for estimate in estimates)
            self._filtered_acceleration = tuple(estimate[2] for estimate in estimates)
        return super().step(stamp_ns, eta, eta_dot, reference)

    def set_applied_command(self, u_applied: Vec3) -> None:
        """Replace the stored U_{k-1} by what was really applied (e.g. after saturation)."""
        self._u_1 = u_applied

    def perturbation(self, eta: Vec3, eta_dot: Vec3, eta_ddot: Vec3, u_applied: Vec3) -> Vec3:
        """The true P of Eq. 4, U - Mbar eta_ddot - N (Mbar of the last sample), from the real
        acceleration ``eta_ddot``.

        This is what P~ estimates (one sample late); a simulator that knows eta_ddot uses it to
        check the estimate.
        """
        n = self.model.nominal_forces(eta[2], eta_dot)
        return tuple(u - m * a - ni for u, m, a, ni in zip(u_applied, self.mbar, eta_ddot, n))

    def _command(self, dt_s: float, eta: Vec3, eta_dot: Vec3, v: Vec3) -> Vec3:
        h_0, h_1 = dt_s, self._h_1
        if self._scale_with_interval:
            ratio = h_0 / self.params.L
            self.mbar = self.params.Mbar if ratio == 1.0 else tuple(
                m * ratio for m in self.params.Mbar)
        acc_hat = self._filtered_acceleration or tuple(
            2.0 * ((e0 - e1) / h_0 - (e1 - e2) / h_1) / (h_0 + h_1)
            for e0, e1, e2 in zip(eta, self._eta_1, self._eta_2)
        )
        n = self.model.nominal_forces(eta[2], eta_dot)
        estimate = tuple(u1 - n1 - m * a
                         for u1, n1, m, a in zip(self._u_1, self._n_1, self.mbar, acc_hat))
        if self._estimate_filters is not None:
            estimate = tuple(f.update(p) for f, p in zip(self._estimate_filters, estimate))
        u = tuple(m * vi + ni + p for m, vi, ni, p in zip(self.mbar, v, n, estimate))
        self._estimate = estimate
        self._eta_2, self._eta_1, self._h_1 = self._eta_1, eta, h_0
        self._u_1, self._n_1 = u, n
        return u


def _started(state_filter: AlphaBetaGammaFilter, position: float,
             velocity: float) -> tuple[float, float, float]:
    """Start the filter at the first sample: there, with the measured velocity, at rest."""
    state_filter.reset(position, velocity)
    return state_filter.state


class SuperTwistingTde(TimeDelayEstimationLaw):
    """ST-TDE: fixed k1, k2."""

    def __init__(self, params: StTdeParameters, model: ShipModel) -> None:
        super().__init__(params, model, FixedGains(params.k1, params.k2))


class AdaptiveSuperTwistingTde(TimeDelayEstimationLaw):
    """AST-TDE: k1 adapted by the rule in ``params.adaptation``, k2 = 2 eps k1."""

    def __init__(self, params: AstTdeParameters, model: ShipModel) -> None:
        super().__init__(params, model, AdaptiveGains(params))
