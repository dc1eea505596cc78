"""Fault injection into the auv-dock graph: the cases of test/system/fault_cases.py (the ones
test/system/test_faults.py asserts on), run once each, as a table of what was measured: faulty
inputs tried, node deaths (in-process nodes whose exception escaped into the executor, processes
that exited non-zero unasked), unexpected callback errors, rejections the nodes counted, the
outcome (docked, tracking, held safely, alive), messages missing from the case's recording,
and for the fix bursts the fixes nobody counted. One run per case: counts, not medians.

    .venv/bin/python bench/bench_faults.py [--cases NAME ...] [--out DIR] [--domain-id N]
        [--burst-queues 100 ...] 2>/dev/null
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--cases",
        nargs="+",
        default=None,
        help="case names (default: all; see fault_cases.INPUT_CASES and CASES)",
    )
    parser.add_argument("--out", type=Path, default=Path("out/bench_faults"))
    parser.add_argument(
        "--domain-id",
        type=int,
        default=None,
        help="ROS_DOMAIN_ID (default: the environment's, else 0)",
    )
    parser.add_argument(
        "--burst-queues",
        type=int,
        nargs="*",
        default=[100],
        help="also burst 1000 fixes into an estimator with these "
        "fix_queue_depth values (the configured one is 0: keep all)",
    )
    args = parser.parse_args()
    # before rclpy is imported: this host only, and the chosen domain
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    if args.domain_id is not None:
        os.environ["ROS_DOMAIN_ID"] = str(args.domain_id)
    sys.path.insert(0, str(REPO / "test" / "system"))
    import fault_cases as fc

    names = args.cases or [*fc.INPUT_CASES, *fc.CASES]
    unknown = sorted(set(names) - set(fc.INPUT_CASES) - set(fc.CASES))
    if unknown:
        parser.error(f"unknown cases: {', '.join(unknown)}")
    header = (
        f"{'case':46s} {'tried':>5s} {'deaths':>6s} {'cb err':>6s} {'rejected':>8s} "
        f"{'outcome':>12s} {'lost':>4s} {'uncounted':>9s} {'wall s':>6s}"
    )
    print(header)
    print("-" * len(header))

    def row(outcome: fc.FaultOutcome) -> None:
        d = outcome.details
        uncounted = (
            outcome.tried - sum(d[k] for k in ("accepted", "held", "rejected", "lost", "waiting"))
            if "waiting" in d
            else None
        )
        print(
            f"{outcome.case:46s} {outcome.tried:5d} {outcome.deaths:6d} "
            f"{outcome.callback_errors:6d} {outcome.rejections:8d} {outcome.result:>12s} "
            f"{'-' if outcome.lost is None else outcome.lost:>4} "
            f"{'-' if uncounted is None else uncounted:>9} {outcome.wall_s:6.1f}",
            flush=True,
        )

    inputs = [n for n in names if n in fc.INPUT_CASES]
    if inputs:
        rig = fc.InputRig(args.out / "input_rig")
        try:
            for name in inputs:
                row(fc.INPUT_CASES[name](rig))
        finally:
            rig.close()
    for name in names:
        if name in fc.CASES:
            row(fc.CASES[name](args.out / name))
    if args.cases is None or "fix_burst" in names:
        for depth in args.burst_queues:
            row(fc.case_fix_burst(args.out / f"fix_burst_q{depth}", queue_depth=depth))


if __name__ == "__main__":
    main()
