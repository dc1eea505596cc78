"""dock_controller in-process on sim time: safe command without odometry, without a plan and with
stale odometry; tracking once a plan arrives; a repeated plan_id or a failed plan is ignored."""

from __future__ import annotations

import math

import numpy as np
import pytest
from geometry_msgs.msg import PointStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy
from rosgraph_msgs.msg import Clock

from auv_dock_guidance.core.model import equilibrium_thrust
from auv_dock_guidance.nodes import conversions as cv
from auv_dock_guidance.nodes import topics
from auv_dock_guidance.nodes.dock_controller import DockControllerNode
from auv_dock_msgs.msg import ReferenceTrajectory

RELIABLE = QoSProfile(depth=50, reliability=QoSReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1,
    reliability=QoSReliabilityPolicy.RELIABLE,
    durability=QoSDurabilityPolicy.TRANSIENT_LOCAL,
)
SPEED = 0.5  # m/s through the water, heading north; S1's current (0.25, 0.25) adds to it


def _plan(vehicle, t0: float):
    t = np.linspace(0.0, 60.0, 61)
    x = np.zeros((t.size, 7))
    x[:, 0] = 50.0 + (SPEED + 0.25) * t
    x[:, 1] = 50.0 + 0.25 * t
    x[:, 2] = 5.0
    x[:, 4] = SPEED
    u = np.tile(equilibrium_thrust(SPEED, 0.0, 0.0, vehicle), (t.size, 1))
    return t, x, u


class Rig:
    def __init__(self, context, executor, spin_until, overrides=(), wait: bool = True) -> None:
        self.node = DockControllerNode(
            context=context, parameter_overrides=[Parameter("use_sim_time", value=True), *overrides]
        )
        self.io = Node("controller_test_io", context=context)
        self.commands: list[WrenchStamped] = []
        self.waypoints: list[PointStamped] = []
        self.clock = self.io.create_publisher(Clock, topics.CLOCK, 10)
        self.odom = self.io.create_publisher(Odometry, topics.ODOMETRY, RELIABLE)
        self.traj = self.io.create_publisher(ReferenceTrajectory, topics.TRAJECTORY, LATCHED)
        self.io.create_subscription(
            WrenchStamped, topics.THRUST_COMMAND, self.commands.append, RELIABLE
        )
        self.io.create_subscription(PointStamped, topics.WAYPOINT, self.waypoints.append, RELIABLE)
        self.executor, self.spin_until = executor, spin_until
        executor.add_node(self.node)
        executor.add_node(self.io)
        if wait:
            self.wait_for_graph()

    def wait_for_graph(self) -> None:
        """Until discovery has matched the test's endpoints with the (configured) node's."""
        assert self.spin_until(
            self.executor,
            lambda: (
                self.odom.get_subscription_count() >= 1
                and self.traj.get_subscription_count() >= 1
                and self.io.count_publishers(topics.THRUST_COMMAND) >= 1
                and len(self.io.get_subscriptions_info_by_topic(topics.CLOCK)) >= 1
            ),
            20.0,
        )

    def tick(self, t: float) -> WrenchStamped:
        """Advance the clock to t and return the command computed at t."""
        self.clock.publish(Clock(clock=cv.seconds_to_time(t)))
        assert self.spin_until(
            self.executor,
            lambda: (
                bool(self.commands)
                and cv.time_to_seconds(self.commands[-1].header.stamp) >= t - 1e-6
            ),
            10.0,
        ), f"no command at {t}"
        return self.commands[-1]

    def odometry(self, t: float, state7) -> None:
        x, y, z, psi, u, w, r = state7
        # odometry carries the velocity over ground: water-relative + current (S1: 0.25, 0.25)
        rot = np.array([[math.cos(psi), -math.sin(psi)], [math.sin(psi), math.cos(psi)]])
        ground = np.array([u, 0.0]) + rot.T @ [0.25, 0.25]
        self.odom.publish(
            cv.state_to_odometry(
                [x, y, z, 0.0, 0.0, psi], [ground[0], ground[1], w, 0.0, 0.0, r], t
            )
        )
        assert self.spin_until(self.executor, lambda: self.node._state_t == pytest.approx(t), 10.0)

    def destroy(self) -> None:
        self.node.destroy_node()
        self.io.destroy_node()


@pytest.fixture
def rig(ros_context, ros_executor, spin_until):
    r = Rig(ros_context, ros_executor, spin_until)
    yield r
    r.destroy()


def test_safe_commands_and_tracking(rig: Rig) -> None:
    node = rig.node
    cmd = rig.tick(1.0)
    assert node.safe_reason == "no odometry" and cv.wrench_to_thrust(cmd).tolist() == [0, 0, 0]

    t, x, u = _plan(node.controller.vehicle, t0=2.0)
    rig.odometry(1.0, x[0])
    cmd = rig.tick(1.05)
    assert node.safe_reason == "no plan" and cv.wrench_to_thrust(cmd).tolist() == [0, 0, 0]

    # a failed plan is no valid plan
    failed = cv.trajectory_to_msg(
        t, x, u, 2.0, plan_id=1, method="idvd", status=ReferenceTrajectory.STATUS_SOLVER_FAILED
    )
    rig.traj.publish(failed)
    rig.spin_until(rig.executor, lambda: False, 0.3)
    assert node.plan_id is None

    rig.traj.publish(cv.trajectory_to_msg(t, x, u, 2.0, plan_id=2, method="idvd"))
    assert rig.spin_until(rig.executor, lambda: node.plan_id == 2, 10.0)
    # on the plan: the command is the feed-forward thrust (SMC terms ~0)
    for tk in np.arange(2.0, 4.0, 0.05):
        on_plan = np.array([np.interp(tk - 2.0, t, x[:, j]) for j in range(7)])
        rig.odometry(float(tk), on_plan)
        cmd = rig.tick(float(tk))
    assert node.safe_reason == ""
    thrust = cv.wrench_to_thrust(cmd)
    np.testing.assert_allclose(thrust, u[0], atol=0.5)
    assert thrust[0] > 1.0
    # the waypoint is ~1 m ahead of the vehicle on the plan, in map ENU
    wp = rig.waypoints[-1].point
    ahead = cv.enu_to_ned((wp.x, wp.y, wp.z)) - on_plan[0:3]
    assert rig.waypoints[-1].header.frame_id == "map" and wp.z == pytest.approx(-5.0, abs=0.05)
    assert np.linalg.norm(ahead) == pytest.approx(node.settings.lookahead_m, abs=0.05)
    assert ahead[0] > 0.9  # ahead along the plan (north)

    # odometry stops: after the timeout the safe (zero) command is held, the plan is kept
    cmd = rig.tick(4.0 + node.settings.odometry_timeout_s + 0.1)
    assert "old" in node.safe_reason and cv.wrench_to_thrust(cmd).tolist() == [0, 0, 0]
    assert node.plan_id == 2

    # the same plan id again is ignored (no restart of the waypoint's progress)
    rig.traj.publish(cv.trajectory_to_msg(t, x + 100.0, u, 2.0, plan_id=2, method="idvd"))
    rig.spin_until(rig.executor, lambda: False, 0.3)
    assert node.controller.reference.states[0, 0] == pytest.approx(x[0, 0])


def _since(commands: list[WrenchStamped], t: float) -> list[WrenchStamped]:
    """The commands stamped at or after t (the wall-clock watchdog may have published some
    stamped 0 before the first clock tick)."""
    return [c for c in commands if cv.time_to_seconds(c.header.stamp) >= t - 1e-9]


def test_started_mid_mission_it_waits_for_the_latched_plan(
    ros_context, ros_executor, spin_until
) -> None:
    """Restarted 60 s into a mission, the controller publishes no command while the planner's
    latched plan is on its way (discovery), then flies that plan; with no plan coming, it
    commands the safe command once ``resume_timeout_s`` has passed."""
    rig = Rig(ros_context, ros_executor, spin_until)
    try:
        t, x, u = _plan(rig.node.controller.vehicle, t0=60.0)
        rig.odometry(60.0, x[0])
        rig.clock.publish(Clock(clock=cv.seconds_to_time(60.0)))
        spin_until(ros_executor, lambda: False, 0.5)
        assert rig.node._last_t == pytest.approx(60.0) and _since(rig.commands, 60.0) == []
        rig.traj.publish(cv.trajectory_to_msg(t, x, u, 60.0, plan_id=7, method="idvd"))
        assert spin_until(ros_executor, lambda: rig.node.plan_id == 7, 10.0)
        cmd = rig.tick(60.05)
        assert rig.node.safe_reason == "" and _since(rig.commands, 60.0)[0] is cmd
        assert cv.wrench_to_thrust(cmd)[0] > 1.0  # tracking: forward thrust, not the zero one
    finally:
        rig.destroy()
    rig = Rig(
        ros_context,
        ros_executor,
        spin_until,
        overrides=[Parameter("resume_timeout_s", value=0.5)],
    )
    try:
        rig.odometry(60.0, x[0])
        rig.clock.publish(Clock(clock=cv.seconds_to_time(60.0)))
        spin_until(ros_executor, lambda: False, 0.3)
        assert _since(rig.commands, 60.0) == []
        spin_until(ros_executor, lambda: False, 0.4)
        cmd = rig.tick(60.05)
        assert rig.node.safe_reason == "no plan" and cv.wrench_to_thrust(cmd).tolist() == [0, 0, 0]
    finally:
        rig.destroy()


def test_station_keeping_safe_command(ros_context, ros_executor, spin_until) -> None:
    rig = Rig(
        ros_context,
        ros_executor,
        spin_until,
        overrides=[Parameter("safe_command", value="station_keeping")],
    )
    try:
        rig.odometry(1.0, [50.0, 50.0, 5.0, 0.0, 0.0, 0.0, 0.0])
        rig.tick(1.0)
        # pushed 2 m deeper: the hold point (latched at 5 m) asks for an upward heave force
        rig.odometry(1.5, [50.0, 50.0, 7.0, 0.0, 0.0, 0.0, 0.0])
        cmd = rig.tick(1.5)
        assert rig.node.safe_reason == "no plan"
        assert cv.wrench_to_thrust(cmd)[1] < -1.0
    finally:
        rig.destroy()
