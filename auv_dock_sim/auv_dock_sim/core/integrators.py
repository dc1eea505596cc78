"""Fixed-step explicit integrators, kept apart from the dynamics (docs/conventions.md §7).

The classical fourth-order Runge-Kutta step works on plain sequences of floats (lists), the fastest
container for the small state vectors of the simulation loop (``f`` receives lists).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

__all__ = ["Rhs", "rk4_step", "rk4_integrate"]

#: ``f(t, x) -> dx/dt`` on sequences of floats.
Rhs = Callable[[float, Sequence[float]], Sequence[float]]


def rk4_step(f: Rhs, t: float, x: Sequence[float], h: float) -> list[float]:
    """One classical RK4 step of ``dx/dt = f(t, x)`` from ``t`` to ``t + h`` (local error O(h^5)).

    Parameters
    ----------
    f : right-hand side, returning a sequence as long as ``x``.
    t : time (s).
    x : state at ``t``.
    h : step (s).

    Returns
    -------
    list of float
        The state at ``t + h``.
    """
    h2 = 0.5 * h
    k1 = f(t, x)
    k2 = f(t + h2, [a + h2 * b for a, b in zip(x, k1)])
    k3 = f(t + h2, [a + h2 * b for a, b in zip(x, k2)])
    k4 = f(t + h, [a + h * b for a, b in zip(x, k3)])
    h6 = h / 6.0
    return [a + h6 * (b1 + 2.0 * (b2 + b3) + b4) for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)]


def rk4_integrate(
    f: Rhs, t0: float, x0: Sequence[float], h: float, steps: int, substeps: int = 1
) -> list[list[float]]:
    """``steps`` RK4 intervals of length ``h``, each split into ``substeps`` RK4 steps.

    Returns the states at t0, t0 + h, ..., t0 + steps h (``steps + 1`` lists).
    """
    if steps < 0 or substeps < 1:
        raise ValueError(f"need steps >= 0 and substeps >= 1, got {steps}, {substeps}")
    out = [list(x0)]
    x, dt = list(x0), h / substeps
    for i in range(steps):
        t = t0 + i * h
        for j in range(substeps):
            x = rk4_step(f, t + j * dt, x, dt)
        out.append(x)
    return out
