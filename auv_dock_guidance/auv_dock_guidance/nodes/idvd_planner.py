"""``idvd_planner`` node: the receding-horizon planner of Fig. 5.29 on the ROS graph.

Subscribes the docking-station estimate (PoseWithCovarianceStamped), the navigation odometry and
the controller's thrust command; publishes ReferenceTrajectory (NED, header stamp = plan start),
nav_msgs/Path (ENU, for viewers), PlannerStatus for every attempt, and the no-fly zones once.
The policy is :class:`auv_dock_guidance.core.replanner.Replanner`; this node converts messages and
times. Estimates trigger a solve at once, in the planning callback group (with a multi-threaded
executor odometry keeps flowing meanwhile); a timer checks the period and deviation triggers.
Replan latency (estimate received -> trajectory published, wall clock) is kept per plan.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from geometry_msgs.msg import PoseWithCovarianceStamped, WrenchStamped
from nav_msgs.msg import Odometry
from nav_msgs.msg import Path as PathMsg
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node

from auv_dock_msgs.msg import NoFlyZoneArray, PlannerStatus, ReferenceTrajectory

from ..core.config import default_config_dir, load_scenario
from ..core.generators import make_generator
from ..core.idvd import IdvdGenerator
from ..core.problem import DockingProblem
from ..core.replanner import PlanOutcome, Replanner, ReplannerSettings, replanner_for
from . import conversions as conv
from . import topics
from .entry import spin_node
from .parameters import declare_settings



class IdvdPlannerNode(Node):
    """The planner node; ``config_dir`` overrides the configuration directory (tests, demo)."""

    def __init__(self, *, config_dir: Path | None = None, node_name: str = "idvd_planner",
                 **node_kwargs: object) -> None:
        super().__init__(node_name, **node_kwargs)
        directory = Path(config_dir) if config_dir is not None else default_config_dir()
        source = directory / "nodes" / "idvd_planner.yaml"
        self.settings = declare_settings(self, ReplannerSettings.load(directory), source,
                                         "idvd_planner.ros__parameters")
        scenario = load_scenario(self.settings.scenario, directory)
        base = DockingProblem.from_scenario(scenario)
        self._current = np.array([base.current.north, base.current.east, 0.0])
        generator = make_generator(self.settings.method, directory)
        # build the NLP now, not on the first estimate (and IDVD's fallback solver: a replan whose
        # SQP fails would otherwise wait for its build)
        if isinstance(generator, IdvdGenerator):
            generator.nlp_for(base, fallback=True)
        else:
            generator.nlp_for(base)
        self._base, self._generator = base, generator
        self.replanner: Replanner | None = None  # made at the first odometry (mission start)
        self.latencies_s: list[float] = []
        self._state: np.ndarray | None = None
        self._thrust: np.ndarray | None = None
        self._t_state = 0.0
        self._estimate_wall: float | None = None
        self._pending: np.ndarray | None = None  # an estimate that came before any odometry

        self._planning = MutuallyExclusiveCallbackGroup()
        self.create_subscription(Odometry, topics.ODOMETRY, self._on_odometry, 10)
        self.create_subscription(WrenchStamped, topics.THRUST_COMMAND, self._on_thrust, 10)
        self.create_subscription(PoseWithCovarianceStamped, topics.DOCK_ESTIMATE,
                                 self._on_estimate, 10, callback_group=self._planning)
        self._traj_pub = self.create_publisher(ReferenceTrajectory, topics.TRAJECTORY,
                                               topics.LATCHED)
        self._path_pub = self.create_publisher(PathMsg, topics.PLANNED_PATH, topics.LATCHED)
        self._status_pub = self.create_publisher(PlannerStatus, topics.PLANNER_STATUS, 10)
        zones_pub = self.create_publisher(NoFlyZoneArray, topics.NO_FLY_ZONES, topics.LATCHED)
        zones_pub.publish(conv.no_fly_zones_to_msg(base.no_fly_zones, self._now()))
        self.create_timer(0.5, self._check_triggers, callback_group=self._planning)
        self.get_logger().info(
            f"planning {scenario.name} with {self.settings.method}, arrival "
            f"{base.arrival_time_s if base.arrival_time_s is not None else 'free'} s after the "
            f"first odometry")

    # -- inputs ----------------------------------------------------------------------------------
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_odometry(self, msg: Odometry) -> None:
        t = conv.time_to_seconds(msg.header.stamp)
        state = conv.odometry_to_state7(msg, self._current)
        if not np.all(np.isfinite(state)):
            self.get_logger().warning(f"ignoring non-finite odometry at t = {t:.2f} s")
            return
        if self.replanner is None:
            self.replanner = replanner_for(self._base, self._generator, self.settings,
                                           mission_start_s=t)
        self._state, self._t_state = state, t

    def _on_thrust(self, msg: WrenchStamped) -> None:
        self._thrust = conv.wrench_to_thrust(msg)

    def _on_estimate(self, msg: PoseWithCovarianceStamped) -> None:
        _, position, _, _ = conv.msg_to_dock_estimate(msg)
        if self.replanner is None:
            self.get_logger().warning("station estimate before any odometry: waiting")
            self._pending = position
            return
        try:
            self.replanner.update_dock(position)
        except ValueError as err:
            self.get_logger().warning(f"ignoring station estimate: {err}")
            return
        self._estimate_wall = time.perf_counter()
        self._check_triggers()

    # -- planning --------------------------------------------------------------------------------
    def _check_triggers(self) -> None:
        if self.replanner is None or self._state is None:
            return
        if self._pending is not None:
            self.replanner.update_dock(self._pending)
            self._pending = None
            self._estimate_wall = time.perf_counter()
        trigger = self.replanner.due(self._t_state, self._state)
        if trigger is None:
            return
        started = self._estimate_wall or time.perf_counter()
        self._estimate_wall = None
        try:
            outcome = self.replanner.replan(self._t_state, self._state, self._thrust, trigger)
        except ValueError as err:  # e.g. the arrival time has passed
            self.get_logger().warning(f"not replanning ({trigger}): {err}")
            return
        self._publish(outcome, started)

    def _publish(self, outcome: PlanOutcome, started_wall: float) -> None:
        rp = self.replanner
        active = rp.active
        if outcome.accepted:
            result = outcome.result
            step = self.settings.reference_step_s
            t = np.append(np.arange(0.0, result.tf, step), result.tf)
            x, u = result.sample(t)
            self._traj_pub.publish(conv.trajectory_to_msg(
                t, x, u, outcome.t0, plan_id=outcome.plan_id, method=result.method,
                formulation=rp.base.formulation, cost=result.cost))
            # latency = estimate in -> trajectory out; the viewers' Path (4 ms of message
            # construction for 241 poses) and the status follow it
            self.latencies_s.append(time.perf_counter() - started_wall)
            self._path_pub.publish(conv.trajectory_to_path(x, outcome.t0, t))
        status = PlannerStatus(
            plan_id=outcome.plan_id, method=outcome.result.method, accepted=outcome.accepted,
            reason=f"{outcome.trigger}: {outcome.reason}", solve_time_s=outcome.solve_time_s,
            iterations=int(outcome.result.iterations), cost=float(outcome.result.cost),
            fallback_in_use=rp.fallback_in_use,
            active_plan_id=active.plan_id if active is not None else 0)
        status.header.stamp = conv.seconds_to_time(self._now())
        status.header.frame_id = topics.MAP_NED_FRAME
        self._status_pub.publish(status)
        text = (f"plan {outcome.plan_id} at t = {outcome.t0:.1f} s ({outcome.trigger}): "
                f"{'accepted' if outcome.accepted else 'rejected'}, {outcome.reason}, "
                f"solve {1e3 * outcome.solve_time_s:.1f} ms")
        if outcome.accepted:  # rclpy ties a severity to each call site
            self.get_logger().info(text)
        else:
            self.get_logger().warning(text)


def main(argv: list[str] | None = None) -> int:
    """Console entry: ``idvd_planner --ros-args --params-file config/nodes/idvd_planner.yaml``.
    Multi-threaded, so odometry keeps flowing while a plan is solved."""
    return spin_node(IdvdPlannerNode, argv, MultiThreadedExecutor)



if __name__ == "__main__":
    sys.exit(main())
