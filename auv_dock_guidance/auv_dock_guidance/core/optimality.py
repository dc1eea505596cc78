"""Post-optimality checks of a solution with costate estimates (thesis 3.3 and 4.6.1).

For the minimum-energy docking problem with the normalised cost (4-9) the Hamiltonian is

    H = L + lambda^T f(X, U),   L = w_E (Tu^2 + Tw^2 + Tr^2) / (tf T_max^2) + w_T      (4-10)

(the 10-state form adds lambda_T^T v, (4-18)). The checks, each with a measured deviation:

* ``spatial_costates`` (3-38)/(4-11): lambda_x, lambda_y, lambda_z are constant. Where a no-fly
  constraint (3-43) is active they may jump, so they are checked on each arc between active points.
  Deviation: max |lambda - median(arc)| over max |lambda_xyz|.
* ``hamiltonian`` (3-50): H constant for fixed tf; (3-51) generalised to the weighted objective
  w_E J + w_T tf: for free tf, H = w_E J / tf (= 0 for minimum time). Deviation: max |H - target|
  over the scale max(|target|, max |L|).
* ``control_law`` (3-41)/(4-14): stationarity dH/dT = 0 gives T* = -tf T_max^2 lambda_v / (2 m w_E)
  per axis (m the axis inertia, lambda_v the surge/heave/yaw-rate costate), checked where no bound
  is active: |T| < (1 - margin) T_max, and in the 10-state form on the singular arcs of (4-20)
  (|v| < 10 % of v_max at 3 or more consecutive points: a single such point is a node the rate
  passes while switching between -v_max and +v_max, not an arc), where lambda_T = 0 makes (4-19)
  the same law. Deviation:
  max |T - T*| / T_max. For minimum time, the bang-bang law (3-48).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .model import reduced_dynamics, ten_state_dynamics
from .problem import DockingProblem

FloatArray = NDArray[np.float64]

#: a bound counts as active within this fraction of it
ACTIVE_MARGIN = 0.02
#: 10-state: a point is on a singular arc of (4-20) when |v| is below this fraction of v_max ...
SINGULAR_RATE_FRACTION = 0.1
#: ... in a run of at least this many consecutive such points (a lone one is a bang-bang switch)
SINGULAR_ARC_MIN_POINTS = 3


@dataclass(frozen=True)
class Check:
    """One optimality condition: what was measured against which tolerance."""

    name: str
    equation: str
    deviation: float
    tolerance: float
    points: int
    note: str = ""

    @property
    def passed(self) -> bool:
        return bool(np.isfinite(self.deviation) and self.deviation <= self.tolerance)

    def as_dict(self) -> dict[str, Any]:
        return {
            "equation": self.equation,
            "deviation": _finite(self.deviation),
            "tolerance": self.tolerance,
            "passed": self.passed,
            "points": self.points,
            "note": self.note,
        }


@dataclass(frozen=True)
class OptimalityReport:
    """Costates, Hamiltonian and checks at the collocation points of a solution.

    Attributes
    ----------
    t : (n,) times (s).
    costates : (n, nx) lambda in the state order of the formulation.
    hamiltonian : (n,) H(t).
    hamiltonian_target : the constant H should equal (free tf) or None (fixed tf: any constant).
    checks : by name (see the module docstring).
    """

    t: FloatArray
    costates: FloatArray
    hamiltonian: FloatArray
    hamiltonian_target: float | None
    checks: dict[str, Check] = field(default_factory=dict)

    @property
    def hamiltonian_mean(self) -> float:
        return float(np.mean(self.hamiltonian))

    @property
    def hamiltonian_max_dev(self) -> float:
        """Max |H - mean H| (fixed tf) or max |H - target| (free tf)."""
        ref = self.hamiltonian_mean if self.hamiltonian_target is None else self.hamiltonian_target
        return float(np.max(np.abs(self.hamiltonian - ref)))

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks.values())

    def as_dict(self) -> dict[str, Any]:
        return {name: c.as_dict() for name, c in self.checks.items()}


def _finite(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None


def hamiltonian(
    problem: DockingProblem, x: FloatArray, u: FloatArray, costates: FloatArray, tf: float
) -> FloatArray:
    """H = L + lambda^T f at points with states x (n, nx), controls u (n, 3) ((4-10), (4-18))."""
    ten = problem.formulation == "10-state"
    xt, ut = np.asarray(x, float).T, np.asarray(u, float).T
    f = (
        ten_state_dynamics(xt, ut, problem.vehicle, problem.current)
        if ten
        else reduced_dynamics(xt, ut, problem.vehicle, problem.current)
    )
    thrust = xt[7:10] if ten else ut
    return running_cost(problem, thrust, tf) + np.sum(np.asarray(costates).T * f, axis=0)


def running_cost(problem: DockingProblem, thrust: FloatArray, tf: float) -> FloatArray:
    """L = w_E |T|^2 / (tf T_max^2) + w_T for thrusts (3, n)."""
    obj = problem.objective
    return (
        obj.energy_weight
        * np.sum(np.asarray(thrust) ** 2, axis=0)
        / (tf * problem.limits.surge_thrust_n**2)
        + obj.time_weight
    )


def _arcs(active: NDArray[np.bool_]) -> list[NDArray[np.int64]]:
    """Index runs between active points (the active points themselves excluded)."""
    idx = np.flatnonzero(~active)
    if idx.size == 0:
        return []
    return [run for run in np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1) if run.size >= 2]


def _runs_of(mask: NDArray[np.bool_], min_points: int) -> NDArray[np.bool_]:
    """``mask`` (n, m) kept only in runs of at least ``min_points`` consecutive True per column."""
    out = np.zeros_like(mask, dtype=bool)
    for j in range(mask.shape[1]):
        idx = np.flatnonzero(mask[:, j])
        for run in np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1):
            if run.size >= min_points:
                out[run, j] = True
    return out


def check_spatial_costates(
    costates: FloatArray, tolerance: float, path_active: NDArray[np.bool_] | None = None
) -> Check:
    """(3-38): lambda_x, lambda_y, lambda_z constant (per arc between active path constraints)."""
    lam = np.asarray(costates, float)[:, :3]
    active = np.zeros(lam.shape[0], bool) if path_active is None else np.asarray(path_active)
    arcs = _arcs(active)
    scale = max(float(np.max(np.abs(lam))), 1e-300)
    dev = (
        max(
            (float(np.max(np.abs(lam[a] - np.median(lam[a], axis=0)))) for a in arcs),
            default=np.nan,
        )
        / scale
    )
    note = f"{len(arcs)} arcs between active no-fly constraints" if np.any(active) else ""
    return Check("spatial_costates", "(3-38)", dev, tolerance, int(sum(a.size for a in arcs)), note)


def check_hamiltonian(
    h: FloatArray, running: FloatArray, target: float | None, tolerance: float
) -> Check:
    """(3-50) H constant (target None) or (3-51) H = target for free tf."""
    h = np.asarray(h, float)
    ref = float(np.mean(h)) if target is None else target
    scale = max(abs(ref), float(np.max(np.abs(running))), 1e-300)
    eq = "(3-50)" if target is None else "(3-51)"
    return Check(
        "hamiltonian",
        eq,
        float(np.max(np.abs(h - ref))) / scale,
        tolerance,
        h.size,
        "H constant" if target is None else f"H = {ref:.3g}",
    )


def control_law_thrust(problem: DockingProblem, costates: FloatArray, tf: float) -> FloatArray:
    """T* of (3-41)/(4-14) for the normalised cost: -tf T_max^2 lambda / (2 m w_E), (n, 3)."""
    veh = problem.vehicle
    inertia = np.array([veh.mass_surge_kg, veh.mass_heave_kg, veh.inertia_yaw_kg_m2])
    lam = np.asarray(costates, float)[:, 4:7]
    return (
        -tf
        * problem.limits.surge_thrust_n**2
        * lam
        / (2.0 * inertia[None, :] * problem.objective.energy_weight)
    )


def check_control_law(
    problem: DockingProblem,
    thrust: FloatArray,
    costates: FloatArray,
    tf: float,
    tolerance: float,
    rates: FloatArray | None = None,
) -> Check:
    """The control law where no bound is active: (3-41)/(3-44) for energy objectives (on the
    singular arcs of (4-20) in the 10-state form, i.e. where |v| < 10 % of its bound), and the
    bang-bang law (3-48) T = -T_max sign(lambda) for minimum time (where |lambda| > 1e-3 max)."""
    thrust = np.asarray(thrust, float)
    tmax = problem.thrust_limits
    if problem.objective.energy_weight <= 0.0:
        lam = np.asarray(costates, float)[:, 4:7]
        big = np.abs(lam) > 1e-3 * np.max(np.abs(lam), axis=0, keepdims=True)
        law = -tmax[None, :] * np.sign(lam)
        n = int(np.sum(big))
        dev = float(np.max(np.abs(thrust - law)[big] / np.broadcast_to(tmax, lam.shape)[big]))
        return Check(
            "control_law",
            "(3-48)",
            dev if n else np.nan,
            tolerance,
            n,
            "bang-bang points (|lambda| > 1e-3 max)",
        )
    free = np.abs(thrust) < (1.0 - ACTIVE_MARGIN) * tmax[None, :]
    if rates is not None:
        free &= _runs_of(
            np.abs(rates) < SINGULAR_RATE_FRACTION * problem.thrust_rate_limits[None, :],
            SINGULAR_ARC_MIN_POINTS,
        )
    err = np.abs(thrust - control_law_thrust(problem, costates, tf)) / tmax[None, :]
    n = int(np.sum(free))
    dev = float(np.max(err[free])) if n else np.nan
    return Check(
        "control_law",
        "(3-41)/(3-44)",
        dev,
        tolerance,
        n,
        "singular-arc points of (4-20)"
        if rates is not None
        else "points with no thrust bound active",
    )


def post_optimality(
    problem: DockingProblem,
    t: FloatArray,
    x: FloatArray,
    u: FloatArray,
    costates: FloatArray,
    tf: float,
    energy_index: float,
    tolerances: dict[str, float],
    path_active: NDArray[np.bool_] | None = None,
) -> OptimalityReport:
    """All checks for a solution at its collocation points.

    Parameters
    ----------
    problem : the OCP.
    t, x, u : times (n,), states (n, nx) and controls (n, 3) at the collocation points.
    costates : (n, nx) costate estimates at the same points.
    tf : arrival time (s); energy_index : J (4-9) of the solution.
    tolerances : per check name.
    path_active : (n,) whether a no-fly constraint is active near each point.
    """
    ten = problem.formulation == "10-state"
    x = np.asarray(x, float)
    u = np.asarray(u, float)
    thrust = x[:, 7:10] if ten else u
    h = hamiltonian(problem, x, u, costates, tf)
    running = running_cost(problem, thrust.T, tf)
    target = problem.objective.energy_weight * energy_index / tf if problem.free_time else None
    checks = {
        "spatial_costates": check_spatial_costates(
            costates, tolerances["spatial_costates"], path_active
        ),
        "hamiltonian": check_hamiltonian(h, running, target, tolerances["hamiltonian"]),
        "control_law": check_control_law(
            problem, thrust, costates, tf, tolerances["control_law"], u if ten else None
        ),
    }
    return OptimalityReport(np.asarray(t, float), np.asarray(costates, float), h, target, checks)
