"""The nodes with a moving station (docs/design.md §17), in-process on sim time: the estimator
publishes the velocity with each pose (constant-velocity model), and the planner holds a moving
station's pose until the velocity stamped with it has come, then plans the intercept."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from geometry_msgs.msg import PoseWithCovarianceStamped, TwistWithCovarianceStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.estimation import position_to_fix
from auv_dock_guidance.nodes import conversions as conv
from auv_dock_guidance.nodes import topics
from auv_dock_guidance.nodes.dock_estimator import DockEstimatorNode
from auv_dock_guidance.nodes.idvd_planner import IdvdPlannerNode
from auv_dock_msgs.msg import ReferenceTrajectory, UsblFix

S6 = load_scenario("s6")
SCENARIO = [Parameter("use_sim_time", value=True), Parameter("scenario", value="s6")]
#: the lone planner has no controller to resume a mission from: it plans without waiting for one
LONE_PLANNER = [*SCENARIO, Parameter("resume_timeout_s", value=0.0)]


def test_the_planner_plans_the_intercept_once_the_velocity_of_the_pose_has_come(
    ros_context: Any, ros_executor: Any, spin_until: Callable[..., bool]
) -> None:
    planner = IdvdPlannerNode(context=ros_context, parameter_overrides=LONE_PLANNER)
    io = Node("moving_planner_io", context=ros_context)
    clock = io.create_publisher(Clock, topics.CLOCK, 10)
    odometry = io.create_publisher(Odometry, topics.ODOMETRY, 10)
    pose = io.create_publisher(PoseWithCovarianceStamped, topics.DOCK_ESTIMATE, topics.LATCHED)
    twist = io.create_publisher(TwistWithCovarianceStamped, topics.DOCK_VELOCITY, topics.LATCHED)
    plans: list[ReferenceTrajectory] = []
    io.create_subscription(ReferenceTrajectory, topics.TRAJECTORY, plans.append, topics.LATCHED)
    for node in (planner, io):
        ros_executor.add_node(node)
    try:
        assert spin_until(
            ros_executor,
            lambda: twist.get_subscription_count() > 0 and pose.get_subscription_count() > 0,
            10.0,
        )
        start = np.array(S6.start.as_array)
        clock.publish(Clock(clock=conv.seconds_to_time(0.0)))
        odometry.publish(
            conv.state_to_odometry([*start[:3], 0.0, 0.0, start[3]], [start[4], 0, 0, 0, 0, 0], 0.0)
        )
        assert spin_until(ros_executor, lambda: planner.replanner is not None, 10.0)
        station, velocity = S6.dock.position + [1.0, -0.5, 0.2], np.array([0.28, 0.02, 0.0])
        pose.publish(conv.dock_estimate_to_msg(station, np.eye(3) * 0.01, S6.dock.heading_rad, 0.5))
        # a velocity of another fix does not release it
        twist.publish(conv.dock_velocity_to_msg(velocity, np.eye(3) * 1e-4, 0.25))
        assert not spin_until(ros_executor, lambda: plans, 1.0)
        twist.publish(conv.dock_velocity_to_msg(velocity, np.eye(3) * 1e-4, 0.5))
        assert spin_until(ros_executor, lambda: plans, 20.0)
        _, t, x, _ = conv.msg_to_trajectory(plans[-1])
        axis = np.array(
            [np.cos(S6.dock.arrival_heading_rad), np.sin(S6.dock.arrival_heading_rad), 0]
        )
        standoff = planner.settings.arrival_standoff_m
        # the estimate (at 0.5 s) moved on to the arrival, t0 = 0 + tf
        np.testing.assert_allclose(
            x[-1, :3], station + velocity * (t[-1] - 0.5) - standoff * axis, atol=1e-3
        )
        np.testing.assert_allclose(
            planner.replanner.dock_velocity,
            velocity,
            atol=1e-12,  # NED through ENU and back
        )
    finally:
        planner.destroy_node()
        io.destroy_node()


def test_the_estimator_publishes_the_velocity_before_each_pose(
    ros_context: Any, ros_executor: Any, spin_until: Callable[..., bool]
) -> None:
    estimator = DockEstimatorNode(
        context=ros_context,
        parameter_overrides=[*SCENARIO, Parameter("max_navigation_lag_s", value=0.5)],
    )
    assert estimator.filter_settings.motion_model == "constant_velocity"  # s6's online section
    io = Node("moving_estimator_io", context=ros_context)
    clock = io.create_publisher(Clock, topics.CLOCK, 10)
    odometry = io.create_publisher(Odometry, topics.ODOMETRY, topics.RELIABLE)
    fixes = io.create_publisher(UsblFix, topics.USBL_FIX, topics.RELIABLE)
    received: list[tuple[str, float]] = []
    velocities: list[TwistWithCovarianceStamped] = []

    def on_pose(msg: PoseWithCovarianceStamped) -> None:
        received.append(("pose", conv.time_to_seconds(msg.header.stamp)))

    def on_twist(msg: TwistWithCovarianceStamped) -> None:
        velocities.append(msg)
        received.append(("velocity", conv.time_to_seconds(msg.header.stamp)))

    io.create_subscription(PoseWithCovarianceStamped, topics.DOCK_ESTIMATE, on_pose, 20)
    io.create_subscription(TwistWithCovarianceStamped, topics.DOCK_VELOCITY, on_twist, 20)
    for node in (estimator, io):
        ros_executor.add_node(node)
    try:
        assert spin_until(
            ros_executor,
            lambda: fixes.get_subscription_count() > 0 and odometry.get_subscription_count() > 0,
            10.0,
        )
        vehicle, attitude = np.array([60.0, 55.0, 5.0]), np.array([0.0, 0.0, 0.2])
        truth = np.array([0.3, 0.0, 0.0])
        for k in range(12):
            t = float(k)
            clock.publish(Clock(clock=conv.seconds_to_time(t + 0.1)))
            odometry.publish(conv.state_to_odometry([*vehicle, *attitude], np.zeros(6), t))
            assert spin_until(
                ros_executor,
                lambda t=t: (
                    estimator._navigation.latest is not None
                    and estimator._navigation.latest.stamp_s == pytest.approx(t)
                ),
                10.0,
            )
            rho, az, el = position_to_fix(vehicle, attitude, S6.dock.position + truth * t)
            fix = UsblFix(slant_range_m=rho, azimuth_rad=az, elevation_rad=el)
            fix.sound_speed_m_s = 1500.0
            fix.header.stamp = conv.seconds_to_time(t)
            fixes.publish(fix)
            assert spin_until(ros_executor, lambda k=k: len(estimator.updates) > k, 10.0)
        assert spin_until(ros_executor, lambda: len(received) >= 2 * (12 - 2), 10.0)
        stamps = [s for kind, s in received if kind == "pose"]
        assert stamps and sorted({s for kind, s in received if kind == "velocity"}) == stamps
        _, v, _ = conv.msg_to_dock_velocity(velocities[-1])
        np.testing.assert_allclose(v, truth, atol=0.02)  # noise-free fixes: the true velocity
    finally:
        estimator.destroy_node()
        io.destroy_node()
