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
    Objective,
    default_config_dir,
    load_scenario,
)
from auv_dock_guidance.core.evaluation import evaluate
from auv_dock_guidance.core.generators import METHODS, make_generator
from auv_dock_guidance.core.model import equilibrium_thrust
from auv_dock_guidance.core.problem import DockingProblem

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
    assert moving.station_axis_speed() == pytest.approx(SPEED)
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
    """In the scenario a zero velocity is a station at rest; and the moving form itself, given
    v = 0, plans IDVD's S1 and S5 and LGL's S1 to the bit as the thesis's form does."""
    s1 = yaml.safe_load((default_config_dir() / "scenarios" / "s1.yaml").read_text())
    s1["dock"]["velocity_m_s"] = {"north": 0.0, "east": 0.0}
    path = tmp_path / "s1_zero.yaml"
    path.write_text(yaml.safe_dump(s1))
    zero = DockingProblem.from_scenario(load_scenario(path))
    assert zero.dock_velocity is None
    cases = [("idvd", "s1"), ("idvd", "s5"), ("lgl", "s1")]
    for method, name in cases:
        rest = DockingProblem.from_scenario(load_scenario(name))
        moving_form = dataclasses.replace(rest, dock_velocity=np.zeros(3))
        a, b = generators[method].solve(rest), generators[method].solve(moving_form)
        assert (a.cost, a.iterations, a.tf) == (b.cost, b.iterations, b.tf), (method, name)
        np.testing.assert_array_equal(a.x, b.x)
        np.testing.assert_array_equal(a.u, b.u)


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
