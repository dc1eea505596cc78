"""The docking optimal-control problem (3-22)-(3-25), independent of any generator
(docs/conventions.md §6)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .config import Limits, NoFlyZone, Objective, Scenario, VehicleParams
from .model import Current, body_accelerations, equilibrium_thrust, wrap_angle


@dataclass(frozen=True)
class DockingProblem:
    """Bring the vehicle from ``start`` to the funnel mouth, arriving along the dock axis.

    Boundary conditions: X(0) = ``start`` with thrust ``start_thrust`` (its accelerations follow from
    (3-17)); X(tf) = [x_d, y_d, z_d, psi_f, u_f, 0, 0] with zero acceleration at arrival (4-6), i.e.
    the arrival thrust (4-8). (IDVD meets the start and arrival thrusts in surge and heave; its
    free end jerks leave the yaw moment at both ends free. The 10-state form imposes all three.)
    Path constraints: |Tu| <= Tu_max, |Tw| <= Tw_max, |Tr| <= Tr_max,
    |r| <= r_max (3-42); outside every no-fly sphere (3-43).

    A moving station (thesis 6.3.4, docs/design.md §17) moves with constant velocity v from
    ``dock_position`` at t0: the vehicle intercepts it at x_d + v tf, and its arrival surge is
    its closing speed along the axis a = (cos psi_f, sin psi_f, 0), relative to the station:
    u_f = u(tf) + (c - v) . a, with u the surge through the water and c the current. (For a
    station at rest the thesis's u_f is the surge through the water, u(tf).)

    Attributes
    ----------
    start : (7,) X0 = [x, y, z, psi, u, w, r] in {n} (m, rad, m/s, rad/s).
    start_thrust : (3,) U0 = [Tu, Tw, Tr] acting at t0 (N, N, N m).
    dock_position : (3,) funnel mouth [x_d, y_d, z_d] (m).
    arrival_heading_rad : psi_f = psi_d - pi, the funnel axis heading the vehicle must arrive with.
    arrival_surge_m_s : u_f, or None when free.
    arrival_time_s : tf measured from the start, or None when free.
    dock_velocity : (3,) the station's velocity in {n} (m/s), or None for a station at rest (the
        thesis's problem, with u_f the surge through the water).
    """

    name: str
    vehicle: VehicleParams
    current: Current
    start: NDArray[np.float64]
    start_thrust: NDArray[np.float64]
    dock_position: NDArray[np.float64]
    arrival_heading_rad: float
    arrival_surge_m_s: float | None
    arrival_time_s: float | None
    limits: Limits
    objective: Objective
    no_fly_zones: tuple[NoFlyZone, ...] = ()
    formulation: str = "7-state"
    dock_velocity: NDArray[np.float64] | None = None

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> DockingProblem:
        """The problem a scenario file describes; the start is at equilibrium (zero acceleration),
        as the thesis assumes for (5-5)."""
        start = scenario.start.as_array.astype(float)
        return cls(
            name=scenario.name,
            vehicle=scenario.vehicle,
            current=Current(scenario.current_north_m_s, scenario.current_east_m_s),
            start=start,
            start_thrust=equilibrium_thrust(start[4], start[5], start[6], scenario.vehicle),
            dock_position=scenario.dock.position.astype(float),
            arrival_heading_rad=float(scenario.dock.arrival_heading_rad),
            arrival_surge_m_s=scenario.arrival_surge_m_s,
            arrival_time_s=scenario.arrival_time_s,
            limits=scenario.limits,
            objective=scenario.objective,
            no_fly_zones=tuple(scenario.no_fly_zones),
            formulation=scenario.formulation,
            dock_velocity=scenario.dock.velocity,
        )

    # -- re-targeting (receding horizon) ---------------------------------------------------------
    def with_start(
        self,
        state: NDArray[np.float64],
        thrust: NDArray[np.float64] | None = None,
        arrival_time_s: float | None = None,
    ) -> DockingProblem:
        """A copy starting from ``state`` with ``thrust`` (default: equilibrium thrust), optionally
        with a new remaining arrival time."""
        state = np.asarray(state, dtype=float).copy()
        if thrust is None:
            thrust = equilibrium_thrust(state[4], state[5], state[6], self.vehicle)
        tf = self.arrival_time_s if arrival_time_s is None else float(arrival_time_s)
        return dataclasses.replace(
            self, start=state, start_thrust=np.asarray(thrust, float).copy(), arrival_time_s=tf
        )

    def with_dock(
        self,
        position: NDArray[np.float64],
        arrival_heading_rad: float | None = None,
        velocity: NDArray[np.float64] | None = None,
    ) -> DockingProblem:
        """A copy with a new dock estimate (position at the start, and for a moving station its
        velocity: default the present one)."""
        heading = self.arrival_heading_rad if arrival_heading_rad is None else arrival_heading_rad
        if velocity is not None and self.dock_velocity is None:
            raise ValueError("a station at rest has no velocity to estimate")
        moved = self.dock_velocity if velocity is None else np.asarray(velocity, float).copy()
        return dataclasses.replace(
            self,
            dock_position=np.asarray(position, float).copy(),
            arrival_heading_rad=float(heading),
            dock_velocity=moved,
        )

    # -- boundary conditions ----------------------------------------------------------------------
    @property
    def free_time(self) -> bool:
        return self.arrival_time_s is None

    @property
    def free_arrival_surge(self) -> bool:
        return self.arrival_surge_m_s is None

    def start_accelerations(self) -> NDArray[np.float64]:
        """[udot0, wdot0, rdot0] from U0 through (3-19), (3-21); zero at equilibrium."""
        return body_accelerations(self.start, self.start_thrust, self.vehicle, self.current)

    @property
    def moving_dock(self) -> bool:
        """Whether the station is planned as moving (``dock_velocity`` given, even zero)."""
        return self.dock_velocity is not None

    def dock_position_at(self, t: float) -> NDArray[np.float64]:
        """Where the station is ``t`` seconds after the start: x_d + v t."""
        if self.dock_velocity is None:
            return self.dock_position.copy()
        return self.dock_position + self.dock_velocity * t

    def arrival_surge_offset(self) -> float:
        """u(tf) - u_f: what the surge through the water adds to the arrival surge, (v - c) . a
        for a moving station (its speed through the water along the axis), 0 at rest."""
        if self.dock_velocity is None:
            return 0.0
        psi = self.arrival_heading_rad
        return float(
            (self.dock_velocity[0] - self.current.north) * np.cos(psi)
            + (self.dock_velocity[1] - self.current.east) * np.sin(psi)
        )

    def final_state(
        self, arrival_surge_m_s: float | None = None, arrival_time_s: float | None = None
    ) -> NDArray[np.float64]:
        """X(tf) = [x_d + v tf, psi_f, u_f + (v - c) . a, 0, 0]; pass u_f (relative to a
        moving station) when it is free, and tf when it is free and the station moves."""
        uf = self.arrival_surge_m_s if self.arrival_surge_m_s is not None else arrival_surge_m_s
        if uf is None:
            raise ValueError("arrival surge is free: pass the planned value")
        tf = self.arrival_time_s if self.arrival_time_s is not None else arrival_time_s
        if tf is None and self.moving_dock:
            raise ValueError("arrival time is free and the station moves: pass the planned tf")
        position = self.dock_position_at(tf if tf is not None else 0.0)
        surge = uf + self.arrival_surge_offset()
        return np.array([*position, wrap_angle(self.arrival_heading_rad), surge, 0.0, 0.0])

    def final_thrust(
        self, arrival_surge_m_s: float | None = None, arrival_time_s: float | None = None
    ) -> NDArray[np.float64]:
        """Arrival thrust (4-8): holds u(tf) against drag, zero heave force and yaw moment."""
        uf = self.final_state(arrival_surge_m_s, arrival_time_s)[4]
        return equilibrium_thrust(uf, 0.0, 0.0, self.vehicle)

    @property
    def straight_distance_m(self) -> float:
        """From the start to the station: where it is at the fixed tf if it moves, at t0 if the
        time is free."""
        tf = self.arrival_time_s if self.arrival_time_s is not None else 0.0
        return float(np.linalg.norm(self.dock_position_at(tf) - self.start[:3]))

    def no_intercept_reason(self) -> str | None:
        """Why the vehicle cannot meet a moving station at the fixed tf (None if it may): the
        station is then farther than the vehicle can go, at the speed its surge bound holds plus
        the current, straight."""
        if self.dock_velocity is None or self.arrival_time_s is None:
            return None
        tf = float(self.arrival_time_s)
        reach = (
            self.vehicle.max_surge_m_s(self.limits.surge_thrust_n)
            + float(np.hypot(self.current.north, self.current.east))
        ) * tf
        distance = self.straight_distance_m
        if distance <= reach:
            return None
        return (
            f"at tf = {tf:g} s the station is {distance:.1f} m from the start, farther than the "
            f"{reach:.1f} m the vehicle can cover"
        )

    def straight_run_time_s(self) -> float:
        """How long a straight run at the start's speed (at least 0.5 m/s) takes to meet the
        station (to reach it, at rest): the generators' guess of a free tf."""
        speed = max(float(np.hypot(self.start[4], self.start[5])), 0.5)
        intercept = self.intercept_time_s(speed) if self.moving_dock else None
        return intercept if intercept is not None else self.straight_distance_m / speed

    def intercept_time_s(self, speed_m_s: float) -> float | None:
        """The earliest t >= 0 at which a straight run at ``speed_m_s`` over ground from the
        start meets the station (|x_d + v t - x0| = speed t), None if it never does."""
        d = self.dock_position - self.start[:3]
        v = np.zeros(3) if self.dock_velocity is None else self.dock_velocity
        # (v.v - s^2) t^2 + 2 d.v t + d.d = 0
        a, b, c = float(v @ v) - speed_m_s**2, 2.0 * float(d @ v), float(d @ d)
        if abs(a) < 1e-12:
            return c / -b if b < 0.0 else None
        disc = b * b - 4.0 * a * c
        if disc < 0.0:
            return None
        roots = [(-b - np.sqrt(disc)) / (2.0 * a), (-b + np.sqrt(disc)) / (2.0 * a)]
        times = [float(t) for t in roots if t >= 0.0]
        return min(times) if times else None

    @property
    def thrust_limits(self) -> NDArray[np.float64]:
        """[Tu_max, Tw_max, Tr_max] (N, N, N m)."""
        lim = self.limits
        return np.array([lim.surge_thrust_n, lim.heave_thrust_n, lim.yaw_moment_nm])

    @property
    def thrust_rate_limits(self) -> NDArray[np.float64]:
        """Bounds on dT/dt of the 10-state form (4-17) (N/s, N/s, N m/s)."""
        lim = self.limits
        return np.array([lim.thrust_rate_n_s, lim.thrust_rate_n_s, lim.yaw_moment_rate_nm_s])

    # -- costs --------------------------------------------------------------------------------------
    def energy_index(self, tf: float, thrust_square_integral: float) -> float:
        """Normalised energy (4-9): J = 1/(tf Tu_max^2) * integral(Tu^2 + Tw^2 + Tr^2) dt."""
        return thrust_square_integral / (tf * self.limits.surge_thrust_n**2)

    def objective_value(self, energy_index: float, tf: float) -> float:
        """Weighted time-energy objective: w_E * J (4-9) + w_T * tf / (1 s) ((3-35), (3-36))."""
        return self.objective.energy_weight * energy_index + self.objective.time_weight * tf


def energy_saving_percent(energy_index: float) -> float:
    """ES = 100 (1 - sqrt(J)) %: saving against flying at the thrust bound throughout (thesis 4.6)."""
    return 100.0 * (1.0 - float(np.sqrt(energy_index)))
