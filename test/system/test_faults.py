"""Fault injection into the auv-dock graph (the cases of fault_cases.py, which
bench/bench_faults.py tabulates): corrupt, replayed and bursting inputs, a USBL dropout, a
failing solve, a restarted and a killed simulator. Every case asserts that the nodes stay alive
(no exception escapes a node, no unexpected callback error), that each faulty input was counted
as a rejection where the nodes reject it, and what the vehicle then does: docks, tracks its plan
or holds safely.

The input cases share one rig (estimator, planner, controller and a listening vehicle_sim, one
NLP build); the rest build their own. Launch-free: nodes in-process on sim time, vehicle_sim as
its own process only where it is killed.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import fault_cases as fc
import numpy as np
import pytest


def assert_alive(outcome: fc.FaultOutcome) -> None:
    assert outcome.deaths == 0, outcome
    assert outcome.callback_errors == 0, outcome


@pytest.fixture(scope="class")
def input_rig(tmp_path_factory: pytest.TempPathFactory) -> Iterator[fc.InputRig]:
    rig = fc.InputRig(tmp_path_factory.mktemp("input_rig"))
    try:
        yield rig
    finally:
        rig.close()


class TestCorruptAndReplayedInputs:
    def test_zero_quaternion_odometry_is_counted_by_every_node(
        self, input_rig: fc.InputRig
    ) -> None:
        outcome = fc.case_zero_quaternion(input_rig)
        assert_alive(outcome)
        assert outcome.result == "alive"
        d = outcome.details
        assert d["rejected_per_node"] == {
            "estimator": outcome.tried,
            "planner": outcome.tried,
            "controller": outcome.tried,
        }
        assert outcome.rejections == 3 * outcome.tried
        # the same counts on /diagnostics, and the last good odometry is each node's state
        assert all(v is not None and int(v) >= outcome.tried for v in d["diagnostics"].values()), d[
            "diagnostics"
        ]
        assert all(d["state_kept"].values()), d["state_kept"]
        assert "quaternion" in d["last_rejection"]

    def test_nan_and_1e308_in_every_input_are_rejected(self, input_rig: fc.InputRig) -> None:
        outcome = fc.case_non_finite(input_rig)
        assert_alive(outcome)
        assert outcome.result == "alive"
        d = outcome.details
        assert d["undelivered"] == [] and d["taken"] == [], d
        assert outcome.rejections == d["expected_rejections"]
        assert all(d["state_kept"].values()), d["state_kept"]

    def test_duplicated_and_reordered_odometry_and_commands_change_nothing(
        self, input_rig: fc.InputRig
    ) -> None:
        outcome = fc.case_duplicates_reorders(input_rig)
        assert_alive(outcome)
        d = outcome.details
        # two odometry faults for three nodes, two command faults for two
        assert d["rejected_per_node"] == {
            "estimator": 2,
            "planner": 4,
            "controller": 2,
            "sim": 2,
        }, d
        assert all(d["odometry_kept"].values()), d["odometry_kept"]
        assert all(d["command_kept"].values()), d["command_kept"]


def test_azimuth_100_rad_first_fix_is_rejected_and_does_not_spoil_the_estimate(
    tmp_path: Path,
) -> None:
    outcome = fc.case_azimuth_first_fix(tmp_path)
    assert_alive(outcome)
    d = outcome.details
    assert d["after_bad"]["rejected"] == 1 and d["after_bad"]["estimates"] == 0
    assert not d["after_bad"]["locked"] and "azimuth" in d["after_bad"]["reason"]
    # the next (noise-free) fix alone gives the estimate: the true station
    assert d["estimates"] == 1 and d["estimate_error_m"] < 1e-6
    assert outcome.lost == 0


def test_a_burst_of_1000_fixes_is_counted_fix_by_fix(tmp_path: Path) -> None:
    outcome = fc.case_fix_burst(tmp_path, n=1000)
    assert_alive(outcome)
    d = outcome.details
    assert d["accepted"] + d["held"] + d["rejected"] + d["lost"] + d["waiting"] == 1000, d
    assert d["rejected"] >= 100  # every tenth fix is a 50 m outlier
    assert d["recorded"] == 1000 and outcome.lost == 0


def test_a_failing_solve_keeps_the_previous_plan(tmp_path: Path) -> None:
    outcome = fc.case_solver_fallback(tmp_path)
    assert_alive(outcome)
    d = outcome.details
    assert d["first"]["accepted"], d
    assert not d["second"]["accepted"] and "solver" in d["second"]["reason"], d
    assert d["second"]["fallback_in_use"] and d["second"]["active_plan_id"] == d["first"]["plan_id"]
    assert d["trajectories"] == [d["first"]["plan_id"]] and d["planner_fallback_in_use"]
    assert outcome.result == "held safely" and outcome.lost == 0


def test_usbl_dropout_of_60_s_the_vehicle_flies_its_plan_and_docks(tmp_path: Path) -> None:
    outcome = fc.case_usbl_dropout(tmp_path, start_s=10.0, duration_s=60.0)
    assert_alive(outcome)
    d = outcome.details
    assert d["dropped"] == [pytest.approx(40.0)], d  # the one fix in [10 s, 70 s)
    assert d["plans_during_dropout"] == [], d["plans"]
    # docked on the t = 80 s fix's replan, as vehicle_sim judges it at the true station
    assert outcome.result == "docked", d
    assert d["position_error_m"] < 1.0
    assert outcome.lost == 0


def test_clock_jump_back_the_nodes_follow_a_restarted_simulator(tmp_path: Path) -> None:
    outcome = fc.case_clock_jump(tmp_path)
    assert_alive(outcome)
    d = outcome.details
    assert d["stream_resets"] == {"estimator": 1, "controller": 1, "planner": 1}, d
    # the first odometry of the new run comes before its clock (at most one rejection per
    # ordered stream); no flood
    assert all(n <= 1 for n in d["rejected_after_jump"].values()), d["rejected_after_jump"]
    assert d["commands_to_sim2"] > 0
    # the traveling waypoint started again from the vehicle's place (one 1 m lookahead ahead),
    # not from where the old run had left it (3.6 m ahead before the controller reset it)
    assert d["waypoint_lead_m"] < 1.5, d
    assert outcome.result == "tracking", d
    assert outcome.lost == 0


def test_vehicle_sim_death_the_watchdog_publishes_the_safe_command(tmp_path: Path) -> None:
    outcome = fc.case_sim_death(tmp_path)
    assert_alive(outcome)
    d = outcome.details
    assert d["sim_exit"] == -9
    assert d["tracking_before"] and np.any(np.abs(d["thrust_before"]) > 0.1), d
    # within about 1 s of wall time (watchdog_timeout_s 1 s + its 0.2 s period), then every
    # 0.2 s, and zero thrust (safe_command: zero)
    assert d["first_after_s"] is not None and d["first_after_s"] <= 1.5, d
    assert d["max_gap_s"] <= 1.5 and d["commands_after"] >= 5, d
    assert outcome.result == "held safely", d
    assert d["watchdog_commands"] >= d["commands_after"] and "no clock" in d["safe_reason"]
    assert outcome.lost == 0
    assert math.isclose(d["sim_t_at_kill"], 12.0, abs_tol=0.5)
