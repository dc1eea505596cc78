"""The online docking demo: the whole ROS graph in one process on sim time (thesis 5.4).

vehicle_sim (clock, odometry, USBL fixes) -> dock_estimator -> idvd_planner -> dock_controller ->
vehicle_sim, with mcap_recorder writing every topic, on rclpy's EventsExecutor (measured: 33x real
time against 4.6x with the SingleThreadedExecutor, back to back). As fast as possible the
simulator steps in lockstep with the controller's commands; with a real-time factor it runs on its
own timer. The nodes on one vehicle's clock share one ``/clock`` subscription
(:func:`share_sim_clock`).
The verdict is the one the graph published: each vehicle_sim's live DockingReport (the
:class:`~auv_dock_sim.core.docking.DockingVerdict` whole), as a dict by the one DockingReport
conversion, :func:`auv_dock_sim.recording.docking_report_fields`. The recording is read back for
the figures and the planner's statuses; a report it failed to record shows in ``mcap.lost``.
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
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.nodes import topics
from auv_dock_guidance.nodes.dock_controller import DockControllerNode
from auv_dock_guidance.nodes.dock_estimator import DockEstimatorNode
from auv_dock_guidance.nodes.idvd_planner import IdvdPlannerNode

from .nodes.mcap_recorder import McapRecorderNode
from .nodes.vehicle_sim import VehicleSimNode, run_lockstep
from .recording import RecordedRun, docking_report_fields, load_run, summarise


@dataclass(frozen=True)
class DemoRun:
    """Outcome of :func:`run_demo`: the recording as read back, its summary with the first
    vehicle's live verdict, and the live figures."""

    recording: RecordedRun
    summary: dict[str, Any]
    mcap_path: Path
    latencies_s: list[float]
    sim_time_s: float
    wall_time_s: float
    published: dict[str, int]
    recorded: dict[str, int]
    reports: dict[str, Any]  # namespace ("/" for one vehicle) -> its live DockingReport


class GraphBusyError(RuntimeError):
    """Another auv-dock graph runs on the demo's ROS domain (its messages would mix in)."""


#: Node names of the demo graph (each under its vehicle's namespace).
DEMO_NODES = ("vehicle_sim", "dock_estimator", "idvd_planner", "dock_controller")
#: East offset of vehicle k's true station from the scenario's (m): each vehicle of a
#: multi-vehicle demo docks at a station of its own, so cross-talk would show as a miss.
STATION_SPACING_M = 3.0


def vehicle_namespaces(vehicles: int) -> list[str]:
    """``[""]`` for one vehicle (the root namespace, as the README's topic table shows), else
    ``["v1", "v2", ...]``."""
    if vehicles < 1:
        raise ValueError(f"vehicles must be >= 1, got {vehicles}")
    return [""] if vehicles == 1 else [f"v{k + 1}" for k in range(vehicles)]


def share_sim_clock(nodes: list[Node]) -> None:
    """Drive the sim-time clocks of ``nodes``, which live in one process and listen to the same
    clock topic, from one ``/clock`` subscription: the first sim-time node's time source keeps
    its subscription and sets every other node's clock; theirs are dropped. Each rclpy node on
    sim time subscribes by itself, so every clock message would otherwise be delivered and
    decoded once per node (in the one-vehicle demo one subscription instead of four gave a 4.7 %
    higher real-time factor, medians of 6 alternating runs). ``use_sim_time`` stays true on every
    node; nodes on wall time are left alone."""
    # rclpy keeps each node's TimeSource private and offers no shared one
    sources = [(node, getattr(node, "_time_source", None)) for node in nodes]
    active = [(node, ts) for node, ts in sources if ts is not None and ts.ros_time_is_active]
    if len(active) < 2:
        return
    _, owner = active[0]
    for node, source in active[1:]:
        source.detach_node()
        owner.attach_clock(node.get_clock())


def run_demo(
    scenario: str = "s5",
    out_dir: Path = Path("out/demo"),
    *,
    real_time_factor: float = 0.0,
    seed: int = 0,
    config_dir: Path | None = None,
    progress: Callable[[float, float, int], None] | None = None,
    wall_timeout_s: float = 600.0,
    vehicles: int = 1,
    domain_id: int | None = None,
    bag: bool = False,
) -> DemoRun:
    """Run the graph until every vehicle_sim has published its DockingReport (or the wall
    timeout). With ``vehicles`` > 1 each vehicle runs in its own namespace ``v1``, ``v2``, ...
    with its own clock (``/vK/clock``) and a true station of its own (``STATION_SPACING_M``
    apart); one recorder records them all, to ``out_dir/run.mcap`` or, with ``bag``, to the
    rosbag2 bag directory ``out_dir/run`` (``run_0.mcap`` + ``metadata.yaml``).

    ``progress(sim_time_s, distance_to_dock_m, plans)`` is called about once per simulated second
    (for the first vehicle).

    Raises
    ------
    GraphBusyError
        Another auv-dock graph is on the domain (``domain_id``, default ``$ROS_DOMAIN_ID``).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    output = out_dir / ("run" if bag else "run.mcap")
    namespaces = vehicle_namespaces(vehicles)
    dock = load_scenario(scenario, config_dir).dock.position
    context = Context()
    rclpy.init(context=context, args=[], domain_id=domain_id)
    sim_time = [Parameter("use_sim_time", value=True)]
    scenario_param = [Parameter("scenario", value=scenario)]
    nodes: list[Any] = []
    graphs: list[tuple[VehicleSimNode, IdvdPlannerNode]] = []
    on_clock: list[list[Node]] = []  # per vehicle: the nodes on its clock
    try:
        refuse_if_busy(context, namespaces)
        for k, ns in enumerate(namespaces):
            remap: dict[str, Any] = (
                {}
                if not ns
                else {"namespace": ns, "cli_args": ["--ros-args", "-r", f"/clock:=/{ns}/clock"]}
            )
            station = (
                []
                if not k
                else [
                    Parameter("true_dock_from_scenario", value=False),
                    Parameter("true_dock_north_m", value=float(dock[0])),
                    Parameter("true_dock_east_m", value=float(dock[1]) + k * STATION_SPACING_M),
                    Parameter("true_dock_depth_m", value=float(dock[2])),
                ]
            )
            sim = VehicleSimNode(
                context=context,
                config_dir=config_dir,
                **remap,
                parameter_overrides=[
                    *scenario_param,
                    *station,
                    Parameter("seed", value=seed + k),
                    Parameter("real_time_factor", value=float(real_time_factor)),
                    Parameter("await_graph_s", value=0.0),
                ],
            )  # awaited below
            nodes.append(sim)
            estimator = DockEstimatorNode(
                context=context,
                config_dir=config_dir,
                **remap,
                parameter_overrides=[*sim_time, *scenario_param],
            )
            planner = IdvdPlannerNode(
                context=context,
                config_dir=config_dir,
                **remap,
                parameter_overrides=[*sim_time, *scenario_param],
            )
            controller = DockControllerNode(
                context=context,
                config_dir=config_dir,
                **remap,
                parameter_overrides=[*sim_time, *scenario_param],
            )
            nodes += [estimator, planner, controller]
            graphs.append((sim, planner))
            on_clock.append([estimator, planner, controller])
        clock_remap = (
            None if vehicles == 1 else ["--ros-args", "-r", f"/clock:=/{namespaces[0]}/clock"]
        )
        recorder = McapRecorderNode(
            context=context,
            cli_args=clock_remap,
            parameter_overrides=[
                *sim_time,
                Parameter("output", value=str(output)),
                Parameter("format", value="bag" if bag else "mcap"),
            ],
        )
        nodes.append(recorder)
        on_clock[0].append(recorder)
        for group in on_clock:
            share_sim_clock(group)
        executor = EventsExecutor(context=context)
        for node in nodes:
            executor.add_node(node)
        sims = [sim for sim, _ in graphs]
        _await_graph(executor, recorder, sims, [planner for _, planner in graphs])

        first_sim, first_planner = graphs[0]
        last_report = [-1.0]

        def on_step(node: VehicleSimNode) -> None:
            t = node.sim.t
            if progress is not None and node is first_sim and t - last_report[0] >= 1.0:
                last_report[0] = t
                distance = float(np.linalg.norm(node.sim.truth()[0][:3] - node.sim.true_dock))
                progress(
                    t,
                    distance,
                    len(first_planner.replanner.outcomes)
                    if first_planner.replanner is not None
                    else 0,
                )

        start = time.perf_counter()
        if real_time_factor > 0.0:
            deadline = time.monotonic() + wall_timeout_s
            while any(sim.report is None for sim in sims) and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.05)
                on_step(first_sim)
        else:
            run_lockstep(executor, sims, wall_timeout_s=wall_timeout_s, progress=on_step)
        wall = time.perf_counter() - start
        sim_t = float(first_sim.sim.t)
        # let the recorder take what is still in flight (the latched report, the last commands)
        settle = time.monotonic() + 1.0
        while time.monotonic() < settle:
            executor.spin_once(timeout_sec=0.05)
        published: dict[str, int] = {}
        for (sim, planner), ns in zip(graphs, namespaces):
            rp = planner.replanner
            published[topics.resolve("clock", ns) if ns else topics.CLOCK] = sim.steps + 1
            for name, n in (
                (topics.USBL_FIX, sim.fixes_published),
                (topics.TRAJECTORY, len(planner.latencies_s)),
                (topics.PLANNER_STATUS, len(rp.outcomes) if rp is not None else 0),
                (topics.DOCKING_REPORT, int(sim.report is not None)),
            ):
                published[topics.resolve(name, ns)] = n
        recorder.close()
        mcap_path = Path(recorder.output)
        recorded = dict(recorder.counts)
        latencies = [v for _, planner in graphs for v in planner.latencies_s]
        reports = {ns or "/": sim.report for sim, ns in zip(sims, namespaces)}
    finally:
        for node in reversed(nodes):
            node.destroy_node()
        rclpy.try_shutdown(context=context)
    recording = load_run(mcap_path)
    first = reports[namespaces[0] or "/"]
    # the live verdict (an empty mapping: the mission did not end, no verdict)
    verdict = docking_report_fields(first) if first is not None else {}
    return DemoRun(
        recording,
        summarise(recording, report=verdict),
        mcap_path,
        latencies,
        sim_t,
        wall,
        published,
        recorded,
        reports,
    )


def refuse_if_busy(context: Context, namespaces: list[str], listen_s: float = 1.0) -> None:
    """Raise :class:`GraphBusyError` if nodes of an auv-dock graph with these namespaces are
    already on the context's domain (listens ``listen_s`` for discovery)."""
    probe = rclpy.create_node("auv_dock_demo_probe", context=context)
    executor = SingleThreadedExecutor(context=context)
    try:
        executor.add_node(probe)
        end = time.monotonic() + listen_s
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        wanted = {("/" + ns if ns else "/", name) for ns in namespaces for name in DEMO_NODES}
        found = sorted(
            f"{ns.rstrip('/')}/{name}"
            for name, ns in probe.get_node_names_and_namespaces()
            if (ns, name) in wanted
        )
    finally:
        executor.shutdown()
        probe.destroy_node()
    if found:
        raise GraphBusyError(
            f"another auv-dock graph is running on ROS_DOMAIN_ID={context.get_domain_id()} "
            f"({', '.join(found)}): stop it, or give this demo its own domain (--domain-id)"
        )


def _await_graph(
    executor: Executor,
    recorder: McapRecorderNode,
    sims: list[VehicleSimNode],
    planners: list[IdvdPlannerNode],
    timeout_s: float = 20.0,
) -> None:
    """Spin until discovery has matched each vehicle's loop, each planner knows whether it
    resumes a mission, and the recorder subscribes to every topic."""
    names = (
        topics.ODOMETRY,
        topics.ODOMETRY_TRUTH,
        topics.USBL_FIX,
        topics.THRUST_COMMAND,
        topics.DOCK_ESTIMATE,
        topics.TRAJECTORY,
        topics.PLANNED_PATH,
        topics.PLANNER_STATUS,
        topics.NO_FLY_ZONES,
        topics.WAYPOINT,
        topics.DOCKING_REPORT,
        topics.ACTIVE_PLAN,
    )
    wanted = {topics.resolve(name, sim.get_namespace()) for sim in sims for name in names}
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        recorder.refresh()
        if (
            wanted <= set(recorder.recorded_topics)
            and all(sim.graph_ready() for sim in sims)
            and not any(planner.awaiting_resume for planner in planners)
        ):
            return
        executor.spin_once(timeout_sec=0.05)
    missing = sorted(wanted - set(recorder.recorded_topics))
    raise RuntimeError(
        f"the graph did not come up within {timeout_s:g} s (not recorded yet: "
        f"{', '.join(missing) or 'none'})"
    )


def demo_report(run: DemoRun) -> dict[str, Any]:
    """The JSON object of ``auv-dock demo --json``."""
    s = run.summary
    lat_ms = [1e3 * v for v in run.latencies_s]
    return {
        # every vehicle's live verdict (the summary holds the first vehicle's)
        "docked": all(r is not None and r.success for r in run.reports.values()),
        "errors": s["errors"],
        "tolerances": s.get("tolerances"),
        "plans": s["plans"],
        "replan_latency_ms": {
            "median": statistics.median(lat_ms) if lat_ms else None,
            "max": max(lat_ms) if lat_ms else None,
            "all": lat_ms,
        },
        "sim_time_s": run.sim_time_s,
        "wall_time_s": run.wall_time_s,
        "real_time_factor": run.sim_time_s / run.wall_time_s if run.wall_time_s > 0 else None,
        "mcap": {
            "path": str(run.mcap_path),
            "messages": s["mcap"]["messages"],
            "per_topic": run.recorded,
            "published": run.published,
            # one run's counts can only be missing; more recorded than published are
            # foreign messages (another graph on the domain), reported apart
            "lost": {
                t: n - run.recorded.get(t, 0)
                for t, n in run.published.items()
                if n > run.recorded.get(t, 0)
            },
            "foreign": {
                t: run.recorded[t] - n
                for t, n in run.published.items()
                if run.recorded.get(t, 0) > n
            },
        },
        "vehicles": {
            ns: {"docked": bool(r.success), "position_error_m": r.position_error_m}
            if r is not None
            else None
            for ns, r in run.reports.items()
        },
    }


def print_progress(t: float, distance: float, plans: int) -> None:
    print(
        f"\rt = {t:6.1f} s  distance to dock {distance:7.2f} m  plans {plans}",
        end="",
        file=sys.stderr,
        flush=True,
    )
