"""mcap_replay on a real graph: it waits for subscribers before the recording's clock starts,
publishes latched topics transient local, and replays unfinalised or damaged files.

Truths: the recordings the test wrote (messages, times, QoS metadata) and what subscribers the
test created received.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from std_msgs.msg import String

from auv_dock_sim import recording
from auv_dock_sim.nodes.mcap_replay import McapReplayNode

VENV_BIN = Path(sys.executable).parent
RELIABLE = QoSProfile(
    depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE
)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
T0 = 1_000_000_000_000  # 1000 s


def _odometry(k: int) -> bytes:
    msg = Odometry()
    msg.pose.pose.position.x = float(k)
    return serialize_message(msg)


def _qos(durability: str) -> dict[str, str]:
    return {
        "offered_qos_profiles": recording.dump_qos_profiles(
            [recording.qos_profile(reliability="reliable", durability=durability)]
        )
    }


def _write(path: Path, n: int = 5, gap_s: float = 0.1, chunk_size: int = 1 << 20) -> None:
    """``n`` odometry messages ``gap_s`` apart, plus two latched strings (one channel with the
    rosbag2 metadata, one with the keys of files written before it)."""
    with recording.McapWriter(path, chunk_size=chunk_size) as writer:
        writer.add_topic("/w/odometry", "nav_msgs/msg/Odometry", _qos("volatile"))
        writer.add_topic("/w/latched", "std_msgs/msg/String", _qos("transient_local"))
        writer.add_topic(
            "/w/old_latched",
            "std_msgs/msg/String",
            {"reliability": "reliable", "durability": "transient_local"},
        )
        for k in range(n):
            writer.write("/w/odometry", _odometry(k), T0 + int(k * gap_s * 1e9))
        for topic in ("/w/latched", "/w/old_latched"):
            writer.write(topic, serialize_message(String(data=f"first {topic}")), T0)
            writer.write(topic, serialize_message(String(data=f"last {topic}")), T0 + 1)


def _replay(ros_context, path: Path, **params) -> McapReplayNode:
    overrides = [Parameter("input", value=str(path)), Parameter("rate", value=2.0)]
    overrides += [
        Parameter(k, Parameter.Type.STRING_ARRAY, v)
        if isinstance(v, list)
        else Parameter(k, value=v)
        for k, v in params.items()
    ]
    return McapReplayNode(context=ros_context, parameter_overrides=overrides)


def test_replay_waits_for_a_subscriber_that_starts_later(
    ros_context, ros_executor, spin_until, tmp_path: Path
) -> None:
    path = tmp_path / "late.mcap"
    _write(path)
    replay = _replay(
        ros_context,
        path,
        topics=["/w/odometry"],
        start_delay_s=0.0,
        wait_for_topics=["w/odometry"],
        wait_for_graph=False,
        wait_timeout_s=60.0,
    )
    ros_executor.add_node(replay)
    received: list[float] = []
    late = None
    try:
        t0 = time.monotonic()
        spin_until(ros_executor, lambda: time.monotonic() - t0 > 1.5, 5.0)
        # the whole recording lasts 0.2 s at x2: without the wait it would be over by now
        assert replay.published == {"/w/odometry": 0} and not replay.finished
        assert replay.unmatched() == {"/w/odometry": (0, 1)}
        late = Node("mcap_test_late_subscriber", context=ros_context)
        late.create_subscription(
            Odometry, "/w/odometry", lambda m: received.append(m.pose.pose.position.x), RELIABLE
        )
        ros_executor.add_node(late)
        assert spin_until(ros_executor, lambda: replay.finished and len(received) == 5, 30.0), (
            received
        )
    finally:
        replay.destroy_node()
        if late is not None:
            late.destroy_node()
    assert received == [0.0, 1.0, 2.0, 3.0, 4.0]  # message 0 included


def test_replay_waits_for_the_graph_subscribers(
    ros_context, ros_executor, spin_until, tmp_path: Path
) -> None:
    path = tmp_path / "graph.mcap"
    _write(path)
    received: list[float] = []
    sink = Node("mcap_test_graph_subscriber", context=ros_context)
    sink.create_subscription(
        Odometry, "/w/odometry", lambda m: received.append(m.pose.pose.position.x), RELIABLE
    )
    ros_executor.add_node(sink)
    replay = _replay(ros_context, path, start_delay_s=0.0)  # default: wait for the graph
    ros_executor.add_node(replay)
    try:
        assert spin_until(ros_executor, lambda: replay.finished and len(received) == 5, 30.0), (
            received
        )
    finally:
        replay.destroy_node()
        sink.destroy_node()
    assert received == [0.0, 1.0, 2.0, 3.0, 4.0]


def test_latched_topics_reach_late_joiners(
    ros_context, ros_executor, spin_until, tmp_path: Path
) -> None:
    path = tmp_path / "latched.mcap"
    _write(path)
    replay = _replay(ros_context, path, start_delay_s=0.0)
    ros_executor.add_node(replay)
    got: dict[str, list[str]] = {"/w/latched": [], "/w/old_latched": [], "/w/odometry": []}
    joiner = None
    try:
        assert spin_until(ros_executor, lambda: replay.finished, 30.0)
        publishers = replay.publishers_by_topic
        assert publishers["/w/latched"].qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
        assert (
            publishers["/w/old_latched"].qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
        )
        assert publishers["/w/odometry"].qos_profile.durability == DurabilityPolicy.VOLATILE
        joiner = Node("mcap_test_late_joiner", context=ros_context)  # after the replay ended
        for topic in ("/w/latched", "/w/old_latched"):
            joiner.create_subscription(
                String, topic, lambda m, t=topic: got[t].append(m.data), LATCHED
            )
        joiner.create_subscription(
            Odometry, "/w/odometry", lambda m: got["/w/odometry"].append("odometry"), LATCHED
        )
        ros_executor.add_node(joiner)
        assert spin_until(
            ros_executor, lambda: got["/w/latched"] and got["/w/old_latched"], 20.0
        ), got
        spin_until(ros_executor, lambda: False, 0.5)  # anything else would arrive meanwhile
    finally:
        replay.destroy_node()
        if joiner is not None:
            joiner.destroy_node()
    # the last message of each latched topic (depth 1, as the original latched publishers)
    assert got == {
        "/w/latched": ["last /w/latched"],
        "/w/old_latched": ["last /w/old_latched"],
        "/w/odometry": [],
    }


def test_replay_of_a_damaged_file_publishes_what_is_readable(
    ros_context, ros_executor, spin_until, tmp_path: Path
) -> None:
    path = tmp_path / "damaged.mcap"
    _write(path, n=400, gap_s=0.001, chunk_size=2048)
    from mcap.reader import make_reader

    with open(path, "rb") as stream:  # damage the middle of a chunk (not its framing)
        chunks = make_reader(stream).get_summary().chunk_indexes
    chunk = chunks[len(chunks) // 3]
    middle = chunk.chunk_start_offset + chunk.chunk_length // 2
    data = bytearray(path.read_bytes())
    data[middle : middle + 8] = bytes(b ^ 0xFF for b in data[middle : middle + 8])
    path.write_bytes(bytes(data))
    readable = recording.Recording(path)
    assert not readable.scan.complete and 0 < readable.scan.messages < 404
    received: list[float] = []
    sink = Node("mcap_test_damaged_sink", context=ros_context)
    # 400 messages in 0.4 s, published from the sink's own executor: on a busy machine the sink
    # falls behind by more than RELIABLE's 100 (CI lost 26), so both histories hold them all
    everything = QoSProfile(
        depth=1000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE
    )
    sink.create_subscription(
        Odometry, "/w/odometry", lambda m: received.append(m.pose.pose.position.x), everything
    )
    ros_executor.add_node(sink)
    replay = _replay(
        ros_context,
        path,
        topics=["/w/odometry"],
        rate=1.0,
        wait_for_topics=["/w/odometry"],
        queue_depth=1000,
    )
    ros_executor.add_node(replay)
    expected = [m.pose.pose.position.x for _, m in readable.iter_decoded(["/w/odometry"])]
    try:
        assert spin_until(
            ros_executor, lambda: replay.finished and len(received) == len(expected), 30.0
        ), len(received)
    finally:
        replay.destroy_node()
        sink.destroy_node()
    assert received == expected and set(received) < {float(k) for k in range(400)}


def test_replay_command_on_a_truncated_file_and_the_wait_timeout(tmp_path: Path) -> None:
    path = tmp_path / "cut.mcap"
    _write(path, n=200, gap_s=0.001, chunk_size=2048)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    done = subprocess.run(
        [
            str(VENV_BIN / "auv-dock"),
            "replay",
            str(path),
            "--rate",
            "10",
            "--start-delay",
            "0",
            "--wait-for",
            "/w/odometry",
            "--wait-timeout",
            "0.5",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    lines = done.stderr.splitlines()
    assert (
        sum("replaying what is readable" in line and "unfinalised" in line for line in lines) == 1
    ), done.stderr
    assert (
        sum(
            "without every subscriber matched" in line and "/w/odometry (0 of 1)" in line
            for line in lines
        )
        == 1
    ), done.stderr
    garbage = tmp_path / "garbage.mcap"
    garbage.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 64)
    done = subprocess.run(
        [str(VENV_BIN / "auv-dock"), "replay", str(garbage)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr
