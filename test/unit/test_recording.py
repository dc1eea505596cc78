"""auv_dock_sim.recording: rosbag2-style schemas, MCAP write/read without ROS, the run report.

Independent truths: the dependency closure of a schema is checked against the generated message
classes' own field types (``get_fields_and_field_types``), not the .msg parser under test; files
are validated by ``pymcap-cli doctor`` (a separate MCAP implementation); decoding goes through
mcap_ros2 (its own CDR decoder) and is compared with what rclpy.serialization encoded.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock

from auv_dock_guidance.nodes import conversions as conv
from auv_dock_guidance.nodes import topics
from auv_dock_msgs.msg import (
    DockingReport,
    NoFlyZone,
    NoFlyZoneArray,
    PlannerStatus,
    ReferenceTrajectory,
)
from auv_dock_sim import recording
from auv_dock_sim.commands.report import report_main
from auv_dock_sim.plots_recording import FIGURES

PYMCAP_CLI = Path(sys.executable).parent / "pymcap-cli"


class _Resolved:
    """The graph's topic names as a recorder in the root namespace records them
    (``topics.ODOMETRY`` is relative: ``auv/odometry`` -> ``/auv/odometry``)."""

    def __getattr__(self, name: str) -> str:
        return "/" + getattr(topics, name).lstrip("/")


names = _Resolved()


def doctor(path: Path) -> dict[str, Any]:
    """Run ``pymcap-cli doctor`` on ``path``; returns its JSON summary line (asserts exit 0)."""
    done = subprocess.run(
        [str(PYMCAP_CLI), "doctor", str(path), "--format", "jsonl"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    lines = [json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")]
    summary = [line for line in lines if line.get("type") == "summary"]
    assert done.returncode == 0 and summary, (done.returncode, done.stdout, done.stderr)
    return summary[-1]


def _message_types_of(msg_class: type) -> set[str]:
    """The closure of message types under ``msg_class``, from the generated classes' own field
    type table (independent of the .msg text parser)."""
    import importlib

    found: set[str] = set()
    stack = [msg_class]
    while stack:
        cls = stack.pop()
        for field_type in cls.get_fields_and_field_types().values():
            inner = field_type.split("<", 1)[-1].rstrip(">").split("[", 1)[0].split(",")[0]
            if "/" not in inner or inner in found:
                continue
            found.add(inner)
            pkg, name = inner.split("/")
            stack.append(getattr(importlib.import_module(f"{pkg}.msg"), name))
    return found


def _blocks(text: str) -> list[tuple[str, str]]:
    """``(name, body)`` of each dependency block of a ros2msg schema (after the root)."""
    parts = text.split(f"\n{'=' * 80}\n")
    out = []
    for part in parts[1:]:
        header, _, body = part.partition("\n")
        assert header.startswith("MSG: "), header
        out.append((header[len("MSG: ") :], body))
    return out


@pytest.mark.parametrize("msg_class", [Odometry, ReferenceTrajectory, WrenchStamped, Clock])
def test_schema_has_every_dependency_once(msg_class: type) -> None:
    name = msg_class.__module__.split(".")[0] + "/msg/" + msg_class.__name__
    text = recording.message_definition(name)
    root = recording.definition_file(name).read_text()
    assert text.startswith(root)
    blocks = _blocks(text)
    names = [n for n, _ in blocks]
    assert len(names) == len(set(names))
    assert set(names) == _message_types_of(msg_class)
    for dep, body in blocks:
        assert body.startswith(recording.definition_file(dep).read_text())


def test_odometry_schema_lists_its_tree() -> None:
    names = [n for n, _ in _blocks(recording.message_definition("nav_msgs/msg/Odometry"))]
    # rosbag2's order: depth-first, each type's dependencies sorted, each type once
    assert names == [
        "geometry_msgs/PoseWithCovariance",
        "geometry_msgs/Pose",
        "geometry_msgs/Point",
        "geometry_msgs/Quaternion",
        "geometry_msgs/TwistWithCovariance",
        "geometry_msgs/Twist",
        "geometry_msgs/Vector3",
        "std_msgs/Header",
        "builtin_interfaces/Time",
    ]


def test_schema_of_a_missing_type_raises() -> None:
    with pytest.raises(recording.MessageDefinitionError):
        recording.message_definition("no_such_msgs/msg/Nothing")
    with pytest.raises(recording.MessageDefinitionError):
        recording.split_type_name("not a type")


# --------------------------------------------------------------------------------------------
# A synthetic recording of the demo graph (what the nodes would publish), written by the writer


def _plan_arrays(t0: float, n: int, offset: float) -> tuple[np.ndarray, ...]:
    t = np.linspace(0.0, 40.0, n)
    x = np.column_stack(
        [
            50.0 + 2.0 * t,
            50.0 + t + offset,
            5.0 + 0.1 * t,
            np.full(n, 0.46),
            np.full(n, 0.4),
            np.full(n, 0.01),
            np.full(n, 0.002),
        ]
    )
    u = np.column_stack([np.full(n, 10.0), np.full(n, -1.5), np.full(n, 0.25)])
    return t, x, u


#: Topics the graph publishes latched (README, "The ROS 2 graph").
LATCHED_TOPICS = frozenset(
    {names.DOCK_ESTIMATE, names.TRAJECTORY, names.NO_FLY_ZONES, names.DOCKING_REPORT}
)


def channel_metadata(topic: str) -> dict[str, str]:
    """What mcap_recorder writes for a topic with one publisher of the graph's QoS."""
    durability = "transient_local" if topic in LATCHED_TOPICS else "volatile"
    return {
        "offered_qos_profiles": recording.dump_qos_profiles(
            [recording.qos_profile(reliability="reliable", durability=durability)]
        ),
        "topic_type_hash": "",
    }


def write_demo_recording(
    path: Path, *, docked: bool = True, compression: str = "zstd", bag: bool = False
) -> dict[str, Any]:
    """Write a demo-like run (``bag``: as a bag directory); returns what went in (counts,
    errors, arrays)."""
    sent: dict[str, list[tuple[int, bytes]]] = {}

    def add(topic: str, msg: Any, t: float) -> None:
        sent.setdefault(topic, []).append((int(round(t * 1e9)), serialize_message(msg)))

    for k in range(61):
        add(names.CLOCK, Clock(clock=conv.seconds_to_time(float(k))), float(k))
    states, thrusts = [], []
    for k in range(41):
        t = float(k)
        eta = [50.0 + 2.0 * t, 50.0 + t, 5.0 + 0.1 * t, 0.0, 0.0, 0.3 + 0.01 * k]
        nu = [0.4, 0.0, 0.02, 0.0, 0.0, 0.01]
        states.append([*eta[:3], eta[5], nu[0], nu[2], nu[5]])
        add(names.ODOMETRY_TRUTH, conv.state_to_odometry(eta, nu, t), t)
        add(names.ODOMETRY, conv.state_to_odometry(eta, nu, t), t)
        thrust = [10.0 + 0.1 * k, -1.0, 0.5]
        thrusts.append(thrust)
        add(names.THRUST_COMMAND, conv.thrust_to_wrench(thrust, t), t + 0.001)
    for plan_id, t0 in ((1, 0.0), (2, 20.0)):
        t, x, u = _plan_arrays(t0, 30, plan_id)
        add(
            names.TRAJECTORY,
            conv.trajectory_to_msg(t, x, u, t0, plan_id=plan_id, method="idvd", cost=0.3),
            t0 + 0.01,
        )
    for plan_id, accepted in ((1, True), (2, True), (3, False)):
        add(
            names.PLANNER_STATUS,
            PlannerStatus(plan_id=plan_id, method="idvd", accepted=accepted, reason="test"),
            10.0 * plan_id,
        )
    zones = NoFlyZoneArray(zones=[NoFlyZone(north_m=65.0, east_m=55.0, depth_m=6.0, radius_m=1.5)])
    add(names.NO_FLY_ZONES, zones, 0.0)
    add(
        names.DOCK_ESTIMATE,
        conv.dock_estimate_to_msg([180.0, 70.0, 11.0], np.eye(3), 3.9, 5.0),
        5.0,
    )
    report = DockingReport(
        position_error_m=0.24,
        heading_error_rad=math.radians(0.74),
        surge_error_m_s=0.01,
        heave_error_m_s=0.005,
        yaw_rate_error_rad_s=math.radians(0.5),
        position_tolerance_m=1.0,
        heading_tolerance_rad=math.radians(9.0),
        surge_tolerance_m_s=0.02,
        heave_tolerance_m_s=0.02,
        yaw_rate_tolerance_rad_s=math.radians(6.0),
        position_ok=True,
        heading_ok=docked,
        surge_ok=True,
        heave_ok=True,
        yaw_rate_ok=True,
        arrived=True,
        capture_radial_m=0.2,
        approach_angle_rad=math.radians(1.5),
        mouth_radius_m=0.5,
        approach_tolerance_rad=math.radians(30.0),
        captured=True,
        nfz_min_clearance_m=0.04,
        success=docked,
        message="docked" if docked else "not docked: heading_deg",
    )
    add(names.DOCKING_REPORT, report, 60.0)
    types = {
        names.CLOCK: "rosgraph_msgs/msg/Clock",
        names.ODOMETRY: "nav_msgs/msg/Odometry",
        names.ODOMETRY_TRUTH: "nav_msgs/msg/Odometry",
        names.THRUST_COMMAND: "geometry_msgs/msg/WrenchStamped",
        names.TRAJECTORY: "auv_dock_msgs/msg/ReferenceTrajectory",
        names.PLANNER_STATUS: "auv_dock_msgs/msg/PlannerStatus",
        names.NO_FLY_ZONES: "auv_dock_msgs/msg/NoFlyZoneArray",
        names.DOCK_ESTIMATE: "geometry_msgs/msg/PoseWithCovarianceStamped",
        names.DOCKING_REPORT: "auv_dock_msgs/msg/DockingReport",
    }
    order = sorted((t, topic, data) for topic, items in sent.items() for t, data in items)
    with recording.McapWriter(path, chunk_size=4096, compression=compression, bag=bag) as writer:
        for topic, type_name in types.items():
            writer.add_topic(topic, type_name, channel_metadata(topic))
        for t, topic, data in order:
            writer.write(topic, data, t)
        assert writer.counts == {topic: len(items) for topic, items in sent.items()}
    return {
        "sent": sent,
        "states": np.array(states),
        "thrusts": np.array(thrusts),
        "report": report,
    }


@pytest.fixture(scope="module")
def demo_mcap(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    path = tmp_path_factory.mktemp("rec") / "run.mcap"
    return path, write_demo_recording(path)


@pytest.mark.parametrize("compression", recording.COMPRESSIONS)
def test_written_file_passes_doctor(tmp_path: Path, compression: str) -> None:
    path = tmp_path / "run.mcap"
    expected = write_demo_recording(path, compression=compression)
    summary = doctor(path)
    assert summary["errors"] == 0 and summary["warnings"] == 0 and summary["complete"]
    assert summary["messages"] == sum(len(v) for v in expected["sent"].values())
    assert summary["chunks"] > 1  # 4 KiB chunks: the index really is used


def test_doctor_rejects_the_default_index_set(tmp_path: Path) -> None:
    # The check above can fail: the mcap writer's default index set is what docs/design.md §15 saw fail.
    from mcap.writer import Writer

    path = tmp_path / "default.mcap"
    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start("ros2", "test")
        schema = writer.register_schema("std_msgs/msg/String", "ros2msg", b"string data")
        channel = writer.register_channel("/x", "cdr", schema)
        writer.add_message(channel, 1, b"\x00\x01\x00\x00\x02\x00\x00\x00a\x00", 1)
        writer.finish()
    done = subprocess.run(
        [str(PYMCAP_CLI), "doctor", str(path), "--format", "jsonl"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    summary = [json.loads(x) for x in done.stdout.splitlines() if '"summary"' in x][-1]
    assert summary["errors"] > 0


def test_round_trip_without_ros(demo_mcap: tuple[Path, dict[str, Any]]) -> None:
    path, expected = demo_mcap
    channels = recording.read_channels(path)
    assert {t: c.count for t, c in channels.items()} == {
        t: len(v) for t, v in expected["sent"].items()
    }
    assert all(
        c.message_encoding == "cdr" and c.schema_encoding == "ros2msg" for c in channels.values()
    )
    raw = list(recording.iter_raw_messages(path))
    assert [m.log_time_ns for m in raw] == sorted(m.log_time_ns for m in raw)
    for topic, items in expected["sent"].items():
        assert [m.data for m in raw if m.topic == topic] == [data for _, data in items]
    # Decoding in a fresh interpreter must not need rclpy or any generated message package.
    script = (
        "import sys\n"
        "from auv_dock_sim import recording\n"
        f"pairs = list(recording.iter_decoded_messages({str(path)!r}, [{names.ODOMETRY!r}]))\n"
        "print(len(pairs), pairs[3][1].pose.pose.position.y)\n"
        "bad = sorted(m for m in sys.modules if m == 'rclpy' or m.endswith('_msgs')\n"
        "             or m.startswith('rclpy.'))\n"
        "assert not bad, bad\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    count, north = done.stdout.split()
    assert int(count) == 41
    assert float(north) == pytest.approx(expected["states"][3, 0])  # ENU y is north


def test_decoded_fields_match(demo_mcap: tuple[Path, dict[str, Any]]) -> None:
    path, expected = demo_mcap
    reports = [m for _, m in recording.iter_decoded_messages(path, [names.DOCKING_REPORT])]
    assert len(reports) == 1
    assert reports[0].position_error_m == expected["report"].position_error_m
    assert reports[0].success is True


def test_load_run_in_core_frames(demo_mcap: tuple[Path, dict[str, Any]]) -> None:
    path, expected = demo_mcap
    run = recording.load_run(path)
    assert run.flown_topic == names.ODOMETRY_TRUTH
    np.testing.assert_allclose(run.flown_states, expected["states"], atol=1e-9)
    np.testing.assert_allclose(run.thrust, expected["thrusts"], atol=1e-12)
    assert [p.plan_id for p in run.plans] == [1, 2]
    t, x, _ = _plan_arrays(20.0, 30, 2)
    np.testing.assert_allclose(run.plans[1].t, 20.0 + t)
    np.testing.assert_allclose(run.plans[1].states, x)
    np.testing.assert_allclose(run.dock_estimates, [[180.0, 70.0, 11.0]], atol=1e-9)
    assert len(run.no_fly_zones) == 1 and run.no_fly_zones[0][1] == 1.5


def test_report_json_contract(
    demo_mcap: tuple[Path, dict[str, Any]], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path, expected = demo_mcap
    assert report_main(path, tmp_path / "plots", True) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["docked"] is True and out["arrived"] is True and out["message"] == "docked"
    assert out["capture"] == {
        "captured": True,
        "radial_m": 0.2,
        "approach_deg": pytest.approx(1.5),
        "mouth_radius_m": 0.5,
        "approach_tolerance_deg": pytest.approx(30.0),
    }
    assert out["nfz"] == {"min_clearance_m": 0.04}
    assert out["errors"]["position_m"] == pytest.approx(0.24)
    assert out["errors"]["heading_deg"] == pytest.approx(0.74)
    assert out["errors"]["yaw_rate_deg_s"] == pytest.approx(0.5)
    assert set(out["errors"]) == {
        "position_m",
        "heading_deg",
        "surge_m_s",
        "heave_m_s",
        "yaw_rate_deg_s",
    }
    assert out["plans"] == {"count": 3, "accepted": 2, "rejected": 1, "trajectories": 2}
    assert out["sim_time_s"] == pytest.approx(60.0)
    counts = {t: len(v) for t, v in expected["sent"].items()}
    assert out["mcap"] == {
        "path": str(path),
        "messages": sum(counts.values()),
        "topics": counts,
        "complete": True,
        "recovery": None,
    }
    assert [Path(p).name for p in out["plots"]] == list(FIGURES)
    assert all(Path(p).stat().st_size > 10_000 for p in out["plots"])


def test_report_table_and_not_docked(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "failed.mcap"
    write_demo_recording(path, docked=False)
    assert report_main(path, None, False) == 1
    text = capsys.readouterr().out
    assert "NOT DOCKED: not docked: heading_deg" in text and "EXCEEDS" in text
    assert "captured" in text and "min clearance 0.04 m" in text
    assert all((tmp_path / name).is_file() for name in FIGURES)  # default: next to the file


def test_report_without_docking_report(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "partial.mcap"
    with recording.McapWriter(path) as writer:
        writer.add_topic(names.PLANNER_STATUS, "auv_dock_msgs/msg/PlannerStatus")
        writer.write(names.PLANNER_STATUS, serialize_message(PlannerStatus(accepted=True)), 5)
    assert report_main(path, tmp_path, True) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["docked"] is False and out["errors"] is None and out["capture"] is None
    assert out["plans"]["accepted"] == 1


@pytest.mark.parametrize("content", [b"", b"not an mcap file at all\n", "header only"])
def test_report_bad_file_exit_2(
    demo_mcap: tuple[Path, dict[str, Any]],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    content: Any,
) -> None:
    path = tmp_path / "bad.mcap"
    if content == "header only":  # MCAP, but cut before its first chunk: nothing readable
        data = demo_mcap[0].read_bytes()
        content = data[:200]
    path.write_bytes(content)
    assert report_main(path, tmp_path, True) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert len(captured.err.strip().splitlines()) == 1 and "error" in captured.err
    assert report_main(tmp_path / "missing.mcap", tmp_path, False) == 2


#: DockingReport as recorded before the verdict was carried whole (arrival, capture, no-fly
#: clearance and message were added later): what such a file's embedded schema says.
OLD_DOCKING_REPORT = """std_msgs/Header header
float64 position_error_m
float64 heading_error_rad
float64 surge_error_m_s
float64 heave_error_m_s
float64 yaw_rate_error_rad_s
float64 position_tolerance_m
float64 heading_tolerance_rad
float64 surge_tolerance_m_s
float64 heave_tolerance_m_s
float64 yaw_rate_tolerance_rad_s
bool position_ok
bool heading_ok
bool surge_ok
bool heave_ok
bool yaw_rate_ok
bool success
"""


def test_report_of_a_recording_older_than_the_verdict_fields(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A file recorded with the old DockingReport decodes with its own schema: the fields it
    lacks are None, the rest is reported, and its success is the verdict."""
    from mcap_ros2._dynamic import serialize_dynamic

    type_name = "auv_dock_msgs/msg/DockingReport"
    separator = "\n" + "=" * 80
    dependencies = recording.message_definition(type_name).partition(separator)[2]
    definition = OLD_DOCKING_REPORT + separator + dependencies
    encode = serialize_dynamic(type_name, definition)[type_name]
    fields = {
        "header": {"stamp": {"sec": 61, "nanosec": 0}, "frame_id": "map_ned"},
        "position_error_m": 0.3,
        "heading_error_rad": 0.01,
        "surge_error_m_s": 0.004,
        "heave_error_m_s": 0.001,
        "yaw_rate_error_rad_s": 0.02,
        "position_tolerance_m": 1.0,
        "heading_tolerance_rad": math.radians(9.0),
        "surge_tolerance_m_s": 0.02,
        "heave_tolerance_m_s": 0.02,
        "yaw_rate_tolerance_rad_s": math.radians(6.0),
        "position_ok": True,
        "heading_ok": True,
        "surge_ok": True,
        "heave_ok": True,
        "yaw_rate_ok": True,
        "success": True,
    }
    path = tmp_path / "old.mcap"
    with recording.McapWriter(path) as writer:
        writer.add_topic(names.DOCKING_REPORT, type_name, definition=definition.encode())
        writer.write(names.DOCKING_REPORT, encode(fields), 61_000_000_000)
    report = recording.load_run(path).report
    assert report is not None and report["docked"] is True
    assert report["arrived"] is None and report["message"] is None
    assert set(report["capture"].values()) == {None} and report["nfz"] == {"min_clearance_m": None}
    assert report["errors"]["position_m"] == 0.3 and report["stamp_s"] == 61.0
    assert report_main(path, tmp_path, False) == 0
    text = capsys.readouterr().out
    assert "DOCKED: docking report recorded" in text
    assert re.search(r"^capture +n/a$", text, re.MULTILINE)
    assert re.search(r"^no-fly zones +n/a$", text, re.MULTILINE)


def test_recording_has_no_cli_and_no_cycle_with_the_plots() -> None:
    """recording.py imports neither the figures (which import it) nor the commands."""
    import ast

    tree = ast.parse(Path(recording.__file__).read_text())
    imported = {node.module or "" for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    imported |= {
        a.name for node in ast.walk(tree) if isinstance(node, ast.Import) for a in node.names
    }
    assert not {m for m in imported if "plots" in m or "commands" in m or m == "argparse"}


def test_writer_rejects_a_second_type_and_writes_after_close(tmp_path: Path) -> None:
    writer = recording.McapWriter(tmp_path / "w.mcap", compression="lz4")
    writer.add_topic("/a", "std_msgs/String")
    writer.add_topic("/a", "std_msgs/msg/String")  # same type again: fine
    with pytest.raises(ValueError):
        writer.add_topic("/a", "nav_msgs/msg/Odometry")
    writer.close()
    writer.close()
    with pytest.raises(recording.RecordingError):
        writer.write("/a", b"\x00\x01\x00\x00", 1)
    assert writer.counts == {"/a": 0}
    assert recording.message_counts(tmp_path / "w.mcap") == {}  # topics enter with a message
    doctor(tmp_path / "w.mcap")


def test_edge_files_pass_doctor(tmp_path: Path) -> None:
    # No message at all, and a topic added after the last chunk that never gets a message: the
    # plain mcap writer produces files doctor rejects in both cases (see McapWriter).
    with recording.McapWriter(tmp_path / "empty.mcap"):
        pass
    data = serialize_message(Odometry())
    with recording.McapWriter(tmp_path / "late.mcap", chunk_size=1024) as writer:
        writer.add_topic("/odom", "nav_msgs/msg/Odometry")
        writer.add_topic("/odom2", "nav_msgs/msg/Odometry")  # one schema for both
        for k in range(50):
            writer.write("/odom", data, k)
        writer.write("/odom2", data, 50)
        writer.add_topic("/late", "std_msgs/msg/String")
    for name in ("empty.mcap", "late.mcap"):
        summary = doctor(tmp_path / name)
        assert summary["errors"] == 0 and summary["warnings"] == 0, name
    assert recording.message_counts(tmp_path / "late.mcap") == {"/odom": 50, "/odom2": 1}
    from mcap.reader import make_reader

    with open(tmp_path / "late.mcap", "rb") as stream:
        summary = make_reader(stream).get_summary()
    assert [s.name for s in summary.schemas.values()] == ["nav_msgs/msg/Odometry"]


def test_a_second_decoder_reads_every_message(demo_mcap: tuple[Path, dict[str, Any]]) -> None:
    # pymcap-cli cat decodes with its own ros2msg parser and CDR reader (not mcap_ros2's).
    path, expected = demo_mcap
    done = subprocess.run(
        [str(PYMCAP_CLI), "cat", str(path)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    lines = [json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")]
    assert len(lines) == sum(len(v) for v in expected["sent"].values())
    report = [x["message"] for x in lines if x["topic"] == names.DOCKING_REPORT]
    assert report[0]["position_error_m"] == pytest.approx(0.24) and report[0]["success"] is True
    plans = [x["message"] for x in lines if x["topic"] == names.TRAJECTORY]
    assert [len(p["points"]) for p in plans] == [30, 30]
