"""The online loop without ROS (auv_dock_sim.core.online): S5 with its realistic USBL docks against
the TRUE station, which the guidance learns only from the fixes."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.idvd import IdvdGenerator
from auv_dock_guidance.core.replanner import HOMING, TERMINAL
from auv_dock_sim.core.online import OnlineResult, OnlineSetup, run_online


@pytest.fixture(scope="module")
def generator() -> IdvdGenerator:
    return IdvdGenerator()


@pytest.fixture(scope="module")
def s5_run(generator: IdvdGenerator) -> OnlineResult:
    return run_online(load_scenario("s5"), seed=0, generator=generator)


def test_s5_docks_against_the_true_station(s5_run: OnlineResult) -> None:
    scenario = load_scenario("s5")
    v = s5_run.verdict
    assert v.docked, v.message
    assert v.errors is not None and v.errors.position_m < 0.5
    assert s5_run.aim_error_m < 0.2  # the estimate it aimed at
    assert np.linalg.norm(s5_run.estimate - scenario.dock.position) < 0.2
    usbl = scenario.online.usbl
    pings = math.floor(s5_run.sim_time_s / usbl.period_s) + 1
    # about 10 % of the pings are lost; every delivered fix reached the estimator
    assert 0.8 * pings < s5_run.fixes < pings
    assert s5_run.fixes_accepted >= 0.85 * s5_run.fixes


def test_replans_follow_the_estimate_then_the_final_leg_is_reanchored(s5_run: OnlineResult) -> None:
    phases = [o.phase for o in s5_run.plans]
    assert phases[0] == HOMING and TERMINAL in phases
    assert phases == sorted(phases, key=[HOMING, TERMINAL].index)  # no solve after terminal
    # far fewer plans than fixes: the cadence follows the estimate, not the 1 Hz fixes
    assert len(s5_run.plans) < 0.5 * s5_run.fixes
    assert all(o.accepted for o in s5_run.plans)


def test_the_guidance_learns_the_station_only_from_the_fixes(generator: IdvdGenerator) -> None:
    """The true station 3 m north of the scenario's: the guidance, which has the scenario,
    docks at the true one (the fixes see it), and is judged there."""
    scenario = load_scenario("s5")
    setup = OnlineSetup.load(scenario)
    true = scenario.dock.position + np.array([3.0, 0.0, 0.0])
    setup = dataclasses.replace(
        setup,
        simulator=dataclasses.replace(
            setup.simulator,
            true_dock_from_scenario=False,
            true_dock_north_m=float(true[0]),
            true_dock_east_m=float(true[1]),
            true_dock_depth_m=float(true[2]),
        ),
    )
    result = run_online(scenario, seed=1, generator=generator, setup=setup)
    assert np.allclose(result.true_dock, true)
    assert result.verdict.docked, result.verdict.message
    assert np.linalg.norm(result.estimate - true) < 0.2 and result.aim_error_m < 0.2
