"""IDVD benchmark: J, ES, tf and solve times (cold and warm, medians) for S1-S3.

    .venv/bin/python bench/bench_idvd.py [--repeat 7] [--scenarios s1 s2 s3]

cold: solve from the default initial guess (NLP already built; its build time is listed apart).
warm: the receding-horizon re-solve of docs/design.md §12 -- start moved 10 s along the plan
      (state and thrust sampled there, 10 s less to go), dock moved 1 m north -- warm-started from
      the plan.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.evaluation import evaluate
from auv_dock_guidance.core.idvd import IdvdGenerator, IdvdSettings
from auv_dock_guidance.core.problem import DockingProblem


def moved(
    problem: DockingProblem, plan, dt: float = 10.0, dock_shift_m: float = 1.0
) -> DockingProblem:
    x, u = plan.sample(np.array([dt]))
    tf = None if problem.free_time else problem.arrival_time_s - dt
    out = problem.with_start(x[0], u[0], arrival_time_s=tf)
    return out.with_dock(problem.dock_position + np.array([dock_shift_m, 0.0, 0.0]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--scenarios", nargs="+", default=["s1", "s2", "s3"])
    args = parser.parse_args()
    settings = IdvdSettings.load()
    header = (
        f"{'scenario':8s} {'N':>3s} {'nz':>3s} {'J':>8s} {'J_energy':>8s} {'ES %':>6s} "
        f"{'tf s':>7s} {'build ms':>8s} {'cold ms':>8s} {'it':>4s} {'warm ms':>8s} "
        f"{'it':>4s} {'term. err m':>11s} {'ok':>3s}"
    )
    print(header)
    print("-" * len(header))
    for name in args.scenarios:
        problem = DockingProblem.from_scenario(load_scenario(name))
        gen = IdvdGenerator(settings)
        t0 = time.perf_counter()
        gen.nlp_for(problem)
        build = time.perf_counter() - t0
        cold = [gen.solve(problem) for _ in range(args.repeat)]
        plan = cold[-1]
        target = moved(problem, plan)
        warm = [gen.solve(target, warm_start=plan) for _ in range(args.repeat)]
        ev = evaluate(problem, plan)
        ok = plan.success and all(r.success for r in warm)
        print(
            f"{name:8s} {plan.t.size:3d} {plan.n_decision_variables:3d} {ev.objective:8.4f} "
            f"{ev.energy_index:8.4f} {ev.es_percent:6.2f} {plan.tf:7.2f} {1e3 * build:8.0f} "
            f"{1e3 * statistics.median(r.solve_time_s for r in cold):8.1f} "
            f"{plan.iterations:4d} "
            f"{1e3 * statistics.median(r.solve_time_s for r in warm):8.1f} "
            f"{warm[-1].iterations:4d} {ev.terminal_error.position_m:11.2e} "
            f"{'yes' if ok else 'NO':>3s}"
        )


if __name__ == "__main__":
    main()
