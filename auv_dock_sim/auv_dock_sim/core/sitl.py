"""Software-in-the-loop docking (thesis 3.4, Fig. 3.3; 4.6.2, 5.2.1): plan with any generator, fly
the plan in closed loop on the 6-DoF model, and judge the arrival.

Loop, at the control rate (default 20 Hz): navigation estimate = true state + noise
(:mod:`.environment`) -> traveling waypoint + sliding-mode controller
(:class:`auv_dock_guidance.core.control.DockingController`) -> thruster allocation and saturation
(:mod:`.thrusters`) -> 6-DoF model with thruster lag over one control interval (RK4, :mod:`.vehicle`).

Each step is :class:`.closed_loop.PlantStepper`'s, the one the simulator behind ``vehicle_sim``
takes too. Arrival: the moment the vehicle's origin crosses the funnel's mouth plane within
``arrival_radius_m`` of the station (:class:`.docking.ArrivalDetector`); the run is judged by
:func:`.docking.judge_docking`, the one definition of docked (docs/design.md §5): (3-52) at the
mouth plane, the nose captured by the funnel, no no-fly zone entered.
The run stops once the vehicle has arrived and the plan's arrival time has passed (the thesis stops
at t_f; the errors at t_f are reported too), or ``arrival_margin_s`` after t_f.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import simpson
from scipy.spatial import cKDTree

from auv_dock_guidance.core.config import (
    DISTANCE_M,
    DURATION_S,
    FREQUENCY_HZ,
    Scenario,
    default_config_dir,
    load_settings,
)
from auv_dock_guidance.core.control import ControllerSettings, DockingController
from auv_dock_guidance.core.evaluation import StateErrors, dense_samples
from auv_dock_guidance.core.generators import Generator, make_generator
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.result import TrajectoryResult

from .closed_loop import PlantStepper
from .docking import Arrival, ArrivalDetector, Capture, DockingVerdict, judge_docking, reduced_state
from .environment import (
    ConstantCurrent,
    CurrentField,
    NavigationNoise,
    navigation_noise,
    perturb_hydrodynamics,
)
from .sim_params import SimVehicleParams, load_sim_vehicle
from .vehicle import PLANT_STATES, SimulatedVehicle, initial_plant_state

__all__ = [
    "SitlResult",
    "SitlSettings",
    "Tracking",
    "run_sitl",
    "scenario_sim_vehicle",
    "simulate_plan",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SitlSettings:
    """Settings of a SITL run (``config/sim/sitl.yaml``, section ``sitl``).

    ``controller_knows_thruster_lag``: the controller's ``actuator_lag_s`` (its feed-forward lead)
    is set to the vehicle's nominal thruster time constant, as an onboard controller configured
    for its own thrusters would be; False keeps the controller file's value.
    """

    control_rate_hz: float = field(default=20.0, metadata=FREQUENCY_HZ())
    substeps: int = field(default=1, metadata={"min": 1, "max": 100})
    uncertainty: float = field(default=0.0, metadata={"min": 0.0, "lt": 1.0})
    seed: int = field(default=0, metadata={"min": 0})
    arrival_margin_s: float = field(default=30.0, metadata=DURATION_S())
    arrival_radius_m: float = field(default=5.0, metadata=DISTANCE_M("positive"))
    controller_knows_thruster_lag: bool = True
    navigation_noise: NavigationNoise = field(
        default_factory=lambda: NavigationNoise(  # sitl.yaml's
            position_m=0.02,
            depth_m=0.01,
            heading_deg=0.2,
            surge_m_s=0.002,
            heave_m_s=0.002,
            yaw_rate_deg_s=0.05,
            correlation_time_s=2.0,
        )
    )

    @classmethod
    def load(cls, config_dir: Path | None = None) -> SitlSettings:
        """Read ``<config_dir>/sim/sitl.yaml`` (ConfigError naming file and key if invalid)."""
        root = config_dir if config_dir is not None else default_config_dir()
        return load_settings(cls, Path(root) / "sim" / "sitl.yaml", "sitl")


@dataclass(frozen=True)
class Tracking:
    """Distances of the flown CG path from the planned path up to the arrival (m): cross-track
    (to the nearest point of the path) max and RMS, and the largest distance to the planned
    position at the same time."""

    max_cross_track_m: float
    rms_m: float
    max_time_sync_m: float


@dataclass(frozen=True)
class SitlResult:
    """Outcome of one SITL run; ``histories`` hold the time series (control steps, SI units).

    ``verdict``: the :class:`~.docking.DockingVerdict` of the flown history
    (:func:`~.docking.judge_docking`, the definition of docked the simulator node's DockingReport
    shares: (3-52) at arrival, the nose captured, no no-fly zone entered by the CG's path, as the
    planner treats it; :meth:`~.docking.DockingVerdict.not_flown` when the plan failed).
    ``docked``, ``message``, ``tolerances``, ``capture`` and ``nfz_min_clearance_m`` are its;
    ``success`` (= ``arrived``): the plan succeeded and the vehicle reached the mouth plane.
    ``errors``, ``within`` and ``arrival_time_s`` are the verdict's at the arrival (None, empty,
    NaN without one); ``errors_at_tf`` at the plan's arrival time (where the thesis stops its SITL
    runs), both against X(tf) of the problem (the planned u_f when it is free).
    ``energy_J_actual``: (4-9) of the controller's commands up to the arrival, normalised by that
    duration, next to the plan's ``energy_J_planned``. ``wall_time_s`` = plan solve + closed
    loop + this report (the NLP build is not counted); ``real_time_factor`` = ``sim_time_s`` /
    ``wall_time_s``.
    ``histories`` keys: ``t`` (K,), ``state`` (K, 17) true plant state [eta, nu_r, 5 thrusts],
    ``estimate`` (K, 7), ``command`` (K, 3) the controller's [Tu, Tw, Tr], ``thruster_command``
    (K, 5) after allocation and saturation, ``waypoint`` (K, 3), ``reference`` (K, 7),
    ``cross_track`` (K,) the controller's own (estimated) cross-track distance.
    """

    scenario: str
    method: str
    plan: TrajectoryResult
    verdict: DockingVerdict
    errors_at_tf: StateErrors | None
    tracking: Tracking | None
    energy_J_actual: float
    energy_J_planned: float
    sim_time_s: float
    plan_solve_time_s: float
    loop_wall_time_s: float
    wall_time_s: float
    seed: int
    uncertainty: float
    histories: dict[str, Array] = field(repr=False, default_factory=dict)

    @property
    def arrived(self) -> bool:
        return self.verdict.arrived

    @property
    def success(self) -> bool:
        return self.verdict.arrived

    @property
    def docked(self) -> bool:
        return self.verdict.docked

    @property
    def message(self) -> str:
        return self.verdict.message

    @property
    def arrival_time_s(self) -> float:
        return self.verdict.t_s if self.verdict.arrived else math.nan

    @property
    def errors(self) -> StateErrors | None:
        return self.verdict.errors if self.verdict.arrived else None

    @property
    def tolerances(self) -> dict[str, float]:
        return self.verdict.tolerances

    @property
    def within(self) -> dict[str, bool]:
        return dict(self.verdict.within) if self.verdict.arrived else {}

    @property
    def capture(self) -> Capture:
        return self.verdict.capture

    @property
    def nfz_min_clearance_m(self) -> float:
        return self.verdict.nfz_min_clearance_m

    @property
    def real_time_factor(self) -> float:
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0.0 else math.inf

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready report (degrees for angles; None for what does not exist)."""

        def num(v: float) -> float | None:
            return float(v) if math.isfinite(v) else None

        c, tr = self.capture, self.tracking
        return {
            "scenario": self.scenario,
            "method": self.method,
            "success": self.success,
            "docked": self.docked,
            "message": self.message,
            "plan": {
                "success": self.plan.success,
                "status": self.plan.status,
                "tf_s": self.plan.tf,
                "solve_time_s": self.plan_solve_time_s,
            },
            "arrived": self.arrived,
            "arrival_time_s": num(self.arrival_time_s),
            "errors": self.errors.as_dict() if self.errors else None,
            "errors_at_tf": self.errors_at_tf.as_dict() if self.errors_at_tf else None,
            "tolerances": dict(self.tolerances),
            "within_tolerances": dict(self.within),
            "capture": {
                "crossed": c.crossed,
                "inside_mouth": c.inside_mouth,
                "aligned": c.aligned,
                "radial_m": num(c.radial_m),
                "approach_deg": num(c.approach_deg),
                "axis_deg": num(c.axis_deg),
                "course_deg": num(c.course_deg),
            },
            "tracking": (
                {
                    "max_cross_track_m": tr.max_cross_track_m,
                    "rms_m": tr.rms_m,
                    "max_time_sync_m": tr.max_time_sync_m,
                }
                if tr
                else None
            ),
            "nfz": {
                "min_clearance_m": num(self.nfz_min_clearance_m),
                "entered": self.nfz_min_clearance_m < 0.0,
            },
            "energy_J_actual": num(self.energy_J_actual),
            "energy_J_planned": num(self.energy_J_planned),
            "sim_time_s": self.sim_time_s,
            "plan_solve_time_s": self.plan_solve_time_s,
            "loop_wall_time_s": self.loop_wall_time_s,
            "wall_time_s": self.wall_time_s,
            "real_time_factor": num(self.real_time_factor),
            "seed": self.seed,
            "uncertainty": self.uncertainty,
        }


# --------------------------------------------------------------------------------------------------
# Runner
# --------------------------------------------------------------------------------------------------


def run_sitl(
    scenario: Scenario,
    method: str = "idvd",
    *,
    config_dir: Path | None = None,
    settings: SitlSettings | None = None,
    seed: int | None = None,
    uncertainty: float | None = None,
    generator: Generator | None = None,
    controller_settings: ControllerSettings | None = None,
    sim_vehicle: SimVehicleParams | None = None,
) -> SitlResult:
    """Plan ``scenario`` with ``method`` and fly the plan (:func:`simulate_plan`).

    The generator's NLP is built before the clock starts (``generator.nlp_for``); ``wall_time_s``
    counts the solve and the closed loop. A failed plan is not flown (``success`` False).

    Parameters
    ----------
    scenario : the docking problem; its vehicle file must have a ``sim`` section.
    method : a name of :data:`auv_dock_guidance.core.generators.METHODS`.
    config_dir : configuration directory (generators, controller, sim settings).
    settings, seed, uncertainty : run settings (default ``config/sim/sitl.yaml``); ``seed`` and
        ``uncertainty`` override the settings' values.
    generator : a generator to reuse (else ``make_generator(method, config_dir)``).
    controller_settings : controller settings (else ``config/nodes/dock_controller.yaml``).
    sim_vehicle : nominal 6-DoF coefficients (else the scenario vehicle's ``sim`` section).
    """
    problem = DockingProblem.from_scenario(scenario)
    gen = generator if generator is not None else make_generator(method, config_dir)
    gen.nlp_for(problem)
    start = time.perf_counter()
    plan = gen.solve(problem)
    solve_time = time.perf_counter() - start
    if sim_vehicle is None:
        sim_vehicle = scenario_sim_vehicle(scenario, config_dir)
    return simulate_plan(
        problem,
        plan,
        sim_vehicle,
        scenario=scenario,
        config_dir=config_dir,
        settings=settings,
        seed=seed,
        uncertainty=uncertainty,
        controller_settings=controller_settings,
        plan_solve_time_s=solve_time,
        method=method,
    )


def scenario_sim_vehicle(scenario: Scenario, config_dir: Path | None = None) -> SimVehicleParams:
    """The nominal 6-DoF coefficients of the scenario's vehicle (its file's ``sim`` section)."""
    source = (
        scenario.vehicle.source if scenario.vehicle.source is not None else scenario.vehicle.name
    )
    return load_sim_vehicle(source, config_dir)


def simulate_plan(
    problem: DockingProblem,
    plan: TrajectoryResult,
    sim_vehicle: SimVehicleParams,
    *,
    scenario: Scenario,
    config_dir: Path | None = None,
    settings: SitlSettings | None = None,
    seed: int | None = None,
    uncertainty: float | None = None,
    controller_settings: ControllerSettings | None = None,
    current_field: CurrentField | None = None,
    plan_solve_time_s: float = 0.0,
    method: str | None = None,
) -> SitlResult:
    """Fly ``plan`` in closed loop on the 6-DoF model and report the arrival (module docstring).

    Parameters
    ----------
    problem, plan : the docking problem and a trajectory for it.
    sim_vehicle : nominal 6-DoF coefficients; perturbed by ``uncertainty`` with the run's seed.
    scenario : for the station (tolerances, geometry) and the dock pose.
    current_field : the water current (default: the problem's constant current).
    plan_solve_time_s : added to ``wall_time_s``.
    """
    settings = settings if settings is not None else SitlSettings.load(config_dir)
    seed = settings.seed if seed is None else int(seed)
    uncertainty = settings.uncertainty if uncertainty is None else float(uncertainty)
    method = method or plan.method
    if not plan.success:
        return SitlResult(
            scenario=scenario.name,
            method=method,
            plan=plan,
            verdict=DockingVerdict.not_flown(scenario.station, f"planner failed: {plan.message}"),
            errors_at_tf=None,
            tracking=None,
            energy_J_actual=math.nan,
            energy_J_planned=math.nan,
            sim_time_s=0.0,
            plan_solve_time_s=plan_solve_time_s,
            loop_wall_time_s=0.0,
            wall_time_s=plan_solve_time_s,
            seed=seed,
            uncertainty=uncertainty,
        )

    loop_start = time.perf_counter()
    rng = np.random.default_rng(seed)
    params = (
        perturb_hydrodynamics(sim_vehicle, uncertainty, rng) if uncertainty > 0.0 else sim_vehicle
    )
    vehicle = SimulatedVehicle(params)
    layout = vehicle.layout
    field_ = (
        current_field
        if current_field is not None
        else ConstantCurrent(problem.current.north, problem.current.east)
    )
    steady = (
        tuple(float(a) for a in field_(problem.start[:3], 0.0))
        if isinstance(field_, ConstantCurrent)
        else None
    )
    cs = (
        controller_settings
        if controller_settings is not None
        else ControllerSettings.load(config_dir)
    )
    if settings.controller_knows_thruster_lag:  # the nominal lag, not the perturbed one
        cs = dataclasses.replace(cs, actuator_lag_s=sim_vehicle.thruster_time_constant_s)
    controller = DockingController(
        cs, problem.vehicle, params.generalised_thrust_limits, problem.current
    )
    controller.set_reference_from_result(plan, t0=0.0)

    dt = 1.0 / settings.control_rate_hz
    tf = plan.tf
    steps = int(math.ceil((tf + settings.arrival_margin_s) / dt))
    noise = navigation_noise(settings.navigation_noise, steps, dt, rng)

    arrival = ArrivalDetector(
        problem.dock_position, problem.arrival_heading_rad, settings.arrival_radius_m
    )

    states = np.empty((steps + 1, PLANT_STATES))
    estimates = np.empty((steps, 7))
    commands = np.empty((steps, 3))
    thruster_cmds = np.empty((steps, 5))
    waypoints = np.empty((steps, 3))
    references = np.empty((steps, 7))
    cross = np.empty(steps)

    x = initial_plant_state(problem.start, layout.command(plan.u[0]))
    states[0] = x
    plant = PlantStepper(vehicle, x, dt, settings.substeps, arrival)
    message = ""
    k_end = steps
    for k in range(steps):
        t = k * dt
        est = reduced_state(x) + noise[k]
        cmd = controller.command(t, est)
        if steady is None:
            c = field_(np.array(x[:3]), t)
            thrusts = plant.step(cmd.thrust, (float(c[0]), float(c[1]), float(c[2])))
        else:
            thrusts = plant.step(cmd.thrust, steady)
        x = plant.x
        estimates[k] = est
        commands[k] = cmd.thrust
        thruster_cmds[k] = thrusts
        waypoints[k] = cmd.waypoint
        references[k] = cmd.reference_state
        cross[k] = cmd.cross_track_m
        states[k + 1] = x
        if plant.diverged:
            message = f"the vehicle diverged at t = {t + dt:.2f} s"
            k_end = k + 1
            break
        if plant.arrival is not None and t + dt >= tf:
            k_end = k + 1
            break
    t_hist = np.arange(k_end + 1, dtype=np.float64) * dt
    states = states[: k_end + 1]
    histories = {
        "t": t_hist,
        "state": states,
        "estimate": estimates[:k_end],
        "command": commands[:k_end],
        "thruster_command": thruster_cmds[:k_end],
        "waypoint": waypoints[:k_end],
        "reference": references[:k_end],
        "cross_track": cross[:k_end],
    }
    result = _report(
        problem,
        plan,
        scenario,
        params,
        settings,
        histories,
        plant.arrival,
        message,
        method,
        seed,
        uncertainty,
        plan_solve_time_s,
    )
    loop_time = time.perf_counter() - loop_start  # closed loop and its report
    return dataclasses.replace(
        result, loop_wall_time_s=loop_time, wall_time_s=plan_solve_time_s + loop_time
    )


# --------------------------------------------------------------------------------------------------
# Report
# --------------------------------------------------------------------------------------------------


def _tracking(plan: TrajectoryResult, t: Array, positions: Array) -> Tracking:
    """Cross-track distance of ``positions`` to the planned polyline (nearest vertex, refined on its
    two segments) and the time-synchronous distance to the plan."""
    n = max(200, int(plan.tf / 0.02))
    tp, xp, _ = dense_samples(plan, min(n, 20001))
    path = xp[:, :3]
    _, idx = cKDTree(path).query(positions)
    best = np.linalg.norm(positions - path[idx], axis=1)
    for lo in (idx - 1, idx):
        lo = np.clip(lo, 0, len(path) - 2)
        a, b = path[lo], path[lo + 1]
        ab = b - a
        s = np.clip(
            np.einsum("ij,ij->i", positions - a, ab)
            / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12),
            0.0,
            1.0,
        )
        best = np.minimum(best, np.linalg.norm(positions - (a + s[:, None] * ab), axis=1))
    sync_mask = t <= plan.tf
    planned_now = np.column_stack([np.interp(t[sync_mask], tp, path[:, j]) for j in range(3)])
    sync = np.linalg.norm(positions[sync_mask] - planned_now, axis=1)
    return Tracking(
        max_cross_track_m=float(best.max()),
        rms_m=float(np.sqrt(np.mean(best**2))),
        max_time_sync_m=float(sync.max()) if sync.size else math.nan,
    )


def _report(
    problem: DockingProblem,
    plan: TrajectoryResult,
    scenario: Scenario,
    params: SimVehicleParams,
    settings: SitlSettings,
    h: dict[str, Array],
    arrival: Arrival | None,
    message: str,
    method: str,
    seed: int,
    uncertainty: float,
    solve_time: float,
) -> SitlResult:
    t, states = h["t"], h["state"]
    uf = float(plan.x[-1, 4])
    target = problem.final_state(None if problem.arrival_surge_m_s is not None else uf)
    if arrival is not None:
        horizon = arrival.index
    else:
        horizon = len(t) - 1
        message = message or (
            f"no arrival: the vehicle did not reach the mouth plane within "
            f"{settings.arrival_radius_m:g} m of the station by "
            f"t = {t[-1]:.1f} s"
        )
    errors_tf = None
    if t[-1] >= plan.tf:
        at_tf = np.array([np.interp(plan.tf, t, states[:, j]) for j in range(12)])
        errors_tf = StateErrors.between(reduced_state(at_tf), target)

    verdict = judge_docking(
        t,
        states,
        arrival,
        target,
        station=scenario.station,
        dock=problem.dock_position,
        arrival_heading_rad=problem.arrival_heading_rad,
        nose_x_m=params.nose_x_m,
        no_fly_zones=problem.no_fly_zones,
        reason=message,
    )
    tracking = _tracking(plan, t[: horizon + 1], states[: horizon + 1, :3])

    cmd = h["command"][:horizon]
    duration = horizon * (t[1] - t[0]) if horizon > 0 else math.nan
    energy = (
        problem.energy_index(duration, float(np.sum(cmd**2)) * (t[1] - t[0]))
        if horizon > 0
        else math.nan
    )
    tp, _, up = dense_samples(plan, 2001)
    energy_plan = problem.energy_index(plan.tf, float(simpson(np.sum(up**2, axis=1), x=tp)))
    return SitlResult(
        scenario=scenario.name,
        method=method,
        plan=plan,
        verdict=verdict,
        errors_at_tf=errors_tf,
        tracking=tracking,
        energy_J_actual=energy,
        energy_J_planned=energy_plan,
        sim_time_s=float(t[-1]),
        plan_solve_time_s=solve_time,
        loop_wall_time_s=math.nan,
        wall_time_s=math.nan,
        seed=seed,
        uncertainty=uncertainty,
        histories=h,
    )
