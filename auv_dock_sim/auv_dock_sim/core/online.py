"""Online docking without ROS (docs/design.md §12, §13): the simulator, its USBL sensor, the station
estimator, the receding-horizon replanner and the controller in lockstep, composed from the same
core objects the ROS graph's nodes wrap.

Per simulation step (``vehicle_sim``'s rate), in the order the graph's data flows:

1. the navigation estimate goes into the estimator's pose history (``dock_estimator`` on
   odometry) and becomes the planner's and controller's state (water-relative, as
   ``odometry_to_state7``);
2. each USBL fix delivered at this step is applied at its ping time; an accepted one gives the
   planner a new station estimate (position, covariance, its stamp) and checks the triggers
   (``idvd_planner`` on an estimate), as does the planner's ``trigger_period_s`` timer;
3. an accepted plan is sampled every ``reference_step_s`` as the ReferenceTrajectory message is,
   and the controller flies those samples (``dock_controller`` on a trajectory); the simulator
   learns its arrival surge (``vehicle_sim`` on a trajectory);
4. the controller's command (its safe command before the first plan) is held for the step, and
   is the planner's U0 for the next replan.

On the graph a solve takes wall time while the simulator waits only for the controller, so a
plan reaches the controller a few steps after its trigger, and callbacks run in the executor's
order; here a plan is flown from the step it was made (docs/design.md §13 compares the two).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from auv_dock_guidance.core.config import (
    Scenario,
    apply_overrides,
    default_config_dir,
    load_node_settings,
)
from auv_dock_guidance.core.control import ControllerSettings, DockingController
from auv_dock_guidance.core.estimation import (
    DockEstimator,
    EstimatorSettings,
    NavigationHistory,
    NavigationPose,
    UsblMeasurement,
)
from auv_dock_guidance.core.frames import water_relative_state7
from auv_dock_guidance.core.generators import Generator, make_generator
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.replanner import (
    TRIGGER_PERIOD_S,
    PlanOutcome,
    ReplannerSettings,
    replanner_for,
)

from .docking import DockingVerdict
from .simulator import Simulator, SimulatorSettings
from .sitl import SitlSettings
from .usbl import UsblFixSample

__all__ = ["OnlineResult", "OnlineSetup", "run_online"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class OnlineSetup:
    """The guidance's settings for one online run: the node files' values with the scenario's
    ``online`` overrides (:meth:`load`), as the nodes start with them."""

    estimator: EstimatorSettings
    replanner: ReplannerSettings
    controller: ControllerSettings
    simulator: SimulatorSettings
    sitl: SitlSettings

    @classmethod
    def load(cls, scenario: Scenario, config_dir: Path | None = None) -> OnlineSetup:
        """Read ``config/nodes`` and ``config/sim/sitl.yaml`` and apply ``scenario.online``
        (the node-only keys of those files, QoS and the like, are the nodes' to validate)."""
        nodes = Path(config_dir if config_dir is not None else default_config_dir()) / "nodes"

        def section[S](name: str, cls_: type[S]) -> S:
            settings: S  # load_node_settings gives one instance of each class, in order
            (settings,) = load_node_settings(
                nodes / f"{name}.yaml", f"{name}.ros__parameters", (cls_,), partial=True
            )
            return settings

        estimator = section("dock_estimator", EstimatorSettings)
        replanner = section("idvd_planner", ReplannerSettings)
        controller = ControllerSettings.load(config_dir)
        if scenario.online is not None:
            estimator = apply_overrides(estimator, scenario.online.estimator_parameters())
            replanner = apply_overrides(replanner, scenario.online.planner)
            controller = apply_overrides(controller, scenario.online.controller)
        return cls(
            estimator=estimator,
            replanner=replanner,
            controller=controller,
            simulator=section("vehicle_sim", SimulatorSettings),
            sitl=SitlSettings.load(config_dir),
        )


@dataclass(frozen=True)
class OnlineResult:
    """One online mission.

    Attributes
    ----------
    verdict : the simulator's docking verdict against the true station.
    plans : every replanning attempt, in order (solves and terminal re-anchors).
    fixes : fixes delivered; fixes_accepted : fixes that changed the estimate.
    aim_error_m : distance of the station estimate the last accepted plan aimed at from the true
        station at the end (m; NaN without a plan).
    true_dock : the true station at the end (3,) (m, NED).
    estimate : the last station estimate (3,) or None.
    sim_time_s, wall_time_s : simulated and wall time of the run.
    t, states : the simulator's history: times (K,) and true plant states (K, 17).
    """

    verdict: DockingVerdict
    plans: list[PlanOutcome] = field(repr=False)
    fixes: int
    fixes_accepted: int
    aim_error_m: float
    estimate: Array | None
    true_dock: Array
    sim_time_s: float
    wall_time_s: float
    t: Array = field(repr=False)
    states: Array = field(repr=False)

    @property
    def docked(self) -> bool:
        return self.verdict.docked


def run_online(
    scenario: Scenario,
    *,
    seed: int = 0,
    uncertainty: float = 0.0,
    config_dir: Path | None = None,
    setup: OnlineSetup | None = None,
    generator: Generator | None = None,
) -> OnlineResult:
    """Fly ``scenario`` online (module docstring) and judge the arrival at its TRUE station
    (``scenario.dock``, or ``setup.simulator``'s true-dock keys); the guidance knows the station
    only from the fixes.

    Parameters
    ----------
    scenario : the mission; its ``online.usbl`` is the sensor (else ``vehicle_sim``'s keys).
    seed : navigation noise, hydrodynamic perturbation and USBL streams (as ``vehicle_sim``).
    uncertainty : hydrodynamic uncertainty of the simulated vehicle (fraction).
    setup : the settings (default :meth:`OnlineSetup.load`).
    generator : a generator to reuse across runs (else one of ``setup.replanner.method``).
    """
    wall = time.perf_counter()
    setup = setup if setup is not None else OnlineSetup.load(scenario, config_dir)
    sim = Simulator(
        scenario,
        dataclasses.replace(setup.simulator, seed=seed, uncertainty=uncertainty),
        setup.sitl,
        config_dir=config_dir,
    )
    base = DockingProblem.from_scenario(scenario)
    gen = generator if generator is not None else make_generator(setup.replanner.method, config_dir)
    gen.nlp_for(base)
    replanner = replanner_for(base, gen, setup.replanner)
    estimator = DockEstimator(setup.estimator)
    history = NavigationHistory(setup.estimator.navigation_buffer_s)
    controller = DockingController(
        setup.controller, base.vehicle, base.vehicle.actuators.thrust_limits, base.current
    )
    current = (base.current.north, base.current.east, 0.0)
    thrust: Array | None = None
    delivered: list[UsblFixSample] = []
    fixes = accepted = 0
    next_check = 0.0
    step_s = setup.replanner.reference_step_s
    while not sim.done:
        t = sim.t
        eta, nu = sim.estimate()
        history.append(NavigationPose(t, eta[0:3], eta[3:6]))
        state = water_relative_state7(eta, nu, current)
        check = t >= next_check - 1e-9
        if check:
            next_check += TRIGGER_PERIOD_S
        for fix in delivered:
            fixes += 1
            update = estimator.update(_measurement(fix), history.at(fix.stamp_s), t)
            if update.accepted:
                accepted += 1
                position = estimator.position
                assert position is not None  # an accepted fix leaves an estimate
                replanner.update_dock(
                    position,
                    covariance=estimator.covariance,
                    stamp_s=estimator.stamp_s,
                    velocity=estimator.velocity,
                    velocity_covariance=estimator.velocity_covariance,
                )
                check = True
        trigger = replanner.due(t, state) if check else None
        if trigger is not None:
            try:
                outcome = replanner.replan(t, state, thrust, trigger)
            except ValueError:  # the arrival time has passed
                outcome = None
            if outcome is not None and outcome.accepted:
                assert replanner.active is not None  # an accepted attempt is the active plan
                tr, x, u = replanner.active.reference(step_s)
                controller.set_reference(
                    tr, x, u, t0=outcome.t0, station_velocity=replanner.dock_velocity
                )
                sim.set_planned_arrival_surge(float(x[-1, 4]))
        command = (
            controller.command(t, state)
            if controller.has_reference
            else controller.safe_command(t, state)
        )
        thrust = np.asarray(command.thrust, dtype=float)
        sim.set_command(thrust)
        delivered = sim.step()
    verdict = sim.verdict
    assert verdict is not None
    aimed = replanner.aimed_station_at(sim.t)
    aim_error = float(np.linalg.norm(aimed - sim.true_dock)) if aimed is not None else float("nan")
    t_hist, states = sim.history()
    return OnlineResult(
        verdict=verdict,
        plans=list(replanner.outcomes),
        fixes=fixes,
        fixes_accepted=accepted,
        aim_error_m=aim_error,
        estimate=estimator.position,
        true_dock=sim.true_dock,
        sim_time_s=sim.t,
        wall_time_s=time.perf_counter() - wall,
        t=t_hist,
        states=states,
    )


def _measurement(fix: UsblFixSample) -> UsblMeasurement:
    """The fix as the estimator receives it (as ``usbl_fix_to_measurement`` of the message)."""
    return UsblMeasurement(
        fix.stamp_s,
        fix.slant_range_m,
        fix.azimuth_rad,
        fix.elevation_rad,
        range_noise_std_m=fix.range_noise_std_m,
        bearing_noise_std_rad=fix.bearing_noise_std_rad,
    )
