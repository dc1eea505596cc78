"""The S5 graph as separate processes (graph_processes.py): three start orders, and nodes killed
with SIGKILL mid-run and restarted at once; every run must dock, as vehicle_sim judges it against
the TRUE station (the DockingReport in the recording).

Three runs carry the seven cases (each run costs a graph start-up and a whole mission, so the
kills ride on the start orders):

* (a) sim, estimator, planner, controller (1-2 s apart), lockstep: (e) the estimator SIGKILLed
  at t = 45 s and restarted, (f) later the controller (the lockstep simulator waits for it);
* (b) the reverse order, 4x real time: (g) the recorder SIGKILLed after the DockingReport (at 8x
  the controller's 20 Hz is 160 Hz of wall time: on 2 cores shared with another test worker its
  commands fell behind, the vehicle was 3 m off its plan at t = 7 s and missed the dock, in CI);
* (c) controller, sim, planner, estimator, 4x real time: (d) the planner SIGKILLed at t = 45 s
  and restarted. 4x, not 8x: a planner restart (imports and its NLP build) took 5-11 s of wall
  time on the 2 loaded cores here, and it must be planning before t ~ 105 s (the last replan
  the policy allows, min_time_to_go_s), i.e. within 60 s of sim time.

vehicle_sim waits for four odometry subscribers: the recorder is one.
"""

from __future__ import annotations

import re
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pytest
from graph_processes import GraphProbe, ProcessGraph, read_recording

from auv_dock_guidance.nodes import topics
from auv_dock_msgs.msg import ReferenceTrajectory
from auv_dock_sim.recording import Recording, iter_decoded_messages

MISSION_WALL_S = 120.0  # longest wall time to wait for a DockingReport
FLUSH_PERIOD_S = 1.0  # mcap_recorder's flush_period_s (config/nodes/mcap_recorder.yaml)
ARRIVAL_DELAY_STEP_S = 5.0  # idvd_planner's arrival_delay_step_s
#: estimator, planner, controller and the recorder subscribe to the odometry
SIM_GRAPH = {"await_odometry_subscribers": 4}


def start_in_order(
    graph: ProcessGraph,
    order: Sequence[str],
    delays_s: Sequence[float],
    sim_params: dict[str, object],
) -> None:
    """The recorder first (it records the whole run), then ``order`` with ``delays_s`` between
    the starts."""
    graph.recorder(graph.workdir / "run.mcap")
    for k, name in enumerate(order):
        graph.start(name, **(sim_params if name == "vehicle_sim" else {}))
        if k < len(delays_s):
            time.sleep(delays_s[k])


def logged(path: Path, topic: str) -> list[tuple[int, Any]]:
    """``(log time ns, message)`` of a topic in a recording (wall-clock log times)."""
    return [(raw.log_time_ns, msg) for raw, msg in iter_decoded_messages(path, [topic])]


def clock_at(path: Path, wall_ns: int) -> float:
    """The recorded /clock (sim time, s) at wall time ``wall_ns``: the last one logged before."""
    before = [m.clock for t, m in logged(path, topics.CLOCK) if t <= wall_ns]
    return before[-1].sec + 1e-9 * before[-1].nanosec


def first_log_ns(log: str) -> int:
    """The wall time (ns) of the first ROS log line (``[LEVEL] [sec.nsec] [node]: ...``)."""
    match = re.search(r"^\[[A-Z]+\] \[(\d+)\.(\d+)\]", log, re.M)
    assert match, log[:2000]
    return int(match[1]) * 1_000_000_000 + int(match[2].ljust(9, "0")[:9])


def stamp_s(msg: Any) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


def kill_at(graph: ProcessGraph, probe: GraphProbe, name: str, t_s: float) -> dict[str, float]:
    """SIGKILL ``name`` once the clock reaches ``t_s`` and start it again at once."""
    assert probe.wait_sim_time(t_s, MISSION_WALL_S), f"the clock never reached {t_s} s"
    sim_t = probe.sim_time
    assert graph[name].kill() == -9
    killed_ns = time.time_ns()
    graph[name].restart()
    return {"sim_t": sim_t, "killed_ns": killed_ns, "restarted_wall": time.monotonic()}


def check_docked_and_clean(
    graph: ProcessGraph, probe: GraphProbe, run: Any, killed: Sequence[str] = ()
) -> None:
    """The report docked (live and in the recording), the t = 0 fix and the first plan were not
    lost, and every process ended as asked: killed starts with -9, the rest cleanly (0)."""
    logs = graph.logs()
    assert probe.report is not None and probe.report.success, logs
    assert run.report is not None and run.report["docked"], (run.report, logs)
    estimates = logged(run.path, topics.DOCK_ESTIMATE)
    # the first fix is at the first step (t = 0, or 0.05 s in lockstep: the step after the
    # first publication); the next one at 40 s
    assert estimates and stamp_s(estimates[0][1]) <= 0.05 + 1e-9, "the t = 0 fix was lost"
    assert run.plans and run.plans[0].t[0] < 10.0, [p.t[0] for p in run.plans]
    graph.stop()
    assert graph.deaths() == {}, logs
    for name, process in graph.nodes.items():
        ends = [(e.returncode, e.signal_sent) for e in process.exits]
        want = [(-9, "SIGKILL")] * (process.starts - 1) if name in killed else []
        if name == "mcap_recorder" and "mcap_recorder" in killed:
            continue
        assert ends[: len(want)] == want, (name, ends)
        assert ends[-1][0] == 0, (name, ends, process.log()[-3000:])


def test_sim_first_then_estimator_planner_controller_with_estimator_and_controller_restarts(
    process_graph: ProcessGraph, graph_probe: GraphProbe
) -> None:
    """(a) in lockstep; (e) estimator SIGKILL at t = 45 s, (f) controller SIGKILL at t = 60 s."""
    start = time.monotonic()
    start_in_order(
        process_graph,
        ["vehicle_sim", "dock_estimator", "idvd_planner", "dock_controller"],
        [1.0, 2.0, 1.5],
        SIM_GRAPH,
    )
    active = graph_probe.follow(topics.ACTIVE_PLAN, ReferenceTrajectory, topics.LATCHED)
    estimator = kill_at(process_graph, graph_probe, "dock_estimator", 45.0)
    controller = kill_at(process_graph, graph_probe, "dock_controller", 60.0)
    report = graph_probe.wait_report(MISSION_WALL_S)
    assert report is not None, process_graph.logs()
    back = [(w, m) for w, m in active.items if w > controller["restarted_wall"] and m.plan_id]
    process_graph["mcap_recorder"].interrupt()
    run = read_recording(process_graph.workdir / "run.mcap")
    check_docked_and_clean(
        process_graph, graph_probe, run, killed=("dock_estimator", "dock_controller")
    )

    # (e) the restarted estimator published the next fix's estimate, and a plan was made on it
    kill_ns = estimator["killed_ns"]
    later = [(t, m) for t, m in logged(run.path, topics.DOCK_ESTIMATE) if t > kill_ns]
    assert later, "the restarted estimator published no estimate"
    new_estimate_ns, new_estimate = later[0]
    assert stamp_s(new_estimate) == pytest.approx(80.0, abs=0.1), [stamp_s(m) for _, m in later]
    replans = [m for t, m in logged(run.path, topics.PLANNER_STATUS) if t > new_estimate_ns]
    assert (
        replans and replans[0].accepted and replans[0].reason.startswith("new station estimate")
    ), [(m.plan_id, m.accepted, m.reason) for m in replans]

    # (f) the restarted controller took the latched plan the killed one was flying ...
    flying_at_kill = [
        m.plan_id for w, m in active.items if w < controller["restarted_wall"] and m.plan_id
    ][-1]
    assert back, "the restarted controller never latched a plan"
    assert back[0][1].plan_id == flying_at_kill
    echoes = [m for t, m in logged(run.path, topics.ACTIVE_PLAN) if t > controller["killed_ns"]]
    assert any(m.plan_id == flying_at_kill for m in echoes)
    # ... and the lockstep simulator did not fly on without a controller: the sim time (the
    # recorded /clock) from the kill to the restarted controller's first log line (a volatile
    # stream such as its commands reaches the recorder only once discovery has matched them)
    up_ns = first_log_ns(process_graph["dock_controller"].log(2))
    without = clock_at(run.path, up_ns) - clock_at(run.path, controller["killed_ns"])
    assert 0.0 <= without < 0.5, (without, up_ns - controller["killed_ns"])
    print(
        f"\n(a)+(e)+(f): docked, position error {run.report['errors']['position_m']:.3f} m; "
        f"estimator killed at t = {estimator['sim_t']:.2f} s (its restart's first estimate: "
        f"the t = {stamp_s(new_estimate):.1f} s fix, plan {replans[0].plan_id} on it); "
        f"controller killed at t = {controller['sim_t']:.2f} s, {without:.2f} s of sim time "
        f"without one; wall "
        f"{time.monotonic() - start:.1f} s"
    )


def test_reverse_order_docks_and_a_killed_recorder_keeps_the_report(
    process_graph: ProcessGraph, graph_probe: GraphProbe
) -> None:
    """(b) controller, planner, estimator, sim at 4x real time; (g) the recorder SIGKILLed once
    the DockingReport is out, while the controller's watchdog and the diagnostics still flow."""
    start = time.monotonic()
    start_in_order(
        process_graph,
        ["dock_controller", "idvd_planner", "dock_estimator", "vehicle_sim"],
        [1.0, 1.0, 1.5],
        {**SIM_GRAPH, "real_time_factor": 4.0},
    )
    report = graph_probe.wait_report(MISSION_WALL_S)
    assert report is not None, process_graph.logs()
    time.sleep(2.0)  # the streams go on: /diagnostics (1 Hz per node), watchdog commands
    assert process_graph["mcap_recorder"].kill() == -9
    killed_ns = time.time_ns()
    path = process_graph.workdir / "run.mcap"
    recording = Recording(path)  # scans: the file has no footer
    scan = recording.scan
    assert not scan.finalised and not scan.damaged and scan.messages > 0, scan.describe()
    lost_s = 1e-9 * (killed_ns - scan.log_end_ns)
    assert 0.0 <= lost_s <= FLUSH_PERIOD_S + 0.5, scan.describe()
    run = read_recording(path)
    check_docked_and_clean(process_graph, graph_probe, run, killed=("mcap_recorder",))
    assert run.report["errors"]["position_m"] == pytest.approx(report.position_error_m)
    print(
        f"\n(b)+(g): docked, position error {report.position_error_m:.3f} m; recorder "
        f"SIGKILL: {scan.messages} messages recovered, the last {lost_s:.2f} s lost; wall "
        f"{time.monotonic() - start:.1f} s"
    )


def test_controller_sim_planner_estimator_and_a_planner_killed_mid_run(
    process_graph: ProcessGraph, graph_probe: GraphProbe
) -> None:
    """(c) controller, sim, planner, estimator at 4x real time; (d) the planner SIGKILLed at
    t = 45 s and restarted: it resumes the mission from the controller's active plan (plan ids
    after it, its arrival time) and the vehicle docks."""
    start = time.monotonic()
    start_in_order(
        process_graph,
        ["dock_controller", "vehicle_sim", "idvd_planner", "dock_estimator"],
        [2.0, 1.0, 1.0],
        {**SIM_GRAPH, "real_time_factor": 4.0},
    )
    planner = kill_at(process_graph, graph_probe, "idvd_planner", 45.0)
    report = graph_probe.wait_report(MISSION_WALL_S)
    assert report is not None, process_graph.logs()
    process_graph["mcap_recorder"].interrupt()
    run = read_recording(process_graph.workdir / "run.mcap")
    check_docked_and_clean(process_graph, graph_probe, run, killed=("idvd_planner",))

    plans = logged(run.path, topics.TRAJECTORY)
    before = [m for t, m in plans if t < planner["killed_ns"]]
    after = [m for t, m in plans if t > planner["killed_ns"]]
    assert before and after, process_graph["idvd_planner"].log()
    last_killed = before[-1]
    first_restarted = after[0]
    assert first_restarted.plan_id > max(m.plan_id for m in before)
    # the statuses say the same. planner/status is volatile, so the restarted planner's first
    # one can be published before discovery has matched the recorder to its new publisher
    # (the latched trajectory is delivered on matching): the recorded ones continue the ids
    statuses = [
        m
        for t, m in logged(run.path, topics.PLANNER_STATUS)
        if t > planner["killed_ns"] and m.accepted
    ]
    assert statuses and statuses[0].plan_id >= first_restarted.plan_id
    assert all(m.plan_id > last_killed.plan_id for m in statuses)
    # it resumed the killed planner's mission: its arrival, or that delayed by whole steps
    arrival = lambda m: stamp_s(m) + m.points[-1].time_from_start_s  # noqa: E731
    delay = arrival(first_restarted) - arrival(last_killed)
    steps = delay / ARRIVAL_DELAY_STEP_S
    assert delay >= -1e-3 and abs(steps - round(steps)) < 1e-3, delay
    assert f"resuming the mission of plan {last_killed.plan_id}" in process_graph[
        "idvd_planner"
    ].log(2)
    print(
        f"\n(c)+(d): docked, position error {report.position_error_m:.3f} m; planner killed "
        f"at t = {planner['sim_t']:.2f} s after plan {last_killed.plan_id}, restarted one's "
        f"first plan {first_restarted.plan_id} at t = {stamp_s(first_restarted):.1f} s "
        f"(arrival {arrival(first_restarted):.1f} s); wall {time.monotonic() - start:.1f} s"
    )
