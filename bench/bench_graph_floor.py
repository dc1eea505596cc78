"""The fastest the demo's graph can step in rclpy: its message traffic with no work behind it.

The demo (``auv-dock demo --scenario s5``) steps in lockstep: per 50 ms step the simulator
publishes the clock, the odometry and the ground truth, the controller answers each odometry with
a thrust command and its waypoint, and the estimator, the planner and the recorder take the
odometry, the recorder every topic. This script builds that graph from bare rclpy nodes in one
process on the demo's EventsExecutor, with the same message types, QoS and subscribers
(odometry and the recorder taken raw, as the real nodes take them), whose callbacks do nothing
but answer; no simulation, estimation, planning, control or recording happens. Its real-time
factor is a ceiling for the demo's, and its ratio to the core SITL's is a floor for the graph
overhead (SITL real-time factor / demo real-time factor) that no work inside the callbacks can go
below. Both are measured in the same run, medians of ``--runs`` alternating runs:

    .venv/bin/python bench/bench_graph_floor.py [--steps 2400] [--runs 5]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import rclpy
from geometry_msgs.msg import PointStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.context import Context
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.task import Future
from rosgraph_msgs.msg import Clock

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.nodes import topics
from auv_dock_sim.core.sitl import run_sitl

DT_S = 0.05  # the demo's control period


class _Sim(Node):
    """Publishes what vehicle_sim publishes each step and waits for the step's command."""

    def __init__(self, context: Context) -> None:
        super().__init__("vehicle_sim", context=context)
        self.clock_pub = self.create_publisher(Clock, topics.CLOCK, topics.RELIABLE)
        self.odom_pub = self.create_publisher(Odometry, topics.ODOMETRY, topics.RELIABLE)
        self.truth_pub = self.create_publisher(Odometry, topics.ODOMETRY_TRUTH, topics.RELIABLE)
        self.create_subscription(WrenchStamped, topics.THRUST_COMMAND, self._on_command, 10)
        self.odom, self.truth, self.clock = Odometry(), Odometry(), Clock()
        self.awaited: Future | None = None

    def _on_command(self, _msg: WrenchStamped) -> None:
        if self.awaited is not None:
            self.awaited.set_result(True)

    def publish_step(self, k: int) -> None:
        sec, nsec = divmod(int(round(k * DT_S * 1e9)), 1_000_000_000)
        for msg in (self.odom, self.truth):
            msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nsec
            msg.pose.pose.position.x = 0.1 * k
        self.odom_pub.publish(self.odom)
        self.truth_pub.publish(self.truth)
        self.clock.clock.sec, self.clock.clock.nanosec = sec, nsec
        self.clock_pub.publish(self.clock)


class _Controller(Node):
    """Answers each odometry with a thrust command and a waypoint."""

    def __init__(self, context: Context) -> None:
        super().__init__("dock_controller", context=context)
        self.thrust_pub = self.create_publisher(WrenchStamped, topics.THRUST_COMMAND, 10)
        self.waypoint_pub = self.create_publisher(PointStamped, topics.WAYPOINT, topics.RELIABLE)
        self.create_subscription(Odometry, topics.ODOMETRY, self._on_odometry, 10, raw=True)
        self.thrust, self.waypoint = WrenchStamped(), PointStamped()

    def _on_odometry(self, _raw: bytes) -> None:
        self.thrust_pub.publish(self.thrust)
        self.waypoint_pub.publish(self.waypoint)


class _Listener(Node):
    """The estimator and the planner (odometry, raw) or the recorder (every topic, raw)."""

    def __init__(self, name: str, context: Context, types: dict[str, type]) -> None:
        super().__init__(name, context=context)
        for topic, kind in types.items():
            self.create_subscription(kind, topic, self._on_message, 10, raw=True)

    def _on_message(self, _raw: bytes) -> None:
        pass


def graph_real_time_factor(steps: int) -> float:
    """Sim time over wall time of ``steps`` lockstep steps of the bare graph."""
    context = Context()
    rclpy.init(context=context)
    try:
        sim, controller = _Sim(context), _Controller(context)
        listeners = [
            _Listener("dock_estimator", context, {topics.ODOMETRY: Odometry}),
            _Listener("idvd_planner", context, {topics.ODOMETRY: Odometry}),
            _Listener(
                "mcap_recorder",
                context,
                {
                    topics.CLOCK: Clock,
                    topics.ODOMETRY: Odometry,
                    topics.ODOMETRY_TRUTH: Odometry,
                    topics.THRUST_COMMAND: WrenchStamped,
                    topics.WAYPOINT: PointStamped,
                },
            ),
        ]
        executor = EventsExecutor(context=context)
        for node in (sim, controller, *listeners):
            executor.add_node(node)
        deadline = time.monotonic() + 10.0
        while sim.odom_pub.get_subscription_count() < 4 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        start = time.perf_counter()
        for k in range(steps):
            sim.awaited = Future()
            sim.publish_step(k)
            executor.spin_until_future_complete(sim.awaited, timeout_sec=5.0)
            if not sim.awaited.done():
                raise RuntimeError(f"no command for step {k}: is the graph matched?")
        wall = time.perf_counter() - start
        executor.shutdown()
        return steps * DT_S / wall
    finally:
        rclpy.shutdown(context=context)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=2400, help="lockstep steps (default 2400)")
    parser.add_argument("--runs", type=int, default=5, help="alternating runs (default 5)")
    args = parser.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    scenario = load_scenario("s5")
    run_sitl(scenario, "idvd", seed=0)  # warm: imports, the NLP's compiled functions
    floor, sitl = [], []
    for _ in range(args.runs):
        floor.append(graph_real_time_factor(args.steps))
        r = run_sitl(scenario, "idvd", seed=0)
        sitl.append(float(r.histories["t"][-1]) / r.wall_time_s)
    f, s = statistics.median(floor), statistics.median(sitl)
    print(
        f"bare graph, {args.steps} lockstep steps: real-time factor {f:.1f} (median of {args.runs})"
    )
    print(f"core SITL S5: real-time factor {s:.1f}")
    print(f"graph overhead floor (SITL / bare graph): {s / f:.1f}")


if __name__ == "__main__":
    main()
