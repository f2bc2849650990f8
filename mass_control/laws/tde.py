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

U_{k-1} is the command that was really applied (a sample stores its own output; a caller
that limits the command reports the applied one with
:meth:`TimeDelayEstimationLaw.set_applied_command`). The sample itself:
:func:`mass_control.laws.sample.law_sample`.
"""

from __future__ import annotations

from mass_control.laws.base import ControlLaw
from mass_control.laws.sample import ESTIMATE, MBAR, POSE, applied_into
from mass_sim.kinematics import Vec3


class TimeDelayEstimationLaw(ControlLaw):
    """The TDE law around a super-twisting bracket; the parameters tell ST from AST."""

    @property
    def mbar(self) -> Vec3:
        """Mbar of the last sample [kg, kg, kg m^2] (scaled by h_k / L under "interval")."""
        return self._vector(MBAR)

    @property
    def tde_estimate(self) -> Vec3:
        """P~ of the last sample [N, N, N m]."""
        return self._vector(ESTIMATE)

    @property
    def pose_estimate(self) -> tuple[Vec3, Vec3, Vec3] | None:
        """With ``state_filter_hz``: the alpha-beta-gamma filter's (position, velocity,
        acceleration) of x, y and psi after the last sample; None without it."""
        if self.params.state_filter_hz == 0.0:
            return None
        return tuple(self._vector(POSE + 3 * i) for i in range(3))

    def set_applied_command(self, u_applied: Vec3) -> None:
        """Replace the stored U_{k-1} by what was really applied (e.g. after saturation)."""
        applied_into(self.sample_parameters, self.sample_state, *u_applied)

    def perturbation(self, eta: Vec3, eta_dot: Vec3, eta_ddot: Vec3, u_applied: Vec3) -> Vec3:
        """The true P of Eq. 4, U - Mbar eta_ddot - N (Mbar of the last sample), from the real
        acceleration ``eta_ddot``.

        This is what P~ estimates (one sample late); a simulator that knows eta_ddot uses it to
        check the estimate.
        """
        n = self.model.nominal_forces(eta[2], eta_dot)
        return tuple(u - m * a - ni for u, m, a, ni in zip(u_applied, self.mbar, eta_ddot, n))


class SuperTwistingTde(TimeDelayEstimationLaw):
    """ST-TDE: fixed k1, k2."""


class AdaptiveSuperTwistingTde(TimeDelayEstimationLaw):
    """AST-TDE: k1 adapted by the rule in ``params.adaptation``, k2 = 2 eps k1."""
