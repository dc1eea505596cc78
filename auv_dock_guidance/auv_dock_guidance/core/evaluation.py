"""Generator-independent verification of a planned trajectory: exact cost on a fine grid, energy
saving, constraint violations on a dense grid, boundary errors, and re-integration of the planned
controls through the model with ``scipy.integrate.solve_ivp`` (thesis 3.4's post-optimality check).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import simpson, solve_ivp
from scipy.interpolate import CubicSpline, make_interp_spline

from .model import reduced_dynamics, wrap_angle
from .problem import DockingProblem, energy_saving_percent
from .result import TrajectoryResult


@dataclass(frozen=True)
class StateErrors:
    """Differences to a target state at arrival, in the terms of (3-52)."""

    position_m: float
    heading_rad: float
    surge_m_s: float
    heave_m_s: float
    yaw_rate_rad_s: float

    @classmethod
    def between(cls, state: NDArray[np.float64], target: NDArray[np.float64]) -> StateErrors:
        return cls(
            position_m=float(np.linalg.norm(state[:3] - target[:3])),
            heading_rad=float(abs(wrap_angle(state[3] - target[3]))),
            surge_m_s=float(abs(state[4] - target[4])),
            heave_m_s=float(abs(state[5] - target[5])),
            yaw_rate_rad_s=float(abs(state[6] - target[6])),
        )

    def as_dict(self) -> dict[str, float]:
        """Report form: degrees for angles (the CLI's units)."""
        return {
            "position_m": self.position_m,
            "heading_deg": float(np.degrees(self.heading_rad)),
            "surge_m_s": self.surge_m_s,
            "heave_m_s": self.heave_m_s,
            "yaw_rate_deg_s": float(np.degrees(self.yaw_rate_rad_s)),
        }


@dataclass(frozen=True)
class Evaluation:
    """Verification figures of one trajectory.

    Attributes
    ----------
    energy_index : J of (4-9) by Simpson's rule on the dense grid.
    objective : the problem's objective with that J.
    es_percent : energy saving 100 (1 - sqrt(J)).
    max_violation : by how much each bound is exceeded at worst on the dense grid (0 = met):
        ``thrust_n`` (any of Tu, Tw, Tr against its bound), ``yaw_rate_deg_s``, ``nfz_m``
        (penetration depth into a no-fly sphere) and, for 10-state problems, ``thrust_rate``.
    min_nfz_clearance_m : smallest distance from the path to a no-fly sphere surface (inf if none).
    boundary_error : planned state at tf against the target X(tf).
    start_error : planned state at t0 against X0 (position, heading, velocities).
    terminal_error : state reached by integrating the planned controls from X0, against the target.
    reintegration_max_deviation_m : largest distance between the integrated and the planned path.
    """

    energy_index: float
    objective: float
    es_percent: float
    max_violation: dict[str, float]
    min_nfz_clearance_m: float
    boundary_error: StateErrors
    start_error: StateErrors
    terminal_error: StateErrors
    reintegration_max_deviation_m: float


def dense_samples(
    result: TrajectoryResult, n: int
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(t, x, u) on ``n`` uniform times: the generator's own sampler, else a cubic interpolant of
    the nodes."""
    t = np.linspace(0.0, result.tf, n)
    if result.sample is not None:
        x, u = result.sample(t)
    else:
        x = make_interp_spline(result.t, result.x, k=3)(t)
        u = make_interp_spline(result.t, result.u, k=3)(t)
    return t, x, u


def constraint_violations(
    problem: DockingProblem, t: NDArray[np.float64], x: NDArray[np.float64], u: NDArray[np.float64]
) -> tuple[dict[str, float], float]:
    """How much samples (t, x, u) of a plan exceed each bound at worst (``Evaluation.max_violation``)
    and their smallest clearance to a no-fly sphere (inf without zones)."""
    limits = problem.thrust_limits
    violation = {
        "thrust_n": float(max(0.0, np.max(np.abs(u) - limits))),
        "yaw_rate_deg_s": float(
            np.degrees(max(0.0, np.max(np.abs(x[:, 6])) - problem.limits.yaw_rate_rad_s))
        ),
    }
    clearance = np.inf
    for zone in problem.no_fly_zones:
        d = np.linalg.norm(x[:, :3] - zone.center, axis=1) - zone.radius_m
        clearance = min(clearance, float(np.min(d)))
    violation["nfz_m"] = float(max(0.0, -clearance)) if np.isfinite(clearance) else 0.0
    if problem.formulation == "10-state":
        rates = np.gradient(u, t, axis=0)
        violation["thrust_rate"] = float(
            max(0.0, np.max(np.abs(rates) - problem.thrust_rate_limits))
        )
    return violation, clearance


def _target(
    problem: DockingProblem, t: NDArray[np.float64], x: NDArray[np.float64]
) -> NDArray[np.float64]:
    """X(tf) of the problem, with the plan's own arrival surge when it is free (relative to the
    station) and a moving station where it is at the plan's own tf."""
    relative_surge = float(x[-1, 4]) - problem.arrival_surge_offset()
    return problem.final_state(relative_surge if problem.free_arrival_surge else None, float(t[-1]))


@dataclass(frozen=True)
class QuickCheck:
    """The cheap part of :func:`evaluate` (no re-integration): for accepting plans online."""

    max_violation: dict[str, float]
    min_nfz_clearance_m: float
    start_error: StateErrors
    boundary_error: StateErrors


def quick_check(
    problem: DockingProblem, result: TrajectoryResult, n_dense: int = 2001
) -> QuickCheck:
    """Bounds and no-fly zones on a dense grid, and the plan's own start and end states against
    X0 and X(tf)."""
    t, x, u = dense_samples(result, n_dense)
    violation, clearance = constraint_violations(problem, t, x, u)
    return QuickCheck(
        violation,
        clearance,
        StateErrors.between(x[0], problem.start),
        StateErrors.between(x[-1], _target(problem, t, x)),
    )


def evaluate(
    problem: DockingProblem,
    result: TrajectoryResult,
    n_dense: int = 4001,
    rtol: float = 1e-10,
    atol: float = 1e-10,
) -> Evaluation:
    """Verify ``result`` against ``problem`` independently of the generator.

    Parameters
    ----------
    problem : the problem the result claims to solve.
    result : a planned trajectory (any generator).
    n_dense : points of the uniform time grid for cost and constraint checks.
    rtol, atol : ``solve_ivp`` tolerances of the re-integration (DOP853).

    Returns
    -------
    Evaluation
    """
    t, x, u = dense_samples(result, n_dense)
    tf = result.tf
    thrust_sq = np.sum(u**2, axis=1)
    energy = problem.energy_index(tf, float(simpson(thrust_sq, x=t)))
    violation, clearance = constraint_violations(problem, t, x, u)
    target = _target(problem, t, x)
    control = CubicSpline(t, u, axis=0)
    sol = solve_ivp(
        lambda tt, xx: reduced_dynamics(xx, control(tt), problem.vehicle, problem.current),
        (0.0, tf),
        problem.start,
        method="DOP853",
        t_eval=t,
        rtol=rtol,
        atol=atol,
    )
    if not sol.success:
        raise RuntimeError(f"re-integration failed: {sol.message}")
    reached = sol.y[:, -1]
    deviation = float(np.max(np.linalg.norm(sol.y[:3].T - x[:, :3], axis=1)))
    return Evaluation(
        energy_index=energy,
        objective=problem.objective_value(energy, tf),
        es_percent=energy_saving_percent(energy),
        max_violation=violation,
        min_nfz_clearance_m=clearance,
        boundary_error=StateErrors.between(x[-1], target),
        start_error=StateErrors.between(x[0], problem.start),
        terminal_error=StateErrors.between(reached, target),
        reintegration_max_deviation_m=deviation,
    )
