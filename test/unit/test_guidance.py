"""Tests of auv_dock_guidance.core.guidance: reference interpolation and the traveling waypoint
(thesis 3.4, 4.6.2) against analytic geometry: a straight line and a helix (constant turn and
descent), whose sphere intersections are known in closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from auv_dock_guidance.core.config import VehicleParams, load_vehicle
from auv_dock_guidance.core.guidance import ReferencePath, TravelingWaypoint
from auv_dock_guidance.core.model import Current, equilibrium_thrust
from auv_dock_guidance.core.result import TrajectoryResult

L = 1.0
STEP = 0.05


@pytest.fixture(scope="module")
def vehicle() -> VehicleParams:
    return load_vehicle("flinders_auv")


def line_nodes(
    vehicle: VehicleParams,
    heading: float = 0.3,
    surge: float = 0.5,
    tf: float = 40.0,
    dt: float = 2.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Level straight run in still water, nodes every ``dt`` (multiples of STEP)."""
    t = np.arange(0.0, tf + 1e-9, dt)
    x = np.zeros((t.size, 7))
    x[:, 0] = 10.0 + surge * t * math.cos(heading)
    x[:, 1] = -5.0 + surge * t * math.sin(heading)
    x[:, 2] = 4.0
    x[:, 3] = heading
    x[:, 4] = surge
    u = np.tile(equilibrium_thrust(surge, 0.0, 0.0, vehicle), (t.size, 1))
    return t, x, u


HELIX = dict(surge=0.5, rate=0.1, heave=0.05, psi0=0.2)  # turn radius u / r = 5 m


def helix_state(t: np.ndarray) -> np.ndarray:
    """Constant surge, yaw rate and heave from the origin: the exact solution of (3-18)."""
    u, r, w, psi0 = HELIX["surge"], HELIX["rate"], HELIX["heave"], HELIX["psi0"]
    psi = psi0 + r * t
    x = np.zeros((np.size(t), 7))
    x[:, 0] = (u / r) * (np.sin(psi) - math.sin(psi0))
    x[:, 1] = -(u / r) * (np.cos(psi) - math.cos(psi0))
    x[:, 2] = 2.0 + w * t
    x[:, 3] = psi
    x[:, 4:7] = [u, w, r]
    return x


def helix_path(vehicle: VehicleParams, tf: float = 40.0) -> ReferencePath:
    t = np.arange(0.0, tf + 1e-9, 0.5)
    x = helix_state(t)
    u = np.tile(
        equilibrium_thrust(HELIX["surge"], HELIX["heave"], HELIX["rate"], vehicle), (t.size, 1)
    )
    return ReferencePath(t, x, u, vehicle=vehicle, current=Current(), step_s=STEP, extension_m=5.0)


def on_helix_distance(points: np.ndarray) -> np.ndarray:
    """Distance of points from the helix's cylinder (radius u / r about its axis)."""
    u, r, psi0 = HELIX["surge"], HELIX["rate"], HELIX["psi0"]
    R = u / r
    centre = np.array([-R * math.sin(psi0), R * math.cos(psi0)])
    return np.abs(np.hypot(points[:, 0] - centre[0], points[:, 1] - centre[1]) - R)


# -------------------------------------------------------------------------------------------------
# Interpolation
# -------------------------------------------------------------------------------------------------


def test_interpolation_reproduces_the_nodes(vehicle: VehicleParams) -> None:
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 30.0 + 1e-9, 1.5)  # on the grid: every 30th row is a node
    x = rng.normal(size=(t.size, 7))
    u = rng.normal(size=(t.size, 3))
    path = ReferencePath(t, x, u, vehicle=vehicle, current=Current(), step_s=STEP, extension_m=0.0)
    assert path.step_s == pytest.approx(STEP)
    for k, tk in enumerate(t):
        np.testing.assert_allclose(path.state_at_time(tk), x[k], atol=1e-12)
        np.testing.assert_allclose(path.thrust_at_time(tk), u[k], atol=1e-12)
    assert len(path) == path.plan_end_index + 1 == round(30.0 / STEP) + 1


def test_interpolation_between_nodes_is_smooth_and_thrust_stays_in_range(
    vehicle: VehicleParams,
) -> None:
    t = np.arange(0.0, 40.0 + 1e-9, 0.5)
    x = helix_state(t)
    u = np.column_stack(
        [np.sin(t), np.sign(np.sin(0.3 * t)), np.cos(t)]
    )  # kinks: spline would ring
    path = ReferencePath(t, x, u, vehicle=vehicle, current=Current(), step_s=STEP, extension_m=0.0)
    tau = np.arange(len(path)) * path.step_s
    # cubic spline of the exact helix states, nodes every 0.5 s: error << 1 mm
    np.testing.assert_allclose(path.states, helix_state(tau), atol=1e-5)
    assert path.thrusts.min(axis=0) == pytest.approx(u.min(axis=0), abs=1e-12)
    assert np.all(path.thrusts.max(axis=0) <= u.max(axis=0) + 1e-12)  # PCHIP: no overshoot


def test_sampler_is_used_when_given(vehicle: VehicleParams) -> None:
    t = np.array([0.0, 20.0, 40.0])  # too few nodes for a helix spline
    x = helix_state(t)
    u = np.zeros((3, 3))

    def sample(tt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return helix_state(tt), np.zeros((np.size(tt), 3))

    result = TrajectoryResult(True, "ok", "", "test", t, x, u, 0.0, 0.0, 0, 0, sample=sample)
    path = ReferencePath.from_result(
        result, vehicle=vehicle, current=Current(), step_s=STEP, extension_m=0.0
    )
    tau = np.arange(len(path)) * path.step_s
    np.testing.assert_allclose(path.states, helix_state(tau), atol=1e-12)


def test_bad_references_are_rejected(vehicle: VehicleParams) -> None:
    t, x, u = line_nodes(vehicle)
    kw = dict(vehicle=vehicle, current=Current(), step_s=STEP, extension_m=1.0)
    with pytest.raises(ValueError, match="increasing"):
        ReferencePath(t[::-1], x, u, **kw)
    with pytest.raises(ValueError, match="non-finite"):
        ReferencePath(t, np.where(x == x[3, 0], np.nan, x), u, **kw)
    with pytest.raises(ValueError, match="N >= 2"):
        ReferencePath(t, x[:, :6], u, **kw)


# -------------------------------------------------------------------------------------------------
# Traveling waypoint
# -------------------------------------------------------------------------------------------------


def test_waypoint_on_a_straight_line(vehicle: VehicleParams) -> None:
    heading = 0.3
    t, x, u = line_nodes(vehicle, heading=heading)
    path = ReferencePath(t, x, u, vehicle=vehicle, current=Current(), step_s=STEP, extension_m=3.0)
    guide = TravelingWaypoint(path, L, 5.0)
    e = np.array([math.cos(heading), math.sin(heading), 0.0])
    n = np.array([-math.sin(heading), math.cos(heading), 0.0])
    start = x[0, :3]
    previous = -1.0
    for s in np.linspace(0.0, 15.0, 61):
        for d in (0.0, 0.3, 0.6):  # cross-track offsets inside the sphere
            guide.reset()
            p = start + s * e + d * n
            fix = guide.update(p, s / 0.5)
            assert np.linalg.norm(fix.waypoint - p) == pytest.approx(L, abs=1e-9)
            assert fix.cross_track_m == pytest.approx(d, abs=1e-9)
            along = float(np.dot(fix.waypoint - start, e))
            assert along == pytest.approx(s + math.sqrt(L * L - d * d), abs=1e-9)  # ahead
            assert abs(float(np.dot(fix.waypoint - start, n))) < 1e-9  # on the line
            assert fix.schedule_error_m == pytest.approx(0.0, abs=1e-9)
        assert along > previous
        previous = along


def test_waypoint_on_a_helix_is_on_the_sphere_ahead_and_monotone(vehicle: VehicleParams) -> None:
    path = helix_path(vehicle)
    guide = TravelingWaypoint(path, L, 5.0)
    tau = np.arange(0.0, 38.0, 0.05)
    states = helix_state(tau)
    # a vehicle wandering smoothly about the path (up to 0.3 m; white noise would make it step
    # back, and the monotone waypoint would then stay put inside the sphere)
    offsets = 0.3 * np.column_stack([np.sin(0.2 * tau), np.cos(0.13 * tau), np.sin(0.07 * tau)])
    arcs, waypoints = [], []
    for k, tk in enumerate(tau):
        p = states[k, :3] + offsets[k]
        fix = guide.update(p, tk)
        assert np.linalg.norm(fix.waypoint - p) == pytest.approx(L, abs=1e-9)
        assert fix.waypoint_index > fix.closest_index
        arcs.append(path.arc_at_index(fix.waypoint_index))
        waypoints.append(fix.waypoint)
    assert np.all(np.diff(arcs) >= 0.0)  # monotone progress
    assert on_helix_distance(np.array(waypoints)).max() < 1e-4  # on the helix (polyline sagitta)
    # On the path: the waypoint is the helix point at turn angle th ahead, where the horizontal
    # chord 2 R sin(th / 2) and the depth change h R th make a 3-D chord of length L.
    guide.reset()
    fix = guide.update(helix_state(np.array([10.0]))[0, :3], 10.0)
    R = HELIX["surge"] / HELIX["rate"]
    h = HELIX["heave"] / HELIX["surge"]  # depth change per metre of arc
    th = brentq(lambda a: (2 * R * math.sin(a / 2)) ** 2 + (h * R * a) ** 2 - L * L, 1e-6, 1.0)
    tau_wp = fix.waypoint_index * path.step_s
    assert tau_wp == pytest.approx(10.0 + th / HELIX["rate"], abs=2e-3)


def test_past_the_end_the_waypoint_runs_along_the_dock_axis(vehicle: VehicleParams) -> None:
    heading = 0.3
    t, x, u = line_nodes(vehicle, heading=heading)
    for dock_heading in (None, 0.5):
        path = ReferencePath(
            t,
            x,
            u,
            vehicle=vehicle,
            current=Current(0.1, -0.2),
            step_s=STEP,
            extension_m=4.0,
            dock_heading_rad=dock_heading,
        )
        axis_heading = heading if dock_heading is None else dock_heading
        axis = np.array([math.cos(axis_heading), math.sin(axis_heading), 0.0])
        end = x[-1, :3]
        guide = TravelingWaypoint(path, L, 5.0)
        fix = guide.update(end, t[-1])
        np.testing.assert_allclose(fix.waypoint, end + L * axis, atol=1e-9)
        ref = path.row(fix.waypoint_index)
        assert ref[3] == pytest.approx(axis_heading) and ref[4] == pytest.approx(0.5)
        np.testing.assert_allclose(ref[5:7], 0.0)
        np.testing.assert_allclose(ref[7:10], equilibrium_thrust(0.5, 0.0, 0.0, vehicle))
        assert path.length_m - path.arc_m[path.plan_end_index] == pytest.approx(4.0, abs=0.05)
        # the extension's clock: ground speed along the axis = surge + current on the axis
        v_axis = 0.5 + 0.1 * axis[0] - 0.2 * axis[1]
        k = path.plan_end_index
        assert (path.arc_m[k + 10] - path.arc_m[k]) / (10 * path.step_s) == pytest.approx(v_axis)
        # beyond the extension the waypoint stops at the last row
        fix = guide.update(end + 10.0 * axis, t[-1] + 30.0)
        assert fix.waypoint_index == pytest.approx(len(path) - 1)


def test_far_from_the_path_the_waypoint_is_closest_point_plus_lookahead(
    vehicle: VehicleParams,
) -> None:
    heading = 0.3
    t, x, u = line_nodes(vehicle, heading=heading)
    path = ReferencePath(t, x, u, vehicle=vehicle, current=Current(), step_s=STEP, extension_m=0.0)
    e = np.array([math.cos(heading), math.sin(heading), 0.0])
    n = np.array([-math.sin(heading), math.cos(heading), 0.0])
    for d in (1.0, 1.5, 3.0):
        guide = TravelingWaypoint(path, L, 5.0)
        p = x[0, :3] + 5.0 * e + d * n
        fix = guide.update(p, 10.0)
        np.testing.assert_allclose(fix.closest, x[0, :3] + 5.0 * e, atol=1e-9)
        np.testing.assert_allclose(fix.waypoint, x[0, :3] + (5.0 + L) * e, atol=1e-9)
        assert fix.cross_track_m == pytest.approx(d)


def test_waypoint_is_continuous_in_the_vehicle_position(vehicle: VehicleParams) -> None:
    """Sweeping the cross-track offset through the blend (0.786 L) and the sphere's miss (L)."""
    heading = 0.3
    t, x, u = line_nodes(vehicle, heading=heading)
    path = ReferencePath(t, x, u, vehicle=vehicle, current=Current(), step_s=STEP, extension_m=0.0)
    n = np.array([-math.sin(heading), math.cos(heading), 0.0])
    offsets = np.linspace(0.0, 1.5, 1501)  # 1 mm steps
    wps = []
    for d in offsets:
        guide = TravelingWaypoint(path, L, 5.0)
        wps.append(guide.update(x[10, :3] + d * n, t[10]).waypoint)
    jumps = np.linalg.norm(np.diff(np.array(wps), axis=0), axis=1)
    assert jumps.max() < 0.01  # no jump: <= a few mm per mm of offset


def test_progress_never_goes_back(vehicle: VehicleParams) -> None:
    t, x, u = line_nodes(vehicle)
    path = ReferencePath(t, x, u, vehicle=vehicle, current=Current(), step_s=STEP, extension_m=0.0)
    guide = TravelingWaypoint(path, L, 5.0)
    ahead = guide.update(x[5, :3], t[5])
    behind = guide.update(x[2, :3], t[2])  # the vehicle jumps back 3 m
    assert behind.waypoint_index >= ahead.waypoint_index
    assert behind.closest_index >= ahead.closest_index
    with pytest.raises(ValueError):
        TravelingWaypoint(path, 2.0, 1.0)


def test_a_jump_ahead_keeps_the_waypoint_on_the_sphere(vehicle: VehicleParams) -> None:
    """An estimate that jumps 3 m forward (e.g. a navigation reset) still gets the sphere exit
    ahead of it, not a waypoint at its own position."""
    t, x, u = line_nodes(vehicle)
    path = ReferencePath(t, x, u, vehicle=vehicle, current=Current(), step_s=STEP, extension_m=0.0)
    guide = TravelingWaypoint(path, L, 5.0)
    guide.update(x[2, :3], t[2])
    p = x[5, :3]
    fix = guide.update(p, t[5])
    assert np.linalg.norm(fix.waypoint - p) == pytest.approx(L, abs=1e-9)
    assert path.arc_at_index(fix.waypoint_index) > path.arc_at_index(fix.closest_index)
