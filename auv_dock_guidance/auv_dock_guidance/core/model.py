"""Reduced planning models of the Flinders AUV: the 4-DoF / 7-state model (3-18)-(3-21) and the
10-state model (4-16) with the thrusts as states.

One definition serves numpy and CasADi: every function here dispatches on the type of its state
argument, so the same expression is integrated by ``scipy.integrate.solve_ivp`` and differentiated
exactly inside the NLPs.

State order (7-state):  X = [x, y, z, psi, u, w, r]   (north, east, depth in {n}; heading; surge,
heave relative to the water; yaw rate), control U = [Tu, Tw, Tr].
State order (10-state): X = [x, y, z, psi, u, w, r, Tu, Tw, Tr], control v = [dTu/dt, dTw/dt, dTr/dt].
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from .config import VehicleParams


@dataclass(frozen=True)
class Current:
    """Constant water current in {n} (m/s): ``north`` = c_x, ``east`` = c_y of (3-18)."""

    north: float = 0.0
    east: float = 0.0


def _is_symbolic(x: Any) -> bool:
    return isinstance(x, (ca.SX, ca.MX, ca.DM))


def _abs(a: Any, smooth_eps: float) -> Any:
    """|a|, or the smooth sqrt(a^2 + eps) used inside optimisers (docs/design.md §2)."""
    if smooth_eps > 0.0:
        return (a * a + smooth_eps) ** 0.5
    if isinstance(a, float):  # the controller's per-step floats: the builtin is 5x numpy's
        return abs(a)
    return ca.fabs(a) if _is_symbolic(a) else np.abs(a)


def hydrodynamic_forces(
    u: Any, w: Any, r: Any, vehicle: VehicleParams, smooth_eps: float = 0.0
) -> tuple[Any, Any, Any]:
    """Damping forces of (3-19) and (3-21): ((Xu + Xuu|u|) u, (Zw + Zww|w|) w, (Nr + Nrr|r|) r).

    All three are negative for positive velocities (drag coefficients are negative).

    Parameters
    ----------
    u, w, r : surge (m/s), heave (m/s), yaw rate (rad/s); floats, arrays or CasADi expressions.
    vehicle : reduced-model coefficients.
    smooth_eps : if > 0, |a| is replaced by sqrt(a^2 + smooth_eps).

    Returns
    -------
    (X, Z, N) in N, N, N m.
    """
    v = vehicle
    fx = (v.x_u + v.x_uu * _abs(u, smooth_eps)) * u
    fz = (v.z_w + v.z_ww * _abs(w, smooth_eps)) * w
    fn = (v.n_r + v.n_rr * _abs(r, smooth_eps)) * r
    return fx, fz, fn


def reduced_dynamics(
    x: Any, u: Any, vehicle: VehicleParams, current: Current, smooth_eps: float = 0.0
) -> Any:
    """Right-hand side of the 7-state model (3-18)-(3-21).

    xdot = u cos psi + cx, ydot = u sin psi + cy, zdot = w, psidot = r,
    m_u udot = (Xu + Xuu|u|) u + Tu,  m_w wdot = (Zw + Zww|w|) w + Tw,  I_r rdot = (Nr + Nrr|r|) r + Tr.

    Parameters
    ----------
    x : state [x, y, z, psi, u, w, r] (m, m, m, rad, m/s, m/s, rad/s); shape (7,) or (7, K)
        numpy array, or a CasADi column.
    u : control [Tu, Tw, Tr] (N, N, N m); shape (3,) or (3, K).
    vehicle, current : model parameters.
    smooth_eps : smoothing of |.| for optimisers (0 = exact model).

    Returns
    -------
    xdot with the type and shape of ``x``.
    """
    psi, su, sw, sr = x[3], x[4], x[5], x[6]
    fx, fz, fn = hydrodynamic_forces(su, sw, sr, vehicle, smooth_eps)
    sin: Callable[[Any], Any]
    cos: Callable[[Any], Any]
    if _is_symbolic(x):
        sin, cos = ca.sin, ca.cos
    else:
        sin, cos = np.sin, np.cos
    rows = [
        su * cos(psi) + current.north,
        su * sin(psi) + current.east,
        sw,
        sr,
        (fx + u[0]) / vehicle.mass_surge_kg,
        (fz + u[1]) / vehicle.mass_heave_kg,
        (fn + u[2]) / vehicle.inertia_yaw_kg_m2,
    ]
    if _is_symbolic(x):
        return ca.vertcat(*rows)
    return np.array(np.broadcast_arrays(*rows), dtype=float)


def ten_state_dynamics(
    x: Any, v: Any, vehicle: VehicleParams, current: Current, smooth_eps: float = 0.0
) -> Any:
    """Right-hand side of the 10-state model (4-16): the 7-state model driven by the thrust states
    x[7:10], whose rates are the controls v = [dTu/dt, dTw/dt, dTr/dt] (N/s, N/s, N m/s).
    """
    head = reduced_dynamics(x[:7], x[7:10], vehicle, current, smooth_eps)
    if _is_symbolic(x):
        return ca.vertcat(head, v[0], v[1], v[2])
    tail = np.array(np.broadcast_arrays(v[0], v[1], v[2]), dtype=float)
    return np.concatenate([head, tail.reshape((3,) + np.shape(head)[1:])], axis=0)


def equilibrium_thrust(
    surge_m_s: float, heave_m_s: float, yaw_rate_rad_s: float, vehicle: VehicleParams
) -> NDArray[np.float64]:
    """Thrusts that hold the given body velocities constant (zero acceleration in (3-19), (3-21)),
    as used by (4-8) at arrival: T = -(damping force)."""
    fx, fz, fn = hydrodynamic_forces(surge_m_s, heave_m_s, yaw_rate_rad_s, vehicle)
    return -np.array([fx, fz, fn], dtype=float)


def body_accelerations(
    state7: NDArray[np.float64],
    thrust: NDArray[np.float64],
    vehicle: VehicleParams,
    current: Current,
) -> NDArray[np.float64]:
    """[udot, wdot, rdot] implied by a state and a thrust through (3-19), (3-21)."""
    return np.asarray(
        reduced_dynamics(np.asarray(state7, float), np.asarray(thrust, float), vehicle, current)
    )[4:7]


def wrap_angle(a: Any) -> Any:
    """Wrap an angle (rad) to (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(a, dtype=float), 2.0 * np.pi)
