"""The stepped simulator core behind vehicle_sim (auv_dock_sim/core/simulator.py): zero-order
hold of the command, USBL schedule, true-station override, arrival judged on the mouth plane,
timeout, and the free-arrival-surge case."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.model import equilibrium_thrust
from auv_dock_sim.core.simulator import Simulator, SimulatorSettings
from auv_dock_sim.core.sitl import SitlSettings


def _sim(scenario: str = "s1", **overrides) -> Simulator:
    return Simulator(
        load_scenario(scenario),
        SimulatorSettings(scenario=scenario, **overrides),
        SitlSettings.load(),
    )


def test_command_is_held_from_the_next_step() -> None:
    a, b = _sim(navigation_noise=False), _sim(navigation_noise=False)
    a.step(), b.step()
    b.set_command(np.array([20.0, 0.0, 0.0]))
    assert a.x == b.x  # the new command has not acted yet
    a.step(), b.step()
    assert b.x[6] > a.x[6]  # ... and accelerates b from the next step
    with pytest.raises(ValueError):
        b.set_command(np.array([math.nan, 0.0, 0.0]))


def test_usbl_schedule_and_true_station_override() -> None:
    sim = _sim(
        "s5_thesis",
        usbl_period_s=2.0,
        usbl_noise_coefficient=0.0,
        true_dock_from_scenario=False,
        true_dock_north_m=170.0,
        true_dock_east_m=80.0,
        true_dock_depth_m=12.0,
        mission_timeout_s=5.0,
    )
    fixes = [f for _ in range(100) for f in sim.step()]
    np.testing.assert_allclose([f.stamp_s for f in fixes], [0.05, 2.0, 4.0], atol=1e-9)
    for f in fixes:
        np.testing.assert_allclose(f.perceived_position, [170.0, 80.0, 12.0])
    v = sim.verdict
    assert sim.done and not v.arrived and not v.docked and "timeout" in v.message
    assert v.t_s == pytest.approx(5.0)
    # S5's arrival surge is free: without a plan it cannot be judged
    assert math.isnan(v.errors.surge_m_s) and not v.within["surge_m_s"]
    assert sim.step() == [] and sim.k == 100  # nothing after the end


def test_arrival_is_interpolated_on_the_mouth_plane() -> None:
    sim = _sim(navigation_noise=False)
    heading = sim.arrival_heading_rad
    # put the vehicle 1 m before the mouth on the axis (its nose 0.4 m before), at the arrival
    # speed and heading
    x = list(sim.x)
    x[0] = sim.true_dock[0] - 1.0 * math.cos(heading)
    x[1] = sim.true_dock[1] - 1.0 * math.sin(heading)
    x[2] = sim.true_dock[2]
    x[5], x[6] = heading, 0.4
    sim.x = x
    sim.set_command(equilibrium_thrust(0.4, 0.0, 0.0, sim.problem.vehicle))
    for _ in range(100):
        sim.step()
        if sim.done:
            break
    r = sim.verdict
    assert r.arrived and r.docked and r.capture.captured, r.message
    # 1 m at the surge plus the current along the axis
    c = sim.current[0] * math.cos(heading) + sim.current[1] * math.sin(heading)
    assert r.t_s == pytest.approx(1.0 / (0.4 + c), abs=0.05)
    assert r.errors.position_m < 0.05  # on the plane, near the axis
    along = (np.array(r.state[0:2]) - sim.true_dock[0:2]) @ [math.cos(heading), math.sin(heading)]
    assert abs(along) < 1e-9
    assert r.errors.surge_m_s < 0.02


def test_seeded_noise_is_reproducible() -> None:
    a, b, c = _sim(seed=3), _sim(seed=3), _sim(seed=4)
    for s in (a, b, c):
        for _ in range(10):
            s.step()
    np.testing.assert_array_equal(a.estimate()[0], b.estimate()[0])
    assert not np.array_equal(a.estimate()[0], c.estimate()[0])
    np.testing.assert_array_equal(a.truth()[0], c.truth()[0])  # noise only in the estimate


def test_moving_station_drifts_and_fixes_follow_it() -> None:
    sim = _sim(
        "s5_thesis",
        usbl_period_s=5.0,
        usbl_noise_coefficient=0.0,
        mission_timeout_s=12.0,
        station_velocity_north_m_s=0.1,
        station_velocity_east_m_s=-0.05,
    )
    fixes = [f for _ in range(240) for f in sim.step()]
    for f in fixes:
        np.testing.assert_allclose(
            f.perceived_position,
            [180.0 + 0.1 * f.stamp_s, 70.0 - 0.05 * f.stamp_s, 11.0],
            atol=1e-9,
        )
    assert len(fixes) == 3


def test_an_online_scenarios_sensor_with_the_usbl_keys_given_on_the_command_line() -> None:
    scenario = load_scenario("s5")
    online = scenario.online.usbl
    settings = SimulatorSettings(usbl_period_s=2.5, usbl_noise_coefficient=3e-6)
    assert Simulator.usbl_settings(scenario, settings) == online  # the scenario's sensor
    period = Simulator.usbl_settings(scenario, settings, {"usbl_period_s"})
    assert period.period_s == 2.5 and period.range_bearing
    assert (
        period.dropout == online.dropout and period.processing_delay_s == online.processing_delay_s
    )
    thesis = Simulator.usbl_settings(scenario, settings, {"usbl_noise_coefficient"})
    assert not thesis.range_bearing and thesis.coefficient == 3e-6
    offline = Simulator.usbl_settings(load_scenario("s5_thesis"), settings)
    assert offline.period_s == 2.5 and math.isinf(offline.sound_speed_m_s)
