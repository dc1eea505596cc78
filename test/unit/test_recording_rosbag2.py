"""Recordings as rosbag2 tools see them: the offered_qos_profiles YAML, bag directories with
metadata.yaml, and the rosbag2 Metadata record.

Independent truth: ``rosbags`` (a separate pure-Python rosbag2 implementation, with its own
metadata.yaml and MCAP readers, CDR deserialiser and .msg parser) reads what we write;
``pymcap-cli doctor`` checks the MCAP file (including the QoS YAML it parses itself).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import rosbags.rosbag2 as rosbags_rosbag2
import yaml
from rclpy.serialization import deserialize_message
from rosbags.interfaces import QosDurability, QosReliability
from rosbags.rosbag2.metadata import parse_qos
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from test_recording import LATCHED_TOPICS, doctor, names, write_demo_recording

from auv_dock_sim import recording


def test_qos_yaml_reads_back_in_rosbags() -> None:
    profiles = [
        recording.qos_profile(
            reliability="best_effort",
            durability="transient_local",
            history="keep_last",
            depth=7,
            deadline_ns=1_500_000_000,
        ),
        recording.qos_profile(reliability="reliable", durability="volatile"),
    ]
    text = recording.dump_qos_profiles(profiles)
    assert not text.endswith("\n") and text.startswith("- history: keep_last\n")
    back = parse_qos(text)  # rosbags' reader of rosbag2's offered_qos_profiles
    assert [(q.reliability, q.durability, q.depth) for q in back] == [
        (QosReliability.BEST_EFFORT, QosDurability.TRANSIENT_LOCAL, 7),
        (QosReliability.RELIABLE, QosDurability.VOLATILE, 0),
    ]
    assert (back[0].deadline.sec, back[0].deadline.nsec) == (1, 500_000_000)
    # RMW_DURATION_INFINITE as rmw spells it
    assert (back[1].lifespan.sec, back[1].lifespan.nsec) == (9223372036, 854775807)
    assert recording.parse_qos_profiles(text) == profiles
    assert recording.dump_qos_profiles([]) == "[]" and recording.parse_qos_profiles("[]") == []


def test_pre_jazzy_integer_profiles_parse() -> None:
    # rosbag2 <= Iron (metadata version <= 8) wrote rmw's enum values; this is the profile of
    # rosbag2's own test bag rosbag2_tests/resources/mcap/bag_with_topics_and_service_events.
    old = (
        "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  deadline:\n"
        "    sec: 9223372036\n    nsec: 854775807\n  lifespan:\n    sec: 9223372036\n"
        "    nsec: 854775807\n  liveliness: 1\n  liveliness_lease_duration:\n"
        "    sec: 9223372036\n    nsec: 854775807\n  avoid_ros_namespace_conventions: false"
    )
    (profile,) = recording.parse_qos_profiles(old)
    assert (
        profile["history"],
        profile["reliability"],
        profile["durability"],
        profile["liveliness"],
    ) == ("unknown", "reliable", "volatile", "automatic")
    assert [q.durability for q in parse_qos(old)] == [QosDurability.VOLATILE]
    assert recording.parse_qos_profiles("{not: [yaml") == []


def test_legacy_channel_keys_still_read() -> None:
    info = recording.ChannelInfo(
        topic="/x",
        type_name="std_msgs/msg/String",
        message_encoding="cdr",
        schema_encoding="ros2msg",
        metadata={"reliability": "best_effort", "durability": "transient_local"},
        count=1,
    )
    assert info.latched and info.best_effort
    fresh = recording.ChannelInfo(
        topic="/x",
        type_name="std_msgs/msg/String",
        message_encoding="cdr",
        schema_encoding="ros2msg",
        metadata={},
        count=1,
    )
    assert not fresh.latched and not fresh.best_effort and fresh.type_hash == ""


@pytest.fixture(scope="module")
def demo_bag(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    path = tmp_path_factory.mktemp("bag") / "run_bag"
    return path, write_demo_recording(path, bag=True)


def test_bag_directory_layout_and_metadata(demo_bag: tuple[Path, dict[str, Any]]) -> None:
    path, expected = demo_bag
    assert sorted(p.name for p in path.iterdir()) == ["metadata.yaml", "run_bag_0.mcap"]
    info = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    counts = {t: len(v) for t, v in expected["sent"].items()}
    times = [t for items in expected["sent"].values() for t, _ in items]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == ["run_bag_0.mcap"]
    assert info["message_count"] == sum(counts.values()) == info["files"][0]["message_count"]
    assert info["starting_time"]["nanoseconds_since_epoch"] == min(times)
    assert info["duration"]["nanoseconds"] == max(times) - min(times)
    assert {
        t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]
    } == counts
    assert (info["compression_format"], info["compression_mode"]) == ("", "")
    summary = doctor(path / "run_bag_0.mcap")
    assert summary["errors"] == 0 and summary["warnings"] == 0
    # the same metadata inside the MCAP file, as rosbag2 Jazzy's storage plugin writes it
    from mcap.reader import make_reader

    with open(path / "run_bag_0.mcap", "rb") as stream:
        (record,) = [m for m in make_reader(stream).iter_metadata() if m.name == "rosbag2"]
    assert yaml.safe_load(record.metadata["serialized_metadata"]) == info


def test_rosbags_reads_every_message_and_the_latching(
    demo_bag: tuple[Path, dict[str, Any]],
) -> None:
    path, expected = demo_bag
    counts = {t: len(v) for t, v in expected["sent"].items()}
    with rosbags_rosbag2.Reader(path) as reader:
        assert reader.message_count == sum(counts.values())
        assert {c.topic: c.msgcount for c in reader.connections} == counts
        typestore = get_typestore(Stores.EMPTY)
        for connection in reader.connections:  # types from the recorded schemas only
            typestore.register(get_types_from_msg(connection.msgdef.data, connection.msgtype))
        decoded: dict[str, list[Any]] = {}
        for connection, timestamp, data in reader.messages():
            decoded.setdefault(connection.topic, []).append(
                (timestamp, typestore.deserialize_cdr(data, connection.msgtype))
            )
        durability = {
            c.topic: [q.durability for q in c.ext.offered_qos_profiles] for c in reader.connections
        }
    assert {t: len(v) for t, v in decoded.items()} == counts  # 100 % decoded
    for topic in counts:
        assert durability[topic] == (
            [QosDurability.TRANSIENT_LOCAL] if topic in LATCHED_TOPICS else [QosDurability.VOLATILE]
        ), topic
        assert [t for t, _ in decoded[topic]] == [t for t, _ in expected["sent"][topic]]
    # field values agree with rclpy's own deserialisation of what was sent
    from auv_dock_msgs.msg import DockingReport

    ((_, report),) = decoded[names.DOCKING_REPORT]
    ((_, sent),) = expected["sent"][names.DOCKING_REPORT]
    original = deserialize_message(sent, DockingReport)
    assert report.position_error_m == original.position_error_m and report.success is True
