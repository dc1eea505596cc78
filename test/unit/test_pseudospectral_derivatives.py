"""IPOPT's derivatives of the pseudospectral NLPs (core/pseudospectral/derivatives.py): the lifted
chain rule through the differentiation and interpolation matrices gives CasADi's own Jacobian of
g and Hessian of the Lagrangian, with the same sparsity, on every NLP structure the methods build
(global and hp grids, 7 and 10 states, no-fly zones, free time, a moving station)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.pseudospectral import PseudospectralGenerator, PseudospectralSettings
from auv_dock_guidance.core.pseudospectral.grid import Grid
from auv_dock_guidance.core.pseudospectral.transcription import PsNlp


def _nlp(method: str, scenario: str) -> tuple[PsNlp, DockingProblem]:
    problem = DockingProblem.from_scenario(load_scenario(scenario))
    gen = PseudospectralGenerator(method, PseudospectralSettings.load(), nodes=12)
    grid = gen.initial_grid(problem)
    if gen.hp:  # intervals of several degrees, as a refined mesh has
        grid = Grid.radau(np.array([0.0, 0.2, 0.5, 0.6, 1.0]), (4, 7, 5, 9))
    structure = gen._structure(problem)
    return PsNlp(grid, structure, gen.settings.ipopt_options(gen.hp)), problem


@pytest.mark.parametrize(
    ("method", "scenario"),
    [("lgl", "s2"), ("cgl", "s3"), ("lgr-hp", "s2"), ("lgr-hp", "s4"), ("lgl", "s6")],
)
def test_lifted_derivatives_are_casadis_own(method: str, scenario: str) -> None:
    nlp, problem = _nlp(method, scenario)
    z, p, f, g = (nlp._nlp[k] for k in ("x", "p", "f", "g"))
    _, options = nlp._ipopt_problem()
    lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", g.shape[0])
    own_jac = ca.Function("own_jac", [z, p], [ca.jacobian(g, z)])
    own_hess = ca.Function(
        "own_hess", [z, p, lam_f, lam_g], [ca.triu(ca.hessian(lam_f * f + ca.dot(lam_g, g), z)[0])]
    )
    assert options["jac_g"].sparsity_out(1) == own_jac.sparsity_out(0)
    assert options["hess_lag"].sparsity_out(0) == own_hess.sparsity_out(0)

    rng = np.random.default_rng(3)
    pv = nlp.parameters(problem, problem.arrival_heading_rad, 0.5)
    for _ in range(3):
        zv = rng.normal(size=nlp.n_z)
        lv = rng.normal(size=nlp.n_g)
        g_lifted, jac = options["jac_g"](zv, pv)
        assert np.array_equal(
            np.asarray(g_lifted), np.asarray(ca.Function("own_g", [z, p], [g])(zv, pv))
        )
        want = own_jac(zv, pv).nonzeros()
        assert np.allclose(jac.nonzeros(), want, rtol=1e-12, atol=1e-12 * np.max(np.abs(want)))
        want = own_hess(zv, pv, 0.7, lv).nonzeros()
        got = options["hess_lag"](zv, pv, 0.7, lv).nonzeros()
        assert np.allclose(got, want, rtol=1e-11, atol=1e-11 * np.max(np.abs(want)))
