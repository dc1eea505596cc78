"""The idvd_planner node alone on a real DDS graph, on sim time, against synthetic inputs."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Odometry
from nav_msgs.msg import Path as PathMsg
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.nodes import conversions as conv
from auv_dock_guidance.nodes import topics
from auv_dock_guidance.nodes.idvd_planner import IdvdPlannerNode
from auv_dock_msgs.msg import NoFlyZoneArray, PlannerStatus, ReferenceTrajectory

S5 = load_scenario("s5")


class _Harness:
    """Publishes clock, odometry and estimates; collects what the planner publishes."""

    def __init__(self, context: Any, executor: Any, spin_until: Callable[..., bool]) -> None:
        import rclpy

        self.node = rclpy.create_node("planner_test_harness", context=context)
        self.planner = IdvdPlannerNode(
            context=context,
            # no controller here to resume a mission from: plan without waiting for one
            parameter_overrides=[
                Parameter("use_sim_time", value=True),
                Parameter("resume_timeout_s", value=0.0),
            ],
        )
        executor.add_node(self.node)
        executor.add_node(self.planner)
        self.executor, self.spin_until = executor, spin_until
        self.clock = self.node.create_publisher(Clock, topics.CLOCK, 10)
        self.odom = self.node.create_publisher(Odometry, topics.ODOMETRY, 10)
        self.estimate = self.node.create_publisher(
            PoseWithCovarianceStamped, topics.DOCK_ESTIMATE, topics.LATCHED
        )
        self.trajectories: list[ReferenceTrajectory] = []
        self.statuses: list[PlannerStatus] = []
        self.paths: list[PathMsg] = []
        self.zones: list[NoFlyZoneArray] = []
        self.node.create_subscription(
            ReferenceTrajectory, topics.TRAJECTORY, self.trajectories.append, topics.LATCHED
        )
        self.node.create_subscription(
            PlannerStatus, topics.PLANNER_STATUS, self.statuses.append, 10
        )
        self.node.create_subscription(
            PathMsg, topics.PLANNED_PATH, self.paths.append, topics.LATCHED
        )
        self.node.create_subscription(
            NoFlyZoneArray, topics.NO_FLY_ZONES, self.zones.append, topics.LATCHED
        )
        assert spin_until(
            executor,
            lambda: (
                self.odom.get_subscription_count() > 0
                and self.estimate.get_subscription_count() > 0
                and self.zones
            ),
            10.0,
        )

    def at(self, t: float, state7: np.ndarray) -> None:
        """Clock at t and odometry of the 7-state (level attitude, no sway)."""
        self.clock.publish(Clock(clock=conv.seconds_to_time(t)))
        eta = np.array([*state7[:3], 0.0, 0.0, state7[3]])
        c = np.array([S5.current_north_m_s, S5.current_east_m_s])
        # over-ground body velocity = water-relative + current rotated into the body frame
        cos, sin = np.cos(state7[3]), np.sin(state7[3])
        nu = np.array(
            [
                state7[4] + cos * c[0] + sin * c[1],
                -sin * c[0] + cos * c[1],
                state7[5],
                0.0,
                0.0,
                state7[6],
            ]
        )
        self.odom.publish(conv.state_to_odometry(eta, nu, t))

    def send_estimate(self, t: float, position: np.ndarray) -> None:
        self.estimate.publish(conv.dock_estimate_to_msg(position, np.eye(3), 0.0, t))

    def wait(self, predicate: Callable[[], bool], timeout_s: float = 20.0) -> bool:
        return self.spin_until(self.executor, predicate, timeout_s)


@pytest.fixture()
def harness(ros_context: Any, ros_executor: Any, spin_until: Callable[..., bool]) -> _Harness:
    h = _Harness(ros_context, ros_executor, spin_until)
    yield h
    h.planner.destroy_node()
    h.node.destroy_node()


def test_plans_on_an_estimate_and_falls_back_on_an_infeasible_one(harness: _Harness) -> None:
    start = np.array(S5.start.as_array)
    dock = np.array(S5.dock.position) + np.array([6.0, -2.0, 0.5])
    assert len(harness.zones[-1].zones) == 6
    harness.at(0.0, start)
    assert harness.wait(lambda: harness.planner.replanner is not None)
    harness.send_estimate(0.0, dock)
    assert harness.wait(lambda: harness.trajectories and harness.statuses and harness.paths)
    traj, status = harness.trajectories[-1], harness.statuses[-1]
    assert status.accepted and status.plan_id == traj.plan_id == 1, status.reason
    t0, t, x, u = conv.msg_to_trajectory(traj)
    assert t0 == pytest.approx(0.0) and t[-1] == pytest.approx(120.0)
    np.testing.assert_allclose(x[0, :3], start[:3], atol=1e-6)
    psi = S5.dock.arrival_heading_rad
    standoff = harness.planner.settings.arrival_standoff_m
    np.testing.assert_allclose(
        x[-1, :3], dock - standoff * np.array([np.cos(psi), np.sin(psi), 0.0]), atol=1e-4
    )
    assert np.all(np.diff(t) > 0) and np.all(np.abs(u[:, 0]) <= 20.0 + 1e-6)
    assert len(harness.paths[-1].poses) == t.size
    # 60 s later, on the plan: an estimate the vehicle cannot reach in the 60 s left
    harness.at(60.0, x[np.searchsorted(t, 60.0)])
    harness.send_estimate(60.0, dock + np.array([150.0, 0.0, 0.0]))
    assert harness.wait(lambda: len(harness.statuses) >= 2)
    rejected = harness.statuses[-1]
    assert not rejected.accepted and rejected.fallback_in_use
    assert "20 s later" in rejected.reason  # a later arrival was tried as well
    assert rejected.active_plan_id == 1 and "keeping plan 1" in rejected.reason
    assert len(harness.trajectories) == 1  # nothing new was published
    assert len(harness.planner.latencies_s) == 1


def test_ignores_a_non_finite_estimate(harness: _Harness) -> None:
    harness.at(0.0, np.array(S5.start.as_array))
    assert harness.wait(lambda: harness.planner.replanner is not None)
    harness.send_estimate(0.0, np.array([np.nan, 70.0, 11.0]))
    harness.wait(lambda: bool(harness.statuses), timeout_s=2.0)
    assert not harness.statuses and not harness.trajectories
    assert harness.planner.replanner.dock_position is None
