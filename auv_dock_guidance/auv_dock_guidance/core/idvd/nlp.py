"""IDVD's NLP (thesis chapter 5): a handful of decision variables, boundary data as parameters.

Decision variables: the virtual arc length tau_f (scaled), the end jerks of (5-25) (Cartesian and
scaled, as P''' tau_f^3 / L with L the start-dock distance) and u_f when it is free. The cost is
(5-23), the normalised weighted energy and time (4-9), integrated by Gauss-Legendre quadrature in
tau_bar; the bounds behind the penalties (5-24) are hard NLP constraints at the N nodes and the
check points of :mod:`.checks` (default) or the penalty (5-24) itself.

Every datum that changes between re-plans (start, dock, current, limits, weights, scales, zones and
check points) is an NLP parameter, so one NLP per problem structure serves all re-solves.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from .. import ipopt
from ..buffered import BufferedFunction
from ..compiled import Compilation, compile_derived
from ..ipopt import WARM_START_OPTIONS, derivative_options, ipopt_derivatives, ipopt_problem
from ..nlp_parameters import ParameterLayout
from ..problem import DockingProblem
from . import hessian as _hessian_module
from .basis import (
    BasisName,
    Boundary,
    basis_matrix,
    boundary_matrix,
    coefficients,
    jerk_orientation,
)
from .checks import DENSE, Checks
from .hessian import ActiveHessian, PointKind, QuadratureObjective, hessian_pieces
from .inverse_dynamics import NodeSet, Profile, profile
from .ops import Num, Sym
from .speed import speed_factor_kappa

if TYPE_CHECKING:
    from .generator import IdvdSettings

#: the code that derives the SQP's Jacobian and Hessian pieces and IPOPT's derivatives (part of
#: their compiled cache key)
_DERIVATION_SOURCE = hashlib.sha256(
    b"".join(Path(f).read_bytes() for f in (__file__, _hessian_module.__file__, ipopt.__file__))
).hexdigest()

#: sqp: CasADi sqpmethod, exact Hessian convexified by eigenvalue clipping, dense QPs by DAQP;
#: ipopt: interior point (MUMPS). Measured on S1-S3 (README): sqp 4-10x faster at equal optima.
SolverName = Literal["sqp", "ipopt"]

REPORT_QUADRATURE_NODES = 80  # Gauss-Legendre nodes of a result's reported cost


def _solver_key(name: SolverName, warm: bool) -> tuple[str, bool]:
    """What tells :meth:`IdvdNlp.solver`'s solvers apart: SQP takes warm starts in one solver,
    IPOPT has a warm one of its own."""
    return (name, warm and name == "ipopt")


def _gauss_legendre(n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The n Gauss-Legendre nodes and weights on tau_bar in [0, 1]."""
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


def parameter_layout(
    n_zones: int, n_checks: int, n_nfz_points: int, moving_dock: bool = False
) -> ParameterLayout:
    """The blocks of the NLP's parameter vector, in order (a moving station's velocity last)."""
    moving: dict[str, int] = {"dock_velocity": 3} if moving_dock else {}
    return ParameterLayout.of(
        p0=3,
        v0=3,
        a0=3,  # the path at the start: (5-3), (5-4), (5-5)
        pf=3,
        psi_f=1,
        u_f=1,
        tf=1,  # the dock (5-3), arrival heading and surge (5-4), tf
        current=2,  # c_x, c_y
        limits=4,  # Tu_max, Tw_max, Tr_max, r_max (times the checks' scale)
        energy_weight=1,
        time_weight=1,
        tau_scale=1,  # tau_f = z[0] * tau_scale
        jerk_scale=1,  # L of the scaled jerks (jerk_scale)
        zones=(n_zones, 4),  # (x, y, z, radius + margin) per zone
        bound_checks=n_checks,  # tau_bar of the bound check points
        nfz_checks=(n_zones, n_nfz_points),  # tau_bar of each zone's check points
        **moving,  # v of the station (its position at tf: pf + v tf)
    )


def bounded_quantities(at: Profile, limits: list[Any]) -> list[Any]:
    """The bounded quantities of a profile, as the NLP constrains them: Tu, Tw, Tr and r over
    their bounds (within [-1, 1]), and the surge u (at least the minimum surge)."""
    return [q / lim for q, lim in zip((at.Tu, at.Tw, at.Tr, at.r), limits)] + [at.u]


def zone_clearance(coeffs: list[Any], tau_bar: Any, zone: Any, basis: BasisName) -> Any:
    """|P(tau_bar) - centre|^2 / (radius + margin)^2 - 1 (>= 0 outside) of a zone's parameters
    ``zone`` = (x, y, z, radius + margin) at the points ``tau_bar``."""
    window = basis_matrix(tau_bar, 0, basis)
    pos = [window @ c for c in coeffs]
    dist_sq = (pos[0] - zone[0]) ** 2 + (pos[1] - zone[1]) ** 2 + (pos[2] - zone[2]) ** 2
    return dist_sq / zone[3] ** 2 - 1.0


def jerk_scale(problem: DockingProblem) -> float:
    """L of the scaled jerk variables P''' tau_f^3 / L: the start-dock distance (>= 1 m)."""
    return max(problem.straight_distance_m, 1.0)


class IdvdNlp:
    """CasADi NLP for one problem structure; boundary data are parameters (warm re-solves)."""

    def __init__(self, problem: DockingProblem, settings: IdvdSettings, n_nodes: int) -> None:
        self.settings = settings
        self.basis = settings.basis
        self.free_time = problem.free_time
        self.free_surge = problem.free_arrival_surge
        self.moving_dock = problem.moving_dock
        self.n_zones = len(problem.no_fly_zones)
        self.ainv = np.linalg.inv(boundary_matrix(self.basis))
        self.names = ["tau_f"]
        if self.basis == "quintic-trig":
            # Cartesian jerk components (scaled): the thesis's magnitude + two orientations is the
            # same vector in polar form, singular at zero jerk; Cartesian converged in fewer
            # iterations (S1: 39 vs 60). Both forms are reported.
            self.names += ["jerk0_x", "jerk0_y", "jerk0_z", "jerkf_x", "jerkf_y", "jerkf_z"]
        if self.free_surge:
            self.names.append("arrival_surge")
        self.nz = len(self.names)
        self.n_checks = settings.bound_check_points
        self.n_nfz_points = settings.nfz_points_per_zone
        self.layout = parameter_layout(
            self.n_zones, self.n_checks, self.n_nfz_points, self.moving_dock
        )
        self.np = self.layout.size
        self.nodes = NodeSet.make(np.linspace(0.0, 1.0, n_nodes), self.basis)
        self.dense = NodeSet.make(DENSE, self.basis)

        z = ca.SX.sym("z", self.nz)
        p = ca.SX.sym("p", self.np)
        ops = Sym
        coeffs, tau_f, kappa, tf = self.reference(ops, z, p)
        par = self.layout
        cur = (p[par.index("current", 0)], p[par.index("current", 1)])
        eps = settings.smooth_abs_eps
        # node 0 is fixed by the start data (5-3)/(5-5): a constant, left out of the bounds
        interior = NodeSet.make(self.nodes.tau_bar[1:], self.basis)
        checks = NodeSet.make(p[par["bound_checks"]], self.basis)
        at_nodes = profile(ops, interior, coeffs, tau_f, kappa, cur, problem, eps)
        at_checks = profile(ops, checks, coeffs, tau_f, kappa, cur, problem, eps)

        def integrand(tau_bar: Any) -> Any:
            """|T|^2 / lambda at ``tau_bar``: (4-9)'s integrand in tau_bar, dt = tau_f dtau_bar
            / lambda (the factor tau_f is outside, in :func:`cost_of`)."""
            at = profile(
                ops, NodeSet.make(tau_bar, self.basis), coeffs, tau_f, kappa, cur, problem, eps
            )
            return (at.Tu**2 + at.Tw**2 + at.Tr**2) / at.lam

        def cost_of(total: Any) -> Any:
            """(4-9) from the quadrature ``total`` of :func:`integrand`."""
            energy = tau_f * total / (tf * p[par.index("limits", 0)] ** 2)
            return p[par.index("energy_weight")] * energy + p[par.index("time_weight")] * tf

        def cost(quadrature_nodes: int) -> Any:
            """(4-9) by Gauss-Legendre quadrature in tau_bar."""
            tau_bar, weights = _gauss_legendre(quadrature_nodes)
            return cost_of(ca.dot(ca.DM(weights), integrand(tau_bar)))

        objective = cost(settings.quadrature_nodes)
        point, total = ca.SX.sym("tau_bar"), ca.SX.sym("total")
        self._quadrature = QuadratureObjective(
            integrand(point),
            point,
            *_gauss_legendre(settings.quadrature_nodes),
            cost_of(total),
            total,
        )

        limits = [p[par.index("limits", k)] for k in range(4)]
        g, lbg, ubg = [], [], []
        for at, count in ((at_nodes, n_nodes - 1), (at_checks, self.n_checks)):
            g += bounded_quantities(at, limits)
            lbg += [-np.ones(count)] * 4 + [np.full(count, settings.min_surge_m_s)]
            ubg += [np.ones(count)] * 4 + [np.full(count, np.inf)]
        for m in range(self.n_zones):
            g.append(
                zone_clearance(
                    coeffs, p[par.row("nfz_checks", m)], p[par.row("zones", m)], self.basis
                )
            )
            lbg.append(np.zeros(self.n_nfz_points))
            ubg.append(np.full(self.n_nfz_points, np.inf))
        g_all = ca.vertcat(*g)
        self.lbg = np.concatenate(lbg)
        self.ubg = np.concatenate(ubg)
        violation = ca.fmax(0.0, g_all - self.ubg) + ca.fmax(0.0, self.lbg - g_all)
        penalty = settings.penalty_weight * ca.sumsqr(violation)
        self.penalty = ca.Function("penalty_5_24", [z, p], [penalty])
        # the reported cost: quadrature_nodes suffice for the optimum (24 and 40 give the same S1
        # plan), not for J's 6th digit
        self.objective = ca.Function("objective", [z, p], [cost(REPORT_QUADRATURE_NODES)])

        nlp: dict[str, Any] = {"x": z, "p": p}
        self.has_g = settings.constraint_handling != "penalty"
        if self.has_g:
            nlp.update(f=objective, g=g_all)
        else:
            nlp["f"] = objective + penalty
        self._nlp = nlp
        self._kind_args = (problem, z, p, coeffs, tau_f, kappa, cur, limits)  # built on first use
        self._hessian: ActiveHessian | None = None
        self._fg: Any = None
        self._compilation: Compilation | None = None
        self._jac_fg: Any = None
        self._last_reference: tuple[tuple[bytes, bytes], Any] | None = None
        self._solvers: dict[tuple[str, bool], Any] = {}
        self._buffered: dict[Any, BufferedFunction] = {}  # the functions in use, by key
        self._ipopt_problem: tuple[Any, dict[str, Any]] | None = None
        self._ipopt_compilation: Compilation | None = None
        self.solver(settings.solver, warm=False)

    def _kinds(
        self,
        problem: DockingProblem,
        z: Any,
        p: Any,
        coeffs: list[Any],
        tau_f: Any,
        kappa: Any,
        cur: tuple[Any, Any],
        limits: list[Any],
    ) -> list[PointKind]:
        """The constraints of g by kind of point, for :class:`.hessian.ActiveHessian`: the bounds
        at the interior nodes and at the check points, each zone's clearance at its points."""
        par = self.layout
        point = ca.SX.sym("tau_bar")
        at = profile(
            Sym,
            NodeSet.make(point, self.basis),
            coeffs,
            tau_f,
            kappa,
            cur,
            problem,
            self.settings.smooth_abs_eps,
        )
        bounds = ca.vertcat(*bounded_quantities(at, limits))
        n_int, nc, nzp = len(self.nodes.tau_bar) - 1, self.n_checks, self.n_nfz_points
        off = 5 * n_int
        kinds = [
            PointKind(
                "nodes",
                bounds,
                point,
                np.arange(off).reshape(5, n_int),
                tau=np.asarray(self.nodes.tau_bar[1:], dtype=float),
            ),
            PointKind(
                "checks",
                bounds,
                point,
                off + np.arange(5 * nc).reshape(5, nc),
                tau_slice=par["bound_checks"],
            ),
        ]
        off += 5 * nc
        for m in range(self.n_zones):
            kinds.append(
                PointKind(
                    f"zone{m}",
                    zone_clearance(coeffs, point, p[par.row("zones", m)], self.basis),
                    point,
                    off + m * nzp + np.arange(nzp).reshape(1, nzp),
                    tau_slice=par.row("nfz_checks", m),
                )
            )
        return kinds

    def has_solver(self, name: SolverName, warm: bool) -> bool:
        """Whether :meth:`solver` has built solver ``name`` for ``warm`` starts yet."""
        return _solver_key(name, warm) in self._solvers

    def solver(self, name: SolverName, warm: bool, compile_ipopt: bool = False) -> Any:
        """The CasADi solver ``name``, built on first use; ``warm`` means it is started from given
        primal and dual values (SQP always takes them; IPOPT ignores the multipliers unless
        ``warm_start_init_point`` is set). ``compile_ipopt``: if IPOPT's functions are made now,
        compile them too (:meth:`_ipopt_functions`; what an online planner's ``prepare`` asks
        for, not a one-off fallback)."""
        key = _solver_key(name, warm)
        if self._compilation is not None and self._compilation.ready():
            self._use(self._compilation.result())  # the same numbers, faster
            self._compilation = None
            self._solvers.pop(("sqp", False), None)
        if key not in self._solvers:
            settings = self.settings
            if name == "sqp":
                opts: dict[str, Any] = {
                    "qpsol": "daqp",
                    "qpsol_options": {"error_on_fail": False, "daqp": {"primal_tol": 1e-10}},
                    "hessian_approximation": "exact",
                    "convexify_strategy": "eigen-clip",
                    # sqpmethod's default of 3 backtracks can stop it with no status at all
                    "max_iter_ls": 10,
                    "tol_pr": settings.sqp_tolerance,
                    "tol_du": settings.sqp_tolerance,
                    "max_iter": settings.sqp_max_iterations,
                    "print_header": False,
                    "print_iteration": False,
                    "print_status": False,
                    "print_time": False,
                    "error_on_fail": False,
                }
                problem: Any = self._nlp
                if self.has_g:
                    # (x, p) -> (f, g) with its derivatives given: no other derivative is needed;
                    # nlp_grad (for the multipliers of p, unused here) is not made
                    problem, derivatives = self._sqp_functions()
                    opts.update(derivatives, no_nlp_grad=True, calc_lam_p=False)
                self._solvers[key] = ca.nlpsol("idvd_sqp", "sqpmethod", problem, opts)
            else:
                problem, derivatives = self._ipopt_functions(compile_ipopt)
                opts = {**self.ipopt_options(key[1]), **derivatives}
                self._solvers[key] = ca.nlpsol("idvd_ipopt", "ipopt", problem, opts)
        return self._solvers[key]

    def _buffered_call(self, key: Any, function: Any) -> BufferedFunction:
        """``function`` behind a buffer (:mod:`..buffered`), made again when ``key`` names
        another function now (compiled ones swapped in, solvers rebuilt)."""
        buffered = self._buffered.get(key)
        if buffered is None or buffered.function is not function:
            buffered = self._buffered[key] = BufferedFunction(function)
        return buffered

    def run(
        self, name: SolverName, warm: bool, args: dict[str, Any]
    ) -> tuple[dict[str, NDArray[np.float64]], dict[str, Any]]:
        """Solve with :meth:`solver` ``name`` from nlpsol's inputs ``args``: its outputs (flat
        arrays) and stats (``{}`` when sqpmethod leaves none)."""
        return self._buffered_call(_solver_key(name, warm), self.solver(name, warm))(**args)

    def cost(self, z: NDArray[np.float64], p: NDArray[np.float64]) -> float:
        """The reported :attr:`objective` at decision vector ``z`` and parameters ``p``."""
        out, _ = self._buffered_call("objective", self.objective)(z, p)
        return float(next(iter(out.values()))[0])

    def ipopt_options(self, warm: bool) -> dict[str, Any]:
        """IPOPT's options; ``warm``: started from the given primal and dual values."""
        settings = self.settings
        opts: dict[str, Any] = {
            "ipopt.print_level": 0,
            "print_time": False,
            "ipopt.sb": "yes",
            "ipopt.tol": settings.ipopt_tolerance,
            "ipopt.max_iter": settings.ipopt_max_iterations,
            "ipopt.max_wall_time": settings.ipopt_max_wall_time_s,
        }
        if warm:
            opts.update(WARM_START_OPTIONS)
        return opts

    def _ipopt_functions(self, compile_them: bool) -> tuple[Any, dict[str, Any]]:
        """IPOPT's problem (x, p) -> (f, g) and the derivatives it would make itself
        (``grad_f``, ``jac_g``, ``hess_lag``: the same ``factory`` calls, so the same numbers),
        made once and shared by the cold- and the warm-start solver. With ``compile_them`` and
        ``compile_functions`` they are compiled to C like the SQP's (:meth:`_sqp_functions`),
        from the cache at once; on a miss (S5's Hessian of the Lagrangian: ~20 s of compiling)
        the solvers built until :meth:`wait_for_compilation` evaluate them as they are."""
        if self._ipopt_problem is None:
            g = self._nlp.get("g", ca.SX(0, 1))
            nlp = ipopt_problem(self._nlp["x"], self._nlp["p"], self._nlp["f"], g)

            def build() -> list[Any]:
                return [nlp, *ipopt_derivatives(nlp)]

            if compile_them and self.settings.compile_functions:
                functions, self._ipopt_compilation = self._compiled(
                    ["ipopt_nlp", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l"],
                    build,
                    "\0".join([nlp.serialize(), _DERIVATION_SOURCE]),
                    self.settings.compile_optimisation_ipopt,
                )
            else:
                functions = build()
            self._ipopt_problem = functions[0], derivative_options(functions[1:])
        return self._ipopt_problem

    def _sqp_functions(self) -> tuple[Any, dict[str, Any]]:
        """The SQP solver's problem ``nlp_fg`` (x, p) -> (f, g) and its derivatives ``jac_fg`` (f,
        its gradient, g and its Jacobian: the function sqpmethod would make itself) and
        ``hess_lag`` (the Hessian from the non-zero multipliers' terms,
        :class:`.hessian.ActiveHessian`). With ``compile_functions`` they and the reported
        :attr:`objective` are compiled to C (:mod:`..compiled`: the same numbers, faster), from
        the cache at once or, until the background compiler has them, as they are."""
        if self._hessian is None:
            x, p = self._nlp["x"], self._nlp["p"]
            fg = ca.Function(
                "nlp_fg", [x, p], [self._nlp["f"], self._nlp["g"]], ["x", "p"], ["f", "g"]
            )
            kinds = self._kinds(*self._kind_args)
            objective = self.objective

            def build() -> list[Any]:
                jac_fg = fg.factory("nlp_jac_fg", ["x", "p"], ["f", "grad:f:x", "g", "jac:g:x"])
                return [fg, jac_fg, objective, *hessian_pieces(x, p, self._quadrature, kinds)]

            if self.settings.compile_functions:
                names = ["nlp_fg", "nlp_jac_fg", "objective", "hess_f"]
                names += [f"hess_{k.name}" for k in kinds]
                functions, self._compilation = self._compiled(
                    names,
                    build,
                    self._derivation_key(fg, kinds),
                    self.settings.compile_optimisation,
                )
            else:
                functions = build()
            shape = (int(x.numel()), int(p.numel()), len(self.lbg))
            self._hessian = ActiveHessian(kinds, functions[3:], shape)
            self._use(functions)
        return self._fg, {"jac_fg": self._jac_fg, "hess_lag": self._hessian}

    def _compiled(
        self,
        names: list[str],
        build: Callable[[], list[Any]],
        key: str,
        optimisation: int,
    ) -> tuple[list[Any], Compilation | None]:
        """The functions ``build`` makes, compiled (:func:`..compiled.compile_derived`): the
        compiled ones from the cache and None, or, while they are being compiled, the functions
        themselves and the compilation to swap in later."""
        compilation = compile_derived(names, build, key, optimisation)
        if compilation.ready():
            return compilation.result(), None
        assert compilation.functions is not None  # built for the compiler
        return compilation.functions, compilation

    def _derivation_key(self, fg: Any, kinds: list[PointKind]) -> str:
        """What determines the SQP's functions: the problem (f and g), the reported objective,
        the constraints of each kind of point, and the code that derives the Jacobian and the
        Hessian pieces from them (this module and :mod:`.hessian`)."""
        x, p = self._nlp["x"], self._nlp["p"]
        q = self._quadrature
        quadrature = ca.Function("quadrature", [x, p, q.point, q.total], [q.integrand, q.outer])
        parts = [fg.serialize(), self.objective.serialize(), quadrature.serialize()]
        parts += [repr((q.nodes.tolist(), q.weights.tolist())), _DERIVATION_SOURCE]
        parts += [ca.Function(f"g_{k.name}", [x, p, k.point], [k.g]).serialize() for k in kinds]
        return "\0".join(parts)

    def _use(self, functions: list[Any]) -> None:
        """Evaluate with ``functions`` (in the order of :meth:`_sqp_functions`' list)."""
        assert self._hessian is not None
        self._fg, self._jac_fg, self.objective = functions[:3]
        self._hessian.use(functions[3:])

    @property
    def compiled(self) -> bool:
        """Whether the SQP's functions are compiled to C (not while they are being compiled)."""
        return self._jac_fg is not None and self._jac_fg.class_name() == "External"

    def wait_for_compilation(self) -> None:
        """Wait for background compilations (if any) and use their functions from now on (IPOPT
        solvers are rebuilt on their next use)."""
        if self._compilation is not None:
            self._compilation.result()
            self.solver("sqp", warm=False)  # swaps them in
        if self._ipopt_compilation is not None:
            self._ipopt_compilation.result()
            self._ipopt_compilation = self._ipopt_problem = None
            self._solvers = {k: v for k, v in self._solvers.items() if k[0] != "ipopt"}

    def reference(self, ops: Any, z: Any, p: Any) -> tuple[list[Any], Any, Any, Any]:
        """Coefficients of the reference functions (5-29), tau_f, kappa and tf for decision
        vector z and parameters p (numbers with :class:`.ops.Num`, CasADi with
        :class:`.ops.Sym`)."""
        par = self.layout
        tau_f = z[0] * p[par.index("tau_scale")]
        if self.free_time:
            kappa, tf = 0.0 * tau_f, tau_f
        else:
            tf = p[par.index("tf")]
            kappa = speed_factor_kappa(tau_f, tf)
        psi_f = p[par.index("psi_f")]
        uf = z[self.names.index("arrival_surge")] if self.free_surge else p[par.index("u_f")]
        pf = p[par["pf"]]
        cx, cy = p[par.index("current", 0)], p[par.index("current", 1)]
        if self.moving_dock:
            # the intercept: the station at tf, closed on at u_f relative to it
            vd = p[par["dock_velocity"]]
            pf = pf + vd * tf
            uf = uf + ((vd[0] - cx) * ops.cos(psi_f) + (vd[1] - cy) * ops.sin(psi_f))
        vf = [uf * ops.cos(psi_f) + cx, uf * ops.sin(psi_f) + cy, 0.0]
        jerk0 = jerkf = [0.0, 0.0, 0.0]
        if self.basis == "quintic-trig":
            # scaled jerks: tau_f^3 P'''(end) / L, L the start-dock distance, enter (5-29) linearly
            js = p[par.index("jerk_scale")] / tau_f**3
            jerk0 = [z[1] * js, z[2] * js, z[3] * js]
            jerkf = [z[4] * js, z[5] * js, z[6] * js]
        bc = Boundary(
            p0=p[par["p0"]],
            pf=pf,
            v0=p[par["v0"]],
            vf=vf,
            a0=p[par["a0"]],
            jerk0=jerk0,
            jerkf=jerkf,
        )
        return coefficients(ops, self.ainv, bc, tau_f, self.basis), tau_f, kappa, tf

    def profile(
        self,
        problem: DockingProblem,
        z: NDArray[np.float64],
        p: NDArray[np.float64],
        tau_bar: NDArray[np.float64] | NodeSet | None = None,
    ) -> Profile:
        """The trajectory of decision vector z (numbers) at ``tau_bar`` (default: the dense
        check grid)."""
        coeffs, tau_f, kappa = self.numeric_reference(z, p)
        cur = (problem.current.north, problem.current.east)
        if tau_bar is None:
            nodes = self.dense
        else:
            nodes = tau_bar if isinstance(tau_bar, NodeSet) else NodeSet.make(tau_bar, self.basis)
        return profile(Num, nodes, coeffs, tau_f, kappa, cur, problem, 0.0)

    def numeric_reference(
        self, z: NDArray[np.float64], p: NDArray[np.float64]
    ) -> tuple[list[NDArray[np.float64]], float, float]:
        """:meth:`reference` in numbers (coefficients, tau_f, kappa), kept for the last (z, p):
        a solve evaluates the same plan's profile several times (dense grid, peaks, nodes)."""
        key = (np.asarray(z, dtype=float).tobytes(), np.asarray(p, dtype=float).tobytes())
        if self._last_reference is None or self._last_reference[0] != key:
            coeffs, tau_f, kappa, _ = self.reference(Num, z, p)
            self._last_reference = (key, (coeffs, float(tau_f), float(kappa)))
        return self._last_reference[1]

    def placeholder_checks(self) -> Checks:
        """Evenly spread check points (see :meth:`.checks.Checks.placeholder`)."""
        return Checks.placeholder(self.n_checks, self.n_nfz_points, self.n_zones)

    def parameters(
        self, problem: DockingProblem, tau_scale: float, checks: Checks
    ) -> NDArray[np.float64]:
        """The NLP's parameter vector: boundary data, bounds (times the checks' tightening), scales,
        zones and check points."""
        x0 = problem.start
        psi0, u0, w0, r0 = x0[3], x0[4], x0[5], x0[6]
        cx, cy = problem.current.north, problem.current.east
        udot0, wdot0, _ = problem.start_accelerations()
        v0 = [u0 * np.cos(psi0) + cx, u0 * np.sin(psi0) + cy, w0]
        # (5-5): acceleration of the path at the start from (3-17)
        a0 = [
            udot0 * np.cos(psi0) - u0 * r0 * np.sin(psi0),
            udot0 * np.sin(psi0) + u0 * r0 * np.cos(psi0),
            wdot0,
        ]
        lim = problem.limits
        tf = problem.arrival_time_s if problem.arrival_time_s is not None else 0.0
        uf = problem.arrival_surge_m_s if problem.arrival_surge_m_s is not None else 0.0
        return self.layout.pack(
            p0=x0[:3],
            v0=v0,
            a0=a0,
            pf=problem.dock_position,
            psi_f=problem.arrival_heading_rad,
            u_f=uf,
            tf=tf,
            current=[cx, cy],
            limits=checks.bound_scale
            * [lim.surge_thrust_n, lim.heave_thrust_n, lim.yaw_moment_nm, lim.yaw_rate_rad_s],
            energy_weight=problem.objective.energy_weight,
            time_weight=problem.objective.time_weight,
            tau_scale=tau_scale,
            jerk_scale=jerk_scale(problem),
            zones=[
                [zone.north_m, zone.east_m, zone.depth_m, zone.radius_m + margin]
                for zone, margin in zip(problem.no_fly_zones, checks.nfz_margin)
            ],
            bound_checks=checks.bound_tau,
            nfz_checks=checks.nfz_tau,
            **({"dock_velocity": problem.dock_velocity} if self.moving_dock else {}),
        )

    def with_limits(
        self, p: NDArray[np.float64], limits: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """A copy of parameter vector ``p`` with the bounds [Tu_max, Tw_max, Tr_max, r_max]
        replaced (e.g. the true ones for a cost normalised by the true surge bound)."""
        out = p.copy()
        out[self.layout["limits"]] = limits
        return out

    def decision(self, z: NDArray[np.float64], p: NDArray[np.float64]) -> dict[str, float]:
        """The named decision variables in SI units: tau_f, kappa, u_f when free and the physical
        end jerks P''' of (5-25), also as magnitude and orientations (Table 5.1)."""
        _, tau_f, kappa = self.numeric_reference(z, p)
        decision = dict(zip(self.names, z.tolist()))
        decision["tau_f"] = tau_f
        decision["kappa"] = kappa
        for end in ("jerk0", "jerkf"):
            if f"{end}_x" in decision:
                jerk = (
                    np.array([decision[f"{end}_{c}"] for c in "xyz"])
                    * float(p[self.layout.index("jerk_scale")])
                    / tau_f**3
                )
                decision.update(zip((f"{end}_{c}" for c in "xyz"), jerk.tolist()))
                decision.update(
                    zip(
                        (f"{end}_magnitude", f"{end}_azimuth", f"{end}_elevation"),
                        jerk_orientation(jerk),
                    )
                )
        return decision
