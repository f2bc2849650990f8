"""Classical RK4 with a zero-order-hold input (docs/model-and-laws.md, "Integration")."""

import itertools
import math

import pytest

from mass_sim.integrator import rk4_step


def _oscillator(t, state, u):
    """x'' = -x + u (harmonic oscillator with a constant input)."""
    return (state[1], -state[0] + u[0])


def _oscillator_error(dt, duration=10.0):
    x0, v0, u = 1.0, 0.5, 0.3
    state = (x0, v0)
    steps = round(duration / dt)
    for k in range(steps):
        state = rk4_step(_oscillator, k * dt, state, (u,), dt)
    t = steps * dt
    exact_x = u + (x0 - u) * math.cos(t) + v0 * math.sin(t)
    exact_v = -(x0 - u) * math.sin(t) + v0 * math.cos(t)
    return math.hypot(state[0] - exact_x, state[1] - exact_v)


def test_rk4_step_is_fourth_order_on_a_forced_harmonic_oscillator():
    errors = [_oscillator_error(dt) for dt in (0.2, 0.1, 0.05)]
    # Global error ~ dt^4: halving dt divides it by 16; 12..20 allows the higher-order terms.
    for coarse, fine in itertools.pairwise(errors):
        assert 12.0 < coarse / fine < 20.0


def test_rk4_step_error_is_small_at_the_plant_step():
    # dt = 1 ms over 10 s: the 4th-order error is ~1e-13 (observed 7e-14); a scheme of one
    # order less would leave ~1e-10 or more.
    assert _oscillator_error(1e-3) < 1e-11


def test_rk4_step_integrates_a_cubic_in_time_exactly():
    # x' = t^3: RK4 reduces to Simpson's rule, exact for cubics, only with the stage times
    # t, t + dt/2, t + dt/2, t + dt and weights 1/6, 2/6, 2/6, 1/6.
    def derivative(t, state, u):
        return (t ** 3,)

    t0, dt = 1.5, 0.8
    (x,) = rk4_step(derivative, t0, (2.0,), (), dt)
    exact = 2.0 + ((t0 + dt) ** 4 - t0 ** 4) / 4.0
    # Numbers ~ 10: round-off only.
    assert x == pytest.approx(exact, abs=1e-13)


def test_rk4_step_evaluates_stage_times_t_half_half_full():
    seen = []

    def derivative(t, state, u):
        seen.append(t)
        return (1.0,)

    rk4_step(derivative, 2.0, (0.0,), (0.0,), 0.1)
    # t + dt/2 and t + dt computed in floating point: round-off only.
    assert seen == pytest.approx([2.0, 2.05, 2.05, 2.1], abs=1e-15)


def test_rk4_step_holds_the_input_constant_over_the_step():
    seen = []

    def derivative(t, state, u):
        seen.append(tuple(u))
        return (u[0], u[1])

    state = rk4_step(derivative, 0.0, (0.0, 0.0), (3.0, -1.0), 0.5)
    assert seen == [(3.0, -1.0)] * 4
    # A constant derivative integrates to u dt exactly (binary fractions).
    assert state == (1.5, -0.5)


def test_rk4_step_passes_stage_states_along_the_classical_tableau():
    # x' = x from x = 1: k1 = 1, k2 = 1 + dt/2, k3 = 1 + dt/2 k2, k4 = 1 + dt k3;
    # one step gives the 4th-order Taylor polynomial of e^dt.
    def derivative(t, state, u):
        return (state[0],)

    dt = 0.5
    (x,) = rk4_step(derivative, 0.0, (1.0,), (), dt)
    # Exact in binary for dt = 0.5 up to a rounding or two.
    assert x == pytest.approx(1.0 + dt + dt ** 2 / 2 + dt ** 3 / 6 + dt ** 4 / 24, abs=1e-15)
