"""Nodes, quadrature weights, differentiation and interpolation matrices of the pseudospectral
methods against independent truths: numpy's Legendre/Chebyshev polynomials, exact integrals and
derivatives of random polynomials, and the thesis's closed forms (4-27), (4-29), (4-35), (4-36)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import chebyshev as C
from numpy.polynomial import legendre as L
from numpy.polynomial import polynomial as P

from auv_dock_guidance.core.pseudospectral import nodes
from auv_dock_guidance.core.pseudospectral.grid import Grid
from auv_dock_guidance.core.pseudospectral.mesh import IntervalError, MeshSettings, refine

ORDERS = (3, 4, 7, 15, 25, 50, 80)
RNG = np.random.default_rng(3)


def _exact_integral(coef: np.ndarray) -> float:
    antider = P.polyint(coef)
    return float(P.polyval(1.0, antider) - P.polyval(-1.0, antider))


def _random_poly(degree: int) -> np.ndarray:
    """Random coefficients in the Legendre basis (well conditioned at high degree)."""
    return RNG.normal(size=degree + 1)


def _leg_integral(coef: np.ndarray) -> float:
    antider = L.legint(coef)
    return float(L.legval(1.0, antider) - L.legval(-1.0, antider))


# ---------------------------------------------------------------------------------------------
# nodes
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("n", ORDERS)
def test_lgl_nodes_are_ends_and_roots_of_legendre_derivative(n: int) -> None:
    t, _ = nodes.lgl(n)
    assert t.size == n + 1 and t[0] == -1.0 and t[-1] == 1.0
    assert np.all(np.diff(t) > 0)
    deriv = L.legder(np.eye(n + 1)[n])
    np.testing.assert_allclose(
        L.legval(t[1:-1], deriv), 0.0, atol=1e-10 * np.max(np.abs(L.legval(t, deriv)))
    )


@pytest.mark.parametrize("n", ORDERS)
def test_lgr_nodes_are_roots_of_p_n_minus_1_plus_p_n(n: int) -> None:
    t, _ = nodes.lgr(n)
    assert t.size == n and t[0] == -1.0 and t[-1] < 1.0
    coef = np.zeros(n + 1)
    coef[n - 1] = coef[n] = 1.0  # (4-43): g = (1 + t)(P_N - P_{N-1}) has the same free roots
    np.testing.assert_allclose(L.legval(t, coef), 0.0, atol=1e-11 * n)


@pytest.mark.parametrize("n", ORDERS)
def test_cgl_nodes_are_chebyshev_extrema(n: int) -> None:
    t, _ = nodes.cgl(n)
    np.testing.assert_allclose(t, -np.cos(np.pi * np.arange(n + 1) / n), atol=1e-15)
    deriv = C.chebder(np.eye(n + 1)[n])
    np.testing.assert_allclose(C.chebval(t[1:-1], deriv), 0.0, atol=1e-9 * n * n)


# ---------------------------------------------------------------------------------------------
# quadrature: exact up to the stated degree, not one beyond it
# ---------------------------------------------------------------------------------------------
RULES = {
    "lgl": (nodes.lgl, lambda n: 2 * n - 1, lambda n: n + 1),
    "lgr": (nodes.lgr, lambda n: 2 * n - 2, lambda n: n),
    "cgl": (nodes.cgl, lambda n: n, lambda n: n + 1),
}


@pytest.mark.parametrize("rule", sorted(RULES))
@pytest.mark.parametrize("n", ORDERS)
def test_quadrature_is_exact_up_to_its_degree(rule: str, n: int) -> None:
    make, degree, _ = RULES[rule]
    t, w = make(n)
    for d in range(min(degree(n), 12) + 1):  # monomials (exact integrals 2/(d+1) or 0)
        coef = np.zeros(d + 1)
        coef[d] = 1.0
        assert np.dot(w, P.polyval(t, coef)) == pytest.approx(_exact_integral(coef), abs=1e-13)
    coef = _random_poly(degree(n))
    assert np.dot(w, L.legval(t, coef)) == pytest.approx(_leg_integral(coef), abs=1e-12)


@pytest.mark.parametrize("rule", sorted(RULES))
@pytest.mark.parametrize("n", (3, 4, 7, 8))
def test_quadrature_degree_is_sharp(rule: str, n: int) -> None:
    """Some polynomial of degree + 1 (for CGL, + 2 when n is even: symmetry) is integrated wrong."""
    make, degree, _ = RULES[rule]
    t, w = make(n)
    d = degree(n) + (2 if rule == "cgl" and n % 2 == 0 else 1)
    coef = np.zeros(d + 1)
    coef[d] = 1.0
    assert abs(np.dot(w, P.polyval(t, coef)) - _exact_integral(coef)) > 1e-6


@pytest.mark.parametrize("n", ORDERS)
def test_lgl_weights_match_4_29(n: int) -> None:
    t, w = nodes.lgl(n)
    expected = 2.0 / (n * (n + 1) * L.legval(t, np.eye(n + 1)[n]) ** 2)
    np.testing.assert_allclose(w, expected, rtol=1e-12)


@pytest.mark.parametrize("n", (4, 6, 10, 50))
def test_clenshaw_curtis_weights_match_4_36(n: int) -> None:
    """(4-36)/(4-37) for even n, with theta_k = pi k / n in the cosine."""
    _, w = nodes.cgl(n)
    theta = np.pi * np.arange(n + 1) / n
    d = np.where((np.arange(n + 1) == 0) | (np.arange(n + 1) == n), 1.0, 2.0)
    total = np.ones(n + 1)
    for j in range(1, n // 2 + 1):
        b = 1.0 if j == n // 2 else 2.0
        total -= b / (4 * j * j - 1) * np.cos(2 * j * theta)
    np.testing.assert_allclose(w, d / n * total, rtol=1e-12, atol=1e-15)


# ---------------------------------------------------------------------------------------------
# differentiation and interpolation
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("rule", ["lgl", "cgl"])
@pytest.mark.parametrize("n", ORDERS)
def test_differentiation_exact_on_polynomials_of_degree_n(rule: str, n: int) -> None:
    t, _ = RULES[rule][0](n)
    d = nodes.differentiation_matrix(t)
    coef = _random_poly(n)
    exact = L.legval(t, L.legder(coef))
    np.testing.assert_allclose(
        d @ L.legval(t, coef), exact, rtol=0, atol=1e-12 * n * n * np.max(np.abs(exact))
    )


@pytest.mark.parametrize("n", ORDERS)
def test_radau_differentiation_4_42_exact_at_collocation_points(n: int) -> None:
    """The N x (N + 1) Radau matrix (support: N LGR points and +1) differentiates degree-N
    polynomials exactly at the N collocation points."""
    t, _ = nodes.lgr(n)
    support = np.append(t, 1.0)
    d = nodes.differentiation_matrix(support)[:n]
    coef = _random_poly(n)
    exact = L.legval(t, L.legder(coef))
    np.testing.assert_allclose(
        d @ L.legval(support, coef), exact, rtol=0, atol=1e-12 * n * n * np.max(np.abs(exact))
    )


@pytest.mark.parametrize("n", (4, 9, 15, 30))
def test_lgl_differentiation_matches_4_27(n: int) -> None:
    t, _ = nodes.lgl(n)
    ln = L.legval(t, np.eye(n + 1)[n])
    expected = np.zeros((n + 1, n + 1))
    for k in range(n + 1):
        for i in range(n + 1):
            if k != i:
                expected[k, i] = ln[k] / ln[i] / (t[k] - t[i])
    expected[0, 0] = -n * (n + 1) / 4.0
    expected[n, n] = n * (n + 1) / 4.0
    np.testing.assert_allclose(nodes.differentiation_matrix(t), expected, atol=1e-10 * n * n)


@pytest.mark.parametrize("n", (4, 9, 16))
def test_cgl_differentiation_matches_4_35(n: int) -> None:
    """(4-35) with the thesis's ordering t_i = -cos(pi i / n): the sign of the classical
    Chebyshev matrix (t_i = +cos) flips, so D = -D_classical(reversed)."""
    t, _ = nodes.cgl(n)
    x = np.cos(np.pi * np.arange(n + 1) / n)  # classical ordering, 1 ... -1
    c = np.ones(n + 1)
    c[0] = c[-1] = 2.0
    dc = np.zeros((n + 1, n + 1))
    for k in range(n + 1):
        for i in range(n + 1):
            if k != i:
                dc[k, i] = c[k] / c[i] * (-1) ** (k + i) / (x[k] - x[i])
    for k in range(1, n):
        dc[k, k] = -x[k] / (2 * (1 - x[k] ** 2))
    dc[0, 0] = (2 * n * n + 1) / 6.0
    dc[n, n] = -(2 * n * n + 1) / 6.0
    # t = -x reverses nothing in index order: t_i = -x_i, so d/dt = -d/dx
    np.testing.assert_allclose(nodes.differentiation_matrix(t), -dc, atol=1e-10 * n * n)


@pytest.mark.parametrize("rule", sorted(RULES))
def test_interpolation_matrix_reproduces_polynomials(rule: str) -> None:
    make, _, npts = RULES[rule]
    t, _ = make(12)
    coef = _random_poly(npts(12) - 1)
    at = np.concatenate([np.linspace(-1, 1, 41), t[:3]])
    e = nodes.interpolation_matrix(t, at)
    np.testing.assert_allclose(e @ L.legval(t, coef), L.legval(at, coef), atol=1e-11)


def test_interpolation_at_and_near_support_points_and_the_caches_stay_private() -> None:
    """A point within 1e-14 of a support point takes its value (the row is a unit row), one just
    beyond is interpolated; the weights and LGR points computed once per point set are not
    changed by what a caller does with its arrays."""
    t, _ = nodes.lgr(6)
    at = np.array([t[2], t[2] + 5e-15, t[2] + 1e-12])
    e = nodes.interpolation_matrix(t, at)
    np.testing.assert_array_equal(e[0], np.eye(6)[2])
    np.testing.assert_array_equal(e[1], np.eye(6)[2])
    assert not np.array_equal(e[2], np.eye(6)[2]) and np.isclose(e[2, 2], 1.0, atol=1e-9)
    t[:] = 0.0  # the caller's copy
    again, _ = nodes.lgr(6)
    assert np.all(np.diff(again) > 0) and again[0] == -1.0
    np.testing.assert_array_equal(nodes.interpolation_matrix(again, at), e)


def test_radau_grid_layout_shares_interval_ends() -> None:
    """Continuity (4-45): interval k's end point is interval k+1's first point (one variable)."""
    grid = Grid.radau(np.array([0.0, 0.3, 1.0]), (4, 6))
    assert grid.n_state == 4 + 6 + 1 and grid.n_colloc == 10
    np.testing.assert_allclose(grid.s_state[[0, 4, -1]], [0.0, 0.3, 1.0])
    assert grid.quadrature.sum() == pytest.approx(1.0, abs=1e-14)
    # dX/ds exact on a polynomial of degree 4 across both intervals
    s = grid.s_state
    np.testing.assert_allclose(grid.differentiation @ s**4, 4 * grid.s_colloc**3, atol=1e-11)
    e = grid.state_interpolation(np.linspace(0, 1, 23))
    np.testing.assert_allclose(e @ s**3, np.linspace(0, 1, 23) ** 3, atol=1e-12)


@pytest.mark.parametrize("keep", [True, False])
def test_hp_split_keeps_the_points_the_degree_rule_asked_for(keep: bool) -> None:
    """(4-50) would raise a degree-12 interval with e_max = 20 eps_d to 12 + 2 + 1 = 15 > N_max:
    it is split (4-51) into degree-N_min subintervals, at least ceil(15 / 4) = 4 of them when
    ``keep_points_on_split`` (Patterson, Hager & Rao 2015), the 2 of (4-51) alone otherwise; the
    interval that meets eps_d is kept."""
    grid = Grid.radau(np.array([0.0, 0.5, 1.0]), (12, 6))
    eps = 1e-6
    errors = [
        IntervalError(20 * eps, 20 * eps, 0.0, 0, 1.0),
        IntervalError(eps / 2, eps / 2, 0.0, 0, 1.0),
    ]
    x = np.tile(np.sin(3.0 * grid.s_state), (2, 1))
    settings = MeshSettings(eps, 10, 4, 12, 1, 1, 2.0, 8, keep)
    new = refine(grid, errors, x, settings)
    assert new is not None
    n_sub = len(new.segments) - 1
    assert n_sub == (4 if keep else 2)
    assert new.degrees == (4,) * n_sub + (6,)
    np.testing.assert_allclose(new.breakpoints[[0, n_sub, -1]], [0.0, 0.5, 1.0])
    assert refine(grid, [errors[1], errors[1]], x, settings) is None
