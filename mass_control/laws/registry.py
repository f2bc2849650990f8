"""Build a law by name from its parameter mapping: the one place that knows all three."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from mass_control.laws.base import ControlLaw
from mass_control.laws.cst import ConventionalSuperTwisting
from mass_control.laws.parameters import PARAMETER_CLASSES
from mass_control.laws.tde import AdaptiveSuperTwistingTde, SuperTwistingTde
from mass_sim.model import ShipModel
from mass_sim.validation import ConfigurationError, one_of

LAW_CLASSES: dict[str, type[ControlLaw]] = {
    "cst": ConventionalSuperTwisting,
    "st_tde": SuperTwistingTde,
    "ast_tde": AdaptiveSuperTwistingTde,
}
LAW_NAMES: tuple[str, ...] = tuple(LAW_CLASSES)


def make_law(name: str, parameters: Mapping[str, Any], model: ShipModel) -> ControlLaw:
    """The law ``name`` (one of :data:`LAW_NAMES`) with validated ``parameters``.

    ``model`` is the controller's nominal ship model (M, N). Raises ConfigurationError naming
    the offending parameter.
    """
    one_of(name, "law", LAW_NAMES)
    declared = parameters.get("law", name)
    if declared != name:
        raise ConfigurationError(
            f"parameter 'law' is {declared!r} in the parameter set, but law {name!r} was asked for"
        )
    params = PARAMETER_CLASSES[name].from_mapping(parameters)
    return LAW_CLASSES[name](params, model)
