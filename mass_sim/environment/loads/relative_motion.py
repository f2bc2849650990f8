"""The vessel's motion relative to a moving fluid: the water (current) and the air (wind).

Both flows are given by the NED direction their velocity points TO [rad] and a speed
[m/s]; the vessel by its body-frame (FRD) velocities over ground nu = (u, v, r) and heading
psi. Fossen 2021 sec. 10.1 (wind) and 10.3 (current), as his own code writes them (MSS
``blendermann94`` callers, PythonVehicleSimulator ``otter.py``: u_c = V_c cos(beta_c - psi)).
"""

from __future__ import annotations

import math

import numba

from mass_sim.kinematics import Vec3


def relative_velocity(nu: Vec3, psi_rad: float, current_speed_mps: float,
                      current_direction_to_rad: float) -> Vec3:
    """nu_r = nu - nu_c: the body velocity through the water [m/s, m/s, rad/s].

    nu_c = J(psi)^T [V_c cos beta_c, V_c sin beta_c, 0] (Fossen 2021 sec. 10.3) with beta_c
    the direction the current flows TO (NED); an irrotational current leaves r unchanged.
    """
    relative_direction = current_direction_to_rad - psi_rad
    u_c = current_speed_mps * math.cos(relative_direction)  # u_c = V_c cos(beta_c - psi)
    v_c = current_speed_mps * math.sin(relative_direction)  # v_c = V_c sin(beta_c - psi)
    return (nu[0] - u_c, nu[1] - v_c, nu[2])


@numba.njit(cache=True, nogil=True)
def relative_wind(u_mps: float, v_mps: float, psi_rad: float, wind_speed_mps: float,
                  wind_direction_to_rad: float) -> tuple[float, float]:
    """(V_rw [m/s], gamma_rw [rad]): the relative wind speed and its angle of attack.

    Fossen 2021 sec. 10.1: u_w = V_w cos(beta_w - psi), v_w = V_w sin(beta_w - psi),
    u_rw = u - u_w, v_rw = v - v_w, V_rw = sqrt(u_rw^2 + v_rw^2), gamma_rw = -atan2(v_rw, u_rw),
    with beta_w the direction the wind blows TO (NED) and u, v over ground. gamma_rw = 0 is a
    wind on the bow (head wind), +pi/2 a wind from port, pi from astern.
    """
    relative_direction = wind_direction_to_rad - psi_rad
    u_rw = u_mps - wind_speed_mps * math.cos(relative_direction)  # u_rw = u - u_w
    v_rw = v_mps - wind_speed_mps * math.sin(relative_direction)  # v_rw = v - v_w
    return math.hypot(u_rw, v_rw), -math.atan2(v_rw, u_rw)  # V_rw, gamma_rw
