"""The pseudospectral generators on a docking OCP with a known analytic solution.

With the quadratic drags set to zero, no current, heading 0 at both ends and the dock due north,
the docking problem splits into two linear-quadratic axes: x' = u, m_u u' = X_u u + T_u and
z' = w, m_w w' = Z_w w + T_w, minimising J = 1/(tf T_max^2) integral (T_u^2 + T_w^2) dt (heading
and yaw rate stay 0 by symmetry). Pontryagin's conditions (4-10)-(4-14) make [z, w, lambda_z,
lambda_w] a linear ODE, solved exactly with a matrix exponential: the truth for states, thrust,
costates (the covector mapping) and the Hamiltonian. Spectral convergence: the error falls
geometrically with N.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.linalg import expm

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.model import Current
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.pseudospectral import PseudospectralGenerator, PseudospectralSettings
from auv_dock_guidance.core.result import TrajectoryResult

TF = 60.0
START_SURGE, ARRIVAL_SURGE = 0.3, 0.4
DOCK = np.array([21.0, 0.0, 5.0])


@dataclass(frozen=True)
class Axis:
    """One linear-quadratic axis p' = v, v' = a v + b T: y = [p, v, lambda_p, lambda_v]."""

    a: np.ndarray
    y0: np.ndarray
    kappa: float
    b: float

    @classmethod
    def solve(
        cls,
        drag: float,
        mass: float,
        kappa: float,
        start: tuple[float, float],
        end: tuple[float, float],
    ) -> Axis:
        a_v, b = drag / mass, 1.0 / mass
        # H = kappa T^2 + lp v + lv (a v + b T); T* = -b lv / (2 kappa)
        a = np.array(
            [
                [0.0, 1.0, 0.0, 0.0],
                [0.0, a_v, 0.0, -b * b / (2.0 * kappa)],
                [0.0, 0.0, 0.0, 0.0],
                [0.0, 0.0, -1.0, -a_v],
            ]
        )
        phi = expm(a * TF)
        lam0 = np.linalg.solve(phi[:2, 2:], np.array(end) - phi[:2, :2] @ np.array(start))
        return cls(a, np.array([*start, *lam0]), kappa, b)

    def at(self, t: np.ndarray) -> np.ndarray:
        """[p, v, lambda_p, lambda_v] (4, len(t))."""
        return np.stack([expm(self.a * tk) @ self.y0 for tk in np.atleast_1d(t)], axis=1)

    def thrust(self, t: np.ndarray) -> np.ndarray:
        return -self.b * self.at(t)[3] / (2.0 * self.kappa)

    def hamiltonian_part(self, t: float) -> float:
        p, v, lp, lv = self.at(np.array([t]))[:, 0]
        thrust = -self.b * lv / (2.0 * self.kappa)
        return self.kappa * thrust**2 + lp * v + lv * (self.a[1, 1] * v + self.b * thrust)


@dataclass(frozen=True)
class Truth:
    surge: Axis
    heave: Axis


@pytest.fixture(scope="module")
def linear_problem() -> DockingProblem:
    """Straight run north with a depth change: heading and yaw rate stay 0 by symmetry."""
    s1 = DockingProblem.from_scenario(load_scenario("s1"))
    vehicle = dataclasses.replace(s1.vehicle, x_uu=0.0, z_ww=0.0, n_rr=0.0)
    start = np.array([0.0, 0.0, 0.0, 0.0, START_SURGE, 0.0, 0.0])
    return dataclasses.replace(
        s1,
        vehicle=vehicle,
        current=Current(0.0, 0.0),
        start=start,
        start_thrust=np.array([-vehicle.x_u * START_SURGE, 0.0, 0.0]),
        dock_position=DOCK,
        arrival_heading_rad=0.0,
        arrival_surge_m_s=ARRIVAL_SURGE,
        arrival_time_s=TF,
        no_fly_zones=(),
    )


@pytest.fixture(scope="module")
def truth(linear_problem: DockingProblem) -> Truth:
    veh = linear_problem.vehicle
    kappa = 1.0 / (TF * linear_problem.limits.surge_thrust_n**2)
    return Truth(
        Axis.solve(veh.x_u, veh.mass_surge_kg, kappa, (0.0, START_SURGE), (DOCK[0], ARRIVAL_SURGE)),
        Axis.solve(veh.z_w, veh.mass_heave_kg, kappa, (0.0, 0.0), (DOCK[2], 0.0)),
    )


def _settings(**changes: object) -> PseudospectralSettings:
    return dataclasses.replace(
        PseudospectralSettings.load(), guess="straight", tolerance=1e-10, **changes
    )


def _solve(problem: DockingProblem, method: str, n: int) -> TrajectoryResult:
    if method == "lgr":
        gen = PseudospectralGenerator(
            "lgr-hp",
            _settings(hp_initial_intervals=1, hp_initial_degree=n, hp_max_mesh_iterations=1),
        )
    else:
        gen = PseudospectralGenerator(method, _settings(), nodes=n)
    result = gen.solve(problem)
    assert result.success, result.message
    return result


def _state_error(result: TrajectoryResult, truth: Truth) -> float:
    """Largest node error of x and z relative to the distances travelled."""
    return max(
        float(np.max(np.abs(result.x[:, 0] - truth.surge.at(result.t)[0]))) / DOCK[0],
        float(np.max(np.abs(result.x[:, 2] - truth.heave.at(result.t)[0]))) / DOCK[2],
    )


ORDERS = (6, 10, 14, 18, 22)


@pytest.mark.parametrize("method", ["lgl", "lgr"])
def test_spectral_convergence(linear_problem: DockingProblem, truth: Truth, method: str) -> None:
    """The state error at the nodes falls at least 10x per 2 nodes (exponentially) to < 1e-9."""
    errors = [_state_error(_solve(linear_problem, method, n), truth) for n in ORDERS]
    for coarse, fine in zip(errors, errors[1:]):
        assert fine < 0.05 * coarse or fine < 1e-10, errors
    assert errors[-1] < 1e-9, errors


def test_chebyshev_converges_but_only_algebraically(
    linear_problem: DockingProblem, truth: Truth
) -> None:
    """CGL with Clenshaw-Curtis weights (exact to degree N only, (4-36)) lacks the summation-by-
    parts property of LGL, so its discrete adjoint is inconsistent and the error decays
    algebraically here (measured ~N^-5: 1.2e-2, 5.5e-4, 7.3e-5, 2.1e-5, 7.0e-6), not
    geometrically: the Chebyshev costate inaccuracy the thesis notes (4.6.1)."""
    errors = [_state_error(_solve(linear_problem, "cgl", n), truth) for n in ORDERS]
    assert all(fine < coarse for coarse, fine in zip(errors, errors[1:])), errors
    assert errors[-1] < 1e-4, errors
    assert errors[-1] > 1e-7, errors  # not spectral: would be < 1e-9 like LGL


@pytest.mark.parametrize("method", ["lgl", "lgr"])
def test_costates_hamiltonian_and_control_match_the_analytic_solution(
    linear_problem: DockingProblem, truth: Truth, method: str
) -> None:
    result = _solve(linear_problem, method, 24)
    report = result.diagnostics["optimality"]
    lam = report.costates
    for axis, (ip, iv), k in ((truth.surge, (0, 4), 0), (truth.heave, (2, 5), 1)):
        exact = axis.at(report.t)
        scale = np.max(np.abs(exact[3]))
        # covector mapping: lambda_x, lambda_z constant (3-38); lambda_u, lambda_w (3-39)
        np.testing.assert_allclose(lam[:, ip], exact[2], rtol=1e-5, atol=1e-6 * scale)
        np.testing.assert_allclose(lam[:, iv], exact[3], rtol=0, atol=1e-5 * scale)
        thrust = axis.thrust(result.t)
        np.testing.assert_allclose(result.u[:, k], thrust, atol=1e-5 * np.max(np.abs(thrust)))
    # Hamiltonian constant (3-50) and equal to the analytic value
    h_exact = truth.surge.hamiltonian_part(0.0) + truth.heave.hamiltonian_part(0.0)
    np.testing.assert_allclose(report.hamiltonian, h_exact, rtol=1e-5)
    assert report.checks["hamiltonian"].passed and report.checks["spatial_costates"].passed
    assert report.checks["control_law"].deviation < 1e-5


def test_energy_index_matches_the_analytic_cost(
    linear_problem: DockingProblem, truth: Truth
) -> None:
    from scipy.integrate import simpson

    t = np.linspace(0.0, TF, 4001)
    square = truth.surge.thrust(t) ** 2 + truth.heave.thrust(t) ** 2
    j_exact = simpson(square, x=t) / (TF * linear_problem.limits.surge_thrust_n**2)
    result = _solve(linear_problem, "lgl", 24)
    assert result.cost == pytest.approx(j_exact, rel=1e-8)
