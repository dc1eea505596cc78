"""``auv-dock demo``: the online docking demo (thesis 5.4) with every node in one process on sim
time, recorded to ``DIR/run.mcap``; prints progress and the docking report, writes
``DIR/report.json`` and the figures."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from auv_dock_guidance.commands.common import (
    EXIT_BAD_INPUT,
    EXIT_OK,
    EXIT_SOLVER_FAILED,
    positive_int,
    selected_scenario,
)

from .common import non_negative_float, seed


def domain_id(text: str) -> int:
    """A ROS domain id (0-232, the range Fast DDS maps to ports)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if not 0 <= value <= 232:
        raise argparse.ArgumentTypeError(f"domain id must be in 0..232, got {value}")
    return value


def register(sub: Any) -> None:
    demo = sub.add_parser(
        "demo", help="run the online docking demo (all nodes, recorded)", description=__doc__
    )
    which = demo.add_mutually_exclusive_group()
    which.add_argument(
        "--scenario",
        default="s5",
        metavar="NAME_OR_PATH",
        help="scenario (default: s5, the thesis's online scenario with a realistic USBL; "
        "s5_thesis: with the thesis's fix every 40 s)",
    )
    which.add_argument(
        "--scenario-file",
        type=Path,
        metavar="PATH",
        help="a scenario file of your own (e.g. with an online: section, docs/design.md §13)",
    )
    demo.add_argument(
        "--out",
        type=Path,
        default=Path("out/demo"),
        metavar="DIR",
        help="output directory: run.mcap, report.json, figures (default out/demo)",
    )
    demo.add_argument(
        "--real-time-factor",
        type=non_negative_float,
        default=0.0,
        metavar="X",
        help="simulate X times faster than real time; 0 (default) as fast as possible",
    )
    demo.add_argument("--seed", type=seed, default=0, help="seed of noise and USBL errors")
    demo.add_argument(
        "--vehicles",
        type=positive_int,
        default=1,
        metavar="N",
        help="N vehicles in namespaces v1..vN, each with its own station and clock "
        "(default 1, in the root namespace)",
    )
    demo.add_argument(
        "--domain-id",
        type=domain_id,
        default=None,
        metavar="ID",
        help="ROS domain of the demo graph (default: $ROS_DOMAIN_ID); the demo "
        "refuses a domain where another auv-dock graph runs",
    )
    demo.add_argument(
        "--bag",
        action="store_true",
        help="record a rosbag2 bag directory DIR/run (run_0.mcap + metadata.yaml) "
        "instead of DIR/run.mcap",
    )
    demo.add_argument("--json", action="store_true", help="print exactly one JSON object")
    demo.add_argument(
        "--config-dir",
        type=Path,
        metavar="DIR",
        help="configuration directory (default: the repository's config/)",
    )
    demo.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from auv_dock_guidance.core.config import load_scenario

    from ..demo import demo_report, print_progress, run_demo
    from ..plots_recording import StationTrack, plot_run
    from .report import report_table

    scenario = selected_scenario(args)
    assert scenario is not None  # --scenario has a default
    try:
        result = run_demo(
            scenario,
            args.out,
            real_time_factor=args.real_time_factor,
            seed=args.seed,
            config_dir=args.config_dir,
            progress=print_progress,
            vehicles=args.vehicles,
            domain_id=args.domain_id,
            bag=args.bag,
        )
    except (ValueError, RuntimeError) as err:
        print(f"\nauv-dock demo: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(file=sys.stderr)
    report = demo_report(result)
    dock = load_scenario(scenario, args.config_dir).dock  # a moving one from t = 0 (sim clock)
    velocity = dock.velocity
    station = StationTrack(dock.position, velocity) if velocity is not None else None
    report["plots"] = [str(p) for p in plot_run(result.recording, args.out, station)]
    (Path(args.out) / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(report_table(result.summary))
        lat = report["replan_latency_ms"]
        if lat["median"] is not None:
            print(
                f"replan latency: median {lat['median']:.1f} ms, max {lat['max']:.1f} ms "
                f"(estimate in -> trajectory out)"
            )
        print(
            f"sim {report['sim_time_s']:.1f} s in {report['wall_time_s']:.1f} s wall "
            f"({report['real_time_factor']:.1f}x real time); "
            f"{report['mcap']['messages']} messages in {report['mcap']['path']}"
        )
        if report["mcap"]["lost"]:
            print(f"LOST in recording: {report['mcap']['lost']}")
        if report["mcap"]["foreign"]:
            print(
                f"FOREIGN messages in recording (another graph on the domain?): "
                f"{report['mcap']['foreign']}"
            )
        if len(report["vehicles"]) > 1:
            for ns, v in report["vehicles"].items():
                print(
                    f"{ns}: "
                    + (
                        "no report"
                        if v is None
                        else f"{'docked' if v['docked'] else 'NOT docked'}, "
                        f"{v['position_error_m']:.3f} m"
                    )
                )
        print(f"report: {Path(args.out) / 'report.json'}; plots: {', '.join(report['plots'])}")
    return EXIT_OK if report["docked"] else EXIT_SOLVER_FAILED
