"""The stepped vehicle simulator behind the ``vehicle_sim`` node (thesis 3.4 SITLSP; docs/design.md §4,
§11, §13): the 6-DoF plant with thrusters (:mod:`.vehicle`), a constant current, navigation noise and
hydrodynamic uncertainty (:mod:`.environment`), USBL fixes of the (static, or drifting at a constant
velocity) station from :class:`.usbl.UsblSensor` (an online scenario's ``online.usbl``; else every
``usbl_period_s`` with the (5-35) noise, delivered at the ping as the thesis has them), arrival at
the funnel and a mission timeout. No ROS: the node converts and publishes.

Each step is :class:`.closed_loop.PlantStepper`'s, the SITL runner's too. The simulator keeps the
mission's state history (20 Hz for a few hundred seconds), so its :class:`.docking.DockingVerdict`
is computed by :func:`.docking.judge_docking` like the SITL runner's, with the one definition of
docked (docs/design.md §5): (3-52) at the mouth plane against the true station, the nose
captured, no no-fly zone of the scenario entered.

The thrust command is a zero-order hold: :meth:`Simulator.set_command` stores [Tu, Tw, Tr] and the
next :meth:`Simulator.step` allocates it to the thrusters (with the pitch hold) and integrates one
step (RK4). Until a command arrives the vehicle holds the start's equilibrium thrust (U0 of the
problem). The arrival state is interpolated on the mouth plane between steps.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Collection
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from auv_dock_guidance.core.config import (
    DEPTH_M,
    DURATION_S,
    FREQUENCY_HZ,
    NOISE_COEFFICIENT_1_M2,
    POSITION_M,
    SPEED_M_S,
    Scenario,
)
from auv_dock_guidance.core.estimation import THESIS_NOISE_COEFFICIENT
from auv_dock_guidance.core.frames import ned_to_body
from auv_dock_guidance.core.problem import DockingProblem

from .closed_loop import PlantStepper
from .docking import ArrivalDetector, DockingVerdict, MovingArrivalDetector, judge_docking
from .environment import navigation_noise, perturb_hydrodynamics
from .sim_params import SimVehicleParams
from .sitl import SitlSettings, scenario_sim_vehicle
from .usbl import UsblFixSample, UsblSensor, UsblSettings
from .vehicle import SimulatedVehicle, initial_plant_state

__all__ = ["Simulator", "SimulatorSettings"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SimulatorSettings:
    """Simulation keys of ``config/nodes/vehicle_sim.yaml`` (section ``vehicle_sim.ros__parameters``).

    Read with the node's keys by :func:`auv_dock_guidance.nodes.parameters.load_node_settings`.
    The navigation-noise model, RK4 substeps and the arrival radius come from
    ``config/sim/sitl.yaml`` (:class:`.sitl.SitlSettings`), shared with the SITL runner.
    """

    scenario: str = "s5_thesis"
    seed: int = field(default=0, metadata={"min": 0})
    uncertainty: float = field(default=0.0, metadata={"min": 0.0, "lt": 1.0})
    step_rate_hz: float = field(default=20.0, metadata=FREQUENCY_HZ())
    usbl_period_s: float = field(default=40.0, metadata=DURATION_S("positive"))
    usbl_first_fix_s: float = field(default=0.0, metadata=DURATION_S())
    usbl_noise_coefficient: float = field(
        default=THESIS_NOISE_COEFFICIENT, metadata=NOISE_COEFFICIENT_1_M2()
    )
    true_dock_from_scenario: bool = True
    true_dock_north_m: float = field(default=180.0, metadata=POSITION_M())
    true_dock_east_m: float = field(default=70.0, metadata=POSITION_M())
    true_dock_depth_m: float = field(default=11.0, metadata=DEPTH_M())
    station_velocity_north_m_s: float = field(default=0.0, metadata=SPEED_M_S())
    station_velocity_east_m_s: float = field(default=0.0, metadata=SPEED_M_S())
    mission_timeout_s: float = field(default=0.0, metadata=DURATION_S())
    navigation_noise: bool = True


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

    Attributes
    ----------
    verdict : the mission's :class:`~.docking.DockingVerdict` once it has ended (arrival,
        divergence or timeout; None before). Its errors are against X(tf) = [true dock, psi_f,
        u_f, 0, 0], with a NaN surge error when u_f is free and no plan told the simulator its
        planned value; without an arrival they are those of the state where the mission ended.
    """

    def __init__(
        self,
        scenario: Scenario,
        settings: SimulatorSettings,
        sitl: SitlSettings,
        sim_vehicle: SimVehicleParams | None = None,
        config_dir: Path | None = None,
        usbl: UsblSettings | None = None,
    ) -> None:
        if sim_vehicle is None:
            sim_vehicle = scenario_sim_vehicle(scenario, config_dir)
        self.scenario, self.settings, self.sitl = scenario, settings, sitl
        rng = np.random.default_rng(settings.seed)
        params = (
            perturb_hydrodynamics(sim_vehicle, settings.uncertainty, rng)
            if settings.uncertainty > 0.0
            else sim_vehicle
        )
        self.vehicle = SimulatedVehicle(params)
        self.problem = DockingProblem.from_scenario(scenario)
        self.dt = 1.0 / settings.step_rate_hz
        self.current = (scenario.current_north_m_s, scenario.current_east_m_s, 0.0)
        #: the true station at t = 0 (m, NED); it drifts at the station velocity (a moving station)
        self.dock_start = (
            scenario.dock.position.astype(float)
            if settings.true_dock_from_scenario
            else np.array(
                [settings.true_dock_north_m, settings.true_dock_east_m, settings.true_dock_depth_m]
            )
        )
        drift = np.array(
            [settings.station_velocity_north_m_s, settings.station_velocity_east_m_s, 0.0]
        )
        towed = scenario.dock.velocity  # the scenario's, unless the settings give a velocity
        self.station_velocity = towed if towed is not None and not np.any(drift) else drift
        self._moving = bool(np.any(self.station_velocity != 0.0))
        #: u(tf) - u_f of the true station, (v - c) . a if it moves (docs/design.md §17)
        self._surge_offset = (
            dataclasses.replace(
                self.problem, dock_velocity=self.station_velocity
            ).arrival_surge_offset()
            if self._moving
            else 0.0
        )
        self.arrival_heading_rad = float(scenario.dock.arrival_heading_rad)
        if settings.mission_timeout_s > 0.0:
            self.timeout_s = settings.mission_timeout_s
        elif scenario.arrival_time_s is not None:
            self.timeout_s = scenario.arrival_time_s + sitl.arrival_margin_s
        else:
            self.timeout_s = 300.0
        steps = int(math.ceil(self.timeout_s / self.dt)) + 2
        self._noise = (
            navigation_noise(sitl.navigation_noise, steps, self.dt, rng)
            if settings.navigation_noise
            else np.zeros((steps, 7))
        )
        self.usbl = UsblSensor(
            usbl if usbl is not None else self.usbl_settings(scenario, settings),
            np.random.default_rng([settings.seed, 1]),
        )
        #: the fixed arrival surge, or the planned one (set_planned_arrival_surge) when free
        self.arrival_surge_m_s: float | None = scenario.arrival_surge_m_s
        self.command: Array = np.asarray(self.problem.start_thrust, dtype=float).copy()
        x0 = initial_plant_state(self.problem.start, self.vehicle.layout.command(self.command))
        self._plant = PlantStepper(
            self.vehicle,
            x0,
            self.dt,
            sitl.substeps,
            MovingArrivalDetector(
                self.dock_start,
                self.station_velocity,
                self.arrival_heading_rad,
                sitl.arrival_radius_m,
            )
            if self._moving
            else ArrivalDetector(self.dock_start, self.arrival_heading_rad, sitl.arrival_radius_m),
        )
        self._history_t: list[float] = [0.0]
        self._history_x: list[list[float]] = [x0]
        self.verdict: DockingVerdict | None = None

    # -- inputs -----------------------------------------------------------------------------------
    def set_command(self, thrust: Array) -> None:
        """Hold [Tu, Tw, Tr] (N, N, N m; FRD) from the next step on (non-finite values are
        refused with ValueError)."""
        thrust = np.asarray(thrust, dtype=float).reshape(3)
        if not np.all(np.isfinite(thrust)):
            raise ValueError(f"non-finite thrust command {thrust}")
        self.command = thrust.copy()

    def set_planned_arrival_surge(self, surge_m_s: float) -> None:
        """The plan's arrival surge through the water, judged against at arrival when the
        scenario leaves u_f free (a moving station's u_f relative to it, with its true
        velocity: docs/design.md §17)."""
        if self.scenario.arrival_surge_m_s is None and math.isfinite(surge_m_s):
            self.arrival_surge_m_s = float(surge_m_s) - self._surge_offset

    # -- state ------------------------------------------------------------------------------------
    @property
    def t(self) -> float:
        """Simulation time (s)."""
        return self.k * self.dt

    @property
    def k(self) -> int:
        """Steps taken."""
        return self._plant.k

    @property
    def x(self) -> list[float]:
        """The plant state now (17 floats: the 6-DoF state, then the 5 thruster states)."""
        return self._plant.x

    @x.setter
    def x(self, x: list[float]) -> None:
        """Put the vehicle at the plant state ``x`` now; the state history the verdict judges
        starts again from here."""
        self._plant.x = list(x)
        self._history_t, self._history_x = [self.t], [self._plant.x]

    @property
    def done(self) -> bool:
        return self.verdict is not None

    @property
    def true_dock(self) -> Array:
        """The true station position now (m, NED)."""
        return self._dock_at(self.t)

    def _dock_at(self, t: float) -> Array:
        return self.dock_start + self.station_velocity * t if self._moving else self.dock_start

    def truth(self) -> tuple[Array, Array]:
        """(eta (6,) NED, nu (6,) body FRD over ground) of the true state."""
        x = self.x
        return self._with_ground_velocity(x[0:6], x[6:12])

    def estimate(self) -> tuple[Array, Array]:
        """:meth:`truth` plus the navigation errors of this step on [x, y, z, psi, u, w, r]."""
        n = self._noise[min(self.k, len(self._noise) - 1)].tolist()
        eta, nu = self.x[0:6], self.x[6:12]
        for i, j in enumerate((0, 1, 2, 5)):
            eta[j] += n[i]
        for i, j in enumerate((0, 2, 5)):
            nu[j] += n[4 + i]
        return self._with_ground_velocity(eta, nu)

    def _with_ground_velocity(self, eta: list[float], nu_r: list[float]) -> tuple[Array, Array]:
        # lists, not arrays: once per published odometry (20 Hz), where arrays cost more
        v = ned_to_body(eta[3], eta[4], eta[5], self.current)
        nu = [nu_r[0] + v[0], nu_r[1] + v[1], nu_r[2] + v[2], *nu_r[3:6]]
        return np.array(eta, dtype=float), np.array(nu, dtype=float)

    def distance_to_dock_m(self) -> float:
        return float(np.linalg.norm(np.array(self.x[0:3]) - self.true_dock))

    # -- stepping ---------------------------------------------------------------------------------
    @staticmethod
    def usbl_settings(
        scenario: Scenario, settings: SimulatorSettings, given: Collection[str] = ()
    ) -> UsblSettings:
        """The sensor: ``scenario.online.usbl`` with the node keys named in ``given`` in place
        of its values (``usbl_period_s``, ``usbl_first_fix_s``; ``usbl_noise_coefficient``, which
        makes the noise (5-35)), or for an offline scenario those keys with no latency."""
        if scenario.online is not None:
            usbl = scenario.online.usbl
            if "usbl_period_s" in given:
                usbl = dataclasses.replace(usbl, period_s=settings.usbl_period_s)
            if "usbl_first_fix_s" in given:
                usbl = dataclasses.replace(usbl, first_fix_s=settings.usbl_first_fix_s)
            if "usbl_noise_coefficient" in given:
                usbl = dataclasses.replace(
                    usbl,
                    noise_coefficient=settings.usbl_noise_coefficient,
                    range_sigma_fraction=None,
                    bearing_sigma_deg=None,
                )
            return usbl
        return UsblSettings(
            period_s=settings.usbl_period_s,
            first_fix_s=settings.usbl_first_fix_s,
            noise_coefficient=settings.usbl_noise_coefficient,
            sound_speed_m_s=math.inf,
        )

    def history(self) -> tuple[Array, Array]:
        """Times (K,) and plant states (K, 17) of the mission so far."""
        return np.array(self._history_t), np.array(self._history_x)

    def step(self) -> list[UsblFixSample]:
        """Advance one step under the held command; returns the USBL fixes delivered by the new
        time (stamped at their pings). After the mission has ended (:attr:`verdict` set) this
        does nothing."""
        if self.verdict is not None:
            return []
        plant = self._plant
        if isinstance(plant.detector, MovingArrivalDetector):  # where the station is at its end
            plant.detector.move_to((plant.k + 1) * self.dt)
        plant.step(self.command, self.current)
        t = self.t
        self._history_t.append(t)
        self._history_x.append(plant.x)
        if plant.diverged:
            self.verdict = self._judge(f"the vehicle diverged at t = {t:.2f} s")
        elif plant.arrival is not None:
            self.verdict = self._judge("")
        elif t >= self.timeout_s - 1e-9:
            self.verdict = self._judge(f"mission timeout at t = {t:.1f} s without arrival")
        x = plant.x
        return self.usbl.poll(t, np.array(x[0:3]), np.array(x[3:6]), self.true_dock)

    def _judge(self, reason: str) -> DockingVerdict:
        """The verdict of the history so far (``reason``: why it ended without an arrival)."""
        uf = self.arrival_surge_m_s if self.arrival_surge_m_s is not None else math.nan
        # a moving station's arrival in its frame (docs/design.md §17), u_f relative to it
        dock = self.dock_start if self._moving else self.true_dock
        uf += self._surge_offset
        target = np.array([*dock, self.arrival_heading_rad, uf, 0.0, 0.0])
        return judge_docking(
            np.array(self._history_t),
            np.array(self._history_x),
            self._plant.arrival,
            target,
            station=self.scenario.station,
            dock=dock,
            arrival_heading_rad=self.arrival_heading_rad,
            nose_x_m=self.vehicle.params.nose_x_m,
            no_fly_zones=self.problem.no_fly_zones,
            reason=reason,
            station_velocity=self.station_velocity if self._moving else None,
        )
