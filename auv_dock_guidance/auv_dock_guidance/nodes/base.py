"""The base of the auv-dock nodes: a managed (lifecycle) node whose callbacks cannot die, with
counters and ``/diagnostics``.

* **Lifecycle** (REP-2002 managed nodes, :class:`rclpy.lifecycle.LifecycleNode`): the
  constructor declares and validates the parameters (a bad one fails at once, before any
  transition); ``configure`` builds what is expensive (solvers) and the topic endpoints;
  ``activate`` starts publishing; ``deactivate`` stops it (the controller holds its safe
  command instead); ``cleanup`` releases the endpoints. The ``autostart`` parameter (default
  true) configures and activates the node at construction, so the console scripts run as they
  always did; with ``autostart:=false`` a manager drives ``~/change_state``.
* **Guarded callbacks** (:meth:`ManagedNode.guarded`): every subscription and timer callback
  runs inside one wrapper. A ``ValueError`` (an invalid message: the conversions and
  validators at the message edge raise it) is a *rejection*; any other exception is an
  *error*. Both are counted per source, logged at most once per ``log_period_s`` per source and
  kind (with the number suppressed since), and the node keeps its last safe behaviour.
* **Diagnostics**: ``diagnostic_msgs/DiagnosticArray`` on ``/diagnostics`` every
  ``diagnostics_period_s`` of *wall* time (steady clock: the node reports even when a sim clock
  stops), one status per node with its lifecycle state, the counters and the node's own values
  (:meth:`ManagedNode.diagnostic_values`).
"""

from __future__ import annotations

import re
import threading
import time
import traceback
from collections import Counter
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, TypeVar

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.lifecycle import (
    LifecycleNode,
    LifecyclePublisher,
    LifecycleState,
    TransitionCallbackReturn,
)
from rclpy.publisher import Publisher
from rclpy.subscription import Subscription
from rclpy.timer import Timer

from . import topics
from .observability import diagnostic_array, diagnostic_status

__all__ = ["CallbackHealth", "ManagedNode", "NodeStartupError", "StampOrder"]

F = TypeVar("F", bound=Callable[..., Any])

#: diagnostic_msgs/DiagnosticStatus levels as ints (the message stores them as a byte)
OK, WARN, ERROR = (
    int.from_bytes(v, "little")
    for v in (DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR)
)
_NUMBER = re.compile(r"[-+]?\d[\d.eE+-]*")


class NodeStartupError(RuntimeError):
    """A node could not be configured or activated (the message says why)."""


@dataclass
class CallbackHealth:
    """What the guarded callbacks saw: messages handled, rejected and failed, per source."""

    handled: Counter[str] = field(default_factory=Counter)
    rejected: Counter[str] = field(default_factory=Counter)
    errors: Counter[str] = field(default_factory=Counter)
    inactive: Counter[str] = field(default_factory=Counter)
    last_rejection: str = ""
    last_error: str = ""

    @property
    def total_rejected(self) -> int:
        return sum(self.rejected.values())

    @property
    def total_errors(self) -> int:
        return sum(self.errors.values())


class StampOrder:
    """Monotone-stamp check of one input stream. A stamp older than the last accepted one (by
    more than ``tolerance_s``) or equal to it is rejected as reordered or duplicated, unless the
    node's clock has itself gone back behind the last stamp (a restarted simulator or a replay:
    a clock jump), which starts the stream afresh."""

    def __init__(self, name: str, tolerance_s: float = 0.0) -> None:
        self.name = name
        self.tolerance_s = tolerance_s
        self.last_s: float | None = None
        self.resets = 0

    def check(self, stamp_s: float, now_s: float) -> bool:
        """Raise ``ValueError`` if ``stamp_s`` does not follow the stream; else record it and
        return whether the stream started afresh (a clock jump back)."""
        last = self.last_s
        restarted = last is not None and now_s < last - 1.0 and stamp_s < last
        if restarted:
            self.resets += 1
            last = None
        if last is not None:
            if stamp_s == last:
                raise ValueError(f"{self.name}: duplicate stamp {stamp_s:.3f} s")
            if stamp_s < last - self.tolerance_s:
                raise ValueError(
                    f"{self.name}: stamp {stamp_s:.3f} s is older than the last "
                    f"one ({last:.3f} s): out of order"
                )
        self.last_s = stamp_s if last is None else max(stamp_s, last)
        return restarted


class ManagedNode(LifecycleNode):
    """A lifecycle node with guarded callbacks and diagnostics; subclasses implement
    :meth:`configure` (and optionally :meth:`activate`, :meth:`deactivate`, :meth:`cleanup`,
    :meth:`diagnostic_values`) and call :meth:`start` at the end of their constructor.

    ``kwargs`` go to :class:`rclpy.node.Node` (``context``, ``parameter_overrides``,
    ``namespace``, ``cli_args``, ...).
    """

    def __init__(
        self,
        node_name: str,
        *,
        log_period_s: float = 5.0,
        diagnostics_period_s: float = 1.0,
        **kwargs: Any,
    ) -> None:
        super().__init__(node_name, **kwargs)
        self.autostart: bool = self.declare_parameter(
            "autostart",
            True,
            ParameterDescriptor(
                description="configure and activate at start (false: wait for ~/change_state)",
                read_only=True,
            ),
        ).value
        self.frames = topics.Frames(
            *(
                self.declare_parameter(
                    f"{key}_frame_id",
                    default,
                    ParameterDescriptor(description=f"frame id of {what}", read_only=True),
                ).value
                for key, default, what in (
                    ("map", topics.MAP_FRAME, "the world frame (ENU, REP-103)"),
                    ("map_ned", topics.MAP_NED_FRAME, "the world frame in NED (REP-156)"),
                    ("body", topics.BODY_FRAME, "the vehicle body (FLU, REP-103)"),
                )
            )
        )
        self.health = CallbackHealth()
        self._log_period_s = log_period_s
        self._last_log: dict[tuple[str, str], tuple[float, int]] = {}
        self._lock = threading.Lock()
        self._active = False
        self.transition_error = ""
        self.transition_exception: Exception | None = None
        self._starting = False
        self._diagnostics_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, 10)
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(
            diagnostics_period_s,
            self.guarded("diagnostics", self.publish_diagnostics, always=True),
            clock=self._steady,
        )

    # -- lifecycle -------------------------------------------------------------------------------
    @property
    def active(self) -> bool:
        """Configured and activated."""
        return self._active

    def start(self) -> None:
        """Configure and activate if ``autostart`` is set.

        Raises
        ------
        NodeStartupError
            A transition failed; the message names the node and the reason.
        """
        if not self.autostart:
            self.get_logger().info("autostart is false: waiting for ~/change_state")
            return
        for name, trigger in (
            ("configure", self.trigger_configure),
            ("activate", self.trigger_activate),
        ):
            self._starting = True  # start() raises the failure: the console entry reports it
            try:
                result = trigger()
            finally:
                self._starting = False
            if result != TransitionCallbackReturn.SUCCESS:
                # from the transition's exception: the console entry maps bad input to exit 2
                raise NodeStartupError(
                    f"{self.get_name()}: {name} failed: {self.transition_error or 'see the log'}"
                ) from self.transition_exception

    def configure(self) -> None:
        """Build solvers and create the topic endpoints (raise to fail the transition)."""

    def activate(self) -> None:
        """Start publishing (called after the lifecycle publishers are enabled)."""

    def deactivate(self) -> None:
        """Stop publishing; keep the configuration."""

    def cleanup(self) -> None:
        """Release what :meth:`configure` created."""

    def release(self, endpoints: list[Any]) -> None:
        """Destroy publishers, subscriptions and timers made in :meth:`configure` (through the
        node, which also drops their event handlers from its wait set)."""
        for endpoint in endpoints:
            if isinstance(endpoint, LifecyclePublisher):
                self.destroy_lifecycle_publisher(endpoint)
            elif isinstance(endpoint, Publisher):
                self.destroy_publisher(endpoint)
            elif isinstance(endpoint, Subscription):
                self.destroy_subscription(endpoint)
            elif isinstance(endpoint, Timer):
                self.destroy_timer(endpoint)
            else:
                raise TypeError(f"cannot release {endpoint!r}")
        endpoints.clear()

    def _transition(
        self,
        name: str,
        body: Callable[[], None],
        parent: Callable[[LifecycleState], TransitionCallbackReturn],
        state: LifecycleState,
    ) -> TransitionCallbackReturn:
        try:
            body()
        except Exception as err:  # noqa: BLE001 - the transition fails; rclpy would swallow it silently
            self.transition_exception = err
            self.transition_error = f"{type(err).__name__}: {err}"
            if not self._starting:  # driven by ~/change_state: the log is where it shows
                self.get_logger().error(f"{name} failed: {self.transition_error}")
            return TransitionCallbackReturn.FAILURE
        return parent(state)

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        return self._transition("configure", self.configure, super().on_configure, state)

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        result = super().on_activate(state)  # enables the lifecycle publishers first

        def body() -> None:
            self._active = True
            self.activate()

        return self._transition("activate", body, lambda _: result, state)

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        def body() -> None:
            self._active = False
            self.deactivate()

        return self._transition("deactivate", body, super().on_deactivate, state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        return self._transition("cleanup", self.cleanup, super().on_cleanup, state)

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._active = False
        return super().on_shutdown(state)

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._active = False
        return super().on_error(state)

    def destroy_node(self) -> None:
        """Destroy the node and its lifecycle state machine: rclpy's LifecycleNode leaves the
        machine (with its ``~/transition_event`` publisher) to the garbage collector, so a
        destroyed node's topic could linger on the graph."""
        super().destroy_node()
        self._state_machine.destroy_when_not_in_use()

    @property
    def lifecycle_state(self) -> str:
        """``unconfigured``, ``inactive``, ``active`` or ``finalized``."""
        return self._state_machine.current_state[1]

    # -- guarded callbacks ----------------------------------------------------------------------
    def guarded(self, source: str, callback: F, *, always: bool = False) -> F:
        """``callback`` wrapped so that it cannot raise: see the module docstring. Unless
        ``always``, it runs only while the node is active (else the message is counted as
        ``inactive`` and dropped)."""
        health = self.health

        def run(*args: Any, **kwargs: Any) -> Any:
            if not always and not self._active:
                health.inactive[source] += 1
                return None
            try:
                result = callback(*args, **kwargs)
            except ValueError as err:
                self.reject(source, str(err))
                return None
            except Exception as err:  # noqa: BLE001 - a callback must not kill the node
                health.errors[source] += 1
                health.last_error = f"{source}: {type(err).__name__}: {err}"
                first = health.errors[source] == 1
                self._log(
                    "error",
                    source,
                    "error",
                    f"unexpected error in {source}: "
                    f"{type(err).__name__}: {err}"
                    + ("\n" + traceback.format_exc() if first else ""),
                )
                return None
            health.handled[source] += 1
            return result

        run.__name__ = getattr(callback, "__name__", source)
        return run  # type: ignore[return-value]

    def reject(self, source: str, reason: str) -> None:
        """Count and log an input of ``source`` rejected for ``reason``; rate-limited per kind
        of reason (the reason's first words, numbers ignored), so one flood does not hide
        another kind."""
        self.health.rejected[source] += 1
        self.health.last_rejection = f"{source}: {reason}"
        kind = _NUMBER.sub("#", reason)[:32]
        self._log("warning", source, kind, f"rejected {source}: {reason}")

    def _log(self, severity: str, source: str, kind: str, text: str) -> None:
        now = time.monotonic()
        with self._lock:
            last, suppressed = self._last_log.get((source, kind), (-float("inf"), 0))
            if now - last < self._log_period_s:
                self._last_log[(source, kind)] = (last, suppressed + 1)
                return
            self._last_log[(source, kind)] = (now, 0)
        if suppressed:
            text += f" ({suppressed} more like it in the last {self._log_period_s:g} s)"
        getattr(self.get_logger(), severity)(text)

    # -- diagnostics ----------------------------------------------------------------------------
    def diagnostic_values(self) -> tuple[int, str, Mapping[str, object]]:
        """The node's own (level, message, values) for its diagnostic status."""
        return OK, "", {}

    def publish_diagnostics(self) -> None:
        """Publish this node's DiagnosticStatus on ``/diagnostics``."""
        level, message, values = self.diagnostic_values()
        h = self.health
        state = self.lifecycle_state
        if state != "active":
            level, message = max(level, WARN), message or f"lifecycle state {state}"
        if h.total_errors:
            level = max(level, WARN)
        common = {
            "lifecycle_state": state,
            "rejected": h.total_rejected,
            "callback_errors": h.total_errors,
            **{f"rejected.{k}": v for k, v in sorted(h.rejected.items())},
            **{f"errors.{k}": v for k, v in sorted(h.errors.items())},
            "last_rejection": h.last_rejection,
            "last_error": h.last_error,
        }
        status = diagnostic_status(
            self.get_fully_qualified_name(),
            self.get_fully_qualified_name(),
            level,
            message or "ok",
            {**values, **common},
        )
        now = self.get_clock().now().nanoseconds * 1e-9
        self._diagnostics_pub.publish(diagnostic_array(now, [status]))
