"""SITL benchmark: plan -> 20 Hz closed loop on the 6-DoF model -> (3-52) report, for S1-S3.

    .venv/bin/python bench/bench_sitl.py [--scenarios s1 s2 s3] [--methods idvd] [--repeat 3]
                                         [--seeds 0] [--uncertainty 0.0] [--lag] [--substeps]

Per scenario and method: docking errors at the mouth-plane crossing (position, heading, surge, heave,
yaw rate), capture (nose offset from the axis, approach angle), tracking (max / RMS cross-track),
closest approach to a no-fly sphere, J (4-9) flown vs planned, and the speed: the generator's NLP is
built once beforehand (``build`` column); ``wall`` = plan solve + closed loop + report, median of
``--repeat`` runs; ``x RT`` = simulated time / wall.

``--seeds N``: N noise seeds per row (the table then shows the worst errors over the seeds).
``--uncertainty X``: hydrodynamic coefficients scaled by U(1-X, 1+X) (one draw per seed).
``--lag``: S1 with thruster time constants 0.1-0.5 s (sensitivity of the arrival).
``--substeps``: S1 with 1 vs 8 RK4 steps per control period (integration error of the loop).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import statistics
import time

import numpy as np

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.generators import METHODS, make_generator
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_sim.core.sim_params import load_sim_vehicle
from auv_dock_sim.core.sitl import SitlResult, SitlSettings, run_sitl


def _row(name: str, method: str, runs: list[SitlResult], build_s: float) -> str:
    ok = all(r.docked for r in runs)
    arrived = [r for r in runs if r.errors is not None]
    if not arrived:
        return f"{name:4s} {method:7s} {'no':>4s}  {runs[0].message}"
    worst = {
        k: max(getattr(r.errors, k) for r in arrived)
        for k in ("position_m", "heading_rad", "surge_m_s", "heave_m_s", "yaw_rate_rad_s")
    }
    cap_r = max(r.capture.radial_m for r in arrived)
    cap_a = max(r.capture.approach_deg for r in arrived)
    xt = max(r.tracking.max_cross_track_m for r in arrived)
    rms = max(r.tracking.rms_m for r in arrived)
    nfz = min(r.nfz_min_clearance_m for r in arrived)
    walls = [r.wall_time_s for r in runs]
    r0 = runs[0]
    return (
        f"{name:4s} {method:7s} {'yes' if ok else 'NO':>4s} {worst['position_m']:6.3f} "
        f"{math.degrees(worst['heading_rad']):6.2f} {worst['surge_m_s']:7.4f} "
        f"{worst['heave_m_s']:7.4f} {math.degrees(worst['yaw_rate_rad_s']):6.2f} "
        f"{cap_r:6.3f} {cap_a:6.2f} {xt:6.3f} {rms:6.3f} "
        f"{(f'{nfz:6.3f}' if math.isfinite(nfz) else '     -')} "
        f"{r0.energy_J_actual:6.4f} {r0.energy_J_planned:6.4f} {r0.sim_time_s:6.1f} "
        f"{build_s:6.3f} {statistics.median(r.plan_solve_time_s for r in runs):6.3f} "
        f"{statistics.median(r.loop_wall_time_s for r in runs):6.3f} "
        f"{statistics.median(walls):6.3f} {r0.sim_time_s / statistics.median(walls):6.0f}"
    )


HEADER = (
    f"{'sc':4s} {'method':7s} {'dock':>4s} {'dη m':>6s} {'dψ deg':>6s} {'du m/s':>7s} "
    f"{'dw m/s':>7s} {'dr d/s':>6s} {'nose m':>6s} {'appr':>6s} {'xt max':>6s} "
    f"{'xt rms':>6s} {'NFZ m':>6s} {'J fly':>6s} {'J plan':>6s} {'sim s':>6s} "
    f"{'build':>6s} {'solve':>6s} {'loop':>6s} {'wall':>6s} {'x RT':>6s}"
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenarios", nargs="+", default=["s1", "s2", "s3"])
    parser.add_argument("--methods", nargs="+", default=["idvd"], choices=METHODS)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--uncertainty", type=float, default=None)
    parser.add_argument("--lag", action="store_true")
    parser.add_argument("--substeps", action="store_true")
    args = parser.parse_args()

    settings = SitlSettings.load()
    print(
        f"control {settings.control_rate_hz:g} Hz, {settings.substeps} RK4 step(s) per period, "
        f"noise {dataclasses.asdict(settings.navigation_noise)}, uncertainty "
        f"{settings.uncertainty if args.uncertainty is None else args.uncertainty}, "
        f"seeds {args.seeds}; errors are the worst over the seeds"
    )
    print(HEADER)
    print("-" * len(HEADER))
    for method in args.methods:
        gen = make_generator(method)
        for name in args.scenarios:
            scenario = load_scenario(name)
            t0 = time.perf_counter()
            gen.nlp_for(DockingProblem.from_scenario(scenario))
            build = time.perf_counter() - t0
            runs = [
                run_sitl(
                    scenario,
                    method,
                    generator=gen,
                    settings=settings,
                    seed=seed,
                    uncertainty=args.uncertainty,
                )
                for seed in range(args.seeds)
                for _ in range(1 if seed else args.repeat)
            ]
            print(_row(name, method, runs, build))

    if args.lag or args.substeps:
        scenario = load_scenario("s1")
        gen = make_generator("idvd")
        sim = load_sim_vehicle("flinders_auv")
    if args.lag:
        print("\nS1, idvd: thruster time constant (the controller's lead follows it)")
        print(HEADER)
        for lag in (0.1, 0.2, 0.3, 0.4, 0.5):
            r = run_sitl(
                scenario,
                "idvd",
                generator=gen,
                settings=settings,
                sim_vehicle=dataclasses.replace(sim, thruster_time_constant_s=lag),
            )
            print(_row("s1", f"τ={lag:.1f}", [r], 0.0))
    if args.substeps:
        runs = [
            run_sitl(
                scenario, "idvd", generator=gen, settings=dataclasses.replace(settings, substeps=n)
            )
            for n in (1, 8)
        ]
        a, b = (r.histories["state"] for r in runs)
        k = min(len(a), len(b))
        print(
            f"\nS1, idvd: 1 vs 8 RK4 steps per control period: max position difference "
            f"{np.max(np.linalg.norm(a[:k, :3] - b[:k, :3], axis=1)):.2e} m, heading "
            f"{np.degrees(np.max(np.abs(a[:k, 5] - b[:k, 5]))):.2e} deg; loop "
            f"{runs[0].loop_wall_time_s:.3f} s vs {runs[1].loop_wall_time_s:.3f} s"
        )


if __name__ == "__main__":
    main()
