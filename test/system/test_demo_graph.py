"""The whole S5 graph in one process (auv-dock demo), its recording, and a replay of the recording
into a fresh estimator + planner."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from auv_dock_sim.demo import DemoRun, demo_report, run_demo
from auv_dock_sim.recording import load_run

VENV_BIN = Path(sys.executable).parent


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory, private_domain_id: int) -> DemoRun:
    return run_demo("s5", tmp_path_factory.mktemp("demo"), seed=0, domain_id=private_domain_id)


def test_s5_docks_with_every_plan_accepted_and_feasible(demo: DemoRun) -> None:
    report = demo_report(demo)
    assert report["docked"], demo.summary
    errors, tol = report["errors"], report["tolerances"]
    for key, value in errors.items():
        assert value <= tol[key], (key, value, tol[key])
    plans = report["plans"]
    assert plans["count"] >= 3 and plans["accepted"] == plans["count"] == plans["trajectories"]
    assert len(report["replan_latency_ms"]["all"]) == plans["accepted"]
    # the plans end at 120 s, arrival_standoff_m (0.5 m for S5) short of the estimate on the
    # station's axis; the controller flies the rest at the arrival surge
    assert 119.0 <= report["sim_time_s"] <= 125.0


def test_the_graph_and_the_core_online_loop_give_the_same_outcome(demo: DemoRun) -> None:
    """One seed, two hosts of the same core objects (docs/design.md §13): both dock, with as many
    plans give or take 2 and position errors within 0.1 m. Not equal: on the graph a plan reaches
    the controller after its solve's wall time (several sim steps at ~10x real time) and the
    callbacks run in the executor's order, where the core loop applies each in the step it
    was made."""
    from auv_dock_guidance.core.config import load_scenario
    from auv_dock_sim.core.online import run_online

    graph = demo_report(demo)
    core = run_online(load_scenario("s5"), seed=0)
    assert graph["docked"] and core.docked, (graph["errors"], core.verdict.message)
    assert core.verdict.errors is not None
    assert abs(graph["errors"]["position_m"] - core.verdict.errors.position_m) < 0.1
    assert abs(graph["plans"]["count"] - len(core.plans)) <= 2


def test_recording_lost_nothing_and_decodes_without_ros(demo: DemoRun) -> None:
    report = demo_report(demo)
    assert report["mcap"]["lost"] == {}, report["mcap"]
    for topic, n in demo.published.items():
        assert demo.recorded[topic] == n, topic
    # an independent reader in a process that never imports rclpy
    code = (
        "import json, sys\n"
        "from mcap_ros2.reader import read_ros2_messages\n"
        "counts = {}\n"
        "for m in read_ros2_messages(sys.argv[1]):\n"
        "    counts[m.channel.topic] = counts.get(m.channel.topic, 0) + 1\n"
        "assert 'rclpy' not in sys.modules\n"
        "print(json.dumps(counts))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, str(demo.mcap_path)],
        check=True,
        capture_output=True,
        text=True,
        timeout=120,
    )
    # channels without messages (the lifecycle transition events before the recording began)
    # have nothing to decode
    assert json.loads(out.stdout) == {t: n for t, n in demo.recorded.items() if n}


def test_recording_passes_mcap_doctor(demo: DemoRun) -> None:
    result = subprocess.run(
        [str(VENV_BIN / "pymcap-cli"), "doctor", str(demo.mcap_path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_replay_into_fresh_estimator_and_planner_reproduces_the_plans(
    demo: DemoRun, ros_context: Any, spin_until: Any
) -> None:
    from rclpy.experimental import EventsExecutor
    from rclpy.parameter import Parameter

    from auv_dock_guidance.nodes import topics
    from auv_dock_guidance.nodes.dock_estimator import DockEstimatorNode
    from auv_dock_guidance.nodes.idvd_planner import IdvdPlannerNode
    from auv_dock_sim.nodes.mcap_replay import McapReplayNode

    sim_time = Parameter("use_sim_time", value=True)
    scenario = Parameter("scenario", value="s5")  # the demo's (the nodes' default is s5_thesis)
    # replay runs on the wall clock: on a loaded machine a fix may be handled seconds (of sim
    # time) after its stamp, which the estimator would call stale; that is not what this tests
    estimator = DockEstimatorNode(
        context=ros_context,
        parameter_overrides=[sim_time, scenario, Parameter("max_fix_age_s", value=60.0)],
    )
    # no controller here: a planner waits resume_timeout_s (wall) for one's active plan
    planner = IdvdPlannerNode(
        context=ros_context,
        parameter_overrides=[sim_time, scenario, Parameter("resume_timeout_s", value=0.0)],
    )
    replay = McapReplayNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("input", value=str(demo.mcap_path)),
            Parameter("rate", value=4.0),
            Parameter("topics", value=[topics.ODOMETRY, topics.USBL_FIX, topics.THRUST_COMMAND]),
            Parameter("start_paused", value=True),
        ],
    )
    executor = EventsExecutor(context=ros_context)
    for node in (estimator, planner, replay):
        executor.add_node(node)
    try:
        assert spin_until(
            executor,
            lambda: (
                replay.count_subscribers(topics.ODOMETRY) >= 2
                and replay.count_subscribers(topics.USBL_FIX) >= 1
            ),
            20.0,
        )
        replay.start()
        assert spin_until(executor, lambda: replay.finished, 120.0)
        spin_until(executor, lambda: False, 1.0)
        outcomes = [o for o in planner.replanner.outcomes if o.accepted]
    finally:
        for node in (replay, planner, estimator):
            node.destroy_node()
    recorded = load_run(demo.mcap_path).plans
    assert len(outcomes) == len(recorded), (
        [(o.plan_id, o.t0, o.accepted, o.reason) for o in planner.replanner.outcomes],
        [(u.accepted, u.reason) for u in estimator.updates],
    )
    for mine, theirs in zip(outcomes, recorded):
        # the same fixes and navigation give the same station estimate, hence the same target
        x, _ = mine.result.sample(np.array([mine.result.tf]))
        np.testing.assert_allclose(x[0, :3], theirs.states[-1, :3], atol=1e-6)
        # the start is the latest odometry when the estimate arrived; replay runs on the wall
        # clock, so on a loaded machine that can be some odometry samples later
        assert mine.t0 == pytest.approx(theirs.t[0], abs=1.0)
        assert mine.result.cost == pytest.approx(theirs.cost, rel=0.02)


def test_s6_the_towed_station_is_docked_at_on_the_graph(
    tmp_path: Path, private_domain_id: int
) -> None:
    """The moving station end to end on the graph (docs/design.md §17): the estimator's velocity
    reaches the planner, the plans intercept the station where it will be, and the simulator
    judges the arrival in the station's frame."""
    from auv_dock_guidance.core.config import load_scenario

    run = run_demo("s6", tmp_path, seed=0, domain_id=private_domain_id)
    report = demo_report(run)
    assert report["docked"], run.summary
    assert run.recorded.get("/dock/velocity_estimate", 0) == run.recorded["/dock/pose_estimate"]
    dock = load_scenario("s6").dock
    assert dock.velocity is not None
    last = run.recording.plans[-1]  # ends the standoff short of the station at its arrival
    station = dock.position + dock.velocity * last.t[-1]
    assert float(np.linalg.norm(last.states[-1, :3] - station)) < 0.5 + 0.2
