"""``mcap_replay``: publish a recording's topics with their original timing, so the estimator,
planner and controller can be re-run against recorded data.

Messages go out serialized, exactly the recorded CDR bytes, on publishers of the recorded types
(imported from the installed message packages) with the recorded QoS: transient local (latched:
a late subscriber still gets the last message) for topics every recorded publisher offered so,
best effort where one did, from the channels' ``offered_qos_profiles`` (the old
``reliability``/``durability`` keys for older files). The input may be unfinalised, truncated
or damaged (a recorder killed mid-run): what is readable of it is replayed, with one warning.

Start. Playback starts when the recording's subscribers are there: after ``start_delay_s``
(discovery), once each topic of ``wait_for_topics`` has a matched subscription and, with
``wait_for_graph``, every replayed topic (``/clock`` included) has matched every subscription the
graph lists for it, and the graph (its nodes, our matches) has not changed for
``match_settle_s`` (discovery may still be under way, the subscriber's side of a match
completes separately, and a best-effort subscriber drops what comes before);
after ``wait_timeout_s`` it starts anyway, with a one-line warning naming the topics still
unmatched. Message k is then published ``(log_time_k - log_time_0) / rate`` after
the start, on the steady clock. With ``publish_clock``, ``/clock`` (``rosgraph_msgs/Clock``)
carries the recording's log time: before each message whose log time is ahead of the last one
published, and every ``clock_period_s`` of recording time in between, so nodes on sim time follow
the recording; a recorded ``/clock`` topic is then not replayed (the generated one replaces it).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator, Sequence
from typing import Any

import rclpy
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterUninitializedException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from rosgraph_msgs.msg import Clock as ClockMsg

from auv_dock_guidance.nodes import topics
from auv_dock_guidance.nodes.entry import EXIT_BAD_INPUT, init_rclpy, shut_down, startup_errors

from ..recording import (
    ChannelInfo,
    RawMessage,
    Recording,
    RecordingError,
    import_message_type,
)

NODE_NAME = "mcap_replay"
_MIN_WAIT_NS = 100_000  # shortest timer period between two publications (0.1 ms)
_WAIT_POLL_S = 0.05  # period of the check for matched subscribers before the start (s)


def recorded_qos(info: ChannelInfo, depth: int = 100) -> QoSProfile:
    """Publisher QoS of a recorded channel: reliability and durability as its recorded
    publishers offered them (:attr:`ChannelInfo.latched`, :attr:`ChannelInfo.best_effort`);
    history keep-last of the recorded depth when the graph reported one, else ``depth`` for
    streams and 1 for latched topics (a late subscriber gets the last message, as from the
    original latched publishers; the graph reports no depth, and rosbag2's 10 would hand it ten
    old plans or station estimates)."""
    depths = [
        int(p.get("depth", 0)) for p in info.offered_qos_profiles if p.get("history") == "keep_last"
    ]
    recorded_depth = max(depths, default=0)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=recorded_depth or (1 if info.latched else depth),
        reliability=ReliabilityPolicy.BEST_EFFORT
        if info.best_effort
        else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if info.latched else DurabilityPolicy.VOLATILE,
    )


class McapReplayNode(Node):
    """Replays one MCAP recording.

    Parameters (ROS)
    ----------------
    input : str
        MCAP file or bag directory to replay (unfinalised or damaged: what is readable of it;
        RecordingError at construction when nothing is).
    rate : float
        Playback speed factor (2.0 = twice as fast as recorded).
    topics : str[]
        Topics to replay; unset or empty: all.
    publish_clock : bool
        Publish ``/clock`` from the recording's log times (see the module doc).
    clock_period_s : float
        Longest gap of recording time between two ``/clock`` messages (s).
    start_paused : bool
        Wait for :meth:`start` instead of starting by itself (see the module doc).
    start_delay_s : float
        Shortest wall time from construction to the start (discovery of the graph).
    wait_for_topics : str[]
        Topics whose publisher must have a matched subscription before the start.
    wait_for_graph : bool
        Also wait until every replayed topic has matched each subscription the graph lists.
    match_settle_s : float
        Wall time the graph must stay unchanged (its nodes, our matches) before the start:
        discovery may still be bringing in nodes, a match completes on the subscriber's side
        apart from ours, and a best-effort subscriber (the estimator's sensor inputs) drops what
        a publisher sends before it matched that publisher.
    wait_timeout_s : float
        Longest wall time from construction to the start (then a warning names what is
        unmatched).
    queue_depth : int
        History depth of the publishers of recorded streams (see :func:`recorded_qos`).

    In-process use: construct, add to an executor and spin until :attr:`done` completes (or
    :attr:`finished`); with ``start_paused``, call :meth:`start` yourself (e.g. once
    :meth:`unmatched` is empty). :meth:`step` publishes whatever is due and is what the timer
    calls. ``**kwargs`` go to :class:`rclpy.node.Node`.
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        path = self.declare_parameter(
            "input", "", ParameterDescriptor(description="MCAP file or bag directory to replay")
        ).value
        self._rate = self.declare_parameter(
            "rate",
            1.0,
            ParameterDescriptor(
                description="playback speed factor",
                floating_point_range=[FloatingPointRange(from_value=1e-3, to_value=1e4)],
            ),
        ).value
        self.declare_parameter(
            "topics",
            Parameter.Type.STRING_ARRAY,
            ParameterDescriptor(description="topics to replay; unset/empty: all"),
        )
        self._publish_clock = self.declare_parameter(
            "publish_clock",
            True,
            ParameterDescriptor(description="publish /clock from the recording's log times"),
        ).value
        clock_period = self.declare_parameter(
            "clock_period_s",
            0.1,
            ParameterDescriptor(
                description="longest recording-time gap between two /clock messages (s)",
                floating_point_range=[FloatingPointRange(from_value=1e-3, to_value=60.0)],
            ),
        ).value
        start_paused = self.declare_parameter(
            "start_paused",
            False,
            ParameterDescriptor(description="wait for start() instead of starting by itself"),
        ).value
        self._start_delay_s = self.declare_parameter(
            "start_delay_s",
            1.0,
            ParameterDescriptor(
                description="shortest wall time before the start, for discovery (s)",
                floating_point_range=[FloatingPointRange(from_value=0.0, to_value=600.0)],
            ),
        ).value
        self.declare_parameter(
            "wait_for_topics",
            Parameter.Type.STRING_ARRAY,
            ParameterDescriptor(
                description="topics whose subscribers must be matched before the start"
            ),
        )
        self._wait_for_graph = self.declare_parameter(
            "wait_for_graph",
            True,
            ParameterDescriptor(
                description="wait until every replayed topic matched the graph's subscriptions"
            ),
        ).value
        self._wait_timeout_s = self.declare_parameter(
            "wait_timeout_s",
            10.0,
            ParameterDescriptor(
                description="longest wall time before the start (s)",
                floating_point_range=[FloatingPointRange(from_value=0.0, to_value=3600.0)],
            ),
        ).value
        self._match_settle_s = self.declare_parameter(
            "match_settle_s",
            0.5,
            ParameterDescriptor(
                description="wait this long after the last match before the start (s)",
                floating_point_range=[FloatingPointRange(from_value=0.0, to_value=60.0)],
            ),
        ).value
        depth = self.declare_parameter(
            "queue_depth",
            100,
            ParameterDescriptor(
                description="history depth of the publishers of recorded streams",
                integer_range=[IntegerRange(from_value=1, to_value=100000, step=1)],
            ),
        ).value
        wanted = [_absolute(t) for t in self._string_array("topics")]

        recording = Recording(path)  # RecordingError when nothing is readable
        if not recording.scan.complete:
            self.get_logger().warning(f"replaying what is readable: {recording.scan.describe()}")
        channels = recording.channels
        selected = [c for c in channels.values() if not wanted or c.topic in wanted]
        missing = sorted(set(wanted) - set(channels))
        if missing:
            self.get_logger().warning(f"not in {path}: {', '.join(missing)}")
        if self._publish_clock:
            selected = [c for c in selected if c.topic != topics.CLOCK]
        for channel in selected:
            if channel.message_encoding != "cdr":
                raise RecordingError(
                    f"{path}: {channel.topic} is {channel.message_encoding!r}, not cdr"
                )
        self._publishers_by_topic: dict[str, Publisher] = {
            c.topic: self.create_publisher(
                import_message_type(c.type_name), c.topic, recorded_qos(c, depth)
            )
            for c in selected
        }
        self._clock_publisher = (
            self.create_publisher(ClockMsg, topics.CLOCK, 10) if self._publish_clock else None
        )
        self._clock_period_ns = int(clock_period * 1e9)
        self._wait_for = [_absolute(t) for t in self._string_array("wait_for_topics")]
        unknown = sorted(set(self._wait_for) - set(self._all_publishers()))
        if unknown:
            self.get_logger().warning(
                f"wait_for_topics not replayed (ignored): {', '.join(unknown)}"
            )
        self._total = sum(c.count for c in selected)
        self._messages: Iterator[RawMessage] = recording.iter_raw(list(self._publishers_by_topic))
        self._next: RawMessage | None = None
        self._published: dict[str, int] = dict.fromkeys(self._publishers_by_topic, 0)
        self._first_log_ns: int | None = None
        self._start_ns: int | None = None
        self._last_clock_ns: int | None = None
        self.done = Future()
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._created_ns = time.monotonic_ns()
        self._matched_since_ns: int | None = None
        self._graph_seen: tuple[Any, ...] = ()
        self._timer = self.create_timer(1.0, self._on_timer, clock=self._steady, autostart=False)
        self._wait_timer = self.create_timer(
            _WAIT_POLL_S, self._poll_start, clock=self._steady, autostart=not start_paused
        )
        self.get_logger().info(
            f"replaying {self._total} messages on {len(selected)} topics of "
            f"{path} at x{self._rate:g}"
        )

    # -- public API -------------------------------------------------------------------------

    @property
    def publishers_by_topic(self) -> dict[str, Publisher]:
        """The replay's publishers (e.g. to wait for their subscribers before :meth:`start`)."""
        return dict(self._publishers_by_topic)

    @property
    def published(self) -> dict[str, int]:
        """Messages published per topic so far."""
        return dict(self._published)

    @property
    def total(self) -> int:
        """Messages this replay publishes in all."""
        return self._total

    @property
    def finished(self) -> bool:
        """Every selected message has been published."""
        return self.done.done()

    def unmatched(self) -> dict[str, tuple[int, int]]:
        """Replayed topics still waiting for subscribers (see the module doc), each with
        ``(matched, wanted)`` subscription counts."""
        waiting = {}
        for topic, publisher in self._all_publishers().items():
            wanted = 1 if topic in self._wait_for else 0
            if self._wait_for_graph:
                wanted = max(wanted, len(self.get_subscriptions_info_by_topic(topic)))
            matched = publisher.get_subscription_count()
            if matched < wanted:
                waiting[topic] = (matched, wanted)
        return waiting

    def start(self) -> None:
        """Start playback now (no-op when already started)."""
        self._wait_timer.cancel()
        if self._start_ns is None:
            self.step()

    def step(self) -> int:
        """Publish every message due by now and schedule the next call; returns how many were
        published. The first call starts playback (time zero of the recording is now)."""
        if self._start_ns is None:
            self._start_ns = time.monotonic_ns()
        count = 0
        now = time.monotonic_ns()
        while not self.done.done():
            message = self._peek()
            if message is None:
                self._timer.cancel()
                self.done.set_result(sum(self._published.values()))
                self.get_logger().info(f"replay finished: {self.done.result()} messages")
                break
            due = self._due_ns(message.log_time_ns)
            clock_due = self._clock_tick_due(message.log_time_ns)
            if clock_due is not None and self._due_ns(clock_due) <= now:
                self._publish_clock_at(clock_due)
                continue
            if due > now:
                wait = min(due, self._due_ns(clock_due) if clock_due is not None else due) - now
                self._timer.timer_period_ns = max(wait, _MIN_WAIT_NS)
                self._timer.reset()
                break
            if self._clock_publisher is not None and (
                self._last_clock_ns is None or message.log_time_ns > self._last_clock_ns
            ):
                self._publish_clock_at(message.log_time_ns)
            self._publishers_by_topic[message.topic].publish(message.data)
            self._published[message.topic] += 1
            self._next = None
            count += 1
        return count

    def destroy_node(self) -> None:
        """Close the recording, then destroy the node."""
        self._timer.cancel()
        self._wait_timer.cancel()
        close = getattr(self._messages, "close", None)
        if close is not None:
            close()
        super().destroy_node()

    # -- internals --------------------------------------------------------------------------

    def _on_timer(self) -> None:
        self.step()

    def _poll_start(self) -> None:
        elapsed_s = 1e-9 * (time.monotonic_ns() - self._created_ns)
        if elapsed_s < self._start_delay_s:
            return
        waiting = self.unmatched()
        now_ns = time.monotonic_ns()
        # the graph as discovered so far: a new node (or a new match) restarts the settle time
        graph = (
            tuple(sorted(self.get_node_names_and_namespaces())),
            tuple(p.get_subscription_count() for p in self._all_publishers().values()),
        )
        if waiting or graph != self._graph_seen:
            self._matched_since_ns = None if waiting else now_ns
            self._graph_seen = graph
        elif self._matched_since_ns is None:
            self._matched_since_ns = now_ns
        settled = (
            self._matched_since_ns is not None
            and 1e-9 * (now_ns - self._matched_since_ns) >= self._match_settle_s
        )
        if not settled and elapsed_s < self._wait_timeout_s:
            return
        if waiting:
            self.get_logger().warning(
                f"starting after {elapsed_s:.1f} s without every subscriber matched: "
                + ", ".join(f"{t} ({m} of {w})" for t, (m, w) in sorted(waiting.items()))
            )
        else:
            self.get_logger().info(
                f"starting after {elapsed_s:.1f} s: {sum(graph[1])} subscriptions matched on "
                f"{len(graph[1])} topics, {len(graph[0])} nodes in the graph"
            )
        self.start()

    def _all_publishers(self) -> dict[str, Publisher]:
        publishers = dict(self._publishers_by_topic)
        if self._clock_publisher is not None:
            publishers[topics.CLOCK] = self._clock_publisher
        return publishers

    def _string_array(self, name: str) -> list[str]:
        try:
            return [t for t in self.get_parameter(name).value if t]
        except ParameterUninitializedException:
            return []

    def _peek(self) -> RawMessage | None:
        if self._next is None:
            self._next = next(self._messages, None)
            if self._next is not None and self._first_log_ns is None:
                self._first_log_ns = self._next.log_time_ns
        return self._next

    def _due_ns(self, log_time_ns: int) -> int:
        assert self._start_ns is not None and self._first_log_ns is not None
        return self._start_ns + int((log_time_ns - self._first_log_ns) / self._rate)

    def _clock_tick_due(self, next_log_ns: int) -> int | None:
        """Log time of the next periodic /clock tick before ``next_log_ns``, if any."""
        if self._clock_publisher is None or self._last_clock_ns is None:
            return None
        tick = self._last_clock_ns + self._clock_period_ns
        return tick if tick < next_log_ns else None

    def _publish_clock_at(self, log_time_ns: int) -> None:
        assert self._clock_publisher is not None
        msg = ClockMsg()
        msg.clock.sec, msg.clock.nanosec = divmod(log_time_ns, 1_000_000_000)
        self._clock_publisher.publish(msg)
        self._last_clock_ns = log_time_ns


def _absolute(topic: str) -> str:
    return topic if topic.startswith("/") else f"/{topic}"


def run_replay(
    args: Sequence[str] | None = None,
    parameter_overrides: Sequence[Parameter] = (),
    prog: str = NODE_NAME,
) -> int:
    """Run one replay in this process until it is done: ``rclpy.init(args=args)`` (with the
    SIGINT/SIGTERM handlers), a :class:`McapReplayNode` with ``parameter_overrides``, spin until
    :attr:`McapReplayNode.done`. Returns 0 when done or interrupted, 2 on a recording of which
    nothing is readable or bad parameters (one-line message on stderr, prefixed ``prog``)."""
    node = None
    try:
        with startup_errors(prog, extra=(RecordingError,)):
            init_rclpy(args, signal_handler_options=SignalHandlerOptions.ALL)
            node = McapReplayNode(parameter_overrides=list(parameter_overrides))
        rclpy.spin_until_future_complete(node, node.done)
    except SystemExit as stop:  # startup_errors printed the one line
        if stop.code == EXIT_BAD_INPUT:
            return EXIT_BAD_INPUT
        raise
    except RecordingError as err:
        print(f"{prog}: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        shut_down(node)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Console script: ``mcap_replay --ros-args -p input:=run.mcap [-p rate:=2.0]`` (or
    ``--params-file config/nodes/mcap_replay.yaml``); see :func:`run_replay`."""
    return run_replay(list(sys.argv if argv is None else argv))


if __name__ == "__main__":
    sys.exit(main())
