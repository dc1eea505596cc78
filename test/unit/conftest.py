"""Shared problem factories and solved trajectories for the core unit tests (docs/conventions.md §10).

The IDVD NLPs are built once per session (one generator per settings variant) and each scenario is
solved once; tests must treat the returned problems and results as read-only.
"""

from __future__ import annotations

import dataclasses

import pytest

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.idvd import IdvdGenerator, IdvdSettings
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.result import TrajectoryResult


def problem_for(scenario: str) -> DockingProblem:
    """The docking problem of a shipped scenario (``"s1"`` ... ``"s4"``)."""
    return DockingProblem.from_scenario(load_scenario(scenario))


@pytest.fixture(scope="session")
def idvd_settings() -> IdvdSettings:
    """The shipped IDVD settings (config/generators/idvd.yaml)."""
    return IdvdSettings.load()


@pytest.fixture(scope="session")
def idvd(idvd_settings: IdvdSettings) -> IdvdGenerator:
    """One quintic-trig IDVD generator shared by the session (its NLPs are built on first use)."""
    return IdvdGenerator(idvd_settings)


@pytest.fixture(scope="session")
def idvd_cubic(idvd_settings: IdvdSettings) -> IdvdGenerator:
    """The (5-2) cubic-trig variant."""
    return IdvdGenerator(dataclasses.replace(idvd_settings, basis="cubic-trig"))


@pytest.fixture(scope="session")
def s1_problem() -> DockingProblem:
    return problem_for("s1")


@pytest.fixture(scope="session")
def s2_problem() -> DockingProblem:
    return problem_for("s2")


@pytest.fixture(scope="session")
def s3_problem() -> DockingProblem:
    return problem_for("s3")


@pytest.fixture(scope="session")
def s1_result(idvd: IdvdGenerator, s1_problem: DockingProblem) -> TrajectoryResult:
    """IDVD solution of S1 (N = 50), cold start."""
    return idvd.solve(s1_problem)


@pytest.fixture(scope="session")
def s2_result(idvd: IdvdGenerator, s2_problem: DockingProblem) -> TrajectoryResult:
    return idvd.solve(s2_problem)


@pytest.fixture(scope="session")
def s3_result(idvd: IdvdGenerator, s3_problem: DockingProblem) -> TrajectoryResult:
    return idvd.solve(s3_problem)
