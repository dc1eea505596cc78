"""Tests of the IDVD generator (thesis chapter 5) against independent truths: the algebra of the
reference functions and the speed factor, the boundary conditions of the problem, re-integration of
the planned thrusts through the model, numerical derivatives of the planned path, the thesis's
optimum as a lower bound, and the nesting of the (5-2) basis inside (5-25)."""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest
from numpy.polynomial import polynomial as npoly
from scipy.integrate import solve_ivp

from auv_dock_guidance.core.evaluation import evaluate
from auv_dock_guidance.core.idvd import (
    IdvdGenerator,
    IdvdSettings,
    basis_matrix,
    boundary_matrix,
    speed_factor_kappa,
    virtual_arc_of_time,
)
from auv_dock_guidance.core.idvd.basis import numeric_basis_matrices
from auv_dock_guidance.core.idvd.warm_start import carried_over
from auv_dock_guidance.core.model import reduced_dynamics, wrap_angle
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.result import TrajectoryResult

BASES = ("quintic-trig", "cubic-trig")
DEGREE = {"quintic-trig": 5, "cubic-trig": 3}
BC_TOL = 1e-6
#: the true optimum of S1 (LPS/CPS/hp-AR, thesis Table 4.1; docs/design.md §7): no feasible plan
#: beats it
S1_OPTIMUM_J = 0.2060


# ---------------------------------------------------------------------------------------------
# Structure: reference functions (5-2)/(5-25), coefficients (5-9)/(5-29), speed factor (5-11)
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("basis", BASES)
def test_boundary_matrix_is_invertible(basis: str) -> None:
    a = boundary_matrix(basis)
    n = DEGREE[basis] + 3
    assert a.shape == (n, n)
    assert np.linalg.matrix_rank(a) == n
    assert np.linalg.cond(a) < 1e6


@pytest.mark.parametrize("basis", BASES)
def test_boundary_matrix_coefficients_reproduce_boundary_values(basis: str) -> None:
    """Solve (5-29) for random right-hand sides and evaluate the reference function's derivatives
    at the ends: they must be the prescribed values, in the order [P(0), P(1), P'(0), P'(1), ...]."""
    a = boundary_matrix(basis)
    rng = np.random.default_rng(7)
    b = rng.normal(size=a.shape[0])
    c = np.linalg.solve(a, b)
    for d in range(a.shape[0] // 2):
        ends = basis_matrix(np.array([0.0, 1.0]), d, basis) @ c
        np.testing.assert_allclose(ends, b[2 * d : 2 * d + 2], rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("basis", BASES)
def test_numeric_basis_is_the_symbolic_one_evaluated(basis: str) -> None:
    """Numbers and SX take separate paths through basis_matrix (the numeric one shares the
    powers between derivatives): the same expressions, so the same values (to libm's and
    CasADi's rounding of pow and sin)."""
    tb = np.random.default_rng(3).random(9)
    sym = ca.SX.sym("t", tb.size)
    for d, numeric in enumerate(numeric_basis_matrices(tb, basis)):
        evaluated = np.array(ca.Function("b", [sym], [basis_matrix(sym, d, basis)])(tb))
        np.testing.assert_allclose(numeric, evaluated, rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize("basis", BASES)
@pytest.mark.parametrize("derivative", [1, 2, 3])
def test_basis_derivatives_match_finite_differences(basis: str, derivative: int) -> None:
    tb = np.linspace(0.05, 0.95, 13)
    h = 1e-4
    lower = basis_matrix(tb - h, derivative - 1, basis)
    upper = basis_matrix(tb + h, derivative - 1, basis)
    fd = (upper - lower) / (2 * h)
    exact = basis_matrix(tb, derivative, basis)
    scale = np.max(np.abs(exact))
    np.testing.assert_allclose(exact, fd, rtol=0, atol=1e-6 * scale)


@pytest.mark.parametrize("basis", BASES)
@pytest.mark.parametrize("derivative", [0, 1, 2, 3, 4])
def test_basis_matches_numpy_polynomials_and_trig_derivatives(basis: str, derivative: int) -> None:
    tb = np.linspace(0.0, 1.0, 11)
    m = basis_matrix(tb, derivative, basis)
    n = DEGREE[basis]
    assert m.shape == (tb.size, n + 3)
    for k in range(n + 1):
        monomial = np.zeros(k + 1)
        monomial[k] = 1.0
        np.testing.assert_allclose(
            m[:, k], npoly.polyval(tb, npoly.polyder(monomial, derivative)), rtol=1e-12, atol=1e-12
        )
    # d^d/dt^d sin(w t) cycles through sin, cos, -sin, -cos times w^d
    cycle = (np.sin, np.cos, lambda a: -np.sin(a), lambda a: -np.cos(a))
    for col, k in ((n + 1, 1), (n + 2, 2)):
        w = k * np.pi
        np.testing.assert_allclose(
            m[:, col], w**derivative * cycle[derivative % 4](w * tb), rtol=1e-12, atol=1e-9
        )


def _time_of_virtual_arc(tb: float, tau_f: float, kappa: float) -> float:
    """t(tau_bar) = tau_f * integral_0^tau_bar of 1/lambda, 1/lambda = 1 + kappa 16 s^2 (1-s)^2,
    by 5-point Gauss-Legendre quadrature (exact for this quartic; independent of the closed form
    in idvd/speed.py)."""
    nodes, weights = np.polynomial.legendre.leggauss(5)
    s = 0.5 * tb * (nodes + 1.0)
    return float(tau_f * 0.5 * tb * np.sum(weights * (1.0 + kappa * 16.0 * s**2 * (1.0 - s) ** 2)))


@pytest.mark.parametrize(
    ("tau_f", "tf"), [(100.0, 120.0), (150.0, 120.0), (120.0, 120.0), (30.0, 95.0)]
)
def test_speed_factor_maps_virtual_arc_onto_the_arrival_time(tau_f: float, tf: float) -> None:
    kappa = speed_factor_kappa(tau_f, tf)
    assert kappa > -1.0  # lambda stays positive
    assert _time_of_virtual_arc(1.0, tau_f, kappa) == pytest.approx(tf, rel=1e-12)
    assert virtual_arc_of_time(np.array([tf]), tau_f, kappa)[0] == pytest.approx(1.0, abs=1e-14)
    assert virtual_arc_of_time(np.array([0.0]), tau_f, kappa)[0] == 0.0
    # round trip tau_bar -> t -> tau_bar, and t -> tau_bar -> t
    tb = np.linspace(0.0, 1.0, 21)
    t = np.array([_time_of_virtual_arc(s, tau_f, kappa) for s in tb])
    assert np.all(np.diff(t) > 0)
    np.testing.assert_allclose(virtual_arc_of_time(t, tau_f, kappa), tb, rtol=0, atol=1e-12)
    times = np.linspace(0.0, tf, 37)
    back = [_time_of_virtual_arc(s, tau_f, kappa) for s in virtual_arc_of_time(times, tau_f, kappa)]
    np.testing.assert_allclose(back, times, rtol=0, atol=1e-9 * tf)


def test_parameter_vector_blocks_hold_the_problems_data(
    idvd: IdvdGenerator, s2_problem: DockingProblem
) -> None:
    """The NLP reads its data by block name: each named block of the parameter vector holds the
    problem datum of that name, and the layout refuses values that do not fit it."""
    nlp = idvd.nlp_for(s2_problem)
    layout = nlp.layout
    checks = nlp.placeholder_checks()
    p = nlp.parameters(s2_problem, 33.0, checks)
    assert p.shape == (layout.size,) == (nlp.np,)
    blocks = layout.slices()
    assert sum(s.stop - s.start for s in blocks.values()) == layout.size
    start, dock = s2_problem.start, s2_problem.dock_position
    np.testing.assert_array_equal(p[layout["p0"]], start[:3])
    # the path leaves with the start's ground velocity (5-4): surge along psi0 plus the current
    ground = [
        start[4] * np.cos(start[3]) + s2_problem.current.north,
        start[4] * np.sin(start[3]) + s2_problem.current.east,
        start[5],
    ]
    np.testing.assert_allclose(p[layout["v0"]], ground, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(p[layout["pf"]], dock)
    assert p[layout.index("psi_f")] == s2_problem.arrival_heading_rad
    assert p[layout.index("u_f")] == s2_problem.arrival_surge_m_s
    assert p[layout.index("tf")] == s2_problem.arrival_time_s
    assert p[layout.index("tau_scale")] == 33.0
    assert p[layout.index("jerk_scale")] == pytest.approx(s2_problem.straight_distance_m)
    np.testing.assert_allclose(
        p[layout["limits"]],
        checks.bound_scale * np.append(s2_problem.thrust_limits, s2_problem.limits.yaw_rate_rad_s),
        rtol=1e-15,
    )
    for m, zone in enumerate(s2_problem.no_fly_zones):
        np.testing.assert_array_equal(p[layout.row("zones", m)][:3], zone.center)
        np.testing.assert_array_equal(p[layout.row("nfz_checks", m)], checks.nfz_tau[m])
    np.testing.assert_array_equal(p[layout["bound_checks"]], checks.bound_tau)
    values = {name: p[s] for name, s in blocks.items()}
    np.testing.assert_array_equal(layout.pack(**values), p)
    with pytest.raises(ValueError, match="'pf'"):
        layout.pack(**{**values, "pf": dock[:2]})
    with pytest.raises(ValueError, match="missing"):
        layout.pack(**{k: v for k, v in values.items() if k != "tf"})


# ---------------------------------------------------------------------------------------------
# Helpers on solved problems
# ---------------------------------------------------------------------------------------------
def _assert_boundary_conditions(
    problem: DockingProblem, result: TrajectoryResult, tol: float = BC_TOL
) -> None:
    """X(t0) = X0, X(tf) = final_state, and the thrusts Tu, Tw at both ends: the start thrust
    (smooth departure) and the arrival thrust (4-8) (zero acceleration at arrival)."""
    x0, xf = result.x[0], result.x[-1]
    uf = float(xf[4]) if problem.free_arrival_surge else None
    target = problem.final_state(uf)
    for got, want in ((x0, problem.start), (xf, target)):
        np.testing.assert_allclose(got[:3], want[:3], rtol=0, atol=tol)
        assert abs(wrap_angle(got[3] - want[3])) < tol
        np.testing.assert_allclose(got[4:7], want[4:7], rtol=0, atol=tol)
    np.testing.assert_allclose(result.u[0, :2], problem.start_thrust[:2], rtol=0, atol=tol)
    np.testing.assert_allclose(result.u[-1, :2], problem.final_thrust(uf)[:2], rtol=0, atol=tol)
    assert result.t[0] == 0.0
    if problem.arrival_time_s is not None:
        assert result.t[-1] == pytest.approx(problem.arrival_time_s, abs=1e-9)
    # the sampler agrees with the node arrays
    xs, us = result.sample(result.t)
    np.testing.assert_allclose(xs, result.x, rtol=0, atol=1e-8)
    np.testing.assert_allclose(us, result.u, rtol=0, atol=1e-6)


def _assert_within_limits_at_nodes(problem: DockingProblem, result: TrajectoryResult) -> None:
    lim = problem.thrust_limits
    assert np.all(np.abs(result.u) <= lim * (1.0 + 1e-6))
    assert np.all(np.abs(result.x[:, 6]) <= problem.limits.yaw_rate_rad_s * (1.0 + 1e-6))


# ---------------------------------------------------------------------------------------------
# S1: minimum energy, tf = 120 s, u_f = 0.4 m/s
# ---------------------------------------------------------------------------------------------
def test_s1_solves_with_seven_decision_variables(
    s1_problem: DockingProblem, s1_result: TrajectoryResult, idvd: IdvdGenerator
) -> None:
    assert s1_result.success, s1_result.message
    assert s1_result.n_decision_variables == 7
    assert idvd.n_decision_variables(s1_problem) == 7
    assert s1_result.t.shape == (50,)
    assert s1_result.x.shape == (50, 7) and s1_result.u.shape == (50, 3)
    assert np.all(np.diff(s1_result.t) > 0)


def test_s1_boundary_conditions(s1_problem: DockingProblem, s1_result: TrajectoryResult) -> None:
    _assert_boundary_conditions(s1_problem, s1_result)
    assert s1_result.tf == pytest.approx(120.0, abs=1e-9)


def test_s1_forward_integration_reproduces_the_plan(
    s1_problem: DockingProblem, s1_result: TrajectoryResult
) -> None:
    """Inverse dynamics (5-20)-(5-22) are the inverse of (3-18)-(3-21): integrating the planned
    thrusts from X0 must fly the planned path."""
    pb, res = s1_problem, s1_result

    def rhs(t: float, x: np.ndarray) -> np.ndarray:
        _, u = res.sample(np.array([t]))
        return reduced_dynamics(x, u[0], pb.vehicle, pb.current)

    times = np.linspace(0.0, res.tf, 241)
    sol = solve_ivp(
        rhs, (0.0, res.tf), pb.start, method="DOP853", t_eval=times, rtol=1e-10, atol=1e-10
    )
    assert sol.success
    planned, _ = res.sample(times)
    flown = sol.y.T
    assert np.max(np.linalg.norm(flown[:, :3] - planned[:, :3], axis=1)) < 1e-3
    assert np.max(np.abs(flown[:, 3] - planned[:, 3])) < 1e-4
    assert np.max(np.abs(flown[:, 4:] - planned[:, 4:])) < 1e-4


def test_s1_inverse_dynamics_velocities_match_path_derivatives(
    s1_problem: DockingProblem, s1_result: TrajectoryResult
) -> None:
    """Central differences of the sampled path against the kinematics (3-18) and the dynamics
    (3-19)-(3-21) evaluated on the sampled states and thrusts."""
    pb, res = s1_problem, s1_result
    t = np.linspace(1.0, res.tf - 1.0, 97)
    h = 1e-3
    x, u = res.sample(t)
    xp, _ = res.sample(t + h)
    xm, _ = res.sample(t - h)
    numeric = (xp - xm) / (2 * h)
    model = reduced_dynamics(x.T, u.T, pb.vehicle, pb.current).T
    cx, cy = pb.current.north, pb.current.east
    np.testing.assert_allclose(model[:, 0], x[:, 4] * np.cos(x[:, 3]) + cx, atol=1e-12)
    np.testing.assert_allclose(model[:, 1], x[:, 4] * np.sin(x[:, 3]) + cy, atol=1e-12)
    # position, heading, surge, heave and yaw-rate derivatives
    np.testing.assert_allclose(numeric[:, :3], model[:, :3], rtol=0, atol=1e-6)
    np.testing.assert_allclose(numeric[:, 3], model[:, 3], rtol=0, atol=1e-6)
    np.testing.assert_allclose(numeric[:, 4:], model[:, 4:], rtol=0, atol=1e-5)


def test_s1_penalty_vanishes_and_bounds_hold_at_nodes(
    idvd: IdvdGenerator, s1_problem: DockingProblem, s1_result: TrajectoryResult
) -> None:
    # zero up to the solver's constraint tolerance: k * tol^2 of (5-24)
    tol = idvd.settings.penalty_weight * idvd.settings.sqp_tolerance**2
    assert idvd.penalty(s1_problem, s1_result) <= tol
    _assert_within_limits_at_nodes(s1_problem, s1_result)
    assert np.all(s1_result.x[:, 4] > 0.0)


def test_s1_penalty_detects_a_violation(
    idvd: IdvdGenerator, s1_problem: DockingProblem, s1_result: TrajectoryResult
) -> None:
    """The (5-24) penalty is not trivially zero: the same plan against a 2 N surge bound."""
    limits = dataclasses.replace(s1_problem.limits, surge_thrust_n=2.0)
    tight = dataclasses.replace(s1_problem, limits=limits)
    assert idvd.penalty(tight, s1_result) > 1.0


def test_s1_cost_is_bounded_below_by_the_true_optimum(s1_result: TrajectoryResult) -> None:
    """A feasible IDVD plan cannot beat the optimal J = 0.2060 by more than quadrature error."""
    assert S1_OPTIMUM_J - 1e-3 < s1_result.cost < 0.25


# ---------------------------------------------------------------------------------------------
# S2 (no-fly zones) and S3 (minimum time, free tf and u_f)
# ---------------------------------------------------------------------------------------------
def test_s2_clears_every_no_fly_zone_on_a_dense_sample(
    s2_problem: DockingProblem, s2_result: TrajectoryResult
) -> None:
    assert s2_result.success, s2_result.message
    _assert_boundary_conditions(s2_problem, s2_result)
    _assert_within_limits_at_nodes(s2_problem, s2_result)
    t = np.linspace(0.0, s2_result.tf, 20000)
    x, _ = s2_result.sample(t)
    assert len(s2_problem.no_fly_zones) == 3
    for zone in s2_problem.no_fly_zones:
        clearance = np.linalg.norm(x[:, :3] - zone.center, axis=1) - zone.radius_m
        assert np.min(clearance) >= 0.0, zone


def test_s2_costs_at_least_as_much_as_s1(
    s1_result: TrajectoryResult, s2_result: TrajectoryResult
) -> None:
    """S2 adds constraints to S1: its optimum cannot be cheaper (same generator, same basis)."""
    assert s2_result.cost >= s1_result.cost - 1e-6


def test_s3_minimum_time(
    idvd: IdvdGenerator,
    idvd_settings: IdvdSettings,
    s1_result: TrajectoryResult,
    s3_problem: DockingProblem,
    s3_result: TrajectoryResult,
) -> None:
    res = s3_result
    assert res.success, res.message
    assert res.n_decision_variables == 8
    assert res.t.shape == (idvd_settings.nodes_free_time,)
    assert res.tf < 100.0
    assert res.tf < s1_result.tf
    uf = float(res.x[-1, 4])
    assert idvd_settings.min_surge_m_s <= uf <= idvd_settings.max_arrival_surge_m_s
    assert res.decision["arrival_surge"] == pytest.approx(uf, abs=1e-9)
    _assert_boundary_conditions(s3_problem, res)
    _assert_within_limits_at_nodes(s3_problem, res)
    assert np.all(res.x[:, 4] >= idvd_settings.min_surge_m_s * (1 - 1e-9))
    assert idvd.penalty(s3_problem, res) < 1e-9


# ---------------------------------------------------------------------------------------------
# Receding horizon: warm re-solve from a moved start and dock
# ---------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def moved_problem(s1_problem: DockingProblem, s1_result: TrajectoryResult) -> DockingProblem:
    """10 s along the S1 plan, with the dock estimate moved 1 m north."""
    x, u = s1_result.sample(np.array([10.0]))
    return s1_problem.with_start(x[0], thrust=u[0], arrival_time_s=110.0).with_dock(
        s1_problem.dock_position + np.array([1.0, 0.0, 0.0])
    )


def test_warm_resolve_meets_the_new_boundary_conditions(
    idvd: IdvdGenerator, moved_problem: DockingProblem, s1_result: TrajectoryResult
) -> None:
    warm = idvd.solve(moved_problem, warm_start=s1_result)
    assert warm.success, warm.message
    _assert_boundary_conditions(moved_problem, warm)
    assert warm.tf == pytest.approx(110.0, abs=1e-9)
    assert warm.x[-1, 0] == pytest.approx(151.0, abs=BC_TOL)
    # smooth hand-over: the new plan starts where the old one was at t = 10 s
    old_x, old_u = s1_result.sample(np.array([10.0]))
    np.testing.assert_allclose(warm.x[0], old_x[0], atol=BC_TOL)
    np.testing.assert_allclose(warm.u[0, :2], old_u[0, :2], atol=BC_TOL)


def test_warm_start_is_carried_over_in_the_new_problems_scaling(
    idvd: IdvdGenerator, moved_problem: DockingProblem, s1_result: TrajectoryResult
) -> None:
    """The guess for a replan keeps tau_f / tf and the physical end jerks P''' of the old plan
    (the variables are P''' tau_f^3 / L, with L the start-dock distance)."""
    old = s1_result.decision
    ws = s1_result.warm_start
    tf_new = float(moved_problem.arrival_time_s)
    z = carried_over(ws, moved_problem, idvd.nlp_for(moved_problem), tf_new)
    assert z[0] == pytest.approx(ws.z[0], rel=1e-15)  # same fraction of tf
    tau_f_new = z[0] * tf_new
    scale_new = max(moved_problem.straight_distance_m, 1.0) / tau_f_new**3
    for k, axis in enumerate("xyz"):
        assert z[4 + k] * scale_new == pytest.approx(old[f"jerkf_{axis}"], rel=1e-12)
        assert z[1 + k] * scale_new == pytest.approx(old[f"jerk0_{axis}"], rel=1e-12)


def test_warm_resolve_needs_no_more_iterations_than_cold(
    idvd: IdvdGenerator, moved_problem: DockingProblem, s1_result: TrajectoryResult
) -> None:
    warm = idvd.solve(moved_problem, warm_start=s1_result)
    cold = idvd.solve(moved_problem)
    assert warm.success and cold.success
    assert warm.cost == pytest.approx(cold.cost, rel=1e-3)
    assert warm.iterations <= cold.iterations, (warm.iterations, cold.iterations)


# ---------------------------------------------------------------------------------------------
# Variants: (5-2) cubic-trig basis, penalty handling (5-24)
# ---------------------------------------------------------------------------------------------
def test_cubic_trig_variant_solves_s1(
    idvd_cubic: IdvdGenerator, s1_problem: DockingProblem, s1_result: TrajectoryResult
) -> None:
    res = idvd_cubic.solve(s1_problem)
    assert res.success, res.message
    assert res.n_decision_variables == 1
    _assert_boundary_conditions(s1_problem, res)
    _assert_within_limits_at_nodes(s1_problem, res)
    # (5-2) is the subspace of (5-25) whose end jerks are those of the cubic: the quintic-trig
    # optimum can only be better
    assert s1_result.cost <= res.cost + 1e-9
    assert res.cost > S1_OPTIMUM_J - 1e-3


def test_cubic_trig_with_free_surge_has_two_decision_variables(
    idvd_cubic: IdvdGenerator, s3_problem: DockingProblem
) -> None:
    assert idvd_cubic.n_decision_variables(s3_problem) == 2


def test_penalty_mode_matches_constraint_mode_on_s1(
    idvd_settings: IdvdSettings, s1_problem: DockingProblem, s1_result: TrajectoryResult
) -> None:
    gen = IdvdGenerator(dataclasses.replace(idvd_settings, constraint_handling="penalty"))
    res = gen.solve(s1_problem)
    assert res.success, res.message
    _assert_boundary_conditions(s1_problem, res)
    assert res.cost == pytest.approx(s1_result.cost, abs=1e-3)
    assert gen.penalty(s1_problem, res) < 1e-6


# ---------------------------------------------------------------------------------------------
# Solvers: sqpmethod (default) against IPOPT, the fallback, a structure that survives replanning
# ---------------------------------------------------------------------------------------------
def test_ipopt_reaches_the_sqp_optimum_on_s2(
    idvd_settings: IdvdSettings, s2_problem: DockingProblem, s2_result: TrajectoryResult
) -> None:
    """Two unrelated NLP solvers on the same NLP land on the same optimum."""
    assert "(sqp)" in s2_result.message
    gen = IdvdGenerator(dataclasses.replace(idvd_settings, solver="ipopt", fallback_solver=None))
    res = gen.solve(s2_problem)
    assert res.success, res.message
    assert "(ipopt)" in res.message
    assert res.cost == pytest.approx(s2_result.cost, rel=1e-6)


@pytest.mark.parametrize("scenario", ["s1_problem", "s2_problem"])
def test_ipopt_on_shared_derivatives_equals_ipopt_deriving_its_own(
    idvd_settings: IdvdSettings, scenario: str, request: pytest.FixtureRequest
) -> None:
    """IPOPT's cold and warm solvers share one set of derivative functions (made with IPOPT's
    own factory calls); solved with them, cold and warm plans are those of solvers that derive
    their own, to the bit."""
    problem = request.getfixturevalue(scenario)
    settings = dataclasses.replace(idvd_settings, solver="ipopt", fallback_solver=None)
    shared, own = IdvdGenerator(settings), IdvdGenerator(settings)
    nlp = own.nlp_for(problem)
    for warm in (False, True):
        nlp._solvers[("ipopt", warm)] = ca.nlpsol(
            "reference", "ipopt", nlp._nlp, nlp.ipopt_options(warm)
        )
    cold = [gen.solve(problem) for gen in (shared, own)]
    warm = [gen.solve(problem, warm_start=res) for gen, res in zip((shared, own), cold)]
    for a, b in (cold, warm):
        assert "(ipopt)" in a.message and a.success
        assert (a.cost, a.iterations) == (b.cost, b.iterations)
        for name in ("z", "lam_g", "lam_x"):
            assert np.array_equal(getattr(a.warm_start, name), getattr(b.warm_start, name))


def test_failed_sqp_falls_back_to_ipopt(
    idvd_settings: IdvdSettings, s1_problem: DockingProblem
) -> None:
    """One SQP iteration cannot converge from either guess; IPOPT takes over from the first
    start (one pass, so the message is that solve's)."""
    gen = IdvdGenerator(dataclasses.replace(idvd_settings, sqp_max_iterations=1, check_passes=0))
    res = gen.solve(s1_problem)
    assert res.status == "Solve_Succeeded", res.message
    assert (
        "(ipopt; sqp returned Maximum_Iterations_Exceeded, sqp from the second guess returned "
        "Maximum_Iterations_Exceeded)" in res.message
    )
    alone = IdvdGenerator(
        dataclasses.replace(
            idvd_settings, sqp_max_iterations=1, check_passes=0, fallback_solver=None
        )
    ).solve(s1_problem)
    assert not alone.success and "Maximum_Iterations_Exceeded" in alone.message


def test_failed_cold_sqp_tries_the_second_guess_first(
    idvd_settings: IdvdSettings, s1_problem: DockingProblem
) -> None:
    """From tau_f = tf and no jerk the S1 SQP needs more than 4 iterations, from the default
    guess 3: with the default as the second guess a cold solve converges there, to the default
    solve's optimum, without IPOPT; without a second guess IPOPT takes over."""
    first = dict(guess_tau_f_fraction=1.0, guess_end_jerk=0.0, sqp_max_iterations=4, check_passes=0)
    second = dict(
        retry_guess_tau_f_fraction=idvd_settings.guess_tau_f_fraction,
        retry_guess_end_jerk=idvd_settings.guess_end_jerk,
    )
    reference = IdvdGenerator(dataclasses.replace(idvd_settings, check_passes=0)).solve(s1_problem)
    gen = IdvdGenerator(dataclasses.replace(idvd_settings, **first, **second))
    res = gen.solve(s1_problem)
    assert res.success
    assert "sqp from the second guess; sqp returned Maximum_Iterations_Exceeded" in res.message
    assert res.cost == pytest.approx(reference.cost, rel=1e-9)
    # a warm start never retries: it fails or converges from the previous solution
    assert "second guess" not in gen.solve(s1_problem, warm_start=res).message
    without = IdvdGenerator(
        dataclasses.replace(idvd_settings, **first, retry_guess_tau_f_fraction=None)
    ).solve(s1_problem)
    assert "ipopt; sqp returned Maximum_Iterations_Exceeded" in without.message
    assert "second guess" not in without.message


def test_prepare_builds_the_fallback_solvers_before_the_first_solve(
    idvd_settings: IdvdSettings, s1_problem: DockingProblem
) -> None:
    """nlp_for builds the configured solver only; prepare (what an online planner calls at
    configure) also builds the fallback for cold and warm starts, so a failed SQP does not wait
    for IPOPT's build, and the solve then builds nothing."""
    gen = IdvdGenerator(idvd_settings)
    nlp = gen.nlp_for(s1_problem)
    assert (idvd_settings.solver, idvd_settings.fallback_solver) == ("sqp", "ipopt")
    assert nlp.has_solver("sqp", warm=False)
    assert not nlp.has_solver("ipopt", warm=False) and not nlp.has_solver("ipopt", warm=True)
    gen.prepare(s1_problem)
    assert gen.nlp_for(s1_problem) is nlp
    assert nlp.has_solver("ipopt", warm=False) and nlp.has_solver("ipopt", warm=True)
    none = IdvdGenerator(dataclasses.replace(idvd_settings, fallback_solver=None))
    none.prepare(s1_problem)
    assert not none.nlp_for(s1_problem).has_solver("ipopt", warm=False)


def test_replanning_reuses_the_nlp_of_a_problem_with_zones(
    idvd: IdvdGenerator, s2_problem: DockingProblem, s2_result: TrajectoryResult
) -> None:
    """A new start and dock (the receding horizon) must not rebuild the NLP: the zone check
    points are parameters, not a count that depends on the geometry."""
    nlp = idvd.nlp_for(s2_problem)
    x, u = s2_result.sample(np.array([30.0]))
    moved = s2_problem.with_start(x[0], u[0], arrival_time_s=90.0).with_dock(
        s2_problem.dock_position + np.array([-3.0, 2.0, 0.5])
    )
    assert idvd.nlp_for(moved) is nlp
    res = idvd.solve(moved, warm_start=s2_result)
    assert res.success, res.message
    ev = evaluate(moved, res)
    assert ev.min_nfz_clearance_m >= 0.0
    assert ev.terminal_error.position_m < 0.05


def test_start_thrust_beyond_the_bound_fails_with_a_reason(
    idvd: IdvdGenerator, s1_problem: DockingProblem
) -> None:
    """U0 is data (a last command can be saturated at the actuators' larger limit); a start the
    bounds cannot be met from is a clean failure naming both solvers, never an exception."""
    over = s1_problem.with_start(s1_problem.start, np.array([25.0, 0.0, 0.0]))
    res = idvd.solve(over)
    assert not res.success
    assert "sqp returned" in res.message and "ipopt returned" in res.message, res.message
