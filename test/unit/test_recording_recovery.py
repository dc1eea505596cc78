"""Recordings that were not closed, were cut short or were damaged: what the writer puts on disk
before close, what reading recovers, `auv-dock report` / `auv-dock recover` on such files.

Truths: the messages the test wrote (bytes and times), the original file's own chunk index (which
chunk a damaged byte is in), ``pymcap-cli doctor`` on recovered files, rosbags on a recovered bag.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from std_msgs.msg import String
from test_recording import doctor, names, write_demo_recording

from auv_dock_guidance import cli
from auv_dock_sim import recording

AUV_DOCK = Path(sys.executable).parent / "auv-dock"


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    path = tmp_path_factory.mktemp("rec") / "run.mcap"
    return path, write_demo_recording(path)


def _sent(expected: dict[str, Any]) -> set[tuple[str, int, bytes]]:
    return {(topic, t, data) for topic, items in expected["sent"].items() for t, data in items}


def _read(path: Path) -> set[tuple[str, int, bytes]]:
    return {(m.topic, m.log_time_ns, m.data) for m in recording.iter_raw_messages(path)}


def test_flush_puts_messages_on_disk_before_close(tmp_path: Path) -> None:
    path = tmp_path / "open.mcap"
    writer = recording.McapWriter(path)  # 1 MiB chunks: size alone would flush nothing here
    writer.add_topic("/odom", "nav_msgs/msg/Odometry")
    data = serialize_message(Odometry())
    for k in range(50):
        writer.write("/odom", data, 1_000 + k)
    with pytest.raises(recording.RecordingError):  # nothing on disk yet
        recording.Recording(path)
    writer.flush()
    scan = recording.Recording(path).scan
    assert (scan.messages, scan.finalised, scan.complete) == (50, False, False)
    assert (scan.log_start_ns, scan.log_end_ns, scan.bytes_ignored) == (1_000, 1_049, 0)
    assert "no footer" in scan.describe()
    writer.close()
    assert recording.Recording(path).scan.complete


def test_latched_topic_is_on_disk_at_once(tmp_path: Path) -> None:
    path = tmp_path / "latched.mcap"
    writer = recording.McapWriter(path)
    writer.add_topic("/odom", "nav_msgs/msg/Odometry")
    writer.add_topic("/report", "std_msgs/msg/String", flush_on_write=True)
    data = serialize_message(Odometry())
    for k in range(20):
        writer.write("/odom", data, 1_000 + k)
    writer.write("/report", serialize_message(String(data="docked")), 2_000)
    try:
        got = [(m.topic, m.log_time_ns) for m in recording.iter_raw_messages(path)]
        assert got == [("/odom", 1_000 + k) for k in range(20)] + [("/report", 2_000)]
    finally:
        writer.close()


def test_publish_time_is_never_after_log_time(tmp_path: Path) -> None:
    path = tmp_path / "times.mcap"
    with recording.McapWriter(path) as writer:
        writer.add_topic("/odom", "nav_msgs/msg/Odometry")
        writer.write("/odom", serialize_message(Odometry()), 5_000, 9_000)  # clamped
        writer.write("/odom", serialize_message(Odometry()), 6_000, 4_000)  # kept
    assert [(m.log_time_ns, m.publish_time_ns) for m in recording.iter_raw_messages(path)] == [
        (5_000, 5_000),
        (6_000, 4_000),
    ]
    summary = doctor(path)
    assert summary["errors"] == 0 and summary["warnings"] == 0


@pytest.mark.parametrize("fraction", [0.3, 0.75])
def test_truncated_file_gives_a_prefix(
    demo: tuple[Path, dict[str, Any]], tmp_path: Path, fraction: float
) -> None:
    source, expected = demo
    data = source.read_bytes()
    chunks = _chunk_ranges(source)
    cut = int((chunks[-1][0] + chunks[-1][1]) * fraction)  # inside the data section
    path = tmp_path / "cut.mcap"
    path.write_bytes(data[:cut])
    rec = recording.Recording(path)
    got = _read(path)
    assert not rec.scan.complete and not rec.scan.finalised
    assert 0 < len(got) < len(_sent(expected)) and got <= _sent(expected)
    assert rec.scan.messages == len(got)
    # kept: the chunks wholly before the cut (from the original's chunk index)
    whole = [c for c in chunks if c[0] + c[1] <= cut]
    first_cut = next(c for c in chunks if c[0] + c[1] > cut)
    assert {m for m in _sent(expected) if m[1] < first_cut[2]} <= got
    assert max(t for _, t, _ in got) <= whole[-1][3]
    # ignored: what follows the last record that parsed (at most the cut chunk's bytes)
    assert 0 < rec.scan.bytes_ignored <= cut - (whole[-1][0] + whole[-1][1])


def _chunk_ranges(path: Path) -> list[tuple[int, int, int, int]]:
    from mcap.reader import make_reader

    with open(path, "rb") as stream:
        return [
            (c.chunk_start_offset, c.chunk_length, c.message_start_time, c.message_end_time)
            for c in make_reader(stream).get_summary().chunk_indexes
        ]


def test_flipped_bytes_lose_one_chunk(demo: tuple[Path, dict[str, Any]], tmp_path: Path) -> None:
    source, expected = demo
    chunks = _chunk_ranges(source)
    start, length, t0, t1 = chunks[len(chunks) // 2]
    data = bytearray(source.read_bytes())
    middle = start + length // 2
    data[middle : middle + 16] = bytes(b ^ 0xFF for b in data[middle : middle + 16])
    path = tmp_path / "flipped.mcap"
    path.write_bytes(bytes(data))
    rec = recording.Recording(path)
    got = _read(path)
    lost = _sent(expected) - got
    assert rec.scan.finalised and not rec.scan.complete
    assert got <= _sent(expected) and lost
    assert all(t0 <= t <= t1 for _, t, _ in lost)  # only messages of the damaged chunk
    assert rec.scan.bytes_ignored == length and "skipped" in rec.scan.problems[0]
    # the report of such a file: a partial read with one warning line, no traceback
    done = subprocess.run(
        [str(AUV_DOCK), "report", str(path), "--json", "--out", str(tmp_path / "plots")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert "Traceback" not in done.stderr
    warning = [line for line in done.stderr.splitlines() if "auv-dock report" in line]
    assert len(warning) == 1 and "damaged" in warning[0] and "skipped" in warning[0]
    out = json.loads(done.stdout)
    assert done.returncode == (0 if out["docked"] else 1)
    assert out["mcap"]["complete"] is False and out["mcap"]["messages"] == len(got)


def test_report_of_a_truncated_file(
    demo: tuple[Path, dict[str, Any]], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    source, expected = demo
    data = source.read_bytes()
    chunks = _chunk_ranges(source)
    path = tmp_path / "cut.mcap"
    path.write_bytes(data[: (chunks[-1][0] + chunks[-1][1]) // 2])
    # the docking report (t = 60 s, the last message) is gone: not docked, exit 1
    assert cli.main(["report", str(path), "--json", "--out", str(tmp_path / "p")]) == 1
    captured = capsys.readouterr()
    (line,) = captured.err.strip().splitlines()
    assert line.startswith("auv-dock report: warning: ") and "unfinalised" in line
    out = json.loads(captured.out)
    assert out["docked"] is False and out["mcap"]["recovery"] == line.split("warning: ", 1)[1]
    assert 0 < out["mcap"]["messages"] < sum(len(v) for v in expected["sent"].values())


def test_recover_a_file_and_a_bag(
    demo: tuple[Path, dict[str, Any]], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    source, expected = demo
    data = source.read_bytes()
    chunks = _chunk_ranges(source)
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int((chunks[-1][0] + chunks[-1][1]) * 0.6)])
    readable = [
        (m.topic, m.log_time_ns, m.publish_time_ns, m.sequence, m.data)
        for m in recording.iter_raw_messages(cut)
    ]
    assert cli.main(["recover", str(cut)]) == 0
    out = capsys.readouterr().out
    fixed = tmp_path / "cut.recovered.mcap"
    assert out.startswith("kept ") and f"recovered {len(readable)} messages" in out
    assert str(fixed) in out
    summary = doctor(fixed)
    assert (summary["errors"], summary["warnings"], summary["messages"]) == (0, 0, len(readable))
    assert recording.Recording(fixed).scan.complete
    assert [
        (m.topic, m.log_time_ns, m.publish_time_ns, m.sequence, m.data)
        for m in recording.iter_raw_messages(fixed)
    ] == readable
    kept = recording.read_channels(fixed)
    assert kept[names.DOCK_ESTIMATE].latched  # the channel metadata is carried over

    # into a bag directory, which rosbags opens (a recorder killed in bag format is read alike)
    from rosbags.rosbag2 import Reader

    bag = tmp_path / "fixed_bag"
    assert cli.main(["recover", str(cut), "-o", str(bag), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["messages"] == len(readable) and report["input_complete"] is False
    with Reader(bag) as reader:
        assert reader.message_count == len(readable)
        assert sum(1 for _ in reader.messages()) == len(readable)
    # nothing readable: exit 2, one line
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    assert cli.main(["recover", str(empty)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    with pytest.raises(recording.RecordingError):
        recording.recover(cut, cut)


def test_a_cut_anywhere_is_a_truncation_never_damage(
    demo: tuple[Path, dict[str, Any]], tmp_path: Path
) -> None:
    source, expected = demo
    data = source.read_bytes()
    sent, path, kept = _sent(expected), tmp_path / "cut.mcap", []
    first_chunk = _chunk_ranges(source)[0]
    for cut in range(0, len(data), 89):  # inside headers, chunks, indexes, the summary
        path.write_bytes(data[:cut])
        try:
            rec = recording.Recording(path)
        except recording.RecordingError:
            assert cut < first_chunk[0] + first_chunk[1], cut  # only before a whole chunk
            continue
        assert not rec.scan.damaged and not rec.scan.finalised, (cut, rec.scan.describe())
        assert "unfinalised" in rec.scan.describe()
        got = _read(path)
        assert got <= sent and len(got) == rec.scan.messages
        kept.append(len(got))
    assert kept == sorted(kept) and kept[-1] == len(sent)  # more file, more messages
