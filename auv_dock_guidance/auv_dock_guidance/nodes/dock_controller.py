"""``dock_controller``: traveling waypoint + sliding-mode control at a fixed rate on ROS time
(thesis 3.4, Fig. 3.3), a thin managed-node adapter over
:class:`auv_dock_guidance.core.control.DockingController`.

Subscribes ``auv_dock_msgs/ReferenceTrajectory`` (:data:`topics.TRAJECTORY`, NED, latched) and
``nav_msgs/Odometry`` (:data:`topics.ODOMETRY`, sensor QoS); a timer at ``rate_hz`` on the node's
clock (sim time with ``use_sim_time``) publishes ``geometry_msgs/WrenchStamped``
(:data:`topics.THRUST_COMMAND`, body FLU: force.x = Tu, force.z = -Tw, torque.z = -Tr) and the
traveling waypoint (:data:`topics.WAYPOINT`, PointStamped in ``map`` ENU). It echoes the plan it
flies on :data:`topics.ACTIVE_PLAN` (latched), from which a restarted planner resumes the
mission. Without a valid plan, without odometry, with odometry older than
``odometry_timeout_s``, or while the node is inactive (lifecycle) it holds the configured safe
command (``zero`` or ``station_keeping``); started mid-mission, it first waits up to
``resume_timeout_s`` of wall time for the planner's latched plan, publishing nothing. A
wall-clock watchdog publishes the safe command when no odometry or no clock tick has come for
``watchdog_timeout_s`` of wall time (a dead simulator or navigation stops the sim clock too,
and with it the control timer). A trajectory with a new ``plan_id`` and status OK replaces the
reference; the core carries its integrators over (bumpless replanning). For a moving station
(the scenario's ``dock.velocity_m_s``) it also subscribes the estimator's velocity
(:data:`topics.DOCK_VELOCITY`): a plan's final-leg extension moves with the station across its
axis (docs/design.md §17).

Parameters: the gains of ``config/nodes/dock_controller.yaml`` (``ControllerSettings``) plus the
node-level :class:`DockControllerNodeSettings` (not in that file, whose section the core loader
reads strictly).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from geometry_msgs.msg import PointStamped, TwistWithCovarianceStamped, WrenchStamped
from nav_msgs.msg import Odometry

from auv_dock_msgs.msg import ReferenceTrajectory

from ..core.config import DURATION_S, default_config_dir, load_scenario
from ..core.control import ControlCommand, ControllerSettings, DockingController
from ..core.model import Current
from . import conversions as conv
from . import topics
from .base import OK, WARN, ManagedNode, StampOrder
from .entry import spin_node
from .parameters import declare_settings

__all__ = ["DockControllerNode", "DockControllerNodeSettings", "main"]

NODE_NAME = "dock_controller"
SECTION = f"{NODE_NAME}.ros__parameters"
#: a first control tick later than this ROS time (s) is a start mid-mission (``resume_timeout_s``)
RESUME_AFTER_S = 1.0


@dataclass(frozen=True)
class DockControllerNodeSettings:
    """Node-level parameters of ``dock_controller``."""

    scenario: str = field(
        default="s5_thesis",
        metadata={
            "description": "scenario name or path: vehicle model, actuator limits and the current the "
            "plans assume (the controller removes it from the odometry's velocity)"
        },
    )
    lead_from_vehicle: bool = field(
        default=True,
        metadata={
            "description": "actuator_lag_s := the scenario vehicle's thruster time constant (its "
            "file's actuators: section; as the SITL's controller_knows_thruster_lag)"
        },
    )
    sensor_qos: topics.SensorQos = topics.sensor_qos_field()
    watchdog_timeout_s: float = field(
        default=1.0,
        metadata={
            **DURATION_S("positive", max=60.0),
            "description": "wall time without odometry or without a clock tick after which the safe "
            "command is published (s)",
        },
    )
    # a controller restarted mid-mission gets the planner's latched plan once discovery has
    # matched them (1-2 s on a loaded machine); commanding the safe command meanwhile stopped
    # the vehicle for 7 s of a lockstep simulator's time in CI, and it missed the dock
    resume_timeout_s: float = field(
        default=3.0,
        metadata={
            **DURATION_S(max=60.0),
            "description": "started mid-mission (its first control tick later than 1 s of ROS "
            "time), the wall time to wait for the planner's latched plan before the first "
            "command; the wall-clock watchdog still runs (s; 0: do not wait)",
        },
    )


def config_file(config_dir: Path | None = None) -> Path:
    """``<config_dir>/nodes/dock_controller.yaml``."""
    return (
        Path(config_dir if config_dir is not None else default_config_dir())
        / "nodes"
        / f"{NODE_NAME}.yaml"
    )


class DockControllerNode(ManagedNode):
    """The controller node; ``kwargs`` go to :class:`rclpy.node.Node` (``context``,
    ``parameter_overrides``, ``namespace``, ...).

    Attributes
    ----------
    controller : the core controller.
    plan_id : id of the plan flown (None before the first valid one).
    safe_reason : why the last command was the safe command ("" when it tracked a plan).
    commands_published : count of thrust commands (watchdog ones included).
    watchdog_commands : count of safe commands the wall-clock watchdog published.
    """

    def __init__(self, *, config_dir: Path | None = None, **kwargs) -> None:
        super().__init__(NODE_NAME, **kwargs)
        source = config_file(config_dir)
        self.node_settings: DockControllerNodeSettings = declare_settings(
            self, DockControllerNodeSettings(), source, SECTION
        )
        settings: ControllerSettings = declare_settings(
            self, ControllerSettings.load(config_dir), source, SECTION
        )
        scenario = load_scenario(self.node_settings.scenario, config_dir)
        if self.node_settings.lead_from_vehicle:
            settings = dataclasses.replace(
                settings, actuator_lag_s=scenario.vehicle.actuators.thruster_time_constant_s
            )
        self.settings = settings
        self._scenario = scenario
        self._current = np.array([scenario.current_north_m_s, scenario.current_east_m_s, 0.0])
        #: a moving station's latest velocity estimate (NED, m/s); None at rest or before one
        self.station_velocity: np.ndarray | None = None
        self.plan_id: int | None = None
        self.safe_reason = "no plan"
        self.commands_published = 0
        self.watchdog_commands = 0
        self._state: np.ndarray | None = None
        self._state_t = -math.inf
        self._odometry_wall = -math.inf
        self._tick_wall = time.monotonic()
        self._last_t = 0.0
        #: wall time until which a controller started mid-mission waits for the latched plan
        #: (None: not decided before the first tick; -inf: no wait)
        self._resume_until: float | None = None
        self._odometry_order = StampOrder("odometry")
        self._endpoints: list = []
        self._thrust_msg, self._waypoint_msg = WrenchStamped(), PointStamped()
        # the thrust command is published in every lifecycle state: inactive, it is the safe one
        self._thrust_pub = self.create_publisher(
            WrenchStamped, topics.THRUST_COMMAND, topics.RELIABLE
        )
        self.start()

    # -- lifecycle --------------------------------------------------------------------------------
    def configure(self) -> None:
        scenario = self._scenario
        self.controller = DockingController(
            self.settings,
            scenario.vehicle,
            scenario.vehicle.actuators.thrust_limits,
            Current(scenario.current_north_m_s, scenario.current_east_m_s),
        )
        self.plan_id = None
        self._waypoint_pub = self.create_lifecycle_publisher(
            PointStamped, topics.WAYPOINT, topics.RELIABLE
        )
        self._active_plan_pub = self.create_lifecycle_publisher(
            ReferenceTrajectory, topics.ACTIVE_PLAN, topics.LATCHED
        )
        self._endpoints = [
            self._waypoint_pub,
            self._active_plan_pub,
            self.create_subscription(
                ReferenceTrajectory,
                topics.TRAJECTORY,
                self.guarded("trajectory", self._on_trajectory),
                topics.LATCHED,
            ),
            self.create_subscription(
                Odometry,
                topics.ODOMETRY,
                self.guarded("odometry", self._on_odometry, always=True),
                topics.sensor_qos(self.node_settings.sensor_qos),
                raw=True,  # read by conv.decode_odometry
            ),
            *(
                [
                    self.create_subscription(
                        TwistWithCovarianceStamped,
                        topics.DOCK_VELOCITY,
                        self.guarded("dock_velocity", self._on_velocity),
                        topics.LATCHED,
                    )
                ]
                if scenario.dock.velocity is not None
                else []
            ),
            self.create_timer(
                1.0 / self.settings.rate_hz, self.guarded("control", self._on_timer, always=True)
            ),
            self.create_timer(
                0.2, self.guarded("watchdog", self._on_watchdog, always=True), clock=self._steady
            ),
        ]

    def activate(self) -> None:
        # latch "no plan flown" (plan_id 0, no points): a planner that starts now knows at once
        # that there is no mission to resume, instead of waiting for its resume timeout
        idle = ReferenceTrajectory(plan_id=0, status=ReferenceTrajectory.STATUS_FALLBACK)
        idle.header.stamp = conv.seconds_to_time(max(0.0, self._now()))
        idle.header.frame_id = self.frames.map_ned
        self._active_plan_pub.publish(idle if self.plan_id is None else self._flying)

    def deactivate(self) -> None:
        self._publish_command(self._now(), *self.compute(self._now()))

    def cleanup(self) -> None:
        self.release(self._endpoints)
        self.plan_id = None

    # -- inputs -----------------------------------------------------------------------------------
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_trajectory(self, msg: ReferenceTrajectory) -> None:
        if msg.status != ReferenceTrajectory.STATUS_OK or msg.plan_id == self.plan_id:
            self.get_logger().info(
                f"trajectory {msg.plan_id} ignored (status {msg.status}, flying {self.plan_id})"
            )
            return
        t0, t, x, u = conv.msg_to_trajectory(msg)
        # ValueError: rejected, plan kept
        self.controller.set_reference(t, x, u, t0=t0, station_velocity=self.station_velocity)
        self.plan_id = int(msg.plan_id)
        self._flying = msg
        self._active_plan_pub.publish(msg)
        self.get_logger().info(
            f"flying plan {msg.plan_id} ({msg.method}, {len(t)} points, "
            f"start {t0:.2f} s, arrival {t0 + t[-1]:.2f} s)"
        )

    def _on_velocity(self, msg: TwistWithCovarianceStamped) -> None:
        _, self.station_velocity, _ = conv.msg_to_dock_velocity(msg)  # for the next plan

    def _on_odometry(self, raw: bytes) -> None:
        odometry = conv.decode_odometry(raw)
        state = conv.odometry_to_state7(odometry, self._current)
        stamp = odometry.stamp_s
        if self._odometry_order.check(stamp, self._now()) and self.plan_id is not None:
            # the clock went back (a restarted simulator, a replay): the traveling waypoint's
            # progress is from the old run, so fly the plan again from the vehicle's place
            t0, t, x, u = conv.msg_to_trajectory(self._flying)
            self.controller.set_reference(t, x, u, t0=t0, station_velocity=self.station_velocity)
        self._state, self._state_t = state, stamp
        self._odometry_wall = time.monotonic()

    # -- control ----------------------------------------------------------------------------------
    def _on_timer(self) -> None:
        t = self._now()
        self._tick_wall = time.monotonic()
        self._last_t = t
        if self._awaiting_latched_plan(t):
            return
        command, reason = self.compute(t)
        self._publish_command(t, command, reason)

    def _awaiting_latched_plan(self, t: float) -> bool:
        """Whether this tick publishes nothing: started mid-mission (the first tick later than
        ``RESUME_AFTER_S``), the controller waits up to ``resume_timeout_s`` of wall time for the
        planner's latched plan instead of commanding the safe command at once."""
        now = time.monotonic()
        if self._resume_until is None:
            timeout = self.node_settings.resume_timeout_s
            mid_mission = t > RESUME_AFTER_S and timeout > 0.0
            self._resume_until = now + timeout if mid_mission else -math.inf
            if mid_mission:
                self.get_logger().info(
                    f"started at t = {t:.2f} s: waiting up to {timeout:g} s for the latched plan"
                )
        return self.plan_id is None and now < self._resume_until

    def _on_watchdog(self) -> None:
        """The wall-clock watchdog: the sim clock or the odometry stopped."""
        if not self._endpoints or self._state is None:
            return  # the mission has not started: nothing has stopped
        now = time.monotonic()
        timeout = self.node_settings.watchdog_timeout_s
        silent = [
            what
            for what, last in (("odometry", self._odometry_wall), ("clock", self._tick_wall))
            if now - last > timeout
        ]
        if not silent:
            return
        reason = f"no {' and no '.join(silent)} for > {timeout:g} s of wall time"
        state = self._state
        # stamped with the latest clock: before this node's first tick the last tick time is 0,
        # and a command stamped 0 mid-mission is an out-of-order one to its receivers
        t = max(self._last_t, self._now())
        command = (
            self.controller.safe_command(t, state)
            if state is not None and np.all(np.isfinite(state))
            else _zero_command()
        )
        self.watchdog_commands += 1
        self._publish_command(t, command, reason)

    def _publish_command(self, t: float, command: ControlCommand, reason: str) -> None:
        self.safe_reason = reason
        # the outgoing messages are reused (publish serialises them at once)
        self._thrust_pub.publish(
            conv.thrust_to_wrench(
                command.thrust, t, frame_id=self.frames.body, out=self._thrust_msg
            )
        )
        if self.active:
            self._waypoint_pub.publish(
                conv.point_stamped_ned(
                    command.waypoint, t, frame_id=self.frames.map, out=self._waypoint_msg
                )
            )
        self.commands_published += 1
        if reason:
            self._log(
                "warning",
                "control",
                "safe",
                f"safe command ({self.settings.safe_command}): {reason}",
            )

    def compute(self, t: float) -> tuple[ControlCommand, str]:
        """The command at ROS time ``t`` (s) and why it is the safe command ("" if it is not)."""
        state = self._state
        if state is None:
            return _zero_command(), "no odometry"
        age = t - self._state_t
        if not np.all(np.isfinite(state)):
            return _zero_command(state), "non-finite odometry"
        if not self.active:
            return self.controller.safe_command(t, state), f"node {self.lifecycle_state}"
        if age > self.settings.odometry_timeout_s:
            return (
                self.controller.safe_command(t, state),
                f"odometry {age:.2f} s old > {self.settings.odometry_timeout_s:g} s",
            )
        if not self.controller.has_reference:
            return self.controller.safe_command(t, state), "no plan"
        return self.controller.command(t, state), ""

    # -- diagnostics ------------------------------------------------------------------------------
    def diagnostic_values(self) -> tuple[int, str, dict[str, object]]:
        mode = "tracking" if not self.safe_reason else "safe"
        values = {
            "mode": mode,
            "safe_reason": self.safe_reason,
            "plan_id": self.plan_id if self.plan_id is not None else 0,
            "commands_published": self.commands_published,
            "watchdog_commands": self.watchdog_commands,
        }
        if mode == "safe":
            return WARN, f"safe command: {self.safe_reason}", values
        return OK, "tracking plan", values


def _zero_command(state: np.ndarray | None = None) -> ControlCommand:
    hold = np.zeros(7) if state is None or not np.all(np.isfinite(state)) else state
    return ControlCommand(
        thrust=np.zeros(3), waypoint=hold[0:3].copy(), reference_state=hold, cross_track_m=0.0
    )


def main(argv: list[str] | None = None) -> int:
    """Console entry:
    ``dock_controller --ros-args --params-file config/nodes/dock_controller.yaml``."""
    return spin_node(DockControllerNode, argv)
