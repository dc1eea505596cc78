"""vehicle_sim in-process: it publishes /clock, estimated and true odometry and USBL fixes at
t_update, and a DockingReport at the mission timeout when flown open loop; with dock_controller
and an IDVD plan of S1 on one executor (sim time, lockstep) it docks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy
from rosgraph_msgs.msg import Clock

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.estimation import fix_to_position
from auv_dock_guidance.core.generators import make_generator
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.nodes import conversions as cv
from auv_dock_guidance.nodes import topics
from auv_dock_guidance.nodes.dock_controller import DockControllerNode
from auv_dock_msgs.msg import DockingReport, ReferenceTrajectory, UsblFix
from auv_dock_sim.nodes.vehicle_sim import VehicleSimNode

RELIABLE = QoSProfile(depth=1000, reliability=QoSReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(
    depth=1,
    reliability=QoSReliabilityPolicy.RELIABLE,
    durability=QoSDurabilityPolicy.TRANSIENT_LOCAL,
)


def test_open_loop_clock_odometry_fixes_and_timeout(ros_context, ros_executor, spin_until) -> None:
    sim = VehicleSimNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("await_graph_s", value=0.0),  # this test's graph is not the whole loop
            Parameter("scenario", value="s5_thesis"),
            Parameter("mission_timeout_s", value=25.0),
            Parameter("usbl_period_s", value=10.0),
            Parameter("usbl_first_fix_s", value=0.0),
        ],
    )
    io = Node("sim_test_io", context=ros_context)
    got: dict[str, list] = {"clock": [], "odom": [], "truth": [], "fix": [], "report": []}
    io.create_subscription(Clock, topics.CLOCK, got["clock"].append, RELIABLE)
    io.create_subscription(Odometry, topics.ODOMETRY, got["odom"].append, RELIABLE)
    io.create_subscription(Odometry, topics.ODOMETRY_TRUTH, got["truth"].append, RELIABLE)
    io.create_subscription(UsblFix, topics.USBL_FIX, got["fix"].append, RELIABLE)
    io.create_subscription(DockingReport, topics.DOCKING_REPORT, got["report"].append, LATCHED)
    try:
        for n in (sim, io):
            ros_executor.add_node(n)
        assert spin_until(
            ros_executor,
            lambda: (
                sim.count_subscribers(topics.USBL_FIX) >= 1
                and sim.count_subscribers(topics.DOCKING_REPORT) >= 1
                and sim.count_subscribers(topics.ODOMETRY_TRUTH) >= 1
            ),
            20.0,
        )
        report = sim.run_until_done(ros_executor, wall_timeout_s=120.0)
        assert report is not None and not report.success
        assert spin_until(
            ros_executor,
            lambda: (
                len(got["report"]) == 1
                and len(got["clock"]) == len(got["odom"]) == len(got["truth"]) == sim.steps + 1
            ),
            20.0,
        )
    finally:
        sim.destroy_node()
        io.destroy_node()

    assert sim.sim.verdict.message.startswith("mission timeout")
    assert sim.steps == 25 * 20
    clock = [cv.time_to_seconds(c.clock) for c in got["clock"]]
    np.testing.assert_allclose(np.diff(clock), 0.05, atol=1e-9)  # advances by the step
    assert clock[0] == 0.0 and clock[-1] == pytest.approx(25.0)
    assert len(got["odom"]) == len(got["truth"]) == sim.steps + 1
    # fixes due at 0, 10, 20 s, each at the first step at or after it: 0.05, 10, 20 s
    stamps = [cv.time_to_seconds(f.header.stamp) for f in got["fix"]]
    np.testing.assert_allclose(stamps, [0.05, 10.0, 20.0], atol=1e-6)
    # each fix, inverted with the true pose at its stamp, is the S5 station within its (5-35) noise
    truth = {round(cv.time_to_seconds(o.header.stamp), 3): o for o in got["truth"]}
    station = np.array([180.0, 70.0, 11.0])
    for f, t in zip(got["fix"], stamps):
        eta, _ = cv.odometry_to_eta_nu(truth[round(t, 3)])
        p = fix_to_position(eta[0:3], eta[3:6], f.slant_range_m, f.azimuth_rad, f.elevation_rad)
        d = np.linalg.norm(station - eta[0:3])
        assert np.all(np.abs(p - station) <= 5.0 * station * 4.1e-6 * d * d + 1e-6)
        assert f.range_noise_std_m > 0.0
    # open loop at the start's equilibrium thrust: 0.3 m/s surge on the 10 deg heading plus the
    # (0.25, 0.25) m/s current; the estimate differs from the truth by the navigation noise
    eta_t, nu_t = cv.odometry_to_eta_nu(got["truth"][-1])
    eta_e, _ = cv.odometry_to_eta_nu(got["odom"][-1])
    assert nu_t[0] == pytest.approx(
        0.3 + 0.25 * (math.cos(math.radians(10)) + math.sin(math.radians(10))), abs=0.02
    )
    assert 0.0 < np.linalg.norm(eta_e[0:3] - eta_t[0:3]) < 0.2
    r = got["report"][0]
    assert not r.success and r.position_error_m == pytest.approx(
        np.linalg.norm(station - eta_t[0:3]), abs=1e-6
    )
    assert r.header.frame_id == "map_ned"
    # the verdict carried whole: no arrival, the nose never reached the mouth, S5's zones missed
    assert not r.arrived and not r.captured and math.isnan(r.capture_radial_m)
    assert r.message == sim.sim.verdict.message and r.message.startswith("mission timeout")
    assert r.nfz_min_clearance_m == sim.sim.verdict.nfz_min_clearance_m > 0.0


def test_closed_loop_s1_docks(ros_context, ros_executor, spin_until) -> None:
    scenario = load_scenario("s1")
    plan = make_generator("idvd").solve(DockingProblem.from_scenario(scenario))
    assert plan.success
    sim = VehicleSimNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("await_graph_s", value=0.0),  # this test's graph is not the whole loop
            Parameter("scenario", value="s1"),
        ],
    )
    ctl = DockControllerNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("scenario", value="s1"),
            Parameter("use_sim_time", value=True),
        ],
    )
    io = Node("closed_loop_io", context=ros_context)
    reports: list[DockingReport] = []
    io.create_subscription(DockingReport, topics.DOCKING_REPORT, reports.append, LATCHED)
    traj = io.create_publisher(ReferenceTrajectory, topics.TRAJECTORY, LATCHED)
    try:
        traj.publish(cv.trajectory_result_to_msg(plan, 0.0, plan_id=1))
        for n in (sim, ctl, io):
            ros_executor.add_node(n)
        assert spin_until(
            ros_executor,
            lambda: (
                ctl.plan_id == 1
                and sim.count_subscribers(topics.CLOCK) >= 1
                and sim.count_publishers(topics.THRUST_COMMAND) >= 1
            ),
            20.0,
        )
        report = sim.run_until_done(ros_executor, wall_timeout_s=240.0)
        assert spin_until(ros_executor, lambda: len(reports) == 1, 20.0)
    finally:
        for n in (sim, ctl, io):
            n.destroy_node()
    assert report is not None
    r = sim.sim.verdict
    assert r.arrived and report.success and reports[0].success, r.message
    # the SITL's definition of docked: the nose captured, no no-fly zone entered, and so reported
    assert r.docked and r.capture.captured and r.message == "docked"
    assert reports[0].arrived and reports[0].captured and reports[0].message == "docked"
    assert reports[0].capture_radial_m == pytest.approx(r.capture.radial_m)
    assert reports[0].capture_radial_m <= reports[0].mouth_radius_m
    # lockstep: one command per control step, none of them the safe command after the start
    assert ctl.commands_published >= sim.steps - 1 and ctl.safe_reason == ""
    # the SITL runner flies the same plan to 0.11 m / 1.0 deg (seed 0); the graph must be close
    assert r.errors.position_m < 0.3 and math.degrees(r.errors.heading_rad) < 3.0
    assert abs(r.t_s - plan.tf) < 2.0


def test_real_time_factor_paces_the_steps_on_a_wall_timer(
    ros_context, ros_executor, spin_until
) -> None:
    import time

    sim = VehicleSimNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("await_graph_s", value=0.0),  # this test's graph is not the whole loop
            Parameter("scenario", value="s1"),
            Parameter("mission_timeout_s", value=1.0),
            Parameter("real_time_factor", value=10.0),
        ],
    )
    try:
        ros_executor.add_node(sim)
        start = time.monotonic()
        assert spin_until(ros_executor, lambda: sim.report is not None, 60.0)
        wall = time.monotonic() - start
    finally:
        sim.destroy_node()
    assert sim.steps == 20 and sim.sim.t == pytest.approx(1.0)
    # paced: 1 s of sim time at 10x takes at least ~0.1 s of wall time (a lower bound only)
    assert wall >= 0.09
