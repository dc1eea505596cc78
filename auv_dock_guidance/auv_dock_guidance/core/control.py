"""Sliding-mode tracking controller for surge, heave and yaw behind the traveling waypoint
(thesis 3.4 and Fig. 3.3; docs/design.md §10).

The thesis feeds δX = X^ref - X^ into an SMC whose details it leaves to its reference [141]; it
notes that comparing the vehicle with a waypoint 1 m ahead makes the controller lead the plan by ~2 s
(spikes, phase shift, 4.6.2 and 5.2.1). Here the waypoint supplies the line-of-sight *geometry* and the
errors are taken against the reference at the vehicle's own place on the path (the closest point),
so a vehicle on the plan sees zero error. Per axis, a first-order velocity loop around a kinematic
integrator of (3-18)-(3-21), the decoupled speed/steering/diving SMC of Healey & Lienard (1993, IEEE
J. Oceanic Eng. 18(3)) with the sliding surface of Slotine & Li (1991, §7.1: s = (d/dt + λ) e for a
second-order error, with its integral variant):

    sigma = (v - v_ref) + lambda e + kappa ∫e,        e: position-like error, v: body velocity,

    T = T_ref(tau + t_lead) + c [D(v_ref) - D(v)]  -  M [lambda (v - v_ref) + kappa e + k sat(sigma / phi)]

``D`` is the damping of (3-19)/(3-21) (:func:`.model.hydrodynamic_forces`), ``M`` the axis's effective
mass or inertia. Terms: feed-forward of the reference thrust, taken t_lead = ``actuator_lag_s`` + half a
control period ahead (the zero-order hold and a first-order thruster delay the command by about that
much; never past the plan's end); the model's equivalent control, which cancels the damping
difference, weighted by c = ``*_damping_compensation`` (1 in surge and heave; 0 in yaw, where the
6-DoF vehicle's sway-yaw coupling makes the reduced yaw damping wrong and cancelling it let a
fast S3 run spin up in the SITL); the switching term smoothed by a boundary layer of width phi
(Slotine & Li 1991, §7.2) against chattering. Errors:

* surge: e = schedule error along the path (m; ahead of the plan's timing > 0), v = u; a negative
  (behind) error is scaled by max(cos(heading error), 0): no hurrying while pointing away; over the
  last ``terminal_blend_m`` its share falls to ``terminal_schedule_weight`` so the vehicle arrives
  at the planned surge (|du| <= 0.02 m/s of (3-52)) rather than on time (arrival is where the nose
  crosses the mouth, so a slightly late arrival costs no position; in a 0.2-0.4 m/s cross current
  the schedule catch-up failed the surge tolerance in 8 of 20 SITL runs, 0 of 20 with it faded);
* heave: e = z - z_ref at the closest point, v = w;
* yaw: e = wrap(psi - psi_d), psi_d = psi_ref + nu * (chi_LOS - chi_chord), v = r. chi_LOS is the
  course from the vehicle to the waypoint, chi_chord the course from the closest point to the
  waypoint: their difference is the lookahead-based LOS correction atan(-e_y / Delta) (Breivik &
  Fossen 2004; Fossen 2011, ch. 10) without the chord bias a curved path would add, clamped to
  ``los_max_intercept_deg``; psi_ref carries the plan's crab angle. nu falls from ``los_weight`` to
  ``terminal_los_weight`` over the last ``terminal_blend_m`` of the plan, so the vehicle arrives
  aligned with the planned heading (the funnel axis) rather than crabbing to null a few cm of
  cross-track (the 6-DoF vehicle side-slips in the final turn: 4.1 deg -> 1.0 deg at the S1 arrival).

Saturation awareness: the corrections lambda e + kappa ∫e are clamped (a large error asks for a
bounded velocity offset, and the matching equivalent-control term is dropped while clamped), thrusts
are clipped at ``thrust_limit_fraction`` of the actuator limits, and the integrators run only inside
the boundary layer while the axis is unsaturated (conditional integration), bounded to
``integral_limit_fraction`` of the clamp. All gains live in ``config/nodes/dock_controller.yaml``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from .config import (
    ANGLE_DEG,
    DISTANCE_M,
    DURATION_S,
    FREQUENCY_HZ,
    GAIN,
    RATE_DEG_S,
    SPEED_M_S,
    VehicleParams,
    default_config_dir,
    load_settings,
)
from .guidance import ReferencePath, TravelingWaypoint
from .model import Current, hydrodynamic_forces
from .result import TrajectoryResult

__all__ = ["ControlCommand", "ControllerSettings", "DockingController"]

_TWO_PI = 2.0 * math.pi
#: Wanted water speed below which station keeping keeps its heading (m/s).
_STATION_MIN_SPEED_M_S = 0.05


@dataclass(frozen=True)
class ControllerSettings:
    """Traveling-waypoint + SMC settings (``config/nodes/dock_controller.yaml``, section
    ``dock_controller.ros__parameters``). SI units; angles in degrees only in ``*_deg*`` keys."""

    rate_hz: float = field(default=20.0, metadata=FREQUENCY_HZ())
    lookahead_m: float = field(default=1.0, metadata=DISTANCE_M("positive"))
    search_window_m: float = field(default=5.0, metadata=DISTANCE_M("positive"))
    reference_step_s: float = field(default=0.05, metadata=DURATION_S("positive", max=10.0))
    final_leg_extension_m: float = field(default=10.0, metadata=DISTANCE_M())
    los_weight: float = field(default=1.0, metadata={"min": 0.0, "max": 1.0})
    los_max_intercept_deg: float = field(default=60.0, metadata=ANGLE_DEG("positive", max=90.0))
    terminal_los_weight: float = field(default=0.0, metadata={"min": 0.0, "max": 1.0})
    terminal_schedule_weight: float = field(default=0.0, metadata={"min": 0.0, "max": 1.0})
    terminal_blend_m: float = field(default=4.0, metadata=DISTANCE_M())
    actuator_lag_s: float = field(default=0.2, metadata=DURATION_S(max=10.0))
    # surge: e = schedule error (m), v = u
    surge_lambda_1_s: float = field(default=0.3, metadata=GAIN(unit="1/s"))
    surge_integral_1_s2: float = field(default=0.05, metadata=GAIN(unit="1/s^2"))
    surge_gain_m_s2: float = field(default=0.3, metadata=GAIN(unit="m/s^2"))
    surge_boundary_layer_m_s: float = field(default=0.05, metadata=SPEED_M_S("positive"))
    surge_max_correction_m_s: float = field(default=0.3, metadata=SPEED_M_S("positive"))
    surge_damping_compensation: float = field(default=1.0, metadata={"min": 0.0, "max": 1.0})
    # heave: e = depth error (m), v = w
    heave_lambda_1_s: float = field(default=0.5, metadata=GAIN(unit="1/s"))
    heave_integral_1_s2: float = field(default=0.05, metadata=GAIN(unit="1/s^2"))
    heave_gain_m_s2: float = field(default=0.3, metadata=GAIN(unit="m/s^2"))
    heave_boundary_layer_m_s: float = field(default=0.05, metadata=SPEED_M_S("positive"))
    heave_max_correction_m_s: float = field(default=0.3, metadata=SPEED_M_S("positive"))
    heave_damping_compensation: float = field(default=1.0, metadata={"min": 0.0, "max": 1.0})
    # yaw: e = heading error (rad), v = r
    yaw_lambda_1_s: float = field(default=1.0, metadata=GAIN(unit="1/s"))
    yaw_integral_1_s2: float = field(default=0.05, metadata=GAIN(unit="1/s^2"))
    yaw_gain_deg_s2: float = field(default=40.0, metadata=GAIN(unit="deg/s^2"))
    yaw_boundary_layer_deg_s: float = field(default=3.0, metadata=RATE_DEG_S("positive"))
    yaw_max_correction_deg_s: float = field(default=10.0, metadata=RATE_DEG_S("positive"))
    yaw_damping_compensation: float = field(default=0.0, metadata={"min": 0.0, "max": 1.0})
    thrust_limit_fraction: float = field(default=1.0, metadata={"gt": 0.0, "max": 1.0})
    integral_limit_fraction: float = field(default=0.25, metadata={"min": 0.0, "max": 1.0})
    safe_command: Literal["zero", "station_keeping"] = "zero"
    odometry_timeout_s: float = field(default=0.5, metadata=DURATION_S("positive"))

    @classmethod
    def load(cls, config_dir: Path | None = None) -> ControllerSettings:
        """Settings from ``<config_dir>/nodes/dock_controller.yaml`` (section
        ``dock_controller.ros__parameters``); :func:`.config.default_config_dir` if None."""
        directory = config_dir if config_dir is not None else default_config_dir()
        return load_settings(
            cls,
            Path(directory) / "nodes" / "dock_controller.yaml",
            "dock_controller.ros__parameters",
        )


@dataclass(frozen=True, slots=True)
class ControlCommand:
    """One controller output.

    Attributes
    ----------
    thrust : (3,) [Tu, Tw, Tr] (N, N, N m), clipped to the controller's thrust limits.
    waypoint : (3,) the traveling waypoint (NED, m); the hold point in station keeping.
    reference_state : (7,) the reference state at the waypoint.
    cross_track_m : distance from the vehicle to the reference path (m); 0 without a reference.
    """

    thrust: NDArray[np.float64]
    waypoint: NDArray[np.float64]
    reference_state: NDArray[np.float64]
    cross_track_m: float


class _Axis:
    """One SMC channel: sliding surface, boundary layer, clamped correction, conditional integral."""

    __slots__ = ("lam", "kappa", "gain", "phi", "corr_max", "inertia", "limit", "i_max", "integral")

    def __init__(
        self,
        lam: float,
        kappa: float,
        gain: float,
        phi: float,
        corr_max: float,
        inertia: float,
        limit: float,
        integral_fraction: float,
    ) -> None:
        self.lam, self.kappa, self.gain, self.phi = lam, kappa, gain, phi
        self.corr_max, self.inertia, self.limit = corr_max, inertia, limit
        # the integral's share of the correction is bounded too (anti-windup clamp)
        self.i_max = integral_fraction * corr_max / kappa if kappa > 0.0 else 0.0
        self.integral = 0.0

    def thrust(self, v_err: float, e: float, feed_forward: float, dt: float) -> float:
        """Thrust of one axis: ``feed_forward`` (T_ref + D(v_ref) - D(v)) plus the SMC terms."""
        corr = self.lam * e + self.kappa * self.integral
        clamped = abs(corr) > self.corr_max
        if clamped:
            corr = math.copysign(self.corr_max, corr)
        sigma = v_err + corr
        ratio = sigma / self.phi
        sat = ratio if -1.0 <= ratio <= 1.0 else math.copysign(1.0, ratio)
        eq = 0.0 if clamped else self.lam * v_err + self.kappa * e
        cmd = feed_forward - self.inertia * (eq + self.gain * sat)
        saturated = abs(cmd) >= self.limit
        if saturated:
            cmd = math.copysign(self.limit, cmd)
        if self.kappa > 0.0 and dt > 0.0 and not saturated and abs(ratio) < 1.0:
            self.integral = min(max(self.integral + e * dt, -self.i_max), self.i_max)
        return cmd


class DockingController:
    """Traveling waypoint (:mod:`.guidance`) + sliding-mode control of surge, heave and yaw.

    Parameters
    ----------
    settings : gains, rates and modes.
    vehicle : reduced-model parameters (3-18)-(3-21): the axis inertias and the damping used by the
        equivalent control.
    thrust_limits : (3,) actuator limits [Tu, Tw, Tr] (N, N, N m), > 0; commands are clipped at
        ``settings.thrust_limit_fraction`` of them.
    current : the current the plan assumed (for station keeping).
    """

    def __init__(
        self,
        settings: ControllerSettings,
        vehicle: VehicleParams,
        thrust_limits: NDArray[np.float64],
        current: Current,
    ) -> None:
        limits = np.asarray(thrust_limits, dtype=float).ravel()
        if limits.shape != (3,) or not np.all(limits > 0.0) or not np.all(np.isfinite(limits)):
            raise ValueError(
                f"thrust_limits must be 3 positive finite numbers, got {thrust_limits!r}"
            )
        if settings.search_window_m <= settings.lookahead_m:
            raise ValueError("search_window_m must exceed lookahead_m")
        self.settings = settings
        self.vehicle = vehicle
        self.current = current
        self.thrust_limits: NDArray[np.float64] = limits * settings.thrust_limit_fraction
        self._path: ReferencePath | None = None
        self._waypoint: TravelingWaypoint | None = None
        self._t0 = 0.0
        self._max_intercept = math.radians(settings.los_max_intercept_deg)
        self._eq = (
            settings.surge_damping_compensation,
            settings.heave_damping_compensation,
            settings.yaw_damping_compensation,
        )
        self.reset()

    # ------------------------------------------------------------------------------------------
    def reset(self) -> None:
        """Drop the reference and all internal state (integrators, progress, hold point)."""
        self._path = None
        self._waypoint = None
        self._t0 = 0.0
        self._make_axes()
        self._t_prev: float | None = None
        self._hold: tuple[float, float, float, float] | None = None

    def _make_axes(self) -> None:
        s, v, lim = self.settings, self.vehicle, self.thrust_limits
        f = s.integral_limit_fraction
        self._surge = _Axis(
            s.surge_lambda_1_s,
            s.surge_integral_1_s2,
            s.surge_gain_m_s2,
            s.surge_boundary_layer_m_s,
            s.surge_max_correction_m_s,
            v.mass_surge_kg,
            float(lim[0]),
            f,
        )
        self._heave = _Axis(
            s.heave_lambda_1_s,
            s.heave_integral_1_s2,
            s.heave_gain_m_s2,
            s.heave_boundary_layer_m_s,
            s.heave_max_correction_m_s,
            v.mass_heave_kg,
            float(lim[1]),
            f,
        )
        self._yaw = _Axis(
            s.yaw_lambda_1_s,
            s.yaw_integral_1_s2,
            math.radians(s.yaw_gain_deg_s2),
            math.radians(s.yaw_boundary_layer_deg_s),
            math.radians(s.yaw_max_correction_deg_s),
            v.inertia_yaw_kg_m2,
            float(lim[2]),
            f,
        )

    @property
    def has_reference(self) -> bool:
        """True once a reference has been set (and not reset)."""
        return self._path is not None

    @property
    def reference(self) -> ReferencePath | None:
        """The interpolated reference in use."""
        return self._path

    def set_reference(
        self,
        t: NDArray[np.float64],
        x: NDArray[np.float64],
        u: NDArray[np.float64],
        t0: float = 0.0,
        dock_heading_rad: float | None = None,
        station_velocity: NDArray[np.float64] | None = None,
    ) -> None:
        """Fly a new reference: node times ``t`` (K,) in s relative to ``t0`` (the absolute time of
        the plan's start), states ``x`` (K, 7), thrusts ``u`` (K, 3).

        The reference is interpolated once (:class:`.guidance.ReferencePath`) and its final leg is
        extended by ``final_leg_extension_m`` along ``dock_heading_rad`` (default: the reference's
        final heading) so the waypoint can run past the end (thesis 4.6.2), for a moving station
        (``station_velocity``) along its axis as that moves. The waypoint's progress
        restarts and the previous reference is dropped; the integrators carry over (bumpless
        replanning, Fig. 5.29: a replan starts from the current state and command).

        Raises
        ------
        ValueError
            Bad shapes, non-finite values or non-increasing times.
        """
        self._install(
            ReferencePath(
                t,
                x,
                u,
                vehicle=self.vehicle,
                current=self.current,
                step_s=self.settings.reference_step_s,
                extension_m=self.settings.final_leg_extension_m,
                dock_heading_rad=dock_heading_rad,
                station_velocity=station_velocity,
            ),
            t0,
        )

    def set_reference_from_result(self, result: TrajectoryResult, t0: float = 0.0) -> None:
        """:meth:`set_reference` from a generator's result, sampled with its own ``sample`` (when it
        has one) rather than a spline of its nodes."""
        self._install(
            ReferencePath.from_result(
                result,
                vehicle=self.vehicle,
                current=self.current,
                step_s=self.settings.reference_step_s,
                extension_m=self.settings.final_leg_extension_m,
            ),
            t0,
        )

    def _install(self, path: ReferencePath, t0: float) -> None:
        self._path = path
        self._waypoint = TravelingWaypoint(
            path, self.settings.lookahead_m, self.settings.search_window_m
        )
        self._t0 = float(t0) + path.time_offset_s  # absolute time of row 0
        lead = self.settings.actuator_lag_s + 0.5 / self.settings.rate_hz
        self._lead_rows = lead / path.step_s
        self._plan_length = float(path.arc_m[path.plan_end_index])
        self._hold = None
        # The integrators are disturbance estimates, not properties of a plan: they carry over to
        # a replan (bumpless; resetting them cost 35 mm in a measured S1 replan under a constant
        # disturbance, keeping them 0.2 mm). reset() clears them.

    # ------------------------------------------------------------------------------------------
    def command(self, t: float, state: NDArray[np.float64]) -> ControlCommand:
        """Thrust command at absolute time ``t`` (s) for the estimated state ``state`` (7,)
        [x, y, z, psi, u, w, r] (NED; m, rad, m/s, rad/s). Without a reference this is
        :meth:`safe_command`.

        Raises
        ------
        ValueError
            A non-finite time or state (rejected before it can touch the integrators or the
            waypoint's progress; the node holds the safe command instead).
        """
        path, guide = self._path, self._waypoint
        if path is None or guide is None:
            return self.safe_command(t, state)
        x, y, z, psi, u, w, r = state.tolist()
        if not math.isfinite(x + y + z + psi + u + w + r + t):
            raise ValueError(f"non-finite time or state: t = {t}, state = {state}")
        dt = self._step(t)
        tau = t - self._t0
        fix = guide.update(state[0:3], tau)
        ref = path.row_values(fix.closest_index)  # [x..r, Tu, Tw, Tr, Du, Dw, Dr]
        if self._lead_rows > 0.0:  # feed-forward ahead: actuator lag + half a period (hold),
            end = max(fix.closest_index, float(path.plan_end_index))  # not past the plan's end
            ref[7:10] = path.row_values(min(fix.closest_index + self._lead_rows, end))[7:10]

        # LOS correction of the reference heading (horizontal plane).
        wx, wy, _ = fix.waypoint.tolist()
        cx, cy, _ = fix.closest.tolist()
        los = 0.0
        if (wx - cx) ** 2 + (wy - cy) ** 2 > 1e-8:
            los = math.remainder(math.atan2(wy - y, wx - x) - math.atan2(wy - cy, wx - cx), _TWO_PI)
            if abs(los) > self._max_intercept:  # approach a distant path at a bounded angle
                los = math.copysign(self._max_intercept, los)
        st = self.settings
        f = self._terminal_fraction(fix.closest_index)
        psi_d = (
            ref[3] + (st.terminal_los_weight + f * (st.los_weight - st.terminal_los_weight)) * los
        )
        e_psi = math.remainder(psi - psi_d, _TWO_PI)
        # no hurrying to catch up the schedule while pointing away from where the path goes
        schedule = fix.schedule_error_m
        if schedule < 0.0:
            schedule *= max(math.cos(e_psi), 0.0)
        schedule *= st.terminal_schedule_weight + f * (1.0 - st.terminal_schedule_weight)

        du, dw, dr = hydrodynamic_forces(u, w, r, self.vehicle)
        c = self._eq
        thrust = np.array(
            [
                self._surge.thrust(u - ref[4], schedule, ref[7] + c[0] * (ref[10] - du), dt),
                self._heave.thrust(w - ref[5], z - ref[2], ref[8] + c[1] * (ref[11] - dw), dt),
                self._yaw.thrust(r - ref[6], e_psi, ref[9] + c[2] * (ref[12] - dr), dt),
            ]
        )
        return ControlCommand(
            thrust=thrust,
            waypoint=fix.waypoint,
            reference_state=np.array(path.row_values(fix.waypoint_index)[0:7]),
            cross_track_m=fix.cross_track_m,
        )

    def _terminal_fraction(self, closest_index: float) -> float:
        """1 until the last ``terminal_blend_m`` of the plan, then falling linearly to 0 at its
        end (0 on the extension)."""
        s = self.settings
        path = self._path
        if s.terminal_blend_m <= 0.0 or path is None:
            return 1.0
        to_go = self._plan_length - path.arc_at_index(closest_index)
        return min(max(to_go / s.terminal_blend_m, 0.0), 1.0)

    def safe_command(self, t: float, state: NDArray[np.float64]) -> ControlCommand:
        """The command held without a valid plan (or, in the node, with stale odometry).

        ``safe_command: zero``: zero thrust. ``station_keeping``: the position, depth and heading at
        the first safe call are latched as the hold point. The vehicle has no sway actuator, so it
        steers: the wanted ground velocity v_d = lambda_surge (hold - p) (horizontal, clamped to
        ``surge_max_correction_m_s``) needs the water-relative velocity v_d - c; the vehicle heads
        along it and surges at its magnitude (scaled by the cosine of the heading error), which in a
        current settles heading into it at the current's speed. Below 0.05 m/s of wanted water
        speed the last heading is kept. The depth is held by the heave SMC.
        """
        x, y, z, psi, u, w, r = np.asarray(state, dtype=float).tolist()
        if self.settings.safe_command == "zero":
            self._t_prev = None
            hold_state = np.array([x, y, z, psi, 0.0, 0.0, 0.0])
            return ControlCommand(
                thrust=np.zeros(3),
                waypoint=hold_state[0:3],
                reference_state=hold_state,
                cross_track_m=0.0,
            )
        if not math.isfinite(x + y + z + psi + u + w + r + t):
            raise ValueError(f"non-finite time or state: t = {t}, state = {state}")
        dt = self._step(t)
        if self._hold is None:
            self._hold = (x, y, z, psi)
        hx, hy, hz, heading = self._hold
        gain, v_max = self.settings.surge_lambda_1_s, self.settings.surge_max_correction_m_s
        vx, vy = gain * (hx - x), gain * (hy - y)
        speed = math.hypot(vx, vy)
        if speed > v_max:
            vx, vy = vx * v_max / speed, vy * v_max / speed
        vx, vy = vx - self.current.north, vy - self.current.east
        water = math.hypot(vx, vy)
        if water > _STATION_MIN_SPEED_M_S:
            heading = math.atan2(vy, vx)
            self._hold = (hx, hy, hz, heading)
        e_psi = math.remainder(psi - heading, _TWO_PI)
        u_d = water * max(math.cos(e_psi), 0.0) if water > _STATION_MIN_SPEED_M_S else 0.0
        du, dw, dr = hydrodynamic_forces(u, w, r, self.vehicle)
        # the equilibrium feed-forward -D(v_d) plus the equivalent control D(v_d) - D(v) is -D(v)
        thrust = np.array(
            [
                self._surge.thrust(u - u_d, 0.0, -du, dt),
                self._heave.thrust(w, z - hz, -dw, dt),
                self._yaw.thrust(r, e_psi, -dr, dt),
            ]
        )
        ref = np.array([hx, hy, hz, heading, u_d, 0.0, 0.0])
        return ControlCommand(
            thrust=thrust,
            waypoint=ref[0:3],
            reference_state=ref,
            cross_track_m=math.hypot(hx - x, hy - y, hz - z),
        )

    def _step(self, t: float) -> float:
        """Time since the previous call (0 on the first call or if time went back)."""
        prev, self._t_prev = self._t_prev, float(t)
        if prev is None or t <= prev:
            return 0.0
        return min(t - prev, 2.0 / self.settings.rate_hz)
