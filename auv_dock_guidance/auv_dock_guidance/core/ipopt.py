"""IPOPT's problem and the derivatives it would derive itself, made once and given to several
solvers (docs/design.md §16).

``casadi.nlpsol(..., "ipopt", ...)`` derives the gradient of f, the Jacobian of g and the Hessian
of the Lagrangian at construction, each solver its own. Derived once here with the same
``factory`` calls and passed as the ``grad_f``, ``jac_g`` and ``hess_lag`` options, they give
the same numbers, and a second solver of the same NLP (cold and warm starts) costs a fraction of
the first. (The pseudospectral NLPs derive theirs through their linear maps instead:
``pseudospectral/derivatives.py``.)
"""

from __future__ import annotations

from typing import Any

import casadi as ca

__all__ = ["WARM_START_OPTIONS", "derivative_options", "ipopt_derivatives", "ipopt_problem"]

#: IPOPT started from given primal and dual values (a re-plan from the previous solution)
WARM_START_OPTIONS: dict[str, Any] = {
    "ipopt.warm_start_init_point": "yes",
    "ipopt.mu_init": 1e-6,
    "ipopt.warm_start_bound_push": 1e-9,
    "ipopt.warm_start_mult_bound_push": 1e-9,
}


def ipopt_problem(x: Any, p: Any, f: Any, g: Any) -> ca.Function:
    """The NLP as the function (x, p) -> (f, g) that ``nlpsol`` and :func:`ipopt_derivatives`
    take."""
    return ca.Function("ipopt_nlp", [x, p], [f, g], ["x", "p"], ["f", "g"])


def ipopt_derivatives(nlp: ca.Function) -> list[ca.Function]:
    """``nlp_grad_f``, ``nlp_jac_g`` and ``nlp_hess_l`` of :func:`ipopt_problem`'s function: the
    functions IPOPT's interface makes itself, by the same calls."""
    return [
        nlp.factory("nlp_grad_f", ["x", "p"], ["f", "grad:f:x"]),
        nlp.factory("nlp_jac_g", ["x", "p"], ["g", "jac:g:x"]),
        nlp.factory(
            "nlp_hess_l",
            ["x", "p", "lam:f", "lam:g"],
            ["triu:hess:gamma:x:x"],
            {"gamma": ["f", "g"]},
        ),
    ]


def derivative_options(derivatives: list[ca.Function]) -> dict[str, Any]:
    """``nlpsol`` options giving it :func:`ipopt_derivatives`. With the problem's own derivatives
    not made, the multipliers of p are not computed (``calc_lam_p``: nothing here uses them)."""
    grad_f, jac_g, hess_lag = derivatives
    return {
        "grad_f": grad_f,
        "jac_g": jac_g,
        "hess_lag": hess_lag,
        "no_nlp_grad": True,
        "calc_lam_p": False,
    }
