"""``auv-dock sitl``: plan a scenario, fly the plan in closed loop on the 6-DoF simulator (traveling
waypoint + sliding-mode controller at the control rate) and report the docking-enabling conditions
(3-52), the geometric capture check, tracking, energy and speed; optionally plot the run."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from auv_dock_guidance.commands.common import (
    EXIT_OK,
    EXIT_SOLVER_FAILED,
    add_scenario_arguments,
    figure_file,
    scenario_from_args,
)
from auv_dock_guidance.core.generators import METHODS

from .common import seed


def _uncertainty(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and 0.0 <= value < 1.0):
        raise argparse.ArgumentTypeError(f"expected a number in [0, 1), got {text}")
    return value


def register(sub: Any) -> None:
    sitl = sub.add_parser(
        "sitl",
        help="plan and fly a docking mission on the 6-DoF simulator",
        description="Plan, fly in closed loop (6-DoF model, thruster lag, "
        "navigation noise) and judge the arrival by (3-52).",
    )
    add_scenario_arguments(sitl)
    sitl.add_argument("--method", choices=METHODS, default="idvd", help="trajectory generator")
    sitl.add_argument(
        "--seed",
        type=seed,
        metavar="N",
        help="seed of the navigation noise and uncertainty draw (default: config/sim/sitl.yaml)",
    )
    sitl.add_argument(
        "--uncertainty",
        type=_uncertainty,
        metavar="X",
        help="scale every hydrodynamic coefficient by U(1-X, 1+X), e.g. 0.1 "
        "(default: config/sim/sitl.yaml)",
    )
    sitl.add_argument("--json", action="store_true", help="print exactly one JSON object")
    sitl.add_argument(
        "--plot",
        type=figure_file,
        metavar="FILE.png",
        help="write planned vs flown path, states and thrusts",
    )
    sitl.set_defaults(handler=run)


def _fmt(value: float | None, spec: str) -> str:
    return "n/a" if value is None else format(value, spec)


def _table(report: dict[str, Any]) -> str:
    e, tol, ok = report["errors"] or {}, report["tolerances"], report["within_tolerances"]
    cap, trk, nfz = report["capture"], report["tracking"] or {}, report["nfz"]

    def err(key: str, unit: str, spec: str) -> str:
        if key not in e:
            return "n/a"
        mark = "ok" if ok.get(key) else "EXCEEDS"
        return f"{format(e[key], spec)} {unit} (<= {format(tol[key], 'g')}; {mark})"

    rows = [
        ("scenario", f"{report['scenario']} ({report['method']})"),
        ("result", f"{'DOCKED' if report['docked'] else 'NOT DOCKED'}: {report['message']}"),
        (
            "plan",
            f"{report['plan']['status']}, tf = {report['plan']['tf_s']:.2f} s, solved in "
            f"{report['plan']['solve_time_s']:.3f} s",
        ),
        ("arrival time", f"{_fmt(report['arrival_time_s'], '.2f')} s"),
        ("position error", err("position_m", "m", ".3f")),
        ("heading error", err("heading_deg", "deg", ".2f")),
        ("surge error", err("surge_m_s", "m/s", ".4f")),
        ("heave error", err("heave_m_s", "m/s", ".4f")),
        ("yaw-rate error", err("yaw_rate_deg_s", "deg/s", ".2f")),
        (
            "capture",
            f"nose {_fmt(cap['radial_m'], '.3f')} m off axis (R_d "
            f"{tol['mouth_radius_m']:g}), approach {_fmt(cap['approach_deg'], '.2f')} deg "
            f"(<= {tol['approach_deg']:g}): "
            f"{'captured' if cap['inside_mouth'] and cap['aligned'] else 'MISSED'}",
        ),
        (
            "tracking",
            f"max cross-track {_fmt(trk.get('max_cross_track_m'), '.3f')} m, RMS "
            f"{_fmt(trk.get('rms_m'), '.3f')} m",
        ),
        (
            "no-fly zones",
            "none"
            if nfz["min_clearance_m"] is None
            else f"min clearance {nfz['min_clearance_m']:.2f} m"
            + (" (ENTERED)" if nfz["entered"] else ""),
        ),
        (
            "energy J (4-9)",
            f"{_fmt(report['energy_J_actual'], '.4f')} flown, "
            f"{_fmt(report['energy_J_planned'], '.4f')} planned",
        ),
        (
            "speed",
            f"{report['sim_time_s']:.1f} s simulated in {report['wall_time_s']:.3f} s "
            f"(x{_fmt(report['real_time_factor'], '.0f')} real time)",
        ),
    ]
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def run(args: argparse.Namespace) -> int:
    from ..core.sitl import SitlSettings, run_sitl  # scipy etc. only when the command runs

    scenario = scenario_from_args(args)
    settings = SitlSettings.load(args.config_dir)
    result = run_sitl(
        scenario,
        args.method,
        config_dir=args.config_dir,
        settings=settings,
        seed=args.seed,
        uncertainty=args.uncertainty,
    )
    report = result.as_dict()
    if args.plot is not None and result.histories:
        from ..plots_sitl import plot_sitl  # matplotlib only when asked for

        report["plot"] = str(plot_sitl(result, scenario, args.plot))
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(_table(report))
        if "plot" in report:
            print(f"plot written to {report['plot']}")
    return EXIT_OK if result.docked else EXIT_SOLVER_FAILED
