"""Receding-horizon replanning policy of the online docking guidance (thesis 5.4, Fig. 5.29).

A replanning flag is raised by a new estimate of the docking station, by a configurable period and
by a deviation of the vehicle from the plan it flies. Which estimates raise it is configurable,
so that the replanning cadence need not follow the fix rate: the thesis's policy replans on every
new estimate (one per t_update); with fixes every second an estimate raises the flag only when it
has moved from the one the active plan aims at by more than ``dock_change_threshold_m`` and more
than ``dock_change_sigmas`` of its own uncertainty (the Mahalanobis distance with the estimate's
covariance), or when its largest standard deviation has shrunk to ``sigma_shrink_ratio`` of that
of the planned-for estimate (the plan's aim is then known much better). An estimate older than
``max_estimate_age_s`` is never planned on. ``min_replan_interval_s`` limits the rate. On a flag:
X0 <- the current navigation state, U0 <- the last thrust command (clipped into the planner's
bounds, which the start acceleration (5-5) must respect; the first plan, made before any plan was
flown, starts from the equilibrium thrust of the current velocities, as the thesis's missions do),
Xf <- the latest station estimate, the remaining time to the fixed arrival
time, and the previous solution as the warm start. The new plan is accepted only if the solver
succeeded and an independent check passes (bounds and no-fly zones on a dense grid, start and end
states against X0 and Xf); otherwise it is tried again with a later arrival (a choice beyond the
thesis, ``max_arrival_delay_s``), and if that fails too the vehicle keeps flying the previous plan.

Terminal homing (beyond the thesis). Close to the station a full re-solve has little time left to
use a better estimate and a poor one can only hurt, so inside ``terminal_range_m`` of the
estimated station, or less than ``min_time_to_go_s`` before the arrival, the guidance is in its
*terminal* phase (:data:`TERMINAL`; :data:`HOMING` before): estimates no longer trigger solves;
each one that raises the flag *re-anchors* the final leg of the active plan instead, as field
systems do on their last fixes: the rest of the plan, from now on, is shifted towards the new
aim point (the estimate less the standoff, on the station axis) by a weight that grows smoothly
from 0 now to 1 at the arrival, so the reference stays continuous where the vehicle is and ends
on the new aim. An estimate is held (no re-anchor) while the leg left is too short to take its
shift at ``max_reanchor_rate_m_s``: the thesis's 40 s schedule has a fix 0.5 s before the end,
whose 0.2 m shift left the vehicle arriving with a heave rate out of (3-52). A shift larger than
``max_reanchor_m`` is refused (the plan is kept): a jump
that large is not what a converged estimate does in its last metres.

A moving station (docs/design.md §17). Its estimates come with a velocity; every plan is the
intercept of the station as the latest estimate predicts it (from where it is at the plan's
start, at its velocity), estimates are compared where they put the station at the active plan's
arrival, and a re-anchor moves the final leg onto where the latest one puts it at the plan's end.

Times are mission times in seconds (the ROS node passes ROS time); a plan starts at its ``t0``.

Restart. Plan ids number the attempts (accepted or not) from 1, and the controller ignores a
trajectory whose id equals the one it flies, so a planner process that restarts mid-mission must
not count from 1 again, nor restart the mission clock (the arrival time). :meth:`Replanner.resume`
takes both from the plan the controller is flying (the only planning state that survives on the
graph) and, given its sampled states and controls, rebuilds it as the active plan: the deviation
trigger watches it, the next start thrust is the last command, and the next plan continues from
it. The generator's warm start (IDVD's decision vector and multipliers) is not in a sampled
trajectory, so the first re-plan after a restart is a cold solve.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline, PchipInterpolator

from .config import (
    ANGLE_DEG,
    DISTANCE_M,
    DURATION_S,
    SPEED_M_S,
    default_config_dir,
    load_settings,
)
from .evaluation import quick_check
from .generators import Generator, MethodName
from .model import equilibrium_thrust
from .problem import DockingProblem
from .result import Sampler, TrajectoryResult

Array = NDArray[np.float64]

__all__ = [
    "HOMING",
    "TERMINAL",
    "TRIGGER_PERIOD_S",
    "Plan",
    "PlanOutcome",
    "Replanner",
    "ReplannerSettings",
    "node_sampler",
    "replanner_for",
]

#: Period (s of mission time) at which the planner also checks its triggers between estimates
#: (the ``idvd_planner`` node's timer; the online loop without ROS checks at the same times).
TRIGGER_PERIOD_S = 0.5

#: Phases of the guidance (module docstring).
HOMING = "homing"
TERMINAL = "terminal"

#: Largest difference (s) between a resumed plan's own arrival, t0 + tf, and the arrival time
#: given with it (messages carry nanoseconds).
RESUME_ARRIVAL_TOLERANCE_S = 1.0e-3


@dataclass(frozen=True)
class ReplannerSettings:
    """Planner node settings (``config/nodes/idvd_planner.yaml``, ``idvd_planner.ros__parameters``).

    ``replan_period_s`` / ``deviation_threshold_m`` = 0 switch those triggers off.
    ``dock_change_threshold_m``, ``dock_change_sigmas``, ``sigma_shrink_ratio``,
    ``max_estimate_age_s``: which estimates raise the flag (module docstring); 0 = no condition
    (every new estimate, of any age, as the thesis).
    ``arrival_standoff_m``: plans end this far short of the estimated station on its axis, so an
    estimate beyond the true station still has the vehicle aligned when it meets the mouth; the
    controller flies the rest along the axis at the arrival state (its final-leg extension).
    ``arrival_delay_step_s`` / ``max_arrival_delay_s``: a rejected plan to a fixed arrival time is
    tried again with the arrival this much later, step by step up to the maximum in all (0: off).
    An estimate that moves the station further away can leave the arrival time out of reach of the
    thrust bounds; keeping the old plan would then dock at the old, wrong estimate.
    ``check_points``: uniform times of the acceptance check over the plan.
    ``terminal_range_m`` (0: by time to go only), ``max_reanchor_m``,
    ``max_reanchor_rate_m_s``: terminal homing (module
    docstring). ``nfz_clearance_m``: plans keep this much more than each no-fly radius (room
    for the vehicle's tracking error; the zones themselves are what the verdict judges).
    """

    scenario: str = "s5_thesis"
    method: MethodName = "idvd"
    arrival_standoff_m: float = field(default=2.0, metadata=DISTANCE_M())
    replan_on_estimate: bool = True
    dock_change_threshold_m: float = field(default=0.0, metadata=DISTANCE_M())
    dock_change_sigmas: float = field(default=0.0, metadata={"min": 0.0, "max": 100.0})
    sigma_shrink_ratio: float = field(default=0.0, metadata={"min": 0.0, "lt": 1.0})
    max_estimate_age_s: float = field(default=0.0, metadata=DURATION_S())
    replan_period_s: float = field(default=0.0, metadata=DURATION_S())
    deviation_threshold_m: float = field(default=3.0, metadata=DISTANCE_M())
    min_replan_interval_s: float = field(default=2.0, metadata=DURATION_S())
    min_time_to_go_s: float = field(default=15.0, metadata=DURATION_S())
    reference_step_s: float = field(default=0.5, metadata=DURATION_S("positive", max=10.0))
    position_tolerance_m: float = field(default=0.05, metadata=DISTANCE_M("positive"))
    heading_tolerance_deg: float = field(default=0.5, metadata=ANGLE_DEG("positive"))
    bound_tolerance: float = field(default=1.0e-3, metadata={"min": 0.0, "max": 1.0})
    check_points: int = field(default=1001, metadata={"min": 101, "max": 100_000})
    arrival_delay_step_s: float = field(default=5.0, metadata=DURATION_S())
    max_arrival_delay_s: float = field(default=20.0, metadata=DURATION_S())
    terminal_range_m: float = field(default=0.0, metadata=DISTANCE_M())
    nfz_clearance_m: float = field(default=0.0, metadata=DISTANCE_M(max=10.0))
    max_reanchor_m: float = field(default=5.0, metadata=DISTANCE_M("positive"))
    max_reanchor_rate_m_s: float = field(default=0.1, metadata=SPEED_M_S("positive"))

    @classmethod
    def load(cls, config_dir: Path | None = None) -> ReplannerSettings:
        directory = Path(config_dir) if config_dir is not None else default_config_dir()
        return load_settings(
            cls, directory / "nodes" / "idvd_planner.yaml", "idvd_planner.ros__parameters"
        )


@dataclass(frozen=True)
class Plan:
    """An accepted plan: ``result`` starts at mission time ``t0`` and solves ``problem``."""

    plan_id: int
    t0: float
    problem: DockingProblem
    result: TrajectoryResult
    #: reference samples by step (:meth:`reference`), made once: the node publishes them, the
    #: deviation trigger interpolates them every check
    _references: dict[float, tuple[Array, Array, Array]] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    @property
    def sampler(self) -> Sampler:
        """The result's sampler: every plan has one (the generators give their own, resumed and
        re-anchored plans a :func:`node_sampler`)."""
        sample = self.result.sample
        if sample is None:
            raise RuntimeError(f"plan {self.plan_id}'s trajectory has no sampler")
        return sample

    def reference(self, step_s: float) -> tuple[Array, Array, Array]:
        """The plan as the controller receives it: times (K,) from ``t0`` every ``step_s`` and
        at tf, states (K, 7) and thrusts (K, 3) there (the ReferenceTrajectory's samples).
        Sampled once per step and shared: the arrays are read-only."""
        cached = self._references.get(step_s)
        if cached is None:
            t = np.append(np.arange(0.0, self.result.tf, step_s), self.result.tf)
            x, u = self.sampler(t)
            cached = (t, np.array(x, dtype=float), np.array(u, dtype=float))
            for a in cached:
                a.setflags(write=False)
            self._references[step_s] = cached
        return cached

    def reference_position(self, t: float, step_s: float) -> Array:
        """Planned position (3,) at mission time t, linear between the reference samples of
        :meth:`reference` (held at the ends). Between samples ``step_s`` apart it differs from
        :meth:`sample` by at most step_s^2 / 8 times the path's acceleration (0.5 s and 0.15 m/s^2:
        5 mm, against a deviation threshold of metres); it costs microseconds where an analytic
        sample costs half a millisecond."""
        tr, x, _ = self.reference(step_s)
        tau = t - self.t0
        return np.array([np.interp(tau, tr, x[:, i]) for i in range(3)])

    def sample(self, t: float) -> tuple[Array, Array]:
        """Planned state (7,) and thrust (3,) at mission time t (held at the ends)."""
        tau = float(np.clip(t - self.t0, 0.0, self.result.tf))
        x, u = self.sampler(np.array([tau]))
        return x[0], u[0]


@dataclass(frozen=True)
class PlanOutcome:
    """One replanning attempt."""

    plan_id: int
    trigger: str
    accepted: bool
    reason: str
    result: TrajectoryResult
    t0: float
    solve_time_s: float  # the generator's solves (all arrival times tried)
    latency_s: float  # trigger handled -> decision (solve + acceptance check)
    phase: str = HOMING  # HOMING: a solve; TERMINAL: a re-anchored final leg


class Replanner:
    """The Fig. 5.29 loop as a policy object: ``update_dock`` / ``due`` decide when, ``replan``
    does it. ``base`` holds everything that does not change online (vehicle, current, bounds,
    zones, objective); ``arrival_time_s`` is the mission time of arrival (None: free)."""

    def __init__(
        self,
        base: DockingProblem,
        generator: Generator,
        settings: ReplannerSettings,
        arrival_time_s: float | None,
    ) -> None:
        if settings.nfz_clearance_m > 0.0:  # plan around the zones with room for tracking
            base = dataclasses.replace(
                base,
                no_fly_zones=tuple(
                    dataclasses.replace(z, radius_m=z.radius_m + settings.nfz_clearance_m)
                    for z in base.no_fly_zones
                ),
            )
        self.base = base
        self.generator = generator
        self.settings = settings
        self.arrival_time_s = arrival_time_s
        self.active: Plan | None = None
        self.dock_position: Array | None = None
        self.dock_covariance: Array | None = None
        self.dock_stamp_s: float | None = None
        #: a moving station's estimated velocity (3,) (docs/design.md §17)
        self.dock_velocity: Array | None = None
        self.dock_heading_rad: float = base.arrival_heading_rad
        #: the estimate the active plan aims at: position, largest sigma, stamp, velocity
        self._aimed: tuple[Array, float, float | None, Array | None] | None = None
        self.outcomes: list[PlanOutcome] = []
        self._flag: str | None = None
        self._last_attempt_t = -math.inf
        self._next_id = 1

    # -- triggers ------------------------------------------------------------------------------
    def update_dock(
        self,
        position: Array,
        arrival_heading_rad: float | None = None,
        *,
        covariance: Array | None = None,
        stamp_s: float | None = None,
        velocity: Array | None = None,
        velocity_covariance: Array | None = None,
    ) -> bool:
        """A new station estimate (with its covariance (3, 3) and time, when known; for a moving
        station its velocity (3,) and its covariance, the position being the one at
        ``stamp_s``); raises the flag if it differs enough from the estimate the active plan
        aims at (module docstring) or is the first. Returns whether it does."""
        position = np.asarray(position, dtype=float)
        if not np.all(np.isfinite(position)):
            raise ValueError(f"station estimate is not finite: {position}")
        covariance = _checked_covariance(covariance, "station covariance")
        if velocity is not None:
            if not self.base.moving_dock:
                raise ValueError("a station velocity for a mission planned with one at rest")
            if stamp_s is None:
                raise ValueError("a station velocity needs the estimate's stamp")
            velocity = np.asarray(velocity, dtype=float).reshape(3)
            if not np.all(np.isfinite(velocity)):
                raise ValueError(f"station velocity is not finite: {velocity}")
        velocity_covariance = _checked_covariance(velocity_covariance, "velocity covariance")
        stamp = None if stamp_s is None else float(stamp_s)
        why = self._estimate_change(position, covariance, stamp, velocity, velocity_covariance)
        self.dock_position = position.copy()
        self.dock_covariance = None if covariance is None else covariance.copy()
        self.dock_stamp_s = stamp
        self.dock_velocity = None if velocity is None else velocity.copy()
        if arrival_heading_rad is not None:
            self.dock_heading_rad = float(arrival_heading_rad)
        if why is not None and (self.active is None or self.settings.replan_on_estimate):
            self._flag = why
        return why is not None

    def _estimate_change(
        self,
        position: Array,
        covariance: Array | None,
        stamp_s: float | None = None,
        velocity: Array | None = None,
        velocity_covariance: Array | None = None,
    ) -> str | None:
        """Why the estimate ``position`` should be planned for (None: it need not). A moving
        station's estimates are compared where they put the station at the active plan's
        arrival, with the position covariance grown by the velocity's over the time to it."""
        s = self.settings
        reference: Array | None = self.dock_position
        spread = covariance  # of the offset compared (a moving station's: at the arrival)
        if self._aimed is not None and self.active is not None:
            reference = self._aimed[0]
            if velocity is not None and stamp_s is not None:
                arrival = self.active.t0 + self.active.result.tf
                position = position + velocity * (arrival - stamp_s)
                reference = _predicted(self._aimed[0], self._aimed[3], self._aimed[2], arrival)
                if covariance is not None and velocity_covariance is not None:
                    spread = covariance + (arrival - stamp_s) ** 2 * velocity_covariance
        if reference is None:
            return "new station estimate"
        offset = position - reference
        if covariance is not None and s.sigma_shrink_ratio > 0.0 and self._aimed is not None:
            sigma = _largest_sigma(covariance)
            if sigma <= s.sigma_shrink_ratio * self._aimed[1]:
                return (
                    f"station sigma {sigma:.2f} m <= {s.sigma_shrink_ratio:g} x "
                    f"{self._aimed[1]:.2f} m of the plan's estimate"
                )
        distance = float(np.linalg.norm(offset))
        if distance <= s.dock_change_threshold_m:
            return None
        if s.dock_change_sigmas > 0.0 and spread is not None:
            sigmas = math.sqrt(float(offset @ np.linalg.pinv(spread) @ offset))
            if sigmas <= s.dock_change_sigmas:
                return None
            return f"station estimate moved {distance:.2f} m ({sigmas:.1f} sigma)"
        return "new station estimate"

    def due(self, t: float, state: Array) -> str | None:
        """Why a replan should run now (None: it should not)."""
        if self.dock_position is None:
            return None
        s = self.settings
        if (
            s.max_estimate_age_s > 0.0
            and self.dock_stamp_s is not None
            and t - self.dock_stamp_s > s.max_estimate_age_s
        ):
            return None  # never plan on a stale estimate
        if self._flag is not None and self.active is None:
            return self._flag
        if t - self._last_attempt_t < self.settings.min_replan_interval_s:
            return None  # also paces retries while no plan has been accepted yet
        if self.active is None:
            return "no plan yet"
        if self.phase(t, state) == TERMINAL:
            # re-anchor on a new estimate, nothing else, while the leg left can take the shift
            return self._flag if self._flag is not None and self._reanchor_in_reach(t) else None
        if self._flag is not None:
            return self._flag
        if s.replan_period_s > 0.0 and t - self.active.t0 >= s.replan_period_s:
            return "replan period"
        if s.deviation_threshold_m > 0.0:
            planned = self.active.reference_position(t, s.reference_step_s)
            deviation = float(np.linalg.norm(np.asarray(state)[:3] - planned))
            if deviation > s.deviation_threshold_m:
                return f"deviation {deviation:.2f} m from the plan"
        return None

    def phase(self, t: float, state: Array) -> str:
        """:data:`TERMINAL` inside ``terminal_range_m`` of the estimated station or less than
        ``min_time_to_go_s`` before the arrival, else :data:`HOMING` (module docstring)."""
        s = self.settings
        if self.arrival_time_s is not None and self.arrival_time_s - t < s.min_time_to_go_s:
            return TERMINAL
        if (
            s.terminal_range_m > 0.0
            and self.dock_position is not None
            and float(np.linalg.norm(np.asarray(state, dtype=float)[:3] - self.station_at(t)))
            < s.terminal_range_m
        ):
            return TERMINAL
        return HOMING

    def station_at(self, t: float | None) -> Array:
        """The estimated station at mission time ``t``: the latest estimate, moved on at its
        velocity for a moving station (``t`` None: the estimate itself)."""
        if self.dock_position is None:
            raise RuntimeError("no station estimate yet")
        return _predicted(self.dock_position, self.dock_velocity, self.dock_stamp_s, t)

    def aimed_station_at(self, t: float) -> Array | None:
        """Where the estimate the active plan aims at puts the station at mission time ``t``
        (for a station at rest: that estimate; None before the first plan)."""
        if self._aimed is None:
            return None
        return _predicted(self._aimed[0], self._aimed[3], self._aimed[2], t)

    def aim_point(self, t: float | None = None) -> Array:
        """Where plans end: the latest estimate less the standoff on the station axis (m); for
        a moving station where the estimate puts it at mission time ``t``."""
        axis = np.array([math.cos(self.dock_heading_rad), math.sin(self.dock_heading_rad), 0.0])
        return self.station_at(t) - self.settings.arrival_standoff_m * axis

    def _latest_estimate(self) -> tuple[Array, float, float | None, Array | None]:
        """The latest station estimate, its largest standard deviation (inf without a
        covariance), its stamp and velocity: what a plan accepted now aims at."""
        if self.dock_position is None:
            raise RuntimeError("no station estimate yet")
        sigma = math.inf if self.dock_covariance is None else _largest_sigma(self.dock_covariance)
        velocity = None if self.dock_velocity is None else self.dock_velocity.copy()
        return self.dock_position.copy(), sigma, self.dock_stamp_s, velocity

    # -- replanning ----------------------------------------------------------------------------
    def problem_at(
        self, t: float, state: Array, thrust: Array | None, delay_s: float = 0.0
    ) -> DockingProblem:
        """The docking problem from (t, X(t), U(t)) to the latest station estimate (U(t) None or
        no plan flown yet: the equilibrium thrust of X(t)), arriving ``delay_s`` after the
        arrival time."""
        if self.dock_position is None:
            raise RuntimeError("no station estimate yet")
        state = np.asarray(state, dtype=float)
        if thrust is None or self.active is None:
            thrust = equilibrium_thrust(state[4], state[5], state[6], self.base.vehicle)
        lim = self.base.thrust_limits
        u0 = np.clip(np.asarray(thrust, dtype=float), -lim, lim)
        tf = None if self.arrival_time_s is None else self.arrival_time_s + delay_s - t
        if tf is not None and tf <= 0.0:
            raise ValueError(f"the arrival time has passed ({tf:.2f} s to go)")
        return self._aiming(self.base.with_start(state, u0, arrival_time_s=tf), t)

    def _aiming(self, problem: DockingProblem, t: float) -> DockingProblem:
        """``problem`` (starting at mission time ``t``) ending at the latest aim point; for a
        moving station the intercept of the estimated one, from where it is at ``t`` (velocity
        0 until one is estimated)."""
        if not self.base.moving_dock:
            return problem.with_dock(self.aim_point(), self.dock_heading_rad)
        velocity = self.dock_velocity if self.dock_velocity is not None else np.zeros(3)
        return problem.with_dock(self.aim_point(t), self.dock_heading_rad, velocity)

    def replan(
        self, t: float, state: Array, thrust: Array | None, trigger: str = "requested"
    ) -> PlanOutcome:
        """Solve from the current state, warm-started by the active plan; accept or keep it. In
        the terminal phase, re-anchor the active plan's final leg instead (module docstring)."""
        start = time.perf_counter()
        if self.active is not None and self.phase(t, state) == TERMINAL:
            return self._reanchor(t, trigger, start)
        self._flag = None
        self._last_attempt_t = t
        warm = self.active.result if self.active is not None else None
        reasons, solve_time = [], 0.0
        for delay in self._delays():
            problem = self.problem_at(t, state, thrust, delay)
            result = self.generator.solve(problem, warm_start=warm)
            solve_time += result.solve_time_s
            accepted, why = self.accept(problem, result)
            reasons.append(why)
            if accepted:
                break
        if accepted and delay > 0.0:
            # _delays() gives a delay > 0 only to a fixed arrival time
            assert self.arrival_time_s is not None
            self.arrival_time_s += delay
            reason = (
                f"feasible with the arrival {delay:g} s later, at t = "
                f"{self.arrival_time_s:.1f} s (on time: {reasons[0]})"
            )
        elif delay > 0.0:
            reason = f"{reasons[0]}; {delay:g} s later: {reasons[-1]}"
        else:
            reason = reasons[0]
        plan_id = self._next_id
        self._next_id += 1
        if accepted:
            self.active = Plan(plan_id, t, problem, result)
            self._aimed = self._latest_estimate()
        elif self.active is not None:
            reason += f"; keeping plan {self.active.plan_id}"
        outcome = PlanOutcome(
            plan_id, trigger, accepted, reason, result, t, solve_time, time.perf_counter() - start
        )
        self.outcomes.append(outcome)
        return outcome

    def _reanchor_in_reach(self, t: float) -> bool:
        """The active plan's leg after ``t`` is long enough to move onto the latest aim point
        at most ``max_reanchor_rate_m_s`` (the smoothstep's peak rate is 1.5 shift / time)."""
        plan = self.active
        assert plan is not None
        left = plan.t0 + plan.result.tf - t
        if left <= self.settings.reference_step_s:
            return False
        shift = float(np.linalg.norm(self._reanchor_shift(plan)))
        return 1.5 * shift / left <= self.settings.max_reanchor_rate_m_s

    def _reanchor_shift(self, plan: Plan) -> Array:
        """From the end of ``plan`` to the latest aim point (3,) (m) (a moving station's where
        the estimate puts it at that end)."""
        arrival = plan.t0 + plan.result.tf
        end, _ = plan.sample(arrival)
        return self.aim_point(arrival) - end[:3]

    def _reanchor(self, t: float, trigger: str, start: float) -> PlanOutcome:
        """The active plan from ``t`` on, shifted onto the latest aim point (module docstring)."""
        self._flag = None
        self._last_attempt_t = t
        plan = self.active
        assert plan is not None
        result = plan.result
        tau0 = float(np.clip(t - plan.t0, 0.0, result.tf))
        plan_id = self._next_id
        self._next_id += 1
        left = result.tf - tau0
        shift = self._reanchor_shift(plan)
        size = float(np.linalg.norm(shift))
        accepted = left > 0.0 and size <= self.settings.max_reanchor_m
        if accepted:
            n = max(2, int(math.ceil(left / self.settings.reference_step_s)) + 1)
            tau = np.linspace(tau0, result.tf, n)
            x, u = plan.sampler(tau)
            s = (tau - tau0) / left
            x = np.array(x, dtype=float)
            x[:, :3] += (s * s * (3.0 - 2.0 * s))[:, None] * shift  # smoothstep 0 -> 1
            # the depth shift's rate is heave (pitch ~ 0): without it the reference's depth and
            # heave disagree, and the heave loop arrives still moving
            x[:, 5] += 6.0 * s * (1.0 - s) / left * shift[2]
            t_new = tau - tau0
            moved = dataclasses.replace(
                result,
                t=t_new,
                x=x,
                u=np.asarray(u, dtype=float),
                method=result.method,
                message=f"re-anchored by {size:.2f} m",
                sample=node_sampler(t_new, x, u),
                solve_time_s=0.0,
                iterations=0,
                warm_start=None,
            )
            problem = self._aiming(
                plan.problem.with_start(
                    x[0], u[0], arrival_time_s=None if plan.problem.arrival_time_s is None else left
                ),
                t,
            )
            self.active = Plan(plan_id, t, problem, moved)
            self._aimed = self._latest_estimate()
            reason, out = f"final leg re-anchored by {size:.2f} m", moved
        else:
            reason = (
                f"re-anchor of {size:.2f} m refused (max {self.settings.max_reanchor_m:g} m"
                if left > 0.0
                else "re-anchor refused (the plan has ended"
            )
            reason += f"); keeping plan {plan.plan_id}"
            out = result
        outcome = PlanOutcome(
            plan_id, trigger, accepted, reason, out, t, 0.0, time.perf_counter() - start, TERMINAL
        )
        self.outcomes.append(outcome)
        return outcome

    # -- restart ------------------------------------------------------------------------------
    def resume(
        self,
        plan_id: int,
        arrival_time_s: float | None,
        *,
        t0: float | None = None,
        result: TrajectoryResult | None = None,
    ) -> None:
        """Continue a mission from the plan a previous planner left the controller flying
        (module docstring): the next plan id is ``plan_id + 1`` and the arrival time is
        ``arrival_time_s`` (that plan's t0 + tf; None for a free arrival time, as this
        replanner's must be). With ``t0`` and ``result`` (its nodes, e.g. from the
        ReferenceTrajectory message; a result without a sampler is interpolated as
        :func:`node_sampler` does) the plan becomes the active one again; without them only the
        id counter and the clock are resumed, and the next plan starts from the equilibrium
        thrust as a first plan does. The station estimate is not part of a plan: the next
        :meth:`update_dock` raises the flag as usual.

        Raises
        ------
        RuntimeError
            This replanner has already made an attempt (its ids and clock are its own).
        ValueError
            A plan id < 1, a free/fixed or inconsistent arrival time, ``t0`` without ``result``
            (or the reverse), or a result with fewer than 2 nodes, bad shapes or non-finite
            values.
        """
        if self.outcomes:
            raise RuntimeError(f"resume before the first replan ({len(self.outcomes)} made)")
        if isinstance(plan_id, bool) or not isinstance(plan_id, (int, np.integer)) or plan_id < 1:
            raise ValueError(f"plan_id must be an integer >= 1, got {plan_id!r}")
        if (arrival_time_s is None) != (self.arrival_time_s is None):
            raise ValueError(
                "the resumed arrival time must be free (None) exactly when this "
                f"mission's is; got {arrival_time_s!r}, mission "
                f"{self.arrival_time_s!r}"
            )
        if arrival_time_s is not None and not math.isfinite(arrival_time_s):
            raise ValueError(f"arrival time must be finite, got {arrival_time_s!r}")
        if (t0 is None) != (result is None):
            raise ValueError("give the resumed plan's t0 and result together, or neither")
        active = None
        if result is not None and t0 is not None:
            t, x, u = (np.asarray(a, dtype=float) for a in (result.t, result.x, result.u))
            if t.size < 2 or x.shape != (t.size, 7) or u.shape != (t.size, 3):
                raise ValueError(
                    f"resumed plan needs t (K,), x (K, 7), u (K, 3), K >= 2; got "
                    f"{t.shape}, {x.shape}, {u.shape}"
                )
            if (
                not (
                    math.isfinite(t0)
                    and np.all(np.isfinite(t))
                    and np.all(np.isfinite(x))
                    and np.all(np.isfinite(u))
                )
                or np.any(np.diff(t) <= 0.0)
                or t[0] != 0.0
            ):
                raise ValueError(
                    "resumed plan has non-finite values, or times that do not increase from 0"
                )
            if (
                arrival_time_s is not None
                and abs(t0 + result.tf - arrival_time_s) > RESUME_ARRIVAL_TOLERANCE_S
            ):
                raise ValueError(
                    f"resumed plan arrives at t0 + tf = {t0 + result.tf:.3f} s, "
                    f"not at the arrival time {arrival_time_s:.3f} s"
                )
            if result.sample is None:
                result = dataclasses.replace(result, sample=node_sampler(t, x, u))
            # the problem the plan solved: from its first node to its last, in its own time
            problem = self.base.with_start(
                x[0], u[0], arrival_time_s=None if arrival_time_s is None else result.tf
            ).with_dock(
                x[-1, 0:3],
                float(x[-1, 3]),
                np.zeros(3) if self.base.moving_dock else None,  # ends where it ends
            )
            active = Plan(int(plan_id), float(t0), problem, result)
        self.active = active
        self.arrival_time_s = None if arrival_time_s is None else float(arrival_time_s)
        self._next_id = int(plan_id) + 1

    @property
    def next_plan_id(self) -> int:
        """The id the next attempt will get."""
        return self._next_id

    def _delays(self) -> list[float]:
        """Arrival delays to try in turn: 0, then steps up to the maximum (fixed arrival only)."""
        s = self.settings
        if self.arrival_time_s is None or s.arrival_delay_step_s <= 0.0:
            return [0.0]
        n = int(math.floor(s.max_arrival_delay_s / s.arrival_delay_step_s + 1e-9))
        return [k * s.arrival_delay_step_s for k in range(n + 1)]

    def accept(self, problem: DockingProblem, result: TrajectoryResult) -> tuple[bool, str]:
        """Fig. 5.29's feasibility check, independent of the generator's own verdict."""
        if not result.success:
            return False, f"solver: {result.message}"
        s = self.settings
        check = quick_check(problem, result, s.check_points)
        lim = problem.thrust_limits
        thrust_tol = s.bound_tolerance * float(np.max(lim))
        rate_tol = math.degrees(s.bound_tolerance * problem.limits.yaw_rate_rad_s)
        v = check.max_violation
        if v["thrust_n"] > thrust_tol or v["yaw_rate_deg_s"] > rate_tol or v["nfz_m"] > 0.0:
            worst = ", ".join(f"{k} {val:.3g}" for k, val in v.items() if val > 0.0)
            return False, f"violates bounds: {worst}"
        for name, err in (("start", check.start_error), ("arrival", check.boundary_error)):
            if (
                err.position_m > s.position_tolerance_m
                or math.degrees(err.heading_rad) > s.heading_tolerance_deg
            ):
                return False, (
                    f"{name} state off by {err.position_m:.3f} m, "
                    f"{math.degrees(err.heading_rad):.2f} deg"
                )
        return True, "feasible"

    @property
    def fallback_in_use(self) -> bool:
        """The last attempt was rejected and an older plan is flown."""
        return bool(self.outcomes) and not self.outcomes[-1].accepted and self.active is not None


def _checked_covariance(covariance: Array | None, what: str) -> Array | None:
    """A (3, 3) covariance as an array, or ValueError if it is not finite and non-negative."""
    if covariance is None:
        return None
    covariance = np.asarray(covariance, dtype=float).reshape(3, 3)
    if not np.all(np.isfinite(covariance)) or np.any(np.diag(covariance) < 0.0):
        raise ValueError(f"{what} is not finite and non-negative")
    return covariance


def _predicted(
    position: Array, velocity: Array | None, stamp_s: float | None, t: float | None
) -> Array:
    """``position`` (at ``stamp_s``) moved on to ``t`` at ``velocity`` (a copy; unchanged
    without a velocity or a time)."""
    if velocity is None or stamp_s is None or t is None:
        return position.copy()
    return position + velocity * (t - stamp_s)


def _largest_sigma(covariance: Array) -> float:
    """The largest standard deviation of a (3, 3) covariance (m)."""
    return math.sqrt(max(float(np.max(np.linalg.eigvalsh(covariance))), 0.0))


def node_sampler(t: Array, x: Array, u: Array) -> Sampler:
    """``sample(tau) -> (x, u)`` of a plan known only at its nodes ``t`` (K,) (s from the plan
    start), ``x`` (K, 7), ``u`` (K, 3): a not-a-knot cubic spline of the states (heading
    unwrapped) and a shape-preserving PCHIP of the thrusts, which stays within the node thrusts
    and so cannot invent a bound violation (the interpolation of
    :class:`~auv_dock_guidance.core.guidance.ReferencePath`); held at the ends."""
    t = np.asarray(t, dtype=float)
    x = np.array(x, dtype=float)
    x[:, 3] = np.unwrap(x[:, 3])
    states = CubicSpline(t, x, axis=0)
    thrusts = PchipInterpolator(t, np.asarray(u, dtype=float), axis=0)

    def sample(tau: Array) -> tuple[Array, Array]:
        tau = np.clip(np.atleast_1d(np.asarray(tau, dtype=float)), t[0], t[-1])
        return states(tau), thrusts(tau)

    return sample


def replanner_for(
    base: DockingProblem,
    generator: Generator,
    settings: ReplannerSettings,
    mission_start_s: float = 0.0,
) -> Replanner:
    """A replanner whose fixed arrival time is the scenario's, counted from ``mission_start_s``."""
    arrival = None if base.arrival_time_s is None else mission_start_s + base.arrival_time_s
    return Replanner(base, generator, settings, arrival)
