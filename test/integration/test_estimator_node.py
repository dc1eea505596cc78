"""dock_estimator in-process on sim time: good fixes give a latched estimate in map ENU; bad
fixes (NaN, outlier, out-of-order, stale, stale odometry) are logged with a reason (seen on
/rosout) and publish nothing."""

from __future__ import annotations

import math

import numpy as np
import pytest
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Log
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy, qos_profile_sensor_data
from rosgraph_msgs.msg import Clock

from auv_dock_guidance.core.estimation import position_to_fix
from auv_dock_guidance.nodes import conversions as cv
from auv_dock_guidance.nodes import topics
from auv_dock_guidance.nodes.dock_estimator import DockEstimatorNode
from auv_dock_msgs.msg import UsblFix

STATION = np.array([180.0, 70.0, 11.0])
RELIABLE = QoSProfile(depth=20, reliability=QoSReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1,
    reliability=QoSReliabilityPolicy.RELIABLE,
    durability=QoSDurabilityPolicy.TRANSIENT_LOCAL,
)


class Rig:
    def __init__(self, context, executor, spin_until, sensor_qos: QoSProfile = RELIABLE) -> None:
        self.node = DockEstimatorNode(
            context=context,
            parameter_overrides=[
                Parameter("use_sim_time", value=True),
                Parameter("max_fix_age_s", value=5.0),
                Parameter("max_navigation_lag_s", value=0.5),
            ],
        )
        self.io = Node("estimator_test_io", context=context)
        self.estimates: list[PoseWithCovarianceStamped] = []
        self.logs: list[str] = []
        self.clock = self.io.create_publisher(Clock, topics.CLOCK, 10)
        self.odom = self.io.create_publisher(Odometry, topics.ODOMETRY, sensor_qos)
        self.fix = self.io.create_publisher(UsblFix, topics.USBL_FIX, sensor_qos)
        self.io.create_subscription(
            PoseWithCovarianceStamped, topics.DOCK_ESTIMATE, self.estimates.append, LATCHED
        )
        self.io.create_subscription(
            Log,
            "/rosout",
            lambda m: self.logs.append(m.msg),
            QoSProfile(depth=100, reliability=QoSReliabilityPolicy.RELIABLE),
        )
        self.executor, self.spin_until = executor, spin_until
        executor.add_node(self.node)
        executor.add_node(self.io)
        assert spin_until(
            executor,
            lambda: (
                self.fix.get_subscription_count() >= 1
                and self.odom.get_subscription_count() >= 1
                and self.clock.get_subscription_count() >= 1
            ),
            20.0,
        )

    def set_time(self, t: float) -> None:
        self.clock.publish(Clock(clock=cv.seconds_to_time(t)))
        assert self.spin_until(
            self.executor,
            lambda: abs(self.node.get_clock().now().nanoseconds * 1e-9 - t) < 1e-6,
            10.0,
        )

    def send_odometry(self, t: float, position=(140.0, 60.0, 10.0), yaw=0.3) -> None:
        self.odom.publish(cv.state_to_odometry([*position, 0.02, -0.01, yaw], np.zeros(6), t))
        assert self.spin_until(
            self.executor,
            lambda: (
                self.node._navigation.latest is not None
                and self.node._navigation.latest.stamp_s == pytest.approx(t)
            ),
            10.0,
        )

    def send_fix(
        self, t: float, target, position=(140.0, 60.0, 10.0), yaw=0.3, override: dict | None = None
    ) -> str:
        rho, az, el = position_to_fix(
            np.array(position), np.array([0.02, -0.01, yaw]), np.asarray(target, dtype=float)
        )
        msg = UsblFix(slant_range_m=rho, azimuth_rad=az, elevation_rad=el, sound_speed_m_s=1500.0)
        for k, v in (override or {}).items():
            setattr(msg, k, v)
        msg.header.stamp = cv.seconds_to_time(t)
        msg.header.frame_id = topics.BODY_FRAME
        n = len(self.node.updates)
        self.fix.publish(msg)
        assert self.spin_until(self.executor, lambda: len(self.node.updates) > n, 10.0)
        return self.node.updates[-1].reason

    def destroy(self) -> None:
        self.node.destroy_node()
        self.io.destroy_node()


@pytest.fixture
def rig(ros_context, ros_executor, spin_until):
    r = Rig(ros_context, ros_executor, spin_until)
    yield r
    r.destroy()


def test_estimate_and_rejections(rig: Rig) -> None:
    rig.set_time(10.0)
    rig.send_odometry(10.0)
    reason = rig.send_fix(10.0, STATION)
    assert rig.node.updates[-1].accepted, reason
    assert rig.spin_until(rig.executor, lambda: len(rig.estimates) == 1, 10.0)
    t, pos, cov, heading = cv.msg_to_dock_estimate(rig.estimates[0])
    assert rig.estimates[0].header.frame_id == "map"
    assert t == pytest.approx(10.0)
    np.testing.assert_allclose(pos, STATION, atol=1e-6)  # an exact fix
    assert heading == pytest.approx(math.radians(225.0) - 2 * math.pi)  # S5's station heading
    # (5-35) at the ~42 m range: north sigma = 180 * 4.1e-6 * D^2
    d = float(np.linalg.norm(STATION - [140.0, 60.0, 10.0]))
    assert math.sqrt(cov[0, 0]) == pytest.approx(180.0 * 4.1e-6 * d * d, rel=1e-6)

    bad = [
        ("non-finite", lambda: rig.send_fix(10.2, STATION, override={"slant_range_m": math.nan})),
        (
            "outlier",
            lambda: (rig.send_odometry(10.5), rig.send_fix(10.5, STATION + [0.0, 30.0, 0.0]))[1],
        ),
        ("out-of-order", lambda: rig.send_fix(9.0, STATION)),
        (
            "stale fix",
            lambda: (rig.set_time(30.0), rig.send_odometry(20.0), rig.send_fix(20.0, STATION))[2],
        ),
        ("no navigation state at the fix time", lambda: rig.send_fix(29.5, STATION)),
    ]
    for word, send in bad:
        reason = send()
        assert word in reason, (word, reason)
        assert not rig.node.updates[-1].accepted
        assert rig.spin_until(
            rig.executor, lambda word=word: any(word in m for m in rig.logs), 10.0
        ), f"rejection '{word}' not logged"
    # nothing was published for the bad fixes
    rig.spin_until(rig.executor, lambda: False, 0.3)
    assert len(rig.estimates) == 1
    # a good fix later updates the estimate
    rig.send_odometry(29.8)
    rig.send_fix(29.8, STATION + [0.5, 0.0, 0.0])
    assert rig.node.updates[-1].accepted, rig.node.updates[-1].reason
    assert rig.spin_until(rig.executor, lambda: len(rig.estimates) == 2, 10.0)
    _, pos2, cov2, _ = cv.msg_to_dock_estimate(rig.estimates[1])
    assert 0.0 < pos2[0] - STATION[0] < 0.5 and np.trace(cov2) < np.trace(cov)


def test_bad_parameter_is_rejected(ros_context) -> None:
    # outside the declared range [0, 1] (rclpy refuses the override at declaration)
    with pytest.raises(Exception) as err:
        DockEstimatorNode(
            context=ros_context, parameter_overrides=[Parameter("gate_probability", value=1.5)]
        )
    assert "gate_probability" in str(err.value)


def test_a_fix_before_any_odometry_waits_for_the_first(rig: Rig) -> None:
    """Topics are not ordered with each other: at start-up (or in a replay) the first fix can
    arrive before the odometry of the same instant. It is held, not rejected."""
    rig.set_time(10.0)
    rho, az, el = position_to_fix(
        np.array([140.0, 60.0, 10.0]),
        np.array([0.02, -0.01, 0.3]),
        np.asarray(STATION, dtype=float),
    )
    msg = UsblFix(slant_range_m=rho, azimuth_rad=az, elevation_rad=el, sound_speed_m_s=1500.0)
    msg.header.stamp = cv.seconds_to_time(10.0)
    msg.header.frame_id = topics.BODY_FRAME
    rig.fix.publish(msg)
    rig.spin_until(rig.executor, lambda: False, 0.5)
    assert rig.node.updates == []  # held
    rig.send_odometry(10.0)
    assert rig.spin_until(rig.executor, lambda: len(rig.node.updates) == 1, 10.0)
    assert rig.node.updates[0].accepted, rig.node.updates[0].reason
    assert rig.spin_until(rig.executor, lambda: len(rig.estimates) == 1, 10.0)


def test_best_effort_sensor_drivers_are_heard(ros_context, ros_executor, spin_until) -> None:
    """The default sensor QoS (best effort) matches a driver publishing with SensorDataQoS."""
    rig = Rig(ros_context, ros_executor, spin_until, sensor_qos=qos_profile_sensor_data)
    try:
        rig.set_time(10.0)
        rig.send_odometry(10.0)
        assert rig.node.updates == []
        rig.send_fix(10.0, STATION)
        assert rig.node.updates[-1].accepted
        assert rig.spin_until(rig.executor, lambda: len(rig.estimates) == 1, 10.0)
    finally:
        rig.destroy()
