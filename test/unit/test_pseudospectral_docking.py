"""The pseudospectral generators on the thesis scenarios: agreement of the three methods on S1,
boundary conditions after re-integration through the model, the PS optimum below IDVD, the hp-LGR
Hamiltonian and costate conditions, the 10-state thrust boundary conditions (4-7)/(4-8) of S4,
no-fly clearance on S2, warm re-solves, and the initial-guess record.

Each scenario is solved once per module (fixtures); tests treat the results as read-only.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.evaluation import Evaluation, evaluate
from auv_dock_guidance.core.generators import make_generator
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.pseudospectral import (
    PseudospectralGenerator,
    PseudospectralSettings,
    nodes,
)
from auv_dock_guidance.core.pseudospectral.grid import Grid
from auv_dock_guidance.core.pseudospectral.mesh import interval_errors
from auv_dock_guidance.core.pseudospectral.transcription import PsNlp, dynamics
from auv_dock_guidance.core.result import TrajectoryResult

METHODS = ("lgl", "cgl", "lgr-hp")
#: the thesis's S1 optimum (Table 4.1), to which the vehicle parameters were calibrated
S1_OPTIMUM_J = 0.2060
#: hp-LGR post-optimality tolerances this suite states (measured on S1: H 8e-7, lambda_xyz 1e-14)
HP_HAMILTONIAN_TOL = 1e-4
HP_SPATIAL_COSTATE_TOL = 1e-8


def _problem(name: str) -> DockingProblem:
    return DockingProblem.from_scenario(load_scenario(name))


@pytest.fixture(scope="module")
def settings() -> PseudospectralSettings:
    return PseudospectralSettings.load()


@pytest.fixture(scope="module")
def generators(settings: PseudospectralSettings) -> dict[str, PseudospectralGenerator]:
    return {m: PseudospectralGenerator(m, settings) for m in METHODS}


@pytest.fixture(scope="module")
def s1() -> DockingProblem:
    return _problem("s1")


@pytest.fixture(scope="module")
def s1_plans(
    generators: dict[str, PseudospectralGenerator], s1: DockingProblem
) -> dict[str, tuple[TrajectoryResult, Evaluation]]:
    out = {}
    for method, gen in generators.items():
        result = gen.solve(s1)
        out[method] = (result, evaluate(s1, result))
    return out


@pytest.fixture(scope="module")
def s1_idvd(s1: DockingProblem) -> Evaluation:
    gen = make_generator("idvd")
    return evaluate(s1, gen.solve(s1))


# ---------------------------------------------------------------------------------------------
# S1: three methods, one optimum
# ---------------------------------------------------------------------------------------------
def test_s1_all_methods_converge_from_the_idvd_guess(s1_plans: dict) -> None:
    for method, (result, _) in s1_plans.items():
        assert result.success, (method, result.message)
        assert result.diagnostics["guess"] == "idvd"
        assert result.n_decision_variables == result.diagnostics["n_nlp_variables"]


def test_s1_methods_agree_on_j(s1_plans: dict) -> None:
    """Issue: within 0.5 % (asserted) and the 0.1 % target (asserted too), near 0.2060."""
    costs = {m: ev.objective for m, (_, ev) in s1_plans.items()}
    spread = (max(costs.values()) - min(costs.values())) / min(costs.values())
    assert spread < 0.005, costs
    assert spread < 0.001, costs
    for method, j in costs.items():
        assert j == pytest.approx(S1_OPTIMUM_J, abs=5e-4), (method, j)
        # the NLP's quadrature and the dense evaluation of the same plan agree
        assert s1_plans[method][0].cost == pytest.approx(j, rel=2e-3), method


def test_s1_ps_optimum_is_below_idvd(s1_plans: dict, s1_idvd: Evaluation) -> None:
    for method, (_, ev) in s1_plans.items():
        assert ev.objective < s1_idvd.objective, method


def test_s1_boundary_conditions_hold_after_reintegration(s1_plans: dict) -> None:
    for method, (_result, ev) in s1_plans.items():
        assert ev.boundary_error.position_m < 1e-6, method
        assert ev.terminal_error.position_m < 0.05, (method, ev.terminal_error)
        assert np.degrees(ev.terminal_error.heading_rad) < 0.5, method
        assert ev.terminal_error.surge_m_s < 1e-3 and ev.terminal_error.heave_m_s < 1e-3
        assert all(v <= 1e-9 for v in ev.max_violation.values()), (method, ev.max_violation)
    # hp-LGR's mesh tolerance buys a far more accurate re-integration
    assert s1_plans["lgr-hp"][1].terminal_error.position_m < 1e-3


def test_s1_hp_mesh_converges_with_history(
    s1_plans: dict, settings: PseudospectralSettings
) -> None:
    result, _ = s1_plans["lgr-hp"]
    mesh = result.diagnostics["mesh"]
    assert mesh["converged"] and 2 <= mesh["iterations"] <= settings.hp_max_mesh_iterations
    first, last = mesh["history"][0], mesh["history"][-1]
    assert first["intervals"] == settings.hp_initial_intervals
    assert first["degrees"] == [settings.hp_initial_degree] * settings.hp_initial_intervals
    assert last["max_error"] <= settings.hp_tolerance < first["max_error"]
    assert last["degrees"] == mesh["degrees"] and len(mesh["degrees"]) == mesh["intervals"]
    assert all(settings.hp_min_degree <= d <= settings.hp_max_degree for d in mesh["degrees"])


def test_s1_hp_hamiltonian_constant_and_costates(s1_plans: dict) -> None:
    """(3-50): H constant within the stated tolerance; (3-38) lambda_xyz constant; (3-41)."""
    report = s1_plans["lgr-hp"][0].diagnostics["optimality"]
    checks = report.checks
    assert checks["hamiltonian"].deviation < HP_HAMILTONIAN_TOL
    assert checks["spatial_costates"].deviation < HP_SPATIAL_COSTATE_TOL
    assert checks["control_law"].deviation < 1e-4
    assert report.passed
    assert report.hamiltonian_max_dev < HP_HAMILTONIAN_TOL * abs(report.hamiltonian_mean)


def test_global_methods_costates_oscillate_more_than_hp(s1_plans: dict) -> None:
    """Thesis 4.6.1: LGL/CGL costates and Hamiltonian are visibly less regular than hp-LGR's."""
    hp = s1_plans["lgr-hp"][0].diagnostics["optimality"].checks
    for method in ("lgl", "cgl"):
        checks = s1_plans[method][0].diagnostics["optimality"].checks
        assert checks["hamiltonian"].deviation > 10 * hp["hamiltonian"].deviation, method
        assert checks["spatial_costates"].deviation > 10 * hp["spatial_costates"].deviation


def test_warm_resolve_builds_nothing_and_is_faster(
    generators: dict, s1: DockingProblem, s1_plans: dict
) -> None:
    for method in ("lgl", "lgr-hp"):
        cold, _ = s1_plans[method]
        again = generators[method].solve(s1, warm_start=cold)
        assert again.success and again.diagnostics["guess"] == "warm"
        assert again.diagnostics["build_time_s"] == 0.0
        assert again.iterations < cold.iterations, method
        assert again.cost == pytest.approx(cold.cost, rel=1e-6)


def test_ipopt_on_shared_derivatives_equals_ipopt_deriving_its_own(
    settings: PseudospectralSettings, generators: dict, s1: DockingProblem, s1_plans: dict
) -> None:
    """An NLP's cold and warm solvers share one set of derivative functions (the lifted chain
    rule, test_pseudospectral_derivatives.py): LGL's cold and warm plans are those of solvers
    deriving their own from the NLP as written, to rounding (measured: 1e-16 in J, 1e-14
    relative in the controls)."""
    own = PseudospectralGenerator("lgl", settings)
    nlp, _ = own._nlp(own.initial_grid(s1), own._structure(s1), ())
    nlp._cold = ca.nlpsol("reference", "ipopt", nlp._nlp, nlp.ipopt_options(warm=False))
    nlp._warm = ca.nlpsol("reference_warm", "ipopt", nlp._nlp, nlp.ipopt_options(warm=True))
    shared_cold = s1_plans["lgl"][0]
    own_cold = own.solve(s1)
    pairs = [
        (shared_cold, own_cold),
        (generators["lgl"].solve(s1, warm_start=shared_cold), own.solve(s1, warm_start=own_cold)),
    ]
    for a, b in pairs:
        assert a.success and b.success and a.iterations == b.iterations
        assert a.cost == pytest.approx(b.cost, rel=1e-12)
        assert np.max(np.abs(a.x - b.x)) < 1e-11 * np.max(np.abs(b.x))
        assert np.max(np.abs(a.u - b.u)) < 1e-11 * np.max(np.abs(b.u))


def test_straight_guess_is_recorded_and_reaches_the_optimum(
    settings: PseudospectralSettings, s1: DockingProblem
) -> None:
    gen = PseudospectralGenerator("lgl", settings, guess="straight")
    result = gen.solve(s1)
    assert result.diagnostics["guess"] == "straight"
    assert result.diagnostics["guess_time_s"] == 0.0
    assert result.success, result.message
    assert evaluate(s1, result).objective == pytest.approx(S1_OPTIMUM_J, abs=5e-4)


# ---------------------------------------------------------------------------------------------
# S4: 10-state formulation with thrust boundary conditions
# ---------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def s4_plan(settings: PseudospectralSettings) -> tuple[DockingProblem, TrajectoryResult]:
    problem = _problem("s4")
    return problem, PseudospectralGenerator("lgl", settings).solve(problem)


def test_s4_thrust_boundary_conditions_4_7_4_8(s4_plan: tuple) -> None:
    problem, result = s4_plan
    assert result.success, result.message
    np.testing.assert_allclose(result.u[0], problem.start_thrust, atol=1e-3)  # (4-7)
    np.testing.assert_allclose(result.u[-1], problem.final_thrust(), atol=1e-3)  # (4-8)
    x, u = result.sample(np.array([0.0, result.tf]))
    np.testing.assert_allclose(u, [problem.start_thrust, problem.final_thrust()], atol=1e-3)


def test_s4_rates_bounded_and_costlier_than_s1(s4_plan: tuple, s1_plans: dict) -> None:
    problem, result = s4_plan
    rates = result.diagnostics["controls"]
    assert np.all(np.abs(rates) <= problem.thrust_rate_limits + 1e-7)
    ev = evaluate(problem, result)
    assert ev.terminal_error.position_m < 0.05
    # smooth departure and arrival cost energy: J(S4) > J(S1) (thesis: 0.2107 vs 0.2060)
    assert ev.objective > s1_plans["lgl"][1].objective + 5e-3


@pytest.fixture(scope="module")
def s4_hp(settings: PseudospectralSettings) -> tuple[DockingProblem, TrajectoryResult]:
    problem = _problem("s4")
    return problem, PseudospectralGenerator("lgr-hp", settings).solve(problem)


def test_s4_hp_reaches_its_mesh_tolerance_and_thrust_bcs(
    s4_hp: tuple, settings: PseudospectralSettings
) -> None:
    """hp-LGR on the 10-state problem: the mesh meets eps_d within the iteration limit (the
    literal residual (4-46) stalled above it), and the thrusts meet (4-7)/(4-8) to 1e-3 N."""
    problem, result = s4_hp
    assert result.success, result.message
    mesh = result.diagnostics["mesh"]
    assert mesh["converged"], result.message
    assert mesh["history"][-1]["max_error"] <= settings.hp_tolerance
    assert mesh["iterations"] <= settings.hp_max_mesh_iterations
    np.testing.assert_allclose(result.u[0], problem.start_thrust, atol=1e-3)  # (4-7)
    np.testing.assert_allclose(result.u[-1], problem.final_thrust(), atol=1e-3)  # (4-8)
    _, u = result.sample(np.array([0.0, result.tf]))
    np.testing.assert_allclose(u, [problem.start_thrust, problem.final_thrust()], atol=1e-3)
    rates = result.diagnostics["controls"]
    assert np.all(np.abs(rates) <= problem.thrust_rate_limits + 1e-7)


def test_s4_hp_integrated_error_is_the_local_integration_error(
    s4_hp: tuple, settings: PseudospectralSettings
) -> None:
    """The mesh error (4-46) in its integrated form equals the error of the state polynomial
    against the model integrated by solve_ivp from the interval start with the interpolated
    controls (checked on the intervals with the largest estimates)."""
    problem, result = s4_hp
    sol = result.warm_start.solution
    grid = sol.grid
    gen = PseudospectralGenerator("lgr-hp", settings)
    structure = gen._structure(problem)
    errors = interval_errors(problem, grid, structure, sol.x, sol.u, sol.tf, "integrated")
    worst = np.argsort([e.dynamics_error for e in errors])[-4:]
    for k in worst:
        seg = grid.segments[k]
        xs = sol.x[:, seg.offset : seg.offset + seg.support.size]
        row0 = sum(s.n_colloc for s in grid.segments[:k])
        us = sol.u[:, row0 : row0 + seg.n_colloc]
        pts = seg.support[: seg.n_colloc]

        def rhs(
            tau: float, y: np.ndarray, us: np.ndarray = us, pts: np.ndarray = pts, seg: object = seg
        ) -> np.ndarray:
            uu = us @ nodes.interpolation_matrix(pts, np.array([tau])).T
            f = dynamics(structure, y[:, None], uu, problem.current)
            return seg.half * sol.tf * np.asarray(f).ravel()

        check = np.append(nodes.lgr(seg.n_colloc + 1)[0], 1.0)
        out = solve_ivp(
            rhs, (-1.0, 1.0), xs[:, 0], t_eval=check, method="DOP853", rtol=1e-12, atol=1e-13
        )
        xh = xs @ nodes.interpolation_matrix(seg.support, check).T
        true = float(np.max(np.abs(out.y - xh) / (1.0 + np.max(np.abs(xs), axis=1))[:, None]))
        assert errors[k].dynamics_error == pytest.approx(true, rel=0.2, abs=1e-9), k


def test_dense_bound_excess_is_reported(s1_plans: dict, settings: PseudospectralSettings) -> None:
    """Bounds hold at the nodes; between them the plan is checked densely and an excess is in
    the diagnostics and the message. S1 (no bound active): none. S3 (minimum time, bang-bang
    thrust, yaw rate on its bound): the LGL polynomial overshoots near the arc corners (Gibbs),
    by the amount evaluate() measures on its own denser samples."""
    for method, (result, _ev) in s1_plans.items():
        excess = result.diagnostics["dense_bound_excess"]
        assert excess["thrust_n"] == 0.0 and excess["yaw_rate_deg_s"] == 0.0, method
        assert result.message == "converged"
    problem = _problem("s3")
    result = PseudospectralGenerator("lgl", settings).solve(problem)
    assert result.success, result.message
    excess = result.diagnostics["dense_bound_excess"]
    measured = evaluate(problem, result).max_violation
    assert excess["yaw_rate_deg_s"] > 0.0
    for key in ("thrust_n", "yaw_rate_deg_s"):
        assert excess[key] == pytest.approx(measured[key], rel=0.05, abs=1e-6), key
    assert "exceeds its bounds" in result.message and "deg/s (yaw rate)" in result.message


# ---------------------------------------------------------------------------------------------
# S2: no-fly zones
# ---------------------------------------------------------------------------------------------
def test_s2_clear_of_the_spheres_and_below_idvd(settings: PseudospectralSettings) -> None:
    problem = _problem("s2")
    result = PseudospectralGenerator("lgl", settings).solve(problem)
    assert result.success, result.message
    ev = evaluate(problem, result)
    assert ev.min_nfz_clearance_m >= 0.0
    idvd = evaluate(problem, make_generator("idvd").solve(problem))
    assert ev.objective < idvd.objective
    # the zones cost energy: J(S2) > J(S1) optimum
    assert ev.objective > S1_OPTIMUM_J


def test_min_time_regularisation_only_on_hp_min_time(settings: PseudospectralSettings) -> None:
    """hp_min_time_energy_weight enters the parameters IPOPT solves with only for hp-LGR on a
    minimum-time problem (S3); energy problems (S1) and the global methods keep theirs."""
    s1, s3 = _problem("s1"), _problem("s3")
    assert settings.hp_min_time_energy_weight > 0.0
    for name, problem in (("s1", s1), ("s3", s3)):
        for method in METHODS:
            gen = PseudospectralGenerator(method, settings)
            # a one-interval NLP (its parameter layout; no IPOPT built)
            nlp = PsNlp(Grid.radau(np.array([0.0, 1.0]), (3,)), gen._structure(problem), {})
            p = nlp.parameters(problem, problem.arrival_heading_rad, 0.0)
            q = gen._solve_parameters(problem, p)
            changed = np.flatnonzero(q != p)
            if name == "s3" and method == "lgr-hp":
                assert changed.size == 1
                assert q[changed[0]] == settings.hp_min_time_energy_weight
            else:
                assert changed.size == 0


def test_s3_hp_min_time_mesh_stays_small_and_cost_is_tf(settings: PseudospectralSettings) -> None:
    """S3 (minimum time, free tf, bang-bang surge thrust): without the regularisation the heave
    controls tf leaves free ring at the grid scale and the mesh grew to 6264 points with an error
    of 5.9e-5 after 10 meshes; with it the mesh error falls well below that on a few hundred
    points, and the reported cost is tf itself (not the regularised NLP cost)."""
    plan = PseudospectralGenerator("lgr-hp", settings).solve(_problem("s3"))
    assert plan.success
    mesh = plan.diagnostics["mesh"]
    assert mesh["history"][-1]["max_error"] < 2e-5
    assert plan.diagnostics["n_collocation"] < 1500
    assert plan.cost == pytest.approx(plan.tf, rel=1e-12)
    assert mesh["history"][-1]["J"] == pytest.approx(plan.tf, rel=1e-12)
