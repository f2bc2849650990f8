"""Wave-load tables of a vessel: first-order force RAOs and mean drift coefficients, read from
CSV and interpolated per wave component (docs/environment.md, "Force RAOs and drift
coefficients of the paper's vessel").

Both tables are grids over the wave frequency omega [rad/s] and the encounter angle beta
[rad], one row per (omega, beta, dof), dof in surge, sway, yaw:

- ``<vessel>_force_rao.csv``: ``omega_rad_s,beta_rad,dof,amplitude,phase_rad``, the
  excitation per unit wave amplitude [N/m, N/m, N m/m] in the body frame FRD;
- ``<vessel>_wave_drift.csv``: ``omega_rad_s,beta_rad,dof,drift``, the mean drift per unit
  amplitude squared [N/m^2, N/m^2, N m/m^2], FRD.

beta is the angle from the bow (body x) to the direction the waves travel TO, clockwise seen
from above: 0 following seas, pi/2 waves travelling to starboard, pi head seas. For a wave
zeta = a cos(omega t + eps) at the body origin the force is
F(t) = amplitude a cos(omega t + eps + phase_rad) = Re(X a e^{i(omega t + eps)}) with the
complex amplitude X = amplitude e^{i phase_rad} that :meth:`RaoTable.interpolate` returns.

Interpolation: bilinear, linear in omega and periodic linear in beta, of the complex X (real
and imaginary parts, so the phase never has to be unwrapped) or of the drift. Outside the
computed band [omega_min, omega_max] the loads are zero: the table says nothing there, and a
later integration must know that components outside it carry no load (the paper's vessel:
1..20 rad/s). The interpolation is compiled: each hull's heading grid looks the tables up
at 360 headings for every wave component, once per run.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Self

import numba
import numpy as np

from mass_sim.validation import ConfigurationError

DOFS = ("surge", "sway", "yaw")
_GRID_COLUMNS = ("omega_rad_s", "beta_rad", "dof")
_PERIOD = 2.0 * math.pi
_SAME_ANGLE_RAD = 1e-9  # beta = 2 pi within this is the same heading as 0


class _WaveLoadTable:
    """A grid of per-dof loads: ``omega_rad_s`` (n_omega,) increasing, ``beta_rad`` (n_beta,)
    increasing in [0, 2 pi), ``values`` (n_omega, n_beta, 3) in the order of :data:`DOFS`."""

    VALUE_COLUMNS: tuple[str, ...] = ()

    def __init__(self, omega_rad_s: np.ndarray, beta_rad: np.ndarray, values: np.ndarray,
                 source: str = "<array>") -> None:
        self.omega_rad_s = np.asarray(omega_rad_s, dtype=float)
        self.beta_rad = np.asarray(beta_rad, dtype=float)
        self.values = np.asarray(values)
        self.source = source
        self._check_grid()
        # The grid closed over one period, so that beta wraps from the last heading to 2 pi.
        self._beta_closed = np.append(self.beta_rad, self.beta_rad[0] + _PERIOD)
        self._values_closed = np.concatenate((self.values, self.values[:, :1]), axis=1)

    @classmethod
    def _combine(cls, columns: dict[str, np.ndarray], lines: np.ndarray,
                 where: str) -> np.ndarray:
        """The table value of each row from its value columns (``lines``: the file's line
        numbers of the rows, for errors)."""
        raise NotImplementedError

    @classmethod
    def from_csv(cls, path: str | Path) -> Self:
        """Read and validate a table; a bad file raises one :class:`ConfigurationError`
        naming the file and what is wrong (a missing column, a value that is not a finite
        number, an unknown or missing dof, a grid that is not increasing or not complete)."""
        name = str(path)
        header, rows, lines = _read_rows(Path(path))
        expected = (*_GRID_COLUMNS, *cls.VALUE_COLUMNS)
        missing = [column for column in expected if column not in header]
        if missing:
            raise ConfigurationError(f"{name}: missing column(s) {missing}; the header must "
                                     f"be {','.join(expected)}")
        numbers = {column: _numbers(rows, lines, header.index(column), column, name)
                   for column in expected if column != "dof"}
        dofs = [row[header.index("dof")].strip() for row in rows]
        omega_grid, beta_grid, index = _grid(numbers["omega_rad_s"], numbers["beta_rad"],
                                             dofs, lines, name)
        combined = cls._combine(numbers, lines, name)
        values = np.zeros((len(omega_grid), len(beta_grid), len(DOFS)), dtype=combined.dtype)
        values[index] = combined
        if math.isclose(beta_grid[-1] - beta_grid[0], _PERIOD, abs_tol=_SAME_ANGLE_RAD):
            _check_same_heading(values, name)
            beta_grid, values = beta_grid[:-1], values[:, :-1]
        return cls(omega_grid, beta_grid, values, name)

    def _check_grid(self) -> None:
        omega, beta = self.omega_rad_s, self.beta_rad
        where = self.source
        if omega.ndim != 1 or len(omega) < 2 or np.any(np.diff(omega) <= 0.0) or omega[0] <= 0.0:
            raise ConfigurationError(f"{where}: omega_rad_s must hold at least 2 increasing "
                                     f"values > 0, got {omega!r}")
        if beta.ndim != 1 or len(beta) < 2 or np.any(np.diff(beta) <= 0.0) or beta[0] < 0.0 \
                or beta[-1] >= _PERIOD:
            raise ConfigurationError(f"{where}: beta_rad must hold at least 2 increasing values "
                                     f"in [0, 2 pi), got {beta!r}")
        if self.values.shape != (len(omega), len(beta), len(DOFS)) \
                or not np.all(np.isfinite(self.values)):
            raise ConfigurationError(f"{where}: values must be finite, of shape "
                                     f"{(len(omega), len(beta), len(DOFS))}")

    def interpolate(self, omega_rad_s: np.ndarray | float,
                    beta_rad: np.ndarray | float) -> np.ndarray:
        """The loads at wave frequencies [rad/s] and encounter angles [rad] (broadcast
        together), shape (..., 3) in the order surge, sway, yaw: bilinear, periodic in beta,
        zero outside [omega_min, omega_max]. Exact at the grid points. A frequency or angle
        that is not finite is an error (ValueError), not a silent zero."""
        omega, beta = np.broadcast_arrays(np.asarray(omega_rad_s, dtype=float),
                                          np.asarray(beta_rad, dtype=float))
        if not (np.all(np.isfinite(omega)) and np.all(np.isfinite(beta))):
            raise ValueError(f"{self.source}: omega_rad_s and beta_rad must be finite")
        closed = self._values_closed
        parts = closed.view(float) if np.iscomplexobj(closed) else closed  # (re, im) per dof
        out = np.empty((omega.size, parts.shape[2]))
        _bilinear(self.omega_rad_s, self._beta_closed, parts, omega.ravel(), beta.ravel(), out)
        values = out.view(complex) if np.iscomplexobj(closed) else out
        return values.reshape((*omega.shape, len(DOFS)))


@numba.njit(cache=True, nogil=True)
def _bilinear(grid_omega: np.ndarray, grid_beta: np.ndarray, values: np.ndarray,
              omega: np.ndarray, beta: np.ndarray, out: np.ndarray) -> None:
    """out[p] = the bilinear interpolant of ``values`` (omega, closed beta, k) at (omega[p],
    beta[p]): linear in omega, periodic linear in beta, zero outside the omega band (compiled:
    a hull's heading grid needs some 10^5 look-ups per run)."""
    last_omega, last_beta = grid_omega.shape[0] - 2, grid_beta.shape[0] - 2
    for p in range(omega.shape[0]):
        w = omega[p]
        if not (grid_omega[0] <= w <= grid_omega[-1]):
            out[p, :] = 0.0
            continue
        i = min(max(np.searchsorted(grid_omega, w, side="right") - 1, 0), last_omega)
        t = (w - grid_omega[i]) / (grid_omega[i + 1] - grid_omega[i])
        wrapped = grid_beta[0] + (beta[p] - grid_beta[0]) % _PERIOD
        j = min(max(np.searchsorted(grid_beta, wrapped, side="right") - 1, 0), last_beta)
        s = (wrapped - grid_beta[j]) / (grid_beta[j + 1] - grid_beta[j])
        for k in range(values.shape[2]):
            out[p, k] = ((1.0 - t) * ((1.0 - s) * values[i, j, k] + s * values[i, j + 1, k])
                         + t * ((1.0 - s) * values[i + 1, j, k] + s * values[i + 1, j + 1, k]))


class RaoTable(_WaveLoadTable):
    """First-order wave excitation per unit amplitude: complex X = amplitude e^{i phase_rad}
    [N/m, N/m, N m/m], FRD, phase relative to the elevation at the body origin."""

    VALUE_COLUMNS = ("amplitude", "phase_rad")

    @classmethod
    def _combine(cls, columns: dict[str, np.ndarray], lines: np.ndarray,
                 where: str) -> np.ndarray:
        """amplitude e^{i phase_rad}; an amplitude is never negative."""
        amplitude = columns["amplitude"]
        negative = np.flatnonzero(amplitude < 0.0)
        if negative.size:
            raise ConfigurationError(f"{where}: line {lines[negative[0]]}: column 'amplitude' "
                                     f"must be >= 0, got {amplitude[negative[0]]!r}")
        return amplitude * np.exp(1j * columns["phase_rad"])


class DriftTable(_WaveLoadTable):
    """Mean wave drift per unit amplitude squared [N/m^2, N/m^2, N m/m^2], FRD."""

    VALUE_COLUMNS = ("drift",)

    @classmethod
    def _combine(cls, columns: dict[str, np.ndarray], lines: np.ndarray,
                 where: str) -> np.ndarray:
        """The drift column as it is."""
        return columns["drift"]


def _read_rows(path: Path) -> tuple[list[str], list[list[str]], np.ndarray]:
    """Header (stripped names), the non-empty data rows and their line numbers."""
    try:
        with path.open(newline="") as stream:
            lines = list(csv.reader(stream))
    except OSError as error:
        raise ConfigurationError(f"{path}: cannot read the table: {error.strerror}") from None
    if not lines:
        raise ConfigurationError(f"{path}: the table is empty")
    header = [name.strip() for name in lines[0]]
    numbered = [(number, row) for number, row in enumerate(lines[1:], start=2) if row]
    if not numbered:
        raise ConfigurationError(f"{path}: the table has a header and no rows")
    for number, row in numbered:
        if len(row) != len(header):
            raise ConfigurationError(f"{path}: line {number} has {len(row)} fields, the header "
                                     f"{len(header)}")
    return header, [row for _, row in numbered], np.array([number for number, _ in numbered])


def _numbers(rows: list[list[str]], lines: np.ndarray, column: int, name: str,
             where: str) -> np.ndarray:
    """One column as finite floats, or an error naming the line."""
    values = np.empty(len(rows))
    for number, row in enumerate(rows):
        try:
            values[number] = float(row[column])
        except ValueError:
            values[number] = math.nan
        if not math.isfinite(values[number]):
            raise ConfigurationError(f"{where}: line {lines[number]}: column '{name}' must be a "
                                     f"finite number, got {row[column]!r}")
    return values


def _grid(omega: np.ndarray, beta: np.ndarray, dofs: list[str], lines: np.ndarray,
          where: str) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, ...]]:
    """The omega and beta grids and each row's (omega, beta, dof) index; rows must run
    through omega, then beta, in increasing order and cover every (omega, beta, dof) once."""
    for number in range(1, len(omega)):
        previous, current = (omega[number - 1], beta[number - 1]), (omega[number], beta[number])
        if current < previous:
            raise ConfigurationError(
                f"{where}: line {lines[number]}: the grid is not increasing: (omega_rad_s, "
                f"beta_rad) = {tuple(map(float, current))} after {tuple(map(float, previous))}; "
                f"rows run through omega, then beta")
    unknown = sorted(set(dofs) - set(DOFS))
    if unknown:
        raise ConfigurationError(f"{where}: unknown dof(s) {unknown}; allowed: {list(DOFS)}")
    omega_grid, omega_index = np.unique(omega, return_inverse=True)
    beta_grid, beta_index = np.unique(beta, return_inverse=True)
    dof_index = np.array([DOFS.index(dof) for dof in dofs])
    seen = np.zeros((len(omega_grid), len(beta_grid), len(DOFS)), dtype=int)
    np.add.at(seen, (omega_index, beta_index, dof_index), 1)
    if np.any(seen != 1):
        i, j, d = np.argwhere(seen != 1)[0]
        count = "no" if seen[i, j, d] == 0 else f"{seen[i, j, d]}"
        raise ConfigurationError(f"{where}: {count} '{DOFS[d]}' row(s) at omega_rad_s = "
                                 f"{float(omega_grid[i])!r}, beta_rad = "
                                 f"{float(beta_grid[j])!r}; every "
                                 f"(omega, beta) needs one row per dof {list(DOFS)}")
    if beta_grid[0] < 0.0 or beta_grid[-1] > _PERIOD + _SAME_ANGLE_RAD:
        raise ConfigurationError(f"{where}: beta_rad must lie in [0, 2 pi], got "
                                 f"{float(beta_grid[0])!r}..{float(beta_grid[-1])!r}")
    return omega_grid, beta_grid, (omega_index, beta_index, dof_index)


def _check_same_heading(values: np.ndarray, where: str) -> None:
    """beta = 2 pi repeats beta = 0: the two columns must agree (to 1e-6 of the largest)."""
    scale = max(float(np.abs(values).max()), 1e-300)
    if np.abs(values[:, -1] - values[:, 0]).max() > 1e-6 * scale:
        raise ConfigurationError(f"{where}: the rows at beta_rad = 2 pi differ from those at "
                                 f"beta_rad = 0 (the same heading)")
