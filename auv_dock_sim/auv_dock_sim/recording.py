r"""MCAP recordings of the auv-dock graph: writing, reading (also of damaged files), recovery and
the report of a run, without ROS.

Files follow docs/design.md §15, the ``ros2`` MCAP profile and rosbag2 Jazzy's MCAP storage plugin,
so Foxglove, rosbag2 (``ros2 bag play``), rosbags and the mcap libraries read them:

* one Schema per message type, named ``pkg/msg/Type``, encoding ``ros2msg``: the complete message
  definition as rosbag2 writes it (the type's ``.msg`` text, then for each dependency, depth-first
  in sorted order and each once, ``\n`` + a line of 80 ``=`` + ``MSG: pkg/Type`` + its text),
  built from the installed ``share/<pkg>/msg/*.msg`` files;
* one Channel per topic, message encoding ``cdr`` (the serialized bytes as they came off the
  wire), with rosbag2's two channel metadata keys: ``offered_qos_profiles``, the QoS each
  publisher offered as rosbag2 Jazzy serialises it (``rosbag2_storage/qos.cpp``, metadata version
  9: a YAML list of maps ``history, depth, reliability, durability, deadline, lifespan,
  liveliness, liveliness_lease_duration, avoid_ros_namespace_conventions``, policies as rmw's
  lower-case names, durations as ``{sec, nsec}``), and ``topic_type_hash`` (``RIHS01_<hex>``,
  empty when unknown). Files written before these keys carry ``reliability``/``durability``
  instead; :class:`ChannelInfo` reads both;
* chunked (zstd, lz4 or no compression) with chunk, message and metadata indexes, statistics and
  summary offsets (the index set ``pymcap-cli doctor`` accepts), and a ``rosbag2`` Metadata record
  holding the bag metadata (``serialized_metadata``) as rosbag2 Jazzy writes it.

Time stamps. ``log_time`` is when the recorder received the message on its clock; ``publish_time``
when it was published, never after ``log_time`` (MCAP readers expect it; a later value is clamped
by :meth:`McapWriter.write`). rosbag2 Jazzy records the rmw ``received_timestamp`` and
``source_timestamp``: both system clock, which is what ``mcap_recorder`` records on a wall-clock
graph. On sim time rosbag2 logs the node's (sim) clock but still writes the wall-clock source
timestamp as publish time, decades after the log time; ``mcap_recorder`` writes the log time
there instead (the MCAP rule when no publish time on the log clock is known). See
:mod:`auv_dock_sim.nodes.mcap_recorder`.

Durability on disk. A writer flushes the chunk in progress with :meth:`McapWriter.flush`
(the recorder calls it every ``flush_period_s``), at once after each message of a topic added
with ``flush_on_write`` (the latched topics), and when a chunk reaches ``chunk_size``; with
``fsync`` a background thread also fsyncs the file after each flush. What a flush put on disk
survives SIGKILL (and, fsynced, a power cut): the file then lacks its summary and footer but
:class:`Recording` reads it by scanning, and :func:`recover` rewrites it finalised.

A rosbag2 bag directory (``McapWriter(dir, bag=True)``) holds ``<dir>/<dir name>_0.mcap`` and
``metadata.yaml`` (``rosbag2_bagfile_information`` version 9, storage ``mcap``), rewritten at
each flush (atomically) and at close.

Reading (:class:`Recording`, and the functions built on it) scans the file record by record
first (mcap's stream reader; each chunk decompressed and its CRC checked): a finalised file that
scans clean is then read through its index in log-time order; an unfinalised, truncated or
damaged one from what the scan could read (bad chunks skipped, stopping at the first record that
does not parse), sorted by log time, with :attr:`Recording.scan` saying what was recovered.
Decoding uses ``mcap_ros2`` (a pure-Python CDR decoder driven by the schema text): this module
imports neither rclpy nor any ``*_msgs`` package, and reading needs neither. :func:`load_run` and
:func:`summarise` give the docking report of a recorded run (``auv-dock report FILE.mcap``,
:mod:`auv_dock_sim.commands.report`), no ROS graph or rclpy involved; :func:`load_run` converts
frames (ENU/FLU topics to the core's NED/FRD) with the graph's one conversion module,
``auv_dock_guidance.nodes.conversions``, which imports the generated message packages (not rclpy)
and reads mcap_ros2's decoded messages as they are. :func:`docking_report_fields` is the one
DockingReport -> dict conversion (the recording's report and the demo's live one).
"""

from __future__ import annotations

import functools
import importlib
import math
import os
import re
import sys
import threading
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np
import yaml
from numpy.typing import NDArray

PROFILE = "ros2"
SCHEMA_ENCODING = "ros2msg"
MESSAGE_ENCODING = "cdr"
DEFINITION_SEPARATOR = "=" * 80
COMPRESSIONS = ("zstd", "lz4", "none")
DEFAULT_CHUNK_SIZE = 1 << 20  # bytes
#: rosbag2 metadata version of ROS 2 Jazzy (``rosbag2_storage/bag_metadata.hpp``).
ROSBAG2_VERSION = 9
BAG_METADATA_FILE = "metadata.yaml"
#: Channel metadata keys of rosbag2's MCAP storage plugin.
QOS_KEY, TYPE_HASH_KEY = "offered_qos_profiles", "topic_type_hash"
#: rmw's RMW_DURATION_INFINITE ({sec: 9223372036, nsec: 854775807} in rosbag2's YAML).
INFINITE_NS = (1 << 63) - 1

#: Field types of the .msg format that are not messages (rosbag2's list plus wstring).
_PRIMITIVE_TYPES = frozenset(
    {
        "bool",
        "byte",
        "char",
        "float32",
        "float64",
        "int8",
        "uint8",
        "int16",
        "uint16",
        "int32",
        "uint32",
        "int64",
        "uint64",
        "string",
        "wstring",
    }
)
#: First word of each field line ("foo_msgs/Bar" in "foo_msgs/Bar[] bar"), rosbag2's pattern.
_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
_ROS_NAME = r"[a-zA-Z][a-zA-Z0-9_]*"
_TYPE_NAME = re.compile(rf"^({_ROS_NAME})/(?:({_ROS_NAME})/)?({_ROS_NAME})$")


class RecordingError(Exception):
    """A recording cannot be written or read (missing, not MCAP, nothing readable, undecodable)."""


class MessageDefinitionError(RecordingError):
    """A message type has no installed ``.msg`` definition (or a malformed name)."""


# --------------------------------------------------------------------------------------------
# Message definitions (schemas)


def split_type_name(type_name: str) -> tuple[str, str, str]:
    """``(package, namespace, type)`` of ``pkg/Type`` or ``pkg/msg/Type`` (namespace ``msg``).

    Raises
    ------
    MessageDefinitionError
        If the name is not a ROS interface name.
    """
    match = _TYPE_NAME.match(type_name)
    if match is None:
        raise MessageDefinitionError(f"not a ROS message type name: {type_name!r}")
    package, namespace, name = match.groups()
    return package, namespace or "msg", name


def full_type_name(type_name: str) -> str:
    """The ``pkg/msg/Type`` form of ``type_name`` (MCAP schema and ROS graph spelling)."""
    package, namespace, name = split_type_name(type_name)
    return f"{package}/{namespace}/{name}"


def interface_prefixes() -> tuple[Path, ...]:
    """Install prefixes searched for ``share/<pkg>/msg/*.msg``: ``AMENT_PREFIX_PATH``, then the
    running interpreter's prefix (the project venv, where the ROS wheels install their share/)."""
    entries = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    entries.append(sys.prefix)
    return tuple(dict.fromkeys(Path(p) for p in entries))


def definition_file(type_name: str) -> Path:
    """Path of the installed ``.msg`` file of ``type_name``.

    Raises
    ------
    MessageDefinitionError
        If no prefix of :func:`interface_prefixes` has it.
    """
    package, namespace, name = split_type_name(type_name)
    for prefix in interface_prefixes():
        candidate = prefix / "share" / package / namespace / f"{name}.msg"
        if candidate.is_file():
            return candidate
    raise MessageDefinitionError(
        f"no installed definition of {type_name} (looked for share/{package}/{namespace}/"
        f"{name}.msg under {', '.join(map(str, interface_prefixes()))})"
    )


def _dependencies(text: str, package: str) -> list[str]:
    """Message types the fields of ``text`` use, as ``pkg/Type``, sorted (rosbag2's order)."""
    found = set()
    for match in _FIELD_TYPE.finditer(text):
        name = match.group(1)
        if name in _PRIMITIVE_TYPES:
            continue
        found.add(name if "/" in name else f"{package}/{name}")
    return sorted(found)


@functools.cache
def message_definition(type_name: str) -> str:
    r"""The complete ``ros2msg`` definition of ``type_name``, as rosbag2 stores it in MCAP.

    The root type's ``.msg`` text comes first; each message type it depends on (recursively,
    depth-first, dependencies of one type in sorted order, each type once) follows after ``\n``,
    a line of 80 ``=`` and ``MSG: pkg/Type``.

    Raises
    ------
    MessageDefinitionError
        If a definition in the tree is not installed.
    """
    seen: set[str] = set()

    def append(name: str, depth: int) -> str:
        if depth > 64:
            raise MessageDefinitionError(f"recursive definition of {type_name}")
        text = definition_file(name).read_text(encoding="utf-8")
        package = split_type_name(name)[0]
        for dependency in _dependencies(text, package):
            key = full_type_name(dependency)
            if key not in seen:
                seen.add(key)
                text += f"\n{DEFINITION_SEPARATOR}\nMSG: {dependency}\n" + append(
                    dependency, depth + 1
                )
        return text

    return append(type_name, 0)


def import_message_type(type_name: str) -> type:
    """The generated Python class of ``type_name`` (``pkg/msg/Type``); needs the ROS package.

    Raises
    ------
    MessageDefinitionError
        If the package or the type is not installed.
    """
    package, namespace, name = split_type_name(type_name)
    try:
        return getattr(importlib.import_module(f"{package}.{namespace}"), name)
    except (ImportError, AttributeError) as err:
        raise MessageDefinitionError(f"message type {type_name} is not importable: {err}") from None


# --------------------------------------------------------------------------------------------
# QoS profiles and bag metadata, as rosbag2 Jazzy serialises them

#: rmw's policy enums (rmw/types.h) by value: the integers of pre-Jazzy (version <= 8) profiles.
_POLICY_NAMES: dict[str, tuple[str, ...]] = {
    "history": ("system_default", "keep_last", "keep_all", "unknown"),
    "reliability": ("system_default", "reliable", "best_effort", "unknown", "best_available"),
    "durability": ("system_default", "transient_local", "volatile", "unknown", "best_available"),
    "liveliness": (
        "system_default",
        "automatic",
        "unknown",
        "manual_by_topic",
        "unknown",
        "best_available",
    ),  # 2 was the removed MANUAL_BY_NODE
}
_DURATIONS = ("deadline", "lifespan", "liveliness_lease_duration")


def _duration(ns: int) -> dict[str, int]:
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def qos_profile(
    *,
    reliability: str,
    durability: str,
    history: str = "unknown",
    depth: int = 0,
    deadline_ns: int = INFINITE_NS,
    lifespan_ns: int = INFINITE_NS,
    liveliness: str = "automatic",
    liveliness_lease_duration_ns: int = INFINITE_NS,
    avoid_ros_namespace_conventions: bool = False,
) -> dict[str, Any]:
    """One offered QoS profile as rosbag2 Jazzy stores it: keys in its order, policies as rmw's
    lower-case names (``keep_last``, ``reliable``, ``transient_local``, ``automatic``, ...,
    ``unknown``), durations as ``{sec, nsec}``. The defaults are what the ROS graph reports for a
    publisher's endpoint (history unknown, depth 0: DDS discovery does not carry them)."""
    return {
        "history": history,
        "depth": int(depth),
        "reliability": reliability,
        "durability": durability,
        "deadline": _duration(deadline_ns),
        "lifespan": _duration(lifespan_ns),
        "liveliness": liveliness,
        "liveliness_lease_duration": _duration(liveliness_lease_duration_ns),
        "avoid_ros_namespace_conventions": bool(avoid_ros_namespace_conventions),
    }


def dump_qos_profiles(profiles: Sequence[Mapping[str, Any]]) -> str:
    """The ``offered_qos_profiles`` channel metadata: the YAML block list rosbag2's
    ``serialize_rclcpp_qos_vector`` writes (no trailing newline; ``[]`` when empty)."""
    if not profiles:
        return "[]"
    return yaml.safe_dump(
        [dict(p) for p in profiles], sort_keys=False, default_flow_style=False
    ).rstrip("\n")


def parse_qos_profiles(text: str | Sequence[Mapping[str, Any]] | None) -> list[dict[str, Any]]:
    """Profiles of an ``offered_qos_profiles`` value (the YAML text of a channel, or the list of
    a metadata.yaml of version 9), policies normalised to rmw's lower-case names (the integers of
    version <= 8 files too). Tolerant like rosbag2's reader: malformed text gives ``[]``."""
    try:
        loaded = yaml.safe_load(text) if isinstance(text, str) else text
    except yaml.YAMLError:
        return []
    if not isinstance(loaded, list):
        return []
    profiles = []
    for entry in loaded:
        if not isinstance(entry, dict):
            continue
        profile = dict(entry)
        for key, names in _POLICY_NAMES.items():
            value = profile.get(key)
            if isinstance(value, int) and not isinstance(value, bool):
                profile[key] = names[value] if 0 <= value < len(names) else "unknown"
            elif isinstance(value, str):
                profile[key] = value.strip().lower()
        profiles.append(profile)
    return profiles


def bag_metadata(
    file_name: str,
    topics: Iterable[ChannelInfo],
    start_ns: int | None,
    end_ns: int | None,
    ros_distro: str | None = None,
) -> dict[str, Any]:
    """``rosbag2_bagfile_information`` (version 9) of a one-file bag: what metadata.yaml holds
    under that key and what the ``rosbag2`` MCAP Metadata record's ``serialized_metadata`` holds.
    Compression fields are empty: MCAP chunk compression is the storage's, not rosbag2's."""
    topics = list(topics)
    count = sum(t.count for t in topics)
    start = 0 if start_ns is None else int(start_ns)
    duration = 0 if start_ns is None or end_ns is None else int(end_ns) - int(start_ns)
    return {
        "version": ROSBAG2_VERSION,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": duration},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": count,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": t.topic,
                    "type": t.type_name,
                    "serialization_format": t.message_encoding,
                    "offered_qos_profiles": t.offered_qos_profiles,
                    "type_description_hash": t.type_hash,
                },
                "message_count": t.count,
            }
            for t in topics
        ],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [file_name],
        "files": [
            {
                "path": file_name,
                "starting_time": {"nanoseconds_since_epoch": start},
                "duration": {"nanoseconds": duration},
                "message_count": count,
            }
        ],
        "custom_data": None,
        "ros_distro": ros_distro or os.environ.get("ROS_DISTRO") or "jazzy",
    }


def _dump_yaml(data: Any) -> str:
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=False)


def _write_text_atomically(path: Path, text: str, fsync: bool) -> None:
    """Replace ``path`` by ``text`` so that a reader (or a crash) sees the old or the new file,
    never half of one."""
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", encoding="utf-8") as stream:
        stream.write(text)
        stream.flush()
        if fsync:
            os.fsync(stream.fileno())
    os.replace(tmp, path)


# --------------------------------------------------------------------------------------------
# Channels and messages as read back


@dataclass(frozen=True)
class ChannelInfo:
    """One recorded topic."""

    topic: str
    type_name: str  # schema name, pkg/msg/Type
    message_encoding: str
    schema_encoding: str
    metadata: dict[str, str]
    count: int  # messages of this topic in the file (readable ones)
    schema_data: bytes = b""  # the schema (message definition) as recorded

    @property
    def offered_qos_profiles(self) -> list[dict[str, Any]]:
        """The publishers' QoS of the ``offered_qos_profiles`` metadata; for files without it,
        one profile from the old ``reliability``/``durability`` keys (``[]`` without either)."""
        if QOS_KEY in self.metadata:
            return parse_qos_profiles(self.metadata[QOS_KEY])
        if "reliability" in self.metadata or "durability" in self.metadata:
            return [
                qos_profile(
                    reliability=self.metadata.get("reliability", "reliable"),
                    durability=self.metadata.get("durability", "volatile"),
                )
            ]
        return []

    @property
    def latched(self) -> bool:
        """Every recorded publisher offered ``transient_local`` (rosbag2's rule for a
        subscription, and so for a replaying publisher, that gets latched messages)."""
        profiles = self.offered_qos_profiles
        return bool(profiles) and all(p.get("durability") == "transient_local" for p in profiles)

    @property
    def best_effort(self) -> bool:
        """A recorded publisher offered ``best_effort`` (a reliable replay would not match a
        best-effort subscriber's expectations of the original topic)."""
        return any(p.get("reliability") == "best_effort" for p in self.offered_qos_profiles)

    @property
    def type_hash(self) -> str:
        """The ``topic_type_hash`` metadata (``RIHS01_...``), or ``""``."""
        return self.metadata.get(TYPE_HASH_KEY, "")


@dataclass(frozen=True)
class RawMessage:
    """One recorded message, still serialized."""

    topic: str
    type_name: str
    log_time_ns: int
    publish_time_ns: int
    sequence: int
    data: bytes


# --------------------------------------------------------------------------------------------
# Writing


@dataclass
class _Topic:
    type_name: str
    metadata: dict[str, str]
    definition: bytes
    schema_encoding: str
    flush_on_write: bool
    count: int = 0


class _Syncer:
    """fsync of a recording (and the refresh of its bag's metadata.yaml) on a background thread,
    so the writing thread (a ROS executor's) never waits for the disk: about 4 ms a call here,
    against about 0.1 ms for a flush into the OS. Requests made while a sync runs are coalesced
    (the newest metadata text wins)."""

    def __init__(self, fileno: int, metadata_path: Path | None) -> None:
        self._fileno = fileno
        self._metadata_path = metadata_path
        self._cond = threading.Condition()
        self._pending = False
        self._text: str | None = None
        self._stop = False
        self.error: OSError | None = None
        self.count, self.total_s, self.max_s = 0, 0.0, 0.0
        self._thread = threading.Thread(target=self._run, name="mcap-fsync", daemon=True)
        self._thread.start()

    def submit(self, metadata_text: str | None) -> None:
        with self._cond:
            self._pending = True
            if metadata_text is not None:
                self._text = metadata_text
            self._cond.notify()

    def _run(self) -> None:
        while True:
            with self._cond:
                self._cond.wait_for(lambda: self._pending or self._stop)
                if not self._pending:
                    return
                self._pending, text, self._text = False, self._text, None
            start = time.perf_counter()
            try:
                os.fsync(self._fileno)
                if text is not None and self._metadata_path is not None:
                    _write_text_atomically(self._metadata_path, text, fsync=True)
            except OSError as err:
                self.error = err
            elapsed = time.perf_counter() - start
            self.count, self.total_s = self.count + 1, self.total_s + elapsed
            self.max_s = max(self.max_s, elapsed)

    def close(self) -> None:
        """Finish the pending request, then stop the thread."""
        with self._cond:
            self._stop = True
            self._cond.notify()
        self._thread.join()


class McapWriter:
    """Thread-safe writer of serialized ROS 2 messages to an MCAP file or a rosbag2 bag
    directory (see the module doc).

    Parameters
    ----------
    path
        Output file (its directory is created, an existing file replaced), or with ``bag`` the
        bag directory, created; it must not exist or be empty (as rosbag2 requires). The MCAP
        file is opened at once.
    chunk_size
        Uncompressed chunk size in bytes before a chunk is closed and compressed.
    compression
        ``"zstd"``, ``"lz4"`` or ``"none"``.
    bag
        Write ``path/<name>_0.mcap`` and ``path/metadata.yaml`` (refreshed at each
        :meth:`flush` that follows new messages, and at :meth:`close`).
    fsync
        After each flush, fsync the file (and the new metadata.yaml) on a background thread.

    The file is finalised (footer, summary, indexes) only by :meth:`close`, which is idempotent;
    the object is also a context manager. What :meth:`flush` (or a full chunk, or a message of a
    ``flush_on_write`` topic) put in the file is readable after a crash by :class:`Recording`.
    A topic's schema and channel go into the file with its first message (in that message's
    chunk): the mcap writer drops schema and channel records left in a chunk without messages,
    so a topic that never had one is not in the file (it is in :attr:`counts` with 0). A file
    closed without any message is written without summary offsets (they would point at empty
    groups); both cases would fail ``pymcap-cli doctor`` otherwise.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        compression: str = "zstd",
        bag: bool = False,
        fsync: bool = False,
    ) -> None:
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression must be one of {COMPRESSIONS}, got {compression!r}")
        if chunk_size < 1:
            raise ValueError(f"chunk_size must be positive, got {chunk_size}")
        self.bag_dir: Path | None = Path(path) if bag else None
        if self.bag_dir is not None:
            if self.bag_dir.exists() and (not self.bag_dir.is_dir() or any(self.bag_dir.iterdir())):
                raise RecordingError(f"{self.bag_dir}: bag directory exists and is not empty")
            self.bag_dir.mkdir(parents=True, exist_ok=True)
            self.path = self.bag_dir / f"{self.bag_dir.name}_0.mcap"
        else:
            self.path = Path(path)
            self.path.parent.mkdir(parents=True, exist_ok=True)
        self._chunk_size = chunk_size
        self._compression = compression
        self._lock = threading.Lock()
        self._stream: IO[bytes] = open(self.path, "wb")  # noqa: SIM115 - closed in close()
        self._writer: Any = None  # mcap.writer.Writer, from the first message on
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._topics: dict[str, _Topic] = {}
        self._first_ns: int | None = None
        self._last_ns: int | None = None
        self._dirty = False  # messages written since the last flush
        self._closed = False
        self._syncer = (
            _Syncer(
                self._stream.fileno(), self._metadata_path if self.bag_dir is not None else None
            )
            if fsync
            else None
        )
        if self.bag_dir is not None:
            _write_text_atomically(self._metadata_path, self._bag_yaml(), fsync=fsync)

    def add_topic(
        self,
        topic: str,
        type_name: str,
        metadata: Mapping[str, str] | None = None,
        *,
        flush_on_write: bool = False,
        definition: bytes | None = None,
        schema_encoding: str = SCHEMA_ENCODING,
    ) -> None:
        """Register ``topic`` of ``type_name`` (its schema once per type). Registering a topic
        again with the same type is a no-op.

        ``metadata`` is the channel metadata (for rosbag2 readers ``offered_qos_profiles``, see
        :func:`dump_qos_profiles`, and ``topic_type_hash``); ``flush_on_write`` flushes each
        message of the topic to disk at once (latched topics: rare and the ones a run's outcome
        is in). ``definition`` is the schema data when it does not come from the installed
        ``.msg`` files (a copy of a recording).

        Raises
        ------
        MessageDefinitionError
            If ``definition`` is None and the type's definition is not installed.
        ValueError
            If ``topic`` is already registered with another type.
        """
        type_name = full_type_name(type_name)
        if definition is None:
            definition = message_definition(type_name).encode()  # fails here, not later
        with self._lock:
            self._check_open()
            if topic in self._topics:
                if self._topics[topic].type_name != type_name:
                    raise ValueError(
                        f"{topic} is recorded as {self._topics[topic].type_name}, not {type_name}"
                    )
                return
            self._topics[topic] = _Topic(
                type_name, dict(metadata or {}), definition, schema_encoding, flush_on_write
            )

    def write(
        self,
        topic: str,
        data: bytes,
        log_time_ns: int,
        publish_time_ns: int | None = None,
        *,
        sequence: int | None = None,
    ) -> None:
        """Append one serialized (CDR) message of a registered topic.

        ``log_time_ns`` is the receive time, ``publish_time_ns`` the time the message was
        published (default, and upper bound: the receive time); both non-negative nanoseconds.
        ``sequence`` defaults to the topic's message count (1, 2, ...).
        """
        with self._lock:
            self._check_open()
            if self._writer is None:
                self._start(chunked=True)
            entry = self._topics[topic]  # KeyError if never added
            if topic not in self._channels:
                self._register(topic)
            entry.count += 1
            publish = log_time_ns if publish_time_ns is None else min(publish_time_ns, log_time_ns)
            self._writer.add_message(
                channel_id=self._channels[topic],
                log_time=log_time_ns,
                publish_time=publish,
                data=data,
                sequence=entry.count if sequence is None else sequence,
            )
            self._first_ns = (
                log_time_ns if self._first_ns is None else min(self._first_ns, log_time_ns)
            )
            self._last_ns = (
                log_time_ns if self._last_ns is None else max(self._last_ns, log_time_ns)
            )
            self._dirty = True
            if entry.flush_on_write:
                self._flush_locked()

    def flush(self) -> None:
        """Put every message written so far into the file: close the chunk in progress and
        flush the OS file buffer (then fsync in the background with ``fsync``), and refresh the
        bag's metadata.yaml. A no-op when nothing was written since the last flush, or closed."""
        with self._lock:
            if not self._closed:
                self._flush_locked()

    @property
    def counts(self) -> dict[str, int]:
        """Messages written per topic."""
        with self._lock:
            return {topic: entry.count for topic, entry in self._topics.items()}

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def fsync_stats(self) -> tuple[int, float, float]:
        """Background fsyncs so far: ``(count, total_s, max_s)`` (zeros without ``fsync``)."""
        s = self._syncer
        return (0, 0.0, 0.0) if s is None else (s.count, s.total_s, s.max_s)

    def topic_type(self, topic: str) -> str | None:
        """``pkg/msg/Type`` of a registered topic, else None."""
        entry = self._topics.get(topic)
        return None if entry is None else entry.type_name

    def close(self) -> None:
        """Write the ``rosbag2`` metadata record, the summary and the footer, close the file
        (fsynced with ``fsync``) and write the bag's final metadata.yaml (idempotent).

        Raises
        ------
        RecordingError
            If a background fsync failed (the file is closed all the same).
        """
        with self._lock:
            if self._closed:
                return
            self._closed = True
            try:
                if self._writer is None:
                    self._start(chunked=False)  # no message at all
                else:
                    self._writer.flush()  # the last chunk before the metadata record
                self._writer.add_metadata(
                    "rosbag2", {"serialized_metadata": _dump_yaml(self._bag_info())}
                )
                self._writer.finish()
                self._stream.flush()
            finally:
                if self._syncer is not None:
                    self._syncer.close()
                    os.fsync(self._stream.fileno())
                self._stream.close()
            if self.bag_dir is not None:
                _write_text_atomically(
                    self._metadata_path, self._bag_yaml(), fsync=self._syncer is not None
                )
            if self._syncer is not None and self._syncer.error is not None:
                raise RecordingError(f"{self.path}: fsync failed: {self._syncer.error}")

    @property
    def _metadata_path(self) -> Path:
        assert self.bag_dir is not None
        return self.bag_dir / BAG_METADATA_FILE

    def _flush_locked(self) -> None:
        if not self._dirty:
            return
        self._dirty = False
        # mcap's Writer.flush (mcap >= 1.6) is its documented way to end the chunk in progress
        # early: it writes that chunk (if it holds messages) with its message indexes and flushes
        # the stream. It does not fsync; that is the syncer's job.
        self._writer.flush()
        text = self._bag_yaml() if self.bag_dir is not None else None
        if self._syncer is not None:
            self._syncer.submit(text)
        elif text is not None:
            _write_text_atomically(self._metadata_path, text, fsync=False)

    def _bag_info(self) -> dict[str, Any]:
        written = [
            ChannelInfo(
                topic=topic,
                type_name=entry.type_name,
                message_encoding=MESSAGE_ENCODING,
                schema_encoding=entry.schema_encoding,
                metadata=entry.metadata,
                count=entry.count,
            )
            for topic, entry in self._topics.items()
            if entry.count
        ]
        return bag_metadata(self.path.name, written, self._first_ns, self._last_ns)

    def _bag_yaml(self) -> str:
        return _dump_yaml({"rosbag2_bagfile_information": self._bag_info()})

    def _start(self, chunked: bool) -> None:
        from mcap.writer import LIBRARY_IDENTIFIER, CompressionType, IndexType, Writer
        from mcap_ros2 import __version__ as ros2_version

        self._writer = Writer(
            self._stream,
            chunk_size=self._chunk_size,
            compression=CompressionType[self._compression.upper()],
            index_types=IndexType.CHUNK | IndexType.MESSAGE | IndexType.METADATA,
            use_chunking=chunked,
            use_summary_offsets=chunked,
        )
        self._writer.start(
            profile=PROFILE,
            library=f"auv-dock recorder ({LIBRARY_IDENTIFIER}, "
            f"mcap-ros2-support/{ros2_version} definitions)",
        )

    def _register(self, topic: str) -> None:
        entry = self._topics[topic]
        schema_id = self._schemas.get(entry.type_name)
        if schema_id is None:
            schema_id = self._writer.register_schema(
                entry.type_name, entry.schema_encoding, entry.definition
            )
            self._schemas[entry.type_name] = schema_id
        self._channels[topic] = self._writer.register_channel(
            topic, MESSAGE_ENCODING, schema_id, entry.metadata
        )

    def _check_open(self) -> None:
        if self._closed:
            raise RecordingError(f"{self.path} is already closed")

    def __enter__(self) -> McapWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# --------------------------------------------------------------------------------------------
# Reading (also of unfinalised, truncated and damaged files)


@dataclass(frozen=True)
class ScanReport:
    """What a scan of a recording found (see :class:`Recording`)."""

    path: Path
    size_bytes: int
    finalised: bool  # footer and closing magic read
    complete: bool  # finalised, nothing skipped, summary consistent: read via its index
    damaged: bool  # a chunk skipped, a record that did not parse, a bad summary
    messages: int  # readable messages
    topics: int  # topics with readable messages
    log_start_ns: int | None
    log_end_ns: int | None
    bytes_ignored: int  # in skipped chunks and after the last record that parsed
    problems: tuple[str, ...]

    def describe(self) -> str:
        """One line: state, messages / topics / log-time span recovered, bytes ignored, and the
        first problem."""
        state = (
            "complete"
            if self.complete
            else "damaged"
            if self.damaged
            else "unfinalised (no footer)"
        )
        span = (
            "no messages"
            if self.log_start_ns is None or self.log_end_ns is None
            else f"log time {1e-9 * self.log_start_ns:.3f}-{1e-9 * self.log_end_ns:.3f} s "
            f"({1e-9 * (self.log_end_ns - self.log_start_ns):.1f} s)"
        )
        text = (
            f"{self.path}: {state}: recovered {self.messages} messages on {self.topics} "
            f"topics, {span}, {self.bytes_ignored} of {self.size_bytes} bytes ignored"
        )
        if self.problems:
            more = f" (+{len(self.problems) - 1} more)" if len(self.problems) > 1 else ""
            text += f"; {self.problems[0]}{more}"
        return text


def _describe(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return f"{type(err).__name__}: {text[0]}" if text else type(err).__name__


def mcap_file_of(path: str | os.PathLike[str]) -> Path:
    """The MCAP file of ``path``: the file itself, or the one file of a rosbag2 bag directory
    (named in its metadata.yaml, else its only ``*.mcap``).

    Raises
    ------
    RecordingError
        If there is no such file or directory, or the bag has none or several files.
    """
    path = Path(path)
    if path.is_dir():
        listed: list[Path] = []
        try:
            info = yaml.safe_load((path / BAG_METADATA_FILE).read_text(encoding="utf-8"))
            listed = [
                path / Path(name).name
                for name in info["rosbag2_bagfile_information"]["relative_file_paths"]
            ]
        except (OSError, yaml.YAMLError, KeyError, TypeError):
            pass  # no (readable) metadata.yaml: e.g. killed before the first one was written
        files = [p for p in listed if p.is_file()] or sorted(path.glob("*.mcap"))
        if len(files) != 1:
            raise RecordingError(
                f"{path}: a bag directory with {len(files)} MCAP files (one is supported)"
            )
        return files[0]
    if not path.is_file():
        raise RecordingError(f"{path}: no such file or bag directory")
    return path


@dataclass
class _Scan:
    size: int
    schemas: dict[int, Any] = field(default_factory=dict)
    channels: dict[int, Any] = field(default_factory=dict)
    counts: dict[int, int] = field(default_factory=dict)  # per channel id
    spans: dict[int, tuple[int, int]] = field(default_factory=dict)
    finalised: bool = False
    bytes_ignored: int = 0
    problems: list[str] = field(default_factory=list)
    readable: bool = True  # the file starts as MCAP
    damaged: bool = False  # more than a missing tail: see ScanReport.damaged


def _scan(path: Path, keep: list[tuple[int, Any]] | None = None) -> _Scan:
    """Read ``path`` record by record with mcap's stream reader: each chunk is decompressed and
    its CRC checked on its own (a bad one is skipped), and the scan stops at the first record
    that does not parse (a truncated or overwritten tail). ``keep`` collects
    ``(channel_id, Message)`` of every message read."""
    from mcap.exceptions import EndOfFile
    from mcap.records import Channel, Chunk, Footer, Message, Schema
    from mcap.stream_reader import StreamReader, breakup_chunk

    scan = _Scan(size=path.stat().st_size)

    def take(record: Any) -> None:
        if isinstance(record, Message):
            cid, t = record.channel_id, record.log_time
            scan.counts[cid] = scan.counts.get(cid, 0) + 1
            lo, hi = scan.spans.get(cid, (t, t))
            scan.spans[cid] = (min(lo, t), max(hi, t))
            if keep is not None:
                keep.append((cid, record))
        elif isinstance(record, Channel):
            scan.channels.setdefault(record.id, record)
        elif isinstance(record, Schema):
            scan.schemas.setdefault(record.id, record)

    with open(path, "rb") as stream:
        # A record longer than the file is a cut one (the reader meets the end of the file);
        # only a length past the reader's limit (4 GiB) is taken as garbage.
        records = StreamReader(stream, emit_chunks=True).records
        good_end, footer = 0, False
        while True:
            try:
                record = next(records)
            except StopIteration:
                scan.finalised = footer
                break
            except Exception as err:  # noqa: BLE001 - damaged bytes make the parser raise anything
                # a parser that ran into the end of the file: the file ends inside a record
                cut = isinstance(err, EndOfFile) or stream.tell() >= scan.size
                if good_end == 0:
                    scan.readable = False
                    scan.problems.append(
                        "empty file"
                        if scan.size == 0
                        else "truncated header"
                        if cut
                        else _describe(err)
                    )
                elif not cut:
                    scan.damaged = True
                    scan.problems.append(f"stopped at byte {good_end}: {_describe(err)}")
                elif good_end < scan.size:
                    scan.problems.append(f"truncated record at byte {good_end}")
                scan.bytes_ignored += scan.size - good_end  # 0: ends between records
                break
            end = stream.tell()
            if isinstance(record, Chunk):
                try:
                    inner = breakup_chunk(record, validate_crc=True)
                except Exception as err:  # noqa: BLE001 - zstd/lz4/CRC/parse errors alike
                    scan.damaged = True
                    scan.bytes_ignored += end - good_end
                    scan.problems.append(
                        f"chunk at byte {good_end} ({end - good_end} bytes) "
                        f"skipped: {_describe(err)}"
                    )
                    inner = []
                for item in inner:
                    take(item)
            elif isinstance(record, Footer):
                footer = True
            else:
                take(record)  # schemas and channels of the summary too: a skipped chunk's
                # channels are then still known
            good_end = end
    orphans = sum(n for cid, n in scan.counts.items() if cid not in scan.channels)
    if orphans:
        scan.damaged = True
        scan.problems.append(f"{orphans} messages of channels whose definition was lost ignored")
    if not scan.finalised and scan.readable and not scan.problems:
        scan.problems.append("no footer: the recorder did not close the file")
    return scan


class Recording:
    """A recording opened for reading: an MCAP file or a rosbag2 bag directory.

    Opening scans the file (:attr:`scan`; RecordingError if it is not MCAP, or if it is
    unfinalised or damaged and has no readable message at all). A complete file is then read
    through its index in log-time order, streaming; any other from what the scan read (skipped
    chunks, and everything after the first record that does not parse, are left out), sorted by
    log time in memory.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.source = Path(path)
        self.path = mcap_file_of(path)
        try:
            scan = _scan(self.path)
        except OSError as err:
            raise RecordingError(f"{self.path}: cannot be read ({_describe(err)})") from None
        if not scan.readable:
            raise RecordingError(f"{self.path}: not a readable MCAP file ({scan.problems[0]})")
        channels = {cid: ch for cid, ch in scan.channels.items()}
        complete = scan.finalised and not scan.problems and self._summary_agrees(scan)
        messages = sum(n for cid, n in scan.counts.items() if cid in channels)
        spans = [scan.spans[cid] for cid in scan.spans if cid in channels]
        topics = {channels[cid].topic for cid, n in scan.counts.items() if cid in channels and n}
        self.scan = ScanReport(
            path=self.path,
            size_bytes=scan.size,
            finalised=scan.finalised,
            complete=complete,
            damaged=scan.damaged,
            messages=messages,
            topics=len(topics),
            log_start_ns=min((s[0] for s in spans), default=None),
            log_end_ns=max((s[1] for s in spans), default=None),
            bytes_ignored=scan.bytes_ignored,
            problems=tuple(scan.problems),
        )
        if not complete and messages == 0:
            raise RecordingError(f"{self.path}: no readable message ({'; '.join(scan.problems)})")
        self._scan = scan
        self.channels: dict[str, ChannelInfo] = {}
        for cid, channel in sorted(channels.items()):
            schema = scan.schemas.get(channel.schema_id)
            self.channels.setdefault(
                channel.topic,
                ChannelInfo(
                    topic=channel.topic,
                    type_name=schema.name if schema else "",
                    message_encoding=channel.message_encoding,
                    schema_encoding=schema.encoding if schema else "",
                    metadata=dict(channel.metadata),
                    count=int(scan.counts.get(cid, 0)),
                    schema_data=bytes(schema.data) if schema else b"",
                ),
            )

    def _summary_agrees(self, scan: _Scan) -> bool:
        """The summary parses and counts what the scan read (else the scan's data is used)."""
        from mcap.reader import make_reader

        try:
            with open(self.path, "rb") as stream:
                summary = make_reader(stream).get_summary()
        except Exception as err:  # noqa: BLE001 - a damaged summary raises anything
            scan.damaged = True
            scan.problems.append(f"summary unreadable: {_describe(err)}")
            return False
        if (
            summary is None
            or summary.statistics is None
            or dict(summary.statistics.channel_message_counts) != scan.counts
        ):
            scan.damaged = True
            scan.problems.append("summary missing or inconsistent with the data")
            return False
        return True

    def iter_raw(self, topics: Iterable[str] | None = None) -> Iterator[RawMessage]:
        """The messages (all, or of ``topics``) in log-time order, still serialized.

        Raises
        ------
        RecordingError
            If the file cannot be read (it changed since the scan).
        """
        for _, raw, _ in self._iter(topics):
            yield raw

    def iter_decoded(self, topics: Iterable[str] | None = None) -> Iterator[tuple[RawMessage, Any]]:
        """``(raw, decoded)`` pairs in log-time order; ``decoded`` is mcap_ros2's dynamic message
        (attribute access like the generated classes; no ROS needed).

        Raises
        ------
        RecordingError
            If a message cannot be decoded with its schema (or the file cannot be read).
        """
        from mcap_ros2.decoder import DecoderFactory

        factory, decoders = DecoderFactory(), {}
        for schema, raw, encoding in self._iter(topics):
            key = (schema.id if schema else 0, encoding)
            if key not in decoders:
                decoders[key] = factory.decoder_for(encoding, schema)
            decoder = decoders[key]
            if decoder is None:
                raise RecordingError(
                    f"{self.path}: {raw.topic}: no decoder for "
                    f"{encoding!r} messages of schema {raw.type_name!r}"
                )
            try:
                decoded = decoder(raw.data)
            except Exception as err:  # noqa: BLE001 - the CDR decoder's errors on bad data
                raise RecordingError(
                    f"{self.path}: {raw.topic}: message {raw.sequence} cannot "
                    f"be decoded ({_describe(err)})"
                ) from None
            yield raw, decoded

    def _iter(self, topics: Iterable[str] | None) -> Iterator[tuple[Any, RawMessage, str]]:
        wanted = None
        if topics is not None:  # "auv/odometry" also names "/auv/odometry", and the reverse
            names = {"/" + t.lstrip("/") for t in topics}
            wanted = {t for t in self.channels if "/" + t.lstrip("/") in names}
        if self.scan.complete:
            yield from self._iter_indexed(wanted)
            return
        kept: list[tuple[int, Any]] = []
        try:
            _scan(self.path, keep=kept)
        except OSError as err:
            raise RecordingError(f"{self.path}: cannot be read ({_describe(err)})") from None
        channels, schemas = self._scan.channels, self._scan.schemas
        kept = [
            (cid, m)
            for cid, m in kept
            if cid in channels and (wanted is None or channels[cid].topic in wanted)
        ]
        kept.sort(key=lambda item: item[1].log_time)  # stable: file order among equal times
        for cid, message in kept:
            channel = channels[cid]
            yield (
                schemas.get(channel.schema_id),
                self._raw(channel, schemas.get(channel.schema_id), message),
                channel.message_encoding,
            )

    def _iter_indexed(self, wanted: set[str] | None) -> Iterator[tuple[Any, RawMessage, str]]:
        from mcap.reader import make_reader

        try:
            with open(self.path, "rb") as stream:
                reader = make_reader(stream)
                for schema, channel, message in reader.iter_messages(
                    None if wanted is None else sorted(wanted), log_time_order=True
                ):
                    yield schema, self._raw(channel, schema, message), channel.message_encoding
        except (OSError, ValueError, EOFError) as err:
            raise RecordingError(f"{self.path}: not readable ({_describe(err)})") from None
        except Exception as err:  # noqa: BLE001 - mcap/zstd errors of a file changed since
            raise RecordingError(f"{self.path}: not readable ({_describe(err)})") from None

    @staticmethod
    def _raw(channel: Any, schema: Any, message: Any) -> RawMessage:
        return RawMessage(
            topic=channel.topic,
            type_name=schema.name if schema else "",
            log_time_ns=message.log_time,
            publish_time_ns=message.publish_time,
            sequence=message.sequence,
            data=bytes(message.data),
        )


def read_channels(path: str | os.PathLike[str]) -> dict[str, ChannelInfo]:
    """The topics of a recording (file or bag directory) with their types and readable message
    counts, in channel order (RecordingError if nothing is readable)."""
    return Recording(path).channels


def message_counts(path: str | os.PathLike[str]) -> dict[str, int]:
    """Readable messages per topic of a recording (RecordingError if nothing is readable)."""
    return {topic: info.count for topic, info in read_channels(path).items()}


def iter_raw_messages(
    path: str | os.PathLike[str], topics: Iterable[str] | None = None
) -> Iterator[RawMessage]:
    """The recorded messages (all, or of ``topics``) in log-time order, still serialized (see
    :meth:`Recording.iter_raw`)."""
    yield from Recording(path).iter_raw(topics)


def iter_decoded_messages(
    path: str | os.PathLike[str], topics: Iterable[str] | None = None
) -> Iterator[tuple[RawMessage, Any]]:
    """``(raw, decoded)`` pairs in log-time order (see :meth:`Recording.iter_decoded`)."""
    yield from Recording(path).iter_decoded(topics)


# --------------------------------------------------------------------------------------------
# Recovery


def default_recovered_path(path: str | os.PathLike[str]) -> Path:
    """``x.mcap`` -> ``x.recovered.mcap``; a bag directory ``d`` -> bag directory
    ``d_recovered``."""
    path = Path(path)
    if path.is_dir():
        return path.with_name(path.name + "_recovered")
    return path.with_name(path.stem + ".recovered" + (path.suffix or ".mcap"))


def recover(
    source: str | os.PathLike[str],
    output: str | os.PathLike[str],
    *,
    compression: str = "zstd",
    chunk_size: int = DEFAULT_CHUNK_SIZE,
) -> ScanReport:
    """Rewrite whatever of ``source`` (file or bag directory) is readable as a finalised, indexed
    recording at ``output``: a bag directory (with metadata.yaml) unless ``output`` ends in
    ``.mcap``. Schemas, channel metadata, times and sequence numbers are kept; messages are
    written in log-time order. Returns the scan of ``source`` (what was kept).

    Raises
    ------
    RecordingError
        If nothing of ``source`` is readable, ``output`` is ``source`` or cannot be written.
    """
    recording = Recording(source)
    output = Path(output)
    bag = output.suffix != ".mcap"
    if output.resolve() in (Path(source).resolve(), recording.path.resolve()):
        raise RecordingError(f"{output}: the output must not be the input")
    if not bag and output.exists():
        output.unlink()
    with McapWriter(output, compression=compression, chunk_size=chunk_size, bag=bag) as writer:
        for info in recording.channels.values():
            if info.count:
                writer.add_topic(
                    info.topic,
                    info.type_name,
                    info.metadata,
                    definition=info.schema_data,
                    schema_encoding=info.schema_encoding,
                )
        for raw in recording.iter_raw():
            writer.write(
                raw.topic, raw.data, raw.log_time_ns, raw.publish_time_ns, sequence=raw.sequence
            )
    return recording.scan


# --------------------------------------------------------------------------------------------
# A recorded run (the demo graph) as arrays, in the core's frames (NED position, FRD body)

#: Schema names of the message types the report reads.
ODOMETRY_TYPE = "nav_msgs/msg/Odometry"
TRAJECTORY_TYPE = "auv_dock_msgs/msg/ReferenceTrajectory"
STATUS_TYPE = "auv_dock_msgs/msg/PlannerStatus"
NFZ_TYPE = "auv_dock_msgs/msg/NoFlyZoneArray"
WRENCH_TYPE = "geometry_msgs/msg/WrenchStamped"
REPORT_TYPE = "auv_dock_msgs/msg/DockingReport"
POSE_TYPE = "geometry_msgs/msg/PoseWithCovarianceStamped"
CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
_REPORTED_TYPES = frozenset(
    {
        ODOMETRY_TYPE,
        TRAJECTORY_TYPE,
        STATUS_TYPE,
        NFZ_TYPE,
        WRENCH_TYPE,
        REPORT_TYPE,
        POSE_TYPE,
        CLOCK_TYPE,
    }
)


@dataclass(frozen=True)
class RecordedPlan:
    """One ReferenceTrajectory: ``t`` absolute stamps (s), ``states`` rows
    ``[north, east, depth, heading, surge, heave, yaw_rate]``, ``controls`` ``[Tu, Tw, Tr]``."""

    plan_id: int
    method: str
    status: int
    cost: float
    t: NDArray[np.float64]
    states: NDArray[np.float64]
    controls: NDArray[np.float64]


@dataclass
class RecordedRun:
    """What :func:`load_run` extracts from a recording of the demo graph.

    Times are ROS time stamps in seconds (sim time when the graph ran on it). ``flown_states``
    rows are ``[north, east, depth, heading, surge, heave, yaw_rate]`` (NED / FRD, from the
    ground-truth odometry when recorded, else the navigation estimate; surge and heave over
    ground, while a plan's are relative to the water); ``thrust`` rows
    ``[Tu, Tw, Tr]`` in FRD (N, N, N m). ``log_span_s`` covers the decoded topics.
    """

    path: Path
    counts: dict[str, int]
    plans: list[RecordedPlan] = field(default_factory=list)
    statuses: list[dict[str, Any]] = field(default_factory=list)
    flown_topic: str | None = None
    flown_t: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    flown_states: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 7)))
    thrust_t: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    thrust: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    no_fly_zones: list[tuple[NDArray[np.float64], float]] = field(default_factory=list)
    dock_estimates: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    report: dict[str, Any] | None = None
    clock_span_s: tuple[float, float] | None = None
    log_span_s: tuple[float, float] | None = None
    scan: ScanReport | None = None  # what reading the file found (complete or recovered)

    @property
    def messages(self) -> int:
        return sum(self.counts.values())


def _stamp_s(stamp: Any) -> float:
    return float(stamp.sec) + 1e-9 * float(stamp.nanosec)


def _pick_odometry_topic(channels: Mapping[str, str]) -> str | None:
    """Ground truth when recorded (the default topic name), else the navigation estimate."""
    from auv_dock_guidance.nodes import topics

    odometry = [t for t, ty in channels.items() if ty == ODOMETRY_TYPE]
    for preferred in (topics.ODOMETRY_TRUTH, topics.ODOMETRY):
        # the names are relative: "/auv/odometry" in the root namespace, "/v1/auv/odometry" under v1
        named = [t for t in odometry if t == "/" + preferred or t.endswith("/" + preferred)]
        if named:
            return named[0]
    truth = [t for t in odometry if "truth" in t]
    candidates = truth or odometry
    return candidates[0] if candidates else None


def load_run(path: str | os.PathLike[str]) -> RecordedRun:
    """Read a recording of the demo graph into arrays (see :class:`RecordedRun`).

    An unfinalised or damaged file gives what is readable of it (:attr:`RecordedRun.scan`
    says what that is).

    Raises
    ------
    RecordingError
        If nothing of the file is readable, or a message cannot be decoded.
    """
    # The graph's one conversion module (ENU/FLU topics -> NED/FRD); it duck-types, so it reads
    # mcap_ros2's decoded messages too. It imports the *_msgs packages, not rclpy.
    from auv_dock_guidance.nodes import conversions as conv

    path = Path(path)
    recording = Recording(path)
    channels = recording.channels
    types = {topic: info.type_name for topic, info in channels.items()}
    run = RecordedRun(
        path=path, counts={t: info.count for t, info in channels.items()}, scan=recording.scan
    )
    run.flown_topic = _pick_odometry_topic(types)
    flown_t, flown, thrust_t, thrust, docks, clock = [], [], [], [], [], []
    log_first = log_last = None
    # decode only what the report uses (pure Python CDR); the controller's echo of the plan it
    # flies (controller/active_plan) repeats the planner's trajectories
    read = [
        t
        for t, ty in types.items()
        if ty in _REPORTED_TYPES
        and (ty != ODOMETRY_TYPE or t == run.flown_topic)
        and not t.endswith("/controller/active_plan")
    ]
    for raw, msg in recording.iter_decoded(read):
        log_first = raw.log_time_ns if log_first is None else log_first
        log_last = raw.log_time_ns
        kind = raw.type_name
        if kind == ODOMETRY_TYPE and raw.topic == run.flown_topic:
            eta, nu = conv.odometry_to_eta_nu(msg)  # body velocities over ground
            flown_t.append(_stamp_s(msg.header.stamp))
            flown.append([eta[0], eta[1], eta[2], eta[5], nu[0], nu[2], nu[5]])
        elif kind == TRAJECTORY_TYPE and msg.points:
            start, t, x, u = conv.msg_to_trajectory(msg)
            run.plans.append(
                RecordedPlan(
                    plan_id=int(msg.plan_id),
                    method=str(msg.method),
                    status=int(msg.status),
                    cost=float(msg.cost),
                    t=start + t,
                    states=x,
                    controls=u,
                )
            )
        elif kind == STATUS_TYPE:
            run.statuses.append(
                {
                    "plan_id": int(msg.plan_id),
                    "accepted": bool(msg.accepted),
                    "reason": str(msg.reason),
                    "solve_time_s": float(msg.solve_time_s),
                    "fallback_in_use": bool(msg.fallback_in_use),
                }
            )
        elif kind == WRENCH_TYPE:
            thrust_t.append(_stamp_s(msg.header.stamp))
            thrust.append(conv.wrench_to_thrust(msg))
        elif kind == NFZ_TYPE:  # the latest set in force
            run.no_fly_zones = [(z.center, z.radius_m) for z in conv.msg_to_no_fly_zones(msg)]
        elif kind == POSE_TYPE:  # station estimate
            docks.append(conv.msg_to_dock_estimate(msg)[1])
        elif kind == REPORT_TYPE:
            run.report = docking_report_fields(msg)
        elif kind == CLOCK_TYPE:
            clock.append(_stamp_s(msg.clock))
    run.flown_t = np.array(flown_t, dtype=np.float64)
    run.flown_states = np.array(flown, dtype=np.float64).reshape(-1, 7)
    run.thrust_t = np.array(thrust_t, dtype=np.float64)
    run.thrust = np.array(thrust, dtype=np.float64).reshape(-1, 3)
    run.dock_estimates = np.array(docks, dtype=np.float64).reshape(-1, 3)
    if clock:
        run.clock_span_s = (min(clock), max(clock))
    if log_first is not None and log_last is not None:
        run.log_span_s = (1e-9 * log_first, 1e-9 * log_last)
    return run


def docking_report_fields(msg: Any) -> dict[str, Any]:
    """Every field of an ``auv_dock_msgs/DockingReport`` (generated or decoded by mcap_ros2) as
    the JSON contract's dict (degrees in the ``*_deg`` keys): ``docked`` (``success``),
    ``arrived``, ``message``, ``errors``, ``tolerances`` and ``within_tolerances`` of (3-52),
    ``capture{captured, radial_m, approach_deg, mouth_radius_m, approach_tolerance_deg}``,
    ``nfz{min_clearance_m}`` and ``stamp_s``.

    A recording made before a field existed decodes with its own (embedded) schema and lacks it:
    that value is None.
    """
    deg = math.degrees

    def get(name: str, kind: type = float, scale: Any = None) -> Any:
        value = getattr(msg, name, None)
        if value is None:
            return None
        return kind(value) if scale is None else scale(value)

    return {
        "docked": bool(msg.success),
        "arrived": get("arrived", bool),
        "message": get("message", str),
        "errors": {
            "position_m": msg.position_error_m,
            "heading_deg": deg(msg.heading_error_rad),
            "surge_m_s": msg.surge_error_m_s,
            "heave_m_s": msg.heave_error_m_s,
            "yaw_rate_deg_s": deg(msg.yaw_rate_error_rad_s),
        },
        "tolerances": {
            "position_m": msg.position_tolerance_m,
            "heading_deg": deg(msg.heading_tolerance_rad),
            "surge_m_s": msg.surge_tolerance_m_s,
            "heave_m_s": msg.heave_tolerance_m_s,
            "yaw_rate_deg_s": deg(msg.yaw_rate_tolerance_rad_s),
        },
        "within_tolerances": {
            "position_m": bool(msg.position_ok),
            "heading_deg": bool(msg.heading_ok),
            "surge_m_s": bool(msg.surge_ok),
            "heave_m_s": bool(msg.heave_ok),
            "yaw_rate_deg_s": bool(msg.yaw_rate_ok),
        },
        "capture": {
            "captured": get("captured", bool),
            "radial_m": get("capture_radial_m"),
            "approach_deg": get("approach_angle_rad", scale=deg),
            "mouth_radius_m": get("mouth_radius_m"),
            "approach_tolerance_deg": get("approach_tolerance_rad", scale=deg),
        },
        "nfz": {"min_clearance_m": get("nfz_min_clearance_m")},
        "stamp_s": _stamp_s(msg.header.stamp),
    }


def summarise(run: RecordedRun, report: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The report of a recorded run as one JSON-ready dict: ``docked``, ``arrived``, ``errors``,
    ``tolerances``, ``within_tolerances``, ``capture``, ``nfz`` (of
    :func:`docking_report_fields`; None for fields a recording lacks), ``plans{count, accepted,
    rejected}`` (PlannerStatus messages), ``sim_time_s`` (span of /clock, else of the log times),
    ``mcap{path, messages, topics, complete, recovery}`` (``recovery``: the line of
    :meth:`ScanReport.describe` for an unfinalised or damaged file, else null) and ``message``
    (the verdict's own line, or what the verdict rests on).

    ``report``: the verdict to report, as :func:`docking_report_fields` gives it (the demo passes
    the live DockingReport; an empty mapping: no verdict); default the recording's.
    """
    report = run.report if report is None else report
    accepted = sum(1 for s in run.statuses if s["accepted"])
    span = run.clock_span_s or run.log_span_s
    return {
        "docked": bool(report and report["docked"]),
        "arrived": report.get("arrived") if report else None,
        "message": (
            (report.get("message") or "docking report recorded")
            if report
            else "no DockingReport in the recording (mission unfinished)"
        ),
        "errors": _finite(report["errors"]) if report else None,
        "tolerances": _finite(report["tolerances"]) if report else None,
        "within_tolerances": report["within_tolerances"] if report else None,
        "capture": _finite(report["capture"]) if report else None,
        "nfz": _finite(report["nfz"]) if report else None,
        "plans": {
            "count": len(run.statuses),
            "accepted": accepted,
            "rejected": len(run.statuses) - accepted,
            "trajectories": len(run.plans),
        },
        "sim_time_s": None if span is None else span[1] - span[0],
        "mcap": {
            "path": str(run.path),
            "messages": run.messages,
            "topics": dict(run.counts),
            "complete": run.scan is None or run.scan.complete,
            "recovery": None if run.scan is None or run.scan.complete else run.scan.describe(),
        },
    }


def _finite(values: Mapping[str, Any]) -> dict[str, Any]:
    """JSON-ready: non-finite numbers as None (booleans, strings and None as they are)."""
    return {
        k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in values.items()
    }


__all__ = [
    "BAG_METADATA_FILE",
    "COMPRESSIONS",
    "ChannelInfo",
    "McapWriter",
    "MessageDefinitionError",
    "QOS_KEY",
    "RawMessage",
    "RecordedPlan",
    "RecordedRun",
    "Recording",
    "RecordingError",
    "ROSBAG2_VERSION",
    "ScanReport",
    "TYPE_HASH_KEY",
    "bag_metadata",
    "default_recovered_path",
    "definition_file",
    "docking_report_fields",
    "dump_qos_profiles",
    "full_type_name",
    "import_message_type",
    "interface_prefixes",
    "iter_decoded_messages",
    "iter_raw_messages",
    "load_run",
    "mcap_file_of",
    "message_counts",
    "message_definition",
    "parse_qos_profiles",
    "qos_profile",
    "read_channels",
    "recover",
    "split_type_name",
    "summarise",
]
