"""Frames and message conversions at the node edge (docs/conventions.md §1; REP-103, REP-156).

The cores work in the thesis's frames: {n} NED (x north, y east, z down) and the body frame FRD
(Fossen). Topics use REP-103: ``map`` ENU and ``base_link`` FLU. Project messages that carry NED
values say so (``map_ned``, REP-156) and pass through unchanged. Every conversion of the graph lives
here and is round-trip tested (``test/unit/test_conversions.py``).

* Vectors: NED -> ENU swaps the first two components and negates the third; FRD -> FLU negates y
  and z. Both are involutions, so one function serves each direction.
* Attitude: with zyx Euler angles (roll phi, pitch theta, yaw psi) of FRD in NED (3-3), the same
  body in ENU/FLU has roll phi, pitch -theta, yaw pi/2 - psi
  (R_ENU^FLU = T R_NED^FRD F, T = [[0,1,0],[1,0,0],[0,0,-1]], F = diag(1,-1,-1)).
* Odometry (nav_msgs): pose of ``base_link`` in ``map`` (ENU), twist in ``base_link`` (FLU) over
  ground. The 7-state of the planning model (3-18)-(3-21) has *water-relative* surge and heave:
  :func:`odometry_to_state7` subtracts the current (given in {n}) rotated into the body frame.
  The nodes subscribe to it raw and read its fields from the CDR bytes
  (:func:`decode_odometry`): rclpy's deserialisation builds eleven nested Python message objects
  for one Odometry, about 140 us, for every subscriber of every step.
* Thrust command (geometry_msgs/WrenchStamped, body FLU): force.x = Tu (surge), force.z = -Tw
  (heave is positive down in FRD), torque.z = -Tr (yaw positive to starboard in FRD).
"""

from __future__ import annotations

import math
import struct
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import (
    Point,
    PointStamped,
    PoseStamped,
    PoseWithCovarianceStamped,
    Quaternion,
    TwistWithCovarianceStamped,
    Vector3,
    WrenchStamped,
)
from nav_msgs.msg import Odometry, Path
from numpy.typing import NDArray
from rclpy.serialization import deserialize_message
from std_msgs.msg import Header

from auv_dock_msgs.msg import NoFlyZone as NoFlyZoneMsg
from auv_dock_msgs.msg import NoFlyZoneArray, ReferencePoint, ReferenceTrajectory, UsblFix

from ..core.config import NoFlyZone
from ..core.estimation import UsblMeasurement
from ..core.frames import water_relative_state7
from ..core.result import TrajectoryResult
from . import topics

__all__ = [
    "OdometryFields",
    "decode_odometry",
    "dock_estimate_to_msg",
    "encode_trajectory",
    "enu_to_ned",
    "euler_enu_to_ned",
    "euler_ned_to_enu",
    "euler_to_quaternion_enu",
    "flu_to_frd",
    "frd_to_flu",
    "msg_to_dock_estimate",
    "msg_to_no_fly_zones",
    "msg_to_trajectory",
    "msg_to_trajectory_result",
    "ned_covariance_to_enu",
    "ned_to_enu",
    "no_fly_zones_to_msg",
    "odometry_fields",
    "odometry_to_eta_nu",
    "odometry_to_state7",
    "point_stamped_ned",
    "quaternion_enu_to_euler",
    "seconds_to_time",
    "set_stamp",
    "state_to_odometry",
    "time_to_seconds",
    "trajectory_result_to_msg",
    "trajectory_to_msg",
    "trajectory_to_path",
    "usbl_fix_to_measurement",
    "wrench_to_thrust",
    "thrust_to_wrench",
]

Array = NDArray[np.float64]

#: Magnitudes beyond which an incoming message is corrupt rather than a vehicle's state: the
#: decoders below raise ``ValueError`` for them (the nodes count and log it as a rejection).
MAX_POSITION_M = 1.0e6  # 1000 km from the map origin
MAX_SPEED_M_S = 50.0  # an AUV does < 5 m/s
MAX_ANGULAR_RATE_RAD_S = 20.0
MAX_THRUST = 1.0e5  # N or N m: far above any AUV thruster
MAX_PLAN_DURATION_S = 1.0e6  # a trajectory point's time from the start: 11 days
MAX_HEADING_RAD = 1.0e4  # a trajectory's heading is unwrapped: over a thousand turns


def _check(name: str, values: tuple[float, ...], bound: float) -> None:
    """``ValueError`` naming ``name`` if one of ``values`` is not finite or exceeds ``bound`` in
    magnitude (``abs(v) <= bound`` is False for NaN: one comparison per value, no array)."""
    for v in values:
        if not abs(v) <= bound:
            if all(math.isfinite(w) for w in values):
                raise ValueError(f"{name} {list(values)} beyond the plausible magnitude {bound:g}")
            raise ValueError(f"non-finite {name} {list(values)}")


def _checked(name: str, values: Sequence[float], bound: float) -> Array:
    """``values`` as an array, or ``ValueError`` naming ``name`` if one is not finite or
    exceeds ``bound`` in magnitude."""
    a = np.asarray(values, dtype=float)
    _check(name, tuple(a.tolist()), bound)
    return a


# --------------------------------------------------------------------------------------------------
# Time
# --------------------------------------------------------------------------------------------------


def time_to_seconds(stamp: Time) -> float:
    """builtin_interfaces/Time -> seconds (float)."""
    return stamp.sec + stamp.nanosec * 1e-9


def seconds_to_time(t: float) -> Time:
    """Seconds (float, >= 0 and finite) -> builtin_interfaces/Time, rounded to the nanosecond."""
    msg = Time()
    set_stamp(msg, t)
    return msg


def set_stamp(stamp: Time, t: float) -> None:
    """Set builtin_interfaces/Time ``stamp`` to ``t`` seconds (finite, >= 0), rounded to the
    nanosecond (in place: outgoing messages of the fast loops are reused)."""
    stamp.sec, stamp.nanosec = _stamp_parts(t)


def _stamp_parts(t: float) -> tuple[int, int]:
    """(sec, nanosec) of ``t`` seconds (finite, >= 0), rounded to the nanosecond."""
    if not (math.isfinite(t) and t >= 0.0):
        raise ValueError(f"time must be finite and >= 0, got {t}")
    sec, ns = divmod(round(t * 1e9), 1_000_000_000)
    return sec, ns


# --------------------------------------------------------------------------------------------------
# Frames
# --------------------------------------------------------------------------------------------------


def ned_to_enu(v: Sequence[float] | Array) -> Array:
    """A position or velocity in NED -> ENU (x_e = y_n, y_e = x_n, z_e = -z_n); also ENU -> NED."""
    a = np.asarray(v, dtype=float)
    return np.array([a[1], a[0], -a[2]])


enu_to_ned = ned_to_enu


def frd_to_flu(v: Sequence[float] | Array) -> Array:
    """A body vector in FRD -> FLU (y and z negated); also FLU -> FRD."""
    a = np.asarray(v, dtype=float)
    return np.array([a[0], -a[1], -a[2]])


flu_to_frd = frd_to_flu


def _wrap(a: float) -> float:
    return math.remainder(a, 2.0 * math.pi)


def euler_ned_to_enu(roll: float, pitch: float, yaw: float) -> tuple[float, float, float]:
    """The zyx Euler angles of FRD in NED -> those of FLU in ENU (rad): (roll, -pitch, pi/2 - yaw),
    yaw wrapped to (-pi, pi]; the map is its own inverse (:data:`euler_enu_to_ned`)."""
    return roll, -pitch, _wrap(0.5 * math.pi - yaw)


euler_enu_to_ned = euler_ned_to_enu


def euler_to_quaternion_enu(roll: float, pitch: float, yaw: float) -> Quaternion:
    """Quaternion of FLU in ENU for zyx Euler angles of FRD in NED (rad) (module docstring)."""
    q = Quaternion()
    _set_quaternion_enu(q, roll, pitch, yaw)
    return q


def _set_quaternion_enu(q: Quaternion, roll: float, pitch: float, yaw: float) -> None:
    """Set ``q`` to :func:`euler_to_quaternion_enu` of the angles (in place)."""
    r, p, y = 0.5 * roll, -0.5 * pitch, 0.5 * (0.5 * math.pi - yaw)
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    q.x = sr * cp * cy - cr * sp * sy
    q.y = cr * sp * cy + sr * cp * sy
    q.z = cr * cp * sy - sr * sp * cy
    q.w = cr * cp * cy + sr * sp * sy


def quaternion_enu_to_euler(q: Quaternion) -> tuple[float, float, float]:
    """(roll, pitch, yaw) of FRD in NED (rad; roll, yaw in (-pi, pi]) from a quaternion of FLU in
    ENU (normalised here)."""
    return _quaternion_xyzw_to_euler(q.x, q.y, q.z, q.w)


def _quaternion_xyzw_to_euler(
    qx: float, qy: float, qz: float, qw: float
) -> tuple[float, float, float]:
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if not n > 0.0 or not math.isfinite(n):
        raise ValueError(f"invalid quaternion (x={qx}, y={qy}, z={qz}, w={qw})")
    x, y, z, w = qx / n, qy / n, qz / n, qw / n
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch_enu = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    yaw_enu = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, -pitch_enu, _wrap(0.5 * math.pi - yaw_enu)


def ned_covariance_to_enu(cov: Array) -> Array:
    """A (3, 3) position covariance in NED -> ENU (and back): P' = T P T^T."""
    t = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    return t @ np.asarray(cov, dtype=float) @ t.T


# --------------------------------------------------------------------------------------------------
# Odometry
# --------------------------------------------------------------------------------------------------


def state_to_odometry(
    eta: Sequence[float] | Array,
    nu: Sequence[float] | Array,
    t: float,
    frame_id: str = topics.MAP_FRAME,
    child_frame_id: str = topics.BODY_FRAME,
    out: Odometry | None = None,
) -> Odometry:
    """nav_msgs/Odometry from the 6-DoF state: ``eta`` = [x, y, z, phi, theta, psi] in NED (m,
    rad), ``nu`` = [u, v, w, p, q, r] body FRD velocities *over ground* (m/s, rad/s), at ``t`` (s).
    Pose in ``frame_id`` (ENU), twist in ``child_frame_id`` (FLU). ``out``: a message to fill and
    return instead of a new one (a publisher serialises at ``publish``, so one may be reused; its
    covariances are left as they are)."""
    msg = Odometry() if out is None else out
    x, y, z, roll, pitch, yaw = (float(v) for v in eta[0:6])
    u, v, w, p, q, r = (float(c) for c in nu[0:6])
    set_stamp(msg.header.stamp, t)
    msg.header.frame_id = frame_id
    msg.child_frame_id = child_frame_id
    pose = msg.pose.pose
    pos = pose.position
    pos.x, pos.y, pos.z = y, x, -z  # NED -> ENU
    _set_quaternion_enu(pose.orientation, roll, pitch, yaw)
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    lin.x, lin.y, lin.z = u, -v, -w  # FRD -> FLU
    ang.x, ang.y, ang.z = p, -q, -r
    return msg


class OdometryFields(NamedTuple):
    """The fields of a nav_msgs/Odometry the nodes read (its covariances and frame ids are not)."""

    stamp_s: float  # header.stamp (s)
    position: tuple[float, float, float]  # pose.pose.position, map ENU (m)
    orientation: tuple[float, float, float, float]  # pose.pose.orientation x, y, z, w
    linear: tuple[float, float, float]  # twist.twist.linear, base_link FLU (m/s)
    angular: tuple[float, float, float]  # twist.twist.angular, base_link FLU (rad/s)


def odometry_fields(msg: Odometry) -> OdometryFields:
    """The :class:`OdometryFields` of a message."""
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    return OdometryFields(
        time_to_seconds(msg.header.stamp),
        (p.x, p.y, p.z),
        (q.x, q.y, q.z, q.w),
        (lin.x, lin.y, lin.z),
        (ang.x, ang.y, ang.z),
    )


_CDR_LE = b"\x00\x01"  # the encapsulation header's representation id: plain CDR, little-endian
_STAMP_AND_FRAME = struct.Struct("<iII")  # header.stamp sec, nanosec; frame_id length
_LENGTH = struct.Struct("<I")
_POSE = struct.Struct("<7d")  # position, orientation
_TWIST = struct.Struct("<6d")  # linear, angular
_STAMP = struct.Struct("<iI")  # header.stamp sec, nanosec
_COST_AND_STATUS = struct.Struct("<dB")  # ReferenceTrajectory cost (aligned to 8), status
_COVARIANCE_BYTES = 36 * 8


def decode_odometry(raw: bytes) -> OdometryFields:
    """The :class:`OdometryFields` of a serialised nav_msgs/Odometry (a raw subscription's
    bytes), read from the CDR without building the message. Little-endian plain CDR (what
    ROS 2's DDS middlewares write) is read in place: the two strings are skipped by their
    lengths, and the doubles that follow are aligned to 8 bytes from the data's start, after
    the 4-byte encapsulation header. Any other encoding goes through rclpy's deserialisation.

    Raises
    ------
    ValueError
        A buffer too short for what its string lengths say.
    """
    if raw[:2] != _CDR_LE:
        return odometry_fields(deserialize_message(raw, Odometry))
    try:
        sec, nanosec, frame_len = _STAMP_AND_FRAME.unpack_from(raw, 4)
        o = 16 + frame_len
        o += -o % 4
        (child_len,) = _LENGTH.unpack_from(raw, o)
        o += 4 + child_len
        o += -(o - 4) % 8
        pose = _POSE.unpack_from(raw, o)
        twist = _TWIST.unpack_from(raw, o + _POSE.size + _COVARIANCE_BYTES)
    except struct.error as err:
        raise ValueError(f"truncated odometry ({len(raw)} bytes): {err}") from None
    return OdometryFields(sec + nanosec * 1e-9, pose[0:3], pose[3:7], twist[0:3], twist[3:6])


def odometry_to_eta_nu(odom: Odometry | OdometryFields) -> tuple[Array, Array]:
    """Inverse of :func:`state_to_odometry`: (eta (6,) NED, nu (6,) body FRD over ground)."""
    f = odom if isinstance(odom, OdometryFields) else odometry_fields(odom)
    pos, v, w = f.position, f.linear, f.angular
    _check("odometry position", pos, MAX_POSITION_M)
    roll, pitch, yaw = _quaternion_xyzw_to_euler(*f.orientation)
    _check("odometry linear velocity", v, MAX_SPEED_M_S)
    _check("odometry angular velocity", w, MAX_ANGULAR_RATE_RAD_S)
    return (
        np.array([pos[1], pos[0], -pos[2], roll, pitch, yaw]),
        np.array([v[0], -v[1], -v[2], w[0], -w[1], -w[2]]),
    )


def odometry_to_state7(
    msg: Odometry | OdometryFields, current_ned: Sequence[float] | Array = (0.0, 0.0, 0.0)
) -> Array:
    """The 7-state [x, y, z, psi, u, w, r] (NED; water-relative u, w) of (3-18)-(3-21) from
    odometry, removing the current ``current_ned`` (m/s in {n}) from the body velocity over
    ground: nu_r = nu - R_b^n(phi, theta, psi)^T v_c."""
    eta, nu = odometry_to_eta_nu(msg)
    return water_relative_state7(eta, nu, current_ned)


# --------------------------------------------------------------------------------------------------
# Thrust command, waypoint, DS estimate, USBL fix
# --------------------------------------------------------------------------------------------------


def thrust_to_wrench(
    thrust: Sequence[float] | Array,
    t: float,
    frame_id: str = topics.BODY_FRAME,
    out: WrenchStamped | None = None,
) -> WrenchStamped:
    """[Tu, Tw, Tr] (N, N, N m; FRD) -> WrenchStamped in body FLU at ``t`` (s); ``out``: a
    message to fill instead of a new one (as :func:`state_to_odometry`)."""
    msg = WrenchStamped() if out is None else out
    set_stamp(msg.header.stamp, t)
    msg.header.frame_id = frame_id
    msg.wrench.force.x = float(thrust[0])
    msg.wrench.force.z = -float(thrust[1])
    msg.wrench.torque.z = -float(thrust[2])
    return msg


def wrench_to_thrust(msg: WrenchStamped) -> Array:
    """Inverse of :func:`thrust_to_wrench`: [Tu, Tw, Tr] (FRD). Sway force, roll and pitch
    moments are not actuated by the reduced command and are ignored."""
    w = msg.wrench
    thrust = (w.force.x, -w.force.z, -w.torque.z)
    _check("thrust command", thrust, MAX_THRUST)
    return np.array(thrust)


def point_stamped_ned(
    position_ned: Sequence[float] | Array,
    t: float,
    frame_id: str = topics.MAP_FRAME,
    out: PointStamped | None = None,
) -> PointStamped:
    """A NED position (m) as PointStamped in ``map`` (ENU) at ``t`` (s); ``out``: a message to
    fill instead of a new one (as :func:`state_to_odometry`)."""
    msg = PointStamped() if out is None else out
    set_stamp(msg.header.stamp, t)
    msg.header.frame_id = frame_id
    pt = msg.point
    pt.x, pt.y, pt.z = float(position_ned[1]), float(position_ned[0]), -float(position_ned[2])
    return msg


def dock_estimate_to_msg(
    position_ned: Sequence[float] | Array,
    covariance_ned: Array,
    heading_rad: float,
    t: float,
    frame_id: str = topics.MAP_FRAME,
) -> PoseWithCovarianceStamped:
    """The DS pose estimate as PoseWithCovarianceStamped in ``map`` (ENU): position, the station
    heading psi_d (NED, rad; the direction the mouth faces) as orientation, and the position
    covariance (NED, m^2) rotated to ENU; the orientation block is zero (known heading)."""
    msg = PoseWithCovarianceStamped()
    msg.header = _header(t, frame_id)
    e = ned_to_enu(position_ned)
    msg.pose.pose.position = Point(x=e[0], y=e[1], z=e[2])
    msg.pose.pose.orientation = euler_to_quaternion_enu(0.0, 0.0, heading_rad)
    msg.pose.covariance = _linear_block_enu(covariance_ned)
    return msg


def _linear_block_enu(covariance_ned: Array) -> list[float]:
    """A (3, 3) NED covariance as the row-major 6 x 6 covariance of a pose or twist message
    (ENU, the angular block zero)."""
    cov = np.zeros((6, 6))
    cov[:3, :3] = ned_covariance_to_enu(covariance_ned)
    return cov.ravel().tolist()


def _linear_block_ned(covariance: Sequence[float], name: str, bound: float) -> Array:
    """The (3, 3) NED linear block of a message's 6 x 6 ENU covariance, or ValueError naming
    ``name`` if it is not finite, has a negative variance or an entry beyond ``bound``^2."""
    cov = np.asarray(covariance, dtype=float).reshape(6, 6)[:3, :3]
    if not np.all(np.isfinite(cov)) or np.any(np.diag(cov) < 0.0) or np.any(np.abs(cov) > bound**2):
        raise ValueError(f"invalid {name} diagonal {np.diag(cov).tolist()}")
    return ned_covariance_to_enu(cov)


def msg_to_dock_estimate(msg: PoseWithCovarianceStamped) -> tuple[float, Array, Array, float]:
    """Inverse of :func:`dock_estimate_to_msg`: (t (s), position (3,) NED, covariance (3, 3)
    NED, heading psi_d (rad))."""
    p = msg.pose.pose.position
    cov = _linear_block_ned(msg.pose.covariance, "station covariance", MAX_POSITION_M)
    _, _, heading = quaternion_enu_to_euler(msg.pose.pose.orientation)
    position = _checked("station position", (p.x, p.y, p.z), MAX_POSITION_M)
    return time_to_seconds(msg.header.stamp), enu_to_ned(position), cov, heading


def dock_velocity_to_msg(
    velocity_ned: Sequence[float] | Array,
    covariance_ned: Array,
    t: float,
    frame_id: str = topics.MAP_FRAME,
) -> TwistWithCovarianceStamped:
    """A moving station's velocity estimate as TwistWithCovarianceStamped in ``map`` (ENU; the
    linear block, the angular one zero), stamped ``t`` as the pose estimate it belongs to."""
    msg = TwistWithCovarianceStamped()
    msg.header = _header(t, frame_id)
    e = ned_to_enu(velocity_ned)
    msg.twist.twist.linear = Vector3(x=e[0], y=e[1], z=e[2])
    msg.twist.covariance = _linear_block_enu(covariance_ned)
    return msg


def msg_to_dock_velocity(msg: TwistWithCovarianceStamped) -> tuple[float, Array, Array]:
    """Inverse of :func:`dock_velocity_to_msg`: (t (s), velocity (3,) NED, covariance (3, 3) NED).

    Raises
    ------
    ValueError
        A non-finite or implausible velocity (beyond :data:`MAX_SPEED_M_S`) or covariance.
    """
    v = msg.twist.twist.linear
    cov = _linear_block_ned(msg.twist.covariance, "station velocity covariance", MAX_SPEED_M_S)
    velocity = _checked("station velocity", (v.x, v.y, v.z), MAX_SPEED_M_S)
    return time_to_seconds(msg.header.stamp), enu_to_ned(velocity), cov


def usbl_fix_to_measurement(msg: UsblFix) -> UsblMeasurement:
    """auv_dock_msgs/UsblFix -> the estimator's :class:`UsblMeasurement` (same frames; the
    reported noise stds go along, for the estimator's plausibility check)."""
    return UsblMeasurement(
        time_to_seconds(msg.header.stamp),
        float(msg.slant_range_m),
        float(msg.azimuth_rad),
        float(msg.elevation_rad),
        range_noise_std_m=float(msg.range_noise_std_m),
        bearing_noise_std_rad=float(msg.bearing_noise_std_rad),
    )


# --------------------------------------------------------------------------------------------------
# Trajectories, paths, no-fly zones
# --------------------------------------------------------------------------------------------------

_POINT_FIELDS = (
    "north_m",
    "east_m",
    "depth_m",
    "heading_rad",
    "surge_m_s",
    "heave_m_s",
    "yaw_rate_rad_s",
    "surge_thrust_n",
    "heave_thrust_n",
    "yaw_moment_nm",
)
#: plausible magnitudes of a trajectory point's time from the start and _POINT_FIELDS
_POINT_BOUNDS = np.array(
    [MAX_PLAN_DURATION_S, *[MAX_POSITION_M] * 3, MAX_HEADING_RAD, MAX_SPEED_M_S, MAX_SPEED_M_S]
    + [MAX_ANGULAR_RATE_RAD_S, *[MAX_THRUST] * 3]
)


def trajectory_to_msg(
    t: Array,
    x: Array,
    u: Array,
    t0: float,
    *,
    plan_id: int,
    method: str,
    formulation: str = "7-state",
    cost: float = math.nan,
    status: int = ReferenceTrajectory.STATUS_OK,
    frame_id: str = topics.MAP_NED_FRAME,
) -> ReferenceTrajectory:
    """ReferenceTrajectory (NED, ``map_ned``) from node times ``t`` (K,) in s from the plan start
    ``t0`` (absolute, s; the header stamp), states ``x`` (K, 7) and controls ``u`` (K, 3)."""
    points = [
        ReferencePoint(time_from_start_s=r[0], **dict(zip(_POINT_FIELDS, r[1:])))
        for r in _trajectory_rows(t, x, u).tolist()
    ]
    return ReferenceTrajectory(
        header=_header(t0, frame_id),
        plan_id=int(plan_id),
        method=method,
        formulation=formulation,
        cost=float(cost),
        status=int(status),
        points=points,
    )


def encode_trajectory(
    t: Array,
    x: Array,
    u: Array,
    t0: float,
    *,
    plan_id: int,
    method: str,
    formulation: str = "7-state",
    cost: float = math.nan,
    status: int = ReferenceTrajectory.STATUS_OK,
    frame_id: str = topics.MAP_NED_FRAME,
) -> bytes:
    """:func:`trajectory_to_msg` serialised as rclpy's ``serialize_message`` does it
    (little-endian plain CDR, the same bytes but for the alignment padding, which is zero here
    and left unset there), written without making the K ReferencePoint objects (about 9 us
    each: 2 ms for a 241-point plan, on the replan latency). A publisher sends them as they
    are."""
    rows = _trajectory_rows(t, x, u)
    if not 0 <= plan_id < 2**32 or not 0 <= status < 2**8:
        raise ValueError(f"plan_id {plan_id} must be a uint32 and status {status} a uint8")
    out = bytearray(_CDR_LE + b"\x00\x00")
    out += _STAMP.pack(*_stamp_parts(t0))
    _put_string(out, frame_id)
    _align(out, 4)
    out += _LENGTH.pack(plan_id)
    _put_string(out, method)
    _put_string(out, formulation)
    _align(out, 8)
    out += _COST_AND_STATUS.pack(float(cost), status)
    _align(out, 4)
    out += _LENGTH.pack(len(rows))
    if len(rows):
        _align(out, 8)
        out += rows.astype("<f8").tobytes()
    return bytes(out)


def _trajectory_rows(t: Array, x: Array, u: Array) -> Array:
    """[t, x, u] (K, 11) of a trajectory message's points, checked."""
    t, x, u = (np.asarray(a, dtype=float) for a in (t, x, u))
    if x.shape != (t.size, 7) or u.shape != (t.size, 3):
        raise ValueError(f"need t (K,), x (K, 7), u (K, 3); got {t.shape}, {x.shape}, {u.shape}")
    return np.column_stack([t, x, u])


def _align(out: bytearray, n: int) -> None:
    """Pad CDR data to a multiple of ``n`` bytes from its start (after the 4-byte header)."""
    out += bytes(-(len(out) - 4) % n)


def _put_string(out: bytearray, text: str) -> None:
    """A CDR string: its length with the terminating NUL (uint32, aligned to 4), UTF-8, NUL."""
    data = text.encode()
    _align(out, 4)
    out += _LENGTH.pack(len(data) + 1)
    out += data + b"\x00"


def msg_to_trajectory(msg: ReferenceTrajectory) -> tuple[float, Array, Array, Array]:
    """Inverse of :func:`trajectory_to_msg`: (t0 (s), t (K,), x (K, 7), u (K, 3)). Raises
    ``ValueError`` for a non-finite point or one beyond the plausible magnitudes (``MAX_*``), so
    a corrupt value stops at the edge rather than in a spline of it."""
    data = np.array(
        [[p.time_from_start_s, *(getattr(p, f) for f in _POINT_FIELDS)] for p in msg.points],
        dtype=float,
    ).reshape(-1, 11)
    if not np.all(np.isfinite(data)):
        raise ValueError(f"trajectory {msg.plan_id} has non-finite points")
    beyond = np.argwhere(np.abs(data) > _POINT_BOUNDS)
    if beyond.size:
        row, col = beyond[0]
        raise ValueError(
            f"trajectory {msg.plan_id}: point {row} {('time_from_start_s', *_POINT_FIELDS)[col]} "
            f"= {data[row, col]:g} beyond the plausible magnitude {_POINT_BOUNDS[col]:g}"
        )
    return time_to_seconds(msg.header.stamp), data[:, 0], data[:, 1:8], data[:, 8:11]


def trajectory_result_to_msg(
    result: TrajectoryResult,
    t0: float,
    plan_id: int,
    formulation: str = "7-state",
    status: int | None = None,
) -> ReferenceTrajectory:
    """ReferenceTrajectory of a generator's result at its nodes (status OK if it succeeded,
    SOLVER_FAILED otherwise, unless ``status`` is given)."""
    if status is None:
        status = (
            ReferenceTrajectory.STATUS_OK
            if result.success
            else ReferenceTrajectory.STATUS_SOLVER_FAILED
        )
    return trajectory_to_msg(
        result.t,
        result.x,
        result.u,
        t0,
        plan_id=plan_id,
        method=result.method,
        formulation=formulation,
        cost=result.cost,
        status=status,
    )


def msg_to_trajectory_result(msg: ReferenceTrajectory) -> tuple[float, TrajectoryResult]:
    """(t0, TrajectoryResult) of a message (no sampler, solver details unknown: 0 / NaN)."""
    t0, t, x, u = msg_to_trajectory(msg)
    ok = msg.status == ReferenceTrajectory.STATUS_OK
    return t0, TrajectoryResult(
        success=ok,
        status=str(msg.status),
        message="from message",
        method=msg.method,
        t=t,
        x=x,
        u=u,
        cost=float(msg.cost),
        solve_time_s=math.nan,
        iterations=0,
        n_decision_variables=0,
    )


def trajectory_to_path(
    x: Array,
    t0: float,
    t: Array | None = None,
    frame_id: str = topics.MAP_FRAME,
    out: Path | None = None,
) -> Path:
    """nav_msgs/Path (ENU, for viewers) of planned states ``x`` (K, 7) NED; poses stamped
    ``t0 + t`` (or ``t0``), oriented by the planned heading (level). ``out``: a Path to refill
    and return, its pose messages reused (as :func:`state_to_odometry`; a path has hundreds of
    poses, and making their messages is most of the cost)."""
    x = np.asarray(x, dtype=float)
    path = Path() if out is None else out
    set_stamp(path.header.stamp, t0)
    path.header.frame_id = frame_id
    offsets = np.zeros(len(x)) if t is None else np.asarray(t, dtype=float)
    poses = list(path.poses[: len(x)])
    poses += [PoseStamped() for _ in range(len(x) - len(poses))]
    for pose, row, dt in zip(poses, x.tolist(), offsets.tolist()):
        set_stamp(pose.header.stamp, t0 + dt)
        pose.header.frame_id = frame_id
        position = pose.pose.position
        position.x, position.y, position.z = row[1], row[0], -row[2]  # NED -> ENU
        _set_quaternion_enu(pose.pose.orientation, 0.0, 0.0, row[3])
    path.poses = poses
    return path


def no_fly_zones_to_msg(
    zones: Sequence[NoFlyZone], t: float, frame_id: str = topics.MAP_NED_FRAME
) -> NoFlyZoneArray:
    """NoFlyZoneArray (NED) of core zones."""
    return NoFlyZoneArray(
        header=_header(t, frame_id),
        zones=[
            NoFlyZoneMsg(north_m=z.north_m, east_m=z.east_m, depth_m=z.depth_m, radius_m=z.radius_m)
            for z in zones
        ],
    )


def msg_to_no_fly_zones(msg: NoFlyZoneArray) -> tuple[NoFlyZone, ...]:
    """Inverse of :func:`no_fly_zones_to_msg`."""
    return tuple(
        NoFlyZone(north_m=z.north_m, east_m=z.east_m, depth_m=z.depth_m, radius_m=z.radius_m)
        for z in msg.zones
    )


def _header(t: float, frame_id: str) -> Header:
    return Header(stamp=seconds_to_time(t), frame_id=frame_id)
