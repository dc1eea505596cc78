"""``auv-dock report PATH``: re-render a report from what was persisted.

PATH a campaign directory (or a directory holding several, e.g. the output of
``auv-dock campaign --test all``): the summary (success rate, mean +- std of J, ES, solve time and
arrival errors) and the figures, from ``trials.jsonl`` alone. PATH a ``*.mcap`` recording or a
rosbag2 bag directory (``metadata.yaml`` or ``*.mcap`` files, no ``trials.jsonl``): handed to
:func:`auv_dock_sim.recording.report_main`, which also reads unfinalised and damaged files.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from .common import EXIT_BAD_INPUT, EXIT_OK


def register(sub: Any) -> None:
    p = sub.add_parser("report", help="re-render a campaign report (or an MCAP recording's)",
                       description="Summary and figures of a persisted campaign directory, or "
                                   "the report of a *.mcap recording.")
    p.add_argument("path", type=Path, metavar="PATH",
                   help="a campaign directory (trials.jsonl), a *.mcap file or a bag directory")
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="where the figures go (default: the campaign directory)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--json", action="store_true", help="print exactly one JSON object")
    p.set_defaults(handler=run)


def _mcap(args: argparse.Namespace) -> int:
    try:
        from ..recording import report_main
    except ImportError as err:
        print(f"auv-dock: error: {args.path}: MCAP reports are not available ({err})",
              file=sys.stderr)
        return EXIT_BAD_INPUT
    return int(report_main(args.path, args.out, args.json))


def _is_bag_directory(path: Path) -> bool:
    if not path.is_dir() or (path / "trials.jsonl").exists():
        return False
    return (path / "metadata.yaml").is_file() or any(path.glob("*.mcap"))


def run(args: argparse.Namespace) -> int:
    if args.path.suffix == ".mcap" or _is_bag_directory(args.path):
        return _mcap(args)
    if not args.path.is_dir():
        print(f"auv-dock: error: {args.path}: not a campaign directory or *.mcap file",
              file=sys.stderr)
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
