"""``auv-dock campaign``: Monte Carlo robustness campaigns MC1-MC3 (thesis 4.8, 5.5) on
dask.distributed -- each trial plans a perturbed scenario and flies it in the 6-DoF SITL with
+-10 % hydrodynamic uncertainty in the simulator; every trial is persisted as it ends (resumable).
The ``online`` test flies the whole online loop per trial (USBL fixes, estimator, replanner,
controller; docs/design.md §13) and judges it against the true, perturbed station.

Exit status: 0 when every trial ran (docked or not: not docking is a result), 1 when a trial
raised (recorded with its error), 2 for bad input, 130 after Ctrl-C (the finished trials are
kept; ``--resume`` continues)."""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from pathlib import Path
from typing import Any

from auv_dock_guidance.commands.common import (
    EXIT_OK,
    EXIT_SOLVER_FAILED,
    positive_int,
    selected_scenario,
)
from auv_dock_guidance.core.generators import METHODS

from .common import seed

#: Exit status after Ctrl-C (128 + SIGINT, as a shell reports it).
EXIT_INTERRUPTED = 130

_SCHEDULER = re.compile(r"^(tcp|tls|inproc|ucx|ws|wss)://\S+$")


def _scheduler(text: str) -> str:
    if not _SCHEDULER.match(text):
        raise argparse.ArgumentTypeError(
            f"expected a scheduler address like tcp://HOST:PORT, got {text!r}"
        )
    return text


def register(sub: Any) -> None:
    from ..campaigns.sampling import TESTS

    p = sub.add_parser(
        "campaign",
        help="Monte Carlo robustness campaign (MC1-MC3, online) on dask",
        description="Run MC1 (start pose), MC2 (dock pose) or MC3 (cross current) "
        "trials, each a plan plus a 6-DoF SITL flight with "
        "hydrodynamic uncertainty, or online trials (the whole online loop with its USBL "
        "against a perturbed station), on a dask cluster.",
    )
    p.add_argument("--test", required=True, choices=(*TESTS, "all"), help="which campaign")
    which = p.add_mutually_exclusive_group()
    which.add_argument(
        "--scenario",
        metavar="NAME|PATH",
        help="nominal scenario (default: the test's in the campaign file: s1; online: s5)",
    )
    which.add_argument(
        "--scenario-file",
        type=Path,
        metavar="PATH",
        help="a scenario file of your own as the nominal scenario (e.g. an online scenario)",
    )
    p.add_argument(
        "--trials",
        type=positive_int,
        metavar="N",
        help="trials per test (default: the campaign file's, 200)",
    )
    p.add_argument(
        "--seed",
        type=seed,
        default=0,
        metavar="K",
        help="campaign seed: trial i of a test always draws the same values",
    )
    p.add_argument("--method", choices=METHODS, default="idvd", help="trajectory generator")
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=positive_int,
        metavar="W",
        help="local worker processes, one thread each (default: the cores)",
    )
    where.add_argument(
        "--scheduler",
        type=_scheduler,
        metavar="tcp://HOST:PORT",
        help="run on an existing dask scheduler instead of a local cluster",
    )
    p.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help="campaign directory (default: out/campaigns/<scenario>-<method>-seed<K>/"
        "<test>); --test all writes DIR/mc1, DIR/mc2, DIR/mc3",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue the campaign stored in DIR (skips the trials already there)",
    )
    p.add_argument(
        "--campaign-file",
        type=Path,
        metavar="PATH",
        help="campaign ranges (default: <config-dir>/campaigns/mc.yaml)",
    )
    p.add_argument(
        "--config-dir",
        type=Path,
        metavar="DIR",
        help="configuration directory (default: the repository's config/)",
    )
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument(
        "--json",
        action="store_true",
        help="print exactly one JSON object (progress and logs go to stderr)",
    )
    p.set_defaults(handler=run)


def summary_line(s: dict[str, Any]) -> str:
    """One line of a campaign summary (:func:`auv_dock_sim.campaigns.report.summarize`)."""

    def ms(key: str, spec: str) -> str:
        m = s[key]
        if m["mean"] is None:
            return "n/a"
        std = "n/a" if m["std"] is None else format(m["std"], spec)
        return f"{format(m['mean'], spec)} +- {std}"

    return (
        f"{s['test']} {s['method']} on {s['scenario']}: {s['docked']}/{s['trials']} docked "
        f"({100.0 * (s['success_rate'] or 0.0):.1f} %), {s['errors']} raised; "
        f"J {ms('J', '.4f')}, ES {ms('es_percent', '.1f')} %, "
        f"solve {ms('solve_time_s', '.3f')} s, position error {ms('position_error_m', '.3f')} "
        f"m (max {s['position_error_m']['max'] or float('nan'):.3f}), heading error "
        f"{ms('heading_error_deg', '.2f')} deg (max "
        f"{s['heading_error_deg']['max'] or float('nan'):.2f}); "
        + (
            "wall time n/a"
            if s["wall_time_s"] is None
            else f"{s['wall_time_s']:.1f} s on {s['workers']} worker"
            + ("" if s["workers"] == 1 else "s")
        )
    )


def _run_tests(
    args: argparse.Namespace,
    config: Any,
    tests: tuple[str, ...],
    scenarios: dict[str, str],
    trials: int,
    root: Path,
) -> tuple[dict[str, dict[str, Any]], int, float]:
    """Run each test on one client; the summaries, the worker count and the cluster start time."""
    from ..campaigns.report import render_report, summarize
    from ..campaigns.runner import CampaignSpec, campaign_client, run_campaign, worker_threads

    start = time.perf_counter()
    config_dir = str(args.config_dir.resolve()) if args.config_dir is not None else None
    summaries: dict[str, dict[str, Any]] = {}
    with campaign_client(args.workers, args.scheduler) as client:
        workers = worker_threads(client)
        cluster_start = time.perf_counter() - start
        for test in tests:
            directory = root / test if args.test == "all" or args.out is None else root
            spec = CampaignSpec(
                test=test,
                scenario=scenarios[test],
                method=args.method,
                seed=args.seed,
                trials=trials,
                uncertainty=config.uncertainty,
                config_dir=config_dir,
            )
            outcome = run_campaign(spec, config, directory, client=client, resume=args.resume)
            summary = summarize(
                outcome.records,
                {"spec": spec.identity()},
                wall_time_s=outcome.wall_time_s,
                workers=workers,
                ran=outcome.ran,
                out=str(directory),
            )
            if not args.no_figures:
                summary["figures"] = render_report(directory)[0]["figures"]
            summaries[test] = summary
            if not args.json:
                print(summary_line(summary))
            else:
                print(summary_line(summary), file=sys.stderr)
    return summaries, workers, cluster_start


def run(args: argparse.Namespace) -> int:
    from auv_dock_guidance.core.config import load_scenario

    from ..campaigns.sampling import TESTS, load_campaign_config

    config = load_campaign_config(args.campaign_file, args.config_dir)
    given = selected_scenario(args)
    tests = TESTS if args.test == "all" else (args.test,)

    def resolved(name: str) -> str:
        nominal = load_scenario(name, args.config_dir)  # bad input fails before any cluster
        if nominal.source is not None and (Path(name).suffix or "/" in name):
            return str(nominal.source.resolve())  # workers may run in another directory
        return name

    scenarios = {test: resolved(given or config.scenario_of(test)) for test in tests}
    scenario = scenarios[tests[0]] if len(tests) == 1 else resolved(given or config.scenario)
    trials = args.trials or config.trials
    stem = Path(scenario).stem if Path(scenario).suffix else scenario
    root = args.out or Path("out") / "campaigns" / f"{stem}-{args.method}-seed{args.seed}"

    start = time.perf_counter()
    try:
        summaries, workers, cluster_start = _run_tests(args, config, tests, scenarios, trials, root)
    except KeyboardInterrupt:
        print(
            f"auv-dock: interrupted; the finished trials are stored under {root}: rerun the "
            "same command with --resume to continue",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    wall = time.perf_counter() - start
    if args.test == "all":
        report: dict[str, Any] = {
            "tests": summaries,
            "method": args.method,
            "scenario": scenario,
            "seed": args.seed,
            "trials": trials,
            "workers": workers,
            "wall_time_s": wall,
            "cluster_start_s": cluster_start,
            "out": str(root),
        }
    else:
        report = summaries[args.test]
        report["cluster_start_s"] = cluster_start
    if args.json:
        print(json.dumps(report, indent=2))
    elif args.test == "all":
        print(
            f"all tests: {wall:.1f} s on {workers} workers (cluster start included); "
            f"trials under {root}"
        )
    raised = sum(s["errors"] for s in summaries.values())
    return EXIT_SOLVER_FAILED if raised else EXIT_OK
