"""The receding-horizon policy (thesis 5.4, Fig. 5.29) on S5 with the real IDVD generator."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.idvd import IdvdGenerator
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.replanner import Replanner, ReplannerSettings, replanner_for


@pytest.fixture(scope="module")
def s5() -> DockingProblem:
    return DockingProblem.from_scenario(load_scenario("s5"))


@pytest.fixture(scope="module")
def settings() -> ReplannerSettings:
    return ReplannerSettings.load()


@pytest.fixture(scope="module")
def generator() -> IdvdGenerator:
    return IdvdGenerator()


@pytest.fixture()
def replanner(
    s5: DockingProblem, generator: IdvdGenerator, settings: ReplannerSettings
) -> Replanner:
    return replanner_for(s5, generator, settings)


def _first_plan(replanner: Replanner, s5: DockingProblem, dock: np.ndarray) -> None:
    assert replanner.due(0.0, s5.start) is None  # nothing to plan for without an estimate
    replanner.update_dock(dock)
    trigger = replanner.due(0.0, s5.start)
    assert trigger == "new station estimate"
    outcome = replanner.replan(0.0, s5.start, s5.start_thrust, trigger)
    assert outcome.accepted, outcome.reason
    assert outcome.plan_id == 1 and replanner.active is not None


def test_replans_on_each_estimate_and_keeps_the_arrival_time(
    replanner: Replanner, s5: DockingProblem
) -> None:
    _first_plan(replanner, s5, s5.dock_position + np.array([8.0, -3.0, 0.5]))
    first = replanner.active
    x, u = first.sample(40.0)
    assert replanner.due(40.0, x) is None  # on the plan, no new estimate: no replan
    new_dock = s5.dock_position + np.array([1.0, 0.5, -0.1])
    assert replanner.update_dock(new_dock)
    trigger = replanner.due(40.0, x)
    assert trigger == "new station estimate"
    outcome = replanner.replan(40.0, x, u, trigger)
    assert outcome.accepted, outcome.reason
    second = replanner.active
    assert second.plan_id == 2 and second.t0 == 40.0
    assert second.result.tf == pytest.approx(80.0)  # arrival still at mission time 120 s
    end, _ = second.sample(120.0)
    psi = s5.arrival_heading_rad
    standoff = replanner.settings.arrival_standoff_m * np.array([np.cos(psi), np.sin(psi), 0.0])
    np.testing.assert_allclose(end[:3], new_dock - standoff, atol=1e-4)
    start, start_u = second.sample(40.0)
    np.testing.assert_allclose(start, x, atol=1e-6)  # continuous hand-over
    np.testing.assert_allclose(start_u[:2], u[:2], atol=1e-6)
    assert not replanner.fallback_in_use


def test_infeasible_estimate_keeps_the_previous_plan(
    replanner: Replanner, s5: DockingProblem
) -> None:
    _first_plan(replanner, s5, s5.dock_position)
    x, u = replanner.active.sample(60.0)
    replanner.update_dock(s5.dock_position + np.array([150.0, 0.0, 0.0]))  # too far for 60 s
    outcome = replanner.replan(60.0, x, u, "new station estimate")
    assert not outcome.accepted
    assert "keeping plan 1" in outcome.reason
    assert f"{replanner.settings.max_arrival_delay_s:g} s later" in outcome.reason  # tried too
    assert replanner.arrival_time_s == pytest.approx(120.0)
    assert replanner.active.plan_id == 1 and replanner.fallback_in_use
    assert [o.accepted for o in replanner.outcomes] == [True, False]


def test_deviation_interval_and_final_approach_triggers(
    replanner: Replanner, s5: DockingProblem
) -> None:
    _first_plan(replanner, s5, s5.dock_position)
    x, _ = replanner.active.sample(30.0)
    off = x.copy()
    off[1] += 5.0
    assert replanner.due(1.0, off) is None  # within min_replan_interval_s of the last attempt
    assert replanner.due(30.0, off).startswith("deviation 5.00 m")
    late, _ = replanner.active.sample(110.0)
    late[1] += 5.0
    assert replanner.due(110.0, late) is None  # final approach: 10 s to go < 15 s


def test_period_trigger(
    s5: DockingProblem, generator: IdvdGenerator, settings: ReplannerSettings
) -> None:
    replanner = replanner_for(s5, generator, dataclasses.replace(settings, replan_period_s=20.0))
    _first_plan(replanner, s5, s5.dock_position)
    x, _ = replanner.active.sample(19.0)
    assert replanner.due(19.0, x) is None
    x, _ = replanner.active.sample(21.0)
    assert replanner.due(21.0, x) == "replan period"


def test_start_thrust_is_clipped_into_the_bounds(replanner: Replanner, s5: DockingProblem) -> None:
    _first_plan(replanner, s5, s5.dock_position)
    problem = replanner.problem_at(10.0, s5.start, np.array([35.0, -25.0, 3.0]))
    np.testing.assert_allclose(problem.start_thrust, [20.0, -20.0, 3.0])
    assert problem.arrival_time_s == pytest.approx(110.0)
    with pytest.raises(ValueError, match="arrival time has passed"):
        replanner.problem_at(125.0, s5.start, s5.start_thrust)
    with pytest.raises(ValueError, match="not finite"):
        replanner.update_dock(np.array([np.nan, 0.0, 0.0]))


def test_first_plan_starts_from_equilibrium_thrust(
    replanner: Replanner, s5: DockingProblem
) -> None:
    """Before any plan is flown the command (e.g. a controller's zero-thrust safe hold) says
    nothing about the cruise the plan starts from; a coasting start is not one IDVD's reference
    functions can leave within the bounds."""
    replanner.update_dock(s5.dock_position)
    coasting = replanner.problem_at(0.0, s5.start, np.zeros(3))
    np.testing.assert_allclose(coasting.start_thrust, s5.start_thrust)
    outcome = replanner.replan(0.0, s5.start, np.zeros(3))
    assert outcome.accepted, outcome.reason
    x, u = replanner.active.sample(20.0)
    later = replanner.problem_at(20.0, x, np.zeros(3))  # a flown plan: U0 is the command
    np.testing.assert_allclose(later.start_thrust, np.zeros(3))


def test_a_failed_first_plan_is_retried_at_the_replan_interval(
    replanner: Replanner, s5: DockingProblem
) -> None:
    replanner.update_dock(s5.dock_position + np.array([300.0, 0.0, 0.0]))  # unreachable
    outcome = replanner.replan(0.0, s5.start, None, replanner.due(0.0, s5.start))
    assert not outcome.accepted and replanner.active is None
    assert replanner.due(1.0, s5.start) is None  # within min_replan_interval_s (2 s)
    assert replanner.due(2.5, s5.start) == "no plan yet"
    replanner.update_dock(s5.dock_position)  # a new estimate is handled at once
    assert replanner.due(2.6, s5.start) == "new station estimate"


def test_standoff_ends_the_plan_short_of_the_station_on_its_axis(
    s5: DockingProblem, generator: IdvdGenerator, settings: ReplannerSettings
) -> None:
    replanner = replanner_for(s5, generator, dataclasses.replace(settings, arrival_standoff_m=2.0))
    _first_plan(replanner, s5, s5.dock_position)
    end, _ = replanner.active.sample(120.0)
    psi = s5.arrival_heading_rad
    np.testing.assert_allclose(
        end[:3], s5.dock_position - 2.0 * np.array([np.cos(psi), np.sin(psi), 0.0]), atol=1e-4
    )
    assert end[3] == pytest.approx(psi, abs=1e-6)


def test_an_estimate_out_of_reach_in_time_is_planned_with_a_later_arrival(
    s5: DockingProblem, generator: IdvdGenerator, settings: ReplannerSettings
) -> None:
    """S5's plan flies near the surge bound: a station 10 m further on cannot be reached by the
    fixed arrival time; the retry arrives a step later and later replans keep that time."""
    replanner = replanner_for(s5, generator, settings)
    _first_plan(replanner, s5, s5.dock_position)
    x, u = replanner.active.sample(60.0)
    replanner.update_dock(s5.dock_position + np.array([10.0, 4.0, 0.0]))
    outcome = replanner.replan(60.0, x, u, "new station estimate")
    assert outcome.accepted, outcome.reason
    assert outcome.reason.startswith("feasible with the arrival")
    assert "on time: solver" in outcome.reason
    delay = replanner.arrival_time_s - 120.0
    step = settings.arrival_delay_step_s
    assert 0.0 < delay <= settings.max_arrival_delay_s
    assert delay / step == pytest.approx(round(delay / step))
    assert replanner.active.result.tf == pytest.approx(60.0 + delay)
    later = replanner.problem_at(80.0, *replanner.active.sample(80.0))
    assert later.arrival_time_s == pytest.approx(40.0 + delay)


def test_no_later_arrival_when_the_delay_is_off(
    s5: DockingProblem, generator: IdvdGenerator, settings: ReplannerSettings
) -> None:
    replanner = replanner_for(s5, generator, dataclasses.replace(settings, max_arrival_delay_s=0.0))
    _first_plan(replanner, s5, s5.dock_position)
    x, u = replanner.active.sample(60.0)
    replanner.update_dock(s5.dock_position + np.array([10.0, 4.0, 0.0]))
    outcome = replanner.replan(60.0, x, u, "new station estimate")
    assert not outcome.accepted and "later" not in outcome.reason
    assert replanner.arrival_time_s == pytest.approx(120.0)


# -- restart: resume from the plan the controller flies --------------------------------------------


def _as_received(replanner: Replanner) -> tuple[float, object]:
    """The active plan as a restarted planner gets it back from the graph: sampled at the node's
    reference step into a ReferenceTrajectory message and decoded (no sampler, no warm start)."""
    from auv_dock_guidance.nodes import conversions as conv

    plan = replanner.active
    step = replanner.settings.reference_step_s
    t = np.append(np.arange(0.0, plan.result.tf, step), plan.result.tf)
    x, u = plan.result.sample(t)
    msg = conv.trajectory_to_msg(
        t, x, u, plan.t0, plan_id=plan.plan_id, method="idvd", cost=plan.result.cost
    )
    t0, result = conv.msg_to_trajectory_result(msg)
    assert result.sample is None and result.warm_start is None
    return t0, result


def test_resume_rebuilds_the_flown_plan_and_continues_ids_and_clock(
    s5: DockingProblem, generator: IdvdGenerator, settings: ReplannerSettings
) -> None:
    before = replanner_for(s5, generator, settings)
    _first_plan(before, s5, s5.dock_position)
    x, u = before.active.sample(60.0)
    before.update_dock(s5.dock_position + np.array([10.0, 4.0, 0.0]))  # arrives late: clock moves
    assert before.replan(60.0, x, u, "new station estimate").accepted
    flown = before.active
    assert flown.plan_id == 2 and before.arrival_time_s > 120.0
    t0, result = _as_received(before)

    after = replanner_for(s5, generator, settings)  # the restarted node
    after.resume(flown.plan_id, t0 + result.tf, t0=t0, result=result)
    assert after.arrival_time_s == pytest.approx(before.arrival_time_s, abs=1e-6)
    assert after.active.plan_id == 2 and after.active.t0 == pytest.approx(60.0)
    # the rebuilt plan samples like the flown one between the 0.5 s nodes
    times = np.linspace(60.0, before.arrival_time_s, 397)
    got = np.array([after.active.sample(t)[0] for t in times])
    want = np.array([flown.sample(t)[0] for t in times])
    assert np.max(np.linalg.norm(got[:, :3] - want[:, :3], axis=1)) < 1e-3
    # its deviation trigger is live, and nothing replans before a station estimate comes
    x70, u70 = flown.sample(70.0)
    assert after.due(70.0, x70) is None
    off = x70.copy()
    off[1] += 5.0
    after.update_dock(s5.dock_position + np.array([10.0, 4.0, 0.0]))
    assert after.due(70.0, off) == "new station estimate"
    outcome = after.replan(70.0, x70, u70, "new station estimate")
    assert outcome.accepted, outcome.reason
    assert outcome.plan_id == 3  # not 1: the controller flies 2
    assert outcome.result.tf == pytest.approx(before.arrival_time_s - 70.0)  # restored arrival
    start, start_u = after.active.sample(70.0)
    np.testing.assert_allclose(start, x70, atol=1e-6)
    np.testing.assert_allclose(start_u[:2], u70[:2], atol=1e-6)  # from the last command


def test_resume_of_the_clock_and_ids_only(replanner: Replanner, s5: DockingProblem) -> None:
    replanner.resume(7, 125.0)
    assert replanner.active is None and replanner.arrival_time_s == 125.0
    replanner.update_dock(s5.dock_position)
    outcome = replanner.replan(5.0, s5.start, None, replanner.due(5.0, s5.start))
    assert outcome.accepted, outcome.reason
    assert outcome.plan_id == 8 and outcome.result.tf == pytest.approx(120.0)
    assert replanner.replan(45.0, *replanner.active.sample(45.0)).plan_id == 9


def test_resume_refuses_what_it_cannot_continue(
    s5: DockingProblem, generator: IdvdGenerator, settings: ReplannerSettings
) -> None:
    planned = replanner_for(s5, generator, settings)
    _first_plan(planned, s5, s5.dock_position)
    t0, result = _as_received(planned)
    with pytest.raises(RuntimeError, match="before the first replan"):
        planned.resume(5, 120.0)
    fresh = replanner_for(s5, generator, settings)
    for args, kwargs, match in [
        ((0, 120.0), {}, "plan_id"),
        ((True, 120.0), {}, "plan_id"),
        ((3, None), {}, "free"),
        ((3, math.nan), {}, "finite"),
        ((3, 120.0), {"t0": t0}, "together"),
        ((3, 125.0), {"t0": t0, "result": result}, "not at the arrival time"),
        ((3, 120.0), {"t0": t0, "result": dataclasses.replace(result, x=result.x[:1])}, "K >= 2"),
        (
            (3, 120.0),
            {"t0": t0 - 1.0, "result": dataclasses.replace(result, t=result.t + 1.0)},
            "increase from 0",
        ),
    ]:
        with pytest.raises(ValueError, match=match):
            fresh.resume(*args, **kwargs)
    assert fresh.active is None and fresh.arrival_time_s == 120.0  # nothing half-applied
    free = Replanner(s5, generator, settings, arrival_time_s=None)
    with pytest.raises(ValueError, match="free"):
        free.resume(3, 120.0)
    free.resume(3, None, t0=t0, result=result)
    assert free.arrival_time_s is None and free.active.plan_id == 3


def test_estimate_triggers_in_sigmas_shrinkage_and_age(
    s5: DockingProblem, generator: IdvdGenerator, settings: ReplannerSettings
) -> None:
    """The replanning cadence follows the estimate, not the fix rate: small moves within the
    estimate's sigma do not replan, a move of several sigmas or a much smaller sigma does, and
    a stale estimate never does."""
    tuned = dataclasses.replace(
        settings, dock_change_sigmas=2.0, sigma_shrink_ratio=0.5, max_estimate_age_s=3.0
    )
    rp = replanner_for(s5, generator, tuned)
    dock = s5.dock_position.astype(float)
    cov = np.diag([1.0, 1.0, 0.04])  # 1 m sigma horizontally
    assert rp.update_dock(dock, covariance=cov, stamp_s=0.0)  # the first one always
    outcome = rp.replan(0.0, s5.start, None, rp.due(0.0, s5.start))
    assert outcome.accepted, outcome.reason
    x, _ = rp.active.sample(10.0)
    assert not rp.update_dock(dock + [1.5, 0.0, 0.0], covariance=cov * 0.8, stamp_s=10.0)
    assert rp.due(10.0, x) is None  # 1.7 sigma: no replan
    assert not rp.update_dock(dock + [1.5, 0.5, 0.0], covariance=cov * 0.8, stamp_s=11.0)
    assert rp.due(11.0, x) is None
    # moves are measured from the plan's estimate: a slow drift adds up
    assert rp.update_dock(dock + [2.5, 0.0, 0.0], covariance=cov * 0.8, stamp_s=12.0)
    assert rp.due(12.0, x).startswith("station estimate moved 2.50 m (2.8 sigma)")
    rp2 = replanner_for(s5, generator, tuned)
    rp2.update_dock(dock, covariance=cov, stamp_s=0.0)
    assert rp2.replan(0.0, s5.start, None, "first").accepted
    assert rp2.update_dock(dock + [0.1, 0.0, 0.0], covariance=cov * 0.2, stamp_s=10.0)
    assert rp2.due(10.0, x).startswith("station sigma 0.45 m <= 0.5 x 1.00 m")
    assert rp2.due(13.5, x) is None  # 3.5 s old > 3 s: stale


def test_terminal_phase_reanchors_the_final_leg_instead_of_solving(
    s5: DockingProblem, generator: IdvdGenerator, settings: ReplannerSettings
) -> None:
    from auv_dock_guidance.core.replanner import HOMING, TERMINAL

    tuned = dataclasses.replace(settings, terminal_range_m=30.0, max_reanchor_m=2.0)
    rp = replanner_for(s5, generator, tuned)
    dock = s5.dock_position.astype(float)
    rp.update_dock(dock)
    assert rp.replan(0.0, s5.start, None, "first").accepted
    plan = rp.active
    t = 100.0  # ~25 m out, 20 s to go
    x, u = plan.sample(t)
    assert float(np.linalg.norm(x[:3] - dock)) < 30.0
    assert rp.phase(t, x) == TERMINAL and rp.phase(10.0, plan.sample(10.0)[0]) == HOMING
    shift = np.array([0.6, -0.4, 0.1])
    assert rp.update_dock(dock + shift)
    outcome = rp.replan(t, x, u, rp.due(t, x))
    assert outcome.accepted and outcome.phase == TERMINAL and outcome.solve_time_s == 0.0
    assert outcome.plan_id == plan.plan_id + 1 and rp.active.t0 == t
    new = rp.active
    start, _ = new.sample(t)
    end, _ = new.sample(t + new.result.tf)
    assert np.allclose(start[:3], x[:3], atol=1e-9)  # continuous where it is
    old_end, _ = plan.sample(plan.t0 + plan.result.tf)
    assert np.allclose(end[:3], old_end[:3] + shift, atol=1e-9)  # ends on the new aim
    assert t + new.result.tf == pytest.approx(plan.t0 + plan.result.tf)  # same arrival
    assert abs(end[3] - old_end[3]) < 1e-9  # on the station axis
    # the depth shift comes with its heave: the reference's depth rate is its heave (pitch ~ 0)
    tau = np.linspace(0.0, new.result.tf, 400)
    states, _ = new.result.sample(tau)
    old_states, _ = plan.result.sample(t - plan.t0 + tau)
    extra_rate = np.gradient(states[:, 2] - old_states[:, 2], tau)
    peak = 1.5 * abs(shift[2]) / new.result.tf  # of the smoothstep's rate
    assert np.max(np.abs(states[:, 5] - old_states[:, 5] - extra_rate)) < 0.15 * peak
    # an estimate jump beyond max_reanchor_m is refused; the plan is kept
    t2 = t + 3.0
    x2, u2 = new.sample(t2)
    rp.update_dock(dock + np.array([4.0, 0.0, 0.0]))
    refused = rp.replan(t2, x2, u2, "new station estimate")
    assert not refused.accepted and "refused" in refused.reason and rp.active is new
    # near the end an estimate waits: 0.3 m in the last second would take 0.45 m/s
    t3 = new.t0 + new.result.tf - 1.0
    x3, _ = new.sample(t3)
    rp.update_dock(dock + shift + np.array([0.3, 0.0, 0.0]))
    assert rp.due(t3, x3) is None
    rp.update_dock(dock + shift + np.array([0.02, 0.0, 0.0]))  # 0.03 m/s: in reach
    assert rp.due(t3, x3) is not None


def test_nfz_clearance_inflates_the_zones_the_plans_avoid(
    s5: DockingProblem, generator: IdvdGenerator, settings: ReplannerSettings
) -> None:
    tuned = dataclasses.replace(settings, nfz_clearance_m=0.3)
    rp = replanner_for(s5, generator, tuned)
    assert [z.radius_m for z in rp.base.no_fly_zones] == pytest.approx(
        [z.radius_m + 0.3 for z in s5.no_fly_zones]
    )
    rp.update_dock(s5.dock_position)
    outcome = rp.replan(0.0, s5.start, None, "first")
    assert outcome.accepted, outcome.reason
    tau = np.linspace(0.0, outcome.result.tf, 4001)
    path, _ = outcome.result.sample(tau)
    clearance = min(
        float(np.min(np.linalg.norm(path[:, :3] - z.center, axis=1) - z.radius_m))
        for z in s5.no_fly_zones
    )
    assert clearance >= 0.3 - 0.01
