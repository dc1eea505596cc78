"""Topic names, QoS profiles and frame ids of the auv-dock graph: one place, imported by every
node, the recorder, the demo and the tests (remap with ``--ros-args -r`` as usual).

Names are relative, so a node started with ``__ns:=/v1`` (or ``namespace="v1"``) uses
``/v1/auv/odometry``: two vehicles with their own stations share one graph without cross-talk.
Only ``/clock`` is absolute (rclpy's time source subscribes to it); a second simulated vehicle
remaps it (``-r /clock:=/v2/clock`` on each of its nodes). :func:`resolve` gives the absolute
name of a topic under a namespace, e.g. to find it in a recording.

Frames follow REP-103 on topics (``map`` ENU, ``base_link`` FLU); messages of this project that
carry NED coordinates say so and use REP-156's ``map_ned``. Each node takes them as the
parameters ``map_frame_id``, ``map_ned_frame_id`` and ``body_frame_id`` (:class:`Frames`).
Conversions live in ``auv_dock_guidance.nodes.conversions``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

from rclpy.qos import QoSDurabilityPolicy, QoSHistoryPolicy, QoSProfile, QoSReliabilityPolicy

#: Reliable and latched: a subscriber that joins (or re-joins) late still gets the last message
#: (plans, zones, the station estimate, the docking report). Publishers and subscribers of these
#: topics both use it, so the latching holds end to end.
LATCHED = QoSProfile(
    depth=1,
    reliability=QoSReliabilityPolicy.RELIABLE,
    durability=QoSDurabilityPolicy.TRANSIENT_LOCAL,
)
#: Reliable, volatile: the streams this project publishes (odometry, commands, fixes, status).
RELIABLE = QoSProfile(depth=10, reliability=QoSReliabilityPolicy.RELIABLE)

SensorQos = Literal["best_effort", "reliable"]


def sensor_qos(reliability: SensorQos = "best_effort", depth: int = 50) -> QoSProfile:
    """Subscription QoS of a sensor input (odometry, USBL fixes).

    ``best_effort`` (the default) matches both reliable publishers (this project's simulator)
    and best-effort ones (``SensorDataQoS``, how most odometry and acoustic drivers publish);
    ``reliable`` matches reliable publishers only, and then never loses a sample to the network.
    ``depth`` 0 keeps every sample until the node takes it (KEEP_ALL): a burst is then never
    dropped by the queue. With a depth N, DDS overwrites the oldest of a full queue without
    telling the node.
    """
    policy = {
        "best_effort": QoSReliabilityPolicy.BEST_EFFORT,
        "reliable": QoSReliabilityPolicy.RELIABLE,
    }[reliability]
    if depth == 0:
        return QoSProfile(
            history=QoSHistoryPolicy.KEEP_ALL,
            reliability=policy,
            durability=QoSDurabilityPolicy.VOLATILE,
        )
    return QoSProfile(
        history=QoSHistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=policy,
        durability=QoSDurabilityPolicy.VOLATILE,
    )


def sensor_qos_field() -> Any:
    """The ``sensor_qos`` field of a node's settings dataclass (default ``best_effort``)."""
    return field(
        default="best_effort",
        metadata={
            "description": "odometry and USBL subscriptions: best_effort (matches reliable and "
            "best-effort drivers) or reliable (reliable publishers only)"
        },
    )


CLOCK = "/clock"  # rosgraph_msgs/Clock (vehicle_sim)
DIAGNOSTICS = "/diagnostics"  # diagnostic_msgs/DiagnosticArray (every node;
#   absolute, as diagnostic aggregators expect)
ODOMETRY = "auv/odometry"  # nav_msgs/Odometry, navigation estimate (noisy)
ODOMETRY_TRUTH = "auv/odometry/ground_truth"  # nav_msgs/Odometry (vehicle_sim only)
USBL_FIX = "auv/usbl_fix"  # auv_dock_msgs/UsblFix
THRUST_COMMAND = "auv/thrust_command"  # geometry_msgs/WrenchStamped, body FLU
DOCK_ESTIMATE = "dock/pose_estimate"  # geometry_msgs/PoseWithCovarianceStamped, map
DOCK_VELOCITY = "dock/velocity_estimate"  # geometry_msgs/TwistWithCovarianceStamped, map: a
#   moving station's velocity, stamped as the pose estimate it goes with (published first)
TRAJECTORY = "planner/trajectory"  # auv_dock_msgs/ReferenceTrajectory (NED)
PLANNED_PATH = "planner/path"  # nav_msgs/Path, map (for viewers)
PLANNER_STATUS = "planner/status"  # auv_dock_msgs/PlannerStatus
NO_FLY_ZONES = "planner/no_fly_zones"  # auv_dock_msgs/NoFlyZoneArray (NED)
SCENE_MARKERS = "planner/markers"  # visualization_msgs/MarkerArray, map (viewers)
ACTIVE_PLAN = "controller/active_plan"  # auv_dock_msgs/ReferenceTrajectory: the plan
#   flown (latched; a restarted planner resumes)
WAYPOINT = "controller/waypoint"  # geometry_msgs/PointStamped, map
DOCKING_REPORT = "auv/docking_report"  # auv_dock_msgs/DockingReport

#: The topics whose publishers latch (TRANSIENT_LOCAL).
LATCHED_TOPICS = frozenset(
    {
        DOCK_ESTIMATE,
        DOCK_VELOCITY,
        TRAJECTORY,
        PLANNED_PATH,
        NO_FLY_ZONES,
        SCENE_MARKERS,
        ACTIVE_PLAN,
        DOCKING_REPORT,
    }
)

MAP_FRAME = "map"  # ENU
MAP_NED_FRAME = "map_ned"  # NED (REP-156)
BODY_FRAME = "base_link"  # FLU


@dataclass(frozen=True)
class Frames:
    """The frame ids a node stamps its messages with (parameters ``map_frame_id``,
    ``map_ned_frame_id``, ``body_frame_id``)."""

    map: str = MAP_FRAME
    map_ned: str = MAP_NED_FRAME
    body: str = BODY_FRAME


def resolve(name: str, namespace: str = "/") -> str:
    """Absolute name of topic ``name`` for a node in ``namespace`` (``resolve("auv/odometry",
    "v1") == "/v1/auv/odometry"``; absolute names are returned as they are)."""
    if name.startswith("/"):
        return name
    ns = "/" + namespace.strip("/")
    return (ns.rstrip("/") + "/" + name) if ns != "/" else "/" + name
