"""Wall time of a Monte Carlo campaign (default: 200 MC1 trials of S1 with IDVD) on a dask
LocalCluster of 1 and of 2 worker processes, the speedup, docked rates, per-trial times, and
whether both runs gave the same per-trial results (issue #6 targets: 200 trials <= 5 min on this
2-core machine, speedup >= 1.7).

``cpu med s``: median CPU time of a trial's worker thread; ``cores used``: the trials' CPU time
over the run's wall time (what the shared machine gave the workers); ``client cpu s``: CPU of
this process (client, scheduler, JSONL writes, progress bar); ``load``: 1-min load average at the
start (other users' processes included).

Each run starts its own cluster (its start-up is counted in the wall time and also printed apart)
and writes its trials under ``--out`` (default: a temporary directory, removed afterwards).

    .venv/bin/python bench/bench_campaign.py [--test mc1] [--trials 200] [--workers 1,2]
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from auv_dock_sim.campaigns.runner import CampaignSpec, campaign_client, run_campaign
from auv_dock_sim.campaigns.sampling import TESTS, load_campaign_config

#: Record fields that a trial's draw determines (wall times and worker names excluded).
RESULT_KEYS = ("docked", "message", "J", "position_error_m", "heading_error_deg")


_SPIN = "x = 0\nfor i in range(15_000_000):\n    x += i\n"


def _spin(copies: int) -> float:
    """Wall time of ``copies`` plain CPU-bound Python processes started together."""
    start = time.perf_counter()
    procs = [subprocess.Popen([sys.executable, "-c", _SPIN]) for _ in range(copies)]
    for p in procs:
        p.wait()
    return time.perf_counter() - start


def machine_ceiling(copies: int) -> float:
    """What the shared machine gives now: throughput of ``copies`` concurrent CPU-bound
    processes over one (2.0 on two idle cores; dask-free control for the speedup)."""
    before = _spin(1)
    together = _spin(copies)
    one = 0.5 * (before + _spin(1))  # singles on both sides: the load drifts
    return copies * one / together


def _bench(spec: CampaignSpec, workers: int, out: Path) -> dict[str, object]:
    config = load_campaign_config()
    load = os.getloadavg()[0]
    start, own_cpu = time.perf_counter(), resource.getrusage(resource.RUSAGE_SELF)
    with campaign_client(workers) as client:
        up = time.perf_counter() - start
        outcome = run_campaign(spec, config, out, client=client, progress=True)
    wall = time.perf_counter() - start
    used = resource.getrusage(resource.RUSAGE_SELF)
    client_cpu = used.ru_utime + used.ru_stime - own_cpu.ru_utime - own_cpu.ru_stime
    per_trial = [r["trial_wall_time_s"] for r in outcome.records]
    cpu = [r["trial_cpu_time_s"] for r in outcome.records]
    solve = [r["solve_time_s"] for r in outcome.records if r.get("solve_time_s") is not None]
    return {
        "workers": workers,
        "wall": wall,
        "cluster_start": up,
        "trials_wall": outcome.wall_time_s,
        "records": outcome.records,
        "docked": sum(bool(r["docked"]) for r in outcome.records),
        "raised": sum(r["status"] == "error" for r in outcome.records),
        "trial_median": statistics.median(per_trial),
        "trial_max": max(per_trial),
        "cpu_median": statistics.median(cpu),
        "cpu_share": sum(cpu) / outcome.wall_time_s,
        "client_cpu": client_cpu,
        "load": load,
        "solve_median": statistics.median(solve) if solve else float("nan"),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--test", choices=TESTS, default="mc1")
    parser.add_argument("--scenario", default="s1")
    parser.add_argument("--method", default="idvd")
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    parser.add_argument("--out", type=Path, help="keep the trials under OUT/w<W>")
    args = parser.parse_args()
    config = load_campaign_config()
    spec = CampaignSpec(
        test=args.test,
        scenario=args.scenario,
        method=args.method,
        seed=args.seed,
        trials=args.trials,
        uncertainty=config.uncertainty,
    )
    counts = [int(w) for w in args.workers.split(",")]
    ceilings = {}
    with tempfile.TemporaryDirectory() as tmp:
        root = args.out or Path(tmp)
        runs = []
        for w in counts:
            ceilings[w] = machine_ceiling(w) if w > 1 else 1.0
            runs.append(_bench(spec, w, root / f"w{w}"))
    print(
        f"\n{args.trials} x {args.test} on {args.scenario} with {args.method} "
        f"(seed {args.seed}, uncertainty {config.uncertainty:g})"
    )
    print(
        f"{'workers':>7} {'wall s':>8} {'start s':>8} {'trials s':>9} {'s/trial':>8} "
        f"{'trial med s':>11} {'trial max s':>11} {'solve med s':>11} {'docked':>9} "
        f"{'raised':>6} {'cpu med s':>9} {'cores used':>10} {'client cpu s':>12} {'load':>5}"
    )
    for r in runs:
        print(
            f"{r['workers']:>7} {r['wall']:>8.1f} {r['cluster_start']:>8.1f} "
            f"{r['trials_wall']:>9.1f} {r['wall'] / args.trials:>8.3f} "
            f"{r['trial_median']:>11.3f} {r['trial_max']:>11.3f} {r['solve_median']:>11.3f} "
            f"{r['docked']:>4}/{args.trials:<4} {r['raised']:>6} {r['cpu_median']:>9.3f} "
            f"{r['cpu_share']:>10.2f} {r['client_cpu']:>12.1f} {r['load']:>5.1f}"
        )
    base = runs[0]
    for r in runs[1:]:
        same = all(
            tuple(a.get(k) for k in RESULT_KEYS) == tuple(b.get(k) for k in RESULT_KEYS)
            for a, b in zip(base["records"], r["records"])
        )
        print(
            f"speedup {base['workers']} -> {r['workers']} workers: "
            f"{base['wall'] / r['wall']:.2f}x (wall), "
            f"{base['trials_wall'] / r['trials_wall']:.2f}x (trials only); "
            f"per-trial results identical: {same}; machine ceiling just before "
            f"(plain CPU-bound processes, {r['workers']} at once vs 1): "
            f"{ceilings[r['workers']]:.2f}x"
        )


if __name__ == "__main__":  # dask's worker processes re-import this module
    main()
