"""The docking verdict (docs/design.md §5): one definition of "docked", shared by the SITL runner
(:mod:`.sitl`) and the stepped simulator behind ``vehicle_sim`` (:mod:`.simulator`).

Arrival (:class:`ArrivalDetector`): the vehicle's origin (the CG, the point the planner steers to
the station) on or past the funnel's mouth plane (through the station, normal to its horizontal
axis) within the arrival radius of the station; the state there is interpolated between control
steps (:meth:`ArrivalDetector.crossing`).

Docked (:func:`judge_docking`, :class:`DockingVerdict`): arrived, every docking-enabling condition
(3-52) of the state at the mouth plane against X(tf) (:func:`enabling_conditions`), the nose
captured by the funnel (:func:`capture_check`: where the nose crossed the mouth plane it was
inside the mouth radius R_d with an approach angle inside alpha_d / 2) and no no-fly zone entered
by the origin's path (clearance >= 0, the spheres as the planner treats them).
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_dock_guidance.core.config import NoFlyZone, StationParams
from auv_dock_guidance.core.evaluation import StateErrors

from .vehicle import nose_position

__all__ = [
    "REDUCED_STATE_INDICES",
    "Arrival",
    "ArrivalDetector",
    "Capture",
    "DockingVerdict",
    "capture_check",
    "enabling_conditions",
    "judge_docking",
    "nfz_min_clearance",
    "reduced_state",
    "tolerances_of",
]

Array = NDArray[np.float64]

#: Rows of the 6-DoF state [x, y, z, phi, theta, psi, u, v, w, p, q, r] that make the 7-state
#: [x, y, z, psi, u, w, r] of (3-18) the conditions (3-52) are stated in.
REDUCED_STATE_INDICES = (0, 1, 2, 5, 6, 8, 11)


def reduced_state(state12: ArrayLike) -> Array:
    """The 7-state [x, y, z, psi, u, w, r] of 6-DoF state(s) (last axis >= 12)."""
    if isinstance(state12, list):  # one plant state, as the simulation loop holds it
        return np.array(_pick_reduced(state12))
    return np.asarray(state12)[..., list(REDUCED_STATE_INDICES)]


_pick_reduced = operator.itemgetter(*REDUCED_STATE_INDICES)


@dataclass(frozen=True)
class Arrival:
    """The origin's crossing of the mouth plane: interpolated time ``t_s``, the (12,) 6-DoF
    ``state`` there, and ``index``, the step (history row) of the first state on/past the plane."""

    t_s: float
    state: Array = field(compare=False)
    index: int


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

    def signed_distance(self, x: Sequence[float]) -> float:
        """Distance of the origin past the mouth plane along the axis (m, > 0 inside)."""
        return (x[0] - self._dx) * self._ax + (x[1] - self._dy) * self._ay

    def reached(self, x: Sequence[float]) -> bool:
        """True when the state ``x`` (position first) is on/past the plane inside the radius."""
        ex, ey = x[0] - self._dx, x[1] - self._dy
        return (
            ex * self._ax + ey * self._ay >= 0.0
            and ex * ex + ey * ey + (x[2] - self._dz) ** 2 <= self._r2
        )

    def crossing(
        self, x_prev: Sequence[float], x: Sequence[float], t_prev: float, dt: float
    ) -> tuple[float, Array]:
        """Time and (12,) state where the straight line from ``x_prev`` (at ``t_prev``) to ``x``
        (``dt`` later, :meth:`reached`) meets the mouth plane; ``x`` itself when ``x_prev`` was
        already on/past the plane (it came inside the radius from the side)."""
        s0, s1 = self._previous_distance(x_prev, dt), self.signed_distance(x)
        frac = s0 / (s0 - s1) if s1 != s0 and s0 < 0.0 else 1.0
        a, b = np.array(x_prev[0:12]), np.array(x[0:12])
        return t_prev + frac * dt, a + frac * (b - a)

    def _previous_distance(self, x_prev: Sequence[float], dt: float) -> float:
        """:meth:`signed_distance` of a step's first state, ``dt`` before the plane's time."""
        return self.signed_distance(x_prev)


class MovingArrivalDetector(ArrivalDetector):
    """:class:`ArrivalDetector` of a station moving at ``velocity`` (3,) from ``dock_start``
    (docs/design.md §17), judged in its frame: :meth:`move_to` puts the mouth plane where the
    station is at the end of a step, and :meth:`crossing` takes the step's first state against
    the station where it was then."""

    __slots__ = ("start", "velocity")

    def __init__(
        self, dock_start: Array, velocity: Array, arrival_heading_rad: float, radius_m: float
    ) -> None:
        super().__init__(dock_start, arrival_heading_rad, radius_m)
        self.start = self.dock.copy()
        self.velocity = np.asarray(velocity, dtype=float).copy()

    def move_to(self, t: float) -> None:
        """The station at time ``t`` (s)."""
        self.dock = self.start + self.velocity * t
        self._dx, self._dy, self._dz = (float(a) for a in self.dock)

    def _previous_distance(self, x_prev: Sequence[float], dt: float) -> float:
        # x_prev against the station at t_prev = x_prev + v dt against it at t_prev + dt
        shifted = [x_prev[0] + self.velocity[0] * dt, x_prev[1] + self.velocity[1] * dt]
        return self.signed_distance(shifted)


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


#: The capture of a vehicle whose nose never crossed the mouth plane.
NO_CAPTURE = Capture(False, math.nan, math.nan, math.nan, math.nan, False, False)


def enabling_conditions(errors: StateErrors, station: StationParams) -> dict[str, bool]:
    """Each docking-enabling condition (3-52) of the arrival ``errors`` against the station's
    tolerances (keys as :attr:`DockingVerdict.within`; a NaN error fails its condition)."""
    return {
        "position_m": errors.position_m <= station.position_tolerance_m,
        "heading_deg": errors.heading_rad <= station.heading_tolerance_rad,
        "surge_m_s": errors.surge_m_s <= station.surge_tolerance_m_s,
        "heave_m_s": errors.heave_m_s <= station.heave_tolerance_m_s,
        "yaw_rate_deg_s": errors.yaw_rate_rad_s <= station.yaw_rate_tolerance_rad_s,
    }


def tolerances_of(station: StationParams) -> dict[str, float]:
    """The station's tolerances in report form (degrees in the ``*_deg`` keys): those of (3-52)
    and the capture's ``mouth_radius_m`` (R_d) and ``approach_deg`` (alpha_d / 2)."""
    return {
        "position_m": station.position_tolerance_m,
        "heading_deg": math.degrees(station.heading_tolerance_rad),
        "surge_m_s": station.surge_tolerance_m_s,
        "heave_m_s": station.heave_tolerance_m_s,
        "yaw_rate_deg_s": math.degrees(station.yaw_rate_tolerance_rad_s),
        "mouth_radius_m": station.mouth_radius_m,
        "approach_deg": math.degrees(0.5 * station.entrance_angle_rad),
    }


def _axis_signed(points: Array, dock: Array, axis: Array) -> Array:
    return (points - dock) @ axis


def _interpolate(t: Array, values: Array, k: int, s: Array) -> tuple[float, Array]:
    """Time and values where the signed distance s (zero-crossing between k-1 and k) is zero."""
    frac = float(-s[k - 1] / (s[k] - s[k - 1])) if s[k] != s[k - 1] else 1.0
    return (
        float(t[k - 1] + frac * (t[k] - t[k - 1])),
        values[k - 1] + frac * (values[k] - values[k - 1]),
    )


def capture_check(
    states: Array,
    t: Array,
    dock: Array,
    axis: Array,
    nose_x: float,
    mouth_radius: float,
    half_angle: float,
) -> Capture:
    """Geometric capture (docs/design.md §5) from a state history: the first crossing of the mouth
    plane (through ``dock``, normal to the unit funnel ``axis``) by the nose, ``nose_x`` ahead of
    the origin, within 5 mouth radii of the axis; judged against ``mouth_radius`` (R_d) and
    ``half_angle`` (alpha_d / 2, rad).

    Parameters
    ----------
    states : (K, >=12) 6-DoF states; t : (K,) times (s); dock : (3,) station position (m).
    """
    noses = np.array([nose_position(s, nose_x) for s in states]).reshape(-1, 3)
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
        body = np.array(
            [math.cos(theta) * math.cos(psi), math.cos(theta) * math.sin(psi), -math.sin(theta)]
        )
        course = noses[k] - noses[k - 1]

        def angle(v: Array) -> float:
            return math.degrees(math.acos(max(-1.0, min(1.0, float(v @ axis) / np.linalg.norm(v)))))

        axis_deg, course_deg = angle(body), angle(course)
        approach = max(axis_deg, course_deg)
        return Capture(
            True,
            radial,
            axis_deg,
            course_deg,
            approach,
            radial <= mouth_radius,
            approach <= math.degrees(half_angle),
        )
    return NO_CAPTURE


def nfz_min_clearance(positions: Array, zones: Sequence[NoFlyZone]) -> float:
    """Smallest distance of the (K, 3) ``positions`` from the surface of a no-fly sphere (3-43)
    (m; < 0: inside one; inf without zones)."""
    clearance = math.inf
    for zone in zones:
        d = np.linalg.norm(positions - zone.center, axis=1) - zone.radius_m
        clearance = min(clearance, float(d.min()))
    return clearance


@dataclass(frozen=True)
class DockingVerdict:
    """The judgement of one approach (module docstring), whatever ran it.

    Attributes
    ----------
    arrived : the origin crossed the mouth plane within the arrival radius.
    t_s : the interpolated arrival time; without an arrival the end of the run (s).
    state : (12,) 6-DoF state at the mouth plane (NED, water-relative velocities); without an
        arrival the last finite state of the run (where it ended).
    errors : of ``state`` against X(tf) = [dock, psi_f, u_f, 0, 0] in the terms of (3-52) (the
        surge error is NaN when u_f was unknown); None when nothing was flown.
    station : the station judged against (its tolerances and funnel geometry).
    within : per condition of (3-52) (keys of :func:`enabling_conditions`; empty when nothing
        was flown).
    capture : the nose's crossing of the mouth plane.
    nfz_min_clearance_m : the path's smallest clearance from a no-fly sphere (inf: no zones,
        NaN: nothing flown).
    docked : arrived, all of ``within``, captured and a clearance >= 0: the one definition.
    message : one line: why the run ended without an arrival, else "docked" or what failed.
    """

    arrived: bool
    t_s: float
    state: Array = field(compare=False, repr=False)
    errors: StateErrors | None
    station: StationParams = field(repr=False)
    within: dict[str, bool]
    capture: Capture
    nfz_min_clearance_m: float
    docked: bool
    message: str

    @property
    def tolerances(self) -> dict[str, float]:
        """:func:`tolerances_of` the station."""
        return tolerances_of(self.station)

    @classmethod
    def not_flown(cls, station: StationParams, message: str) -> DockingVerdict:
        """The verdict of an approach that never started (e.g. the planner failed)."""
        return cls(
            arrived=False,
            t_s=math.nan,
            state=np.full(12, math.nan),
            errors=None,
            station=station,
            within={},
            capture=NO_CAPTURE,
            nfz_min_clearance_m=math.nan,
            docked=False,
            message=message,
        )


def judge_docking(
    t: Array,
    states: Array,
    arrival: Arrival | None,
    target: Array,
    *,
    station: StationParams,
    dock: Array,
    arrival_heading_rad: float,
    nose_x_m: float,
    no_fly_zones: Sequence[NoFlyZone] = (),
    reason: str = "",
    station_velocity: Array | None = None,
) -> DockingVerdict:
    """The :class:`DockingVerdict` of a flown state history.

    Parameters
    ----------
    t : (K,) times of the history (s).
    states : (K, >=12) 6-DoF states (extra columns, e.g. thruster states, are ignored).
    arrival : the origin's crossing of the mouth plane, as detected while stepping (None: none).
    target : X(tf) (7,) [x_d, y_d, z_d, psi_f, u_f, 0, 0] (u_f NaN when unknown).
    station : tolerances (3-52) and funnel geometry (R_d, alpha_d).
    dock, arrival_heading_rad : the station's position (3,) and the funnel axis's heading.
    nose_x_m : the nose's distance ahead of the origin on the body x axis.
    no_fly_zones : the spheres the path must stay out of.
    reason : why the run ended (divergence, timeout, no arrival); the message then.
    station_velocity : (3,) a moving station's velocity (docs/design.md §17): the arrival and
        the capture are judged in its frame, positions relative to it (``dock`` and the
        target's position are then its position at t = 0; the target surge is the one through
        the water, u_f + (v - c) . a); the no-fly zones stay where they are.
    """
    states = np.asarray(states)[:, :12]
    ground = states
    if arrival is not None:
        t_s, state = arrival.t_s, arrival.state
    else:
        finite = np.nonzero(np.all(np.isfinite(states), axis=1))[0]
        t_s, state = float(t[-1]), states[finite[-1] if finite.size else -1]
    if station_velocity is not None:
        v = np.asarray(station_velocity, dtype=float)
        states = states.copy()
        states[:, :3] -= np.asarray(t, dtype=float)[:, None] * v
        state = np.array(state, dtype=float)
        state[:3] -= t_s * v
    errors = StateErrors.between(reduced_state(state), target)
    within = enabling_conditions(errors, station)
    axis = np.array([math.cos(arrival_heading_rad), math.sin(arrival_heading_rad), 0.0])
    capture = capture_check(
        states, t, dock, axis, nose_x_m, station.mouth_radius_m, 0.5 * station.entrance_angle_rad
    )
    clearance = nfz_min_clearance(ground[:, :3], no_fly_zones)
    arrived = arrival is not None
    docked = arrived and all(within.values()) and capture.captured and clearance >= 0.0
    message = reason
    if not message:
        failed = ([] if arrived else ["no arrival"]) + [k for k, ok in within.items() if not ok]
        if not capture.captured:
            failed.append("capture")
        if clearance < 0.0:
            failed.append("no-fly zone entered")
        message = "docked" if docked else "not docked: " + ", ".join(failed)
        if math.isnan(target[4]):
            message += " (free arrival surge and no plan received: surge not judged)"
    return DockingVerdict(
        arrived=arrived,
        t_s=t_s,
        state=np.asarray(state, dtype=float),
        errors=errors,
        station=station,
        within=within,
        capture=capture,
        nfz_min_clearance_m=clearance,
        docked=docked,
        message=message,
    )
