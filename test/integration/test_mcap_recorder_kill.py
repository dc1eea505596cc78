"""mcap_recorder killed with SIGKILL mid-run (a separate process, as a crash or power cut would
leave it), and recorder bag directories read by rosbags.

Truths: the messages this test published (count, stamps = wall time of publication, the kill
time), rosbags (an independent rosbag2 reader) and ``pymcap-cli doctor``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from auv_dock_guidance import cli
from auv_dock_msgs.msg import DockingReport
from auv_dock_sim import recording
from auv_dock_sim.nodes.mcap_recorder import McapRecorderNode

VENV_BIN = Path(sys.executable).parent
RELIABLE = QoSProfile(
    depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE
)
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
RATE_HZ = 50.0
FLUSH_PERIOD_S = 1.0


def _doctor(path: Path) -> dict:
    done = subprocess.run(
        [str(VENV_BIN / "pymcap-cli"), "doctor", str(path), "--format", "jsonl"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    return [json.loads(x) for x in done.stdout.splitlines() if '"summary"' in x][-1]


def _odometry(k: int) -> Odometry:
    msg = Odometry()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(time.time_ns(), 1_000_000_000)
    msg.pose.pose.position.x = float(k)
    return msg


def test_sigkill_loses_at_most_the_flush_period(
    ros_context, ros_executor, spin_until, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = tmp_path / "killed"
    odom_topic, report_topic = "/kill/odometry", "/kill/docking_report"
    source = Node("mcap_test_kill_source", context=ros_context)
    odom = source.create_publisher(Odometry, odom_topic, RELIABLE)
    latched = source.create_publisher(DockingReport, report_topic, LATCHED)
    ros_executor.add_node(source)
    process = subprocess.Popen(
        [
            str(VENV_BIN / "mcap_recorder"),
            "--ros-args",
            "-p",
            f"output:={bag}",
            "-p",
            "format:=bag",
            "-p",
            f"topics:=['{odom_topic}', '{report_topic}']",
            "-p",
            "discovery_period_s:=0.1",
            "-p",
            f"flush_period_s:={FLUSH_PERIOD_S}",
        ],
        env=dict(os.environ),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    published: list[int] = []  # header stamps (wall ns)
    try:
        assert spin_until(
            ros_executor,
            lambda: (
                (odom.get_subscription_count() >= 1 and latched.get_subscription_count() >= 1)
                or process.poll() is not None
            ),
            60.0,
        )
        assert process.poll() is None, process.communicate()[0]

        def tick() -> None:
            msg = _odometry(len(published))
            odom.publish(msg)
            published.append(msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)

        timer = source.create_timer(1.0 / RATE_HZ, tick)
        t0 = time.monotonic()
        spin_until(ros_executor, lambda: time.monotonic() - t0 >= 3.0, 10.0)
        latched.publish(DockingReport(success=True, position_error_m=0.25))  # once, near the end
        spin_until(ros_executor, lambda: time.monotonic() - t0 >= 4.0, 10.0)
        timer.cancel()
        process.kill()  # SIGKILL while the stream runs
        killed_ns = time.time_ns()
        process.wait(timeout=30)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        source.destroy_node()
    assert process.returncode == -9

    # Readable by scanning: what was flushed, the latched report included.
    rec = recording.Recording(bag)
    assert rec.path == bag / "killed_0.mcap" and not rec.scan.finalised
    stream = list(rec.iter_decoded([odom_topic]))
    stamps = [m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec for _, m in stream]
    assert stamps == published[: len(stamps)]  # a prefix, in order, nothing invented
    lost_s = 1e-9 * (killed_ns - stamps[-1])
    measured = (
        f"SIGKILL: {len(published)} published, {len(stamps)} recovered, last "
        f"{lost_s:.2f} s of the stream lost (flush period {FLUSH_PERIOD_S} s)"
    )
    assert lost_s <= FLUSH_PERIOD_S + 0.5
    assert len(published) - len(stamps) <= RATE_HZ * (FLUSH_PERIOD_S + 0.5)
    ((_, report),) = list(rec.iter_decoded([report_topic]))
    assert report.success is True and report.position_error_m == 0.25
    # wall clock, console script: rmw receive time as log time, source time as publish time
    for (raw, _), stamp in zip(stream, stamps):
        assert stamp <= raw.publish_time_ns <= raw.log_time_ns < stamp + 5_000_000_000
    # metadata.yaml was refreshed along the way: it describes a flushed prefix of the file
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert 0 < info["message_count"] <= rec.scan.messages

    # auv-dock report reads it (one warning line), load_run too
    assert cli.main(["report", str(bag), "--json", "--out", str(tmp_path / "plots")]) == 0
    captured = capsys.readouterr()
    (warning,) = captured.err.strip().splitlines()
    assert "unfinalised" in warning and f"recovered {rec.scan.messages} messages" in warning
    assert json.loads(captured.out)["docked"] is True
    assert recording.load_run(bag).counts == {odom_topic: len(stamps), report_topic: 1}

    # auv-dock recover: a finalised file doctor passes without a warning, and a bag rosbags reads
    fixed = tmp_path / "fixed.mcap"
    assert cli.main(["recover", str(bag), "-o", str(fixed)]) == 0
    capsys.readouterr()
    summary = _doctor(fixed)
    assert (summary["errors"], summary["warnings"]) == (0, 0), summary
    assert summary["messages"] == rec.scan.messages
    assert cli.main(["recover", str(bag)]) == 0  # default: killed_recovered/
    capsys.readouterr()
    from rosbags.interfaces import QosDurability
    from rosbags.rosbag2 import Reader

    with Reader(tmp_path / "killed_recovered") as reader:
        assert reader.message_count == rec.scan.messages
        qos = {
            c.topic: [q.durability for q in c.ext.offered_qos_profiles] for c in reader.connections
        }
    assert qos == {
        odom_topic: [QosDurability.VOLATILE],
        report_topic: [QosDurability.TRANSIENT_LOCAL],
    }
    with capsys.disabled():
        print(f"\n{measured}")


def test_recorder_bag_directory_read_by_rosbags(
    ros_context, ros_executor, spin_until, tmp_path: Path
) -> None:
    from rosbags.interfaces import QosDurability
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    bag = tmp_path / "graph_bag"
    source = Node("mcap_test_bag_source", context=ros_context)
    odom = source.create_publisher(Odometry, "/bag/odometry", RELIABLE)
    latched = source.create_publisher(DockingReport, "/bag/docking_report", LATCHED)
    latched.publish(DockingReport(success=True))  # before the recorder: only latching gets it
    recorder = McapRecorderNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("output", value=str(bag)),
            Parameter("format", value="bag"),
            Parameter("discovery_period_s", value=0.1),
            Parameter(
                "topics", Parameter.Type.STRING_ARRAY, ["/bag/odometry", "/bag/docking_report"]
            ),
        ],
    )
    ros_executor.add_node(source)
    ros_executor.add_node(recorder)
    n = 30
    try:
        assert spin_until(ros_executor, lambda: odom.get_subscription_count() >= 1, 20.0)
        for k in range(n):
            odom.publish(_odometry(k))
        assert spin_until(
            ros_executor,
            lambda: (
                recorder.counts.get("/bag/odometry") == n
                and recorder.counts.get("/bag/docking_report") == 1
            ),
            20.0,
        ), recorder.counts
        hashes = {
            t: str(source.get_publishers_info_by_topic(t)[0].topic_type_hash)
            for t in ("/bag/odometry", "/bag/docking_report")
        }
    finally:
        recorder.destroy_node()  # closes the bag
        source.destroy_node()
    with Reader(bag) as reader:
        typestore = get_typestore(Stores.EMPTY)
        for connection in reader.connections:
            typestore.register(get_types_from_msg(connection.msgdef.data, connection.msgtype))
        xs = [
            typestore.deserialize_cdr(data, c.msgtype).pose.pose.position.x
            for c, _, data in reader.messages()
            if c.topic == "/bag/odometry"
        ]
        qos = {
            c.topic: [q.durability for q in c.ext.offered_qos_profiles] for c in reader.connections
        }
        digests = {c.topic: c.digest for c in reader.connections}
    assert xs == [float(k) for k in range(n)]
    assert qos == {
        "/bag/odometry": [QosDurability.VOLATILE],
        "/bag/docking_report": [QosDurability.TRANSIENT_LOCAL],
    }
    assert digests == hashes  # type_description_hash in metadata.yaml: the graph's type hash
    summary = _doctor(bag / "graph_bag_0.mcap")
    assert (summary["errors"], summary["warnings"]) == (0, 0), summary
