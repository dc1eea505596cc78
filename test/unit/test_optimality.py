"""Post-optimality checks (core/optimality.py) on constructed data with known answers: constant
and perturbed costates, arcs split at active path constraints, the Hamiltonian of a known state,
and the control laws (3-41) and (3-48)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from auv_dock_guidance.core.config import Objective, load_scenario
from auv_dock_guidance.core.model import reduced_dynamics
from auv_dock_guidance.core.optimality import (
    check_control_law,
    check_hamiltonian,
    check_spatial_costates,
    control_law_thrust,
    hamiltonian,
    post_optimality,
    running_cost,
)
from auv_dock_guidance.core.problem import DockingProblem

RNG = np.random.default_rng(11)


@pytest.fixture(scope="module")
def s1() -> DockingProblem:
    return DockingProblem.from_scenario(load_scenario("s1"))


def _costates(n: int = 40) -> np.ndarray:
    lam = RNG.normal(size=(n, 7)) * 1e-3
    lam[:, :3] = np.array([-0.0098, 0.0009, -0.0012])
    return lam


def test_constant_spatial_costates_pass_and_a_drift_fails() -> None:
    lam = _costates()
    assert check_spatial_costates(lam, 1e-9).deviation < 1e-12
    drifted = lam.copy()
    drifted[:, 0] += np.linspace(0, 1e-4, lam.shape[0])
    check = check_spatial_costates(drifted, 1e-3)
    assert check.deviation == pytest.approx(5e-5 / 0.0098, rel=0.05)
    assert not check.passed
    assert check_spatial_costates(drifted, 1e-2).passed


def test_costate_jumps_at_active_path_constraints_are_allowed() -> None:
    """(3-43): lambda_xyz may jump where a no-fly constraint is active; each arc is checked."""
    lam = _costates()
    lam[20:, 1] += 5e-4  # jump at the active point 20
    active = np.zeros(lam.shape[0], bool)
    active[20] = True
    assert check_spatial_costates(lam, 1e-9, active).deviation < 1e-12
    assert check_spatial_costates(lam, 1e-9).deviation > 1e-2


def test_hamiltonian_matches_its_definition(s1: DockingProblem) -> None:
    """H = L + lambda^T f (4-10) at random states, against a hand-written (4-10)."""
    n = 5
    x = np.column_stack(
        [
            RNG.normal(size=(n, 3)) * 10,
            RNG.uniform(-1, 1, n),
            RNG.uniform(0.2, 1.0, n),
            RNG.uniform(-0.2, 0.2, n),
            RNG.uniform(-0.1, 0.1, n),
        ]
    )
    u = RNG.normal(size=(n, 3)) * 5
    lam = RNG.normal(size=(n, 7))
    tf = 120.0
    v = s1.vehicle
    c = s1.current
    psi, su, sw, sr = x[:, 3], x[:, 4], x[:, 5], x[:, 6]
    expected = (
        np.sum(u**2, axis=1) / (tf * 20.0**2)
        + lam[:, 0] * (su * np.cos(psi) + c.north)
        + lam[:, 1] * (su * np.sin(psi) + c.east)
        + lam[:, 2] * sw
        + lam[:, 3] * sr
        + lam[:, 4] / v.mass_surge_kg * (v.x_u * su + v.x_uu * np.abs(su) * su + u[:, 0])
        + lam[:, 5] / v.mass_heave_kg * (v.z_w * sw + v.z_ww * np.abs(sw) * sw + u[:, 1])
        + lam[:, 6] / v.inertia_yaw_kg_m2 * (v.n_r * sr + v.n_rr * np.abs(sr) * sr + u[:, 2])
    )
    np.testing.assert_allclose(hamiltonian(s1, x, u, lam, tf), expected, rtol=1e-12)
    np.testing.assert_allclose(running_cost(s1, u.T, tf), np.sum(u**2, axis=1) / (tf * 400.0))


def test_hamiltonian_check_fixed_and_free_time() -> None:
    h = np.full(30, -6.4e-3)
    running = np.full(30, 2e-4)
    assert check_hamiltonian(h, running, None, 1e-9).passed  # (3-50)
    wiggle = h + 1e-5 * np.sin(np.arange(30))
    assert check_hamiltonian(wiggle, running, None, 1e-3).deviation == pytest.approx(
        np.max(np.abs(wiggle - wiggle.mean())) / abs(wiggle.mean())
    )
    assert not check_hamiltonian(h, running, 0.0, 1e-3).passed  # (3-51): H = 0
    assert check_hamiltonian(np.zeros(30), np.ones(30), 0.0, 1e-9).passed


def test_control_law_3_41_recovers_the_thrust_from_the_costates(s1: DockingProblem) -> None:
    """Costates built from thrusts by inverting (3-41) pass; thrusts at a bound are skipped."""
    tf, n = 120.0, 25
    thrust = RNG.uniform(-15, 15, size=(n, 3))
    thrust[3, 0] = 20.0  # at the bound: excluded
    inertia = np.array(
        [s1.vehicle.mass_surge_kg, s1.vehicle.mass_heave_kg, s1.vehicle.inertia_yaw_kg_m2]
    )
    lam = np.zeros((n, 7))
    lam[:, 4:7] = -2.0 * inertia * thrust / (tf * 20.0**2)
    lam[3, 4] = 0.0  # wrong, but the bound is active
    np.testing.assert_allclose(
        control_law_thrust(s1, lam, tf)[np.arange(n) != 3], thrust[np.arange(n) != 3], rtol=1e-12
    )
    check = check_control_law(s1, thrust, lam, tf, 1e-9)
    assert check.passed and check.points == 3 * n - 1
    lam[5, 5] *= 1.1
    assert not check_control_law(s1, thrust, lam, tf, 1e-3).passed


def test_10_state_law_on_singular_arcs_only_not_at_a_lone_switching_node() -> None:
    """10-state: the law (3-41)/(4-19) is checked on singular arcs (small |v| at 3 or more
    consecutive points); a lone small-rate node between two bang arcs of (4-20) is a switch from
    +v_max to -v_max and is skipped, an error on a singular arc fails."""
    problem = DockingProblem.from_scenario(load_scenario("s4"))
    tf, n = 120.0, 20
    thrust = RNG.uniform(-15, 15, size=(n, 3))
    inertia = np.array(
        [
            problem.vehicle.mass_surge_kg,
            problem.vehicle.mass_heave_kg,
            problem.vehicle.inertia_yaw_kg_m2,
        ]
    )
    lam = np.zeros((n, 10))
    lam[:, 4:7] = -2.0 * inertia * thrust / (tf * problem.limits.surge_thrust_n**2)
    vmax = problem.thrust_rate_limits
    rates = np.zeros((n, 3))
    rates[:8] = vmax  # bang arc, a switching node at 8, bang arc 9..11
    rates[8] = 0.01 * vmax
    rates[9:12] = -vmax  # singular arc 12..19
    lam[8, 4:7] *= 3.0  # the switching node's costate is off the law
    check = check_control_law(problem, thrust, lam, tf, 1e-9, rates)
    assert check.passed and check.points == 3 * 8
    lam[15, 6] *= 1.1  # on the singular arc
    assert not check_control_law(problem, thrust, lam, tf, 1e-3, rates).passed


def test_bang_bang_law_3_48_for_minimum_time(s1: DockingProblem) -> None:
    problem = dataclasses.replace(s1, objective=Objective(0.0, 1.0), arrival_time_s=None)
    lam = np.zeros((10, 7))
    lam[:, 4:7] = RNG.choice([-1.0, 1.0], size=(10, 3))
    thrust = -problem.thrust_limits * np.sign(lam[:, 4:7])
    assert check_control_law(problem, thrust, lam, 90.0, 1e-9).passed
    thrust[2, 1] *= -1
    assert check_control_law(problem, thrust, lam, 90.0, 1e-3).deviation == pytest.approx(2.0)


def test_post_optimality_free_time_target_is_w_e_j_over_tf(s1: DockingProblem) -> None:
    """Generalised (3-51) for w_E J + w_T tf with free tf: H = w_E J / tf (0 for minimum time)."""
    problem = dataclasses.replace(s1, objective=Objective(1.0, 0.1), arrival_time_s=None)
    n = 12
    x = np.tile(problem.start, (n, 1))
    u = np.tile(problem.start_thrust, (n, 1))
    lam = np.zeros((n, 7))
    report = post_optimality(
        problem,
        np.linspace(0, 100, n),
        x,
        u,
        lam,
        100.0,
        0.21,
        {"spatial_costates": 1.0, "hamiltonian": 1.0, "control_law": 1.0},
    )
    assert report.hamiltonian_target == pytest.approx(0.21 / 100.0)
    f = reduced_dynamics(x.T, u.T, problem.vehicle, problem.current)
    assert f.shape == (7, n)
    np.testing.assert_allclose(report.hamiltonian, running_cost(problem, u.T, 100.0))
    assert set(report.as_dict()) == {"spatial_costates", "hamiltonian", "control_law"}
