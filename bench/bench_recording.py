"""Recordings of the S5 demo as ROS tools see them: runs ``auv-dock demo --bag`` (a rosbag2 bag
directory), then checks the MCAP file with ``pymcap-cli doctor`` (errors and warnings counted)
and reads the bag directory with ``rosbags`` (an independent rosbag2 implementation: its own
metadata.yaml and MCAP readers, CDR decoder and .msg parser, typestore built from the recorded
schemas), printing how many messages decode and each latched topic's offered durability.

    .venv/bin/python bench/bench_recording.py [--seed N] [--out DIR]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

from rosbags.interfaces import QosDurability
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from auv_dock_guidance.nodes import topics
from auv_dock_sim.demo import run_demo

BIN = Path(sys.executable).parent


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="bench_recording_"))
    run = run_demo("s5", out, seed=args.seed, bag=True)
    bag = run.mcap_path.parent
    doctor = subprocess.run(
        [str(BIN / "pymcap-cli"), "doctor", str(run.mcap_path)], capture_output=True, text=True
    )
    # its verdict: "OK <file> passed MCAP doctor checks with ..." or the counts of what failed
    verdict = " ".join(
        line.strip()
        for line in doctor.stdout.splitlines()
        if "doctor checks" in line or line.startswith(("info (", "OK ", "FAIL"))
    )

    store = get_typestore(Stores.EMPTY)
    decoded = total = 0
    durability: dict[str, str] = {}
    with Reader(bag) as reader:
        for conn in reader.connections:
            store.register(get_types_from_msg(conn.msgdef.data, conn.msgtype))
        for conn in reader.connections:
            durability[conn.topic] = ",".join(
                "transient_local"
                if q.durability == QosDurability.TRANSIENT_LOCAL
                else q.durability.name.lower()
                for q in conn.ext.offered_qos_profiles
            )
        for conn, _, raw in reader.messages():
            total += 1
            store.deserialize_cdr(raw, conn.msgtype)
            decoded += 1
        metadata_count = reader.message_count
    lost = {
        t: n - run.recorded.get(t, 0)
        for t, n in run.published.items()
        if n > run.recorded.get(t, 0)
    }
    print(
        f"demo seed {args.seed}: docked {run.summary['docked']}, "
        f"{sum(run.recorded.values())} messages recorded, lost {lost or 'none'}"
    )
    print(f"bag directory: {bag}")
    print(f"pymcap-cli doctor: exit {doctor.returncode}: {verdict}")
    print(
        f"rosbags: {decoded} of {total} messages decoded ({100.0 * decoded / max(total, 1):.1f} %)"
        f"; metadata.yaml message_count {metadata_count}"
    )
    for name in sorted(topics.LATCHED_TOPICS):
        topic = topics.resolve(name)
        print(f"  {topic:28s} offered durability: {durability.get(topic, 'not recorded')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
