"""``auv-dock replay FILE.mcap|BAG_DIR``: publish a recording's topics with their original timing
(and ``/clock`` from it) so nodes on sim time can be re-run against recorded data; it starts once
the graph's subscribers are matched (see :mod:`auv_dock_sim.nodes.mcap_replay`) and exits when
done. An unfinalised or damaged file is replayed as far as it is readable (one warning line)."""

from __future__ import annotations

import argparse
from typing import Any

from auv_dock_guidance.commands.common import positive_float

from .common import non_negative_float


def register(sub: Any) -> None:
    p = sub.add_parser(
        "replay",
        help="publish an MCAP recording's topics on the ROS graph",
        description="Replay a recording (mcap_replay node in this process) with "
        "its original timing; exits when every message is out.",
    )
    p.add_argument("path", metavar="FILE.mcap|BAG_DIR", help="recording to replay")
    p.add_argument(
        "--rate",
        type=positive_float,
        default=1.0,
        metavar="X",
        help="playback speed factor (default 1)",
    )
    p.add_argument("--topics", nargs="+", metavar="TOPIC", help="replay only these topics")
    p.add_argument(
        "--no-clock",
        action="store_true",
        help="do not publish /clock from the recording's log times",
    )
    p.add_argument(
        "--start-delay",
        type=non_negative_float,
        default=1.0,
        metavar="S",
        help="shortest wait for discovery before the first message (default 1 s)",
    )
    p.add_argument(
        "--wait-for",
        nargs="+",
        metavar="TOPIC",
        default=[],
        help="also wait until these topics have a matched subscriber",
    )
    p.add_argument(
        "--no-wait-for-graph",
        action="store_true",
        help="do not wait for the subscriptions the graph lists on replayed topics",
    )
    p.add_argument(
        "--wait-timeout",
        type=non_negative_float,
        default=10.0,
        metavar="S",
        help="start anyway after this long, with a warning (default 10 s)",
    )
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from rclpy.parameter import Parameter

    from ..nodes.mcap_replay import run_replay

    overrides = [
        Parameter("input", value=str(args.path)),
        Parameter("rate", value=args.rate),
        Parameter("publish_clock", value=not args.no_clock),
        Parameter("start_delay_s", value=float(args.start_delay)),
        Parameter("wait_for_graph", value=not args.no_wait_for_graph),
        Parameter("wait_timeout_s", value=float(args.wait_timeout)),
    ]
    if args.topics:
        overrides.append(Parameter("topics", Parameter.Type.STRING_ARRAY, list(args.topics)))
    if args.wait_for:
        overrides.append(
            Parameter("wait_for_topics", Parameter.Type.STRING_ARRAY, list(args.wait_for))
        )
    return run_replay(parameter_overrides=overrides, prog="auv-dock replay")
