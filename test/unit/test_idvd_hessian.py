"""The active-multiplier Hessian of IDVD's Lagrangian (core/idvd/hessian.py) is CasADi's exact
Hessian of the whole Lagrangian, on every scenario's NLP structure."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.idvd import IdvdGenerator, IdvdSettings
from auv_dock_guidance.core.problem import DockingProblem


@pytest.mark.parametrize("scenario", ["s1", "s2", "s3", "s5"])
def test_equals_the_exact_hessian_of_the_whole_lagrangian(scenario: str) -> None:
    problem = DockingProblem.from_scenario(load_scenario(scenario))
    gen = IdvdGenerator(IdvdSettings.load())
    nlp = gen.nlp_for(problem)
    hessian = nlp._hessian
    assert hessian is not None  # the SQP solver was built with it
    z, p = nlp._nlp["x"], nlp._nlp["p"]
    sigma, lam = ca.SX.sym("sigma"), ca.SX.sym("lam", len(nlp.lbg))
    lagrangian = sigma * nlp._nlp["f"] + ca.dot(lam, nlp._nlp["g"])
    exact = ca.Function("exact", [z, p, sigma, lam], [ca.hessian(lagrangian, z)[0]])
    plan = gen.solve(problem)
    ws = plan.warm_start
    pv = nlp.parameters(problem, ws.tau_scale, ws.checks)
    rng = np.random.default_rng(7)
    cases = [np.asarray(ws.lam_g, dtype=float), np.zeros(len(nlp.lbg))]
    for share in (0.02, 0.3, 1.0):  # a few, many and all constraints with a multiplier
        cases.append(rng.normal(size=len(nlp.lbg)) * (rng.random(len(nlp.lbg)) < share))
    for lam_g in cases:
        z0 = ws.z + 0.01 * rng.normal(size=ws.z.size)
        want = np.array(exact(z0, pv, 0.8, lam_g))
        got = np.array(ca.densify(hessian(z0, pv, 0.8, lam_g)))
        assert np.allclose(got, want, rtol=1e-10, atol=1e-10 * np.max(np.abs(want)))
