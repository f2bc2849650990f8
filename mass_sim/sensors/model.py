"""The seeded sensor model: the odometry the controller receives, from the true plant state.

At plant step k (docs/sensors.md):

    x_m = x_{k-d} + w_N,k + b_N,k,   y_m = y_{k-d} + w_E,k + b_E,k     (white + Gauss-Markov)
    psi_m = psi_{k-d} + w_psi,k + b_psi,k
    (u_m, v_m, r_m) = J(psi_m)^T eta_dot_{k-d} + (w_u, w_v, w_r)_k       (body, white)
    b_{k+1} = e^{-h/T} b_k + sqrt(sigma_b^2 (1 - e^{-2h/T})) n_k         (exact, Fossen 10.3)

d = ``latency_steps``; the sample is lost (None) with probability p, independently or by the
simple Gilbert model's Markov chain (Gilbert 1960). The velocity is the true earth-frame one
rotated into the body with the MEASURED heading, as a driver publishing GNSS velocity in
``base_link`` does, so that a controller rotating back with the same heading recovers the
earth velocity plus the body noise.

Every random value belongs to a step: it is drawn for step k whether or not step k is
published, in blocks of :data:`BLOCK_STEPS` per channel, each channel from its own child of
the sensors stream. So the same seed gives the same noise at step k whatever the caller
samples, and changing one channel's sigma leaves the other channels' draws untouched.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import lfilter

from mass_sim.environment.current import exact_discretisation
from mass_sim.environment.scaling import FroudeScale
from mass_sim.environment.seeds import generator
from mass_sim.integrator import State
from mass_sim.measurement import OdometrySample, noisy_fields, odometry_from_state
from mass_sim.sensors.parameters import SECTION, SensorParameters
from mass_sim.validation import ConfigurationError, finite_float

BLOCK_STEPS = 4096
CHANNELS = ("north", "east", "heading", "surge", "sway", "yaw_rate", "dropout")
_NEVER_LOST = (False,) * BLOCK_STEPS


def channel_sequence(sequence: np.random.SeedSequence, channel: str) -> np.random.SeedSequence:
    """The child of the sensors stream for ``channel`` (one of :data:`CHANNELS`): what
    ``sequence.spawn(7)[i]`` gives, without spawn's mutable state."""
    return np.random.SeedSequence(sequence.entropy,
                                  spawn_key=(*sequence.spawn_key, CHANNELS.index(channel)),
                                  pool_size=sequence.pool_size)


class WhitePlusBias:
    """White noise (std ``white_sigma``) plus a first-order Gauss-Markov bias (stationary
    std ``bias_sigma``, time constant ``time_constant_s``), one value per step of ``dt_s``.

    The bias starts from its stationary distribution, so a run has no transient.
    """

    def __init__(self, white_sigma: float, bias_sigma: float, time_constant_s: float,
                 dt_s: float, rng: np.random.Generator) -> None:
        self._white_sigma = white_sigma
        self._rng = rng
        # b_{k+1} = e^{-h/T} b_k + sqrt(sigma_b^2 (1 - e^{-2h/T})) n_k (Fossen 2021, sec. 10.3)
        self._decay, self._gain = exact_discretisation(1.0 / time_constant_s, bias_sigma, dt_s)
        self._bias = bias_sigma * rng.standard_normal()

    def block(self, steps: int) -> np.ndarray:
        """The noise of the next ``steps`` steps."""
        white = self._white_sigma * self._rng.standard_normal(steps)
        if self._gain == 0.0:
            return white
        # The same recursion as an IIR filter, y_k = gain n_k + decay y_{k-1}, y_{-1} = bias.
        bias = lfilter([self._gain], [1.0, -self._decay], self._rng.standard_normal(steps),
                       zi=[self._decay * self._bias])[0]
        self._bias = float(bias[-1])
        return white + bias


class IndependentLosses:
    """Each step lost with probability ``probability``, independently (Bernoulli)."""

    def __init__(self, probability: float, rng: np.random.Generator) -> None:
        self._probability = probability
        self._rng = rng

    def block(self, steps: int) -> list[bool]:
        """Lost (True) or delivered, for the next ``steps`` steps."""
        return (self._rng.random(steps) < self._probability).tolist()


class BurstLosses:
    """The simple Gilbert model (Gilbert 1960; Elliott 1963): a two-state Markov chain per
    step, Good delivers every sample, Bad loses every sample.

    P(Bad -> Good) = r = 1 / mean burst length [steps], P(Good -> Bad) = p = r P / (1 - P),
    so that the stationary loss fraction p / (p + r) is P; burst lengths are geometric with
    mean 1 / r, gaps geometric with mean 1 / p. The chain starts in its stationary state.
    """

    def __init__(self, probability: float, mean_burst_steps: float,
                 rng: np.random.Generator) -> None:
        self._leave = 1.0 / mean_burst_steps
        self._enter = self._leave * probability / (1.0 - probability)
        self._rng = rng
        self._lost = bool(rng.random() < probability)

    def block(self, steps: int) -> list[bool]:
        """Lost (True) or delivered, for the next ``steps`` steps."""
        lost, enter, leave = self._lost, self._enter, self._leave
        out = []
        for draw in self._rng.random(steps).tolist():
            lost = draw >= leave if lost else draw < enter
            out.append(lost)
        self._lost = lost
        return out


class SensorModel:
    """Odometry from the true state: noise, latency and dropouts of ``parameters``
    (full scale) Froude-scaled by ``scale``, drawn from ``sequence`` (the scenario's
    ``stream_sequence(seed, "sensors")``), for a plant stepping every ``dt_s`` [s].

    :meth:`measure` costs about 0.4-0.7 us more than :func:`odometry_from_state` with noise,
    nothing measurable more for ``perfect`` (``python -m bench.sensor_step``, docs/sensors.md).
    """

    def __init__(self, parameters: SensorParameters, scale: FroudeScale,
                 sequence: np.random.SeedSequence, dt_s: float) -> None:
        self.dt_s = finite_float(dt_s, "dt_s", strictly_positive=True)
        self.parameters = p = parameters.scaled(scale)
        self._perfect = p.is_perfect
        self._latency = p.latency_steps
        self._ring_states: list[State | None] = [None] * (p.latency_steps + 1)
        self._ring_steps = [-1] * (p.latency_steps + 1)
        self.losses = _losses(p, dt_s, generator(channel_sequence(sequence, "dropout")))
        self.noise = SensorNoise(p, dt_s, sequence) if p.has_noise else None
        self._block_start = -BLOCK_STEPS  # blocks are drawn when a step first needs one
        self._lost: tuple[bool, ...] | list[bool] = _NEVER_LOST
        #: The noise of the steps of the current block, (BLOCK_STEPS, 6) [m, m, rad, m/s,
        #: m/s, rad/s] (see :meth:`inputs`); None without noise.
        self.noise_rows: np.ndarray | None = None
        # Load the compiled sample now (once a process), so that no published sample pays it.
        noisy_fields((0.0,) * 6, (0.0,) * 6)

    def measure(self, step: int, state: State) -> OdometrySample | None:
        """The odometry published at plant step ``step`` (non-decreasing from call to call),
        ``state`` being the true (x, y, psi, x_dot, y_dot, psi_dot) of that step (NED,
        unwrapped yaw). None: the sample is lost, or (latency d) ``step`` < d."""
        if self._perfect:  # the plant node's every sample: no call more than it needs
            return odometry_from_state(state)
        inputs = self.inputs(step, state)
        if inputs is None:
            return None
        measured, row = inputs
        if row is None:
            return odometry_from_state(measured)
        return OdometrySample._make(noisy_fields(measured, tuple(self.noise_rows[row].tolist())))

    def inputs(self, step: int, state: State) -> tuple[State, int | None] | None:
        """What :meth:`measure` makes the sample of ``step`` from: the true state it measures
        (``latency_steps`` old) and the row of :attr:`noise_rows` that holds the step's noise
        (north, east, heading, surge, sway, yaw rate; None without noise), valid until the
        next call; None where :meth:`measure` gives None. The noise stays an array, so that
        a compiled reader takes it without a Python tuple per step (converting each block to
        tuples cost the offline loop 0.5-1 us a step)."""
        if self._perfect:
            return state, None
        offset = step - self._block_start
        if not 0 <= offset < BLOCK_STEPS:
            offset = self._move_to(step)
        measured = self._delayed(step, state) if self._latency else state
        if measured is None or self._lost[offset]:
            return None
        return measured, None if self.noise is None else offset

    def record(self, step: int, state: State) -> None:
        """Keep the true state of a step that is not published, for a later sample to measure
        (needed with latency when :meth:`measure` is not called at every step)."""
        if self._latency:
            self._delayed(step, state)

    def _delayed(self, step: int, state: State) -> State | None:
        """Store ``state`` as step ``step``'s and return the state of step - d."""
        size = self._latency + 1
        self._ring_states[step % size] = state
        self._ring_steps[step % size] = step
        wanted = step - self._latency
        if wanted < 0:
            return None
        if self._ring_steps[wanted % size] == wanted:
            return self._ring_states[wanted % size]
        raise ValueError(f"the state of step {wanted} was not recorded: with latency_steps = "
                         f"{self._latency} call measure() or record() at every step")

    def _move_to(self, step: int) -> int:
        """Draw blocks up to the one holding ``step``; its offset in that block."""
        if step < self._block_start:
            raise ValueError(f"step {step} is before step {self._block_start}: the sensor "
                             "model goes forward only")
        while step - self._block_start >= BLOCK_STEPS:
            self._next_block()
        return step - self._block_start

    def _next_block(self) -> None:
        self._block_start += BLOCK_STEPS
        if self.losses is not None:
            self._lost = self.losses.block(BLOCK_STEPS)
        if self.noise is not None:
            self.noise_rows = self.noise.block(BLOCK_STEPS)


class SensorNoise:
    """The six noise channels of model-scale ``p`` (north, east [m], heading [rad], surge,
    sway [m/s], yaw rate [rad/s]), each from its own child of ``sequence``, one value per
    plant step of ``dt_s`` [s]."""

    def __init__(self, p: SensorParameters, dt_s: float,
                 sequence: np.random.SeedSequence) -> None:
        rngs = {name: generator(channel_sequence(sequence, name)) for name in CHANNELS
                if name != "dropout"}
        position = (p.position_white_sigma_m, p.position_bias_sigma_m,
                    p.position_bias_time_constant_s, dt_s)
        heading = (math.radians(p.heading_white_sigma_deg),
                   math.radians(p.heading_bias_sigma_deg), p.heading_bias_time_constant_s,
                   dt_s)
        self._channels = (WhitePlusBias(*position, rngs["north"]),
                          WhitePlusBias(*position, rngs["east"]),
                          WhitePlusBias(*heading, rngs["heading"]),
                          WhitePlusBias(p.surge_sigma_mps, 0.0, 1.0, dt_s, rngs["surge"]),
                          WhitePlusBias(p.sway_sigma_mps, 0.0, 1.0, dt_s, rngs["sway"]),
                          WhitePlusBias(math.radians(p.yaw_rate_sigma_deg_s), 0.0, 1.0, dt_s,
                                        rngs["yaw_rate"]))

    def block(self, steps: int) -> np.ndarray:
        """The noise of the next ``steps`` steps, (steps, 6), columns in the order above."""
        return np.stack([channel.block(steps) for channel in self._channels], axis=1)


def _losses(p: SensorParameters, dt_s: float,
            rng: np.random.Generator) -> IndependentLosses | BurstLosses | None:
    """The dropout process at model scale, or None without dropouts."""
    if p.dropout_probability == 0.0:
        return None
    if p.dropout_model == "independent":
        return IndependentLosses(p.dropout_probability, rng)
    mean_burst_steps = p.dropout_mean_burst_s / dt_s
    name = f"{SECTION}.dropout_mean_burst_s"
    if mean_burst_steps < 1.0:
        raise ConfigurationError(
            f"parameter '{name}' must be at least one plant step ({dt_s!r} s) at model scale, "
            f"got {p.dropout_mean_burst_s!r} s")
    if p.dropout_probability / (1.0 - p.dropout_probability) > mean_burst_steps:
        raise ConfigurationError(
            f"parameter '{SECTION}.dropout_probability' {p.dropout_probability!r} with {name} "
            f"{p.dropout_mean_burst_s!r} s would need gaps shorter than one step: lengthen "
            "the bursts or lower the probability")
    return BurstLosses(p.dropout_probability, mean_burst_steps, rng)
