"""The stepped vehicle simulator behind the ``vehicle_sim`` node (thesis 3.4 SITLSP; docs/design.md §4,
§11, §13): the 6-DoF plant with thrusters (:mod:`.vehicle`), a constant current, navigation noise and
hydrodynamic uncertainty (:mod:`.environment`), USBL fixes of the (static, or drifting at a constant
velocity) station every ``usbl_period_s``
with the (5-35) noise (:mod:`.usbl`), arrival at the funnel (:class:`.sitl.ArrivalDetector`) judged
by the docking-enabling conditions (3-52) (:func:`.sitl.enabling_conditions`), and a mission
timeout. No ROS: the node converts and publishes.

The thrust command is a zero-order hold: :meth:`Simulator.set_command` stores [Tu, Tw, Tr] and the
next :meth:`Simulator.step` allocates it to the thrusters (with the pitch hold) and integrates one
step (RK4). Until a command arrives the vehicle holds the start's equilibrium thrust (U0 of the
problem). The arrival state is interpolated on the mouth plane between steps, as in the SITL runner.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from auv_dock_guidance.core.config import (DEPTH_M, DURATION_S, FREQUENCY_HZ,
                                           NOISE_COEFFICIENT_1_M2, POSITION_M, SPEED_M_S, Scenario)
from auv_dock_guidance.core.estimation import THESIS_NOISE_COEFFICIENT
from auv_dock_guidance.core.frames import rotation_body_to_ned
from auv_dock_guidance.core.evaluation import StateErrors
from auv_dock_guidance.core.problem import DockingProblem

from .environment import navigation_noise, perturb_hydrodynamics
from .sim_params import SimVehicleParams, load_sim_vehicle
from .sitl import ArrivalDetector, SitlSettings, enabling_conditions
from .usbl import UsblFixSample, UsblModel
from .vehicle import SimulatedVehicle, initial_plant_state

__all__ = ["ArrivalReport", "Simulator", "SimulatorSettings"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SimulatorSettings:
    """Simulation keys of ``config/nodes/vehicle_sim.yaml`` (section ``vehicle_sim.ros__parameters``).

    Read with the node's keys by :func:`auv_dock_guidance.nodes.parameters.load_node_settings`.
    The navigation-noise model, RK4 substeps and the arrival radius come from
    ``config/sim/sitl.yaml`` (:class:`.sitl.SitlSettings`), shared with the SITL runner.
    """

    scenario: str = "s5"
    seed: int = field(default=0, metadata={"min": 0})
    uncertainty: float = field(default=0.0, metadata={"min": 0.0, "lt": 1.0})
    step_rate_hz: float = field(default=20.0, metadata=FREQUENCY_HZ())
    usbl_period_s: float = field(default=40.0, metadata=DURATION_S("positive"))
    usbl_first_fix_s: float = field(default=0.0, metadata=DURATION_S())
    usbl_noise_coefficient: float = field(default=THESIS_NOISE_COEFFICIENT,
                                          metadata=NOISE_COEFFICIENT_1_M2())
    true_dock_from_scenario: bool = True
    true_dock_north_m: float = field(default=180.0, metadata=POSITION_M())
    true_dock_east_m: float = field(default=70.0, metadata=POSITION_M())
    true_dock_depth_m: float = field(default=11.0, metadata=DEPTH_M())
    station_velocity_north_m_s: float = field(default=0.0, metadata=SPEED_M_S())
    station_velocity_east_m_s: float = field(default=0.0, metadata=SPEED_M_S())
    mission_timeout_s: float = field(default=0.0, metadata=DURATION_S())
    navigation_noise: bool = True


@dataclass(frozen=True)
class ArrivalReport:
    """End of a mission: arrival at the funnel (judged by (3-52)) or timeout.

    Attributes
    ----------
    arrived : the origin crossed the mouth plane within the arrival radius.
    t : arrival time (interpolated) or the timeout (s).
    state : (12,) 6-DoF state there (NED, water-relative velocities).
    errors : against X(tf) = [true dock, psi_f, u_f, 0, 0]; the surge error is NaN when u_f is
        free and no plan told the simulator its planned value.
    within : per condition of (3-52).
    success : arrived and every condition holds.
    message : one line.
    """

    arrived: bool
    t: float
    state: Array
    errors: StateErrors
    within: dict[str, bool]
    success: bool
    message: str


class Simulator:
    """One mission of the simulated vehicle (module docstring).

    Parameters
    ----------
    scenario : start state, current, station (tolerances) and the dock (the true station unless
        ``settings`` overrides it).
    settings : simulation settings.
    sitl : navigation noise, substeps, arrival radius and (for the default timeout) the arrival
        margin.
    sim_vehicle : nominal 6-DoF coefficients (default: the scenario vehicle's ``sim`` section).
    """

    def __init__(self, scenario: Scenario, settings: SimulatorSettings, sitl: SitlSettings,
                 sim_vehicle: SimVehicleParams | None = None,
                 config_dir: Path | None = None) -> None:
        if sim_vehicle is None:
            sim_vehicle = load_sim_vehicle(scenario.vehicle.source or scenario.vehicle.name,
                                           config_dir)
        self.scenario, self.settings, self.sitl = scenario, settings, sitl
        rng = np.random.default_rng(settings.seed)
        params = (perturb_hydrodynamics(sim_vehicle, settings.uncertainty, rng)
                  if settings.uncertainty > 0.0 else sim_vehicle)
        self.vehicle = SimulatedVehicle(params)
        self.problem = DockingProblem.from_scenario(scenario)
        self.dt = 1.0 / settings.step_rate_hz
        self.current = (scenario.current_north_m_s, scenario.current_east_m_s, 0.0)
        self._current_n = np.array(self.current)
        #: the true station at t = 0 (m, NED); it drifts at the station velocity (a moving station)
        self.dock_start = (scenario.dock.position.astype(float)
                           if settings.true_dock_from_scenario
                           else np.array([settings.true_dock_north_m, settings.true_dock_east_m,
                                          settings.true_dock_depth_m]))
        self.station_velocity = np.array([settings.station_velocity_north_m_s,
                                          settings.station_velocity_east_m_s, 0.0])
        self._moving = bool(np.any(self.station_velocity != 0.0))
        self.arrival_heading_rad = float(scenario.dock.arrival_heading_rad)
        self._arrival = ArrivalDetector(self.dock_start, self.arrival_heading_rad,
                                        sitl.arrival_radius_m)
        if settings.mission_timeout_s > 0.0:
            self.timeout_s = settings.mission_timeout_s
        elif scenario.arrival_time_s is not None:
            self.timeout_s = scenario.arrival_time_s + sitl.arrival_margin_s
        else:
            self.timeout_s = 300.0
        steps = int(math.ceil(self.timeout_s / self.dt)) + 2
        self._noise = (navigation_noise(sitl.navigation_noise, steps, self.dt, rng)
                       if settings.navigation_noise else np.zeros((steps, 7)))
        self.usbl = UsblModel(np.random.default_rng([settings.seed, 1]),
                              settings.usbl_noise_coefficient)
        #: the fixed arrival surge, or the planned one (set_planned_arrival_surge) when free
        self.arrival_surge_m_s: float | None = scenario.arrival_surge_m_s
        self.command: Array = np.asarray(self.problem.start_thrust, dtype=float).copy()
        self.k = 0
        self.x: list[float] = initial_plant_state(
            self.problem.start, self.vehicle.layout.command(self.command))
        self._next_fix = settings.usbl_first_fix_s
        self.report: ArrivalReport | None = None

    # -- inputs -----------------------------------------------------------------------------------
    def set_command(self, thrust: Array) -> None:
        """Hold [Tu, Tw, Tr] (N, N, N m; FRD) from the next step on (non-finite values are
        refused with ValueError)."""
        thrust = np.asarray(thrust, dtype=float).reshape(3)
        if not np.all(np.isfinite(thrust)):
            raise ValueError(f"non-finite thrust command {thrust}")
        self.command = thrust.copy()

    def set_planned_arrival_surge(self, surge_m_s: float) -> None:
        """The plan's u_f, judged against at arrival when the scenario leaves it free."""
        if self.scenario.arrival_surge_m_s is None and math.isfinite(surge_m_s):
            self.arrival_surge_m_s = float(surge_m_s)

    # -- state ------------------------------------------------------------------------------------
    @property
    def t(self) -> float:
        """Simulation time (s)."""
        return self.k * self.dt

    @property
    def done(self) -> bool:
        return self.report is not None

    @property
    def true_dock(self) -> Array:
        """The true station position now (m, NED)."""
        return self.dock_start + self.station_velocity * self.t if self._moving \
            else self.dock_start

    def truth(self) -> tuple[Array, Array]:
        """(eta (6,) NED, nu (6,) body FRD over ground) of the true state."""
        x = self.x
        return self._with_ground_velocity(np.array(x[0:6]), np.array(x[6:12]))

    def estimate(self) -> tuple[Array, Array]:
        """:meth:`truth` plus the navigation errors of this step on [x, y, z, psi, u, w, r]."""
        n = self._noise[min(self.k, len(self._noise) - 1)]
        eta = np.array(self.x[0:6])
        nu = np.array(self.x[6:12])
        eta[[0, 1, 2, 5]] += n[0:4]
        nu[[0, 2, 5]] += n[4:7]
        return self._with_ground_velocity(eta, nu)

    def _with_ground_velocity(self, eta: Array, nu_r: Array) -> tuple[Array, Array]:
        nu = nu_r.copy()
        nu[0:3] += rotation_body_to_ned(eta[3], eta[4], eta[5]).T @ self._current_n
        return eta, nu

    def distance_to_dock_m(self) -> float:
        return float(np.linalg.norm(np.array(self.x[0:3]) - self.true_dock))

    # -- stepping ---------------------------------------------------------------------------------
    def step(self) -> UsblFixSample | None:
        """Advance one step under the held command; returns the USBL fix received at the new time
        (or None). After the mission has ended (:attr:`report` set) this does nothing."""
        if self.report is not None:
            return None
        x_prev = self.x
        thrusts = self.vehicle.layout.command(self.command, x_prev[4], x_prev[10])
        self.x = self.vehicle.step(self.t, x_prev, thrusts, self.current, self.dt,
                                   self.sitl.substeps)
        self.k += 1
        x, t = self.x, self.t
        if self._moving:
            self._arrival = ArrivalDetector(self.true_dock, self.arrival_heading_rad,
                                            self.sitl.arrival_radius_m)
        if not (math.isfinite(sum(x)) and abs(x[4]) < 1.4):
            self.report = self._judge(False, t, np.array(x_prev[0:12]),
                                      f"the vehicle diverged at t = {t:.2f} s")
        elif self._arrival.reached(x):
            s0, s1 = self._arrival.signed_distance(x_prev), self._arrival.signed_distance(x)
            frac = s0 / (s0 - s1) if s1 != s0 and s0 < 0.0 else 1.0
            state = np.array(x_prev[0:12]) + frac * (np.array(x[0:12]) - np.array(x_prev[0:12]))
            self.report = self._judge(True, t - self.dt + frac * self.dt, state, "")
        elif t >= self.timeout_s - 1e-9:
            self.report = self._judge(False, t, np.array(x[0:12]),
                                      f"mission timeout at t = {t:.1f} s without arrival")
        if t >= self._next_fix - 1e-9:
            self._next_fix += self.settings.usbl_period_s
            return self.fix()
        return None

    def fix(self) -> UsblFixSample:
        """A USBL fix of the true station from the true pose now."""
        x = self.x
        return self.usbl.fix(self.t, np.array(x[0:3]), np.array(x[3:6]), self.true_dock)

    def _judge(self, arrived: bool, t: float, state: Array, message: str) -> ArrivalReport:
        uf = self.arrival_surge_m_s if self.arrival_surge_m_s is not None else math.nan
        target = np.array([*self.true_dock, self.arrival_heading_rad, uf, 0.0, 0.0])
        errors = StateErrors.between(state[[0, 1, 2, 5, 6, 8, 11]], target)
        within = enabling_conditions(errors, self.scenario.station)
        success = arrived and all(within.values())
        if not message:
            failed = [k for k, ok in within.items() if not ok]
            message = "docked" if success else "arrived, not docked: " + ", ".join(failed)
            if math.isnan(uf):
                message += " (free arrival surge and no plan received: surge not judged)"
        return ArrivalReport(arrived, t, state, errors, within, success, message)
