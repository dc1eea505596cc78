"""``mcap_recorder``: record topics of the auv-dock graph to MCAP (profile ros2, ros2msg schemas,
cdr messages, chunked and indexed), as one file or as a rosbag2 bag directory (``format: bag``:
``<output>/<name>_0.mcap`` + ``metadata.yaml``); see :mod:`auv_dock_sim.recording`.

Topics are subscribed as their publishers appear on the graph (checked at start and every
``discovery_period_s``), with raw (serialized) subscriptions whose QoS matches the publishers:
reliable unless a publisher is best effort, transient local when every publisher is (so latched
data such as the no-fly zones is recorded even when the recorder starts late). Each channel
carries rosbag2's metadata: ``offered_qos_profiles`` (every publisher's QoS as the graph reports
it) and ``topic_type_hash`` (the publishers' common RIHS01 type hash, empty if they differ).

Time stamps (one rule, documented in :mod:`auv_dock_sim.recording`): log time is when the message
arrived, on the node's clock; publish time is never after it. On sim time (``use_sim_time``) both
are the node's clock at the callback: the DDS source timestamp is wall-clock time, not on the log
clock. On wall-clock time the console script (``source_timestamps=True``: rmw message info, which
rclpy's SingleThreadedExecutor passes) records what rosbag2 Jazzy does, the rmw
``received_timestamp`` as log time and ``source_timestamp`` as publish time; a node built without
it (the default: rclpy 7.1's EventsExecutor fails on callbacks that take message info) uses the
node's clock at the callback for both.

Bounded loss: the chunk in progress is flushed to the OS every ``flush_period_s`` of wall time
(steady clock), at once after every message of a latched (transient local) topic, and when it
reaches ``chunk_size``; with ``fsync`` a background thread then fsyncs the file (about 4 ms per
call on this machine, off the executor thread), so a SIGKILL or a power cut loses at most about
``flush_period_s`` of data and never a latched message that was written. Such a file lacks its
footer; ``auv-dock report``/``replay`` read it by scanning and ``auv-dock recover`` finalises a
copy. The file is finalised by :meth:`McapRecorderNode.close`, by ``destroy_node()``, at
interpreter exit, and in :func:`main` on SIGINT and SIGTERM.
"""

from __future__ import annotations

import signal
import sys
import threading
import weakref
from collections.abc import Sequence
from typing import Any

import rclpy
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
)
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterUninitializedException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import Subscription
from rclpy.topic_endpoint_info import TopicEndpointInfo

from auv_dock_guidance.nodes.entry import (
    EXIT_BAD_INPUT,
    SIGNAL_POLL_S,
    init_rclpy,
    shut_down,
    startup_errors,
)

from ..recording import (
    COMPRESSIONS,
    DEFAULT_CHUNK_SIZE,
    QOS_KEY,
    TYPE_HASH_KEY,
    McapWriter,
    RecordingError,
    dump_qos_profiles,
    import_message_type,
    qos_profile,
)

NODE_NAME = "mcap_recorder"
#: Topics never recorded unless listed in ``topics`` (every node publishes them).
EXCLUDED_BY_DEFAULT = frozenset({"/rosout", "/parameter_events"})
_DRAIN_IDLE_S = 0.2  # after a stop request: quiet time that ends the drain (s)


def _is_hidden(topic: str) -> bool:
    return any(part.startswith("_") for part in topic.split("/"))


def matched_qos(publishers: Sequence[TopicEndpointInfo], depth: int) -> QoSProfile:
    """Subscription QoS compatible with every publisher in ``publishers`` (rosbag2's rule):
    reliable unless one is best effort; transient local only when all are."""
    profiles = [info.qos_profile for info in publishers]
    reliable = all(p.reliability == ReliabilityPolicy.RELIABLE for p in profiles)
    latched = bool(profiles) and all(
        p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in profiles
    )
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def offered_qos(publishers: Sequence[TopicEndpointInfo]) -> str:
    """The ``offered_qos_profiles`` channel metadata of a topic: each publisher's QoS as the
    graph reports it (rosbag2 Jazzy's ``offered_qos_profiles_for_topic``), in its YAML form."""

    def policy(value: Any) -> str:
        return value.name.lower()  # rclpy's enum names are rmw's policy names, upper case

    return dump_qos_profiles(
        [
            qos_profile(
                history=policy(p.history),
                depth=p.depth,
                reliability=policy(p.reliability),
                durability=policy(p.durability),
                deadline_ns=p.deadline.nanoseconds,
                lifespan_ns=p.lifespan.nanoseconds,
                liveliness=policy(p.liveliness),
                liveliness_lease_duration_ns=p.liveliness_lease_duration.nanoseconds,
                avoid_ros_namespace_conventions=p.avoid_ros_namespace_conventions,
            )
            for p in (info.qos_profile for info in publishers)
        ]
    )


def type_description_hash(publishers: Sequence[TopicEndpointInfo]) -> str:
    """The publishers' common type hash (``RIHS01_<hex>``), ``""`` when none has one or two
    differ (rosbag2 Jazzy's ``type_description_hash_for_topic``)."""
    hashes = {str(info.topic_type_hash) for info in publishers if info.topic_type_hash.version > 0}
    return hashes.pop() if len(hashes) == 1 else ""


class McapRecorderNode(Node):
    """Records topics to one MCAP file.

    Parameters (ROS)
    ----------------
    output : str
        MCAP file to write (replaced; its directory is created), or with ``format: bag`` the bag
        directory (created; must not exist or be empty).
    format : str
        ``mcap`` (one file) or ``bag`` (a rosbag2 bag directory with metadata.yaml).
    topics : str[]
        Topics to record; unset or empty: every topic published on the graph (the topics of
        ``auv_dock_guidance.nodes.topics`` and any other), except ``/rosout``,
        ``/parameter_events`` and hidden topics.
    chunk_size : int
        Uncompressed MCAP chunk size in bytes.
    compression : str
        ``zstd``, ``lz4`` or ``none``.
    discovery_period_s : float
        Period of the graph check for new topics (s).
    queue_depth : int
        History depth of each subscription (messages buffered while the executor is busy).
    flush_period_s : float
        Wall time between two flushes of the chunk in progress to disk (s); 0: only full chunks
        and latched messages are flushed.
    fsync : bool
        fsync the file after each flush (background thread): survives a power cut, not only a
        SIGKILL.

    ``source_timestamps`` (keyword, not a ROS parameter): take the rmw message info (receive and
    source timestamps) on wall-clock time; needs an executor that passes it (see the module doc).
    ``**kwargs`` go to :class:`rclpy.node.Node` (``context=``, ``parameter_overrides=``, ...).
    """

    def __init__(self, *, source_timestamps: bool = False, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        output = self.declare_parameter(
            "output",
            "run.mcap",
            ParameterDescriptor(
                description="MCAP file (format mcap) or bag directory (format bag) to write"
            ),
        ).value
        file_format = self.declare_parameter(
            "format",
            "mcap",
            ParameterDescriptor(description="mcap: one MCAP file; bag: a rosbag2 bag directory"),
        ).value
        self.declare_parameter(
            "topics",
            Parameter.Type.STRING_ARRAY,
            ParameterDescriptor(description="topics to record; unset/empty: every published topic"),
        )
        chunk_size = self.declare_parameter(
            "chunk_size",
            DEFAULT_CHUNK_SIZE,
            ParameterDescriptor(
                description="uncompressed MCAP chunk size (bytes)",
                integer_range=[IntegerRange(from_value=1024, to_value=1 << 30, step=1)],
            ),
        ).value
        compression = self.declare_parameter(
            "compression",
            "zstd",
            ParameterDescriptor(description=f"chunk compression, one of {', '.join(COMPRESSIONS)}"),
        ).value
        period = self.declare_parameter(
            "discovery_period_s",
            0.5,
            ParameterDescriptor(
                description="period of the graph check for new topics (s)",
                floating_point_range=[FloatingPointRange(from_value=0.01, to_value=60.0)],
            ),
        ).value
        self._depth = self.declare_parameter(
            "queue_depth",
            1000,
            ParameterDescriptor(
                description="history depth of each subscription (messages)",
                integer_range=[IntegerRange(from_value=1, to_value=100000, step=1)],
            ),
        ).value
        flush_period = self.declare_parameter(
            "flush_period_s",
            1.0,
            ParameterDescriptor(
                description="wall time between flushes of the chunk in progress (s); 0: none",
                floating_point_range=[FloatingPointRange(from_value=0.0, to_value=3600.0)],
            ),
        ).value
        fsync = self.declare_parameter(
            "fsync",
            True,
            ParameterDescriptor(description="fsync the file after each flush (background thread)"),
        ).value
        try:
            wanted = [
                t if t.startswith("/") else f"/{t}" for t in self.get_parameter("topics").value if t
            ]
        except ParameterUninitializedException:
            wanted = []
        self._wanted = frozenset(wanted) or None
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression must be one of {COMPRESSIONS}, got {compression!r}")
        if file_format not in ("mcap", "bag"):
            raise ValueError(f"format must be mcap or bag, got {file_format!r}")
        self._sim_time = bool(self.get_parameter("use_sim_time").value)
        self._source_timestamps = source_timestamps and not self._sim_time

        self._writer = McapWriter(
            output,
            chunk_size=chunk_size,
            compression=compression,
            bag=file_format == "bag",
            fsync=bool(fsync),
        )
        # Safety net: an in-process user who forgets close() still gets a finalised file.
        self._finalizer = weakref.finalize(self, self._writer.close)
        self._subscriptions_by_topic: dict[str, Subscription] = {}
        self._skipped: set[str] = set()  # topics whose type cannot be recorded (logged once)
        self._dropped_after_close = 0
        self._timer = self.create_timer(period, self.refresh)
        self._flush_timer = (
            self.create_timer(
                flush_period, self._writer.flush, clock=Clock(clock_type=ClockType.STEADY_TIME)
            )
            if flush_period > 0.0
            else None
        )
        self.refresh()
        self.get_logger().info(
            f"recording {'every published topic' if self._wanted is None else sorted(wanted)} "
            f"to {self._writer.bag_dir or self._writer.path}"
        )

    # -- public API -------------------------------------------------------------------------

    @property
    def output(self) -> str:
        """Path of the MCAP file (inside the bag directory with ``format: bag``)."""
        return str(self._writer.path)

    def flush(self) -> None:
        """Put what was recorded so far on disk now (the flush timer does it periodically)."""
        self._writer.flush()

    @property
    def counts(self) -> dict[str, int]:
        """Messages written per topic so far."""
        return self._writer.counts

    @property
    def recorded_topics(self) -> dict[str, str]:
        """Topics subscribed so far, with their ``pkg/msg/Type``."""
        return {t: self._writer.topic_type(t) or "" for t in self._subscriptions_by_topic}

    @property
    def closed(self) -> bool:
        return self._writer.closed

    @property
    def dropped_after_close(self) -> int:
        """Messages that arrived after :meth:`close` (not written)."""
        return self._dropped_after_close

    def refresh(self) -> None:
        """Subscribe to topics that gained publishers since the last check."""
        if self._writer.closed:
            return
        for topic, types in self.get_topic_names_and_types():
            if (
                topic in self._subscriptions_by_topic
                or topic in self._skipped
                or not self._wants(topic)
            ):
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            if len(types) != 1:
                self.get_logger().error(f"not recording {topic}: several types {types}")
                continue
            self._subscribe(topic, types[0], publishers)

    def stop_discovery(self) -> None:
        """Subscribe to no further topics (those subscribed keep recording until close())."""
        self._timer.cancel()

    def close(self) -> None:
        """Stop recording and finalise the file (idempotent)."""
        if self._writer.closed:
            return
        self._timer.cancel()
        if self._flush_timer is not None:
            self._flush_timer.cancel()
        self._writer.close()
        total = sum(self._writer.counts.values())
        syncs, total_s, max_s = self._writer.fsync_stats
        fsyncs = (
            f"; {syncs} background fsyncs, mean {1e3 * total_s / syncs:.1f} ms, max "
            f"{1e3 * max_s:.1f} ms"
            if syncs
            else ""
        )
        self.get_logger().info(
            f"wrote {total} messages on {len(self._writer.counts)} topics "
            f"to {self._writer.bag_dir or self._writer.path}{fsyncs}"
        )

    def destroy_node(self) -> None:
        """Finalise the file, then destroy the node."""
        self.close()
        super().destroy_node()

    # -- internals --------------------------------------------------------------------------

    def _wants(self, topic: str) -> bool:
        if self._wanted is not None:
            return topic in self._wanted
        return topic not in EXCLUDED_BY_DEFAULT and not _is_hidden(topic)

    def _subscribe(
        self, topic: str, type_name: str, publishers: Sequence[TopicEndpointInfo]
    ) -> None:
        qos = matched_qos(publishers, self._depth)
        latched = qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
        try:
            msg_type = import_message_type(type_name)
            self._writer.add_topic(
                topic,
                type_name,
                {
                    QOS_KEY: offered_qos(publishers),
                    TYPE_HASH_KEY: type_description_hash(publishers),
                },
                flush_on_write=latched,
            )
        except (RecordingError, ValueError) as err:
            self.get_logger().error(f"not recording {topic}: {err}")
            self._skipped.add(topic)
            return

        callback: Any
        if self._source_timestamps:

            def callback(data: bytes, info: dict[str, Any]) -> None:
                received = info.get("received_timestamp") or self.get_clock().now().nanoseconds
                self._write(topic, data, received, info.get("source_timestamp") or received)
        else:

            def callback(data: bytes) -> None:
                now = self.get_clock().now().nanoseconds
                self._write(topic, data, now, now)

        self._subscriptions_by_topic[topic] = self.create_subscription(
            msg_type, topic, callback, qos, raw=True
        )
        self.get_logger().info(
            f"recording {topic} [{type_name}] ({qos.reliability.name.lower()}, "
            f"{qos.durability.name.lower()})"
        )

    def _write(self, topic: str, data: bytes, log_ns: int, publish_ns: int) -> None:
        try:
            self._writer.write(topic, data, log_ns, publish_ns)  # publish clamped to <= log
        except RecordingError:  # arrived after close()
            self._dropped_after_close += 1


def _drain(executor: SingleThreadedExecutor, node: McapRecorderNode, idle_s: float) -> None:
    """Run the callbacks of messages that already arrived: spin until one ``idle_s`` wait
    writes nothing."""
    node.stop_discovery()
    while True:
        before = sum(node.counts.values())
        executor.spin_once(timeout_sec=idle_s)
        if sum(node.counts.values()) == before:
            return


def main(argv: Sequence[str] | None = None) -> int:
    """Console script: ``mcap_recorder --ros-args -p output:=run.mcap`` (or ``--params-file
    config/nodes/mcap_recorder.yaml``). Records until SIGINT or SIGTERM; then writes the
    messages that had already arrived, finalises the file and exits 0 (2 on bad parameters or
    an output that cannot be written). After SIGKILL the file holds what was flushed (see the
    module doc)."""
    args = list(sys.argv if argv is None else argv)
    # Own handlers instead of rclpy's: rclpy's would shut the context down at once, losing the
    # messages still queued in the subscriptions. Ours only ask the loop below to stop.
    try:
        with startup_errors(NODE_NAME, extra=(RecordingError, OSError, ValueError)):
            init_rclpy(args, signal_handler_options=SignalHandlerOptions.NO)
    except SystemExit as exc:
        return int(exc.code or 0)
    stop = threading.Event()
    previous = {
        signum: signal.signal(signum, lambda *_: stop.set())
        for signum in (signal.SIGINT, signal.SIGTERM)
    }
    executor = SingleThreadedExecutor()
    node = None
    try:
        with startup_errors(NODE_NAME, extra=(RecordingError, OSError, ValueError)):
            # SingleThreadedExecutor: the message info (receive and source times) is available
            node = McapRecorderNode(source_timestamps=True)
        executor.add_node(node)
        while not stop.is_set() and rclpy.ok():
            executor.spin_once(timeout_sec=SIGNAL_POLL_S)
        if rclpy.ok():
            _drain(executor, node, idle_s=_DRAIN_IDLE_S)
    except SystemExit as exc:  # startup_errors printed the one line
        return int(exc.code or 0)
    except (OSError, RecordingError) as err:
        print(f"{NODE_NAME}: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ExternalShutdownException:
        pass
    finally:
        shut_down(node, executor)  # destroy_node finalises the file
        for signum, handler in previous.items():
            signal.signal(signum, handler)
    return 0


if __name__ == "__main__":
    sys.exit(main())
