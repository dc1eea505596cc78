"""The pseudospectral trajectory generators (thesis chapter 4) behind the generator interface.

``PseudospectralGenerator("lgl" | "cgl" | "lgr-hp", settings)`` solves a :class:`DockingProblem`
(7- or 10-state, fixed or free tf, with no-fly zones) and returns a :class:`TrajectoryResult`
whose ``diagnostics`` carry the guess used, the mesh (and for hp its history), the NLP size, the
costates from the multipliers and the post-optimality report of :mod:`..optimality`.

NLPs are cached per (grid, problem structure); the hp method caches each mesh it visits, so a
repeated solve of the same problem, or a re-plan warm-started from a previous result (which starts
from that result's final mesh), builds nothing.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from ..config import SPEED_M_S, default_config_dir, load_settings
from ..evaluation import constraint_violations
from ..model import equilibrium_thrust, wrap_angle
from ..optimality import post_optimality
from ..problem import DockingProblem
from ..result import TrajectoryResult
from .grid import Grid
from .mesh import MeshSettings, interval_errors, refine
from .transcription import PsNlp, Structure

if TYPE_CHECKING:
    from ..idvd import IdvdGenerator

FloatArray = NDArray[np.float64]
#: s -> (states (nx, K), controls (3, K)) of the formulation, s = t / tf in [0, 1]
Trajectory = Callable[[FloatArray], tuple[FloatArray, FloatArray]]
METHODS = ("lgl", "cgl", "lgr-hp")


@dataclass(frozen=True)
class PseudospectralSettings:
    """Settings of the PS generators (``config/generators/pseudospectral.yaml``, section
    ``pseudospectral``)."""

    lgl_nodes: int = field(default=50, metadata={"min": 3, "max": 400})
    cgl_nodes: int = field(default=50, metadata={"min": 3, "max": 400})
    guess: Literal["idvd", "straight"] = "idvd"
    nfz_points_per_gap: int = field(default=2, metadata={"min": 0, "max": 50})
    nfz_min_checks: int = field(default=300, metadata={"min": 2, "max": 100000})
    nfz_tightening_passes: int = field(default=2, metadata={"min": 0, "max": 10})
    min_arrival_surge_m_s: float = field(default=0.05, metadata=SPEED_M_S("positive"))
    max_arrival_surge_m_s: float = field(default=2.0, metadata=SPEED_M_S("positive"))
    free_time_min_fraction: float = field(default=0.3, metadata={"gt": 0.0, "lt": 1.0})
    free_time_max_fraction: float = field(default=3.0, metadata={"gt": 1.0})
    tolerance: float = field(default=1.0e-8, metadata={"gt": 0.0, "lt": 1.0})
    max_iterations: int = field(default=1000, metadata={"min": 1})
    hessian: Literal["exact", "limited-memory"] = "exact"
    linear_solver: Literal["mumps"] = "mumps"
    mu_strategy: Literal["adaptive", "monotone"] = "adaptive"
    mu_oracle: Literal["quality-function", "probing", "loqo"] = "quality-function"
    mu_oracle_hp: Literal["quality-function", "probing", "loqo"] = "probing"
    fast_steps_hp: bool = True
    warm_duals_between_meshes: bool = True
    smooth_abs_eps: float = field(default=1.0e-8, metadata={"min": 0.0})
    hp_initial_intervals: int = field(default=2, metadata={"min": 1, "max": 100})
    hp_initial_intervals_nfz: int = field(default=20, metadata={"min": 1, "max": 100})
    hp_initial_degree: int = field(default=4, metadata={"min": 2, "max": 30})
    hp_min_degree: int = field(default=4, metadata={"min": 2, "max": 30})
    hp_max_degree: int = field(default=12, metadata={"min": 3, "max": 40})
    hp_tolerance: float = field(default=1.0e-6, metadata={"gt": 0.0, "lt": 1.0})
    hp_error_estimate: Literal["residual", "integrated"] = "integrated"
    hp_max_mesh_iterations: int = field(default=10, metadata={"min": 1, "max": 50})
    hp_degree_increment: int = field(default=1, metadata={"min": 0, "max": 10})
    hp_subdivision_factor: int = field(default=2, metadata={"min": 1, "max": 10})
    hp_max_curvature_ratio: float = field(default=2.0, metadata={"gt": 1.0})
    hp_max_subintervals: int = field(default=4, metadata={"min": 2, "max": 20})
    hp_keep_points_on_split: bool = True
    hp_min_time_energy_weight: float = field(default=1.0e-3, metadata={"min": 0.0, "max": 1.0})
    dense_check_points: int = field(default=2001, metadata={"min": 2, "max": 1000000})
    dense_bound_tolerance: float = field(default=1.0e-4, metadata={"min": 0.0})
    check_tolerance_global: float = field(default=5.0e-2, metadata={"gt": 0.0})
    check_tolerance_hp: float = field(default=5.0e-3, metadata={"gt": 0.0})

    @classmethod
    def load(cls, config_dir: Path | None = None) -> PseudospectralSettings:
        """Settings from ``<config_dir>/generators/pseudospectral.yaml``."""
        directory = config_dir if config_dir is not None else default_config_dir()
        return load_settings(
            cls, Path(directory) / "generators" / "pseudospectral.yaml", "pseudospectral"
        )

    def mesh(self) -> MeshSettings:
        return MeshSettings(
            self.hp_tolerance,
            self.hp_max_mesh_iterations,
            self.hp_min_degree,
            self.hp_max_degree,
            self.hp_degree_increment,
            self.hp_subdivision_factor,
            self.hp_max_curvature_ratio,
            self.hp_max_subintervals,
            self.hp_keep_points_on_split,
        )

    def ipopt_options(self, hp: bool = False) -> dict[str, Any]:
        """IPOPT options of the global methods, or of the hp meshes (``hp``: its mu oracle and,
        with ``fast_steps_hp``, KKT solves taken as they come: no residual check, no forced
        iterative refinement)."""
        fast = hp and self.fast_steps_hp
        return {
            "ipopt.print_level": 0,
            "print_time": False,
            "ipopt.sb": "yes",
            "ipopt.tol": self.tolerance,
            "ipopt.max_iter": self.max_iterations,
            "ipopt.linear_solver": self.linear_solver,
            "ipopt.hessian_approximation": self.hessian,
            "ipopt.mu_strategy": self.mu_strategy,
            "ipopt.mu_oracle": self.mu_oracle_hp if hp else self.mu_oracle,
            **(
                {"ipopt.fast_step_computation": "yes", "ipopt.min_refinement_steps": 0}
                if fast
                else {}
            ),
        }


@dataclass(frozen=True)
class _Solution:
    """One NLP solution on a grid (physical units)."""

    grid: Grid
    x: FloatArray  # (nx, ns)
    u: FloatArray  # (3, nc)
    tf: float
    z: FloatArray
    lam_g: FloatArray
    lam_x: FloatArray
    p: FloatArray
    stats: dict[str, Any]
    seconds: float
    nlp: PsNlp

    def trajectory(self) -> Trajectory:
        def at(s: FloatArray) -> tuple[FloatArray, FloatArray]:
            s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, 1.0)
            return (
                self.x @ self.grid.state_interpolation(s).T,
                self.u @ self.grid.control_interpolation(s).T,
            )

        return at


@dataclass(frozen=True)
class _Warm:
    """What a result of this generator hands back to warm-start a re-plan."""

    method: str
    structure: Structure
    solution: _Solution


class PseudospectralGenerator:
    """LGL / CGL global pseudospectral and hp-adaptive LGR generators.

    Parameters
    ----------
    method : ``"lgl"``, ``"cgl"`` or ``"lgr-hp"``.
    settings : see :class:`PseudospectralSettings`.
    nodes : N of the global methods (overrides the settings); ignored by ``lgr-hp``.
    tolerance : eps_d of the hp method (overrides ``hp_tolerance``).
    mesh_iterations : maximum hp mesh iterations (overrides ``hp_max_mesh_iterations``).
    guess : ``"idvd"`` or ``"straight"`` (overrides ``guess``).
    config_dir : where the IDVD settings for the guess are read.
    """

    def __init__(
        self,
        method: str,
        settings: PseudospectralSettings | None = None,
        nodes: int | None = None,
        *,
        tolerance: float | None = None,
        mesh_iterations: int | None = None,
        guess: str | None = None,
        config_dir: Path | None = None,
    ) -> None:
        if method not in METHODS:
            raise ValueError(f"unknown pseudospectral method {method!r}; known: {METHODS}")
        settings = settings or PseudospectralSettings()
        changes: dict[str, Any] = {}
        if tolerance is not None:
            changes["hp_tolerance"] = float(tolerance)
        if mesh_iterations is not None:
            changes["hp_max_mesh_iterations"] = int(mesh_iterations)
        if guess is not None:
            if guess not in ("idvd", "straight"):
                raise ValueError(f"guess must be idvd or straight, got {guess!r}")
            changes["guess"] = guess
        if nodes is not None and method != "lgr-hp":
            changes["lgl_nodes" if method == "lgl" else "cgl_nodes"] = int(nodes)
        self.method = method
        self.settings = dataclasses.replace(settings, **changes)
        self.config_dir = config_dir
        self._nlps: dict[tuple[Any, ...], PsNlp] = {}
        self._idvd: IdvdGenerator | None = None

    # -- structure ----------------------------------------------------------------------------
    @property
    def hp(self) -> bool:
        return self.method == "lgr-hp"

    def initial_grid(self, problem: DockingProblem | None = None) -> Grid:
        """The first mesh: hp-(K, N) for lgr-hp (K larger with no-fly zones, whose spheres a
        coarse mesh cannot steer around), the N + 1 nodes for lgl/cgl."""
        s = self.settings
        if self.hp:
            nfz = problem is not None and bool(problem.no_fly_zones)
            k = s.hp_initial_intervals_nfz if nfz else s.hp_initial_intervals
            return Grid.radau(np.linspace(0.0, 1.0, k + 1), (s.hp_initial_degree,) * k)
        n = s.lgl_nodes if self.method == "lgl" else s.cgl_nodes
        return Grid.global_nodes(self.method, n)  # type: ignore[arg-type]

    def _structure(self, problem: DockingProblem) -> Structure:
        s = self.settings
        if self.hp:  # state points plus enough between them on coarse intervals
            return Structure.of(problem, 0, 1.0 / s.nfz_min_checks, s.smooth_abs_eps)
        return Structure.of(problem, s.nfz_points_per_gap, 1.0, s.smooth_abs_eps)

    def _nlp(
        self, grid: Grid, structure: Structure, warm: tuple[bool, ...] = (False, True)
    ) -> tuple[PsNlp, float]:
        """The NLP of (grid, structure) with its cold and/or warm IPOPT (``warm``) built, and the
        seconds spent building (an hp mesh after the first is only ever solved warm, so each
        IPOPT instance is built when a solve first needs it)."""
        key = (grid.key, structure)
        start = time.perf_counter()
        nlp = self._nlps.get(key)
        if nlp is None:
            nlp = self._nlps[key] = PsNlp(grid, structure, self.settings.ipopt_options(self.hp))
        elif all(nlp.has_solver(w) for w in warm):
            return nlp, 0.0
        for w in warm:
            _ = nlp.warm_solver if w else nlp.solver
        return nlp, time.perf_counter() - start

    def nlp_for(self, problem: DockingProblem) -> PsNlp:
        """The NLP of the initial grid with its solvers (built on first use)."""
        return self._nlp(self.initial_grid(problem), self._structure(problem))[0]

    def prepare(self, problem: DockingProblem) -> None:
        """Build everything a first solve of ``problem``'s structure needs: the initial grid's NLP
        with its cold and warm IPOPT and, with the IDVD initial guess, IDVD's NLP and fallback.
        The hp meshes after the first depend on the solution; each is built when reached."""
        self.nlp_for(problem)
        if self.settings.guess == "idvd":
            self._idvd_generator().prepare(problem)

    # -- initial guesses ----------------------------------------------------------------------
    def _idvd_generator(self) -> IdvdGenerator:
        """The IDVD generator of the initial guesses (settings from ``config_dir``), made once."""
        if self._idvd is None:
            from ..idvd import IdvdGenerator, IdvdSettings

            self._idvd = IdvdGenerator(IdvdSettings.load(self.config_dir))
        return self._idvd

    def _idvd_guess(self, problem: DockingProblem) -> tuple[TrajectoryResult, float]:
        generator = self._idvd_generator()
        start = time.perf_counter()
        result = generator.solve(problem)
        return result, time.perf_counter() - start

    def _guess(
        self, problem: DockingProblem, structure: Structure
    ) -> tuple[Trajectory, float, str, float]:
        """(trajectory, tf, label, seconds) of the initial guess."""
        if self.settings.guess == "idvd":
            plan, seconds = self._idvd_guess(problem)
            if np.all(np.isfinite(plan.x)) and np.all(np.isfinite(plan.u)):
                label = "idvd" if plan.success else "idvd (not converged)"
                return _from_plan(plan, problem, structure), plan.tf, label, seconds
        traj, tf = _straight_guess(problem, structure)
        return traj, tf, "straight", 0.0

    # -- solving ------------------------------------------------------------------------------
    def solve(
        self, problem: DockingProblem, warm_start: TrajectoryResult | None = None
    ) -> TrajectoryResult:
        """Plan a docking trajectory (see the module docstring).

        Parameters
        ----------
        problem : the docking problem (7- or 10-state).
        warm_start : a previous result of this generator for a problem of the same structure:
            its trajectory is the initial guess (and for hp its final mesh the first mesh).
        """
        structure = self._structure(problem)
        ws = warm_start.warm_start if warm_start is not None else None
        grid = self.initial_grid(problem)
        previous: _Solution | None = None
        if isinstance(ws, _Warm) and ws.method == self.method and ws.structure == structure:
            previous = ws.solution
            traj, tf_guess, label, guess_seconds = previous.trajectory(), previous.tf, "warm", 0.0
            if self.hp:
                grid = previous.grid
        else:
            traj, tf_guess, label, guess_seconds = self._guess(problem, structure)
        psi_end = float(traj(np.array([1.0]))[0][3, 0])
        psi_f = problem.arrival_heading_rad
        final_heading = psi_f + 2.0 * np.pi * np.round((psi_end - psi_f) / (2.0 * np.pi))

        history: list[dict[str, Any]] = []
        build_seconds = solve_seconds = 0.0
        iterations = 0
        margin = 0.0
        max_mesh = self.settings.hp_max_mesh_iterations if self.hp else 1
        converged_mesh = not self.hp
        sol: _Solution | None = None
        for it in range(max_mesh):
            # a cold plan of a global method gets its warm solver too (for its re-plans); other
            # solves build the one they use in _solve_nlp
            first = it == 0 and previous is None
            nlp, built = self._nlp(
                grid, structure, ((False,) if self.hp else (False, True)) if first else ()
            )
            build_seconds += built
            margin = max(margin, _sagitta_margin(problem, nlp, traj))
            sol, seconds, built = self._solve_nlp(
                problem, nlp, traj, tf_guess, final_heading, margin, previous
            )
            build_seconds += built
            solve_seconds += seconds
            iterations += int(sol.stats.get("iter_count", 0))
            # no-fly spheres: the checks are points; tighten if the dense path cuts a sphere
            for _ in range(self.settings.nfz_tightening_passes if structure.n_zones else 0):
                cut = _dense_penetration(problem, sol, self.settings.dense_check_points)
                if cut <= 0.0 or not sol.stats.get("success", False):
                    break
                margin += 1.5 * cut + 1e-4
                sol, seconds, built = self._solve_nlp(
                    problem, nlp, sol.trajectory(), sol.tf, final_heading, margin, sol
                )
                build_seconds += built
                solve_seconds += seconds
                iterations += int(sol.stats.get("iter_count", 0))
            entry = {
                "iteration": it + 1,
                "intervals": len(grid.segments),
                "degrees": list(grid.degrees),
                "breakpoints": grid.breakpoints.tolist(),
                "n_collocation": grid.n_colloc,
                "n_nlp_variables": nlp.n_z,
                "J": float(nlp.objective(sol.z, sol.p)),
                "solve_time_s": seconds,
                "status": str(sol.stats.get("return_status", "unknown")),
            }
            if not self.hp:
                history.append(entry)
                break
            errors = interval_errors(
                problem, grid, structure, sol.x, sol.u, sol.tf, self.settings.hp_error_estimate
            )
            entry["max_error"] = max(e.max_error for e in errors)
            history.append(entry)
            if not sol.stats.get("success", False):
                break
            nxt = refine(grid, errors, sol.x, self.settings.mesh())
            if nxt is None:
                converged_mesh = True
                break
            if it + 1 < max_mesh:
                grid, traj, tf_guess, previous = nxt, sol.trajectory(), sol.tf, sol
        assert sol is not None
        return self._result(
            problem,
            structure,
            nlp,
            sol,
            label,
            guess_seconds,
            build_seconds,
            solve_seconds,
            iterations,
            history,
            converged_mesh,
            margin,
        )

    def _solve_parameters(self, problem: DockingProblem, p: FloatArray) -> FloatArray:
        """The NLP parameters IPOPT solves with: for hp, a minimum-time problem (energy weight 0,
        (3-48)) gets the energy index (4-9) with weight ``hp_min_time_energy_weight``.

        Why: in minimum time the controls that do not limit tf are not determined by the cost
        (S3: the heave thrust has many profiles that reach the dock depth in time, the surge
        thrust is at its bound throughout). IPOPT returns one of them, and the collocated heave
        thrust and heave velocity ring from point to point at the grid scale; the state error
        (4-46) is then dominated by that ringing (S3, third mesh: 294 of 316 intervals above
        eps_d, the heave velocity the worst component of nearly all, its curvature ratio (4-49)
        near 4 because of the ringing), which neither a degree (4-50) nor a split (4-51)
        removes, since each new mesh rings again (10 meshes, 6264 points, error 5.9e-5). A
        small energy term picks the smoothest of the optimal controls (the usual
        regularisation of non-unique / singular controls, cf. Betts, Practical Methods for
        Optimal Control Using Nonlinear Programming, 2010); with weight 1e-3 on (4-9) the S3 tf is
        unchanged to 1e-6 s (85.411198 s). The reported cost (J = tf) and the mesh history use
        the problem's own weights; the costates come from the regularised NLP."""
        if not self.hp or problem.objective.energy_weight != 0.0:
            return p
        q = p.copy()
        q[self._structure(problem).parameter_layout.index("energy_weight")] = (
            self.settings.hp_min_time_energy_weight
        )
        return q

    def _solve_nlp(
        self,
        problem: DockingProblem,
        nlp: PsNlp,
        traj: Trajectory,
        tf_guess: float,
        final_heading: float,
        margin: float,
        previous: _Solution | None,
    ) -> tuple[_Solution, float, float]:
        """(solution, IPOPT seconds, seconds spent building the IPOPT instance it used)."""
        grid = nlp.grid
        s = self.settings
        xg = traj(grid.s_state)[0]
        ug = traj(grid.s_colloc)[1]
        tf0 = tf_guess if problem.arrival_time_s is None else float(problem.arrival_time_s)
        z0 = nlp.pack(xg, ug, tf0)
        tf_range = (s.free_time_min_fraction * tf0, s.free_time_max_fraction * tf0)
        lbx, ubx = nlp.bounds(problem, tf_range, (s.min_arrival_surge_m_s, s.max_arrival_surge_m_s))
        p = nlp.parameters(problem, final_heading, margin)
        args: dict[str, Any] = {
            "x0": np.clip(z0, lbx, ubx),
            "p": self._solve_parameters(problem, p),
            "lbx": lbx,
            "ubx": ubx,
            "lbg": nlp.lbg,
            "ubg": nlp.ubg,
        }
        warm = False
        if previous is not None and previous.nlp is nlp:
            warm = True
            args.update(
                x0=np.clip(previous.z, lbx, ubx), lam_g0=previous.lam_g, lam_x0=previous.lam_x
            )
        elif previous is not None and self.settings.warm_duals_between_meshes:
            warm = True
            lam_g0, lam_x0 = nlp.transfer_duals(previous.nlp, previous.lam_g, previous.lam_x)
            args.update(lam_g0=lam_g0, lam_x0=lam_x0)
        built = 0.0
        if not nlp.has_solver(warm):
            start = time.perf_counter()
            _ = nlp.warm_solver if warm else nlp.solver
            built = time.perf_counter() - start
        solver = nlp.warm_solver if warm else nlp.solver
        start = time.perf_counter()
        out = solver(**args)
        seconds = time.perf_counter() - start
        z = np.asarray(out["x"], dtype=float).ravel()
        x, u, tf = nlp.unpack(z, p)
        return (
            _Solution(
                grid,
                x,
                u,
                tf,
                z,
                np.asarray(out["lam_g"], float).ravel(),
                np.asarray(out["lam_x"], float).ravel(),
                p,
                dict(solver.stats()),
                seconds,
                nlp,
            ),
            seconds,
            built,
        )

    def _result(
        self,
        problem: DockingProblem,
        structure: Structure,
        nlp: PsNlp,
        sol: _Solution,
        label: str,
        guess_seconds: float,
        build_seconds: float,
        solve_seconds: float,
        iterations: int,
        history: list[dict[str, Any]],
        converged_mesh: bool,
        margin: float,
    ) -> TrajectoryResult:
        grid = sol.grid
        status = str(sol.stats.get("return_status", "unknown"))
        success = bool(sol.stats.get("success", False)) and bool(np.all(np.isfinite(sol.z)))
        cost = float(nlp.objective(sol.z, sol.p))
        energy = float(nlp.energy(sol.z, sol.p))
        u_state = sol.u @ grid.control_interpolation(grid.s_state).T
        thrust_state = sol.x[7:10] if structure.ten_state else u_state
        traj = sol.trajectory()
        tf = sol.tf

        def sample(t: FloatArray) -> tuple[FloatArray, FloatArray]:
            xs, us = traj(np.atleast_1d(np.asarray(t, dtype=float)) / tf)
            thrust = xs[7:10] if structure.ten_state else us
            return xs[:7].T, thrust.T

        costates = nlp.costates(sol.lam_g)
        xc = sol.x[:, grid.colloc_index]
        active = _path_active(nlp, sol)
        tol = self.settings.check_tolerance_hp if self.hp else self.settings.check_tolerance_global
        report = post_optimality(
            problem,
            grid.s_colloc * tf,
            xc.T,
            sol.u.T,
            costates,
            tf,
            energy,
            {"spatial_costates": tol, "hamiltonian": tol, "control_law": tol},
            active,
        )
        mesh = {
            "intervals": len(grid.segments),
            "degrees": list(grid.degrees),
            "iterations": len(history),
            "converged": converged_mesh,
            "breakpoints": grid.breakpoints.tolist(),
            "history": history,
        }
        message = "converged" if success else f"solver did not converge: {status}"
        if success and self.hp and not converged_mesh:
            message = (
                f"converged; mesh tolerance {self.settings.hp_tolerance:g} not met after "
                f"{len(history)} mesh iterations (max error "
                f"{history[-1].get('max_error', float('nan')):.2e})"
            )
        # bounds hold at the nodes; between them the polynomials can overshoot (global LGL/CGL
        # polynomials at the corners of bang-bang arcs, S3): measured on the plan and reported
        t_dense = np.linspace(0.0, tf, self.settings.dense_check_points)
        x_dense, thrust_dense = sample(t_dense)
        excess, _ = constraint_violations(problem, t_dense, x_dense, thrust_dense)
        excess.pop("nfz_m", None)  # the no-fly spheres: nfz_margin_m and the tightening passes
        relative = {
            "thrust_n": float(np.min(problem.thrust_limits)),
            "yaw_rate_deg_s": float(np.degrees(problem.limits.yaw_rate_rad_s)),
            "thrust_rate": float(np.min(problem.thrust_rate_limits)),
        }
        over = {
            k: v for k, v in excess.items() if v > self.settings.dense_bound_tolerance * relative[k]
        }
        if success and over:
            message += "; between the nodes the plan exceeds its bounds by " + ", ".join(
                f"{v:.3g} {_UNITS[k]}" for k, v in over.items()
            )
        diagnostics = {
            "scheme": self.method,
            "guess": label,
            "guess_time_s": guess_seconds,
            "build_time_s": build_seconds,
            "n_nlp_variables": nlp.n_z,
            "n_nlp_constraints": nlp.n_g,
            "n_collocation": grid.n_colloc,
            "energy_index_nlp": energy,
            "nfz_margin_m": margin,
            "mesh": mesh,
            "dense_bound_excess": excess,
            "optimality": report,
            "controls": sol.u.T.copy(),
            "t_collocation": grid.s_colloc * tf,
        }
        return TrajectoryResult(
            success=success,
            status=status,
            message=message,
            method=self.method,
            t=grid.s_state * tf,
            x=sol.x[:7].T.copy(),
            u=thrust_state.T.copy(),
            cost=cost,
            solve_time_s=solve_seconds,
            iterations=iterations,
            n_decision_variables=nlp.n_z,
            sample=sample,
            # the arrival surge relative to the station (u(tf) at rest)
            decision={
                "tf": tf,
                "arrival_surge": float(sol.x[4, -1]) - problem.arrival_surge_offset(),
            },
            warm_start=_Warm(self.method, structure, sol),
            diagnostics=diagnostics,
        )


# ---------------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------------
def _from_plan(plan: TrajectoryResult, problem: DockingProblem, structure: Structure) -> Trajectory:
    """A guess trajectory from another generator's plan (states, thrusts; rates by differences)."""
    tf = plan.tf
    vmax = problem.thrust_rate_limits

    def at(s: FloatArray) -> tuple[FloatArray, FloatArray]:
        t = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, 1.0) * tf
        x, u = _sample(plan, t)
        if not structure.ten_state:
            return x.T, u.T
        h = 1e-3 * tf
        _, up = _sample(plan, np.minimum(t + h, tf))
        _, um = _sample(plan, np.maximum(t - h, 0.0))
        dt = np.minimum(t + h, tf) - np.maximum(t - h, 0.0)
        rates = np.clip((up - um) / dt[:, None], -vmax, vmax)
        return np.concatenate([x, u], axis=1).T, rates.T

    return at


def _sample(plan: TrajectoryResult, t: FloatArray) -> tuple[FloatArray, FloatArray]:
    if plan.sample is not None:
        return plan.sample(t)
    x = np.stack([np.interp(t, plan.t, plan.x[:, k]) for k in range(plan.x.shape[1])], axis=1)
    u = np.stack([np.interp(t, plan.t, plan.u[:, k]) for k in range(3)], axis=1)
    return x, u


def _straight_guess(problem: DockingProblem, structure: Structure) -> tuple[Trajectory, float]:
    """Straight line from start to dock at constant speed; heading, surge and thrust blended
    linearly between the boundary values (the naive guess the thesis warns about)."""
    x0 = problem.start
    if problem.arrival_time_s is None:  # free time
        tf = problem.straight_run_time_s()
    else:
        tf = float(problem.arrival_time_s)
    uf = problem.arrival_surge_m_s if problem.arrival_surge_m_s is not None else max(x0[4], 0.3)
    psi_f = problem.arrival_heading_rad
    psi_f = x0[3] + float(wrap_angle(psi_f - x0[3]))
    # the station where the guess meets it, u_f relative to it
    xf = np.array([*problem.dock_position_at(tf), psi_f, uf + problem.arrival_surge_offset(), 0, 0])
    t0 = problem.start_thrust
    tfin = problem.final_thrust(uf, tf)

    def at(s: FloatArray) -> tuple[FloatArray, FloatArray]:
        s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, 1.0)
        x = x0[:, None] + (xf - x0)[:, None] * s[None, :]
        x[6] = (psi_f - x0[3]) / tf
        thrust = np.stack(
            [equilibrium_thrust(x[4, k], x[5, k], x[6, k], problem.vehicle) for k in range(s.size)],
            axis=1,
        )
        thrust = thrust + (
            (1.0 - s) * (t0 - thrust[:, 0])[:, None] + s * (tfin - thrust[:, -1])[:, None]
        )
        if structure.ten_state:
            return np.concatenate([x, thrust]), np.zeros((3, s.size))
        return x, thrust

    return at, tf


def _sagitta_margin(problem: DockingProblem, nlp: PsNlp, traj: Trajectory) -> float:
    """Sphere inflation so that the chord between neighbouring no-fly check points (on the guess)
    cannot pass inside a sphere: R - sqrt(R^2 - (d/2)^2), d the longest such chord."""
    if not problem.no_fly_zones:
        return 0.0
    pos = traj(np.sort(nlp.s_nfz))[0][:3]
    chord = float(np.max(np.linalg.norm(np.diff(pos, axis=1), axis=0)))
    margin: float = max(
        r - np.sqrt(r * r - min(chord / 2.0, r) ** 2)
        for r in (z.radius_m for z in problem.no_fly_zones)
    )
    return margin


_UNITS = {
    "thrust_n": "N (thrust)",
    "yaw_rate_deg_s": "deg/s (yaw rate)",
    "thrust_rate": "N/s (thrust rate)",
}


def _dense_penetration(problem: DockingProblem, sol: _Solution, n: int) -> float:
    """Deepest penetration (m) of the interpolated path into any no-fly sphere (0 if none)."""
    xs, _ = sol.trajectory()(np.linspace(0.0, 1.0, n))
    depth = 0.0
    for zone in problem.no_fly_zones:
        d = zone.radius_m - np.linalg.norm(xs[:3] - zone.center[:, None], axis=0)
        depth = max(depth, float(np.max(d)))
    return depth


def _path_active(nlp: PsNlp, sol: _Solution) -> NDArray[np.bool_] | None:
    """Collocation points next to an active no-fly constraint: a check point with a multiplier
    above 1e-3 of the largest lies between the point's neighbouring state points."""
    mult = np.abs(nlp.nfz_multipliers(sol.lam_g))
    if mult.size == 0:
        return None
    hot = np.max(mult, axis=0) > 1e-3 * max(float(np.max(mult)), 1e-300)
    s_state = nlp.grid.s_state
    idx = nlp.grid.colloc_index
    lo = s_state[np.maximum(idx - 1, 0)]
    hi = s_state[np.minimum(idx + 1, s_state.size - 1)]
    s_hot = nlp.s_nfz[hot]
    return np.any((s_hot[None, :] >= lo[:, None]) & (s_hot[None, :] <= hi[:, None]), axis=1)
