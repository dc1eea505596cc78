"""Names and isolation of the demo graph: two vehicles in their own namespaces, each with its own
station 3 m from the other's and its own clock, dock in one graph without cross-talk; a demo
refuses a domain where another auv-dock graph runs."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import rclpy

from auv_dock_sim.demo import STATION_SPACING_M, GraphBusyError, demo_report, run_demo


def test_two_vehicles_dock_each_at_its_own_station(tmp_path: Path, private_domain_id: int) -> None:
    run = run_demo("s5", tmp_path, vehicles=2, domain_id=private_domain_id)
    report = demo_report(run)
    assert report["docked"], report["vehicles"]
    for ns in ("v1", "v2"):
        assert report["vehicles"][ns]["docked"], (ns, report["vehicles"])
        # the stations are 3 m apart: a vehicle steered by the other's fixes or plans would
        # miss its own by about that much (tolerance 1 m)
        assert report["vehicles"][ns]["position_error_m"] < 1.0
    assert STATION_SPACING_M > 2 * 1.0
    topics = set(run.recorded)
    for ns in ("v1", "v2"):
        assert {
            f"/{ns}/clock",
            f"/{ns}/auv/odometry",
            f"/{ns}/auv/usbl_fix",
            f"/{ns}/planner/trajectory",
            f"/{ns}/auv/docking_report",
        } <= topics
    assert not any(t.startswith("/auv/") for t in topics)  # nothing in the root namespace
    assert report["mcap"]["lost"] == {} and report["mcap"]["foreign"] == {}


def test_demo_refuses_a_domain_with_another_graph(ros_context: Any, tmp_path: Path) -> None:
    other = rclpy.create_node("vehicle_sim", context=ros_context)  # "another demo"
    try:
        with pytest.raises(GraphBusyError, match="another auv-dock graph is running"):
            run_demo("s5", tmp_path, wall_timeout_s=30.0)
    finally:
        other.destroy_node()
