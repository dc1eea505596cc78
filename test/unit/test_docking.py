"""The one docking verdict (auv_dock_sim/core/docking.py) and the shared plant step
(core/closed_loop.py): arrival on the mouth plane, (3-52), capture and no-fly clearance judged by
one function, so that the SITL runner and the simulator behind vehicle_sim mean the same "docked".

The closed-loop cases build situations where (3-52) holds at the mouth plane but the nose misses
the mouth, or the path runs through a no-fly sphere, and check that neither the SITL runner nor
the simulator calls them docked."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_dock_guidance.core.config import NoFlyZone, Scenario, load_scenario
from auv_dock_guidance.core.generators import make_generator
from auv_dock_guidance.core.model import equilibrium_thrust
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.result import TrajectoryResult
from auv_dock_sim.core.closed_loop import PlantStepper
from auv_dock_sim.core.docking import (
    Arrival,
    ArrivalDetector,
    DockingVerdict,
    judge_docking,
    reduced_state,
)
from auv_dock_sim.core.sim_params import load_sim_vehicle
from auv_dock_sim.core.simulator import Simulator, SimulatorSettings
from auv_dock_sim.core.sitl import SitlSettings, simulate_plan
from auv_dock_sim.core.vehicle import SimulatedVehicle, initial_plant_state

NOSE_X_M = load_sim_vehicle("flinders_auv").nose_x_m


@pytest.fixture(scope="module")
def s1() -> Scenario:
    return load_scenario("s1")


@pytest.fixture(scope="module")
def s1_plan(s1: Scenario) -> tuple[DockingProblem, TrajectoryResult]:
    problem = DockingProblem.from_scenario(s1)
    plan = make_generator("idvd").solve(problem)
    assert plan.success
    return problem, plan


def _across(heading: float) -> np.ndarray:
    """Unit vector across the funnel axis of ``heading`` (horizontal, to its right)."""
    return np.array([-math.sin(heading), math.cos(heading), 0.0])


# -- the verdict of a constructed history ----------------------------------------------------


def _glide(offset_m: float, surge_m_s: float = 0.4) -> tuple[np.ndarray, np.ndarray]:
    """A vehicle gliding along +x at ``surge_m_s``, ``offset_m`` off the axis of a station at the
    origin facing -x (arrival heading 0); its origin crosses the mouth plane x = 0 at t = 5 s."""
    t = np.arange(0.0, 5.5, 0.05)
    states = np.zeros((t.size, 12))
    states[:, 0] = surge_m_s * (t - 5.0)
    states[:, 1] = offset_m
    states[:, 6] = surge_m_s
    return t, states


def _judge(
    t: np.ndarray, states: np.ndarray, s1: Scenario, zones=(), reason: str = "", surge: float = 0.4
) -> DockingVerdict:
    detector = ArrivalDetector(np.zeros(3), 0.0, 5.0)
    arrival = None
    for k in range(1, t.size):
        if detector.reached(states[k]):
            t_arr, state = detector.crossing(states[k - 1], states[k], t[k - 1], t[k] - t[k - 1])
            arrival = Arrival(t_arr, state, k)
            break
    target = np.array([0.0, 0.0, 0.0, 0.0, surge, 0.0, 0.0])
    return judge_docking(
        t,
        states,
        arrival,
        target,
        station=s1.station,
        dock=np.zeros(3),
        arrival_heading_rad=0.0,
        nose_x_m=NOSE_X_M,
        no_fly_zones=zones,
        reason=reason,
    )


def test_on_the_axis_at_the_arrival_state_is_docked(s1: Scenario) -> None:
    t, states = _glide(0.1)
    v = _judge(t, states, s1)
    assert v.arrived and v.docked and v.message == "docked"
    assert v.t_s == pytest.approx(5.0, abs=1e-9)
    assert abs(v.state[0]) < 1e-9  # interpolated onto the mouth plane
    assert v.errors.position_m == pytest.approx(0.1, abs=1e-9)
    assert all(v.within.values()) and v.capture.captured
    assert v.capture.radial_m == pytest.approx(0.1, abs=1e-9)
    assert v.nfz_min_clearance_m == math.inf
    assert set(v.tolerances) >= set(v.within) | {"mouth_radius_m", "approach_deg"}


def test_within_3_52_but_the_nose_outside_the_mouth_is_not_docked(s1: Scenario) -> None:
    """0.7 m off the axis: inside the 1 m position tolerance of (3-52), outside R_d = 0.5 m."""
    offset = 0.5 * (s1.station.mouth_radius_m + s1.station.position_tolerance_m) + 0.05
    t, states = _glide(offset)
    v = _judge(t, states, s1)
    assert v.arrived and all(v.within.values())
    assert v.capture.crossed and not v.capture.inside_mouth and not v.capture.captured
    assert not v.docked and v.message == "not docked: capture"


def test_a_path_through_a_no_fly_sphere_is_not_docked(s1: Scenario) -> None:
    t, states = _glide(0.0)
    zone = NoFlyZone(north_m=-1.0, east_m=0.3, depth_m=0.0, radius_m=0.5)
    v = _judge(t, states, s1, zones=(zone,))
    assert v.arrived and all(v.within.values()) and v.capture.captured
    assert v.nfz_min_clearance_m == pytest.approx(0.3 - 0.5)
    assert not v.docked and v.message == "not docked: no-fly zone entered"


def test_no_arrival_is_never_docked_and_says_why(s1: Scenario) -> None:
    t, states = _glide(0.0)
    early = t < 4.0  # stops about 0.4 m before the mouth plane
    v = _judge(t[early], states[early], s1)
    assert not v.arrived and not v.docked and v.message.startswith("not docked: no arrival")
    assert v.t_s == pytest.approx(t[early][-1])  # judged where the run ended
    assert v.errors.position_m == pytest.approx(-states[early][-1, 0], abs=1e-12)
    assert v.errors.position_m > 0.4
    v = _judge(t[early], states[early], s1, reason="mission timeout")
    assert not v.docked and v.message == "mission timeout"


def test_unknown_arrival_surge_is_not_judged(s1: Scenario) -> None:
    t, states = _glide(0.0)
    v = _judge(t, states, s1, surge=math.nan)
    assert v.arrived and not v.within["surge_m_s"] and not v.docked
    assert "surge not judged" in v.message


def test_not_flown(s1: Scenario) -> None:
    v = DockingVerdict.not_flown(s1.station, "planner failed: no way")
    assert not v.arrived and not v.docked and v.errors is None and v.within == {}
    assert not v.capture.crossed and math.isnan(v.nfz_min_clearance_m)


# -- the plant step --------------------------------------------------------------------------


def test_plant_step_detects_the_arrival_once_and_divergence(s1: Scenario) -> None:
    problem = DockingProblem.from_scenario(s1)
    vehicle = SimulatedVehicle(load_sim_vehicle("flinders_auv"))
    heading = problem.arrival_heading_rad
    axis = np.array([math.cos(heading), math.sin(heading), 0.0])
    start = problem.start.copy()
    start[:3] = problem.dock_position - 0.5 * axis
    start[3], start[4] = heading, 0.4
    thrust = equilibrium_thrust(0.4, 0.0, 0.0, problem.vehicle)
    x0 = initial_plant_state(start, vehicle.layout.command(thrust))
    plant = PlantStepper(vehicle, x0, 0.05, 1, ArrivalDetector(problem.dock_position, heading, 5.0))
    current = (s1.current_north_m_s, s1.current_east_m_s, 0.0)
    while plant.arrival is None and plant.k < 100:
        x_prev = plant.x
        plant.step(thrust, current)
    a = plant.arrival
    assert a is not None and not plant.diverged and a.index == plant.k
    assert (a.state[:3] - problem.dock_position) @ axis == pytest.approx(0.0, abs=1e-9)
    assert plant.t - 0.05 <= a.t_s <= plant.t
    np.testing.assert_array_equal(
        reduced_state(np.array(x_prev)), np.array(x_prev)[[0, 1, 2, 5, 6, 8, 11]]
    )
    plant.step(thrust, current)
    assert plant.arrival is a  # the first crossing is kept
    tumbling = list(plant.x)
    tumbling[4] = 1.45  # pitched beyond 80 deg
    plant.x = tumbling
    plant.step(thrust, current)
    assert plant.diverged


# -- one definition in both runners ----------------------------------------------------------


def test_sitl_nose_missing_the_mouth_is_not_docked(s1: Scenario, s1_plan) -> None:
    """The vehicle flies S1's plan while the judged station sits 0.7 m to the side: (3-52) holds
    where the CG crosses that station's mouth plane, the nose passes outside its mouth."""
    problem, plan = s1_plan
    side = 0.5 * (s1.station.mouth_radius_m + s1.station.position_tolerance_m) + 0.05
    moved = problem.with_dock(problem.dock_position + side * _across(problem.arrival_heading_rad))
    r = simulate_plan(moved, plan, load_sim_vehicle("flinders_auv"), scenario=s1)
    assert r.arrived and r.errors is not None and all(r.within.values()), r.message
    assert r.capture.crossed and not r.capture.captured and not r.docked
    assert "capture" in r.message
    assert r.as_dict()["docked"] is False


def test_sitl_path_through_a_no_fly_sphere_is_not_docked(s1: Scenario, s1_plan) -> None:
    """A sphere the plan never knew of, on the planned path 30 s before the arrival (the flown
    path stays within about 0.1 m of it)."""
    problem, plan = s1_plan
    on_path = [float(np.interp(plan.tf - 30.0, plan.t, plan.x[:, j])) for j in range(3)]
    zone = NoFlyZone(
        north_m=float(on_path[0]), east_m=float(on_path[1]), depth_m=float(on_path[2]), radius_m=1.0
    )
    r = simulate_plan(
        dataclasses.replace(problem, no_fly_zones=(zone,)),
        plan,
        load_sim_vehicle("flinders_auv"),
        scenario=s1,
    )
    assert r.arrived and all(r.within.values()) and r.capture.captured, r.message
    assert r.nfz_min_clearance_m < 0.0 and not r.docked
    assert r.message == "not docked: no-fly zone entered"
    assert r.as_dict()["nfz"]["entered"] is True


def _simulator_before_the_mouth(scenario: Scenario, **overrides) -> Simulator:
    """The simulator with its vehicle 2 m before the scenario station's mouth on its axis, at
    the arrival surge and heading, holding the equilibrium thrust of that surge."""
    sim = Simulator(
        scenario,
        SimulatorSettings(scenario=scenario.name, navigation_noise=False, **overrides),
        SitlSettings.load(),
    )
    heading = sim.arrival_heading_rad
    dock = scenario.dock.position.astype(float)
    x = list(sim.x)
    x[0], x[1], x[2] = dock - 2.0 * np.array([math.cos(heading), math.sin(heading), 0.0])
    x[5], x[6] = heading, 0.4
    sim.x = x
    sim.set_command(equilibrium_thrust(0.4, 0.0, 0.0, sim.problem.vehicle))
    for _ in range(400):
        sim.step()
        if sim.done:
            break
    assert sim.verdict is not None
    return sim


def test_simulator_judges_like_the_sitl(s1: Scenario) -> None:
    """On the axis the simulator docks; with the true station 0.7 m to the side (3-52) still
    holds but the nose misses the mouth: not docked, as the SITL runner says."""
    v = _simulator_before_the_mouth(s1).verdict
    assert v.arrived and v.docked and v.capture.captured, v.message
    side = 0.5 * (s1.station.mouth_radius_m + s1.station.position_tolerance_m) + 0.05
    true_dock = s1.dock.position + side * _across(s1.dock.arrival_heading_rad)
    v = _simulator_before_the_mouth(
        s1,
        true_dock_from_scenario=False,
        true_dock_north_m=float(true_dock[0]),
        true_dock_east_m=float(true_dock[1]),
        true_dock_depth_m=float(true_dock[2]),
    ).verdict
    assert v.arrived and all(v.within.values()), v.message
    assert v.capture.crossed and not v.capture.captured
    assert not v.docked and v.message == "not docked: capture"


def test_simulator_path_through_a_no_fly_sphere_is_not_docked(s1: Scenario) -> None:
    heading = s1.dock.arrival_heading_rad
    before = s1.dock.position - 1.0 * np.array([math.cos(heading), math.sin(heading), 0.0])
    zone = NoFlyZone(
        north_m=float(before[0]), east_m=float(before[1]), depth_m=float(before[2]), radius_m=0.3
    )
    v = _simulator_before_the_mouth(dataclasses.replace(s1, no_fly_zones=(zone,))).verdict
    assert v.arrived and all(v.within.values()) and v.capture.captured, v.message
    assert v.nfz_min_clearance_m == pytest.approx(-0.3, abs=0.05)
    assert not v.docked and v.message == "not docked: no-fly zone entered"
