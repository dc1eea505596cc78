"""The online docking demo (S5, the whole ROS graph in one process) over several seeds: docking
errors against the TRUE station, the error of the station estimate the last plan aimed at ("aim m":
the part of the position error the guidance cannot remove), plans, replan latency (estimate in ->
trajectory out, wall) and the real-time factor.

    .venv/bin/python bench/bench_demo.py [--seeds 0 1 2 ...] [--scenario s5] [--out DIR]
        [--config-dir DIR] 2>/dev/null
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

import numpy as np

from auv_dock_guidance.core.config import apply_overrides, load_scenario
from auv_dock_guidance.core.idvd import IdvdGenerator, IdvdSettings
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.replanner import ReplannerSettings
from auv_dock_sim.demo import demo_report, run_demo


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(8)))
    parser.add_argument("--scenario", default="s5")
    parser.add_argument("--out", type=Path, default=Path("out/bench_demo"))
    parser.add_argument(
        "--config-dir",
        type=Path,
        default=None,
        help="configuration directory (default: the package's config/)",
    )
    args = parser.parse_args()
    scenario = load_scenario(args.scenario, args.config_dir)
    dock = scenario.dock
    psi = dock.arrival_heading_rad
    planner = ReplannerSettings.load(args.config_dir)
    if scenario.online is not None:  # the planner's values for this scenario
        planner = apply_overrides(planner, scenario.online.planner)
    standoff = planner.arrival_standoff_m * np.array([np.cos(psi), np.sin(psi), 0.0])
    print(
        f"{'seed':>4s} {'docked':>6s} {'pos m':>6s} {'aim m':>6s} {'head deg':>8s} {'du m/s':>7s} "
        f"{'dw m/s':>7s} {'dr deg/s':>8s} {'plans':>5s} {'acc':>3s} {'lat med ms':>10s} "
        f"{'lat max ms':>10s} {'wall s':>6s} {'x RT':>5s} {'lost':>4s}"
    )
    # the planner's compiled NLP functions in the cache before the first seed (no timing of the
    # uncompiled solves of a cold cache)
    IdvdGenerator(IdvdSettings.load(args.config_dir)).prepare(
        DockingProblem.from_scenario(scenario), wait_for_compilation=True
    )
    rows = []
    for seed in args.seeds:
        run = run_demo(
            args.scenario, args.out / f"seed{seed}", seed=seed, config_dir=args.config_dir
        )
        r = demo_report(run)
        e = {k: (v if v is not None else float("nan")) for k, v in (r["errors"] or {}).items()}
        lat = {
            k: (v if v is not None else float("nan"))
            for k, v in r["replan_latency_ms"].items()
            if k != "all"
        }
        rows.append(r)
        plans = run.recording.plans  # the accepted ones
        # the true station where the last plan ends (a moving one at that time)
        est = (
            float(
                np.linalg.norm(
                    plans[-1].states[-1, :3]
                    + standoff
                    - dock.position
                    - (0.0 if dock.velocity is None else dock.velocity * plans[-1].t[-1])
                )
            )
            if plans
            else float("nan")
        )
        print(
            f"{seed:4d} {str(r['docked']):>6s} {e.get('position_m', float('nan')):6.3f} {est:6.3f} "
            f"{e.get('heading_deg', float('nan')):8.2f} {e.get('surge_m_s', float('nan')):7.4f} "
            f"{e.get('heave_m_s', float('nan')):7.4f} {e.get('yaw_rate_deg_s', float('nan')):8.2f} "
            f"{r['plans']['count']:5d} {r['plans']['accepted']:3d} {lat['median']:10.1f} "
            f"{lat['max']:10.1f} {r['wall_time_s']:6.2f} {r['real_time_factor']:5.1f} "
            f"{sum(r['mcap']['lost'].values()) if r['mcap']['lost'] else 0:4d}",
            flush=True,
        )
    docked = sum(r["docked"] for r in rows)
    lat_all = [v for r in rows for v in r["replan_latency_ms"]["all"]] or [float("nan")]
    firsts = [r["replan_latency_ms"]["all"][0] for r in rows if r["replan_latency_ms"]["all"]]
    later = [v for r in rows for v in r["replan_latency_ms"]["all"][1:]]
    if firsts and later:  # the first plan of a run starts from the default guess, later ones warm
        print(
            f"first plans: median {statistics.median(firsts):.1f} ms over {len(firsts)}; "
            f"warm replans: median {statistics.median(later):.1f} ms over {len(later)}"
        )
    print(
        f"docked {docked}/{len(rows)}; replan latency median {statistics.median(lat_all):.1f} ms "
        f"(p99 {np.percentile(lat_all, 99):.1f}, max {max(lat_all):.1f}) over {len(lat_all)} "
        "plans; real-time factor median "
        f"{statistics.median(r['real_time_factor'] for r in rows):.1f}"
    )


if __name__ == "__main__":
    main()
