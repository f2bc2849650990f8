"""Classical fourth-order Runge-Kutta with the input held constant over the step (ZOH)."""

from __future__ import annotations

from collections.abc import Callable, Sequence

State = tuple[float, ...]
Derivative = Callable[[float, State, Sequence[float]], State]


def rk4_step(derivative: Derivative, t_s: float, state: State, u: Sequence[float],
             dt_s: float) -> State:
    """Advance ``state`` from ``t_s`` to ``t_s + dt_s`` [s] with ``u`` held constant.

    ``derivative(t, state, u)`` is evaluated at the stage times t, t + dt/2 (twice), t + dt.
    """
    half = 0.5 * dt_s
    k1 = derivative(t_s, state, u)
    k2 = derivative(t_s + half, tuple([x + half * k for x, k in zip(state, k1)]), u)
    k3 = derivative(t_s + half, tuple([x + half * k for x, k in zip(state, k2)]), u)
    k4 = derivative(t_s + dt_s, tuple([x + dt_s * k for x, k in zip(state, k3)]), u)
    sixth = dt_s / 6.0
    return tuple([x + sixth * (a + 2.0 * (b + c) + d)
                  for x, a, b, c, d in zip(state, k1, k2, k3, k4)])
