"""The online docking demo: the whole ROS graph in one process on sim time (thesis 5.4).

vehicle_sim (clock, odometry, USBL fixes) -> dock_estimator -> idvd_planner -> dock_controller ->
vehicle_sim, with mcap_recorder writing every topic, on rclpy's EventsExecutor (measured: 33x real
time against 4.6x with the SingleThreadedExecutor, back to back). As fast as possible the
simulator steps in lockstep with the controller's commands; with a real-time factor it runs on its
own timer.
The run's report is computed from the recording itself (:mod:`auv_dock_sim.recording`), so what
the demo prints is what a replay of ``run.mcap`` shows.
"""

from __future__ import annotations

import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter

from auv_dock_guidance.nodes import topics
from auv_dock_guidance.nodes.dock_controller import DockControllerNode
from auv_dock_guidance.nodes.dock_estimator import DockEstimatorNode
from auv_dock_guidance.nodes.idvd_planner import IdvdPlannerNode

from .nodes.mcap_recorder import McapRecorderNode
from .nodes.vehicle_sim import VehicleSimNode
from .recording import RecordedRun, load_run, summarise


@dataclass(frozen=True)
class DemoRun:
    """Outcome of :func:`run_demo`: the recording as read back, its summary, and the live
    figures."""

    recording: RecordedRun
    summary: dict[str, Any]
    mcap_path: Path
    latencies_s: list[float]
    sim_time_s: float
    wall_time_s: float
    published: dict[str, int]
    recorded: dict[str, int]


def run_demo(scenario: str = "s5", out_dir: Path = Path("out/demo"), *,
             real_time_factor: float = 0.0, seed: int = 0, config_dir: Path | None = None,
             progress: Callable[[float, float, int], None] | None = None,
             wall_timeout_s: float = 600.0) -> DemoRun:
    """Run the graph until the vehicle_sim publishes its DockingReport (or the wall timeout).

    ``progress(sim_time_s, distance_to_dock_m, plans)`` is called about once per simulated second.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    mcap_path = out_dir / "run.mcap"
    context = Context()
    rclpy.init(context=context, args=[])
    sim_time = [Parameter("use_sim_time", value=True)]
    scenario_param = [Parameter("scenario", value=scenario)]
    nodes: list[Any] = []
    try:
        sim = VehicleSimNode(context=context, config_dir=config_dir, parameter_overrides=[
            *scenario_param, Parameter("seed", value=seed),
            Parameter("real_time_factor", value=float(real_time_factor))])
        nodes.append(sim)
        estimator = DockEstimatorNode(context=context, config_dir=config_dir,
                                      parameter_overrides=[*sim_time, *scenario_param])
        planner = IdvdPlannerNode(context=context, config_dir=config_dir,
                                  parameter_overrides=[*sim_time, *scenario_param])
        controller = DockControllerNode(context=context, config_dir=config_dir,
                                        parameter_overrides=[*sim_time, *scenario_param])
        recorder = McapRecorderNode(context=context, parameter_overrides=[
            *sim_time, Parameter("output", value=str(mcap_path))])
        nodes += [estimator, planner, controller, recorder]
        executor = EventsExecutor(context=context)
        for node in nodes:
            executor.add_node(node)
        _await_graph(executor, recorder, sim)

        dock = sim.sim.true_dock
        last_report = [-1.0]

        def on_step(node: VehicleSimNode) -> None:
            t = node.sim.t
            if progress is not None and t - last_report[0] >= 1.0:
                last_report[0] = t
                distance = float(np.linalg.norm(node.sim.truth()[0][:3] - dock))
                progress(t, distance, len(planner.replanner.outcomes)
                         if planner.replanner is not None else 0)

        start = time.perf_counter()
        if real_time_factor > 0.0:
            deadline = time.monotonic() + wall_timeout_s
            while sim.report is None and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.05)
                on_step(sim)
        else:
            sim.run_until_done(executor, wall_timeout_s=wall_timeout_s, progress=on_step)
        wall = time.perf_counter() - start
        sim_t = float(sim.sim.t)
        # let the recorder take what is still in flight (the latched report, the last commands)
        settle = time.monotonic() + 1.0
        while time.monotonic() < settle:
            executor.spin_once(timeout_sec=0.05)
        published = {topics.CLOCK: sim.steps + 1, topics.USBL_FIX: sim.fixes_published,
                     topics.TRAJECTORY: len(planner.latencies_s),
                     topics.PLANNER_STATUS: len(planner.replanner.outcomes)
                     if planner.replanner is not None else 0,
                     topics.DOCKING_REPORT: int(sim.report is not None)}
        recorder.close()
        recorded = dict(recorder.counts)
        latencies = list(planner.latencies_s)
    finally:
        for node in reversed(nodes):
            node.destroy_node()
        rclpy.try_shutdown(context=context)
    recording = load_run(mcap_path)
    return DemoRun(recording, summarise(recording), mcap_path, latencies, sim_t, wall, published,
                   recorded)


def _await_graph(executor: EventsExecutor, recorder: McapRecorderNode,
                 sim: VehicleSimNode, timeout_s: float = 20.0) -> None:
    """Spin until discovery has matched the loop and the recorder subscribes to every topic."""
    wanted = {topics.CLOCK, topics.ODOMETRY, topics.ODOMETRY_TRUTH, topics.USBL_FIX,
              topics.THRUST_COMMAND, topics.DOCK_ESTIMATE, topics.TRAJECTORY,
              topics.PLANNED_PATH, topics.PLANNER_STATUS, topics.NO_FLY_ZONES, topics.WAYPOINT,
              topics.DOCKING_REPORT}
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        recorder.refresh()
        if wanted <= set(recorder.recorded_topics) and \
                sim.count_subscribers(topics.ODOMETRY) >= 3 and \
                sim.count_publishers(topics.THRUST_COMMAND) >= 1:
            return
        executor.spin_once(timeout_sec=0.05)
    missing = sorted(wanted - set(recorder.recorded_topics))
    raise RuntimeError(f"the graph did not come up within {timeout_s:g} s (not recorded yet: "
                       f"{', '.join(missing) or 'none'})")


def demo_report(run: DemoRun) -> dict[str, Any]:
    """The JSON object of ``auv-dock demo --json``."""
    s = run.summary
    lat_ms = [1e3 * v for v in run.latencies_s]
    return {
        "docked": s["docked"],
        "errors": s["errors"],
        "tolerances": s.get("tolerances"),
        "plans": s["plans"],
        "replan_latency_ms": {"median": statistics.median(lat_ms) if lat_ms else None,
                              "max": max(lat_ms) if lat_ms else None,
                              "all": lat_ms},
        "sim_time_s": run.sim_time_s,
        "wall_time_s": run.wall_time_s,
        "real_time_factor": run.sim_time_s / run.wall_time_s if run.wall_time_s > 0 else None,
        "mcap": {"path": str(run.mcap_path), "messages": s["mcap"]["messages"],
                 "per_topic": run.recorded,
                 "published": run.published,
                 "lost": {t: n - run.recorded.get(t, 0) for t, n in run.published.items()
                          if n != run.recorded.get(t, 0)}},
    }


def print_progress(t: float, distance: float, plans: int) -> None:
    print(f"\rt = {t:6.1f} s  distance to dock {distance:7.2f} m  plans {plans}", end="",
          file=sys.stderr, flush=True)
