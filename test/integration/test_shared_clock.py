"""The demo's one ``/clock`` subscription per vehicle (:func:`auv_dock_sim.demo.share_sim_clock`):
the first sim-time node keeps its subscription and every other sim-time node's clock follows it;
a node on wall time keeps wall time."""

from __future__ import annotations

from typing import Any

import rclpy
from rclpy.context import Context
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

from auv_dock_guidance.nodes import conversions as cv
from auv_dock_sim.demo import share_sim_clock


def _clock_subscriptions(node: Any) -> int:
    return sum(1 for sub in node.subscriptions if sub.topic_name == "/clock")


def test_one_subscription_drives_every_sim_clock(
    ros_context: Context, ros_executor: Any, spin_until: Any
) -> None:
    sim_time = [Parameter("use_sim_time", value=True)]
    on_sim = [
        rclpy.create_node(f"on_sim_{k}", context=ros_context, parameter_overrides=sim_time)
        for k in range(3)
    ]
    on_wall = rclpy.create_node("on_wall", context=ros_context)
    source = rclpy.create_node("clock_source", context=ros_context)
    clock_pub = source.create_publisher(Clock, "/clock", 10)
    nodes = [*on_sim, on_wall, source]
    try:
        assert [_clock_subscriptions(n) for n in on_sim] == [1, 1, 1]
        share_sim_clock([*on_sim, on_wall])
        assert [_clock_subscriptions(n) for n in on_sim] == [1, 0, 0]
        assert _clock_subscriptions(on_wall) == 0
        for node in nodes:
            ros_executor.add_node(node)

        def published(t: float) -> bool:
            clock_pub.publish(Clock(clock=cv.seconds_to_time(t)))
            return all(n.get_clock().now().nanoseconds == int(t * 1e9) for n in on_sim)

        for t in (12.5, 13.0):
            assert spin_until(ros_executor, lambda t=t: published(t), 10.0), [
                n.get_clock().now() for n in on_sim
            ]
        assert all(n.get_parameter("use_sim_time").value for n in on_sim)
        assert on_wall.get_clock().now().nanoseconds > 1e18  # wall time: after 2001
    finally:
        for node in nodes:
            node.destroy_node()
