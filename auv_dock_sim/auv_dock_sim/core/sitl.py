"""Software-in-the-loop docking (thesis 3.4, Fig. 3.3; 4.6.2, 5.2.1): plan with any generator, fly
the plan in closed loop on the 6-DoF model, and judge the arrival.

Loop, at the control rate (default 20 Hz): navigation estimate = true state + noise
(:mod:`.environment`) -> traveling waypoint + sliding-mode controller
(:class:`auv_dock_guidance.core.control.DockingController`) -> thruster allocation and saturation
(:mod:`.thrusters`) -> 6-DoF model with thruster lag over one control interval (RK4, :mod:`.vehicle`).

Arrival: the moment the vehicle's origin (the CG, the point the planner steers to the station) crosses
the funnel's mouth plane (through the station, normal to its axis) within ``arrival_radius_m`` of the
station; the state there, interpolated between control steps, is judged by the docking-enabling
conditions (3-52) with the station's tolerances. The geometric capture check (docs/design.md §5) looks at
the nose where it crosses the mouth plane: inside the mouth radius R_d, with an approach angle (the
larger of the body axis's and the nose's course's angle to the funnel axis) inside alpha_d / 2.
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

from auv_dock_guidance.core.config import (DISTANCE_M, DURATION_S, FREQUENCY_HZ, Scenario,
                                           StationParams, default_config_dir, load_settings)
from auv_dock_guidance.core.control import ControllerSettings, DockingController
from auv_dock_guidance.core.evaluation import StateErrors, dense_samples
from auv_dock_guidance.core.generators import Generator, make_generator
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.result import TrajectoryResult

from .environment import ConstantCurrent, CurrentField, NavigationNoise, navigation_noise, \
    perturb_hydrodynamics
from .sim_params import SimVehicleParams, load_sim_vehicle
from .vehicle import PLANT_STATES, SimulatedVehicle, initial_plant_state, nose_position

__all__ = ["ArrivalDetector", "Capture", "SitlResult", "SitlSettings", "Tracking", "capture_check",
           "enabling_conditions", "run_sitl", "simulate_plan"]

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
    navigation_noise: NavigationNoise = field(default_factory=lambda: NavigationNoise(  # sitl.yaml's
        position_m=0.02, depth_m=0.01, heading_deg=0.2, surge_m_s=0.002, heave_m_s=0.002,
        yaw_rate_deg_s=0.05, correlation_time_s=2.0))

    @classmethod
    def load(cls, config_dir: Path | None = None) -> SitlSettings:
        """Read ``<config_dir>/sim/sitl.yaml`` (ConfigError naming file and key if invalid)."""
        root = config_dir if config_dir is not None else default_config_dir()
        return load_settings(cls, Path(root) / "sim" / "sitl.yaml", "sitl")


@dataclass(frozen=True)
class Capture:
    """Geometric capture check at the nose's crossing of the mouth plane (docs/design.md §5).

    ``radial_m``: distance of the nose from the funnel axis there; ``axis_deg`` / ``course_deg``:
    angle of the body x axis / of the nose's velocity over ground to the funnel axis;
    ``approach_deg`` the larger; ``inside_mouth``: radial_m <= R_d; ``aligned``:
    approach_deg <= alpha_d / 2. NaN / False when the nose never crossed.
    """

    crossed: bool
    radial_m: float
    axis_deg: float
    course_deg: float
    approach_deg: float
    inside_mouth: bool
    aligned: bool

    @property
    def captured(self) -> bool:
        return self.crossed and self.inside_mouth and self.aligned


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

    ``success``: the plan succeeded and the vehicle reached the mouth plane; ``docked``: in
    addition (3-52) holds at arrival, the nose was captured and no no-fly zone was entered (the
    CG's path against the spheres, as the planner treats it). ``errors`` are at the arrival,
    ``errors_at_tf`` at the plan's arrival time (where the thesis stops its SITL runs), both
    against X(tf) of the problem (the planned u_f when it is free). ``energy_J_actual``: (4-9) of
    the controller's commands up to the arrival, normalised by that duration, next to the plan's
    ``energy_J_planned``. ``wall_time_s`` = plan solve + closed loop + this report (the NLP build
    is not counted); ``real_time_factor`` = ``sim_time_s`` / ``wall_time_s``.
    ``histories`` keys: ``t`` (K,), ``state`` (K, 17) true plant state [eta, nu_r, 5 thrusts],
    ``estimate`` (K, 7), ``command`` (K, 3) the controller's [Tu, Tw, Tr], ``thruster_command``
    (K, 5) after allocation and saturation, ``waypoint`` (K, 3), ``reference`` (K, 7),
    ``cross_track`` (K,) the controller's own (estimated) cross-track distance.
    """

    scenario: str
    method: str
    plan: TrajectoryResult
    success: bool
    docked: bool
    message: str
    arrived: bool
    arrival_time_s: float
    errors: StateErrors | None
    errors_at_tf: StateErrors | None
    tolerances: dict[str, float]
    within: dict[str, bool]
    capture: Capture
    tracking: Tracking | None
    nfz_min_clearance_m: float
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
            "plan": {"success": self.plan.success, "status": self.plan.status,
                     "tf_s": self.plan.tf, "solve_time_s": self.plan_solve_time_s},
            "arrived": self.arrived,
            "arrival_time_s": num(self.arrival_time_s),
            "errors": self.errors.as_dict() if self.errors else None,
            "errors_at_tf": self.errors_at_tf.as_dict() if self.errors_at_tf else None,
            "tolerances": dict(self.tolerances),
            "within_tolerances": dict(self.within),
            "capture": {"crossed": c.crossed, "inside_mouth": c.inside_mouth,
                        "aligned": c.aligned, "radial_m": num(c.radial_m),
                        "approach_deg": num(c.approach_deg), "axis_deg": num(c.axis_deg),
                        "course_deg": num(c.course_deg)},
            "tracking": ({"max_cross_track_m": tr.max_cross_track_m, "rms_m": tr.rms_m,
                          "max_time_sync_m": tr.max_time_sync_m} if tr else None),
            "nfz": {"min_clearance_m": num(self.nfz_min_clearance_m),
                    "entered": self.nfz_min_clearance_m < 0.0},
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


class ArrivalDetector:
    """Arrival at the funnel (module docstring): the vehicle's origin on or past the mouth plane
    (through ``dock`` (3,), normal to the horizontal funnel axis of ``arrival_heading_rad``) within
    ``radius_m`` of the station."""

    __slots__ = ("dock", "axis", "_dx", "_dy", "_dz", "_ax", "_ay", "_r2")

    def __init__(self, dock: Array, arrival_heading_rad: float, radius_m: float) -> None:
        self.dock = np.asarray(dock, dtype=float).copy()
        self._ax, self._ay = math.cos(arrival_heading_rad), math.sin(arrival_heading_rad)
        self.axis = np.array([self._ax, self._ay, 0.0])
        self._dx, self._dy, self._dz = (float(a) for a in self.dock)
        self._r2 = radius_m * radius_m

    def signed_distance(self, x: Array) -> float:
        """Distance of the origin past the mouth plane along the axis (m, > 0 inside)."""
        return (x[0] - self._dx) * self._ax + (x[1] - self._dy) * self._ay

    def reached(self, x: Array) -> bool:
        """True when the state ``x`` (position first) is on/past the plane inside the radius."""
        ex, ey = x[0] - self._dx, x[1] - self._dy
        return (ex * self._ax + ey * self._ay >= 0.0
                and ex * ex + ey * ey + (x[2] - self._dz) ** 2 <= self._r2)


def enabling_conditions(errors: StateErrors, station: StationParams) -> dict[str, bool]:
    """Each docking-enabling condition (3-52) of the arrival ``errors`` against the station's
    tolerances (keys as :attr:`SitlResult.within`)."""
    return {"position_m": errors.position_m <= station.position_tolerance_m,
            "heading_deg": errors.heading_rad <= station.heading_tolerance_rad,
            "surge_m_s": errors.surge_m_s <= station.surge_tolerance_m_s,
            "heave_m_s": errors.heave_m_s <= station.heave_tolerance_m_s,
            "yaw_rate_deg_s": errors.yaw_rate_rad_s <= station.yaw_rate_tolerance_rad_s}


# --------------------------------------------------------------------------------------------------
# Runner
# --------------------------------------------------------------------------------------------------


def run_sitl(scenario: Scenario, method: str = "idvd", *, config_dir: Path | None = None,
             settings: SitlSettings | None = None, seed: int | None = None,
             uncertainty: float | None = None, generator: Generator | None = None,
             controller_settings: ControllerSettings | None = None,
             sim_vehicle: SimVehicleParams | None = None) -> SitlResult:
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
        source = scenario.vehicle.source if scenario.vehicle.source is not None \
            else scenario.vehicle.name
        sim_vehicle = load_sim_vehicle(source, config_dir)
    return simulate_plan(problem, plan, sim_vehicle, scenario=scenario, config_dir=config_dir,
                         settings=settings, seed=seed, uncertainty=uncertainty,
                         controller_settings=controller_settings, plan_solve_time_s=solve_time,
                         method=method)


def simulate_plan(problem: DockingProblem, plan: TrajectoryResult, sim_vehicle: SimVehicleParams,
                  *, scenario: Scenario, config_dir: Path | None = None,
                  settings: SitlSettings | None = None, seed: int | None = None,
                  uncertainty: float | None = None,
                  controller_settings: ControllerSettings | None = None,
                  current_field: CurrentField | None = None, plan_solve_time_s: float = 0.0,
                  method: str | None = None) -> SitlResult:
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
    station = scenario.station
    tolerances = {"position_m": station.position_tolerance_m,
                  "heading_deg": math.degrees(station.heading_tolerance_rad),
                  "surge_m_s": station.surge_tolerance_m_s,
                  "heave_m_s": station.heave_tolerance_m_s,
                  "yaw_rate_deg_s": math.degrees(station.yaw_rate_tolerance_rad_s),
                  "mouth_radius_m": station.mouth_radius_m,
                  "approach_deg": math.degrees(0.5 * station.entrance_angle_rad)}
    no_capture = Capture(False, math.nan, math.nan, math.nan, math.nan, False, False)
    if not plan.success:
        return SitlResult(
            scenario=scenario.name, method=method, plan=plan, success=False, docked=False,
            message=f"planner failed: {plan.message}", arrived=False, arrival_time_s=math.nan,
            errors=None, errors_at_tf=None, tolerances=tolerances, within={}, capture=no_capture,
            tracking=None, nfz_min_clearance_m=math.nan, energy_J_actual=math.nan,
            energy_J_planned=math.nan, sim_time_s=0.0, plan_solve_time_s=plan_solve_time_s,
            loop_wall_time_s=0.0, wall_time_s=plan_solve_time_s, seed=seed,
            uncertainty=uncertainty)

    loop_start = time.perf_counter()
    rng = np.random.default_rng(seed)
    params = perturb_hydrodynamics(sim_vehicle, uncertainty, rng) if uncertainty > 0.0 \
        else sim_vehicle
    vehicle = SimulatedVehicle(params)
    layout = vehicle.layout
    field_ = current_field if current_field is not None else ConstantCurrent(
        problem.current.north, problem.current.east)
    steady = tuple(float(a) for a in field_(problem.start[:3], 0.0)) \
        if isinstance(field_, ConstantCurrent) else None
    cs = controller_settings if controller_settings is not None \
        else ControllerSettings.load(config_dir)
    if settings.controller_knows_thruster_lag:   # the nominal lag, not the perturbed one
        cs = dataclasses.replace(cs, actuator_lag_s=sim_vehicle.thruster_time_constant_s)
    controller = DockingController(cs, problem.vehicle, params.generalised_thrust_limits,
                                   problem.current)
    controller.set_reference_from_result(plan, t0=0.0)

    dt = 1.0 / settings.control_rate_hz
    tf = plan.tf
    steps = int(math.ceil((tf + settings.arrival_margin_s) / dt))
    noise = navigation_noise(settings.navigation_noise, steps, dt, rng)

    arrival = ArrivalDetector(problem.dock_position, problem.arrival_heading_rad,
                              settings.arrival_radius_m)

    states = np.empty((steps + 1, PLANT_STATES))
    estimates = np.empty((steps, 7))
    commands = np.empty((steps, 3))
    thruster_cmds = np.empty((steps, 5))
    waypoints = np.empty((steps, 3))
    references = np.empty((steps, 7))
    cross = np.empty(steps)

    x = initial_plant_state(problem.start, layout.command(plan.u[0]))
    states[0] = x
    arrival_k = -1
    message = ""
    k_end = steps
    for k in range(steps):
        t = k * dt
        est = np.array((x[0], x[1], x[2], x[5], x[6], x[8], x[11])) + noise[k]
        cmd = controller.command(t, est)
        thrusts = layout.command(cmd.thrust, x[4], x[10])
        if steady is None:
            c = field_(np.array(x[:3]), t)
            x = vehicle.step(t, x, thrusts, (float(c[0]), float(c[1]), float(c[2])), dt,
                             settings.substeps)
        else:
            x = vehicle.step(t, x, thrusts, steady, dt, settings.substeps)
        estimates[k] = est
        commands[k] = cmd.thrust
        thruster_cmds[k] = thrusts
        waypoints[k] = cmd.waypoint
        references[k] = cmd.reference_state
        cross[k] = cmd.cross_track_m
        states[k + 1] = x
        if not (math.isfinite(sum(x)) and abs(x[4]) < 1.4):    # NaN/inf, or pitch past 80 deg
            message = f"the vehicle diverged at t = {t + dt:.2f} s"
            k_end = k + 1
            break
        if arrival_k < 0 and arrival.reached(x):
            arrival_k = k + 1
        if arrival_k > 0 and t + dt >= tf:
            k_end = k + 1
            break
    t_hist = np.arange(k_end + 1) * dt
    states = states[:k_end + 1]
    histories = {"t": t_hist, "state": states, "estimate": estimates[:k_end],
                 "command": commands[:k_end], "thruster_command": thruster_cmds[:k_end],
                 "waypoint": waypoints[:k_end], "reference": references[:k_end],
                 "cross_track": cross[:k_end]}
    result = _report(problem, plan, scenario, params, settings, tolerances, histories, arrival_k,
                     message, method, seed, uncertainty, plan_solve_time_s)
    loop_time = time.perf_counter() - loop_start   # closed loop and its report
    return dataclasses.replace(result, loop_wall_time_s=loop_time,
                               wall_time_s=plan_solve_time_s + loop_time)


# --------------------------------------------------------------------------------------------------
# Report
# --------------------------------------------------------------------------------------------------


def _axis_signed(points: Array, dock: Array, axis: Array) -> Array:
    return (points - dock) @ axis


def _interpolate(t: Array, values: Array, k: int, s: Array) -> tuple[float, Array]:
    """Time and values where the signed distance s (zero-crossing between k-1 and k) is zero."""
    frac = float(-s[k - 1] / (s[k] - s[k - 1])) if s[k] != s[k - 1] else 1.0
    return (float(t[k - 1] + frac * (t[k] - t[k - 1])),
            values[k - 1] + frac * (values[k] - values[k - 1]))


def _reduced(state12: Array) -> Array:
    return state12[..., [0, 1, 2, 5, 6, 8, 11]]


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
        s = np.clip(np.einsum("ij,ij->i", positions - a, ab)
                    / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(positions - (a + s[:, None] * ab), axis=1))
    sync_mask = t <= plan.tf
    planned_now = np.column_stack([np.interp(t[sync_mask], tp, path[:, j]) for j in range(3)])
    sync = np.linalg.norm(positions[sync_mask] - planned_now, axis=1)
    return Tracking(max_cross_track_m=float(best.max()),
                    rms_m=float(np.sqrt(np.mean(best ** 2))),
                    max_time_sync_m=float(sync.max()) if sync.size else math.nan)


def capture_check(states: Array, t: Array, dock: Array, axis: Array, nose_x: float,
                  mouth_radius: float, half_angle: float) -> Capture:
    """Geometric capture (docs/design.md §5) from a state history: the first crossing of the mouth plane
    (through ``dock``, normal to the unit funnel ``axis``) by the nose, ``nose_x`` ahead of the
    origin, within 5 mouth radii of the axis; judged against ``mouth_radius`` (R_d) and
    ``half_angle`` (alpha_d / 2, rad).

    Parameters
    ----------
    states : (K, >=12) 6-DoF states; t : (K,) times (s); dock : (3,) station position (m).
    """
    noses = np.array([nose_position(s, nose_x) for s in states])
    s = _axis_signed(noses, dock, axis)
    hits = np.nonzero((s[1:] >= 0.0) & (s[:-1] < 0.0))[0]
    for k0 in hits:
        k = int(k0) + 1
        _, nose = _interpolate(t, noses, k, s)
        offset = nose - dock
        radial = float(np.linalg.norm(offset - (offset @ axis) * axis))
        if radial > 5.0 * mouth_radius:
            continue
        _, st = _interpolate(t, states, k, s)
        theta, psi = st[4], st[5]
        body = np.array([math.cos(theta) * math.cos(psi), math.cos(theta) * math.sin(psi),
                         -math.sin(theta)])
        course = noses[k] - noses[k - 1]
        angle = (lambda v: math.degrees(math.acos(max(-1.0, min(1.0, float(v @ axis)
                                                                / np.linalg.norm(v))))))
        axis_deg, course_deg = angle(body), angle(course)
        approach = max(axis_deg, course_deg)
        return Capture(True, radial, axis_deg, course_deg, approach, radial <= mouth_radius,
                       approach <= math.degrees(half_angle))
    return Capture(False, math.nan, math.nan, math.nan, math.nan, False, False)


def _report(problem: DockingProblem, plan: TrajectoryResult, scenario: Scenario,
            params: SimVehicleParams, settings: SitlSettings, tolerances: dict[str, float],
            h: dict[str, Array], arrival_k: int, message: str, method: str, seed: int,
            uncertainty: float, solve_time: float) -> SitlResult:
    t, states = h["t"], h["state"]
    dock = problem.dock_position
    axis = np.array([math.cos(problem.arrival_heading_rad),
                     math.sin(problem.arrival_heading_rad), 0.0])
    uf = float(plan.x[-1, 4])
    target = problem.final_state(None if problem.arrival_surge_m_s is not None else uf)
    station = scenario.station

    arrived = arrival_k > 0
    if arrived:
        s = _axis_signed(states[:, :3], dock, axis)
        t_arr, st = _interpolate(t, states, arrival_k, s)
        errors: StateErrors | None = StateErrors.between(_reduced(st[:12]), target)
        horizon = arrival_k
    else:
        t_arr, errors, horizon = math.nan, None, len(t) - 1
        message = message or (f"no arrival: the vehicle did not reach the mouth plane within "
                              f"{settings.arrival_radius_m:g} m of the station by "
                              f"t = {t[-1]:.1f} s")
    errors_tf = None
    if t[-1] >= plan.tf:
        at_tf = np.array([np.interp(plan.tf, t, states[:, j]) for j in range(12)])
        errors_tf = StateErrors.between(_reduced(at_tf), target)

    within = enabling_conditions(errors, station) if errors is not None else {}
    capture = capture_check(states[:, :12], t, dock, axis, params.nose_x_m, station.mouth_radius_m,
                       0.5 * station.entrance_angle_rad)
    tracking = _tracking(plan, t[:horizon + 1], states[:horizon + 1, :3])

    clearance = math.inf
    for zone in problem.no_fly_zones:
        d = np.linalg.norm(states[:, :3] - zone.center, axis=1) - zone.radius_m
        clearance = min(clearance, float(d.min()))

    cmd = h["command"][:horizon]
    duration = horizon * (t[1] - t[0]) if horizon > 0 else math.nan
    energy = (problem.energy_index(duration, float(np.sum(cmd ** 2)) * (t[1] - t[0]))
              if horizon > 0 else math.nan)
    tp, _, up = dense_samples(plan, 2001)
    energy_plan = problem.energy_index(plan.tf, float(simpson(np.sum(up ** 2, axis=1), x=tp)))

    docked = (arrived and all(within.values()) and capture.captured and clearance >= 0.0)
    if not message:
        failed = [k for k, ok in within.items() if not ok]
        if not capture.captured:
            failed.append("capture")
        if clearance < 0.0:
            failed.append("no-fly zone entered")
        message = "docked" if docked else "not docked: " + ", ".join(failed)
    sim_time = float(t[-1])
    return SitlResult(
        scenario=scenario.name, method=method, plan=plan, success=arrived, docked=docked,
        message=message, arrived=arrived, arrival_time_s=t_arr, errors=errors,
        errors_at_tf=errors_tf, tolerances=tolerances, within=within, capture=capture,
        tracking=tracking, nfz_min_clearance_m=clearance, energy_J_actual=energy,
        energy_J_planned=energy_plan, sim_time_s=sim_time, plan_solve_time_s=solve_time,
        loop_wall_time_s=math.nan, wall_time_s=math.nan, seed=seed,
        uncertainty=uncertainty, histories=h)
