"""A law behind the output limits: the body wrench that is really sent, with the law told.

tau = J(psi)^T U_c is limited by :class:`CommandLimiter`; when a limit acts, the law is told
the applied command J(psi) tau_limited, so that the TDE's U_{k-1} (Eq. 12) is what the ship
got, not what the law asked for (safety contract, docs/reliability.md).
"""

from __future__ import annotations

from mass_control.command_limits import CommandLimiter, CommandLimits
from mass_control.laws import ControlLaw
from mass_control.reference import ReferenceSample
from mass_sim.kinematics import Vec3
from mass_sim.measurement import body_wrench_from_command, command_from_body_wrench


class LimitedLaw:
    """``law`` + ``limits``: one step gives the applied body wrench [N, N, N m]."""

    def __init__(self, law: ControlLaw, limits: CommandLimits) -> None:
        self.law = law
        self.limiter = CommandLimiter(limits)

    def reset(self) -> None:
        """Forget the law's history and the limiter's last output (start-up, fault)."""
        self.law.reset()
        self.limiter.reset()

    def step(self, stamp_ns: int, eta: Vec3, eta_dot: Vec3, reference: ReferenceSample) -> Vec3:
        """The applied body wrench for the measurement at ``stamp_ns`` (see ControlLaw.step)."""
        tau = body_wrench_from_command(eta[2], self.law.step(stamp_ns, eta, eta_dot, reference))
        applied = self.limiter.apply(stamp_ns, tau)
        if applied != tau:
            self.law.set_applied_command(command_from_body_wrench(eta[2], applied))
        return applied
