"""Pseudospectral benchmark: the `auv-dock compare` table (thesis Tables 4.1 / 4.3 / 4.5 / 6.1)
for S1, S2 (no-fly zones) and S4 (10-state), with median solve times over several runs.

    .venv/bin/python bench/bench_pseudospectral.py [--repeat 5] [--scenarios s1 s2 s4]

Solve time: IPOPT wall time of one plan from the default initial guess with the NLP(s) already
built (lgr-hp: all mesh iterations; no-fly problems: including the re-solves that inflate a
sphere the dense path cuts). The IDVD initial guess and the NLP builds are listed apart; the
"warm" column re-solves the same problem warm-started from the plan (receding-horizon re-plan).
"mesh err" is the hp mesh error of the last mesh (against hp_tolerance), "BC N" the largest
deviation of the planned thrust from (4-7)/(4-8) at t = 0 and tf (10-state problems).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.evaluation import evaluate
from auv_dock_guidance.core.generators import make_generator
from auv_dock_guidance.core.problem import DockingProblem

THESIS = {
    "s1": "thesis Table 4.1: LPS/CPS/hp-AR J = 0.2060, hp-AR 2.84 s, LPS-50 125 s; IDVD 0.262",
    "s2": "thesis Table 4.3/6.1: hp-AR J = 0.2067, 8.94 s; LPS-80 516 s; IDVD 0.257",
    "s4": "thesis Table 4.5: J ~ 0.2107, hp-AR 39.7 s, LPS 1160 s",
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--scenarios", nargs="+", default=["s1", "s2", "s4"])
    parser.add_argument("--methods", nargs="+", default=["idvd", "lgl", "cgl", "lgr-hp"])
    args = parser.parse_args()
    head = (
        f"{'method':7s} {'nodes':>5s} {'nz':>5s} {'J':>8s} {'ES %':>6s} {'median ms':>9s} "
        f"{'min ms':>7s} {'warm ms':>7s} {'build ms':>8s} {'guess ms':>8s} {'mesh it':>7s} "
        f"{'mesh err':>8s} {'viol N':>7s} {'NFZ m':>7s} {'term m':>8s} {'BC N':>7s} {'H dev':>8s} "
        f"{'checks':>6s}"
    )
    for name in args.scenarios:
        problem = DockingProblem.from_scenario(load_scenario(name))
        print(f"\n{name} ({problem.formulation}); {THESIS.get(name, '')}")
        print(head)
        print("-" * len(head))
        for method in args.methods:
            gen = make_generator(method)
            t0 = time.perf_counter()
            gen.nlp_for(problem)
            build = time.perf_counter() - t0
            runs = [gen.solve(problem) for _ in range(args.repeat)]
            plan = runs[-1]
            warm = gen.solve(problem, warm_start=plan)
            ev = evaluate(problem, plan)
            diag = plan.diagnostics
            build += runs[0].diagnostics.get("build_time_s", 0.0)  # hp: meshes after the first
            times = [r.solve_time_s for r in runs]
            nodes = diag.get("n_collocation", plan.t.size)
            report = diag.get("optimality")
            checks = (
                f"{sum(c.passed for c in report.checks.values())}/{len(report.checks)}"
                if report is not None
                else "-"
            )
            hdev = f"{report.checks['hamiltonian'].deviation:8.1e}" if report else f"{'-':>8s}"
            clearance = ev.min_nfz_clearance_m
            mesh_err = (
                f"{diag['mesh']['history'][-1].get('max_error', float('nan')):8.1e}"
                if "mesh" in diag and "max_error" in diag["mesh"]["history"][-1]
                else f"{'-':>8s}"
            )
            bc = f"{'-':>7s}"
            if problem.formulation == "10-state":  # (4-7)/(4-8) on the planned thrust
                _, ends = plan.sample(np.array([0.0, plan.tf]))
                bc = f"{float(np.max(np.abs(ends - [problem.start_thrust, problem.final_thrust()]))):7.1e}"
            print(
                f"{method:7s} {nodes:5d} {plan.n_decision_variables:5d} {ev.objective:8.5f} "
                f"{ev.es_percent:6.2f} {1e3 * statistics.median(times):9.1f} "
                f"{1e3 * min(times):7.1f} {1e3 * warm.solve_time_s:7.1f} {1e3 * build:8.0f} "
                f"{1e3 * diag.get('guess_time_s', 0.0):8.0f} "
                f"{diag['mesh']['iterations'] if 'mesh' in diag else '-':>7} {mesh_err} "
                f"{max(ev.max_violation.get('thrust_n', 0.0), 0.0):7.1e} "
                f"{'-' if clearance == float('inf') else f'{clearance:.3f}':>7s} "
                f"{ev.terminal_error.position_m:8.1e} {bc} {hdev} {checks:>6s}"
                + ("" if plan.success else f"  FAILED {plan.message}")
                + (
                    ""
                    if "mesh" not in diag or diag["mesh"]["converged"]
                    else "  (mesh tolerance not met)"
                )
            )


if __name__ == "__main__":
    main()
