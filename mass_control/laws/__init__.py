"""The three super-twisting laws of the paper behind one interface (:class:`ControlLaw`)."""

from mass_control.laws.base import ControlLaw
from mass_control.laws.registry import LAW_NAMES, make_law

__all__ = ["LAW_NAMES", "ControlLaw", "make_law"]
