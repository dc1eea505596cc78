"""Observability message builders (auv_dock_guidance/nodes/observability.py): diagnostic value
formatting and levels, the scene's markers in map ENU (funnel geometry, axis, no-fly spheres,
plan), stable ids with namespace-scoped clears, and CDR serialisation of both messages."""

from __future__ import annotations

import math

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.serialization import deserialize_message, serialize_message
from visualization_msgs.msg import Marker, MarkerArray

from auv_dock_guidance.core.config import load_scenario, load_station
from auv_dock_guidance.nodes.observability import (
    DELETE_ALL_ID,
    FUNNEL_GENERATORS,
    NS_FUNNEL,
    NS_FUNNEL_AXIS,
    NS_NO_FLY_ZONES,
    NS_PLAN,
    SCENE_NAMESPACES,
    diagnostic_array,
    diagnostic_status,
    format_value,
    scene_markers,
)

STATION_NED = np.array([180.0, 70.0, 11.0])
STATION_ENU = np.array([70.0, 180.0, -11.0])
HEADING = math.radians(225.0)  # S5: the mouth faces south-west


def _xyz(p) -> np.ndarray:
    return np.array([p.x, p.y, p.z])


def _by_key(array: MarkerArray) -> dict[tuple[str, int], Marker]:
    return {(m.ns, m.id): m for m in array.markers if m.action == Marker.ADD}


@pytest.fixture(scope="module")
def s5():
    return load_scenario("s5")


def _scene(s5, previous=None, zones=None, plan=True) -> MarkerArray:
    path = (
        np.column_stack(
            [
                np.linspace(50, 178, 50),
                np.linspace(50, 68, 50),
                np.linspace(5, 11, 50),
                np.zeros(50),
            ]
        )
        if plan
        else None
    )
    return scene_markers(
        12.5,
        "map",
        station=s5.station,
        station_position_ned=STATION_NED,
        station_heading_rad=HEADING,
        no_fly_zones=s5.no_fly_zones if zones is None else zones,
        plan_positions_ned=path,
        previous=previous,
    )


# -- diagnostics -----------------------------------------------------------------------------------


def test_values_are_formatted_one_way() -> None:
    assert format_value(math.pi) == "3.14159"
    assert format_value(np.float32(2.0 / 3.0)) == "0.666667"
    assert format_value(1234567.0) == "1.23457e+06"
    assert format_value(0.5) == "0.5"
    assert (format_value(math.nan), format_value(-math.inf)) == ("nan", "-inf")
    assert (format_value(True), format_value(np.bool_(False))) == ("true", "false")
    assert (format_value(7), format_value(np.int64(-3)), format_value(2**40)) == (
        "7",
        "-3",
        "1099511627776",
    )
    assert format_value(np.array([180.123456789, 70.0, 11.0])) == "[180.123, 70, 11]"
    assert format_value((1, 2.5)) == "[1, 2.5]"
    assert (format_value(None), format_value("s5")) == ("none", "s5")


def test_diagnostic_status_and_array() -> None:
    values = {"accepted": 3, "gate": 16.2662, "locked": True, "position_m": [1.0, 2.0, 3.0]}
    status = diagnostic_status("/dock_estimator", "/dock_estimator", 1, "relocked", values)
    assert status.level == DiagnosticStatus.WARN
    assert [(kv.key, kv.value) for kv in status.values] == [
        ("accepted", "3"),
        ("gate", "16.2662"),
        ("locked", "true"),
        ("position_m", "[1, 2, 3]"),
    ]
    assert (
        diagnostic_status("n", "h", DiagnosticStatus.ERROR, "", {}).level == DiagnosticStatus.ERROR
    )
    with pytest.raises(ValueError, match="level"):
        diagnostic_status("n", "h", 4, "", {})
    array = diagnostic_array(12.5, [status])
    assert (array.header.stamp.sec, array.header.stamp.nanosec) == (12, 500_000_000)
    back = deserialize_message(serialize_message(array), DiagnosticArray)
    assert back == array and back.status[0].values[3].value == "[1, 2, 3]"


# -- scene -----------------------------------------------------------------------------------------


def test_station_funnel_and_axis_in_enu(s5) -> None:
    station = load_station("funnel_default")
    markers = _by_key(
        scene_markers(
            0.0,
            "map",
            station=station,
            station_position_ned=STATION_NED,
            station_heading_rad=HEADING,
            axis_length_m=3.0,
        )
    )
    arrow = markers[(NS_FUNNEL_AXIS, 0)]
    assert arrow.type == Marker.ARROW and arrow.header.frame_id == "map"
    start, end = (_xyz(p) for p in arrow.points)
    np.testing.assert_allclose(start, STATION_ENU, atol=1e-12)  # NED (180, 70, 11)
    # the mouth faces 225 deg (NED, south-west): in ENU (east, north, up) that is (-1, -1, 0)/sqrt2
    np.testing.assert_allclose(
        end - start, 3.0 * np.array([-1.0, -1.0, 0.0]) / math.sqrt(2), atol=1e-12
    )
    funnel = markers[(NS_FUNNEL, 0)]
    assert funnel.type == Marker.LINE_LIST and len(funnel.points) % 2 == 0
    points = np.array([_xyz(p) for p in funnel.points])
    inward = -(end - start) / 3.0
    ring = (len(points) - 2 * FUNNEL_GENERATORS) // 2  # points per ring
    mouth, throat, spokes = points[:ring], points[ring : 2 * ring], points[2 * ring :]
    along = (mouth - STATION_ENU) @ inward
    np.testing.assert_allclose(along, 0.0, atol=1e-12)  # the mouth plane
    np.testing.assert_allclose(np.linalg.norm(mouth - STATION_ENU, axis=1), station.mouth_radius_m)
    throat_centre = STATION_ENU + station.sector_length_m * inward  # h_d further in
    np.testing.assert_allclose((throat - STATION_ENU) @ inward, station.sector_length_m)
    np.testing.assert_allclose(
        np.linalg.norm(throat - throat_centre, axis=1), station.throat_radius_m
    )
    assert len(spokes) == 2 * FUNNEL_GENERATORS
    np.testing.assert_allclose(
        np.linalg.norm(spokes[0::2] - STATION_ENU, axis=1), station.mouth_radius_m
    )
    np.testing.assert_allclose(
        np.linalg.norm(spokes[1::2] - throat_centre, axis=1), station.throat_radius_m
    )


def test_no_fly_spheres_and_plan(s5) -> None:
    array = _scene(s5)
    markers = _by_key(array)
    zones = s5.no_fly_zones
    for k, zone in enumerate(zones):
        sphere = markers[(NS_NO_FLY_ZONES, k)]
        assert sphere.type == Marker.SPHERE
        np.testing.assert_allclose(
            _xyz(sphere.pose.position), [zone.east_m, zone.north_m, -zone.depth_m]
        )
        np.testing.assert_allclose(_xyz(sphere.scale), [2.0 * zone.radius_m] * 3)
        assert sphere.color.a > 0.0
    assert (NS_NO_FLY_ZONES, len(zones)) not in markers
    strip = markers[(NS_PLAN, 0)]
    assert strip.type == Marker.LINE_STRIP and len(strip.points) == 50
    np.testing.assert_allclose(_xyz(strip.points[-1]), [68.0, 178.0, -11.0])
    assert all(m.header.frame_id == "map" for m in array.markers)


def test_ids_are_stable_and_changed_namespaces_are_cleared_first(s5) -> None:
    first = _scene(s5)
    deletes = [(m.ns, m.id) for m in first.markers if m.action == Marker.DELETEALL]
    assert deletes == [(ns, DELETE_ALL_ID) for ns in SCENE_NAMESPACES]  # unknown viewer state
    for ns in SCENE_NAMESPACES:  # each namespace's clear comes before its markers
        kinds = [m.action for m in first.markers if m.ns == ns]
        assert kinds[0] == Marker.DELETEALL and set(kinds[1:]) == {Marker.ADD}
    second = _scene(s5, previous=first)
    assert all(m.action == Marker.ADD for m in second.markers)  # same set: update
    assert [(m.ns, m.id) for m in second.markers] == [
        (m.ns, m.id) for m in first.markers if m.action == Marker.ADD
    ]
    fewer = _scene(s5, previous=second, zones=s5.no_fly_zones[:4], plan=False)
    deletes = [m.ns for m in fewer.markers if m.action == Marker.DELETEALL]
    assert deletes == [NS_NO_FLY_ZONES, NS_PLAN]
    keys = set(_by_key(fewer))
    assert {(NS_NO_FLY_ZONES, k) for k in range(4)} <= keys
    assert (NS_NO_FLY_ZONES, 4) not in keys and (NS_PLAN, 0) not in keys
    for array in (first, second, fewer):  # RViz flags repeated (ns, id) pairs in one array
        pairs = [(m.ns, m.id) for m in array.markers]
        assert len(pairs) == len(set(pairs))


def test_scene_serialises_and_rejects_non_finite_input(s5) -> None:
    array = _scene(s5)
    data = serialize_message(array)
    assert isinstance(data, bytes) and len(data) > 1000
    back = deserialize_message(data, MarkerArray)
    # colours are float32, so compare after one round trip (CDR padding bytes are not compared:
    # they are not guaranteed to be zero)
    assert deserialize_message(serialize_message(back), MarkerArray) == back
    assert len(back.markers) == len(array.markers)
    assert [(m.ns, m.id, m.type) for m in back.markers] == [
        (m.ns, m.id, m.type) for m in array.markers
    ]
    with pytest.raises(ValueError, match="non-finite station position"):
        scene_markers(
            0.0,
            "map",
            station=s5.station,
            station_position_ned=[math.nan, 0.0, 0.0],
            station_heading_rad=HEADING,
        )
    with pytest.raises(ValueError, match="plan positions"):
        scene_markers(0.0, "map", plan_positions_ned=np.zeros(3))
    empty = scene_markers(0.0, "map_custom")  # frame id is the caller's; nothing drawn yet
    assert [m.action for m in empty.markers] == [Marker.DELETEALL] * len(SCENE_NAMESPACES)
    assert {m.header.frame_id for m in empty.markers} == {"map_custom"}
