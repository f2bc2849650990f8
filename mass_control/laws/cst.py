"""Conventional super-twisting, CST (Eq. 10 with P unknown): U = M(eta) v + N(eta, eta_dot).

M and N are the controller's nominal model; it has no knowledge of the disturbance. Its
sample: :func:`mass_control.laws.sample.law_sample`.
"""

from __future__ import annotations

from mass_control.laws.base import ControlLaw


class ConventionalSuperTwisting(ControlLaw):
    """CST: computed torque with the nominal model around the super-twisting bracket."""
