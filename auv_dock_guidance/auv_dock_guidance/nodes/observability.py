"""Message builders for observability: ``diagnostic_msgs`` statuses and a ``visualization_msgs``
scene of the docking problem (ROS messages only, no rclpy node; the nodes publish them).

Diagnostics. :func:`diagnostic_status` turns a mapping of named values into ``KeyValue`` pairs
formatted one way everywhere (:func:`format_value`): floats (numpy's too) with
:data:`SIGNIFICANT_DIGITS` significant digits in ``%g`` style (``nan``, ``inf`` as such), bools
as ``true`` / ``false``, integers exactly, number sequences as ``[a, b, c]``, None as ``none``.
The status levels are those of ``diagnostic_msgs/DiagnosticStatus`` (OK 0, WARN 1, ERROR 2,
STALE 3).

Scene. :func:`scene_markers` draws, in the map frame (ENU, REP-103; the NED -> ENU conversion is
:func:`~auv_dock_guidance.nodes.conversions.ned_to_enu`):

* ``funnel`` id 0: the station as a LINE_LIST wire frame, the mouth ring (radius R_d) through the
  station position (the mouth plane, as the arrival check places it), the throat ring (r_d) h_d
  further in along the axis the vehicle arrives on, and :data:`FUNNEL_GENERATORS` lines between
  them;
* ``funnel_axis`` id 0: an ARROW from the mouth centre out along the direction the mouth faces;
* ``no_fly_zones`` id k: a SPHERE of diameter 2 r per zone, in the order given;
* ``plan`` id 0: the active plan's path as a LINE_STRIP.

The ids are stable, so a viewer updates the markers in place (ADD on an existing ns/id modifies
it). When the set of markers of a namespace changes (a zone more or less, the plan or station
appearing or going), that namespace is cleared first by a namespace-scoped DELETEALL (ROS 2's
``Marker.msg``: "deletes all objects (or those with the given ns if any)"; RViz 2 and Foxglove
honour the namespace), so nothing is left behind and other publishers' markers on the same
display are untouched. Without the previous message (the first publication, e.g. after a
restart) every namespace of the scene is cleared first. Each message holds the whole scene, so a
late subscriber of a latched topic gets all of it. The DELETEALL markers use id
:data:`DELETE_ALL_ID`, which no drawn marker has: RViz flags a MarkerArray that repeats an
(ns, id) pair as an error.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping, Sequence

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, Vector3
from numpy.typing import ArrayLike, NDArray
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from ..core.config import NoFlyZone, StationParams
from .conversions import seconds_to_time

__all__ = [
    "DELETE_ALL_ID",
    "FUNNEL_GENERATORS",
    "NS_FUNNEL",
    "NS_FUNNEL_AXIS",
    "NS_NO_FLY_ZONES",
    "NS_PLAN",
    "SCENE_NAMESPACES",
    "SIGNIFICANT_DIGITS",
    "diagnostic_array",
    "diagnostic_status",
    "format_value",
    "scene_markers",
]

Array = NDArray[np.float64]

#: Significant digits of floats in diagnostic values.
SIGNIFICANT_DIGITS = 6

NS_FUNNEL = "funnel"
NS_FUNNEL_AXIS = "funnel_axis"
NS_NO_FLY_ZONES = "no_fly_zones"
NS_PLAN = "plan"
#: The namespaces :func:`scene_markers` draws in, in message order.
SCENE_NAMESPACES = (NS_FUNNEL, NS_FUNNEL_AXIS, NS_NO_FLY_ZONES, NS_PLAN)
#: id of the namespace-scoped DELETEALL markers (drawn markers count from 0).
DELETE_ALL_ID = -1
#: Segments of each funnel ring and lines from the mouth ring to the throat ring.
FUNNEL_RING_SEGMENTS = 32
FUNNEL_GENERATORS = 8

_LEVELS = {
    int.from_bytes(v, "little")
    for v in (
        DiagnosticStatus.OK,
        DiagnosticStatus.WARN,
        DiagnosticStatus.ERROR,
        DiagnosticStatus.STALE,
    )
}
_COLORS = {
    NS_FUNNEL: ColorRGBA(r=1.0, g=0.55, b=0.0, a=1.0),
    NS_FUNNEL_AXIS: ColorRGBA(r=1.0, g=0.85, b=0.0, a=1.0),
    NS_NO_FLY_ZONES: ColorRGBA(r=0.9, g=0.1, b=0.1, a=0.35),
    NS_PLAN: ColorRGBA(r=0.1, g=0.8, b=0.2, a=1.0),
}


# --------------------------------------------------------------------------------------------------
# Diagnostics
# --------------------------------------------------------------------------------------------------


def format_value(value: object) -> str:
    """One diagnostic value as text (module docstring)."""
    if value is None:
        return "none"
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return f"{float(value):.{SIGNIFICANT_DIGITS}g}"
    if isinstance(value, str):
        return value
    if isinstance(value, (np.ndarray, Sequence)):
        return "[" + ", ".join(format_value(v) for v in np.asarray(value).ravel().tolist()) + "]"
    return str(value)


def diagnostic_status(
    name: str, hardware_id: str, level: int, message: str, values: Mapping[str, object]
) -> DiagnosticStatus:
    """``diagnostic_msgs/DiagnosticStatus`` with ``values`` as KeyValue pairs in their order,
    formatted by :func:`format_value`.

    Raises
    ------
    ValueError
        ``level`` is not one of OK 0, WARN 1, ERROR 2, STALE 3.
    """
    code = int.from_bytes(level, "little") if isinstance(level, bytes) else int(level)
    if code not in _LEVELS:
        raise ValueError(f"diagnostic level must be one of {sorted(_LEVELS)}, got {level!r}")
    return DiagnosticStatus(
        level=bytes([code]),
        name=name,
        hardware_id=hardware_id,
        message=message,
        values=[KeyValue(key=str(k), value=format_value(v)) for k, v in values.items()],
    )


def diagnostic_array(stamp_s: float, statuses: Iterable[DiagnosticStatus]) -> DiagnosticArray:
    """``diagnostic_msgs/DiagnosticArray`` stamped ``stamp_s`` (s)."""
    return DiagnosticArray(header=Header(stamp=seconds_to_time(stamp_s)), status=list(statuses))


# --------------------------------------------------------------------------------------------------
# Scene markers
# --------------------------------------------------------------------------------------------------


def _point(ned: Sequence[float] | Array) -> Point:
    north, east, down = (float(c) for c in ned[:3])
    return Point(x=east, y=north, z=-down)  # ned_to_enu, without its array (hundreds a scene)


def _finite(name: str, values: ArrayLike) -> Array:
    a = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"non-finite {name}: viewers drop such markers")
    return a


def _funnel_points(position: Array, heading_rad: float, station: StationParams) -> list[Point]:
    """LINE_LIST pairs (NED -> ENU) of the mouth ring, the throat ring and the lines between."""
    inward = np.array([-math.cos(heading_rad), -math.sin(heading_rad), 0.0])
    across = np.array([-math.sin(heading_rad), math.cos(heading_rad), 0.0])
    down = np.array([0.0, 0.0, 1.0])
    throat = position + station.sector_length_m * inward

    def ring(centre: Array, radius: float, angles: Array) -> Array:
        return centre + radius * (np.cos(angles)[:, None] * across + np.sin(angles)[:, None] * down)

    segments = np.linspace(0.0, 2.0 * math.pi, FUNNEL_RING_SEGMENTS + 1)
    pairs: list[Array] = []
    for centre, radius in ((position, station.mouth_radius_m), (throat, station.throat_radius_m)):
        ends = ring(centre, radius, segments)
        pairs.extend(p for k in range(FUNNEL_RING_SEGMENTS) for p in (ends[k], ends[k + 1]))
    spokes = np.linspace(0.0, 2.0 * math.pi, FUNNEL_GENERATORS, endpoint=False)
    for a, b in zip(
        ring(position, station.mouth_radius_m, spokes),
        ring(throat, station.throat_radius_m, spokes),
    ):
        pairs.extend((a, b))
    return [_point(p) for p in np.asarray(pairs).tolist()]


def _marker(header: Header, ns: str, marker_id: int, kind: int) -> Marker:
    return Marker(
        header=header, ns=ns, id=marker_id, type=kind, action=Marker.ADD, color=_COLORS[ns]
    )


def scene_markers(
    stamp_s: float,
    frame_id: str,
    *,
    station: StationParams | None = None,
    station_position_ned: Sequence[float] | Array | None = None,
    station_heading_rad: float | None = None,
    no_fly_zones: Sequence[NoFlyZone] = (),
    plan_positions_ned: ArrayLike | None = None,
    previous: MarkerArray | None = None,
    axis_length_m: float = 3.0,
    line_width_m: float = 0.1,
) -> MarkerArray:
    """The docking scene as a MarkerArray in ``frame_id`` (the map frame, ENU) stamped
    ``stamp_s`` (s) (module docstring).

    Parameters
    ----------
    station : funnel geometry (R_d, r_d, h_d); the funnel and its axis are drawn when it, the
        position and the heading are all given.
    station_position_ned : (3,) station (mouth centre) in {n} (m), e.g. the latest estimate.
    station_heading_rad : psi_d, the direction the mouth faces (NED, rad; the vehicle arrives
        heading psi_d - pi).
    no_fly_zones : the zones, drawn with ids 0, 1, ... in this order.
    plan_positions_ned : (K, 3) or (K, >= 3) planned positions (e.g. the plan's states; the first
        three columns are used), K >= 2; None or fewer points: no plan drawn.
    previous : the MarkerArray this function returned last time for the same topic; a namespace
        whose markers differ from it in number (or ids) is cleared first, and every namespace is
        without it.
    axis_length_m, line_width_m : arrow length and line width (m).

    Raises
    ------
    ValueError
        Non-finite inputs, or a non-positive axis length or line width.
    """
    if not (axis_length_m > 0.0 and line_width_m > 0.0):
        raise ValueError(
            f"need axis_length_m > 0 and line_width_m > 0, got {axis_length_m}, {line_width_m}"
        )
    header = Header(stamp=seconds_to_time(stamp_s), frame_id=frame_id)
    drawn: dict[str, list[Marker]] = {ns: [] for ns in SCENE_NAMESPACES}

    if station is not None and station_position_ned is not None and station_heading_rad is not None:
        position = _finite("station position", station_position_ned).reshape(3)
        heading = float(_finite("station heading", station_heading_rad))
        funnel = _marker(header, NS_FUNNEL, 0, Marker.LINE_LIST)
        funnel.scale = Vector3(x=0.5 * line_width_m)
        funnel.points = _funnel_points(position, heading, station)
        drawn[NS_FUNNEL].append(funnel)
        arrow = _marker(header, NS_FUNNEL_AXIS, 0, Marker.ARROW)
        # with points: scale.x shaft diameter, scale.y head diameter, scale.z head length
        arrow.scale = Vector3(x=line_width_m, y=2.5 * line_width_m, z=0.2 * axis_length_m)
        outward = np.array([math.cos(heading), math.sin(heading), 0.0])
        arrow.points = [_point(position), _point(position + axis_length_m * outward)]
        drawn[NS_FUNNEL_AXIS].append(arrow)

    for k, zone in enumerate(no_fly_zones):
        centre = _finite(f"no-fly zone {k}", (*zone.center, zone.radius_m))
        sphere = _marker(header, NS_NO_FLY_ZONES, k, Marker.SPHERE)
        sphere.pose.position = _point(centre[:3])
        d = 2.0 * float(centre[3])
        sphere.scale = Vector3(x=d, y=d, z=d)
        drawn[NS_NO_FLY_ZONES].append(sphere)

    if plan_positions_ned is not None:
        path = _finite("plan positions", plan_positions_ned)
        if path.ndim != 2 or path.shape[1] < 3:
            raise ValueError(f"plan positions must be (K, >= 3), got shape {path.shape}")
        if path.shape[0] >= 2:
            strip = _marker(header, NS_PLAN, 0, Marker.LINE_STRIP)
            strip.scale = Vector3(x=line_width_m)
            strip.points = [_point(p) for p in path[:, :3].tolist()]
            drawn[NS_PLAN].append(strip)

    before = _drawn_ids(previous) if previous is not None else None
    markers: list[Marker] = []
    for ns in SCENE_NAMESPACES:
        ids = [m.id for m in drawn[ns]]
        if before is None or before.get(ns, []) != ids:
            markers.append(Marker(header=header, ns=ns, id=DELETE_ALL_ID, action=Marker.DELETEALL))
        markers.extend(drawn[ns])
    return MarkerArray(markers=markers)


def _drawn_ids(array: MarkerArray) -> dict[str, list[int]]:
    """The ids each namespace draws (ADD) in ``array``, in order."""
    ids: dict[str, list[int]] = {}
    for m in array.markers:
        if m.action == Marker.ADD:
            ids.setdefault(m.ns, []).append(m.id)
    return ids
