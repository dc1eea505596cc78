"""Tests of the software-in-the-loop runner (auv_dock_sim.core.sitl) and `auv-dock sitl`: closed-loop
S1 docks on the 6-DoF model with the real controller, arrival and capture detection against
constructed cases, a failed plan is not flown, seeds, and the CLI's JSON contract and exit statuses."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from auv_dock_guidance.cli import main
from auv_dock_guidance.core.config import Scenario, load_scenario
from auv_dock_guidance.core.generators import Generator, make_generator
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.result import TrajectoryResult
from auv_dock_sim.core.docking import capture_check
from auv_dock_sim.core.sim_params import SimVehicleParams, load_sim_vehicle
from auv_dock_sim.core.sitl import SitlResult, SitlSettings, run_sitl, simulate_plan

ERROR_KEYS = {"position_m", "heading_deg", "surge_m_s", "heave_m_s", "yaw_rate_deg_s"}
REPORT_KEYS = {
    "success",
    "docked",
    "errors",
    "tolerances",
    "capture",
    "tracking",
    "energy_J_actual",
    "sim_time_s",
    "wall_time_s",
    "real_time_factor",
}


@pytest.fixture(scope="module")
def idvd() -> Generator:
    return make_generator("idvd")


@pytest.fixture(scope="module")
def s1() -> Scenario:
    return load_scenario("s1")


@pytest.fixture(scope="module")
def sim() -> SimVehicleParams:
    return load_sim_vehicle("flinders_auv")


@pytest.fixture(scope="module")
def s1_run(s1: Scenario, idvd: Generator) -> SitlResult:
    return run_sitl(s1, "idvd", generator=idvd)


def test_closed_loop_s1_docks(s1_run: SitlResult, s1: Scenario) -> None:
    """IDVD plan -> 20 Hz traveling waypoint + SMC -> 6-DoF model with lag and navigation noise:
    (3-52) holds at the mouth plane, the nose is captured, the path stays near the plan."""
    r = s1_run
    assert r.plan.success and r.success and r.docked, r.message
    assert r.arrived and abs(r.arrival_time_s - s1.arrival_time_s) < 2.0
    assert r.errors is not None and all(r.within.values())
    assert r.errors.position_m < 0.15
    assert r.errors.heading_rad < s1.station.heading_tolerance_rad
    assert r.capture.captured and r.capture.radial_m < s1.station.mouth_radius_m
    assert r.tracking is not None and r.tracking.max_cross_track_m < 0.5
    assert r.energy_J_actual == pytest.approx(r.energy_J_planned, rel=0.3)
    assert r.sim_time_s >= s1.arrival_time_s and r.real_time_factor > 10.0


def test_closed_loop_s2_keeps_out_of_the_no_fly_zones(idvd: Generator) -> None:
    """S2's plan grazes its no-fly spheres (active constraints); the flown CG path must not enter
    them (clearance measured on every control step)."""
    s2 = load_scenario("s2")
    r = run_sitl(s2, "idvd", generator=idvd)
    clearance = min(
        float(np.min(np.linalg.norm(r.histories["state"][:, :3] - z.center, axis=1) - z.radius_m))
        for z in s2.no_fly_zones
    )
    assert r.nfz_min_clearance_m == pytest.approx(clearance)
    assert 0.0 <= clearance < 0.5
    assert r.docked, r.message


def test_histories_are_consistent(s1_run: SitlResult, sim: SimVehicleParams) -> None:
    h = s1_run.histories
    k = h["t"].size
    assert h["state"].shape == (k, 17) and h["command"].shape == (k - 1, 3)
    assert h["estimate"].shape == (k - 1, 7) and h["thruster_command"].shape == (k - 1, 5)
    np.testing.assert_allclose(np.diff(h["t"]), 1.0 / SitlSettings.load().control_rate_hz)
    assert np.all(np.abs(h["thruster_command"][:, 0]) <= sim.main_max_thrust_n)
    noise = h["estimate"][:, 0] - h["state"][:-1, 0]
    assert 0.0 < np.std(noise) < 0.1  # the controller saw noisy, not true, positions
    assert np.degrees(np.max(np.abs(h["state"][:, 4]))) < 5.0  # pitch stays small


def test_same_seed_same_run_and_seed_matters(s1: Scenario, idvd: Generator) -> None:
    problem = DockingProblem.from_scenario(s1)
    plan = idvd.solve(problem)
    sim = load_sim_vehicle("flinders_auv")
    a = simulate_plan(problem, plan, sim, scenario=s1, seed=5)
    b = simulate_plan(problem, plan, sim, scenario=s1, seed=5)
    c = simulate_plan(problem, plan, sim, scenario=s1, seed=6, uncertainty=0.1)
    np.testing.assert_array_equal(a.histories["state"], b.histories["state"])
    assert a.errors == b.errors
    assert c.errors != a.errors and c.uncertainty == 0.1


def test_plan_for_another_dock_does_not_arrive(
    s1: Scenario, idvd: Generator, sim: SimVehicleParams
) -> None:
    """The vehicle flies a plan to the scenario's dock while the judged station is 20 m away: no
    crossing of that station's mouth plane near it, so no arrival and no docking."""
    problem = DockingProblem.from_scenario(s1)
    plan = idvd.solve(problem)
    moved = problem.with_dock(problem.dock_position + np.array([0.0, 20.0, 0.0]))
    settings = dataclasses.replace(SitlSettings.load(), arrival_margin_s=5.0)
    r = simulate_plan(moved, plan, sim, scenario=s1, settings=settings)
    assert not r.arrived and not r.success and not r.docked
    assert r.errors is None and "no arrival" in r.message


def test_failed_plan_is_not_flown(s1: Scenario, sim: SimVehicleParams) -> None:
    problem = DockingProblem.from_scenario(s1)
    failed = TrajectoryResult(
        success=False,
        status="Infeasible",
        message="no way",
        method="fake",
        t=np.array([0.0, 1.0]),
        x=np.zeros((2, 7)),
        u=np.zeros((2, 3)),
        cost=math.nan,
        solve_time_s=0.1,
        iterations=3,
        n_decision_variables=7,
    )
    r = simulate_plan(problem, failed, sim, scenario=s1, plan_solve_time_s=0.1)
    assert not r.success and not r.docked and "planner failed" in r.message
    assert r.histories == {} and r.sim_time_s == 0.0


def _straight_run(offset_m: float, angle_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """States of a vehicle gliding at 0.4 m/s, heading ``angle_deg`` off the +x axis of a station
    at the origin, whose nose (0.6 m ahead of the CG) crosses the mouth plane x = 0 at t = 10 s,
    ``offset_m`` off the axis."""
    t = np.arange(0.0, 20.0, 0.05)
    a = math.radians(angle_deg)
    s = 0.4 * (t - 10.0)  # nose's distance travelled past the mouth plane
    states = np.zeros((t.size, 12))
    states[:, 0] = (s - 0.6) * math.cos(a)
    states[:, 1] = offset_m + (s - 0.6) * math.sin(a)
    states[:, 5] = a
    states[:, 6] = 0.4
    return states, t


@pytest.mark.parametrize(
    ("offset", "angle", "inside", "aligned"),
    [
        (0.3, 0.0, True, True),
        (0.7, 0.0, False, True),
        (0.2, 40.0, True, False),
        (-0.45, 25.0, True, True),
    ],
)
def test_capture_check_geometry(offset: float, angle: float, inside: bool, aligned: bool) -> None:
    states, t = _straight_run(offset, angle)
    cap = capture_check(
        states, t, np.zeros(3), np.array([1.0, 0.0, 0.0]), 0.6, 0.5, math.radians(30.0)
    )
    assert cap.crossed and cap.inside_mouth is inside and cap.aligned is aligned
    assert cap.axis_deg == pytest.approx(angle, abs=1e-9)
    assert cap.course_deg == pytest.approx(angle, abs=1e-6)
    assert cap.radial_m == pytest.approx(abs(offset), abs=1e-9)


def test_capture_check_no_crossing() -> None:
    states, t = _straight_run(0.0, 0.0)
    cap = capture_check(
        states[:150], t[:150], np.zeros(3), np.array([1.0, 0.0, 0.0]), 0.6, 0.5, math.radians(30.0)
    )
    assert not cap.crossed and not cap.captured


# -- CLI ---------------------------------------------------------------------------------------


def test_cli_sitl_json_contract_and_plot(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    png = tmp_path / "sitl.png"
    code = main(["sitl", "--scenario", "S1", "--seed", "2", "--json", "--plot", str(png)])
    report = json.loads(capsys.readouterr().out)
    assert code == (0 if report["docked"] else 1)
    assert REPORT_KEYS <= report.keys()
    assert set(report["errors"]) == ERROR_KEYS
    assert ERROR_KEYS <= set(report["tolerances"])
    assert {"inside_mouth", "approach_deg"} <= set(report["capture"])
    assert {"max_cross_track_m", "rms_m"} <= set(report["tracking"])
    assert report["seed"] == 2 and report["docked"] and code == 0
    assert report["real_time_factor"] == pytest.approx(report["sim_time_s"] / report["wall_time_s"])
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "argv",
    [
        ["--scenario", "s1", "--uncertainty", "1.5"],
        ["--scenario", "s1", "--seed", "-1"],
        ["--scenario", "s1", "--method", "nope"],
        ["--scenario", "no_such_scenario"],
        [],
    ],
)
def test_cli_sitl_bad_input_exits_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    try:
        code = main(["sitl", *argv])
    except SystemExit as exc:  # argparse errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error" in err
