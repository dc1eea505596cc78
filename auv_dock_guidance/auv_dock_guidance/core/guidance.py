"""Reference interpolation and the traveling waypoint (thesis 3.4, Fig. 3.3; docs/design.md §10).

The thesis's SITLSP passes the generator's few, unevenly spaced nodes through an *Interpolator* that
produces M evenly spaced nodes X(t_j) at the controller's rate, and a *Traveling WP* block that puts a
synthetic waypoint X^ref(t_k) one metre ahead of the estimated position X^(t_k): the intersection of a
1 m sphere around the vehicle with the interpolated path (3.4). Because that waypoint leads the
reference by about 2 s, the final approach leg is extended along the dock centreline so the waypoint
can run past the end (4.6.2).

:class:`ReferencePath` does the interpolation once: the plan is resampled on a uniform time grid
(``step_s``) with scipy splines (or the generator's own sampler), the final leg is appended along the
arrival heading on the same grid, and everything a per-call query needs (positions, arc length, states,
thrusts, the model's damping at the reference velocities) is stored as dense arrays.
:class:`TravelingWaypoint` answers one query per control step by a local search that starts from the
previous answer, so progress along the path is monotone and the cost does not grow with the plan.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline, PchipInterpolator

from .config import VehicleParams
from .model import Current, equilibrium_thrust, hydrodynamic_forces
from .result import Sampler, TrajectoryResult

__all__ = ["ReferencePath", "TravelingWaypoint", "WaypointFix"]

#: Slowest along-axis ground speed used to lay the final-leg extension out in time (m/s).
_MIN_EXTENSION_SPEED_M_S = 0.05


class ReferencePath:
    """A reference trajectory resampled once on a uniform time grid, final leg extended.

    Rows ``k = 0 .. K-1`` hold the reference at plan times ``tau_k = k * step_s`` (seconds from the
    plan start; absolute time ``t0 + tau_k``). Rows up to :attr:`plan_end_index` come from the plan;
    the rows after it continue from the arrival state along ``dock_heading_rad`` at the arrival surge,
    level (w = 0, r = 0), with the equilibrium thrust of that surge ((4-8)); their ground speed along
    the axis is the surge plus the current's component on the axis.

    Interpolation between the plan's nodes: the generator's ``sampler`` when given (its own
    accuracy, e.g. IDVD's reference functions); otherwise a not-a-knot ``CubicSpline`` of the states
    (heading unwrapped first) and a shape-preserving ``PchipInterpolator`` of the thrusts, which never
    leaves the range of the node thrusts (so it cannot invent a bound violation).

    Parameters
    ----------
    t : (N,) node times (s), strictly increasing; the table starts at t[0] (plan time
        ``tau = t - t[0]``, and :attr:`time_offset_s` keeps t[0]).
    x : (N, 7) states [x, y, z, psi, u, w, r] (m, m, m, rad, m/s, m/s, rad/s), NED.
    u : (N, 3) thrusts [Tu, Tw, Tr] (N, N, N m).
    vehicle, current : reduced-model parameters (3-18)-(3-21), for the damping table and the
        extension's timing.
    step_s : grid step (s), > 0.
    extension_m : length of the final-leg extension (m), >= 0.
    dock_heading_rad : heading of the extension (the funnel axis the vehicle arrives along); None for
        the reference's final heading.
    sampler : ``sample(t) -> (x, u)`` evaluating the plan densely (``TrajectoryResult.sample``).
    station_velocity : (3,) a moving station's velocity (docs/design.md §17): the extension then
        also moves with its component across the axis, so it stays on the axis of the station
        (along the axis the station's motion only changes when the vehicle meets it).

    Raises
    ------
    ValueError
        Bad shapes, non-finite values, fewer than 2 nodes, or non-increasing times.
    """

    def __init__(
        self,
        t: NDArray[np.float64],
        x: NDArray[np.float64],
        u: NDArray[np.float64],
        *,
        vehicle: VehicleParams,
        current: Current,
        step_s: float,
        extension_m: float,
        dock_heading_rad: float | None = None,
        sampler: Sampler | None = None,
        station_velocity: NDArray[np.float64] | None = None,
    ) -> None:
        t = np.asarray(t, dtype=float).ravel()
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        if t.size < 2 or x.shape != (t.size, 7) or u.shape != (t.size, 3):
            raise ValueError(
                f"reference needs t (N,), x (N, 7), u (N, 3) with N >= 2; got "
                f"{t.shape}, {x.shape}, {u.shape}"
            )
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x)) and np.all(np.isfinite(u))):
            raise ValueError("reference contains non-finite values")
        if np.any(np.diff(t) <= 0.0):
            raise ValueError("reference times must be strictly increasing")
        if not step_s > 0.0 or not extension_m >= 0.0:
            raise ValueError(f"need step_s > 0 and extension_m >= 0, got {step_s}, {extension_m}")
        offset = float(t[0])
        t = t - offset
        tf = float(t[-1])
        n_plan = max(int(math.ceil(tf / step_s - 1e-9)), 1)
        step = tf / n_plan  # the grid ends exactly at tf
        tau = np.arange(n_plan + 1, dtype=np.float64) * step
        if sampler is not None:
            xs, us = sampler(tau + offset)
            xs = np.array(xs, dtype=float)
            us = np.array(us, dtype=float)
        else:
            x = x.copy()
            x[:, 3] = np.unwrap(x[:, 3])
            xs = CubicSpline(t, x, axis=0)(tau)
            us = PchipInterpolator(t, u, axis=0)(tau)

        final = xs[-1]
        heading = (
            float(final[3])
            if dock_heading_rad is None
            else (
                float(final[3])
                + math.remainder(float(dock_heading_rad) - float(final[3]), 2 * math.pi)
            )
        )
        axis = np.array([math.cos(heading), math.sin(heading), 0.0])
        surge_f = float(final[4])
        ground = surge_f + current.north * axis[0] + current.east * axis[1]
        speed = max(ground, _MIN_EXTENSION_SPEED_M_S)
        n_ext = int(math.ceil(extension_m / (speed * step) - 1e-9)) if extension_m > 0 else 0
        j = np.arange(1, n_ext + 1, dtype=float)[:, None]
        x_ext = np.empty((n_ext, 7))
        across = np.zeros(3)
        if station_velocity is not None:  # the axis line of a moving station moves across itself
            v = np.asarray(station_velocity, dtype=float).reshape(3)
            across = v - float(v[0] * axis[0] + v[1] * axis[1]) * axis
            across[2] = 0.0
        x_ext[:, 0:3] = final[0:3] + j * step * (speed * axis + across)
        x_ext[:, 3] = heading
        x_ext[:, 4] = surge_f
        x_ext[:, 5:7] = 0.0
        u_ext = np.tile(equilibrium_thrust(surge_f, 0.0, 0.0, vehicle), (n_ext, 1))

        self.step_s: float = step
        #: t[0] of the nodes: row k is node time ``time_offset_s + k * step_s``.
        self.time_offset_s: float = offset
        self.plan_end_index: int = n_plan
        self.tf: float = tf
        self.dock_heading_rad: float = heading
        self.times: NDArray[np.float64] = np.arange(n_plan + 1 + n_ext, dtype=np.float64) * step
        self.states: NDArray[np.float64] = np.vstack([xs, x_ext])
        self.thrusts: NDArray[np.float64] = np.vstack([us, u_ext])
        self.positions: NDArray[np.float64] = np.ascontiguousarray(self.states[:, 0:3])
        seg = np.linalg.norm(np.diff(self.positions, axis=0), axis=1)
        self.arc_m: NDArray[np.float64] = np.concatenate([[0.0], np.cumsum(seg)])
        fx, fz, fn = hydrodynamic_forces(
            self.states[:, 4], self.states[:, 5], self.states[:, 6], vehicle
        )
        #: (K, 3) damping forces (3-19)/(3-21) at the reference velocities (N, N, N m).
        self.damping: NDArray[np.float64] = np.column_stack([fx, fz, fn])
        #: (K, 13) [states, thrusts, damping] for one-shot row interpolation.
        self.table: NDArray[np.float64] = np.hstack([self.states, self.thrusts, self.damping])
        self._n = int(self.times.size)
        self._last = float(self._n - 1)
        self._arc_list: list[float] = self.arc_m.tolist()
        self._rows: list[list[float]] = self.table.tolist()

    @classmethod
    def from_result(
        cls,
        result: TrajectoryResult,
        *,
        vehicle: VehicleParams,
        current: Current,
        step_s: float,
        extension_m: float,
        dock_heading_rad: float | None = None,
        station_velocity: NDArray[np.float64] | None = None,
    ) -> ReferencePath:
        """The path of a generator's result, sampled with its own ``sample`` when it has one."""
        return cls(
            result.t,
            result.x,
            result.u,
            vehicle=vehicle,
            current=current,
            step_s=step_s,
            extension_m=extension_m,
            dock_heading_rad=dock_heading_rad,
            sampler=result.sample,
            station_velocity=station_velocity,
        )

    def __len__(self) -> int:
        return self._n

    @property
    def length_m(self) -> float:
        """Arc length of the whole table, extension included (m)."""
        return float(self.arc_m[-1])

    def index_of_time(self, tau: float) -> float:
        """Fractional row index of plan time ``tau`` (s), clamped to the table."""
        i = tau / self.step_s
        return 0.0 if i <= 0.0 else (i if i < self._last else self._last)

    def row_values(self, index: float) -> list[float]:
        """The 13 values [state (7), thrust (3), damping (3)] at a fractional row index, linearly
        interpolated (clamped to the table); plain floats for the per-call hot path."""
        k = int(index)
        if k > self._n - 2:
            k = self._n - 2
        a = index - k
        r0, r1 = self._rows[k], self._rows[k + 1]
        return [x0 + a * (x1 - x0) for x0, x1 in zip(r0, r1)]

    def row(self, index: float) -> NDArray[np.float64]:
        """:meth:`row_values` as a (13,) array."""
        return np.array(self.row_values(index))

    def state_at_time(self, tau: float) -> NDArray[np.float64]:
        """(7,) reference state at plan time ``tau`` (s), clamped to the table."""
        return self.row(self.index_of_time(tau))[0:7]

    def thrust_at_time(self, tau: float) -> NDArray[np.float64]:
        """(3,) reference thrust at plan time ``tau`` (s), clamped to the table."""
        return self.row(self.index_of_time(tau))[7:10]

    def arc_at_index(self, index: float) -> float:
        """Arc length (m) at a fractional index."""
        k = int(index)
        if k > self._n - 2:
            k = self._n - 2
        s = self._arc_list
        return s[k] + (index - k) * (s[k + 1] - s[k])

    def index_at_arc(self, arc: float) -> float:
        """Fractional index of arc length ``arc`` (m), clamped to the table."""
        s = self.arc_m
        if arc <= 0.0:
            return 0.0
        if arc >= s[-1]:
            return self._last
        k = int(np.searchsorted(s, arc, side="right")) - 1
        ds = float(s[k + 1] - s[k])
        return k + ((arc - float(s[k])) / ds if ds > 0.0 else 0.0)


class WaypointFix(NamedTuple):
    """One traveling-waypoint answer.

    Attributes
    ----------
    waypoint : (3,) the traveling waypoint (NED, m).
    waypoint_index : fractional row of the waypoint in the :class:`ReferencePath` table.
    closest : (3,) the point of the path nearest the vehicle (inside the local search window).
    closest_index : its fractional row.
    cross_track_m : distance from the vehicle to ``closest`` (m).
    schedule_error_m : arc length of ``closest`` minus that of the reference at the current plan
        time (m): > 0 ahead of the plan's timing, < 0 behind.
    """

    waypoint: NDArray[np.float64]
    waypoint_index: float
    closest: NDArray[np.float64]
    closest_index: float
    cross_track_m: float
    schedule_error_m: float


class TravelingWaypoint:
    """Traveling-waypoint guidance (thesis 3.4): the waypoint is where a sphere of radius
    ``lookahead_m`` around the estimated position leaves the reference path, ahead of the vehicle.

    Progress is monotone: neither the closest point nor the waypoint ever moves back along the path.
    Each :meth:`update` starts from the previous answer: the closest point by descent over the rows
    (a few steps per control period), the sphere exit by walking on from the previous exit. The first
    call, and any call that finds the vehicle farther than L from the path, searches
    ``search_window_m`` of path at once (around the plan-time point on the first call, ahead of the
    previous closest point otherwise) so that a distant vehicle is not misled by a local minimum.

    Rules, with d the distance to the path and s_c the arc length of the closest point:

    * d < L: the sphere's exit point ahead of the closest point; if that is closer than
      s_c + d^2 / L, the point at that arc length (this blend keeps the waypoint continuous at d = L;
      on a straight path it only acts for d > 0.786 L, where sqrt(L^2 - d^2) < d^2 / L);
    * d >= L (the sphere misses the path): the point at arc length s_c + L ("closest point plus
      lookahead");
    * past the end of the table the waypoint stops at its last point.

    Parameters
    ----------
    path : the reference.
    lookahead_m : sphere radius L (m), > 0 (thesis: 1 m, about 80 % of the vehicle length).
    search_window_m : arc length searched at once (m); must exceed ``lookahead_m`` (3-5 L is ample
        for turn radii above L).
    """

    def __init__(self, path: ReferencePath, lookahead_m: float, search_window_m: float) -> None:
        if not lookahead_m > 0.0 or not search_window_m > lookahead_m:
            raise ValueError(
                f"need 0 < lookahead_m < search_window_m, got {lookahead_m}, {search_window_m}"
            )
        self.path = path
        self.lookahead_m = float(lookahead_m)
        self.search_window_m = float(search_window_m)
        self._pts: list[list[float]] = path.positions.tolist()
        self._arc: list[float] = path.arc_m.tolist()
        self._n = len(path)
        self.reset()

    def reset(self) -> None:
        """Forget the progress: the next update searches around the plan-time point again."""
        self._base: int | None = None  # first row of the segment of the last closest point
        self._exit = 1  # last row of the segment of the last sphere exit
        self._closest = 0.0  # fractional row of the last closest point
        self._waypoint_arc = 0.0

    # -- helpers on plain floats (numpy per-element access is slower than lists here) ---------
    def _d2(self, k: int, px: float, py: float, pz: float) -> float:
        qx, qy, qz = self._pts[k]
        return (qx - px) ** 2 + (qy - py) ** 2 + (qz - pz) ** 2

    def _window_nearest(self, lo: int, position: NDArray[np.float64]) -> int:
        """Nearest row in ``search_window_m`` of path from row ``lo`` (vectorised)."""
        arc = self.path.arc_m
        hi = int(np.searchsorted(arc, arc[lo] + self.search_window_m, side="right")) + 1
        hi = min(max(hi, lo + 2), self._n)
        diff = self.path.positions[lo:hi] - position
        return lo + int(np.argmin(np.einsum("ij,ij->i", diff, diff)))

    def _descend(self, k: int, px: float, py: float, pz: float) -> int:
        """Walk forward from row ``k`` while the rows get no farther from the vehicle."""
        last = self._n - 1
        limit = self._arc[k] + self.search_window_m
        dk = self._d2(k, px, py, pz)
        while k < last:
            dn = self._d2(k + 1, px, py, pz)
            if dn > dk or self._arc[k + 1] > limit:
                break
            k, dk = k + 1, dn
        return k

    def _project(
        self, j: int, first: int, px: float, py: float, pz: float
    ) -> tuple[float, int, float, float, float, float]:
        """(d^2, a, alpha, closest x, y, z) on segments (j-1, j) and (j, j+1), none before ``first``."""
        best = (math.inf, first, 0.0, px, py, pz)
        pts = self._pts
        for a in (j - 1, j):
            if a < first or a + 1 >= self._n:
                continue
            ax, ay, az = pts[a]
            bx, by, bz = pts[a + 1]
            dx, dy, dz = bx - ax, by - ay, bz - az
            dd = dx * dx + dy * dy + dz * dz
            al = 0.0
            if dd > 0.0:
                al = min(max(((px - ax) * dx + (py - ay) * dy + (pz - az) * dz) / dd, 0.0), 1.0)
            qx, qy, qz = ax + al * dx, ay + al * dy, az + al * dz
            dist2 = (qx - px) ** 2 + (qy - py) ** 2 + (qz - pz) ** 2
            if dist2 < best[0]:
                best = (dist2, a, al, qx, qy, qz)
        return best

    def _sphere_exit(self, start: int, s_c: float, px: float, py: float, pz: float) -> float:
        """Fractional row where the path first leaves the sphere at or after row ``start`` (whose
        predecessor must be inside), or -1 if it does not within the search window."""
        pts, arc = self._pts, self._arc
        L2 = self.lookahead_m**2
        limit = s_c + self.search_window_m
        m = max(start, 1)
        if self._d2(m - 1, px, py, pz) >= L2:
            return -1.0
        while m < self._n and self._d2(m, px, py, pz) < L2:
            if arc[m] > limit:
                return -1.0
            m += 1
        if m >= self._n:
            return -1.0
        ax, ay, az = pts[m - 1]
        bx, by, bz = pts[m]
        fx, fy, fz = ax - px, ay - py, az - pz
        dx, dy, dz = bx - ax, by - ay, bz - az
        qa = dx * dx + dy * dy + dz * dz
        qb = 2.0 * (fx * dx + fy * dy + fz * dz)
        qc = fx * fx + fy * fy + fz * fz - L2  # < 0: row m - 1 is inside
        root = (-qb + math.sqrt(max(qb * qb - 4.0 * qa * qc, 0.0))) / (2.0 * qa) if qa > 0 else 0.0
        self._exit = m
        return m - 1 + min(max(root, 0.0), 1.0)

    def update(self, position: NDArray[np.float64], tau: float) -> WaypointFix:
        """The waypoint for the vehicle at ``position`` (3,) (NED, m) at plan time ``tau`` (s)."""
        path = self.path
        L = self.lookahead_m
        px, py, pz = position.tolist()
        s_now = path.arc_at_index(path.index_of_time(tau))
        if self._base is None:
            lo = int(np.searchsorted(path.arc_m, s_now - 0.5 * self.search_window_m, side="left"))
            first = min(max(lo - 1, 0), self._n - 2)
            best = self._project(self._window_nearest(first, position), first, px, py, pz)
        else:
            first = self._base
            best = self._project(self._descend(first, px, py, pz), first, px, py, pz)
            if best[0] >= L * L:  # far from the path: search the window at once
                wide = self._project(self._window_nearest(first, position), first, px, py, pz)
                if wide[0] < best[0]:
                    best = wide
        dist2, a, al, cx, cy, cz = best
        if a + al < self._closest:  # monotone: stay at the previous closest point
            a = min(int(self._closest), self._n - 2)
            al = self._closest - a
            (ax, ay, az), (bx, by, bz) = self._pts[a], self._pts[a + 1]
            cx, cy, cz = ax + al * (bx - ax), ay + al * (by - ay), az + al * (bz - az)
            dist2 = (cx - px) ** 2 + (cy - py) ** 2 + (cz - pz) ** 2
        d = math.sqrt(dist2)
        self._base = a
        self._closest = a + al
        arc = self._arc
        s_c = arc[a] + al * (arc[a + 1] - arc[a])

        wp_index = -1.0
        if d < L:
            wp_index = self._sphere_exit(max(a + 1, self._exit), s_c, px, py, pz)
            target = s_c + dist2 / L
        else:
            target = s_c + L
        s_wp = path.arc_at_index(wp_index) if wp_index >= 0.0 else -math.inf
        if s_wp < target:
            s_wp, wp_index = target, -1.0
        if s_wp < self._waypoint_arc:  # monotone progress
            s_wp, wp_index = self._waypoint_arc, -1.0
        if wp_index < 0.0:
            wp_index = path.index_at_arc(s_wp)
            s_wp = path.arc_at_index(wp_index)  # clamped at the end of the table
            self._exit = max(self._exit, min(int(wp_index) + 1, self._n - 1))
        self._waypoint_arc = s_wp
        k = min(int(wp_index), self._n - 2)
        f = wp_index - k
        (ax, ay, az), (bx, by, bz) = self._pts[k], self._pts[k + 1]
        waypoint = np.array([ax + f * (bx - ax), ay + f * (by - ay), az + f * (bz - az)])
        return WaypointFix(
            waypoint=waypoint,
            waypoint_index=wp_index,
            closest=np.array([cx, cy, cz]),
            closest_index=a + al,
            cross_track_m=d,
            schedule_error_m=s_c - s_now,
        )
