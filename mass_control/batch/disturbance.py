"""U_d for N scenarios: none or Eq. 29 (:class:`mass_sim.disturbance.PaperDisturbance`), with
either frame and either inertia scaling, chosen per scenario (earth frame [N, N, N m])."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from mass_control.batch.model import Columns
from mass_sim.disturbance import NoDisturbance, PaperDisturbance, disturbance_from_mapping
from mass_sim.validation import ConfigurationError
from mass_sim.vessel import VesselParameters


class BatchDisturbance:
    """The disturbance of each scenario's plant, built by :func:`disturbance_from_mapping`
    from its section and its true (mismatched) vessel, as the scalar plant builds it."""

    def __init__(self, sections: Sequence[Mapping[str, Any]],
                 vessels: Sequence[VesselParameters]) -> None:
        models = [disturbance_from_mapping(section, vessel)
                  for section, vessel in zip(sections, vessels, strict=True)]
        for model in models:
            if not isinstance(model, NoDisturbance | PaperDisturbance):
                raise ConfigurationError(f"the batch core has no disturbance {type(model)}")
        paper = [model for model in models if isinstance(model, PaperDisturbance)]
        self.active = np.asarray([isinstance(model, PaperDisturbance) for model in models])
        self.any_active = bool(paper)
        self.all_active = bool(self.active.all())
        self.rotation_sign = np.asarray([1.0 if getattr(model, "frame", "transpose") == "transpose"
                                         else -1.0 for model in models])
        self.body_frame = bool((self.rotation_sign < 0.0).any())
        scaling = np.asarray([getattr(model, "inertia_scaling", False) for model in models])
        self.scaling = scaling if scaling.any() else None
        self.m = {name: np.asarray([getattr(vessel, name) for vessel in vessels])
                  for name in ("m11", "m22", "m23", "m32", "m33")}

    def force_earth(self, t_s: float, c: np.ndarray, s: np.ndarray, u: np.ndarray,
                    v: np.ndarray, r: np.ndarray) -> Columns | None:
        """U_d at time ``t_s`` [s] for the yaw's cos ``c``, sin ``s``, the body velocities
        ``u``, ``v`` [m/s] and the yaw rate ``r`` [rad/s]; None when no scenario has one."""
        if not self.any_active:
            return None
        wave = 0.01 * math.sin(t_s)
        g_u = 0.1 * v * v * v + 0.06 * u + wave
        g_v = u * v + 0.1 * u + wave
        g_r = 0.4 * u * r + v * v + wave
        s_r = self.rotation_sign * s if self.body_frame else s
        jx = c * g_u + s_r * g_v
        jy = -s_r * g_u + c * g_v
        force = (jx, jy, g_r)
        if self.scaling is not None:
            m = self.m
            force = tuple(np.where(self.scaling, scaled, plain) for scaled, plain in zip(
                (m["m11"] * jx, m["m22"] * jy + m["m23"] * g_r, m["m32"] * jy + m["m33"] * g_r),
                force, strict=True))
        if not self.all_active:
            force = tuple(np.where(self.active, value, 0.0) for value in force)
        return force
