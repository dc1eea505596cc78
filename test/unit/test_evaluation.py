"""Tests of auv_dock_guidance.core.evaluation: its figures against the generator's own numbers and
the definitions of (4-9) and ES, and a corrupted plan that it must reject."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from auv_dock_guidance.core.evaluation import Evaluation, evaluate
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.result import TrajectoryResult


@pytest.fixture(scope="module")
def s1_evaluation(s1_problem: DockingProblem, s1_result: TrajectoryResult) -> Evaluation:
    assert s1_result.success, s1_result.message
    return evaluate(s1_problem, s1_result)


def test_energy_index_agrees_with_the_generator_cost(
    s1_evaluation: Evaluation, s1_result: TrajectoryResult
) -> None:
    """Simpson on a dense grid vs the generator's Gauss-Legendre quadrature of (4-9)."""
    assert s1_evaluation.energy_index == pytest.approx(s1_result.cost, rel=1e-5)
    assert s1_evaluation.objective == pytest.approx(s1_evaluation.energy_index, rel=1e-15)


def test_energy_index_by_independent_quadrature(
    s1_problem: DockingProblem, s1_evaluation: Evaluation, s1_result: TrajectoryResult
) -> None:
    """(4-9) J = 1/(tf Tmax^2) * integral(Tu^2 + Tw^2 + Tr^2) dt by composite Gauss-Legendre."""
    edges = np.linspace(0.0, s1_result.tf, 121)
    gx, gw = np.polynomial.legendre.leggauss(8)
    mid, half = 0.5 * (edges[1:] + edges[:-1]), 0.5 * np.diff(edges)
    t = (mid[:, None] + half[:, None] * gx[None, :]).ravel()
    w = (half[:, None] * gw[None, :]).ravel()
    _, u = s1_result.sample(t)
    j = float(np.sum(w * np.sum(u**2, axis=1))) / (s1_result.tf * 20.0**2)
    assert s1_evaluation.energy_index == pytest.approx(j, rel=1e-6)


def test_energy_saving_definition(s1_evaluation: Evaluation) -> None:
    assert s1_evaluation.es_percent == pytest.approx(
        100.0 * (1.0 - np.sqrt(s1_evaluation.energy_index)), rel=1e-12
    )
    # S1 optimum ES = 54.61 % (thesis Table 4.1): IDVD cannot save more
    assert 50.0 < s1_evaluation.es_percent < 54.61 + 0.05


def test_s1_reintegration_reaches_the_dock(s1_evaluation: Evaluation) -> None:
    err = s1_evaluation.terminal_error
    assert err.position_m < 0.05
    assert err.heading_rad < np.radians(0.5)
    assert s1_evaluation.reintegration_max_deviation_m < 0.05
    assert s1_evaluation.boundary_error.position_m < 1e-6
    assert s1_evaluation.start_error.position_m < 1e-9


def test_s1_has_no_constraint_violations(s1_evaluation: Evaluation) -> None:
    assert set(s1_evaluation.max_violation) >= {"thrust_n", "yaw_rate_deg_s", "nfz_m"}
    for name, value in s1_evaluation.max_violation.items():
        assert value == pytest.approx(0.0, abs=1e-6), name
    assert s1_evaluation.min_nfz_clearance_m == np.inf


def test_corrupted_controls_are_caught(
    s1_problem: DockingProblem, s1_result: TrajectoryResult
) -> None:
    """10 % more surge thrust than planned: the re-integration must miss the dock by metres."""
    bad = dataclasses.replace(s1_result, sample=None, u=s1_result.u * 1.1)
    ev = evaluate(s1_problem, bad)
    assert ev.terminal_error.position_m > 1.0
    assert ev.reintegration_max_deviation_m > 1.0
    # the planned states themselves are untouched, so the boundary error stays small
    assert ev.boundary_error.position_m < 1e-6


def test_thrust_violation_is_measured(
    s1_problem: DockingProblem, s1_result: TrajectoryResult
) -> None:
    """Against a 5 N surge bound the plan (peak Tu above 9 N) must show the excess."""
    peak = float(np.max(np.abs(s1_result.sample(np.linspace(0.0, s1_result.tf, 4001))[1][:, 0])))
    limits = dataclasses.replace(s1_problem.limits, surge_thrust_n=5.0)
    ev = evaluate(dataclasses.replace(s1_problem, limits=limits), s1_result)
    assert ev.max_violation["thrust_n"] == pytest.approx(peak - 5.0, abs=1e-3)


def test_s2_clearance_is_non_negative(
    s2_problem: DockingProblem, s2_result: TrajectoryResult
) -> None:
    ev = evaluate(s2_problem, s2_result)
    assert ev.min_nfz_clearance_m >= 0.0
    assert ev.max_violation["nfz_m"] == 0.0
    # independent distance computation on the evaluation's default grid
    x, _ = s2_result.sample(np.linspace(0.0, s2_result.tf, 4001))
    dist = min(
        float(np.min(np.linalg.norm(x[:, :3] - z.center, axis=1) - z.radius_m))
        for z in s2_problem.no_fly_zones
    )
    assert ev.min_nfz_clearance_m == pytest.approx(dist, abs=1e-12)


@pytest.mark.parametrize("scenario", ["s2", "s3"])
def test_s2_s3_bounds_hold_between_nodes(request: pytest.FixtureRequest, scenario: str) -> None:
    """The NLP checks bounds at the nodes; the plan must still meet them on the dense grid."""
    problem = request.getfixturevalue(f"{scenario}_problem")
    result = request.getfixturevalue(f"{scenario}_result")
    assert result.success, result.message
    ev = evaluate(problem, result)
    for name, value in ev.max_violation.items():
        assert value == pytest.approx(0.0, abs=1e-6), name
    assert ev.terminal_error.position_m < 0.05
    assert ev.terminal_error.heading_rad < np.radians(0.5)
