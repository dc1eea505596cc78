"""IDVD's speed factor: the map between the virtual arc and time, thesis (5-11)-(5-15).

lambda = dtau/dt (5-11) turns the path in the virtual arc tau into a trajectory in time.

Choice where the thesis is silent or inconsistent (README.md): the recursion (5-19) (time step =
chord / ground speed at the previous node) is a forward-Euler form of dt = dtau / lambda whose limit
depends on the node spacing. We use the smooth speed factor
1/lambda(tau_bar) = 1 + kappa * phi(tau_bar), phi = 16 tau_bar^2 (1 - tau_bar)^2, which meets (5-14)
exactly (lambda = 1, lambda' = 0 at both ends, so virtual and time derivatives agree there, (5-15)),
and integrate dt = dtau / lambda in closed form. kappa follows from tf and tau_f for a fixed arrival
time; with a free arrival time lambda = 1 and tf = tau_f.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

SHAPE_INTEGRAL = 8.0 / 15.0  # integral of 16 t^2 (1 - t)^2 over [0, 1]


def speed_shape(tb: Any) -> tuple[Any, Any, Any, Any]:
    """``phi`` = 16 t^2 (1-t)^2, its integral Phi, and phi', phi'' (returned in the order Phi, phi,
    phi', phi'')."""
    big_phi, phi = _shape_and_integral(tb)
    dphi = 32.0 * tb * (1.0 - tb) * (1.0 - 2.0 * tb)
    ddphi = 32.0 * (1.0 - 6.0 * tb + 6.0 * tb**2)
    return big_phi, phi, dphi, ddphi


def _shape_and_integral(tb: Any) -> tuple[Any, Any]:
    """Phi and phi of :func:`speed_shape` (all that inverting the time map needs)."""
    phi = 16.0 * tb**2 * (1.0 - tb) ** 2
    big_phi = 16.0 * (tb**3 / 3.0 - tb**4 / 2.0 + tb**5 / 5.0)
    return big_phi, phi


def speed_factor_kappa(tau_f: Any, tf: Any) -> Any:
    """``kappa`` such that tf = integral of dtau / lambda = tau_f (1 + kappa * 8/15)."""
    return (tf / tau_f - 1.0) / SHAPE_INTEGRAL


def speed_factor(phi: Any, dphi: Any, ddphi: Any, kappa: Any, tau_f: Any) -> tuple[Any, Any, Any]:
    """``lambda`` (5-11) and its derivatives lambda', lambda'' in the virtual arc tau (not tau_bar),
    from the shape ``phi``, ``dphi``, ``ddphi`` of :func:`speed_shape` (numbers or CasADi)."""
    s = 1.0 + kappa * phi
    lam = 1.0 / s
    lam_t = -kappa * dphi / s**2 / tau_f
    lam_tt = (-kappa * ddphi / s**2 + 2.0 * kappa**2 * dphi**2 / s**3) / tau_f**2
    return lam, lam_t, lam_tt


def time_of_arc(tau_bar: Any, big_phi: Any, tau_f: Any, kappa: Any) -> Any:
    """t(tau_bar) = tau_f (tau_bar + kappa Phi(tau_bar)): dt = dtau / lambda in closed form."""
    return tau_f * (tau_bar + kappa * big_phi)


def virtual_arc_of_time(t: NDArray[np.float64], tau_f: float, kappa: float) -> NDArray[np.float64]:
    """Invert t(tau_bar) = tau_f (tau_bar + kappa Phi(tau_bar)) (monotone) by Newton's method."""
    tf = tau_f * (1.0 + kappa * SHAPE_INTEGRAL)
    target = np.clip(np.asarray(t, dtype=float), 0.0, tf) / tau_f
    tb: NDArray[np.float64] = target / (1.0 + kappa * SHAPE_INTEGRAL)
    for _ in range(50):
        big_phi, phi = _shape_and_integral(tb)
        step = (tb + kappa * big_phi - target) / (1.0 + kappa * phi)
        tb = np.clip(tb - step, 0.0, 1.0)
        if np.max(np.abs(step), initial=0.0) < 1e-14:
            break
    return tb
