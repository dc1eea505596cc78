"""``auv-dock plan``: plan a docking trajectory for a scenario, verify it (dense constraint check,
re-integration through the model) and print a table or one JSON object; optionally plot it.

Pseudospectral methods (``lgl``, ``cgl``, ``lgr-hp``) add their post-optimality report (costate
checks, Hamiltonian), mesh and NLP size, and ``--plot`` also writes their costates and
Hamiltonian (thesis Figs 4.16-4.18) next to the plan figure."""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from typing import TYPE_CHECKING, Any

from auv_dock_guidance.core.generators import METHODS, make_generator
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.result import TrajectoryResult

if TYPE_CHECKING:
    from auv_dock_guidance.core.evaluation import Evaluation

from .common import (
    EXIT_BAD_INPUT,
    EXIT_OK,
    EXIT_SOLVER_FAILED,
    add_scenario_arguments,
    figure_file,
    finite_or_none,
    positive_float,
    positive_int,
    scenario_from_args,
)

#: methods that report costates, a Hamiltonian and a mesh
PS_METHODS = ("lgl", "cgl", "lgr-hp")


def register(sub: Any) -> None:
    plan = sub.add_parser(
        "plan",
        help="plan a docking trajectory for a scenario",
        description="Plan, verify and report a docking trajectory.",
    )
    add_scenario_arguments(plan)
    plan.add_argument("--method", choices=METHODS, default="idvd", help="trajectory generator")
    plan.add_argument(
        "--nodes",
        type=positive_int,
        metavar="N",
        help="node count of idvd, lgl, cgl (default: config/generators/*.yaml)",
    )
    add_pseudospectral_arguments(plan)
    plan.add_argument(
        "--repeat",
        type=positive_int,
        default=1,
        metavar="K",
        help="solve K times and report the median solve time",
    )
    plan.add_argument("--json", action="store_true", help="print exactly one JSON object")
    plan.add_argument(
        "--plot", type=figure_file, metavar="FILE.png", help="write a figure of the plan"
    )
    plan.set_defaults(handler=run)


def add_pseudospectral_arguments(parser: argparse.ArgumentParser) -> None:
    """``--tolerance``, ``--mesh-iterations`` (lgr-hp) and ``--guess`` (lgl, cgl, lgr-hp)."""
    parser.add_argument(
        "--tolerance",
        type=positive_float,
        metavar="EPS",
        help="lgr-hp mesh accuracy tolerance eps_d of (4-46)/(4-47)",
    )
    parser.add_argument(
        "--mesh-iterations",
        type=positive_int,
        metavar="K",
        help="lgr-hp maximum number of mesh iterations",
    )
    parser.add_argument(
        "--guess",
        choices=("idvd", "straight"),
        help="initial guess of lgl, cgl, lgr-hp (default: config, idvd)",
    )


def generator_options(args: argparse.Namespace, method: str) -> dict[str, Any] | str:
    """make_generator options from the arguments, or a one-line error for a misplaced option."""
    given = {
        "tolerance": getattr(args, "tolerance", None),
        "mesh_iterations": getattr(args, "mesh_iterations", None),
        "guess": getattr(args, "guess", None),
    }
    given = {k: v for k, v in given.items() if v is not None}
    if method != "lgr-hp" and ({"tolerance", "mesh_iterations"} & given.keys()):
        return "--tolerance and --mesh-iterations apply to --method lgr-hp only"
    if method not in PS_METHODS and "guess" in given:
        return "--guess applies to --method lgl, cgl, lgr-hp only"
    if method == "lgr-hp" and getattr(args, "nodes", None) is not None:
        return "--nodes does not apply to --method lgr-hp (its mesh adapts; see --tolerance)"
    return given


def pseudospectral_report(result: TrajectoryResult) -> dict[str, Any]:
    """The extra JSON keys of a pseudospectral result (empty for other generators)."""
    diag = result.diagnostics
    if "optimality" not in diag:
        return {}
    report = diag["optimality"]
    mesh = diag["mesh"]
    return {
        "costate_check": {**report.as_dict(), "passed": report.passed},
        "hamiltonian": {
            "mean": report.hamiltonian_mean,
            "max_dev": report.hamiltonian_max_dev,
            "target": report.hamiltonian_target,
        },
        "mesh": {
            "intervals": mesh["intervals"],
            "degrees": mesh["degrees"],
            "iterations": mesh["iterations"],
            "converged": mesh["converged"],
            "n_collocation": diag["n_collocation"],
        },
        "n_nlp_variables": diag["n_nlp_variables"],
        "guess": diag["guess"],
        "guess_time_s": diag["guess_time_s"],
        "build_time_during_solve_s": diag["build_time_s"],  # hp: NLPs of the refined meshes
    }


def plan_report(
    scenario: str,
    problem: DockingProblem,
    result: TrajectoryResult,
    ev: Evaluation,
    solve_times: list[float],
    build_time_s: float,
) -> dict[str, Any]:
    """The JSON report of ``auv-dock plan`` (angles in degrees, SI otherwise)."""
    return {
        "scenario": scenario,
        "method": result.method,
        "success": result.success,
        "status": result.status,
        "message": result.message,
        "J": ev.objective,
        "J_energy": ev.energy_index,
        "J_solver": result.cost,
        "es_percent": ev.es_percent,
        "tf_s": result.tf,
        "arrival_surge_m_s": float(result.x[-1, 4]),
        "solve_time_s": statistics.median(solve_times),
        "solve_times_s": solve_times,
        "build_time_s": build_time_s,
        "iterations": result.iterations,
        "n_decision_variables": result.n_decision_variables,
        "n_nodes": int(result.t.size),
        "max_violation": ev.max_violation,
        "min_nfz_clearance_m": finite_or_none(ev.min_nfz_clearance_m),
        "terminal_error": ev.terminal_error.as_dict(),
        "boundary_error": ev.boundary_error.as_dict(),
        "reintegration_max_deviation_m": ev.reintegration_max_deviation_m,
        "decision": dict(result.decision),
        **pseudospectral_report(result),
        **intercept_report(problem, result),
    }


def intercept_report(problem: DockingProblem, result: TrajectoryResult) -> dict[str, Any]:
    """A moving station's velocity and where the plan meets it (nothing for one at rest)."""
    if problem.dock_velocity is None:
        return {}
    return {
        "station_velocity_m_s": problem.dock_velocity[:2].tolist(),
        "intercept_position_m": problem.dock_position_at(result.tf).tolist(),
        "arrival_surge_relative_m_s": float(result.x[-1, 4]) - problem.arrival_surge_offset(),
    }


def _table(report: dict[str, Any]) -> str:
    te, mv = report["terminal_error"], report["max_violation"]
    clearance = report["min_nfz_clearance_m"]
    rows = [
        ("scenario", report["scenario"]),
        (
            "method",
            f"{report['method']} ({report['n_decision_variables']} decision variables, "
            f"N = {report['n_nodes']})",
        ),
        ("status", f"{report['status']} ({'success' if report['success'] else 'FAILED'})"),
        ("J (objective)", f"{report['J']:.5f}"),
        ("J energy (4-9)", f"{report['J_energy']:.5f}"),
        ("ES", f"{report['es_percent']:.2f} %"),
        ("arrival time tf", f"{report['tf_s']:.2f} s"),
        ("arrival surge", f"{report['arrival_surge_m_s']:.3f} m/s"),
        *(
            [
                (
                    "intercept",
                    "station at ({:.2f}, {:.2f}, {:.2f}) m, ".format(
                        *report["intercept_position_m"]
                    )
                    + f"arrival surge {report['arrival_surge_relative_m_s']:.3f} m/s relative",
                )
            ]
            if "intercept_position_m" in report
            else []
        ),
        (
            "solve time",
            f"{1e3 * report['solve_time_s']:.1f} ms median of "
            f"{len(report['solve_times_s'])} ({report['iterations']} iterations; "
            f"NLP built in {1e3 * report['build_time_s']:.0f} ms)",
        ),
        (
            "max violation",
            f"thrust {mv['thrust_n']:.2e} N, yaw rate {mv['yaw_rate_deg_s']:.2e} "
            f"deg/s, NFZ {mv['nfz_m']:.2e} m",
        ),
        ("NFZ clearance", "no zones" if clearance is None else f"{clearance:.3f} m"),
        *(
            [
                (
                    "thrust rate",
                    f"exceeds (4-17) by {mv['thrust_rate']:.3f} N/s"
                    + (
                        " (not enforced by IDVD)"
                        if report["method"] == "idvd"
                        else " (dense check; enforced at the nodes)"
                    ),
                )
            ]
            if "thrust_rate" in mv
            else []
        ),
        (
            "terminal error",
            f"{te['position_m']:.2e} m, {te['heading_deg']:.2e} deg, "
            f"du {te['surge_m_s']:.1e} m/s, dw {te['heave_m_s']:.1e} m/s, "
            f"dr {te['yaw_rate_deg_s']:.1e} deg/s (re-integrated)",
        ),
        *_ps_rows(report),
    ]
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def _ps_rows(report: dict[str, Any]) -> list[tuple[str, str]]:
    if "costate_check" not in report:
        return []
    mesh, ham = report["mesh"], report["hamiltonian"]
    rows = [
        (
            "initial guess",
            f"{report['guess']} ({1e3 * report['guess_time_s']:.0f} ms, not in the solve time)",
        ),
        (
            "mesh",
            f"{mesh['intervals']} interval(s), {mesh['n_collocation']} collocation "
            f"points, {mesh['iterations']} mesh iteration(s)"
            + ("" if mesh["converged"] else " (tolerance NOT met)"),
        ),
        ("Hamiltonian", f"mean {ham['mean']:.4e}, max deviation {ham['max_dev']:.2e}"),
    ]
    for name, check in report["costate_check"].items():
        if isinstance(check, dict):
            dev = "n/a" if check["deviation"] is None else f"{check['deviation']:.2e}"
            verdict = "pass" if check["passed"] else "FAIL"
            rows.append(
                (
                    f"check {name}",
                    f"{check['equation']} deviation {dev} (tol "
                    f"{check['tolerance']:.0e}): {verdict}"
                    + (f"; {check['note']}" if check["note"] else ""),
                )
            )
    return rows


def run(args: argparse.Namespace) -> int:
    options = generator_options(args, args.method)
    if isinstance(options, str):
        print(f"auv-dock plan: error: {options}", file=sys.stderr)
        return EXIT_BAD_INPUT
    scenario = scenario_from_args(args)
    problem = DockingProblem.from_scenario(scenario)
    reason = problem.no_intercept_reason()
    if reason is not None:
        print(f"auv-dock plan: no intercept: {reason}", file=sys.stderr)
        return EXIT_SOLVER_FAILED
    generator = make_generator(args.method, args.config_dir, nodes=args.nodes, **options)
    start = time.perf_counter()
    generator.nlp_for(problem)
    build_time = time.perf_counter() - start
    results = [generator.solve(problem) for _ in range(args.repeat)]
    result = results[-1]
    from auv_dock_guidance.core.evaluation import evaluate  # scipy: not for a bad argument's exit

    evaluation = evaluate(problem, result)
    report = plan_report(
        scenario.name, problem, result, evaluation, [r.solve_time_s for r in results], build_time
    )
    if args.plot is not None:
        from ..plots import plot_costates, plot_plan  # matplotlib only when asked for

        report["plot"] = str(plot_plan(problem, result, args.plot))
        if "optimality" in result.diagnostics:
            costate_png = args.plot.with_name(f"{args.plot.stem}_costates{args.plot.suffix}")
            report["plot_costates"] = str(plot_costates(problem, result, costate_png))
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(_table(report))
        if args.plot is not None:
            print(f"plot written to {report['plot']}")
            if "plot_costates" in report:
                print(f"costates written to {report['plot_costates']}")
    return EXIT_OK if result.success else EXIT_SOLVER_FAILED
