"""``auv-dock compare``: solve one scenario with IDVD and the pseudospectral methods and print the
table the thesis prints (Tables 4.1 / 4.3 / 4.5 / 6.1: method, nodes, J, solve time, ES) with the
generator-independent dense checks (constraint violations, no-fly clearance, re-integrated
terminal error) and the post-optimality checks of the PS solutions; or one JSON object."""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from typing import Any

from auv_dock_guidance.core.generators import METHODS, make_generator
from auv_dock_guidance.core.problem import DockingProblem

from .common import (
    EXIT_BAD_INPUT,
    EXIT_OK,
    EXIT_SOLVER_FAILED,
    add_scenario_arguments,
    finite_or_none,
    positive_int,
    scenario_from_args,
)
from .plan import add_pseudospectral_arguments, pseudospectral_report

DEFAULT_METHODS = ("idvd", "lgl", "cgl", "lgr-hp")


def register(sub: Any) -> None:
    cmp = sub.add_parser(
        "compare",
        help="compare IDVD and the pseudospectral methods",
        description="Solve a scenario with several generators and compare them "
        "(thesis Tables 4.1, 4.3, 4.5, 6.1).",
    )
    add_scenario_arguments(cmp)
    cmp.add_argument(
        "--methods",
        nargs="+",
        choices=METHODS,
        default=list(DEFAULT_METHODS),
        metavar="M",
        help=f"generators to run (default: {' '.join(DEFAULT_METHODS)})",
    )
    cmp.add_argument(
        "--nodes",
        type=positive_int,
        metavar="N",
        help="N of lgl and cgl (default: config/generators/pseudospectral.yaml)",
    )
    add_pseudospectral_arguments(cmp)
    cmp.add_argument(
        "--repeat",
        type=positive_int,
        default=1,
        metavar="K",
        help="solve K times per method and report the median solve time",
    )
    cmp.add_argument("--json", action="store_true", help="print exactly one JSON object")
    cmp.set_defaults(handler=run)


def _options(args: argparse.Namespace, method: str) -> dict[str, Any]:
    if method == "idvd":
        return {}
    out: dict[str, Any] = {}
    if args.guess is not None:
        out["guess"] = args.guess
    if method == "lgr-hp":
        if args.tolerance is not None:
            out["tolerance"] = args.tolerance
        if args.mesh_iterations is not None:
            out["mesh_iterations"] = args.mesh_iterations
    return out


def compare_row(problem: DockingProblem, method: str, args: argparse.Namespace) -> dict[str, Any]:
    """Solve ``problem`` with ``method`` ``args.repeat`` times; one row of the comparison."""
    nodes = args.nodes if method in ("lgl", "cgl") else None
    generator = make_generator(method, args.config_dir, nodes=nodes, **_options(args, method))
    generator.nlp_for(problem)
    results = [generator.solve(problem) for _ in range(args.repeat)]
    result = results[-1]
    from auv_dock_guidance.core.evaluation import evaluate  # scipy: not for a bad argument's exit

    ev = evaluate(problem, result)
    ps = pseudospectral_report(result)
    times = [r.solve_time_s for r in results]
    return {
        "method": method,
        "nodes": int(ps["mesh"]["n_collocation"]) if ps else int(result.t.size),
        "success": result.success,
        "message": result.message,
        "J": ev.objective,
        "J_energy": ev.energy_index,
        "es_percent": ev.es_percent,
        "tf_s": result.tf,
        "solve_time_s": statistics.median(times),
        "solve_times_s": times,
        "n_decision_variables": result.n_decision_variables,
        "max_violation": ev.max_violation,
        "min_nfz_clearance_m": finite_or_none(ev.min_nfz_clearance_m),
        "terminal_error_m": ev.terminal_error.position_m,
        "terminal_error_heading_deg": ev.terminal_error.as_dict()["heading_deg"],
        **(
            {k: ps[k] for k in ("costate_check", "hamiltonian", "mesh", "guess", "guess_time_s")}
            if ps
            else {}
        ),
    }


def _table(scenario: str, rows: list[dict[str, Any]]) -> str:
    best = min((r["J"] for r in rows if r["success"]), default=float("nan"))
    head = (
        f"{'method':8s} {'nodes':>5s} {'J':>8s} {'dJ %':>6s} {'t ms':>8s} {'ES %':>6s} "
        f"{'thrust N':>8s} {'r deg/s':>8s} {'rate':>7s} {'NFZ m':>7s} {'term m':>8s} "
        f"{'checks':>6s} {'guess':>8s}"
    )
    lines = [
        f"scenario {scenario} (J, ES: dense evaluation; violations: amount over the bound on "
        "a dense grid; NFZ: min clearance; term: re-integrated terminal position error; "
        "checks: post-optimality checks passed)",
        head,
        "-" * len(head),
    ]
    for r in rows:
        mv = r["max_violation"]
        clearance = r["min_nfz_clearance_m"]
        checks = "-"
        if "costate_check" in r:
            cc = {k: v for k, v in r["costate_check"].items() if isinstance(v, dict)}
            checks = f"{sum(c['passed'] for c in cc.values())}/{len(cc)}"
        rate = f"{mv['thrust_rate']:7.3f}" if "thrust_rate" in mv else f"{'-':>7s}"
        lines.append(
            f"{r['method']:8s} {r['nodes']:5d} {r['J']:8.5f} "
            f"{100 * (r['J'] / best - 1):6.2f} {1e3 * r['solve_time_s']:8.1f} "
            f"{r['es_percent']:6.2f} {mv['thrust_n']:8.1e} {mv['yaw_rate_deg_s']:8.1e} {rate} "
            f"{'-' if clearance is None else f'{clearance:.3f}':>7s} "
            f"{r['terminal_error_m']:8.1e} {checks:>6s} {r.get('guess', '-'):>8s}"
            + ("" if r["success"] else "  FAILED: " + r["message"])
        )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    if args.tolerance is not None or args.mesh_iterations is not None:
        if "lgr-hp" not in args.methods:
            print(
                "auv-dock compare: error: --tolerance and --mesh-iterations apply to lgr-hp only",
                file=sys.stderr,
            )
            return EXIT_BAD_INPUT
    scenario = scenario_from_args(args)
    problem = DockingProblem.from_scenario(scenario)
    rows = [compare_row(problem, method, args) for method in dict.fromkeys(args.methods)]
    if args.json:
        print(
            json.dumps(
                {"scenario": scenario.name, "formulation": problem.formulation, "rows": rows},
                indent=2,
            )
        )
    else:
        print(_table(scenario.name, rows))
    return EXIT_OK if all(r["success"] for r in rows) else EXIT_SOLVER_FAILED
