"""``idvd_planner`` node: the receding-horizon planner of Fig. 5.29 on the ROS graph, a managed
node (configure builds the NLP and IPOPT's fallback solvers).

Subscribes the docking-station estimate (PoseWithCovarianceStamped, latched: a planner that
starts or restarts late gets the last one), the navigation odometry (sensor QoS), the
controller's thrust command and the plan the controller flies (:data:`topics.ACTIVE_PLAN`,
latched); publishes ReferenceTrajectory (NED, header stamp = plan start), nav_msgs/Path (ENU, for
viewers), PlannerStatus for every attempt, and the no-fly zones once (latched).
The policy is :class:`auv_dock_guidance.core.replanner.Replanner`; this node converts messages and
times. The mission clock starts at the first odometry; a restarted planner instead resumes the
mission from the controller's active plan (its arrival time, and plan ids after its id), waiting
for that latched message before it plans (``resume_timeout_s`` of wall time after it
configured, as discovery may show the controller only later; up to 5 times that while a
controller is seen but its message has not come). Estimates trigger a solve at once, in the
planning callback group (with a multi-threaded executor odometry keeps flowing meanwhile); a
timer checks the period and deviation triggers. Replan latency (estimate received -> trajectory
published, wall clock) is kept per plan.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from geometry_msgs.msg import PoseWithCovarianceStamped, TwistWithCovarianceStamped, WrenchStamped
from nav_msgs.msg import Odometry
from nav_msgs.msg import Path as PathMsg
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from visualization_msgs.msg import MarkerArray

from auv_dock_msgs.msg import NoFlyZoneArray, PlannerStatus, ReferenceTrajectory

from ..core.config import DURATION_S, default_config_dir, load_scenario
from ..core.generators import make_generator
from ..core.problem import DockingProblem
from ..core.replanner import (
    TRIGGER_PERIOD_S,
    PlanOutcome,
    Replanner,
    ReplannerSettings,
    replanner_for,
)
from . import conversions as conv
from . import topics
from .base import OK, WARN, ManagedNode, StampOrder
from .entry import spin_node
from .observability import scene_markers
from .parameters import declare_settings, scenario_name, with_scenario_overrides

NODE_NAME = "idvd_planner"
SECTION = f"{NODE_NAME}.ros__parameters"


@dataclass(frozen=True)
class IdvdPlannerNodeSettings:
    """Node-level parameters of ``idvd_planner`` (not in its file, whose section
    :class:`ReplannerSettings` reads strictly)."""

    sensor_qos: topics.SensorQos = topics.sensor_qos_field()
    # longer than Fast DDS's 3 s participant announcement period: a restarted planner that
    # missed the controller's first announcements on a loaded machine still hears from it in
    # time (with 2 s, CI saw one plan fresh and restart the mission); a controller's latched
    # message ends the wait as soon as it comes
    resume_timeout_s: float = field(
        default=5.0,
        metadata={
            **DURATION_S(max=60.0),
            "description": "wall time after configuring to wait for the controller's latched "
            "active plan before the first plan; 5 times that while a controller is "
            "seen (s; 0: do not wait)",
        },
    )


class StationEstimate(NamedTuple):
    """A station estimate as received (NED): position and covariance at ``stamp_s``, and a moving
    station's velocity and its covariance."""

    position: np.ndarray
    covariance: np.ndarray
    stamp_s: float
    velocity: np.ndarray | None = None
    velocity_covariance: np.ndarray | None = None


class IdvdPlannerNode(ManagedNode):
    """The planner node; ``config_dir`` overrides the configuration directory (tests, demo)."""

    def __init__(
        self, *, config_dir: Path | None = None, node_name: str = NODE_NAME, **node_kwargs: Any
    ) -> None:
        super().__init__(node_name, **node_kwargs)
        directory = Path(config_dir) if config_dir is not None else default_config_dir()
        self._directory = directory
        source = directory / "nodes" / "idvd_planner.yaml"
        self.node_settings: IdvdPlannerNodeSettings = declare_settings(
            self, IdvdPlannerNodeSettings(), source, SECTION
        )
        defaults = ReplannerSettings.load(directory)
        self._scenario = load_scenario(scenario_name(self, defaults.scenario), directory)
        if self._scenario.online is not None:
            defaults = with_scenario_overrides(self, defaults, self._scenario.online.planner)
        self.settings = declare_settings(self, defaults, source, SECTION)
        base = DockingProblem.from_scenario(self._scenario)
        self._base = base
        self._current = np.array([base.current.north, base.current.east, 0.0])
        self.replanner: Replanner | None = None  # made at the first odometry (mission start)
        self.latencies_s: list[float] = []
        self.resumed_from: int | None = None  # the controller's plan id a restart resumed
        self._state: np.ndarray | None = None
        self._thrust: np.ndarray | None = None
        self._t_state = 0.0
        self._estimate_wall: float | None = None
        #: an estimate (position, covariance, stamp) that came before any odometry
        self._pending: StationEstimate | None = None
        #: a moving station's last velocity estimate (stamp, velocity, covariance; NED), and a
        #: pose estimate held until the velocity stamped with it has come (docs/design.md §17)
        self._velocity: tuple[float, np.ndarray, np.ndarray] | None = None
        self._held: StationEstimate | None = None
        self._active_plan: ReferenceTrajectory | None = None  # the controller's, before resuming
        self._station: tuple[np.ndarray, float] | None = None  # last estimate: position, psi_d
        self._configured_wall = 0.0
        # a duplicated or reordered odometry / command must not replace X0 / U0 (rejected)
        self._odometry_order = StampOrder("odometry")
        self._thrust_order = StampOrder("thrust command")
        self._endpoints: list = []
        self._planning = MutuallyExclusiveCallbackGroup()
        self.start()

    # -- lifecycle --------------------------------------------------------------------------------
    def configure(self) -> None:
        base = self._base
        generator = make_generator(self.settings.method, self._directory)
        # build the NLP now, not on the first estimate (and IDVD's fallback solver: a replan whose
        # SQP fails would otherwise wait for its build)
        generator.prepare(base)
        self._generator = generator
        self.replanner = None
        self._traj_pub = self.create_lifecycle_publisher(
            ReferenceTrajectory, topics.TRAJECTORY, topics.LATCHED
        )
        self._path_pub = self.create_lifecycle_publisher(
            PathMsg, topics.PLANNED_PATH, topics.LATCHED
        )
        self._status_pub = self.create_lifecycle_publisher(PlannerStatus, topics.PLANNER_STATUS, 10)
        self._zones_pub = self.create_lifecycle_publisher(
            NoFlyZoneArray, topics.NO_FLY_ZONES, topics.LATCHED
        )
        self._markers_pub = self.create_lifecycle_publisher(
            MarkerArray, topics.SCENE_MARKERS, topics.LATCHED
        )
        self._markers: MarkerArray | None = None
        self._path_msg = PathMsg()
        self._endpoints = [
            self._traj_pub,
            self._path_pub,
            self._status_pub,
            self._zones_pub,
            self._markers_pub,
            self.create_subscription(
                Odometry,
                topics.ODOMETRY,
                self.guarded("odometry", self._on_odometry),
                topics.sensor_qos(self.node_settings.sensor_qos),
                raw=True,  # read by conv.decode_odometry
            ),
            self.create_subscription(
                WrenchStamped,
                topics.THRUST_COMMAND,
                self.guarded("thrust_command", self._on_thrust),
                10,
            ),
            self.create_subscription(
                ReferenceTrajectory,
                topics.ACTIVE_PLAN,
                self.guarded("active_plan", self._on_active_plan),
                topics.LATCHED,
                callback_group=self._planning,
            ),
            self.create_subscription(
                PoseWithCovarianceStamped,
                topics.DOCK_ESTIMATE,
                self.guarded("dock_estimate", self._on_estimate),
                topics.LATCHED,
                callback_group=self._planning,
            ),
            *(
                [
                    self.create_subscription(
                        TwistWithCovarianceStamped,
                        topics.DOCK_VELOCITY,
                        self.guarded("dock_velocity", self._on_velocity),
                        topics.LATCHED,
                        callback_group=self._planning,
                    )
                ]
                if base.moving_dock
                else []
            ),
            self.create_timer(
                TRIGGER_PERIOD_S,
                self.guarded("triggers", self._check_triggers),
                callback_group=self._planning,
            ),
        ]
        # the wait for the controller's active plan is on wall time: its end is checked on wall
        # time too (the sim clock may stand still meanwhile)
        self._resume_timer = self.create_timer(
            0.1,
            self.guarded("resume wait", self._end_resume_wait),
            callback_group=self._planning,
            clock=self._steady,
        )
        self._endpoints.append(self._resume_timer)
        self._configured_wall = time.monotonic()
        self.get_logger().info(
            f"planning {self._scenario.name} with {self.settings.method}, arrival "
            f"{base.arrival_time_s if base.arrival_time_s is not None else 'free'} s after the "
            f"first odometry"
        )

    def activate(self) -> None:
        self._zones_pub.publish(
            conv.no_fly_zones_to_msg(
                self._base.no_fly_zones, self._now(), frame_id=self.frames.map_ned
            )
        )
        self._publish_markers()

    def _publish_markers(self) -> None:
        """The scene for RViz / Foxglove: the estimated station and its axis, the zones, the
        active plan (latched: a viewer that connects late gets all of it)."""
        rp = self.replanner
        estimate = self._station
        plan = None
        if rp is not None and rp.active is not None:  # the samples the controller was sent
            _, plan, _ = rp.active.reference(self.settings.reference_step_s)
        self._markers = scene_markers(
            max(0.0, self._now()),
            self.frames.map,
            station=self._scenario.station,
            station_position_ned=None if estimate is None else estimate[0],
            station_heading_rad=None if estimate is None else estimate[1],
            no_fly_zones=self._base.no_fly_zones,
            plan_positions_ned=plan,
            previous=self._markers,
        )
        self._markers_pub.publish(self._markers)

    def cleanup(self) -> None:
        self.release(self._endpoints)
        self.replanner = None
        self._state = self._thrust = self._pending = self._active_plan = None
        self._velocity = self._held = None

    # -- inputs ----------------------------------------------------------------------------------
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_odometry(self, raw: bytes) -> None:
        odometry = conv.decode_odometry(raw)
        t = odometry.stamp_s
        state = conv.odometry_to_state7(odometry, self._current)
        self._odometry_order.check(t, self._now())
        if self.replanner is None:
            self.replanner = replanner_for(
                self._base, self._generator, self.settings, mission_start_s=t
            )
            if self._active_plan is not None:
                self._resume(self._active_plan)
        self._state, self._t_state = state, t

    def _on_thrust(self, msg: WrenchStamped) -> None:
        thrust = conv.wrench_to_thrust(msg)
        self._thrust_order.check(conv.time_to_seconds(msg.header.stamp), self._now())
        self._thrust = thrust

    def _on_active_plan(self, msg: ReferenceTrajectory) -> None:
        """The plan the controller flies. One this planner did not make (a restart) resumes the
        mission: its arrival time, and plan ids after its id."""
        if self._active_plan is None:
            self._active_plan = msg
            if self.replanner is not None:
                self._resume(msg)
        elif self.replanner is not None and msg.plan_id >= self.replanner.next_plan_id:
            self._resume(msg)

    def _resume(self, msg: ReferenceTrajectory) -> None:
        rp = self.replanner
        if msg.plan_id == 0 or not msg.points or rp is None or rp.outcomes:
            return  # the controller flies nothing, or we planned already
        t0, result = conv.msg_to_trajectory_result(msg)
        arrival = t0 + result.tf if rp.arrival_time_s is not None else None
        rp.resume(int(msg.plan_id), arrival, t0=t0, result=result)
        self.resumed_from = int(msg.plan_id)
        self.get_logger().info(
            f"resuming the mission of plan {msg.plan_id}: arrival "
            f"{'free' if arrival is None else f't = {arrival:.2f} s'}, next "
            f"plan id {rp.next_plan_id}"
        )

    def _on_estimate(self, msg: PoseWithCovarianceStamped) -> None:
        stamp, position, covariance, heading = conv.msg_to_dock_estimate(msg)
        self._station = (position, heading)
        estimate = StationEstimate(position, covariance, stamp)
        if self._base.moving_dock:
            velocity = self._velocity
            if velocity is None or velocity[0] != stamp:
                if self._held is None:
                    self.get_logger().info(
                        f"a moving station: its pose estimate waits for the velocity stamped "
                        f"with it on {topics.DOCK_VELOCITY} (dock_estimator's motion_model "
                        "must be constant_velocity)"
                    )
                self._held = estimate
                return
            estimate = estimate._replace(velocity=velocity[1], velocity_covariance=velocity[2])
        self._take_estimate(estimate)

    def _on_velocity(self, msg: TwistWithCovarianceStamped) -> None:
        self._velocity = conv.msg_to_dock_velocity(msg)
        held = self._held
        if held is not None and held.stamp_s == self._velocity[0]:
            self._held = None
            self._take_estimate(
                held._replace(velocity=self._velocity[1], velocity_covariance=self._velocity[2])
            )

    def _take_estimate(self, estimate: StationEstimate) -> None:
        if self.replanner is None:
            self.get_logger().info("station estimate before any odometry: waiting")
            self._pending = estimate
            return
        self._update_dock(self.replanner, estimate)  # ValueError: rejected and counted
        self._check_triggers()

    def _update_dock(self, rp: Replanner, estimate: StationEstimate) -> None:
        rp.update_dock(
            estimate.position,
            covariance=estimate.covariance,
            stamp_s=estimate.stamp_s,
            velocity=estimate.velocity,
            velocity_covariance=estimate.velocity_covariance,
        )
        self._estimate_wall = time.perf_counter()

    @property
    def awaiting_resume(self) -> bool:
        """The controller's latched active plan (or its "no plan" message) has not come yet:
        the first plan waits for it (see the module docstring)."""
        # a planner restarted on a loaded machine discovered the controller seconds after it
        # configured; had it planned before, it would have restarted the running mission (plan
        # ids from 1, a new arrival time): so it waits even before a controller is seen
        if self._active_plan is not None:
            return False
        waited, timeout = (
            time.monotonic() - self._configured_wall,
            self.node_settings.resume_timeout_s,
        )
        return waited < timeout or (
            waited < 5.0 * timeout and self.count_publishers(topics.ACTIVE_PLAN) > 0
        )

    def _end_resume_wait(self) -> None:
        if not self.awaiting_resume:
            self._resume_timer.cancel()
            self._check_triggers()

    # -- planning --------------------------------------------------------------------------------
    def _check_triggers(self) -> None:
        rp = self.replanner
        if rp is None or self._state is None:
            return
        if self._pending is not None:
            pending, self._pending = self._pending, None
            self._update_dock(rp, pending)
        if self.awaiting_resume:
            return
        trigger = rp.due(self._t_state, self._state)
        if trigger is None:
            return
        started = self._estimate_wall or time.perf_counter()
        self._estimate_wall = None
        try:
            outcome = rp.replan(self._t_state, self._state, self._thrust, trigger)
        except ValueError as err:  # e.g. the arrival time has passed
            self._log("warning", "triggers", "not replanning", f"not replanning ({trigger}): {err}")
            return
        self._publish(rp, outcome, started)

    def _publish(self, rp: Replanner, outcome: PlanOutcome, started_wall: float) -> None:
        active = rp.active
        if outcome.accepted:
            assert active is not None  # an accepted attempt is the active plan (Replanner.replan)
            result = outcome.result
            t, x, u = active.reference(self.settings.reference_step_s)
            self._traj_pub.publish(  # serialised at once: 31 us against 2.8 ms via the message
                conv.encode_trajectory(
                    t,
                    x,
                    u,
                    outcome.t0,
                    plan_id=outcome.plan_id,
                    method=result.method,
                    formulation=rp.base.formulation,
                    cost=result.cost,
                    frame_id=self.frames.map_ned,
                )
            )
            # latency = estimate in -> trajectory out; the viewers' Path and the status follow
            self.latencies_s.append(time.perf_counter() - started_wall)
            self._path_pub.publish(  # refilled in place (publish serialises it at once)
                conv.trajectory_to_path(
                    x, outcome.t0, t, frame_id=self.frames.map, out=self._path_msg
                )
            )
            self._publish_markers()
        status = PlannerStatus(
            plan_id=outcome.plan_id,
            method=outcome.result.method,
            accepted=outcome.accepted,
            reason=f"{outcome.trigger}: {outcome.reason}",
            solve_time_s=outcome.solve_time_s,
            iterations=int(outcome.result.iterations),
            cost=float(outcome.result.cost),
            fallback_in_use=rp.fallback_in_use,
            active_plan_id=active.plan_id if active is not None else 0,
            phase=outcome.phase,
        )
        status.header.stamp = conv.seconds_to_time(self._now())
        status.header.frame_id = self.frames.map_ned
        self._status_pub.publish(status)
        text = (
            f"plan {outcome.plan_id} at t = {outcome.t0:.1f} s ({outcome.trigger}): "
            f"{'accepted' if outcome.accepted else 'rejected'}, {outcome.reason}, "
            f"solve {1e3 * outcome.solve_time_s:.1f} ms"
        )
        if outcome.accepted:  # rclpy ties a severity to each call site
            self.get_logger().info(text)
        else:
            self.get_logger().warning(text)

    # -- diagnostics ------------------------------------------------------------------------------
    def diagnostic_values(self) -> tuple[int, str, dict[str, object]]:
        rp = self.replanner
        if rp is None:
            return WARN, "mission not started (no odometry yet)", {"plans": 0}
        last = rp.outcomes[-1] if rp.outcomes else None
        values: dict[str, object] = {
            "plans": len(rp.outcomes),
            "accepted": sum(o.accepted for o in rp.outcomes),
            "active_plan_id": rp.active.plan_id if rp.active is not None else 0,
            "fallback_in_use": rp.fallback_in_use,
            "arrival_time_s": rp.arrival_time_s if rp.arrival_time_s is not None else "free",
            "resumed_from_plan": self.resumed_from or 0,
        }
        if last is not None:
            values.update(
                {
                    "last_plan_id": last.plan_id,
                    "last_accepted": last.accepted,
                    "last_reason": last.reason,
                    "phase": last.phase,
                    "last_solve_time_ms": 1e3 * last.solve_time_s,
                }
            )
        if self.latencies_s:
            values["last_latency_ms"] = 1e3 * self.latencies_s[-1]
        if rp.fallback_in_use:
            return WARN, "last replan rejected: flying the previous plan", values
        if rp.active is None:
            return WARN, "no plan yet", values
        return OK, f"flying plan {rp.active.plan_id}", values


def main(argv: list[str] | None = None) -> int:
    """Console entry: ``idvd_planner --ros-args --params-file config/nodes/idvd_planner.yaml``.
    Multi-threaded, so odometry keeps flowing while a plan is solved."""
    return spin_node(IdvdPlannerNode, argv, MultiThreadedExecutor)


if __name__ == "__main__":
    sys.exit(main())
