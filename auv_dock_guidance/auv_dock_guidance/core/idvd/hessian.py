"""The Hessian of IDVD's Lagrangian from the terms whose multipliers are not zero.

SQP's exact Hessian of L = sigma f + lam' g is two thirds of an iteration's time when CasADi
differentiates the whole Lagrangian (S5: 352k SX instructions, ~2 ms), yet an active-set QP gives
exact zeros to the multipliers of inactive constraints, and at an IDVD iterate almost every
constraint is inactive (S5's optimum: 2 of 429). The constraints are the same few formulas at
many points (each node's or check point's thrusts, yaw rate and surge; each zone check point's
clearance), so the Hessian is assembled from one small Hessian per kind of point, evaluated (a
CasADi ``map``) only at the points with a non-zero multiplier, plus the objective's (itself
the sum of its quadrature nodes' Hessians, :func:`objective_hessian`):

    H = sigma grad^2 f + sum_{points i: lam_i != 0} grad^2 (lam_i' g_i).

It is the same Hessian to rounding (a unit test compares it with CasADi's own on random
multipliers), so the SQP's iterations and optima do not change (its iterates do, by rounding).
Its pieces (:func:`hessian_pieces`) can be swapped for compiled ones (:mod:`..compiled`). The SQP calls it
on the raw nonzero buffers (``eval_buffer``), and it evaluates its pieces on them: no CasADi
matrix is made per call (S5: 0.70-0.82 -> 0.45-0.51 ms a call), which makes one instance
unfit for concurrent calls, as the solver that owns it is.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class PointKind:
    """One kind of constraint point: ``g`` its m constraints at one point (SX in the NLP's z, p
    and the point's tau_bar, the symbol ``point``); ``rows`` (m, n) the indices in the NLP's g of
    those constraints at its n points; their tau_bar are ``tau`` (n,) numbers, or the parameters
    ``p[tau_slice]``."""

    name: str
    g: Any  # SX (m,) in the NLP's z, p and the point's symbol ``point``
    point: Any  # SX scalar: tau_bar of the point
    rows: NDArray[np.int64]
    tau: NDArray[np.float64] | None = None
    tau_slice: slice | None = None


@dataclass(frozen=True)
class QuadratureObjective:
    """An objective f(z, p) = outer(z, p, S) of a quadrature S = sum_j weights_j
    integrand(z, p, nodes_j): ``integrand`` SX in the NLP's z, p and the symbol ``point``,
    ``outer`` SX in z, p and the symbol ``total`` (S)."""

    integrand: Any
    point: Any
    nodes: NDArray[np.float64]
    weights: NDArray[np.float64]
    outer: Any
    total: Any


def objective_hessian(z: Any, p: Any, objective: QuadratureObjective) -> tuple[Any, Any]:
    """The Hessian of ``objective`` in z times sigma: MX, and its symbols (z, p, sigma).

    By the chain rule through S:

        grad^2 f = F_zz + F_zS grad(S)' + grad(S) F_zS' + F_SS grad(S) grad(S)' + F_S grad^2 S,

    with F = outer and grad^2 S the sum of the nodes' Hessians, each node's from one small SX
    function mapped over the nodes. CasADi's Hessian of the whole sum is one SX graph (S1: 81k
    instructions) that a C compiler optimises (-O1) only in minutes; the node's (5k) in a second,
    and that code evaluates in 76 us against the whole graph's 190 us at -O0 (S1). Equal to the
    whole sum's Hessian to rounding (1e-14)."""
    weight = ca.SX.sym("weight")
    term = weight * objective.integrand
    h_term, g_term = ca.hessian(term, z)
    node = ca.Function("hess_f_node", [z, p, objective.point, weight], [term, g_term, h_term])
    s = objective.total
    f_zz, f_z = ca.hessian(objective.outer, z)
    f_ss, f_s = ca.hessian(objective.outer, s)
    outer = ca.Function("hess_f_outer", [z, p, s], [f_zz, ca.jacobian(f_z, s), f_s, f_ss])
    zm, pm, sigma = ca.MX.sym("z", z.shape[0]), ca.MX.sym("p", p.shape[0]), ca.MX.sym("sigma")
    nodes = node.map("hess_f_nodes", "serial", objective.nodes.size, [0, 1], [0, 1, 2])
    total, grad, hess = nodes(zm, pm, ca.DM(objective.nodes).T, ca.DM(objective.weights).T)
    f_zz, f_zs, f_s, f_ss = outer(zm, pm, total)
    cross = ca.mtimes(f_zs, grad.T)
    h = f_zz + cross + cross.T + f_ss * ca.mtimes(grad, grad.T) + f_s * hess
    return sigma * h, (zm, pm, sigma)


def hessian_pieces(
    z: Any, p: Any, objective: QuadratureObjective, kinds: list[PointKind]
) -> list[ca.Function]:
    """The pieces of :class:`ActiveHessian`: the objective's Hessian (z, p, sigma;
    :func:`objective_hessian`) and each kind's at one point (z, p, tau_bar, its multipliers),
    all on the union of their sparsities. ``z``, ``p``: the NLP's symbols."""
    hess_f, symbols = objective_hessian(z, p, objective)
    lams = [ca.SX.sym(f"lam_{k.name}", k.rows.shape[0]) for k in kinds]
    hess_k = [ca.hessian(ca.dot(lam, k.g), z)[0] for lam, k in zip(lams, kinds)]
    sparsity = hess_f.sparsity()
    for h in hess_k:
        sparsity = sparsity.unite(h.sparsity())
    return [ca.Function("hess_f", list(symbols), [ca.project(hess_f, sparsity)])] + [
        ca.Function(f"hess_{k.name}", [z, p, k.point, lam], [ca.project(h, sparsity)])
        for k, lam, h in zip(kinds, lams, hess_k)
    ]


class ActiveHessian(ca.Callback):
    """``hess_lag`` for CasADi's sqpmethod: (x, p, lam_f, lam_g) -> the Hessian of the
    Lagrangian with respect to x (module docstring), from ``functions``, the pieces of
    :func:`hessian_pieces` (or equivalents, e.g. compiled) for ``kinds``: every constraint of g
    belongs to one :class:`PointKind`. ``shape``: the sizes of z, p and g."""

    def __init__(
        self, kinds: list[PointKind], functions: Sequence[ca.Function], shape: tuple[int, int, int]
    ) -> None:
        ca.Callback.__init__(self)
        n_g = shape[2]
        if sorted(np.concatenate([k.rows.ravel() for k in kinds]).tolist()) != list(range(n_g)):
            raise ValueError("the point kinds must cover each constraint of g exactly once")
        self.sparsity = functions[0].sparsity_out(0)
        self._kinds = kinds
        #: the kind and the point of each constraint of g: a call looks only at the non-zero
        #: multipliers' kinds and points
        self._kind_of_row = np.empty(n_g, dtype=np.int64)
        self._point_of_row = np.empty(n_g, dtype=np.int64)
        for k, kind in enumerate(kinds):
            self._kind_of_row[kind.rows] = k
            self._point_of_row[kind.rows] = np.arange(kind.rows.shape[1])
        self._n = shape
        self._maps: dict[tuple[int, int], tuple[Any, Any, NDArray[np.float64]]] = {}
        self.use(functions)
        self.construct("idvd_hess_l", {})

    def use(self, functions: Sequence[ca.Function]) -> None:
        """Evaluate with ``functions``, equivalents of the pieces (e.g. compiled)."""
        self.functions = list(functions)
        self._objective = self.functions[0].buffer()
        self._maps.clear()

    # -- the Callback interface -------------------------------------------------------------------
    def get_n_in(self) -> int:
        return 4

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ("x", "p", "lam_f", "lam_g")[i]

    def get_name_out(self, i: int) -> str:
        return "hess_gamma_x_x"

    def get_sparsity_in(self, i: int) -> Any:
        return ca.Sparsity.dense(self._n[i] if i < 2 else (1, self._n[2])[i - 2], 1)

    def get_sparsity_out(self, i: int) -> Any:
        return self.sparsity

    def has_eval_buffer(self) -> bool:
        return True

    def eval_buffer(self, arg: Sequence[memoryview], res: Sequence[memoryview]) -> int:
        """The Hessian's nonzeros into ``res[0]`` from the nonzeros of (x, p, lam_f, lam_g) in
        ``arg``, through the pieces' buffers: no matrices are made (every piece has the
        Hessian's sparsity, so the points' pieces add up as nonzero vectors)."""
        x, p, lam_f, lam_g = arg
        hess = np.frombuffer(res[0], dtype=float)
        buffer, evaluate = self._objective
        # a memoryview gives its size too (the stubs' separate size argument is not accepted)
        for i, a in enumerate((x, p, lam_f)):
            buffer.set_arg(i, a)  # type: ignore[call-arg]
        buffer.set_res(0, res[0])  # type: ignore[call-arg]
        evaluate()
        lam = np.frombuffer(lam_g, dtype=float)
        rows = np.flatnonzero(lam)
        kind_of, point_of = self._kind_of_row[rows], self._point_of_row[rows]
        for k in np.unique(kind_of).tolist():
            f, kind = self.functions[1 + k], self._kinds[k]
            active = np.unique(point_of[kind_of == k])  # the points with a non-zero multiplier
            tau = (
                kind.tau[active]
                if kind.tau is not None
                else np.frombuffer(p, dtype=float)[kind.tau_slice][active]
            )
            # maps of 1, 2, 4, ... points (few to build), padded with zero multipliers, summing
            # the points' Hessians in point order (x and p shared)
            n = 1 << int(active.size - 1).bit_length()
            if (k, n) not in self._maps:
                mapped = f.map(f"{f.name()}_sum{n}", "serial", n, [0, 1], [0], {})
                self._maps[(k, n)] = (*mapped.buffer(), np.empty(hess.size))
            buffer, evaluate, piece = self._maps[(k, n)]
            taus = np.full(n, tau[0])
            taus[: active.size] = tau
            # column-major (m, n): each point's multipliers together
            lams = np.zeros((n, kind.rows.shape[0]))
            lams[: active.size] = lam[kind.rows[:, active]].T
            for i, a in enumerate((x, p, memoryview(taus), memoryview(lams.reshape(-1)))):
                buffer.set_arg(i, a)
            buffer.set_res(0, memoryview(piece))
            evaluate()
            hess += piece
        return 0
