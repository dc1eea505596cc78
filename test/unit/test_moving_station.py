"""Docking with a moving station (docs/design.md §17): the scenario's ``dock.velocity_m_s``, the
intercept planned by every generator, and a zero velocity that changes nothing.

Analytic cases: the station moves along the vehicle's straight path, without current.
- Fixed tf: flying at the start surge u0 is the minimum-energy plan when the station is then
  exactly met, i.e. D = (u0 - v) tf: the energy index is (X(u0) / Tu_max)^2, the drag X(u0) held
  by a constant thrust (Jensen: any other surge profile of the same mean costs more).
- Free tf, minimum time, starting at the top speed u_max the surge bound holds: the vehicle can
  only keep it, so the intercept time is D / (u_max - v).
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from auv_dock_guidance.cli import main
from auv_dock_guidance.core.config import (
    ConfigError,
    NoFlyZone,
    Objective,
    default_config_dir,
    load_scenario,
)
from auv_dock_guidance.core.evaluation import evaluate
from auv_dock_guidance.core.generators import METHODS, make_generator
from auv_dock_guidance.core.guidance import ReferencePath
from auv_dock_guidance.core.model import equilibrium_thrust
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.replanner import ReplannerSettings, replanner_for
from auv_dock_sim.core.docking import Arrival, MovingArrivalDetector, judge_docking

DISTANCE, SPEED, START_SURGE, TF = 30.0, 0.3, 0.8, 60.0  # D = (u0 - v) tf


def _scenario_file(tmp_path: Path, **dock: object) -> Path:
    """S1's vehicle, station and limits with the station ``DISTANCE`` m due north at the start
    depth, its mouth facing south (the vehicle arrives heading north), no current."""
    data = yaml.safe_load((default_config_dir() / "scenarios" / "s1.yaml").read_text())
    data.update(
        name="moving",
        vehicle="flinders_auv",
        station="funnel_default",
        current_m_s={"north": 0.0, "east": 0.0},
        start=dict(
            north_m=0,
            east_m=0,
            depth_m=5,
            heading_deg=0,
            surge_m_s=START_SURGE,
            heave_m_s=0,
            yaw_rate_deg_s=0,
        ),
        dock={"north_m": DISTANCE, "east_m": 0, "depth_m": 5, "heading_deg": 180, **dock},
        arrival={"surge_m_s": START_SURGE - SPEED, "time_s": TF},
        objective="energy",
    )
    data.pop("no_fly_zones", None)
    data.pop("online", None)
    path = tmp_path / "moving.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.fixture(scope="module")
def moving(tmp_path_factory: pytest.TempPathFactory) -> DockingProblem:
    path = _scenario_file(
        tmp_path_factory.mktemp("moving"), velocity_m_s={"north": SPEED, "east": 0.0}
    )
    return DockingProblem.from_scenario(load_scenario(path))


@pytest.fixture(scope="module")
def generators() -> dict[str, object]:
    return {method: make_generator(method) for method in METHODS}


def test_the_scenario_gives_the_station_velocity_and_rejects_one_too_fast(
    tmp_path: Path, moving: DockingProblem
) -> None:
    np.testing.assert_array_equal(moving.dock_velocity, [SPEED, 0.0, 0.0])
    np.testing.assert_allclose(moving.dock_position_at(TF), [DISTANCE + SPEED * TF, 0.0, 5.0])
    assert moving.arrival_surge_offset() == pytest.approx(SPEED)  # no current
    rest = load_scenario(_scenario_file(tmp_path, velocity_m_s={"north": 0.0, "east": 0.0}))
    assert rest.dock.velocity is None  # a zero velocity is a station at rest
    fastest = moving.vehicle.max_surge_m_s(moving.limits.surge_thrust_n)
    assert equilibrium_thrust(fastest, 0.0, 0.0, moving.vehicle)[0] == pytest.approx(
        moving.limits.surge_thrust_n
    )
    too_fast = _scenario_file(tmp_path, velocity_m_s={"north": 0.0, "east": fastest + 0.01})
    with pytest.raises(ConfigError, match=r"dock\.velocity_m_s.*cannot be beaten"):
        load_scenario(too_fast)


def test_the_earliest_straight_intercept_is_the_root_of_the_closing_quadratic(
    moving: DockingProblem,
) -> None:
    assert moving.intercept_time_s(START_SURGE) == pytest.approx(TF)  # D / (u - v)
    assert moving.intercept_time_s(SPEED) is None  # never catches up
    assert moving.intercept_time_s(0.1) is None
    head_on = dataclasses.replace(moving, dock_velocity=np.array([-SPEED, 0.0, 0.0]))
    assert head_on.intercept_time_s(START_SURGE) == pytest.approx(DISTANCE / (START_SURGE + SPEED))


@pytest.mark.parametrize("method", METHODS)
def test_every_generator_flies_the_analytic_fixed_time_intercept(
    method: str, moving: DockingProblem, generators: dict
) -> None:
    result = generators[method].solve(moving)
    assert result.success, result.message
    ev = evaluate(moving, result)  # re-integrates the controls, the target at x_d + v tf
    drag = equilibrium_thrust(START_SURGE, 0.0, 0.0, moving.vehicle)[0]
    assert ev.energy_index == pytest.approx((drag / moving.limits.surge_thrust_n) ** 2, rel=1e-6)
    assert ev.terminal_error.position_m < 1e-6 and ev.terminal_error.surge_m_s < 1e-6
    np.testing.assert_allclose(result.x[-1, :3], moving.dock_position_at(TF), atol=1e-6)
    assert result.x[-1, 4] == pytest.approx(START_SURGE, abs=1e-6)  # u_f + v relative
    assert ev.reintegration_max_deviation_m < 1e-4


def test_every_generator_agrees_on_the_minimum_time_intercept(
    moving: DockingProblem, generators: dict
) -> None:
    top = moving.vehicle.max_surge_m_s(moving.limits.surge_thrust_n)
    start = moving.start.copy()
    start[4] = top
    problem = dataclasses.replace(
        moving,
        start=start,
        start_thrust=equilibrium_thrust(top, 0.0, 0.0, moving.vehicle),
        arrival_time_s=None,
        arrival_surge_m_s=None,
        objective=Objective(energy_weight=0.0, time_weight=1.0),
    )
    analytic = DISTANCE / (top - SPEED)
    tf = {}
    for method, gen in generators.items():
        result = gen.solve(problem)
        assert result.success, (method, result.message)
        ev = evaluate(problem, result)
        assert ev.terminal_error.position_m < 1e-5, method
        np.testing.assert_allclose(result.x[-1, :3], problem.dock_position_at(result.tf), atol=1e-5)
        tf[method] = result.tf
    pseudospectral = [tf[m] for m in METHODS if m != "idvd"]
    for t in pseudospectral:
        assert t == pytest.approx(analytic, rel=1e-4)
    assert max(pseudospectral) / min(pseudospectral) - 1.0 < 2e-3
    assert tf["idvd"] == pytest.approx(analytic, rel=0.05)
    assert max(tf.values()) < TF  # faster than the fixed-time intercept


def test_a_zero_velocity_plans_todays_docking_exactly(tmp_path: Path, generators: dict) -> None:
    """In a scenario a zero velocity is a station at rest: today's plans, to the bit. The moving
    form itself, given v = 0 and the same closing speed (u_f + c . a, its arrival surge being
    relative to the station, current included), plans the same optimum."""
    for method, name in [("idvd", "s1"), ("lgl", "s1"), ("idvd", "s5")]:
        data = yaml.safe_load((default_config_dir() / "scenarios" / f"{name}.yaml").read_text())
        data["dock"]["velocity_m_s"] = {"north": 0.0, "east": 0.0}
        path = tmp_path / f"{name}_zero.yaml"
        path.write_text(yaml.safe_dump(data))
        zero = DockingProblem.from_scenario(load_scenario(path))
        rest = DockingProblem.from_scenario(load_scenario(name))
        assert zero.dock_velocity is None
        a, b = generators[method].solve(rest), generators[method].solve(zero)
        assert (a.cost, a.iterations, a.tf) == (b.cost, b.iterations, b.tf), (method, name)
        np.testing.assert_array_equal(a.x, b.x)
        np.testing.assert_array_equal(a.u, b.u)
        if rest.arrival_surge_m_s is None:
            continue  # a free arrival surge: its bounds are the form's own
        closing = (
            rest.arrival_surge_m_s
            - rest.arrival_surge_offset()
            + (
                rest.current.north * np.cos(rest.arrival_heading_rad)
                + rest.current.east * np.sin(rest.arrival_heading_rad)
            )
        )
        moving_form = dataclasses.replace(
            rest, dock_velocity=np.zeros(3), arrival_surge_m_s=closing
        )
        c = generators[method].solve(moving_form)
        assert c.success and c.cost == pytest.approx(a.cost, rel=1e-9), (method, name)
        np.testing.assert_allclose(c.x, a.x, atol=1e-6)


def test_plan_reports_the_intercept_and_exits_1_when_there_is_none(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _scenario_file(tmp_path, velocity_m_s={"north": SPEED, "east": 0.0})
    assert main(["plan", "--scenario-file", str(path), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["station_velocity_m_s"] == [SPEED, 0.0]
    np.testing.assert_allclose(report["intercept_position_m"], [DISTANCE + SPEED * TF, 0, 5])
    assert report["arrival_surge_relative_m_s"] == pytest.approx(START_SURGE - SPEED, abs=1e-6)
    short = yaml.safe_load(path.read_text())
    short["arrival"]["time_s"] = 20.0  # the station is then 36 m off, more than 20 s can cover
    path.write_text(yaml.safe_dump(short))
    assert main(["plan", "--scenario-file", str(path)]) == 1
    assert "no intercept" in capsys.readouterr().err
    short["dock"]["velocity_m_s"] = {"north": 2.0, "east": 0.0}  # faster than the vehicle
    path.write_text(yaml.safe_dump(short))
    assert main(["plan", "--scenario-file", str(path)]) == 2
    assert "dock.velocity_m_s" in capsys.readouterr().err


# -- online pieces: the simulator's station frame, the replanner's predicted station -------------
def test_the_moving_mouth_plane_is_crossed_when_the_vehicle_overtakes_the_station() -> None:
    """A vehicle on the axis at u overtakes a station D ahead moving at v along it at
    D / (u - v): the detector finds that time and place exactly, whatever the step."""
    u, v, dt = 0.8, SPEED, 0.05
    detector = MovingArrivalDetector(
        np.array([DISTANCE, 0.0, 5.0]), np.array([v, 0.0, 0.0]), 0.0, radius_m=2.0
    )
    x_prev, t, arrival = [0.0, 0.0, 5.0, *[0.0] * 9], 0.0, None
    while arrival is None:
        x = [u * (t + dt), 0.0, 5.0, *[0.0] * 9]
        detector.move_to(t + dt)
        if detector.reached(x):
            arrival = detector.crossing(x_prev, x, t, dt)
        x_prev, t = x, t + dt
    t_cross, state = arrival
    assert t_cross == pytest.approx(DISTANCE / (u - v), abs=1e-9)
    assert state[0] == pytest.approx(DISTANCE + v * t_cross, abs=1e-9)


def test_docking_is_judged_in_the_moving_stations_frame() -> None:
    """The same relative arrival judged on a ground history (the station moving) and on the
    history relative to it (the station at rest) gives the same verdict; the no-fly zones
    stay where they are on the ground."""
    scenario = load_scenario("s5_thesis")
    station = scenario.station
    v = np.array([SPEED, 0.0, 0.0])
    t = np.linspace(0.0, 10.0, 201)
    relative = np.zeros((t.size, 12))
    relative[:, 0] = -2.0 + 0.3 * t  # crosses the mouth (north) at t = 6.67 s
    relative[:, 2] = 5.0
    relative[:, 6] = 0.3 + SPEED  # surge through the water: 0.3 relative (no current)
    ground = relative.copy()
    ground[:, 0] += SPEED * t
    k = int(np.argmax(relative[:, 0] >= 0.0))
    frac = -relative[k - 1, 0] / (relative[k, 0] - relative[k - 1, 0])
    t_s = t[k - 1] + frac * (t[k] - t[k - 1])
    arrivals = [
        Arrival(t_s, states[k - 1] + frac * (states[k] - states[k - 1]), k)
        for states in (relative, ground)
    ]
    common = dict(station=station, dock=np.array([0.0, 0.0, 5.0]), arrival_heading_rad=0.0)
    common["nose_x_m"] = 0.5
    at_rest = judge_docking(
        t, relative, arrivals[0], np.array([0, 0, 5, 0, 0.3 + SPEED, 0, 0.0]), **common
    )
    moving = judge_docking(
        t,
        ground,
        arrivals[1],
        np.array([0, 0, 5, 0, 0.3 + SPEED, 0, 0.0]),
        station_velocity=v,
        **common,
    )
    assert at_rest.docked and moving.docked
    assert moving.errors.position_m == pytest.approx(at_rest.errors.position_m, abs=1e-12)
    assert moving.capture.approach_deg == pytest.approx(at_rest.capture.approach_deg, abs=1e-9)
    zone = NoFlyZone(north_m=3.5, east_m=0.0, depth_m=5.0, radius_m=0.5)  # on the ground track
    hit = judge_docking(
        t,
        ground,
        arrivals[1],
        np.array([0, 0, 5, 0, 0.3 + SPEED, 0, 0.0]),
        station_velocity=v,
        no_fly_zones=(zone,),
        **common,
    )
    assert not hit.docked and "no-fly zone entered" in hit.message


def test_the_replanner_plans_the_intercept_of_the_predicted_station(
    moving: DockingProblem, generators: dict
) -> None:
    replanner = replanner_for(moving, generators["idvd"], ReplannerSettings(arrival_standoff_m=0.5))
    estimate, velocity = np.array([DISTANCE + 0.1, 0.0, 5.0]), np.array([SPEED, 0.0, 0.0])
    replanner.update_dock(estimate, stamp_s=2.0, velocity=velocity)
    np.testing.assert_allclose(replanner.station_at(12.0), estimate + 10.0 * velocity)
    state = moving.start.copy()
    problem = replanner.problem_at(4.0, state, None)
    # from where the estimate puts the station at t = 4 s, at its velocity, 0.5 m short
    np.testing.assert_allclose(problem.dock_position, estimate + 2.0 * velocity - [0.5, 0, 0])
    np.testing.assert_array_equal(problem.dock_velocity, velocity)
    assert problem.arrival_time_s == pytest.approx(TF - 4.0)
    outcome = replanner.replan(4.0, state, None, "test")
    assert outcome.accepted, outcome.reason
    end = outcome.result.x[-1, :3]
    np.testing.assert_allclose(end, replanner.aim_point(TF), atol=1e-6)
    np.testing.assert_allclose(replanner.aimed_station_at(TF), estimate + (TF - 2.0) * velocity)
    with pytest.raises(ValueError, match="at rest"):
        replanner_for(
            DockingProblem.from_scenario(load_scenario("s1")),
            generators["idvd"],
            ReplannerSettings(),
        ).update_dock(estimate, stamp_s=2.0, velocity=velocity)


def test_a_moving_stations_estimates_are_compared_where_they_put_it_at_the_arrival(
    moving: DockingProblem, generators: dict
) -> None:
    """The same position with a velocity 0.05 m/s off moves the station 2.8 m at the arrival,
    56 s later: that triggers a replan, though the positions now agree."""
    settings = ReplannerSettings(arrival_standoff_m=0.5, dock_change_threshold_m=1.0)
    replanner = replanner_for(moving, generators["idvd"], settings)
    estimate, velocity = np.array([DISTANCE, 0.0, 5.0]), np.array([SPEED, 0.0, 0.0])
    replanner.update_dock(estimate, stamp_s=4.0, velocity=velocity)
    assert replanner.replan(4.0, moving.start.copy(), None, "first").accepted
    assert not replanner.update_dock(estimate + velocity, stamp_s=5.0, velocity=velocity)
    assert replanner.update_dock(estimate + velocity, stamp_s=5.0, velocity=velocity + [0.05, 0, 0])


def test_the_final_leg_extension_stays_on_the_axis_of_a_station_moving_across_it(
    moving: DockingProblem,
) -> None:
    """A plan ending on the axis heading north; a station moving east across that axis: each
    extension row is where the axis line has moved by then (and along the axis nothing changes)."""
    t = np.linspace(0.0, 10.0, 11)
    x = np.zeros((11, 7))
    x[:, 0], x[:, 2], x[:, 4] = 0.5 * t, 5.0, 0.5
    u = np.tile(equilibrium_thrust(0.5, 0.0, 0.0, moving.vehicle), (11, 1))
    common = dict(vehicle=moving.vehicle, current=moving.current, step_s=0.5, extension_m=5.0)
    across = ReferencePath(t, x, u, **common, station_velocity=np.array([0.3, 0.2, 0.0]))
    still = ReferencePath(t, x, u, **common)
    along = ReferencePath(t, x, u, **common, station_velocity=np.array([0.3, 0.0, 0.0]))
    end = across.plan_end_index
    tau = across.times[end:] - across.times[end]
    np.testing.assert_allclose(across.states[end:, 1], 0.2 * tau, atol=1e-12)  # east with it
    np.testing.assert_allclose(across.states[end:, 0], still.states[end:, 0], atol=1e-12)
    np.testing.assert_array_equal(along.states, still.states)
