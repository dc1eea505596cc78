"""Inverse Dynamics in the Virtual Domain (IDVD), thesis chapter 5.

The path is a polynomial-plus-trigonometric reference function of the scaled virtual arc
tau_bar = tau / tau_f in [0, 1] per coordinate, (5-25) (or (5-2)), whose coefficients follow from the
boundary conditions (5-3)-(5-6) and the free jerks at both ends, (5-29). A speed factor
lambda = dtau/dt (5-11) maps it to time, and inverse dynamics (5-20)-(5-22) give the states and the
thrusts. An NLP over a handful of parameters (tau_f and the jerks; u_f when it is free) minimises
the cost (5-23) subject to the bounds behind the penalties (5-24).

Choices where the thesis is silent or inconsistent (documented in README.md):

* Final velocity (5-4) includes the current: x'(tau_f) = u_f cos(psi_f) + c_x, as (3-18) demands;
  the thesis's literal (5-4) leaves c_x, c_y out, which contradicts the model in a current.
* Speed factor. The recursion (5-19) (time step = chord / ground speed at the previous node) is a
  forward-Euler form of dt = dtau / lambda whose limit depends on the node spacing. We use the
  smooth speed factor 1/lambda(tau_bar) = 1 + kappa * 16 tau_bar^2 (1 - tau_bar)^2, which meets
  (5-14) exactly (lambda = 1, lambda' = 0 at both ends, so virtual and time derivatives agree there,
  (5-15)), and integrate dt = dtau / lambda in closed form. kappa follows from tf and tau_f for a
  fixed arrival time; with a free arrival time lambda = 1 and tf = tau_f.
* Inverse dynamics use analytic time derivatives (velocity, acceleration and jerk of the path
  through the chain rule (5-12)), not finite differences.
* Cost: the integral of (5-23) by Gauss-Legendre quadrature in tau_bar (the normalised form (4-9));
  bounds as hard NLP constraints at the N nodes (default) or as the penalties (5-24).
* No-fly zones: clearance is enforced at a dense set of path points, each sphere inflated by the
  sagitta a chord between neighbouring points can cut, so the path cannot pass between checks.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from ..config import DISTANCE_M, DURATION_S, SPEED_M_S, WEIGHT, default_config_dir, load_settings
from ..model import hydrodynamic_forces
from ..problem import DockingProblem
from ..result import TrajectoryResult

BasisName = Literal["quintic-trig", "cubic-trig"]
#: sqp: CasADi sqpmethod, exact Hessian convexified by eigenvalue clipping, dense QPs by DAQP;
#: ipopt: interior point (MUMPS). Measured on S1-S3 (README): sqp 4-10x faster at equal optima.
SolverName = Literal["sqp", "ipopt"]


@dataclass(frozen=True)
class IdvdSettings:
    """IDVD generator settings (``config/generators/idvd.yaml``, section ``idvd``)."""

    basis: BasisName = "quintic-trig"
    nodes_fixed_time: int = field(default=50, metadata={"min": 5, "max": 5000})
    nodes_free_time: int = field(default=70, metadata={"min": 5, "max": 5000})
    quadrature_nodes: int = field(default=24, metadata={"min": 4, "max": 500})
    bound_check_points: int = field(default=8, metadata={"min": 0, "max": 200})
    nfz_points_per_zone: int = field(default=24, metadata={"min": 4, "max": 2000})
    nfz_window_margin_m: float = field(default=3.0, metadata=DISTANCE_M("positive"))
    min_surge_m_s: float = field(default=0.05, metadata=SPEED_M_S("positive"))
    max_arrival_surge_m_s: float = field(default=2.0, metadata=SPEED_M_S("positive"))
    constraint_handling: Literal["constraints", "penalty"] = "constraints"
    penalty_weight: float = field(default=1.0e4, metadata=WEIGHT("positive"))
    solver: SolverName = "sqp"
    fallback_solver: SolverName | None = field(default="ipopt", metadata={"none_word": "none"})
    sqp_tolerance: float = field(default=1.0e-6, metadata={"gt": 0.0, "lt": 1.0})
    sqp_max_iterations: int = field(default=60, metadata={"min": 1})
    ipopt_tolerance: float = field(default=1.0e-8, metadata={"gt": 0.0, "lt": 1.0})
    ipopt_max_iterations: int = field(default=500, metadata={"min": 1})
    ipopt_max_wall_time_s: float = field(default=2.0, metadata=DURATION_S("positive"))
    check_passes: int = field(default=3, metadata={"min": 0, "max": 20})
    smooth_abs_eps: float = field(default=1.0e-8, metadata={"min": 0.0})
    guess_tau_f_fraction: float = field(default=0.22, metadata={"gt": 0.0, "max": 1.0})
    guess_end_jerk: float = field(default=61.0)

    @classmethod
    def load(cls, config_dir: Path | None = None) -> IdvdSettings:
        """Settings from ``<config_dir>/generators/idvd.yaml`` (section ``idvd``)."""
        directory = config_dir if config_dir is not None else default_config_dir()
        return load_settings(cls, Path(directory) / "generators" / "idvd.yaml", "idvd")

    def nodes_for(self, problem: DockingProblem) -> int:
        return self.nodes_free_time if problem.free_time else self.nodes_fixed_time


# ---------------------------------------------------------------------------------------------
# Reference functions (5-2) / (5-25) and their coefficients (5-9) / (5-29)
# ---------------------------------------------------------------------------------------------
_POLY_DEGREE = {"quintic-trig": 5, "cubic-trig": 3}


def basis_matrix(tau_bar: Any, derivative: int, basis: BasisName) -> Any:
    """Rows [1, t, ..., t^n, sin(pi t), sin(2 pi t)] differentiated ``derivative`` times in t.

    n = 5 for (5-25), 3 for (5-2); shape (len(tau_bar), n + 3). ``tau_bar`` may be a CasADi SX
    column (check points that are NLP parameters); then the result is SX.
    """
    symbolic = isinstance(tau_bar, ca.SX)
    tb = tau_bar if symbolic else np.atleast_1d(np.asarray(tau_bar, dtype=float))
    sin = ca.sin if symbolic else np.sin
    cols = []
    for n in range(_POLY_DEGREE[basis] + 1):
        if derivative > n:
            cols.append(0.0 * tb)
        else:
            cols.append(math.perm(n, derivative) * tb ** (n - derivative))
    for k in (1, 2):
        w = k * np.pi
        cols.append(w ** derivative * sin(w * tb + derivative * np.pi / 2.0))
    return ca.horzcat(*cols) if symbolic else np.stack(cols, axis=1)


def boundary_matrix(basis: BasisName) -> NDArray[np.float64]:
    """The linear system (5-9) / (5-29): rows are the basis's derivatives 0..d at tau_bar = 0 and 1,
    in the order [P(0), P(1), P'(0), P'(1), ...]."""
    orders = 4 if basis == "quintic-trig" else 3
    rows = []
    for d in range(orders):
        rows.append(basis_matrix(np.array([0.0, 1.0]), d, basis))
    return np.concatenate(rows, axis=0)


# ---------------------------------------------------------------------------------------------
# Speed factor (5-11)-(5-15)
# ---------------------------------------------------------------------------------------------
_SHAPE_INTEGRAL = 8.0 / 15.0  # integral of 16 t^2 (1 - t)^2 over [0, 1]


def _speed_shape(tb: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    """phi = 16 t^2 (1-t)^2, its integral Phi, and phi', phi''."""
    phi = 16.0 * tb ** 2 * (1.0 - tb) ** 2
    big_phi = 16.0 * (tb ** 3 / 3.0 - tb ** 4 / 2.0 + tb ** 5 / 5.0)
    dphi = 32.0 * tb * (1.0 - tb) * (1.0 - 2.0 * tb)
    ddphi = 32.0 * (1.0 - 6.0 * tb + 6.0 * tb ** 2)
    return big_phi, phi, dphi, ddphi


def speed_factor_kappa(tau_f: Any, tf: Any) -> Any:
    """kappa such that tf = integral of dtau / lambda = tau_f (1 + kappa * 8/15)."""
    return (tf / tau_f - 1.0) / _SHAPE_INTEGRAL


def virtual_arc_of_time(t: NDArray[np.float64], tau_f: float, kappa: float) -> NDArray[np.float64]:
    """Invert t(tau_bar) = tau_f (tau_bar + kappa Phi(tau_bar)) (monotone) by Newton's method."""
    tf = tau_f * (1.0 + kappa * _SHAPE_INTEGRAL)
    target = np.clip(np.asarray(t, dtype=float), 0.0, tf) / tau_f
    tb = target / (1.0 + kappa * _SHAPE_INTEGRAL)
    for _ in range(50):
        big_phi, phi, _, _ = _speed_shape(tb)
        step = (tb + kappa * big_phi - target) / (1.0 + kappa * phi)
        tb = np.clip(tb - step, 0.0, 1.0)
        if np.max(np.abs(step), initial=0.0) < 1e-14:
            break
    return tb


# ---------------------------------------------------------------------------------------------
# Inverse dynamics (5-20)-(5-22), one definition for numpy and CasADi
# ---------------------------------------------------------------------------------------------
class _Num:
    """numpy operations mirroring the CasADi ones used below."""

    atan2 = staticmethod(np.arctan2)
    cos = staticmethod(np.cos)
    sin = staticmethod(np.sin)

    @staticmethod
    def const(a: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(a, dtype=float)

    @staticmethod
    def vec(items: list[Any]) -> Any:
        return np.array(items, dtype=float)

    @staticmethod
    def stack(rows: list[Any]) -> Any:
        return np.stack([np.broadcast_to(r, np.shape(rows[0])) for r in rows], axis=1)


class _Sym:
    """CasADi operations."""

    atan2 = staticmethod(ca.atan2)
    cos = staticmethod(ca.cos)
    sin = staticmethod(ca.sin)

    @staticmethod
    def const(a: Any) -> Any:
        return a if isinstance(a, ca.SX) else ca.DM(np.asarray(a, dtype=float))

    @staticmethod
    def vec(items: list[Any]) -> Any:
        return ca.vertcat(*items)

    @staticmethod
    def stack(rows: list[Any]) -> Any:
        return ca.horzcat(*rows)


@dataclass(frozen=True)
class _NodeSet:
    """Constant data of a set of tau_bar points: basis derivatives and speed-factor shape."""

    tau_bar: Any  # (K,) numbers, or an SX column of NLP parameters
    basis: tuple[Any, ...]
    shape: tuple[Any, ...]

    @classmethod
    def make(cls, tau_bar: Any, basis: BasisName) -> _NodeSet:
        tb = tau_bar if isinstance(tau_bar, ca.SX) else np.asarray(tau_bar, dtype=float)
        return cls(tb, tuple(basis_matrix(tb, d, basis) for d in range(4)), _speed_shape(tb))


@dataclass(frozen=True)
class _Boundary:
    """Boundary data entering the coefficient solve (5-29) (floats or CasADi expressions)."""

    p0: Any
    pf: Any
    v0: Any
    vf: Any
    a0: Any
    jerk0: Any
    jerkf: Any


def _coefficients(ops: Any, ainv: NDArray[np.float64], bc: _Boundary, tau_f: Any,
                  basis: BasisName) -> list[Any]:
    """Per-axis coefficient vectors from (5-29): A c = [P0, Pf, tau_f P'0, tau_f P'f,
    tau_f^2 P''0, tau_f^2 P''f (= 0, (5-6)), tau_f^3 P'''0, tau_f^3 P'''f]."""
    coeffs = []
    for k in range(3):
        rhs = [bc.p0[k], bc.pf[k], tau_f * bc.v0[k], tau_f * bc.vf[k], tau_f ** 2 * bc.a0[k], 0.0]
        if basis == "quintic-trig":
            rhs += [tau_f ** 3 * bc.jerk0[k], tau_f ** 3 * bc.jerkf[k]]
        coeffs.append(ops.const(ainv) @ ops.vec(rhs))
    return coeffs


def _profile(ops: Any, nodes: _NodeSet, coeffs: list[Any], tau_f: Any, kappa: Any,
             current: tuple[Any, Any], problem: DockingProblem, smooth_eps: float
             ) -> dict[str, Any]:
    """States, thrusts and time at ``nodes`` by inverse dynamics (5-20)-(5-22).

    Time derivatives of the path p(t) = P(tau(t)) by the chain rule (5-12), with ' = d/dtau:
    v = lam P', a = lam^2 P'' + lam lam' P', j = lam (lam^2 P''' + 3 lam lam' P'' + (lam'^2 +
    lam lam'') P'). Then h = v_xy - c, u = |h|, psi = atan2(h_y, h_x), w = v_z (5-20),
    udot = h.a/u (5-22), r = h x a / u^2, rdot = h x j / u^2 - 2 r udot / u, and the thrusts (5-21).
    """
    big_phi, phi, dphi, ddphi = (ops.const(s) for s in nodes.shape)
    s = 1.0 + kappa * phi
    lam = 1.0 / s
    lam_t = -kappa * dphi / s ** 2 / tau_f
    lam_tt = (-kappa * ddphi / s ** 2 + 2.0 * kappa ** 2 * dphi ** 2 / s ** 3) / tau_f ** 2
    pos, vel, acc, jerk = [], [], [], []
    for c in coeffs:
        d = [ops.const(b) @ c for b in nodes.basis]
        d1, d2, d3 = d[1] / tau_f, d[2] / tau_f ** 2, d[3] / tau_f ** 3
        pos.append(d[0])
        vel.append(lam * d1)
        acc.append(lam ** 2 * d2 + lam * lam_t * d1)
        jerk.append(lam * (lam ** 2 * d3 + 3.0 * lam * lam_t * d2 + (lam_t ** 2 + lam * lam_tt) * d1))
    hx, hy = vel[0] - current[0], vel[1] - current[1]
    u_sq = hx ** 2 + hy ** 2
    u = u_sq ** 0.5
    udot = (hx * acc[0] + hy * acc[1]) / u
    r = (hx * acc[1] - hy * acc[0]) / u_sq
    rdot = (hx * jerk[1] - hy * jerk[0]) / u_sq - 2.0 * r * udot / u
    w, wdot = vel[2], acc[2]
    veh = problem.vehicle
    fx, fz, fn = hydrodynamic_forces(u, w, r, veh, smooth_eps)
    return {
        "t": tau_f * (ops.const(nodes.tau_bar) + kappa * big_phi),
        "lam": lam,
        "pos": pos,
        "psi": ops.atan2(hy, hx),
        "u": u, "w": w, "r": r,
        "Tu": veh.mass_surge_kg * udot - fx,
        "Tw": veh.mass_heave_kg * wdot - fz,
        "Tr": veh.inertia_yaw_kg_m2 * rdot - fn,
    }


# ---------------------------------------------------------------------------------------------
# The NLP, built once per problem structure
# ---------------------------------------------------------------------------------------------
_P_START = 0          # p0 (3), v0 (3), a0 (3)
_P_DOCK = 9           # pf (3), psi_f, u_f, tf
_P_CURRENT = 15       # cx, cy
_P_LIMITS = 17        # Tu_max, Tw_max, Tr_max, r_max
_P_WEIGHTS = 21       # w_energy, w_time
_P_SCALES = 23        # tau scale, jerk scale (start-dock distance)
_P_NFZ = 25           # (x, y, z, radius + margin) per zone


def jerk_orientation(jerk: NDArray[np.float64]) -> tuple[float, float, float]:
    """Magnitude, horizontal orientation (azimuth from north) and vertical orientation (elevation,
    positive down) of a jerk vector: the thesis's parametrisation of the jerk BCs (Table 5.1)."""
    jx, jy, jz = (float(v) for v in jerk)
    return float(np.linalg.norm(jerk)), math.atan2(jy, jx), math.atan2(jz, math.hypot(jx, jy))


class _IdvdNlp:
    """CasADi NLP for one problem structure; boundary data are parameters (warm re-solves)."""

    def __init__(self, problem: DockingProblem, settings: IdvdSettings, n_nodes: int) -> None:
        self.settings = settings
        self.basis = settings.basis
        self.free_time = problem.free_time
        self.free_surge = problem.free_arrival_surge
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
        self.p_checks = _P_NFZ + 4 * self.n_zones
        self.p_nfz_points = self.p_checks + self.n_checks
        self.np = self.p_nfz_points + self.n_zones * self.n_nfz_points
        self.nodes = _NodeSet.make(np.linspace(0.0, 1.0, n_nodes), self.basis)
        self.dense = _NodeSet.make(_DENSE, self.basis)

        z = ca.SX.sym("z", self.nz)
        p = ca.SX.sym("p", self.np)
        ops = _Sym
        coeffs, tau_f, kappa, tf = self._trajectory(ops, z, p, problem)
        cur = (p[_P_CURRENT], p[_P_CURRENT + 1])
        eps = settings.smooth_abs_eps
        # node 0 is fixed by the start data (5-3)/(5-5): a constant, left out of the bounds
        interior = _NodeSet.make(self.nodes.tau_bar[1:], self.basis)
        checks = _NodeSet.make(p[self.p_checks:self.p_nfz_points], self.basis)
        at_nodes = _profile(ops, interior, coeffs, tau_f, kappa, cur, problem, eps)
        at_checks = _profile(ops, checks, coeffs, tau_f, kappa, cur, problem, eps)

        def cost(quadrature_nodes: int) -> Any:
            """(4-9) by Gauss-Legendre quadrature in tau_bar: dt = tau_f dtau_bar / lambda."""
            gl_x, gl_w = np.polynomial.legendre.leggauss(quadrature_nodes)
            at = _profile(ops, _NodeSet.make(0.5 * (gl_x + 1.0), self.basis), coeffs, tau_f,
                          kappa, cur, problem, eps)
            thrust_sq = at["Tu"] ** 2 + at["Tw"] ** 2 + at["Tr"] ** 2
            integral = tau_f * ca.dot(ca.DM(0.5 * gl_w), thrust_sq / at["lam"])
            energy = integral / (tf * p[_P_LIMITS] ** 2)
            return p[_P_WEIGHTS] * energy + p[_P_WEIGHTS + 1] * tf

        objective = cost(settings.quadrature_nodes)

        g, lbg, ubg = [], [], []
        for at, count in ((at_nodes, n_nodes - 1), (at_checks, self.n_checks)):
            for key, k in (("Tu", 0), ("Tw", 1), ("Tr", 2), ("r", 3)):
                g.append(at[key] / p[_P_LIMITS + k])
                lbg.append(-np.ones(count))
                ubg.append(np.ones(count))
            g.append(at["u"])
            lbg.append(np.full(count, settings.min_surge_m_s))
            ubg.append(np.full(count, np.inf))
        for m in range(self.n_zones):
            q = p[_P_NFZ + 4 * m: _P_NFZ + 4 * m + 4]
            first = self.p_nfz_points + m * self.n_nfz_points
            window = basis_matrix(p[first:first + self.n_nfz_points], 0, self.basis)
            pos = [window @ c for c in coeffs]
            dist_sq = (pos[0] - q[0]) ** 2 + (pos[1] - q[1]) ** 2 + (pos[2] - q[2]) ** 2
            g.append(dist_sq / q[3] ** 2 - 1.0)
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
        self.objective = ca.Function("objective", [z, p], [cost(_REPORT_QUADRATURE_NODES)])

        nlp: dict[str, Any] = {"x": z, "p": p}
        self.has_g = settings.constraint_handling != "penalty"
        if self.has_g:
            nlp.update(f=objective, g=g_all)
        else:
            nlp["f"] = objective + penalty
        self._nlp = nlp
        self._solvers: dict[tuple[str, bool], Any] = {}
        self.solver(settings.solver, warm=False)

    def solver(self, name: SolverName, warm: bool) -> Any:
        """The CasADi solver ``name``, built on first use; ``warm`` means it is started from given
        primal and dual values (SQP always takes them; IPOPT ignores the multipliers unless
        ``warm_start_init_point`` is set)."""
        key = (name, warm and name == "ipopt")
        if key not in self._solvers:
            settings = self.settings
            if name == "sqp":
                opts = {"qpsol": "daqp", "qpsol_options": {"error_on_fail": False,
                                                          "daqp": {"primal_tol": 1e-10}},
                        "hessian_approximation": "exact", "convexify_strategy": "eigen-clip",
                        # sqpmethod's default of 3 backtracks can stop it with no status at all
                        "max_iter_ls": 10, "tol_pr": settings.sqp_tolerance,
                        "tol_du": settings.sqp_tolerance, "max_iter": settings.sqp_max_iterations,
                        "print_header": False, "print_iteration": False, "print_status": False,
                        "print_time": False, "error_on_fail": False}
                self._solvers[key] = ca.nlpsol("idvd_sqp", "sqpmethod", self._nlp, opts)
            else:
                opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                        "ipopt.tol": settings.ipopt_tolerance,
                        "ipopt.max_iter": settings.ipopt_max_iterations,
                        "ipopt.max_wall_time": settings.ipopt_max_wall_time_s}
                if key[1]:
                    opts.update({"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-6,
                                 "ipopt.warm_start_bound_push": 1e-9,
                                 "ipopt.warm_start_mult_bound_push": 1e-9})
                self._solvers[key] = ca.nlpsol("idvd_ipopt", "ipopt", self._nlp, opts)
        return self._solvers[key]

    def _trajectory(self, ops: Any, z: Any, p: Any, problem: DockingProblem
                    ) -> tuple[list[Any], Any, Any, Any]:
        """Coefficients, tau_f, kappa and tf for decision vector z and parameters p."""
        tau_f = z[0] * p[_P_SCALES]
        if self.free_time:
            kappa, tf = 0.0 * tau_f, tau_f
        else:
            tf = p[_P_DOCK + 5]
            kappa = speed_factor_kappa(tau_f, tf)
        psi_f = p[_P_DOCK + 3]
        uf = z[self.names.index("arrival_surge")] if self.free_surge else p[_P_DOCK + 4]
        vf = [uf * ops.cos(psi_f) + p[_P_CURRENT], uf * ops.sin(psi_f) + p[_P_CURRENT + 1], 0.0]
        jerk0 = jerkf = [0.0, 0.0, 0.0]
        if self.basis == "quintic-trig":
            # scaled jerks: tau_f^3 P'''(end) / L, L the start-dock distance, enter (5-29) linearly
            js = p[_P_SCALES + 1] / tau_f ** 3
            jerk0 = [z[1] * js, z[2] * js, z[3] * js]
            jerkf = [z[4] * js, z[5] * js, z[6] * js]
        bc = _Boundary(p0=[p[i] for i in range(0, 3)], pf=[p[_P_DOCK + i] for i in range(3)],
                       v0=[p[i] for i in range(3, 6)], vf=vf, a0=[p[i] for i in range(6, 9)],
                       jerk0=jerk0, jerkf=jerkf)
        return _coefficients(ops, self.ainv, bc, tau_f, self.basis), tau_f, kappa, tf


@dataclass(frozen=True)
class _Checks:
    """Where the NLP checks bounds between nodes and no-fly zones: tau_bar points (NLP parameters)
    placed from the previous iterate, and each sphere's inflation for the chords between them."""

    bound_tau: NDArray[np.float64]   # (bound_check_points,)
    nfz_tau: NDArray[np.float64]     # (zones, nfz_points_per_zone)
    nfz_margin: NDArray[np.float64]  # (zones,) m
    # Tu Tw Tr r: 0.1 % inside the bounds, so a peak that moves a little between passes stays
    # within them (one pass fewer on S1, two on S3, for 0.03 % of S3's arrival time)
    bound_scale: NDArray[np.float64] = field(default_factory=lambda: np.full(4, 1.0 - 1e-3))

    @classmethod
    def placeholder(cls, nlp: _IdvdNlp) -> _Checks:
        """Evenly spread points, for evaluating a guess before checks are placed from it."""
        spread = np.linspace(0.0, 1.0, max(nlp.n_checks, nlp.n_nfz_points))
        return cls(spread[:nlp.n_checks], np.tile(spread[:nlp.n_nfz_points], (nlp.n_zones, 1)),
                   np.zeros(nlp.n_zones))


def _jerk_scale(problem: DockingProblem) -> float:
    """L of the scaled jerk variables P''' tau_f^3 / L: the start-dock distance (>= 1 m)."""
    return max(problem.straight_distance_m, 1.0)


def _parameters(problem: DockingProblem, nlp: _IdvdNlp, tau_scale: float, checks: _Checks
                ) -> NDArray[np.float64]:
    """The NLP's parameter vector: boundary data, bounds (times the checks' tightening), scales,
    zones and check points."""
    x0 = problem.start
    psi0, u0, w0, r0 = x0[3], x0[4], x0[5], x0[6]
    cx, cy = problem.current.north, problem.current.east
    udot0, wdot0, _ = problem.start_accelerations()
    v0 = [u0 * np.cos(psi0) + cx, u0 * np.sin(psi0) + cy, w0]
    # (5-5): acceleration of the path at the start from (3-17)
    a0 = [udot0 * np.cos(psi0) - u0 * r0 * np.sin(psi0),
          udot0 * np.sin(psi0) + u0 * r0 * np.cos(psi0), wdot0]
    lim = problem.limits
    tf = problem.arrival_time_s if problem.arrival_time_s is not None else 0.0
    uf = problem.arrival_surge_m_s if problem.arrival_surge_m_s is not None else 0.0
    jerk_scale = _jerk_scale(problem)
    p = [*x0[:3], *v0, *a0, *problem.dock_position, problem.arrival_heading_rad, uf, tf, cx, cy,
         *(checks.bound_scale * [lim.surge_thrust_n, lim.heave_thrust_n, lim.yaw_moment_nm,
                                 lim.yaw_rate_rad_s]),
         problem.objective.energy_weight, problem.objective.time_weight, tau_scale, jerk_scale]
    for zone, margin in zip(problem.no_fly_zones, checks.nfz_margin):
        p += [zone.north_m, zone.east_m, zone.depth_m, zone.radius_m + margin]
    return np.concatenate([p, checks.bound_tau, checks.nfz_tau.ravel()])


_DENSE = np.linspace(0.0, 1.0, 1001)  # tau_bar grid of the checks between NLP points
_REPORT_QUADRATURE_NODES = 80  # Gauss-Legendre nodes of a result's reported cost


def _place_checks(problem: DockingProblem, nlp: _IdvdNlp, profile: dict[str, Any],
                  peaks: _Peaks, settings: IdvdSettings) -> _Checks:
    """Check points for the next solve from the dense ``profile`` of the current iterate and its
    bound ``peaks``.

    Bounds: the highest local peaks of |Tu|, |Tw|, |Tr|, |r| over their bounds (a semi-infinite
    constraint handled by exchange: the checks follow the peaks from solve to solve). No-fly
    zones: ``nfz_points_per_zone`` points spread over the stretch of path within
    ``nfz_window_margin_m`` of each sphere (around the closest approach if none is), each sphere
    inflated by the sagitta R - sqrt(R^2 - s^2/4) of the longest chord s between its points
    (times 1.5, as the path moves during the solve).
    """
    order = np.argsort(-peaks.ratio, kind="stable")
    chosen = list(dict.fromkeys(peaks.tau[order].tolist()))[:nlp.n_checks]
    filler = np.linspace(0.0, 1.0, nlp.n_checks + 2)[1:-1]
    bound_tau = np.sort(np.concatenate([chosen, filler[len(chosen):]]))

    pos = np.stack(profile["pos"], axis=1)
    nfz_tau = np.zeros((nlp.n_zones, nlp.n_nfz_points))
    margins = np.zeros(nlp.n_zones)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pos, axis=0), axis=1))])
    for m, zone in enumerate(problem.no_fly_zones):
        gap = np.linalg.norm(pos - zone.center, axis=1) - zone.radius_m
        near = np.flatnonzero(gap < settings.nfz_window_margin_m)
        if near.size:
            s0, s1 = arc[near[0]], arc[near[-1]]
        else:
            s0 = s1 = arc[int(np.argmin(gap))]
        s0 = max(s0 - settings.nfz_window_margin_m, 0.0)
        s1 = min(s1 + settings.nfz_window_margin_m, arc[-1])
        window = np.linspace(s0, s1, nlp.n_nfz_points)
        nfz_tau[m] = np.interp(window, arc, _DENSE)
        half = min(1.5 * (s1 - s0) / (nlp.n_nfz_points - 1) / 2.0, zone.radius_m)
        margins[m] = zone.radius_m - math.sqrt(zone.radius_m ** 2 - half ** 2)
    return _Checks(bound_tau, nfz_tau, margins)


_BOUNDED = ("Tu", "Tw", "Tr", "r")


def _bound_vector(problem: DockingProblem) -> NDArray[np.float64]:
    return np.append(problem.thrust_limits, problem.limits.yaw_rate_rad_s)


@dataclass(frozen=True)
class _Peaks:
    """Local maxima of |Tu|, |Tw|, |Tr|, |r| between the start and the dock."""

    tau: NDArray[np.float64]     # tau_bar of each peak
    ratio: NDArray[np.float64]   # |value| / bound there
    quantity: NDArray[np.int64]  # index into _BOUNDED


def _bound_peaks(problem: DockingProblem, profile: dict[str, Any],
                 at: Callable[[NDArray[np.float64]], dict[str, Any]]) -> _Peaks:
    """The dense ``profile``'s local maxima, each moved to the vertex of the parabola through its
    three samples and evaluated there with ``at`` (a peak can sit between dense samples, just
    beside a check point that holds it at the bound)."""
    h = _DENSE[1] - _DENSE[0]
    taus, quantity = [], []
    for q, name in enumerate(_BOUNDED):
        row = np.abs(profile[name])
        i = np.flatnonzero((row[1:-1] > row[:-2]) & (row[1:-1] >= row[2:])) + 1
        curvature = np.minimum(row[i - 1] - 2.0 * row[i] + row[i + 1], -1e-300)
        taus += [_DENSE[i] + h * 0.5 * (row[i - 1] - row[i + 1]) / curvature]
        quantity += [np.full(i.size, q)]
        if row[-1] > row[-2]:
            taus += [np.ones(1)]
            quantity += [np.full(1, q)]
    tau = np.clip(np.concatenate(taus), 0.0, 1.0)
    which = np.concatenate(quantity).astype(np.int64)
    if tau.size == 0:
        return _Peaks(tau, np.zeros(0), which)
    exact = at(tau)
    values = np.abs(np.stack([np.atleast_1d(exact[name]) for name in _BOUNDED]))
    ratio = values[which, np.arange(tau.size)] / _bound_vector(problem)[which]
    return _Peaks(tau, ratio, which)


def _dense_check(problem: DockingProblem, profile: dict[str, Any], peaks: _Peaks
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Peaks of |Tu|, |Tw|, |Tr|, |r| over their bounds after the start, and how deep the path
    enters each no-fly zone (m, <= 0 outside)."""
    excess = np.array([np.max(np.abs(profile[k][1:])) for k in _BOUNDED]) / _bound_vector(problem)
    np.maximum.at(excess, peaks.quantity, peaks.ratio)
    pos = np.stack(profile["pos"], axis=1)
    depth = np.array([zone.radius_m - np.min(np.linalg.norm(pos - zone.center, axis=1))
                      for zone in problem.no_fly_zones])
    return excess, depth


def _violations(excess: NDArray[np.float64], depth: NDArray[np.float64],
                rel_tol: float = 1e-6, nfz_tol_m: float = 1e-6) -> str:
    """The findings of ``_dense_check`` in words ("" if nothing is violated)."""
    out = [f"{name} exceeds its bound by {100 * (e - 1):.3f} %"
           for name, e in zip(_BOUNDED, excess) if e > 1.0 + rel_tol]
    out += [f"the path enters a no-fly zone by {d:.3f} m" for d in depth if d > nfz_tol_m]
    return "; ".join(out)


@dataclass(frozen=True)
class _WarmStart:
    key: tuple[Any, ...]
    z: NDArray[np.float64]
    tau_scale: float
    lam_g: NDArray[np.float64] | None
    lam_x: NDArray[np.float64]
    checks: _Checks  # the check points this solution was solved with
    jerk_scale: float  # of the problem it solved


def _carried_over(ws: _WarmStart, problem: DockingProblem, nlp: _IdvdNlp, tau_scale: float
                  ) -> NDArray[np.float64]:
    """A previous solution's decision vector as the guess for ``problem`` (a replan from a later
    start, often to a moved dock), in the new problem's scaling.

    tau_f keeps its fraction of a fixed arrival time (or, with a free one, its ratio to the
    jerk scale L, the start-dock distance), and the end jerks P''' keep their physical values
    (the variables are P''' tau_f^3 / L). Carrying the raw vector over kept the old tau_f (120 s
    of virtual arc for an 80 s replan) and made SQP's first steps overshoot.
    """
    z = ws.z.copy()
    jerk_scale = _jerk_scale(problem)
    tau_f_old = z[0] * ws.tau_scale
    if problem.free_time:
        z[0] = tau_f_old * jerk_scale / ws.jerk_scale / tau_scale
    tau_f = z[0] * tau_scale
    jerks = [i for i, name in enumerate(nlp.names) if name.startswith("jerk")]
    z[jerks] *= ws.jerk_scale / jerk_scale * (tau_f / tau_f_old) ** 3
    return z


class IdvdGenerator:
    """The IDVD trajectory generator. NLPs are built on first use per problem structure and reused,
    so re-planning from a new start or dock is a warm re-solve.

    Examples
    --------
    >>> gen = IdvdGenerator()
    >>> result = gen.solve(problem)               # doctest: +SKIP
    >>> again = gen.solve(moved, warm_start=result)  # doctest: +SKIP
    """

    method = "idvd"

    def __init__(self, settings: IdvdSettings | None = None, nodes: int | None = None) -> None:
        self.settings = settings or IdvdSettings()
        self.nodes_override = nodes
        self._nlps: dict[tuple[Any, ...], _IdvdNlp] = {}

    # -- structure ---------------------------------------------------------------------------
    def _n_nodes(self, problem: DockingProblem) -> int:
        return self.nodes_override or self.settings.nodes_for(problem)

    def _key(self, problem: DockingProblem) -> tuple[Any, ...]:
        return (problem.vehicle, problem.free_time, problem.free_arrival_surge,
                len(problem.no_fly_zones), self._n_nodes(problem))

    def nlp_for(self, problem: DockingProblem, *, fallback: bool = False) -> _IdvdNlp:
        """The NLP of ``problem``'s structure (built on first use, with the configured solver).
        ``fallback`` also builds the fallback solver now, for cold and warm starts (about 0.5 s
        each on S5), so an online plan whose SQP fails does not wait for its build."""
        key = self._key(problem)
        if key not in self._nlps:
            self._nlps[key] = _IdvdNlp(problem, self.settings, self._n_nodes(problem))
        nlp = self._nlps[key]
        if fallback and self.settings.fallback_solver is not None:
            for warm in (False, True):
                nlp.solver(self.settings.fallback_solver, warm=warm)
        return nlp

    def n_decision_variables(self, problem: DockingProblem) -> int:
        return self.nlp_for(problem).nz

    # -- solving -----------------------------------------------------------------------------
    def _initial_guess(self, problem: DockingProblem, nlp: _IdvdNlp) -> tuple[NDArray, float]:
        z0 = np.zeros(nlp.nz)
        along = problem.dock_position[:2] - problem.start[:2]
        if problem.free_time:
            v0 = np.hypot(problem.start[4], problem.start[5])
            tau_scale = problem.straight_distance_m / max(v0, 0.5)
            z0[0] = 1.0
        else:
            # where the fixed-time optima lie (S1, S2, S5 and S5's online plans): tau_f / tf
            # 0.19-0.24 and both scaled end jerks 59-68 along the start-dock direction (S1: 3 SQP
            # iterations from here, 8 from tau_f = tf and small jerks)
            tau_scale = float(problem.arrival_time_s)
            z0[0] = self.settings.guess_tau_f_fraction
        if nlp.basis == "quintic-trig":
            if problem.free_time or not np.linalg.norm(along) > 0.0:
                z0[1:7] = 0.01  # a small jerk, as the thesis's guesses (Table 5.1)
            else:
                z0[1:4] = z0[4:7] = self.settings.guess_end_jerk * np.append(
                    along / np.linalg.norm(along), 0.0)
        if nlp.free_surge:
            z0[-1] = float(np.clip(problem.start[4], self.settings.min_surge_m_s,
                                   self.settings.max_arrival_surge_m_s))
        return z0, tau_scale

    def _bounds(self, problem: DockingProblem, nlp: _IdvdNlp, tau_scale: float
                ) -> tuple[NDArray, NDArray]:
        lbx = np.full(nlp.nz, -np.inf)
        ubx = np.full(nlp.nz, np.inf)
        if problem.free_time:
            # tf = tau_f: an average ground speed between 5 m/s and 1/20 of the guess
            lbx[0] = problem.straight_distance_m / 5.0 / tau_scale
            ubx[0] = 20.0
        else:
            tf = float(problem.arrival_time_s)
            # 1 + kappa phi > 0 needs kappa > -1, i.e. tau_f < tf / (1 - 8/15)
            lbx[0] = 0.02 * tf / tau_scale
            ubx[0] = 0.95 * tf / (1.0 - _SHAPE_INTEGRAL) / tau_scale
        if nlp.free_surge:
            lbx[-1] = self.settings.min_surge_m_s
            ubx[-1] = self.settings.max_arrival_surge_m_s
        return lbx, ubx

    def solve(self, problem: DockingProblem, warm_start: TrajectoryResult | None = None
              ) -> TrajectoryResult:
        """Plan a docking trajectory.

        Parameters
        ----------
        problem : the docking problem (7-state BCs; a 10-state problem is planned with the same
            reference functions, and its thrust-rate limits are left to evaluation).
        warm_start : a previous result of this generator for a problem of the same structure; its
            decision vector (and multipliers) seed the solve.

        Returns
        -------
        TrajectoryResult with ``sample`` evaluating the analytic trajectory at any time;
        ``solve_time_s`` is the wall time of the whole call (all passes and checks).
        """
        nlp = self.nlp_for(problem)
        wall = time.perf_counter()
        key = self._key(problem)
        z0, tau_scale = self._initial_guess(problem, nlp)
        lam_g0 = lam_x0 = None
        ws = warm_start.warm_start if warm_start is not None else None
        if isinstance(ws, _WarmStart) and ws.key == key:
            z0, lam_g0, lam_x0 = _carried_over(ws, problem, nlp, tau_scale), ws.lam_g, ws.lam_x
        lbx, ubx = self._bounds(problem, nlp, tau_scale)
        z0 = np.clip(z0, lbx, ubx)
        p = _parameters(problem, nlp, tau_scale, _Checks.placeholder(nlp))
        dense, peaks = self._dense_profile_and_peaks(problem, nlp, z0, p)
        checks = _place_checks(problem, nlp, dense, peaks, self.settings)
        iterations, problems, moved_checks = 0, "", False
        # Bounds and zones hold at the NLP's points; between them a peak can rise higher. Each
        # pass re-places the check points at the peaks and zone passages of the last solution and
        # re-solves warm, until the dense check passes (the thesis checks nodes only).
        for _ in range(self.settings.check_passes + 1):
            p = _parameters(problem, nlp, tau_scale, checks)
            args: dict[str, Any] = {"x0": z0, "p": p, "lbx": lbx, "ubx": ubx}
            if lam_x0 is not None:
                args["lam_x0"] = lam_x0
            if nlp.has_g:
                args.update(lbg=nlp.lbg, ubg=nlp.ubg)
                if lam_g0 is not None:
                    args["lam_g0"] = lam_g0
            sol, stats, used = self._run_solvers(nlp, args)
            iterations += int(stats.get("iter_count", 0))
            z0 = np.asarray(sol["x"], dtype=float).ravel()
            lam_g0 = np.asarray(sol["lam_g"], dtype=float).ravel() if nlp.has_g else None
            lam_x0 = np.asarray(sol["lam_x"], dtype=float).ravel()
            solved = bool(stats.get("success", False)) and bool(np.all(np.isfinite(z0)))
            dense, peaks = self._dense_profile_and_peaks(problem, nlp, z0, p)
            excess, depth = _dense_check(problem, dense, peaks)
            problems = _violations(excess, depth)
            if not solved or not problems:
                break
            # a bound still exceeded with the checks at its peaks is active on a whole arc, where
            # every interval between nodes bulges: tighten it there by the excess
            scale = checks.bound_scale
            if moved_checks:
                scale = scale / np.maximum(excess, 1.0) ** 1.5
            checks = dataclasses.replace(_place_checks(problem, nlp, dense, peaks, self.settings),
                                         bound_scale=scale)
            moved_checks = True
        status = str(stats.get("return_status", "unknown"))
        if not solved:
            message = f"solver did not converge: {status} ({used})"
        elif problems:
            message = (f"{problems} between the NLP's points after "
                       f"{self.settings.check_passes} check passes ({used})")
        else:
            message = f"converged ({used})"
        reported = p.copy()  # the cost (4-9) is normalised by the true surge bound, not the held one
        reported[_P_LIMITS:_P_LIMITS + 4] = _bound_vector(problem)
        return self._result(problem, nlp, z0, reported, solved and not problems, status, message,
                            time.perf_counter() - wall, iterations,
                            _WarmStart(key, z0, tau_scale, lam_g0, lam_x0, checks,
                                       _jerk_scale(problem)))

    def _dense_profile_and_peaks(self, problem: DockingProblem, nlp: _IdvdNlp,
                                 z: NDArray[np.float64], p: NDArray[np.float64]
                                 ) -> tuple[dict[str, Any], _Peaks]:
        dense = self._dense_profile(problem, nlp, z, p)
        peaks = _bound_peaks(problem, dense,
                             lambda tau: self._dense_profile(problem, nlp, z, p, tau))
        return dense, peaks

    def _dense_profile(self, problem: DockingProblem, nlp: _IdvdNlp, z: NDArray[np.float64],
                       p: NDArray[np.float64],
                       tau_bar: NDArray[np.float64] | _NodeSet | None = None) -> dict[str, Any]:
        """The trajectory of decision vector z (numbers) at ``tau_bar`` (default: the dense
        check grid)."""
        coeffs, tau_f, kappa, _ = nlp._trajectory(_Num, z, p, problem)
        cur = (problem.current.north, problem.current.east)
        if tau_bar is None:
            nodes = nlp.dense
        else:
            nodes = tau_bar if isinstance(tau_bar, _NodeSet) else _NodeSet.make(tau_bar, nlp.basis)
        return _profile(_Num, nodes, coeffs, float(tau_f), float(kappa), cur, problem, 0.0)

    def _run_solvers(self, nlp: _IdvdNlp, args: dict[str, Any]
                     ) -> tuple[dict[str, Any], dict[str, Any], str]:
        """Solve with the configured solver, then with the fallback from the same start if the
        first did not converge. Returns the solution, its stats and which solver gave it."""
        names = [self.settings.solver]
        if self.settings.fallback_solver not in (None, self.settings.solver):
            names.append(self.settings.fallback_solver)
        failed = []
        for name in names:
            solver = nlp.solver(name, warm="lam_x0" in args)
            sol = solver(**args)
            try:
                stats = solver.stats()
            except RuntimeError:  # sqpmethod leaves no status when its line search gives up
                stats = {"return_status": "no_status", "success": False}
            if stats.get("success", False) and np.all(np.isfinite(np.asarray(sol["x"]))):
                break
            status = stats.get("return_status", "unknown")
            if status == "Solve_Succeeded":  # sqpmethod can say so with success false
                status = f"no success after {stats.get('iter_count', '?')} iterations"
            failed.append(f"{name} returned {status}")
        if not failed:
            used = name
        elif len(failed) < len(names):
            used = f"{name}; {', '.join(failed)}"
        else:
            used = ", ".join(failed)
        return sol, stats, used

    def _result(self, problem: DockingProblem, nlp: _IdvdNlp, z: NDArray, p: NDArray,
                success: bool, status: str, message: str, solve_time: float, iterations: int,
                warm: _WarmStart) -> TrajectoryResult:
        cost = float(nlp.objective(z, p))
        success = success and bool(np.isfinite(cost))
        _, tau_f, kappa, _ = nlp._trajectory(_Num, z, p, problem)
        tau_f, kappa = float(tau_f), float(kappa)
        psi0 = float(problem.start[3])

        def evaluate(tau_bar: NDArray[np.float64] | _NodeSet) -> tuple[NDArray, NDArray, NDArray]:
            prof = self._dense_profile(problem, nlp, z, p, tau_bar)
            psi = np.unwrap(np.atleast_1d(prof["psi"]))
            psi += 2.0 * np.pi * np.round((psi0 - psi[0]) / (2.0 * np.pi))
            x = _Num.stack([*prof["pos"], psi, prof["u"], prof["w"], prof["r"]])
            u = _Num.stack([prof["Tu"], prof["Tw"], prof["Tr"]])
            return np.atleast_1d(prof["t"]), x, u

        def sample(t: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
            tb = virtual_arc_of_time(np.concatenate([[0.0], np.atleast_1d(t)]), tau_f, kappa)
            _, x, u = evaluate(tb)  # includes t = 0 so the heading unwraps from psi0
            return x[1:], u[1:]

        t, x, u = evaluate(nlp.nodes)
        decision = dict(zip(nlp.names, z.tolist()))
        decision["tau_f"] = tau_f
        decision["kappa"] = kappa
        for end in ("jerk0", "jerkf"):
            if f"{end}_x" in decision:
                jerk = np.array([decision[f"{end}_{c}"] for c in "xyz"]) * float(
                    p[_P_SCALES + 1]) / tau_f ** 3
                decision.update(zip((f"{end}_{c}" for c in "xyz"), jerk.tolist()))
                decision.update(zip((f"{end}_magnitude", f"{end}_azimuth", f"{end}_elevation"),
                                    jerk_orientation(jerk)))
        return TrajectoryResult(
            success=success, status=status, message=message, method=self.method, t=t, x=x, u=u,
            cost=cost, solve_time_s=solve_time, iterations=iterations,
            n_decision_variables=nlp.nz, sample=sample, decision=decision, warm_start=warm)

    def penalty(self, problem: DockingProblem, result: TrajectoryResult) -> float:
        """The penalty (5-24) of a result of this generator: weighted squared violations of the
        thrust, yaw-rate, surge and no-fly-zone bounds at the NLP's points."""
        ws = result.warm_start
        nlp = self.nlp_for(problem)
        return float(nlp.penalty(ws.z, _parameters(problem, nlp, ws.tau_scale, ws.checks)))
