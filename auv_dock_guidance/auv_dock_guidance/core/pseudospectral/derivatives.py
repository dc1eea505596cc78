"""IPOPT's derivatives of a transcription whose constraints see the decision vector through
constant linear maps (docs/design.md §16).

The defects (4-26)/(4-34)/(4-41) see the states through the differentiation matrix, dX/ds = X D^T,
and the no-fly checks (3-43) through the state interpolation, pos = X[:3] E^T. Both matrices are
dense over an interval: for the global LGL/CGL methods over all N + 1 nodes. Differentiated as
written, every row of D and E multiplies through CasADi's automatic differentiation: for S2's
LGL NLP (51 nodes, three zones) the Jacobian of g took 2.6 s to derive and the Hessian of the
Lagrangian 1.6 s (900 000 SX instructions).

Here the maps are lifted out. With w = L z the values they produce (L constant and sparse), the
constraints are g(z) = h(z, w) with h pointwise in w, and by the chain rule

    dg/dz = [h_z  h_w] M,    d2(lam.g)/dz2 = M^T H M,    M = [I; L],

where h's first and second derivatives in v = (z, w) are cheap to derive (no dense row) and the
products with the constant M are sparse matrix products evaluated with the numbers. The Jacobian
has the same sparsity as the one derived directly; the values agree to rounding (the test
against CasADi's derivatives checks it).
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np
import scipy.sparse as sp

__all__ = ["kron_map", "lifted_derivatives", "to_dm"]


def to_dm(m: sp.csr_matrix) -> ca.DM:
    """A scipy sparse matrix as a DM with the same non-zeros (exact zeros dropped, so SX
    products with it only create the nonzero terms)."""
    coo = m.tocoo()
    keep = coo.data != 0.0
    return ca.DM.triplet(
        coo.row[keep].tolist(), coo.col[keep].tolist(), ca.DM(coo.data[keep]), *coo.shape
    )


def kron_map(matrix: np.ndarray, rows: np.ndarray, n_columns: int) -> sp.csr_matrix:
    """The matrix of vec(R X matrix^T) as a function of z, for X (nx, ns) stored column by column
    at the start of z (``z[:nx * ns]``) and R = ``rows`` (r, nx): kron(matrix, R), padded with
    zero columns to ``n_columns``."""
    block = sp.kron(sp.csr_matrix(matrix), sp.csr_matrix(rows), format="csr")
    return sp.hstack([block, sp.csr_matrix((block.shape[0], n_columns - block.shape[1]))]).tocsr()


def lifted_derivatives(
    nlp: ca.Function, z: Any, p: Any, f: Any, w: Any, h: Any, lift: ca.DM
) -> list[ca.Function]:
    """``nlp_grad_f``, ``nlp_jac_g`` and ``nlp_hess_l`` of ``nlp`` (z, p) -> (f, g) as
    ``nlpsol``'s ``grad_f``, ``jac_g`` and ``hess_lag`` options, given g(z) = h(z, w = lift z).

    ``z``, ``p``, ``w`` are the SX symbols f and h are written in (f not depending on w); the
    values of f and g themselves come from ``nlp``.
    """
    n_z, n_g = z.shape[0], h.shape[0]
    v = ca.vertcat(z, w)
    lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", n_g)
    jac_h = ca.Function("jac_h", [z, p, w], [ca.jacobian(h, v)])
    hess_h = ca.Function(
        "hess_h", [z, p, w, lam_f, lam_g], [ca.hessian(lam_f * f + ca.dot(lam_g, h), v)[0]]
    )
    chain = ca.vertcat(ca.DM.eye(n_z), lift)  # M: dv/dz

    zm, pm = ca.MX.sym("x", n_z), ca.MX.sym("p", p.shape[0])
    lfm, lgm = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", n_g)
    wm = ca.mtimes(lift, zm)
    _, gm = nlp(zm, pm)
    jac = ca.mtimes(jac_h(zm, pm, wm), chain)
    hess = ca.triu(ca.mtimes(chain.T, ca.mtimes(hess_h(zm, pm, wm, lfm, lgm), chain)))
    return [
        nlp.factory("nlp_grad_f", ["x", "p"], ["f", "grad:f:x"]),
        ca.Function("nlp_jac_g", [zm, pm], [gm, jac], ["x", "p"], ["g", "jac_g_x"]),
        ca.Function(
            "nlp_hess_l",
            [zm, pm, lfm, lgm],
            [hess],
            ["x", "p", "lam_f", "lam_g"],
            ["triu_hess_gamma_x_x"],
        ),
    ]
