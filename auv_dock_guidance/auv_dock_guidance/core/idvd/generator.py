"""The IDVD trajectory generator (thesis chapter 5) behind the generator interface.

:class:`IdvdGenerator` plans a :class:`DockingProblem`: it builds the NLP of :mod:`.nlp` once per
problem structure, starts it from a guess (where the thesis's optima lie) or from a previous plan
(:mod:`.warm_start`), solves it with the configured solver and the fallback, and re-solves warm
with the check points of :mod:`.checks` moved to the peaks until the dense check passes.
:class:`IdvdSettings` are read from ``config/generators/idvd.yaml``.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ..config import DISTANCE_M, DURATION_S, SPEED_M_S, WEIGHT, default_config_dir, load_settings
from ..problem import DockingProblem
from ..result import TrajectoryResult
from .basis import BasisName
from .checks import Checks, Peaks, bound_peaks, bound_vector, dense_check, place_checks
from .inverse_dynamics import NodeSet, Profile
from .nlp import IdvdNlp, SolverName, jerk_scale
from .ops import Num
from .speed import SHAPE_INTEGRAL, virtual_arc_of_time
from .warm_start import WarmStart, carried_over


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
    compile_functions: bool = True
    compile_optimisation: int = field(default=1, metadata={"min": 0, "max": 3})
    compile_optimisation_ipopt: int = field(default=0, metadata={"min": 0, "max": 3})
    sqp_tolerance: float = field(default=1.0e-6, metadata={"gt": 0.0, "lt": 1.0})
    sqp_max_iterations: int = field(default=60, metadata={"min": 1})
    ipopt_tolerance: float = field(default=1.0e-8, metadata={"gt": 0.0, "lt": 1.0})
    ipopt_max_iterations: int = field(default=500, metadata={"min": 1})
    ipopt_max_wall_time_s: float = field(default=2.0, metadata=DURATION_S("positive"))
    check_passes: int = field(default=3, metadata={"min": 0, "max": 20})
    smooth_abs_eps: float = field(default=1.0e-8, metadata={"min": 0.0})
    guess_tau_f_fraction: float = field(default=0.22, metadata={"gt": 0.0, "max": 1.0})
    guess_end_jerk: float = field(default=61.0)
    retry_guess_tau_f_fraction: float | None = field(
        default=0.30, metadata={"gt": 0.0, "max": 1.0, "none_word": "none"}
    )
    retry_guess_end_jerk: float = field(default=40.0)

    @classmethod
    def load(cls, config_dir: Path | None = None) -> IdvdSettings:
        """Settings from ``<config_dir>/generators/idvd.yaml`` (section ``idvd``)."""
        directory = config_dir if config_dir is not None else default_config_dir()
        return load_settings(cls, Path(directory) / "generators" / "idvd.yaml", "idvd")

    def nodes_for(self, problem: DockingProblem) -> int:
        return self.nodes_free_time if problem.free_time else self.nodes_fixed_time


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
        self._nlps: dict[tuple[Any, ...], IdvdNlp] = {}

    # -- structure ---------------------------------------------------------------------------
    def _n_nodes(self, problem: DockingProblem) -> int:
        return self.nodes_override or self.settings.nodes_for(problem)

    def _key(self, problem: DockingProblem) -> tuple[Any, ...]:
        return (
            problem.vehicle,
            problem.free_time,
            problem.free_arrival_surge,
            len(problem.no_fly_zones),
            self._n_nodes(problem),
            problem.moving_dock,
        )

    def nlp_for(self, problem: DockingProblem) -> IdvdNlp:
        """The NLP of ``problem``'s structure (built on first use, with the configured solver)."""
        key = self._key(problem)
        if key not in self._nlps:
            self._nlps[key] = IdvdNlp(problem, self.settings, self._n_nodes(problem))
        return self._nlps[key]

    def prepare(self, problem: DockingProblem, wait_for_compilation: bool = False) -> None:
        """Build everything a first solve of ``problem``'s structure and a failed solve's fallback
        need: the NLP with the configured solver and the fallback solver for cold and warm starts
        (sharing their derivatives: 0.3 s on S5, milliseconds once compiled), so an online plan
        whose SQP fails does not wait for its build.
        ``wait_for_compilation``: also wait for functions not yet in the compiled cache (seconds,
        once per machine; a benchmark's figures should not include the uncompiled solves)."""
        nlp = self.nlp_for(problem)
        fallback = self.settings.fallback_solver
        builds = ["fallback", "wait", "fallback"] if wait_for_compilation else ["fallback"]
        for step in builds:  # after the wait, the fallback solvers again on compiled functions
            if step == "wait":
                nlp.wait_for_compilation()
            elif fallback is not None:
                for warm in (False, True):
                    nlp.solver(fallback, warm=warm, compile_ipopt=True)

    def n_decision_variables(self, problem: DockingProblem) -> int:
        return self.nlp_for(problem).nz

    # -- solving -----------------------------------------------------------------------------
    def _initial_guess(
        self, problem: DockingProblem, nlp: IdvdNlp, retry: bool = False
    ) -> tuple[NDArray[np.float64], float]:
        """The cold start z0 and tau's scale; ``retry``: the second guess (``retry_guess_*``)."""
        st = self.settings
        fraction, jerk = (
            (st.retry_guess_tau_f_fraction, st.retry_guess_end_jerk)
            if retry and st.retry_guess_tau_f_fraction is not None
            else (st.guess_tau_f_fraction, st.guess_end_jerk)
        )
        z0 = np.zeros(nlp.nz)
        if problem.arrival_time_s is None:  # free time
            tau_scale = problem.straight_run_time_s()
            z0[0] = 1.0
            along = problem.dock_position_at(tau_scale)[:2] - problem.start[:2]
        else:
            # where the fixed-time optima lie (S1, S2, S5 and S5's online plans): tau_f / tf
            # 0.19-0.24 and both scaled end jerks 59-68 along the start-dock direction (S1: 3 SQP
            # iterations from here, 8 from tau_f = tf and small jerks)
            tau_scale = float(problem.arrival_time_s)
            z0[0] = fraction
            along = problem.dock_position_at(tau_scale)[:2] - problem.start[:2]
        if nlp.basis == "quintic-trig":
            if problem.free_time or not np.linalg.norm(along) > 0.0:
                z0[1:7] = 0.01  # a small jerk, as the thesis's guesses (Table 5.1)
            else:
                z0[1:4] = z0[4:7] = jerk * np.append(along / np.linalg.norm(along), 0.0)
        if nlp.free_surge:
            z0[-1] = float(
                np.clip(
                    problem.start[4],
                    self.settings.min_surge_m_s,
                    self.settings.max_arrival_surge_m_s,
                )
            )
        return z0, tau_scale

    def _bounds(
        self, problem: DockingProblem, nlp: IdvdNlp, tau_scale: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        lbx = np.full(nlp.nz, -np.inf)
        ubx = np.full(nlp.nz, np.inf)
        if problem.arrival_time_s is None:  # free time
            # tf = tau_f: an average ground speed between 5 m/s and 1/20 of the guess
            lbx[0] = problem.straight_distance_m / 5.0 / tau_scale
            ubx[0] = 20.0
        else:
            tf = float(problem.arrival_time_s)
            # 1 + kappa phi > 0 needs kappa > -1, i.e. tau_f < tf / (1 - 8/15)
            lbx[0] = 0.02 * tf / tau_scale
            ubx[0] = 0.95 * tf / (1.0 - SHAPE_INTEGRAL) / tau_scale
        if nlp.free_surge:
            lbx[-1] = self.settings.min_surge_m_s
            ubx[-1] = self.settings.max_arrival_surge_m_s
        return lbx, ubx

    def solve(
        self, problem: DockingProblem, warm_start: TrajectoryResult | None = None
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
        if isinstance(ws, WarmStart) and ws.key == key:
            z0, lam_g0, lam_x0 = carried_over(ws, problem, nlp, tau_scale), ws.lam_g, ws.lam_x
        lbx, ubx = self._bounds(problem, nlp, tau_scale)
        z0 = np.clip(z0, lbx, ubx)
        retry: Callable[[], tuple[dict[str, Any], Checks]] | None = None
        if (
            lam_x0 is None
            and not problem.free_time
            and self.settings.retry_guess_tau_f_fraction is not None
        ):

            def retry() -> tuple[dict[str, Any], Checks]:
                """The second guess (the same tau scale, so the same bounds) and the checks
                placed from it, for a cold fixed-time SQP that fails from the first."""
                z = np.clip(self._initial_guess(problem, nlp, retry=True)[0], lbx, ubx)
                at = self._checks_from(problem, nlp, z, tau_scale)
                return {"x0": z, "p": nlp.parameters(problem, tau_scale, at)}, at

        checks = self._checks_from(problem, nlp, z0, tau_scale)
        iterations, problems, moved_checks = 0, "", False
        # Bounds and zones hold at the NLP's points; between them a peak can rise higher. Each
        # pass re-places the check points at the peaks and zone passages of the last solution and
        # re-solves warm, until the dense check passes (the thesis checks nodes only).
        for _ in range(self.settings.check_passes + 1):
            p = nlp.parameters(problem, tau_scale, checks)
            args: dict[str, Any] = {"x0": z0, "p": p, "lbx": lbx, "ubx": ubx}
            if lam_x0 is not None:
                args["lam_x0"] = lam_x0
            if nlp.has_g:
                args.update(lbg=nlp.lbg, ubg=nlp.ubg)
                if lam_g0 is not None:
                    args["lam_g0"] = lam_g0
            sol, stats, used, second = self._run_solvers(nlp, args, retry)
            retry = None  # the first pass's only
            if second is not None:  # converged from the second guess, with its checks
                checks = second
                p = nlp.parameters(problem, tau_scale, checks)
            iterations += int(stats.get("iter_count", 0))
            z0 = sol["x"]
            lam_g0 = sol["lam_g"] if nlp.has_g else None
            lam_x0 = sol["lam_x"]
            solved = bool(stats.get("success", False)) and bool(np.all(np.isfinite(z0)))
            dense, peaks = self._dense_profile_and_peaks(problem, nlp, z0, p)
            found = dense_check(problem, dense, peaks)
            problems = found.violations()
            if not solved or not problems:
                break
            # a bound still exceeded with the checks at its peaks is active on a whole arc, where
            # every interval between nodes bulges: tighten it there by the excess
            scale = checks.bound_scale
            if moved_checks:
                scale = scale / np.maximum(found.excess, 1.0) ** 1.5
            checks = dataclasses.replace(
                self._place_checks(problem, nlp, dense, peaks), bound_scale=scale
            )
            moved_checks = True
        status = str(stats.get("return_status", "unknown"))
        if not solved:
            message = f"solver did not converge: {status} ({used})"
        elif problems:
            message = (
                f"{problems} between the NLP's points after "
                f"{self.settings.check_passes} check passes ({used})"
            )
        else:
            message = f"converged ({used})"
        # the cost (4-9) is normalised by the true surge bound, not the held one
        reported = nlp.with_limits(p, bound_vector(problem))
        assert lam_x0 is not None  # set by the solve; the loop runs at least once
        return self._result(
            problem,
            nlp,
            z0,
            reported,
            solved and not problems,
            status,
            message,
            time.perf_counter() - wall,
            iterations,
            WarmStart(key, z0, tau_scale, lam_g0, lam_x0, checks, jerk_scale(problem)),
        )

    def _dense_profile_and_peaks(
        self, problem: DockingProblem, nlp: IdvdNlp, z: NDArray[np.float64], p: NDArray[np.float64]
    ) -> tuple[Profile, Peaks]:
        dense = nlp.profile(problem, z, p)
        peaks = bound_peaks(problem, dense, lambda tau: nlp.profile(problem, z, p, tau))
        return dense, peaks

    def _checks_from(
        self, problem: DockingProblem, nlp: IdvdNlp, z: NDArray[np.float64], tau_scale: float
    ) -> Checks:
        """Check points for a first solve from start ``z``: where its dense profile peaks."""
        p = nlp.parameters(problem, tau_scale, nlp.placeholder_checks())
        return self._place_checks(problem, nlp, *self._dense_profile_and_peaks(problem, nlp, z, p))

    def _place_checks(
        self, problem: DockingProblem, nlp: IdvdNlp, dense: Profile, peaks: Peaks
    ) -> Checks:
        """Check points for the next solve from the iterate's dense profile and its peaks."""
        return place_checks(
            problem, dense, peaks, nlp.n_checks, nlp.n_nfz_points, self.settings.nfz_window_margin_m
        )

    def _run_solvers(
        self,
        nlp: IdvdNlp,
        args: dict[str, Any],
        retry: Callable[[], tuple[dict[str, Any], Checks]] | None = None,
    ) -> tuple[dict[str, Any], dict[str, Any], str, Checks | None]:
        """Solve with the configured solver (again with the arguments and checks ``retry()``
        gives if the first start failed), then with the fallback from the first start if that
        did not converge either. Returns the solution, its stats, which solver gave it and the
        retry's checks if the solution is the retry's (else None)."""
        second: Checks | None = None

        def second_args() -> dict[str, Any]:
            nonlocal second
            assert retry is not None
            replaced, second = retry()
            return {**args, **replaced}

        attempts: list[tuple[SolverName, str, Callable[[], dict[str, Any]]]] = [
            (self.settings.solver, "", lambda: args)
        ]
        if retry is not None:
            attempts.append((self.settings.solver, " from the second guess", second_args))
        fallback = self.settings.fallback_solver
        if fallback is not None and fallback != self.settings.solver:
            attempts.append((fallback, "", lambda: args))
        failed = []
        for name, start, given in attempts:
            sol, stats = nlp.run(name, "lam_x0" in args, given())
            if not stats:  # sqpmethod leaves no status when its line search gives up
                stats = {"return_status": "no_status", "success": False}
            if stats.get("success", False) and np.all(np.isfinite(sol["x"])):
                break
            status = stats.get("return_status", "unknown")
            if status == "Solve_Succeeded":  # sqpmethod can say so with success false
                status = f"no success after {stats.get('iter_count', '?')} iterations"
            failed.append(f"{name}{start} returned {status}")
        used: str
        if not failed:
            used = name
        elif len(failed) < len(attempts):
            used = f"{name}{start}; {', '.join(failed)}"
        else:
            used = ", ".join(failed)
        return sol, stats, used, second if start else None

    def _result(
        self,
        problem: DockingProblem,
        nlp: IdvdNlp,
        z: NDArray[np.float64],
        p: NDArray[np.float64],
        success: bool,
        status: str,
        message: str,
        solve_time: float,
        iterations: int,
        warm: WarmStart,
    ) -> TrajectoryResult:
        cost = nlp.cost(z, p)
        success = success and bool(np.isfinite(cost))
        _, tau_f, kappa = nlp.numeric_reference(z, p)
        psi0 = float(problem.start[3])

        def evaluate(
            tau_bar: NDArray[np.float64] | NodeSet,
        ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
            prof = nlp.profile(problem, z, p, tau_bar)
            psi = np.unwrap(np.atleast_1d(prof.psi))
            psi += 2.0 * np.pi * np.round((psi0 - psi[0]) / (2.0 * np.pi))
            x = Num.stack([*prof.pos, psi, prof.u, prof.w, prof.r])
            u = Num.stack([prof.Tu, prof.Tw, prof.Tr])
            return np.atleast_1d(prof.t), x, u

        def sample(t: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
            tb = virtual_arc_of_time(np.concatenate([[0.0], np.atleast_1d(t)]), tau_f, kappa)
            _, x, u = evaluate(tb)  # includes t = 0 so the heading unwraps from psi0
            return x[1:], u[1:]

        t, x, u = evaluate(nlp.nodes)
        return TrajectoryResult(
            success=success,
            status=status,
            message=message,
            method=self.method,
            t=t,
            x=x,
            u=u,
            cost=cost,
            solve_time_s=solve_time,
            iterations=iterations,
            n_decision_variables=nlp.nz,
            sample=sample,
            decision=nlp.decision(z, p),
            warm_start=warm,
        )

    def penalty(self, problem: DockingProblem, result: TrajectoryResult) -> float:
        """The penalty (5-24) of a result of this generator: weighted squared violations of the
        thrust, yaw-rate, surge and no-fly-zone bounds at the NLP's points."""
        ws = result.warm_start
        nlp = self.nlp_for(problem)
        return float(nlp.penalty(ws.z, nlp.parameters(problem, ws.tau_scale, ws.checks)))
