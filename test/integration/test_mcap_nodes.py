"""mcap_recorder and mcap_replay on a real graph: in-process on a fresh Context, and the recorder
as a separate process stopped by SIGTERM (localhost discovery across processes).

Truths: the messages the test itself published (counts, bytes, order); files validated by
``pymcap-cli doctor`` and decoded with mcap_ros2 (no ROS); replay timing against the log times the
test wrote.
"""

from __future__ import annotations

import os
import signal
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from auv_dock_msgs.msg import NoFlyZone, NoFlyZoneArray, PlannerStatus
from auv_dock_sim import recording
from auv_dock_sim.nodes.mcap_recorder import McapRecorderNode
from auv_dock_sim.nodes.mcap_replay import McapReplayNode

VENV_BIN = Path(sys.executable).parent
RELIABLE = QoSProfile(
    depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE
)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
BEST_EFFORT = QoSProfile(
    depth=100, reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE
)


def doctor_ok(path: Path) -> None:
    done = subprocess.run(
        [str(VENV_BIN / "pymcap-cli"), "doctor", str(path), "--format", "jsonl"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert '"errors":0' in done.stdout and '"warnings":0' in done.stdout, done.stdout


def _odometry(k: int) -> Odometry:
    msg = Odometry()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 100 + k, 250_000_000
    msg.header.frame_id = "map"
    msg.pose.pose.position.x = 1.5 * k
    return msg


def _wrench(k: int) -> WrenchStamped:
    msg = WrenchStamped()
    msg.header.stamp.sec = 200 + k
    msg.wrench.force.x = 10.0 + k
    return msg


def _status(k: int) -> PlannerStatus:
    return PlannerStatus(plan_id=k, accepted=k % 2 == 0, reason=f"status {k}")


def _recorder(ros_context: Any, output: Path, **params: Any) -> McapRecorderNode:
    overrides = [Parameter("output", value=str(output)), Parameter("discovery_period_s", value=0.1)]
    overrides += [
        Parameter(k, Parameter.Type.STRING_ARRAY, v)
        if isinstance(v, list)
        else Parameter(k, value=v)
        for k, v in params.items()
    ]
    return McapRecorderNode(context=ros_context, parameter_overrides=overrides)


def test_recorder_counts_equal_published(
    ros_context, ros_executor, spin_until, tmp_path: Path
) -> None:
    output = tmp_path / "graph.mcap"
    source = Node("mcap_test_source", context=ros_context)
    latched = source.create_publisher(NoFlyZoneArray, "/test/no_fly_zones", LATCHED)
    zones = NoFlyZoneArray(zones=[NoFlyZone(north_m=65.0, east_m=55.0, depth_m=6.0, radius_m=1.5)])
    latched.publish(zones)  # before the recorder exists: only transient local gets it
    publishers = {
        "/test/odometry": (
            source.create_publisher(Odometry, "/test/odometry", RELIABLE),
            _odometry,
        ),
        "/test/thrust": (source.create_publisher(WrenchStamped, "/test/thrust", RELIABLE), _wrench),
        "/test/status": (
            source.create_publisher(PlannerStatus, "/test/status", BEST_EFFORT),
            _status,
        ),
    }
    recorder = _recorder(ros_context, output)
    ros_executor.add_node(source)
    ros_executor.add_node(recorder)
    sent: dict[str, list[bytes]] = {topic: [] for topic in publishers}
    sent["/test/no_fly_zones"] = [serialize_message(zones)]
    try:
        wanted = set(sent)
        assert spin_until(
            ros_executor,
            lambda: (
                wanted <= set(recorder.recorded_topics)
                and all(p.get_subscription_count() >= 1 for p, _ in publishers.values())
            ),
            20.0,
        ), recorder.recorded_topics
        n = 25

        def publish_round() -> None:  # a timer keeps the pace; no bare sleeps
            k = len(sent["/test/odometry"])
            if k >= n:
                return
            for topic, (pub, make) in publishers.items():
                msg = make(k)
                pub.publish(msg)
                sent[topic].append(serialize_message(msg))

        timer = source.create_timer(0.01, publish_round)
        expected = {topic: n for topic in publishers} | {"/test/no_fly_zones": 1}
        assert spin_until(
            ros_executor,
            lambda: all(recorder.counts.get(t, 0) >= c for t, c in expected.items()),
            30.0,
        ), recorder.counts
        timer.cancel()
        recorder.close()
        recorded_counts = dict(recorder.counts)
        hashes = {
            t: str(source.get_publishers_info_by_topic(t)[0].topic_type_hash) for t in sent
        }  # what the graph reports for the publishers' types
    finally:
        recorder.destroy_node()
        source.destroy_node()

    # Only what the test published: no /rosout or /parameter_events.
    assert recorded_counts == expected
    assert recording.message_counts(output) == expected
    doctor_ok(output)
    channels = recording.read_channels(output)
    # rosbag2's channel metadata: each publisher's offered QoS and the type hash
    zones_qos = recording.parse_qos_profiles(
        channels["/test/no_fly_zones"].metadata["offered_qos_profiles"]
    )
    assert [(p["reliability"], p["durability"]) for p in zones_qos] == [
        ("reliable", "transient_local")
    ]
    assert channels["/test/no_fly_zones"].latched and not channels["/test/odometry"].latched
    assert channels["/test/status"].best_effort and not channels["/test/thrust"].best_effort
    assert channels["/test/odometry"].type_name == "nav_msgs/msg/Odometry"
    assert "reliability" not in channels["/test/odometry"].metadata  # one source of truth
    assert {t: info.type_hash for t, info in channels.items()} == hashes
    assert all(h.startswith("RIHS01_") and len(h) == 7 + 64 for h in hashes.values()), hashes
    types = {
        "/test/odometry": Odometry,
        "/test/thrust": WrenchStamped,
        "/test/status": PlannerStatus,
        "/test/no_fly_zones": NoFlyZoneArray,
    }
    for topic, data in sent.items():  # the same messages, in publication order (CDR padding
        # bytes may differ between serialize_message and the wire, so compare the content)
        raw = list(recording.iter_raw_messages(output, [topic]))
        assert [deserialize_message(m.data, types[topic]) for m in raw] == [
            deserialize_message(d, types[topic]) for d in data
        ]
    decoded = [
        (raw, msg) for raw, msg in recording.iter_decoded_messages(output, ["/test/odometry"])
    ]
    assert [msg.pose.pose.position.x for _, msg in decoded] == [1.5 * k for k in range(n)]
    # log time the receive time on the node's (wall) clock; in process (no message info) the
    # publish time is the same, never the header stamp (100 s and on, far before it)
    assert all(raw.log_time_ns > 1_000_000_000_000_000_000 for raw, _ in decoded)  # wall time
    assert all(raw.publish_time_ns == raw.log_time_ns for raw, _ in decoded)
    zones_back = next(recording.iter_decoded_messages(output, ["/test/no_fly_zones"]))[1]
    assert zones_back.zones[0].radius_m == 1.5

    # Replaying the recorder's own file reproduces its messages with their QoS, in order per topic
    # (messages of one publishing round are microseconds apart: which subscription the executor
    # serves first is not the replay's to decide; the timed test below checks the overall order).
    recorded = [(m.topic, m.data) for m in recording.iter_raw_messages(output)]
    replayed: list[tuple[str, bytes]] = []
    sink = Node("mcap_test_replay_sink", context=ros_context)
    for topic, msg_type in types.items():
        qos = BEST_EFFORT if channels[topic].best_effort else RELIABLE
        sink.create_subscription(
            msg_type, topic, lambda data, t=topic: replayed.append((t, data)), qos, raw=True
        )
    replay = McapReplayNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("input", value=str(output)),
            Parameter("rate", value=4.0),
            Parameter("start_paused", value=True),
        ],
    )
    ros_executor.add_node(sink)
    ros_executor.add_node(replay)
    try:
        assert spin_until(
            ros_executor,
            lambda: all(
                p.get_subscription_count() >= 1 for p in replay.publishers_by_topic.values()
            ),
            20.0,
        )
        replay.start()
        assert spin_until(
            ros_executor, lambda: replay.finished and len(replayed) == len(recorded), 30.0
        ), len(replayed)
    finally:
        replay.destroy_node()
        sink.destroy_node()
    for topic in types:
        assert [d for t, d in replayed if t == topic] == [d for t, d in recorded if t == topic]


def test_recorder_topic_list_and_finalised_without_close(
    ros_context, ros_executor, spin_until, tmp_path: Path
) -> None:
    source = Node("mcap_test_source2", context=ros_context)
    odom = source.create_publisher(Odometry, "/test2/odometry", RELIABLE)
    chat = source.create_publisher(String, "/test2/chat", RELIABLE)
    closed_first = _recorder(ros_context, tmp_path / "closed.mcap", topics=["/test2/odometry"])
    destroyed_only = _recorder(
        ros_context, tmp_path / "destroyed.mcap", topics=["/test2/odometry"], compression="lz4"
    )
    for node in (source, closed_first, destroyed_only):
        ros_executor.add_node(node)
    try:
        assert spin_until(ros_executor, lambda: odom.get_subscription_count() >= 2, 20.0)
        for k in range(5):
            odom.publish(_odometry(k))
            chat.publish(String(data="not recorded"))
        assert spin_until(
            ros_executor,
            lambda: all(
                r.counts.get("/test2/odometry") == 5 for r in (closed_first, destroyed_only)
            ),
            20.0,
        )
        assert "/test2/chat" not in closed_first.recorded_topics
        closed_first.close()
        odom.publish(_odometry(5))  # after close(): the closed file stays as it was
        assert spin_until(
            ros_executor,
            lambda: (
                destroyed_only.counts.get("/test2/odometry") == 6
                and closed_first.dropped_after_close == 1
            ),
            20.0,
        )
        assert closed_first.counts == {"/test2/odometry": 5}
    finally:
        ros_executor.remove_node(closed_first)
        ros_executor.remove_node(destroyed_only)
        closed_first.destroy_node()
        destroyed_only.destroy_node()  # never closed explicitly
        source.destroy_node()
    assert recording.message_counts(tmp_path / "closed.mcap") == {"/test2/odometry": 5}
    assert recording.message_counts(tmp_path / "destroyed.mcap") == {"/test2/odometry": 6}
    doctor_ok(tmp_path / "destroyed.mcap")


def _write_timed_recording(path: Path, gap_s: float, n: int) -> list[tuple[str, bytes, int]]:
    """Alternate Odometry / WrenchStamped messages ``gap_s`` apart in log time."""
    items = []
    t0 = 1_000_000_000_000  # 1000 s
    with recording.McapWriter(path) as writer:
        writer.add_topic("/replay/odometry", "nav_msgs/msg/Odometry")
        writer.add_topic("/replay/thrust", "geometry_msgs/msg/WrenchStamped")
        for k in range(n):
            topic, msg = (
                ("/replay/odometry", _odometry(k)) if k % 2 == 0 else ("/replay/thrust", _wrench(k))
            )
            data, log = serialize_message(msg), t0 + int(k * gap_s * 1e9)
            writer.write(topic, data, log)
            items.append((topic, data, log))
    return items


def test_replay_reproduces_order_and_scaled_timing(
    ros_context, ros_executor, spin_until, tmp_path: Path
) -> None:
    path = tmp_path / "timed.mcap"
    gap_s, n, rate = 0.3, 16, 3.0
    items = _write_timed_recording(path, gap_s, n)
    received: list[tuple[str, bytes, float]] = []
    clocks: list[int] = []
    sink = Node("mcap_test_sink", context=ros_context)
    follower = Node(
        "mcap_test_sim_time",
        context=ros_context,
        parameter_overrides=[Parameter("use_sim_time", value=True)],
    )

    def keep(topic: str) -> Callable[[bytes], None]:
        return lambda data: received.append((topic, data, time.monotonic()))

    for topic, msg_type in (("/replay/odometry", Odometry), ("/replay/thrust", WrenchStamped)):
        sink.create_subscription(msg_type, topic, keep(topic), RELIABLE, raw=True)
    sink.create_subscription(
        Clock,
        "/clock",
        lambda m: clocks.append(m.clock.sec * 1_000_000_000 + m.clock.nanosec),
        RELIABLE,
    )
    replay = McapReplayNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("input", value=str(path)),
            Parameter("rate", value=rate),
            Parameter("start_paused", value=True),
        ],
    )
    for node in (sink, follower, replay):
        ros_executor.add_node(node)
    try:
        assert spin_until(
            ros_executor,
            lambda: all(
                p.get_subscription_count() >= 1 for p in replay.publishers_by_topic.values()
            ),
            20.0,
        )
        assert not replay.finished
        replay.start()
        assert spin_until(ros_executor, lambda: replay.finished and len(received) == n, 30.0), (
            replay.published,
            len(received),
        )
        assert replay.done.result() == n == replay.total
        last_log = items[-1][2]
        assert spin_until(
            ros_executor,
            lambda: (
                follower.get_clock().now().nanoseconds == last_log
                and bool(clocks)
                and clocks[-1] == last_log
            ),
            10.0,
        )
    finally:
        for node in (sink, follower, replay):
            node.destroy_node()
    assert [(t, d) for t, d, _ in received] == [(t, d) for t, d, _ in items]
    expected_span = (n - 1) * gap_s / rate  # 1.5 s (3x faster than the 4.5 s recorded)
    span = received[-1][2] - received[0][2]
    # never early: a late first message (the first delivery after matching) shortens the span
    # a little on a loaded machine, an early one would shorten it by a whole gap or more
    assert span >= 0.85 * expected_span
    assert span <= expected_span + 1.5  # scaled (unscaled would be 4.5 s); slack for load
    gaps = [b[2] - a[2] for a, b in zip(received, received[1:])]
    assert 0.5 * gap_s / rate <= statistics.median(gaps) <= 2.0 * gap_s / rate
    assert clocks == sorted(clocks) and clocks[0] == items[0][2] and clocks[-1] == last_log
    assert set(log for _, _, log in items) <= set(clocks)


def test_replay_of_a_bad_file_raises(ros_context, tmp_path: Path) -> None:
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"garbage")
    with pytest.raises(recording.RecordingError):
        McapReplayNode(
            context=ros_context, parameter_overrides=[Parameter("input", value=str(bad))]
        )
    done = subprocess.run(
        [str(VENV_BIN / "auv-dock"), "replay", str(bad)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1


def test_sigterm_finalises_a_recorder_process(
    ros_context, ros_executor, spin_until, tmp_path: Path
) -> None:
    output = tmp_path / "sigterm.mcap"
    topic = "/sigterm/odometry"
    process = subprocess.Popen(
        [
            str(VENV_BIN / "mcap_recorder"),
            "--ros-args",
            "-p",
            f"output:={output}",
            "-p",
            f"topics:=['{topic}']",
            "-p",
            "discovery_period_s:=0.1",
        ],
        env=dict(os.environ),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    source = Node("mcap_test_sigterm_source", context=ros_context)
    publisher = source.create_publisher(Odometry, topic, RELIABLE)
    ros_executor.add_node(source)
    try:
        # discovery across processes (localhost); generous on a loaded machine
        assert spin_until(
            ros_executor,
            lambda: publisher.get_subscription_count() >= 1 or process.poll() is not None,
            60.0,
        )
        assert process.poll() is None, process.communicate()[0]
        n = 7
        for k in range(n):
            publisher.publish(_odometry(k))
        from rclpy.duration import Duration

        assert publisher.wait_for_all_acked(Duration(seconds=30.0))
        process.send_signal(signal.SIGTERM)
        out, _ = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        source.destroy_node()
    assert process.returncode == 0, out
    assert recording.message_counts(output) == {topic: n}, out
    doctor_ok(output)
    xs = [msg.pose.pose.position.x for _, msg in recording.iter_decoded_messages(output)]
    assert xs == [1.5 * k for k in range(n)]


def test_recorder_on_sim_time_logs_sim_time(
    ros_context, ros_executor, spin_until, tmp_path: Path
) -> None:
    output = tmp_path / "sim.mcap"
    source = Node("mcap_test_sim_source", context=ros_context)
    clock = source.create_publisher(Clock, "/clock", RELIABLE)
    odom = source.create_publisher(Odometry, "/sim/odometry", RELIABLE)
    recorder = McapRecorderNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("output", value=str(output)),
            Parameter("use_sim_time", value=True),
            Parameter("topics", Parameter.Type.STRING_ARRAY, ["/sim/odometry"]),
        ],
    )
    sim_ns = 1234 * 1_000_000_000 + 500_000_000
    now = Clock(clock=Time(sec=1234, nanosec=500_000_000))
    tick = source.create_timer(0.02, lambda: clock.publish(now))
    ros_executor.add_node(source)
    ros_executor.add_node(recorder)
    try:
        assert spin_until(
            ros_executor,
            lambda: (
                recorder.get_clock().now().nanoseconds == sim_ns
                and odom.get_subscription_count() >= 1
            ),
            20.0,
        )
        tick.cancel()
        odom.publish(_odometry(3))
        assert spin_until(ros_executor, lambda: recorder.counts.get("/sim/odometry") == 1, 20.0)
    finally:
        recorder.destroy_node()
        source.destroy_node()
    ((raw, msg),) = list(recording.iter_decoded_messages(output))
    assert raw.log_time_ns == sim_ns  # receive time on the node's (sim) clock
    assert raw.publish_time_ns == sim_ns  # not the header stamp, nor the wall-clock source time
