"""One sample of a law, compiled: the super-twisting bracket, the gains and the command.

Per axis i (x, y, psi), at a sample of interval dt_k [s] (docs/model-and-laws.md):

    e = eta - eta_d, e_dot = eta_dot - eta_d_dot, s = e_dot + lambda e          (Eq. 6)
    I_k = I_{k-1} + sign(s_k) dt_k, I_{-1} = 0                                  (Eq. 7-9)
    v_k = eta_d_ddot - lambda e_dot - k1 |s|^1/2 sign(s) - k2 I_k     (the bracket of Eq. 10)

the gains fixed (CST, ST-TDE) or adapted before the bracket from the previous sample's s
(AST-TDE, Eq. 11, forward Euler over dt_k, k2 = 2 eps k1): ``shtessel`` (Shtessel et al.
2010) dk1/dt = phi sqrt(theta/2) sign(|s| - mu) while k1 > k1_min, eta_m at or below it;
``paper`` (Eq. 11 as printed) dk1/dt = phi sqrt(theta/2) whenever s != 0. Then the command:

- CST: U = M(eta) v + N(eta, eta_dot), the controller's nominal model (Eq. 10, P unknown);
- TDE (:mod:`mass_control.laws.tde`, Eq. 12-14): eta_ddot_hat the second divided difference
  of eta_k, eta_{k-1}, eta_{k-2} (Eq. 13), P~ = U_{k-1} - N_{k-1} - Mbar eta_ddot_hat
  (Eq. 12), U = Mbar v + N + P~ (Eq. 14), Mbar scaled by h_k / L under ``interval``; with
  ``tde_filter_hz`` P~ low-passed, with ``state_filter_hz`` the velocity and acceleration
  from an alpha-beta-gamma filter on the pose (:mod:`mass_sim.sensors.filters`, the same
  sources compiled).

The first sample (and the first after a reset) is preceded by a constant-velocity history at
spacing L in steady state (U_{-1} = N_{-1}, P~_0 = 0). A law's parameters are one array
(:func:`parameters_of`) and its state another (:data:`MEMORY`), so that a sample is one
compiled call: in the interpreter AST-TDE's sample with its reference cost 10-11 us, compiled
2.2 (`python -m bench.closed_loop_step`; docs/decisions.md, "A law's sample is compiled").
"""

from __future__ import annotations

import math

import numba
import numpy as np

from mass_control.laws.parameters import AstTdeParameters, LawParameters, StTdeParameters
from mass_sim.kinematics import Vec3
from mass_sim.model import inertia_times_of, nominal_forces_of
from mass_sim.sensors.filters import (
    AlphaBetaGammaFilter,
    LowPassFilter,
    alpha_beta_gamma_step_of,
    low_pass_step_of,
)

# The layout of a law's parameters (parameters_of).
_TDE = 0  # 1.0: a TDE law (Eq. 12-14), 0.0: CST
_RULE = 1  # the gains: 0 fixed, 1 adapted by ``shtessel``, 2 by ``paper``
_SCALED = 2  # 1.0: Mbar follows the sample interval (``mbar_scaling: interval``)
_LAM, _K1, _K2 = 3, 6, 9  # lambda; k1 (fixed, or k1(0)); k2 (fixed gains)
_RATE, _MU, _K1_MIN, _ETA_M, _EPS = 12, 15, 18, 21, 24  # phi sqrt(theta/2) and Eq. 11's
_L = 27  # L [s]
_MBAR = 28  # Mbar [kg, kg, kg m^2]
_LOW_PASS = 31  # 1.0 with ``tde_filter_hz``; then its a and 1 - a
_STATE_FILTER = 34  # 1.0 with ``state_filter_hz``; then alpha, beta, gamma, h
PARAMETERS = 39

# The layout of a law's state (MEMORY doubles); reset_memory gives the state before a start.
S, INTEGRAL, K1, K2 = 0, 3, 6, 9  # s, I, k1, k2 of the last sample
_ETA_1, _ETA_2, _H_1 = 12, 15, 18  # eta_{k-1}, eta_{k-2}, t_{k-1} - t_{k-2} [s]
U_1, _N_1 = 19, 22  # U_{k-1} (applied), N_{k-1}
ESTIMATE, MBAR = 25, 28  # P~ and the Mbar of the last sample
_FILTERED = 31  # the low-pass's output per axis; _FILTERED + 3: 1.0 once it holds one
POSE = 35  # the alpha-beta-gamma state (x, v, a) per axis; POSE + 9: 1.0 once started
MEMORY = 45


def parameters_of(params: LawParameters) -> np.ndarray:
    """The parameter array of a law's validated ``params`` (:data:`PARAMETERS` doubles)."""
    p = np.zeros(PARAMETERS)
    p[_LAM:_LAM + 3] = params.lam
    p[_L] = params.L
    if isinstance(params, AstTdeParameters):
        p[_RULE] = 1.0 if params.adaptation == "shtessel" else 2.0
        p[_K1:_K1 + 3] = params.k1_initial
        p[_RATE:_RATE + 3] = [phi * math.sqrt(0.5 * theta)
                              for phi, theta in zip(params.phi, params.theta, strict=True)]
        for at, name in ((_MU, "mu"), (_K1_MIN, "k1_min"), (_ETA_M, "eta_m"), (_EPS, "eps")):
            p[at:at + 3] = getattr(params, name)
    else:
        p[_K1:_K1 + 3] = params.k1
        p[_K2:_K2 + 3] = params.k2
    if isinstance(params, (StTdeParameters, AstTdeParameters)):
        p[_TDE] = 1.0
        p[_SCALED] = float(params.mbar_scaling == "interval")
        p[_MBAR:_MBAR + 3] = params.Mbar
        if params.tde_filter_hz > 0.0:
            low_pass = LowPassFilter(params.tde_filter_hz, params.L)
            p[_LOW_PASS:_LOW_PASS + 3] = 1.0, low_pass.a, low_pass.b
        if params.state_filter_hz > 0.0:
            pose = AlphaBetaGammaFilter(params.state_filter_hz, params.L)
            p[_STATE_FILTER:_STATE_FILTER + 5] = 1.0, pose.alpha, pose.beta, pose.gamma, params.L
    return p


@numba.njit(cache=True, nogil=True)
def reset_memory(p: np.ndarray, memory: np.ndarray) -> None:
    """The state before a first sample: s = I = 0, k1 = k1(0) (or the fixed k1), no history,
    no filter started."""
    memory[:] = 0.0
    for i in range(3):
        memory[K1 + i] = p[_K1 + i]
        memory[K2 + i] = 2.0 * p[_EPS + i] * p[_K1 + i] if p[_RULE] != 0.0 else p[_K2 + i]
        memory[MBAR + i] = p[_MBAR + i]
    memory[_H_1] = p[_L]


@numba.njit(cache=True, nogil=True)
def _sign(value: float) -> float:
    """Eq. 9: 1, 0 or -1."""
    return (value > 0.0) - (value < 0.0)


@numba.njit(cache=True, nogil=True)
def law_sample(p: np.ndarray, memory: np.ndarray, model: np.ndarray, first: bool,
               dt_s: float, eta: Vec3, eta_dot: Vec3, eta_d: Vec3, eta_d_dot: Vec3,
               eta_d_ddot: Vec3) -> Vec3:
    """U_c [N, N, N m, earth] of the law of parameters ``p`` for the sample (eta, eta_dot)
    [m, m, rad; m/s, m/s, rad/s, NED, unwrapped yaw] at interval ``dt_s`` [s] (``first``: the
    first since a reset, ``dt_s`` then L) and the reference (eta_d, eta_d_dot, eta_d_ddot);
    ``model`` is the nominal :attr:`ShipModel.parameters`. Updates ``memory``."""
    tde = p[_TDE] != 0.0
    x, y, psi = eta
    xd, yd, r = eta_dot
    acc_x = acc_y = acc_n = 0.0
    if tde and p[_STATE_FILTER] != 0.0:
        xd, acc_x = _filtered(p, memory, 0, x, xd)
        yd, acc_y = _filtered(p, memory, 1, y, yd)
        r, acc_n = _filtered(p, memory, 2, psi, r)
        memory[POSE + 9] = 1.0
    if first:
        if tde:
            big_l = p[_L]
            memory[_ETA_1], memory[_ETA_1 + 1], memory[_ETA_1 + 2] = (
                x - big_l * xd, y - big_l * yd, psi - big_l * r)
            memory[_ETA_2], memory[_ETA_2 + 1], memory[_ETA_2 + 2] = (
                x - 2.0 * big_l * xd, y - 2.0 * big_l * yd, psi - 2.0 * big_l * r)
            memory[_H_1] = big_l
            n_x, n_y, n_n = nominal_forces_of(model, memory[_ETA_1 + 2], xd, yd, r, 0.0,
                                              0.0, False)
            memory[_N_1], memory[_N_1 + 1], memory[_N_1 + 2] = n_x, n_y, n_n
            memory[U_1], memory[U_1 + 1], memory[U_1 + 2] = n_x, n_y, n_n
    elif p[_RULE] != 0.0:
        _adapt(p, memory, dt_s)
    v_x = _bracket(p, memory, 0, dt_s, x - eta_d[0], xd - eta_d_dot[0], eta_d_ddot[0])
    v_y = _bracket(p, memory, 1, dt_s, y - eta_d[1], yd - eta_d_dot[1], eta_d_ddot[1])
    v_n = _bracket(p, memory, 2, dt_s, psi - eta_d[2], r - eta_d_dot[2], eta_d_ddot[2])
    if not tde:
        m_x, m_y, m_n = inertia_times_of(model, psi, v_x, v_y, v_n)
        n_x, n_y, n_n = nominal_forces_of(model, psi, xd, yd, r, 0.0, 0.0, False)
        return (m_x + n_x, m_y + n_y, m_n + n_n)
    h_0, h_1 = dt_s, memory[_H_1]
    if p[_SCALED] != 0.0:
        ratio = h_0 / p[_L]
        for i in range(3):
            memory[MBAR + i] = p[_MBAR + i] if ratio == 1.0 else p[_MBAR + i] * ratio
    if p[_STATE_FILTER] == 0.0:
        acc_x = _second_difference(memory, 0, x, h_0, h_1)
        acc_y = _second_difference(memory, 1, y, h_0, h_1)
        acc_n = _second_difference(memory, 2, psi, h_0, h_1)
    n = nominal_forces_of(model, psi, xd, yd, r, 0.0, 0.0, False)
    u_x = _tde_axis(p, memory, 0, acc_x, v_x, n[0])
    u_y = _tde_axis(p, memory, 1, acc_y, v_y, n[1])
    u_n = _tde_axis(p, memory, 2, acc_n, v_n, n[2])
    if p[_LOW_PASS] != 0.0:
        memory[_FILTERED + 3] = 1.0  # the low-pass holds an output from now on
    for i in range(3):
        memory[_ETA_2 + i] = memory[_ETA_1 + i]
        memory[_ETA_1 + i] = eta[i]
        memory[_N_1 + i] = n[i]
    memory[_H_1] = h_0
    memory[U_1], memory[U_1 + 1], memory[U_1 + 2] = u_x, u_y, u_n
    return (u_x, u_y, u_n)


@numba.njit(cache=True, nogil=True)
def applied_into(p: np.ndarray, memory: np.ndarray, u_x: float, u_y: float,
                 u_n: float) -> None:
    """Tell the law the earth-frame command really applied after its last sample: a TDE
    law's U_{k-1} (Eq. 12); CST keeps no command."""
    if p[_TDE] != 0.0:
        memory[U_1], memory[U_1 + 1], memory[U_1 + 2] = u_x, u_y, u_n


@numba.njit(cache=True, nogil=True)
def _filtered(p: np.ndarray, memory: np.ndarray, i: int, z: float,
              z_dot: float) -> tuple[float, float]:
    """(velocity, acceleration) of axis ``i`` from the alpha-beta-gamma filter on the pose
    ``z``; at its start, there, with the measured velocity ``z_dot``, at rest."""
    k = POSE + 3 * i
    if memory[POSE + 9] == 0.0:
        x, v, a = z, z_dot, 0.0
    else:
        x, v, a = alpha_beta_gamma_step_of(p[_STATE_FILTER + 1], p[_STATE_FILTER + 2],
                                           p[_STATE_FILTER + 3], p[_STATE_FILTER + 4],
                                           memory[k], memory[k + 1], memory[k + 2], z)
    memory[k], memory[k + 1], memory[k + 2] = x, v, a
    return v, a


@numba.njit(cache=True, nogil=True)
def _adapt(p: np.ndarray, memory: np.ndarray, dt_s: float) -> None:
    """Eq. 11 over ``dt_s``, driven by the previous sample's s; k2 = 2 eps k1."""
    for i in range(3):
        k, s, rate = memory[K1 + i], memory[S + i], p[_RATE + i]
        if p[_RULE] == 2.0:
            k = k + dt_s * rate * abs(_sign(s))
        else:
            k = k + dt_s * (rate * _sign(abs(s) - p[_MU + i]) if k > p[_K1_MIN + i]
                            else p[_ETA_M + i])
        memory[K1 + i] = k
        memory[K2 + i] = 2.0 * p[_EPS + i] * k


@numba.njit(cache=True, nogil=True)
def _bracket(p: np.ndarray, memory: np.ndarray, i: int, dt_s: float, e: float,
             e_dot: float, eta_d_ddot: float) -> float:
    """v of axis ``i`` (Eq. 6-10) from its errors; updates its s and I."""
    lam = p[_LAM + i]
    s = e_dot + lam * e
    sg = _sign(s)
    integral = memory[INTEGRAL + i] + sg * dt_s
    memory[S + i], memory[INTEGRAL + i] = s, integral
    return (eta_d_ddot - lam * e_dot - memory[K1 + i] * math.sqrt(abs(s)) * sg
            - memory[K2 + i] * integral)


@numba.njit(cache=True, nogil=True)
def _second_difference(memory: np.ndarray, i: int, e0: float, h_0: float,
                       h_1: float) -> float:
    """eta_ddot_hat of axis ``i`` (Eq. 13) over intervals h_0, h_1 [s]."""
    e1, e2 = memory[_ETA_1 + i], memory[_ETA_2 + i]
    return 2.0 * ((e0 - e1) / h_0 - (e1 - e2) / h_1) / (h_0 + h_1)


@numba.njit(cache=True, nogil=True)
def _tde_axis(p: np.ndarray, memory: np.ndarray, i: int, acc_hat: float, v: float,
              n: float) -> float:
    """U of axis ``i`` (Eq. 12 and 14), P~ low-passed with ``tde_filter_hz``."""
    m = memory[MBAR + i]
    estimate = memory[U_1 + i] - memory[_N_1 + i] - m * acc_hat
    if p[_LOW_PASS] != 0.0:
        if memory[_FILTERED + 3] != 0.0:
            estimate = low_pass_step_of(p[_LOW_PASS + 1], p[_LOW_PASS + 2],
                                        memory[_FILTERED + i], estimate)
        memory[_FILTERED + i] = estimate
    memory[ESTIMATE + i] = estimate
    return m * v + n + estimate
