"""``auv-dock recover IN [-o OUT]``: rewrite whatever of a recording is readable as a finalised,
indexed copy (a file an ``mcap_recorder`` killed by SIGKILL or a power cut left without footer,
a truncated file, one with damaged chunks), and print what it kept.

IN is an ``*.mcap`` file or a rosbag2 bag directory. OUT (default ``IN.recovered.mcap`` for a
file, ``IN_recovered`` for a bag directory) is a bag directory with metadata.yaml unless it ends
in ``.mcap``. Exit status 0 when a copy was written (also with losses: the printed line says
what they are), 2 when nothing of IN is readable or OUT cannot be written.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from auv_dock_guidance.commands.common import EXIT_BAD_INPUT, EXIT_OK


def register(sub: Any) -> None:
    p = sub.add_parser(
        "recover",
        help="finalise a copy of an unfinalised or damaged recording",
        description="Rewrite the readable part of an MCAP recording (file or "
        "bag directory) as a finalised, indexed copy.",
    )
    p.add_argument("path", type=Path, metavar="IN", help="a *.mcap file or a bag directory")
    p.add_argument(
        "-o",
        "--output",
        type=Path,
        metavar="OUT",
        help="output: *.mcap for one file, else a bag directory (default: "
        "IN.recovered.mcap, or IN_recovered for a bag directory)",
    )
    p.add_argument(
        "--compression",
        choices=("zstd", "lz4", "none"),
        default="zstd",
        help="chunk compression of the copy (default zstd)",
    )
    p.add_argument("--json", action="store_true", help="print exactly one JSON object")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from ..recording import RecordingError, default_recovered_path, read_channels, recover

    output = args.output or default_recovered_path(args.path)
    try:
        scan = recover(args.path, output, compression=args.compression)
        kept = read_channels(output)
    except (RecordingError, OSError) as err:
        print(f"auv-dock recover: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    counts = {topic: info.count for topic, info in kept.items()}
    if args.json:
        print(
            json.dumps(
                {
                    "input": str(args.path),
                    "output": str(output),
                    "input_complete": scan.complete,
                    "messages": scan.messages,
                    "topics": counts,
                    "bytes_ignored": scan.bytes_ignored,
                    "log_start_ns": scan.log_start_ns,
                    "log_end_ns": scan.log_end_ns,
                    "problems": list(scan.problems),
                },
                indent=2,
            )
        )
        return EXIT_OK
    print(f"kept {scan.describe()}")
    for topic, count in counts.items():
        print(f"  {topic}: {count}")
    print(f"written to {output}")
    return EXIT_OK
