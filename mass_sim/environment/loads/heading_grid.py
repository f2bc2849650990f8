"""The wave part of the hull loads on a grid of headings, compiled (numba): the coefficients
of every component at each heading node and the kernel that sums them at one pose.

beta_j = chi_j - psi depends on the heading, so the first-order coefficients
[a_j Re F_j, -a_j Im F_j] (Fossen 2021, Eq. 10.96 in real form) and Newman's P_j, Q_j
(:mod:`.wave_loads`) are tabulated at psi_m = 2 pi m / nodes, m = 0..nodes (the last
repeating the first), as one (nodes + 1, 6 or 12, components) array: six first-order rows
(a Re F, -a Im F per dof) and, with a drift table, six drift rows (P surge, sway, yaw, Q
surge, sway, yaw). Per call the kernel takes each component's phase theta_j once, its
cosine and sine, then at the two nodes around psi the sums tau_1 = C [cos theta; sin theta]
and the drift |sum P e^{i theta}|^2 - |sum Q e^{i theta}|^2, each interpolated linearly in
psi, and the elevation and the gusts. Compiled because these sums are the whole cost: in
numpy they needed zero-padded rows (25 MB a hull) and were bound by memory when the batch
core cycles through many hulls (docs/performance.md).
"""

from __future__ import annotations

import math

import numba
import numpy as np

FIRST_ORDER_VALUES = 6  # a Re F (surge, sway, yaw), -a Im F (surge, sway, yaw)
DRIFT_VALUES = 6  # P (surge, sway, yaw), Q (surge, sway, yaw)
PARTS = 8  # tau_1 (3), tau_2 (3), zeta, gust
_TWO_PI = 2.0 * math.pi


def tabulate(first_order: np.ndarray | None, drift: np.ndarray | None, components: int,
             nodes: int) -> np.ndarray:
    """The (nodes + 1, 6 or 12, components) coefficient array from the first-order
    coefficients per heading (nodes + 1, 3, 2 components) and the drift's [P; Q] per heading
    (nodes + 1, 6, components), each None when absent (zero load)."""
    values = FIRST_ORDER_VALUES + (0 if drift is None else DRIFT_VALUES)
    table = np.zeros((nodes + 1, values, components))
    if first_order is not None:
        table[:, :3] = first_order[:, :, :components]
        table[:, 3:FIRST_ORDER_VALUES] = first_order[:, :, components:]
    if drift is not None:
        table[:, FIRST_ORDER_VALUES:] = drift
    return table


@numba.njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})
def _dot(row: np.ndarray, values: np.ndarray) -> float:
    """sum row * values, vectorised (the sum's order is the compiler's, fixed per build)."""
    total = 0.0
    for j in range(values.shape[0]):
        total += row[j] * values[j]
    return total


def harmonic_rows(wave_rows: np.ndarray, wave_amplitude_m: np.ndarray, gust_rows: np.ndarray,
                  gust_amplitude_mps: np.ndarray) -> np.ndarray:
    """The (waves + gusts, 5) array :func:`wave_parts` reads: per harmonic (omega, -k_north,
    -k_east, phi, amplitude), the wave components first, then the gusts."""
    waves = np.column_stack([wave_rows, wave_amplitude_m])
    gusts = np.column_stack([gust_rows, gust_amplitude_mps])
    return np.ascontiguousarray(np.concatenate([waves.reshape(-1, 5), gusts.reshape(-1, 5)]),
                                dtype=float)


@numba.njit(cache=True, nogil=True)
def wave_parts(t_s: float, x_m: float, y_m: float, psi_rad: float, harmonics: np.ndarray,
               table: np.ndarray, out: np.ndarray) -> None:
    """Write (tau_1 surge, sway, yaw, tau_2 surge, sway, yaw [N, N, N m, FRD], zeta [m],
    gust [m/s]) into ``out`` (8,) at time ``t_s`` [s], body origin (``x_m``, ``y_m``) [m, NED]
    and heading ``psi_rad``: ``harmonics`` as :func:`harmonic_rows` (the first
    ``table.shape[2]`` rows the wave components), ``table`` the coefficients of
    :func:`tabulate`."""
    nodes = table.shape[0] - 1
    position = (psi_rad % _TWO_PI) * (nodes / _TWO_PI)
    m = min(int(position), nodes - 1)  # psi % 2 pi may round up to 2 pi
    w = position - m
    v = 1.0 - w
    n = table.shape[2]
    cosines = np.empty(n)
    sines = np.empty(n)
    amplitude = np.empty(n)
    for j in range(n):
        theta = (harmonics[j, 0] * t_s + harmonics[j, 1] * x_m + harmonics[j, 2] * y_m
                 + harmonics[j, 3])  # theta_j = omega t - k_j . (x, y) + phi_j
        cosines[j] = math.cos(theta)
        sines[j] = math.sin(theta)
        amplitude[j] = harmonics[j, 4]
    gusts = harmonics.shape[0] - n
    gust_cosines = np.empty(gusts)
    gust_amplitude = np.empty(gusts)
    for k in range(gusts):
        row = harmonics[n + k]
        gust_cosines[k] = math.cos(row[0] * t_s + row[1] * x_m + row[2] * y_m + row[3])
        gust_amplitude[k] = row[4]
    with_drift = table.shape[1] > FIRST_ORDER_VALUES
    low, high = table[m], table[m + 1]
    for d in range(3):
        # tau_1 = sum a (Re F cos theta - Im F sin theta), at both nodes
        first_low = _dot(low[d], cosines) + _dot(low[3 + d], sines)
        first_high = _dot(high[d], cosines) + _dot(high[3 + d], sines)
        out[d] = v * first_low + w * first_high
        out[3 + d] = 0.0
        if with_drift:
            p, q = FIRST_ORDER_VALUES + d, FIRST_ORDER_VALUES + 3 + d
            # |sum P e^{i theta}|^2 - |sum Q e^{i theta}|^2 at each node (Newman 1974)
            drift_low = (_dot(low[p], cosines) ** 2 - _dot(low[q], cosines) ** 2
                         + _dot(low[p], sines) ** 2 - _dot(low[q], sines) ** 2)
            drift_high = (_dot(high[p], cosines) ** 2 - _dot(high[q], cosines) ** 2
                          + _dot(high[p], sines) ** 2 - _dot(high[q], sines) ** 2)
            out[3 + d] = v * drift_low + w * drift_high
    out[6] = _dot(amplitude, cosines)  # zeta = sum a cos(theta), Eq. 10.83
    out[7] = _dot(gust_amplitude, gust_cosines)
