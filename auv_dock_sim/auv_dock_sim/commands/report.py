"""``auv-dock report PATH``: re-render a report from what was persisted.

PATH a campaign directory (or a directory holding several, e.g. the output of
``auv-dock campaign --test all``): the summary (success rate, mean +- std of J, ES, solve time and
arrival errors) and the figures, from ``trials.jsonl`` alone. PATH a ``*.mcap`` recording or a
rosbag2 bag directory (``metadata.yaml`` or ``*.mcap`` files, no ``trials.jsonl``):
:func:`report_main`, plots and the docking report of the recorded run, also of unfinalised and
damaged files (:mod:`auv_dock_sim.recording` reads them, no ROS graph needed).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from auv_dock_guidance.commands.common import EXIT_BAD_INPUT, EXIT_OK, EXIT_SOLVER_FAILED


def register(sub: Any) -> None:
    p = sub.add_parser(
        "report",
        help="re-render a campaign report (or an MCAP recording's)",
        description="Summary and figures of a persisted campaign directory, or "
        "the report of a *.mcap recording.",
    )
    p.add_argument(
        "path",
        type=Path,
        metavar="PATH",
        help="a campaign directory (trials.jsonl), a *.mcap file or a bag directory",
    )
    p.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help="where the figures go (default: the campaign directory)",
    )
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--json", action="store_true", help="print exactly one JSON object")
    p.set_defaults(handler=run)


def _fmt(value: float | None, spec: str) -> str:
    return "n/a" if value is None else format(value, spec)


def report_table(summary: Mapping[str, Any]) -> str:
    """The docking report of :func:`auv_dock_sim.recording.summarise` as an aligned text table
    (``n/a`` for what the recording does not hold, e.g. fields older recordings lack)."""
    e, tol, ok = (
        summary["errors"] or {},
        summary["tolerances"] or {},
        summary["within_tolerances"] or {},
    )
    cap = summary.get("capture") or {}

    def err(key: str, unit: str, spec: str) -> str:
        if e.get(key) is None:
            return "n/a"
        mark = "ok" if ok.get(key) else "EXCEEDS"
        return f"{format(e[key], spec)} {unit} (<= {format(tol[key], '.4g')}; {mark})"

    if cap.get("captured") is None:
        capture = "n/a"
    else:
        capture = (
            f"nose {_fmt(cap['radial_m'], '.3f')} m off axis (R_d "
            f"{_fmt(cap['mouth_radius_m'], 'g')}), approach "
            f"{_fmt(cap['approach_deg'], '.2f')} deg (<= "
            f"{_fmt(cap['approach_tolerance_deg'], '.4g')}): "
            f"{'captured' if cap['captured'] else 'MISSED'}"
        )
    clearance = (summary.get("nfz") or {}).get("min_clearance_m")
    plans, mcap = summary["plans"], summary["mcap"]
    sim = summary["sim_time_s"]
    rows = [
        ("result", f"{'DOCKED' if summary['docked'] else 'NOT DOCKED'}: {summary['message']}"),
        ("position error", err("position_m", "m", ".3f")),
        ("heading error", err("heading_deg", "deg", ".2f")),
        ("surge error", err("surge_m_s", "m/s", ".4f")),
        ("heave error", err("heave_m_s", "m/s", ".4f")),
        ("yaw-rate error", err("yaw_rate_deg_s", "deg/s", ".2f")),
        ("capture", capture),
        # a recording older than the field has no verdict on zones; None otherwise: no zones
        (
            "no-fly zones",
            "n/a"
            if summary.get("arrived") is None
            else "none"
            if clearance is None
            else f"min clearance {clearance:.2f} m" + (" (ENTERED)" if clearance < 0.0 else ""),
        ),
        (
            "plans",
            f"{plans['count']} solves: {plans['accepted']} accepted, "
            f"{plans['rejected']} rejected ({plans['trajectories']} trajectories)",
        ),
        ("sim time", "n/a" if sim is None else f"{sim:.1f} s"),
        ("recording", f"{mcap['path']}: {mcap['messages']} messages"),
    ]
    rows += [(f"  {topic}", str(count)) for topic, count in sorted(mcap["topics"].items())]
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def report_main(path: Path, out_dir: Path | None, as_json: bool) -> int:
    """``auv-dock report FILE.mcap``: plots and the docking report of a recorded run.

    Writes the figures of :func:`auv_dock_sim.plots_recording.plot_run` to ``out_dir`` (default:
    the directory the file, or the bag directory, is in) and prints :func:`report_table`, or
    with ``as_json`` exactly one JSON object (:func:`auv_dock_sim.recording.summarise` plus
    ``plots``).

    ``path`` may be a rosbag2 bag directory. An unfinalised, truncated or damaged file is
    reported from what is readable of it, with one warning line on stderr saying how much that
    is (:meth:`auv_dock_sim.recording.ScanReport.describe`).

    Returns
    -------
    int
        0 docked, 1 the recording says not docked (or has no docking report), 2 the file is
        missing or nothing of it is readable, or MCAP reading is not available (one-line message
        on stderr).
    """
    path = Path(path)
    try:
        from ..recording import RecordingError, load_run, summarise
    except ImportError as err:
        print(f"auv-dock: error: {path}: MCAP reports are not available ({err})", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        run = load_run(path)
    except RecordingError as err:
        print(f"auv-dock report: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if run.scan is not None and not run.scan.complete:
        print(f"auv-dock report: warning: {run.scan.describe()}", file=sys.stderr)
    summary = summarise(run)
    from ..plots_recording import plot_run  # matplotlib only when a report is made

    summary["plots"] = [
        str(p) for p in plot_run(run, path.parent if out_dir is None else Path(out_dir))
    ]  # a bag: beside it
    if as_json:
        print(json.dumps(summary, indent=2))
    else:
        print(report_table(summary))
        print("plots written: " + ", ".join(summary["plots"]))
    return EXIT_OK if summary["docked"] else EXIT_SOLVER_FAILED


def _mcap(args: argparse.Namespace) -> int:
    return int(report_main(args.path, args.out, args.json))


def _is_bag_directory(path: Path) -> bool:
    if not path.is_dir() or (path / "trials.jsonl").exists():
        return False
    return (path / "metadata.yaml").is_file() or any(path.glob("*.mcap"))


def run(args: argparse.Namespace) -> int:
    if args.path.suffix == ".mcap" or _is_bag_directory(args.path):
        return _mcap(args)
    if not args.path.is_dir():
        print(
            f"auv-dock: error: {args.path}: not a campaign directory or *.mcap file",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    from ..campaigns.report import render_report
    from .campaign import summary_line

    report, written = render_report(args.path, args.out, figures=not args.no_figures)
    if args.json:
        print(json.dumps(report, indent=2))
        return EXIT_OK
    for summary in report.get("campaigns", {"": report}).values():
        print(summary_line(summary))
    for path in written:
        print(f"figure written to {path}")
    return EXIT_OK
