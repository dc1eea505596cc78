"""Frames and message conversions at the node edge (nodes/conversions.py): every round trip with
random values, and the frame conventions against independent constructions (rotation matrices)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from scipy.spatial.transform import Rotation

from auv_dock_guidance.core.config import NoFlyZone
from auv_dock_guidance.core.estimation import rotation_body_to_ned
from auv_dock_guidance.core.frames import ned_to_body, water_relative_state7
from auv_dock_guidance.core.result import TrajectoryResult
from auv_dock_guidance.nodes import conversions as cv
from auv_dock_msgs.msg import ReferenceTrajectory, UsblFix

RNG = np.random.default_rng(20261213)
T = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
F = np.diag([1.0, -1.0, -1.0])


def _angles(n: int = 200) -> np.ndarray:
    return np.column_stack(
        [
            RNG.uniform(-math.pi, math.pi, n),
            RNG.uniform(-1.5, 1.5, n),
            RNG.uniform(-math.pi, math.pi, n),
        ]
    )


def _quat_matrix(q) -> np.ndarray:
    return Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix()


def test_time_round_trip() -> None:
    for t in [0.0, 1e-9, 0.05, 12.345678901, 1.7e9 + 0.25, *RNG.uniform(0, 1e6, 100)]:
        # exact to the nanosecond, or to the float's own resolution for epoch-sized times
        tol = max(1e-9, 4.0 * math.ulp(float(t)))
        assert cv.time_to_seconds(cv.seconds_to_time(float(t))) == pytest.approx(t, abs=tol)
    for sec, ns in [(0, 0), (1, 999_999_999), (86_400, 50_000_000), (123_456, 1)]:
        back = cv.seconds_to_time(cv.time_to_seconds(cv.Time(sec=sec, nanosec=ns)))
        assert (back.sec, back.nanosec) == (sec, ns)
    with pytest.raises(ValueError):
        cv.seconds_to_time(math.nan)
    with pytest.raises(ValueError):
        cv.seconds_to_time(-1.0)


def test_vectors_are_involutions_with_the_right_axes() -> None:
    v = RNG.normal(size=(100, 3))
    for a in v:
        np.testing.assert_array_equal(cv.enu_to_ned(cv.ned_to_enu(a)), a)
        np.testing.assert_array_equal(cv.flu_to_frd(cv.frd_to_flu(a)), a)
    np.testing.assert_array_equal(cv.ned_to_enu([1.0, 2.0, 3.0]), [2.0, 1.0, -3.0])  # depth 3 m
    np.testing.assert_array_equal(cv.frd_to_flu([1.0, 2.0, 3.0]), [1.0, -2.0, -3.0])


def test_quaternion_is_the_enu_flu_rotation_and_round_trips() -> None:
    for roll, pitch, yaw in _angles():
        q = cv.euler_to_quaternion_enu(roll, pitch, yaw)
        assert q.x**2 + q.y**2 + q.z**2 + q.w**2 == pytest.approx(1.0)
        # independent truth: R_enu_flu = T R_ned_frd F
        np.testing.assert_allclose(
            _quat_matrix(q), T @ rotation_body_to_ned(roll, pitch, yaw) @ F, atol=1e-12
        )
        back = cv.quaternion_enu_to_euler(q)
        np.testing.assert_allclose(back, (roll, pitch, yaw), atol=1e-9)


def test_euler_ned_enu_round_trip_and_matches_the_quaternion() -> None:
    for roll, pitch, yaw in _angles():
        enu = cv.euler_ned_to_enu(roll, pitch, yaw)
        np.testing.assert_allclose(cv.euler_enu_to_ned(*enu), (roll, pitch, yaw), atol=1e-12)
        q = cv.euler_to_quaternion_enu(roll, pitch, yaw)
        # scipy's intrinsic ZYX (yaw, pitch, roll) of the ENU quaternion
        yaw_e, pitch_e, roll_e = Rotation.from_quat([q.x, q.y, q.z, q.w]).as_euler("ZYX")
        np.testing.assert_allclose(
            np.remainder(np.subtract((roll_e, pitch_e, yaw_e), enu) + math.pi, 2 * math.pi)
            - math.pi,
            0.0,
            atol=1e-9,
        )


def test_heading_conventions() -> None:
    # NED yaw 0 (north) is ENU yaw +90 deg; NED yaw 90 (east) is ENU yaw 0
    q = cv.euler_to_quaternion_enu(0.0, 0.0, 0.0)
    assert Rotation.from_quat([q.x, q.y, q.z, q.w]).as_euler("ZYX")[0] == pytest.approx(math.pi / 2)
    q = cv.euler_to_quaternion_enu(0.0, 0.0, math.pi / 2)
    assert Rotation.from_quat([q.x, q.y, q.z, q.w]).as_euler("ZYX")[0] == pytest.approx(0.0)


def test_odometry_round_trip_and_body_twist() -> None:
    for _ in range(100):
        eta = np.concatenate([RNG.uniform(-200, 200, 3), _angles(1)[0]])
        nu = RNG.normal(size=6)
        t = float(RNG.uniform(0, 1e4))
        msg = cv.state_to_odometry(eta, nu, t)
        assert msg.header.frame_id == "map" and msg.child_frame_id == "base_link"
        eta2, nu2 = cv.odometry_to_eta_nu(msg)
        np.testing.assert_allclose(eta2, eta, atol=1e-9)
        np.testing.assert_allclose(nu2, nu, atol=1e-12)
        assert cv.time_to_seconds(msg.header.stamp) == pytest.approx(t, abs=1e-9)
        # the ENU velocity of the FLU twist equals the NED velocity of the FRD one
        v_enu = _quat_matrix(msg.pose.pose.orientation) @ [
            msg.twist.twist.linear.x,
            msg.twist.twist.linear.y,
            msg.twist.twist.linear.z,
        ]
        np.testing.assert_allclose(
            cv.enu_to_ned(v_enu), rotation_body_to_ned(*eta[3:6]) @ nu[0:3], atol=1e-9
        )


def test_odometry_read_from_its_cdr_bytes_as_from_the_message() -> None:
    # every alignment the two strings can leave the doubles at, random values, and covariances
    # (which the reader skips by their size)
    for k in range(200):
        msg = cv.state_to_odometry(
            np.concatenate([RNG.uniform(-1e3, 1e3, 3), _angles(1)[0]]),
            RNG.normal(size=6),
            float(RNG.uniform(0, 1e6)),
            frame_id="m" * (k % 13),
            child_frame_id="b" * (k % 7),
        )
        msg.pose.covariance = RNG.normal(size=36)
        msg.twist.covariance = RNG.normal(size=36)
        raw = serialize_message(msg)
        assert raw[:2] == b"\x00\x01"  # little-endian plain CDR: the in-place read
        fields = cv.decode_odometry(raw)
        assert fields == cv.odometry_fields(msg)
        for a, b in zip(cv.odometry_to_eta_nu(fields), cv.odometry_to_eta_nu(msg), strict=True):
            np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match="truncated odometry"):
        cv.decode_odometry(raw[:-300])
    # any other representation id goes to rclpy's deserialisation: here it reports the
    # little-endian bytes under a big-endian id as the corrupt message they are
    with pytest.raises(Exception, match="failed to deserialize"):  # rclpy's RMWError
        cv.decode_odometry(b"\x00\x00" + raw[2:])


def test_state7_removes_the_current() -> None:
    eta = np.array([10.0, 20.0, 5.0, 0.02, -0.03, 0.7])
    nu_r = np.array([0.5, 0.01, -0.05, 0.0, 0.0, 0.03])
    current = np.array([0.25, 0.25, 0.0])
    rot = rotation_body_to_ned(*eta[3:6])
    nu_ground = nu_r.copy()
    nu_ground[0:3] += rot.T @ current
    msg = cv.state_to_odometry(eta, nu_ground, 1.0)
    x7 = cv.odometry_to_state7(msg, current)
    np.testing.assert_allclose(x7, [10.0, 20.0, 5.0, 0.7, 0.5, -0.05, 0.03], atol=1e-12)
    # without current the ground velocity is read back
    assert cv.odometry_to_state7(msg)[4] == pytest.approx(nu_ground[0])


def test_body_velocities_against_the_rotation_matrix() -> None:
    for angles in _angles(100):
        eta = np.concatenate([RNG.normal(scale=50.0, size=3), angles])
        nu = RNG.normal(scale=0.5, size=6)
        current = RNG.normal(scale=0.3, size=3)
        in_body = rotation_body_to_ned(*angles).T @ current
        np.testing.assert_allclose(ned_to_body(*angles, current), in_body, atol=1e-12)
        rel = nu[0:3] - in_body
        want = [*eta[0:3], eta[5], rel[0], rel[2], nu[5]]
        np.testing.assert_allclose(water_relative_state7(eta, nu, current), want, atol=1e-12)
        # a horizontal current may be given as (north, east)
        np.testing.assert_array_equal(
            water_relative_state7(eta, nu, current[:2]),
            water_relative_state7(eta, nu, [*current[:2], 0.0]),
        )


def test_wrench_round_trip_and_signs() -> None:
    for thrust in RNG.normal(scale=20, size=(100, 3)):
        msg = cv.thrust_to_wrench(thrust, 3.5)
        np.testing.assert_allclose(cv.wrench_to_thrust(msg), thrust)
        assert msg.header.frame_id == "base_link"
    msg = cv.thrust_to_wrench([10.0, 2.0, 3.0], 0.0)
    assert (msg.wrench.force.x, msg.wrench.force.z, msg.wrench.torque.z) == (10.0, -2.0, -3.0)


def test_dock_estimate_round_trip() -> None:
    for _ in range(50):
        p = RNG.uniform(-200, 200, 3)
        a = RNG.normal(size=(3, 3))
        cov = a @ a.T
        heading = float(RNG.uniform(-math.pi, math.pi))
        msg = cv.dock_estimate_to_msg(p, cov, heading, 42.5)
        t, p2, cov2, h2 = cv.msg_to_dock_estimate(msg)
        assert t == pytest.approx(42.5)
        np.testing.assert_allclose(p2, p)
        np.testing.assert_allclose(cov2, cov, atol=1e-12)
        assert math.remainder(h2 - heading, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    # variance along north (NED x) is ENU y's
    msg = cv.dock_estimate_to_msg([1, 2, 3], np.diag([4.0, 1.0, 0.25]), 0.0, 0.0)
    assert msg.pose.covariance[7] == 4.0 and msg.pose.covariance[0] == 1.0


def test_point_stamped_and_usbl_fix() -> None:
    pt = cv.point_stamped_ned([150.0, 75.0, 10.0], 2.0)
    assert (pt.point.x, pt.point.y, pt.point.z, pt.header.frame_id) == (75.0, 150.0, -10.0, "map")
    fix = UsblFix(slant_range_m=40.0, azimuth_rad=0.1, elevation_rad=0.2)
    fix.header.stamp = cv.seconds_to_time(80.0)
    m = cv.usbl_fix_to_measurement(fix)
    assert (m.stamp_s, m.slant_range_m, m.azimuth_rad, m.elevation_rad) == (80.0, 40.0, 0.1, 0.2)


def _random_plan(k: int = 30) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.cumsum(RNG.uniform(0.5, 5.0, k)) - 0.5
    t[0] = 0.0
    return t, RNG.normal(size=(k, 7)), RNG.normal(size=(k, 3))


def test_trajectory_round_trip() -> None:
    t, x, u = _random_plan()
    msg = cv.trajectory_to_msg(t, x, u, 123.25, plan_id=7, method="idvd", cost=0.25)
    assert msg.header.frame_id == "map_ned" and msg.plan_id == 7 and len(msg.points) == t.size
    t0, t2, x2, u2 = cv.msg_to_trajectory(msg)
    assert t0 == pytest.approx(123.25)
    np.testing.assert_array_equal(t2, t)
    np.testing.assert_array_equal(x2, x)
    np.testing.assert_array_equal(u2, u)
    with pytest.raises(ValueError):
        cv.trajectory_to_msg(t, x[:-1], u, 0.0, plan_id=1, method="idvd")


@pytest.mark.parametrize(
    ("column", "field", "value"),
    [
        (0, "time_from_start_s", 2e6),
        (3, "depth_m", -1e308),
        (6, "heave_m_s", 60.0),
        (10, "yaw_moment_nm", 1e308),
        (4, "heading_rad", float("nan")),
    ],
)
def test_a_trajectory_point_beyond_plausible_magnitudes_is_rejected_naming_it(
    column: int, field: str, value: float
) -> None:
    t, x, u = _random_plan(5)
    data = np.column_stack([t, x, u])
    data[3, column] = value
    msg = cv.trajectory_to_msg(data[:, 0], data[:, 1:8], data[:, 8:], 0.0, plan_id=4, method="m")
    expected = "non-finite points" if np.isnan(value) else f"point 3 {field} = {value:g} beyond"
    with pytest.raises(ValueError, match=re.escape(expected)):
        cv.msg_to_trajectory(msg)


@pytest.mark.parametrize("k", [0, 1, 241])
@pytest.mark.parametrize(
    ("method", "formulation", "frame_id"),
    [("idvd", "7-state", "map_ned"), ("lgr-hp", "10-state", "m"), ("", "", ""), ("é", "ab", "abc")],
)
def test_encoded_trajectory_is_the_serialised_message(
    k: int, method: str, formulation: str, frame_id: str
) -> None:
    """Every string length modulo 4 and empty, one and many points: rclpy reads the encoded
    bytes as the message trajectory_to_msg makes, and its own serialisation is as long."""
    t, x, u = _random_plan(k) if k else (np.zeros(0), np.zeros((0, 7)), np.zeros((0, 3)))
    kw = {"plan_id": 2**32 - 1, "method": method, "formulation": formulation, "cost": 0.75}
    msg = cv.trajectory_to_msg(t, x, u, 12.3456789, status=3, frame_id=frame_id, **kw)
    raw = cv.encode_trajectory(t, x, u, 12.3456789, status=3, frame_id=frame_id, **kw)
    assert deserialize_message(raw, ReferenceTrajectory) == msg
    assert len(raw) == len(serialize_message(msg))
    nan_cost = cv.encode_trajectory(t, x, u, 0.0, plan_id=0, method=method)
    assert math.isnan(deserialize_message(nan_cost, ReferenceTrajectory).cost)
    for bad in ({"plan_id": -1}, {"plan_id": 2**32}, {"status": 256}):
        with pytest.raises(ValueError, match="uint"):
            cv.encode_trajectory(t, x, u, 0.0, **{"plan_id": 1, "method": "idvd", **bad})
    with pytest.raises(ValueError, match="need t"):
        cv.encode_trajectory(t, x[:, :6], u, 0.0, plan_id=1, method="idvd")


def test_trajectory_result_round_trip() -> None:
    t, x, u = _random_plan()
    res = TrajectoryResult(
        success=True,
        status="ok",
        message="",
        method="idvd",
        t=t,
        x=x,
        u=u,
        cost=0.3,
        solve_time_s=0.01,
        iterations=5,
        n_decision_variables=7,
    )
    msg = cv.trajectory_result_to_msg(res, 5.0, plan_id=3)
    assert msg.status == ReferenceTrajectory.STATUS_OK and msg.method == "idvd"
    t0, back = cv.msg_to_trajectory_result(msg)
    assert t0 == 5.0 and back.success and back.cost == 0.3
    np.testing.assert_array_equal(back.x, x)
    failed = cv.trajectory_result_to_msg(
        TrajectoryResult(False, "x", "", "idvd", t, x, u, 0.0, 0.0, 0, 0), 0.0, plan_id=4
    )
    assert failed.status == ReferenceTrajectory.STATUS_SOLVER_FAILED
    assert not cv.msg_to_trajectory_result(failed)[1].success


def test_path_is_enu() -> None:
    t, x, _ = _random_plan(5)
    path = cv.trajectory_to_path(x, 10.0, t)
    assert path.header.frame_id == "map" and len(path.poses) == 5
    for pose, row, tk in zip(path.poses, x, t):
        p = pose.pose.position
        np.testing.assert_allclose(cv.enu_to_ned((p.x, p.y, p.z)), row[0:3])
        assert cv.quaternion_enu_to_euler(pose.pose.orientation)[2] == pytest.approx(
            math.remainder(row[3], 2 * math.pi), abs=1e-9
        )
        assert cv.time_to_seconds(pose.header.stamp) == pytest.approx(10.0 + tk, abs=1e-9)


def test_path_refilled_in_place_equals_a_new_one() -> None:
    t, x, _ = _random_plan(9)
    out = cv.trajectory_to_path(x, 0.0, t, frame_id="other")
    for k in (3, 9, 12):  # fewer, as many and more poses than the message holds
        t_k, x_k, _ = _random_plan(k)
        refilled = cv.trajectory_to_path(x_k, 5.0, t_k, out=out)
        assert refilled is out and refilled == cv.trajectory_to_path(x_k, 5.0, t_k)


def test_no_fly_zones_round_trip() -> None:
    zones = tuple(
        NoFlyZone(*RNG.uniform(-100, 100, 2), float(RNG.uniform(0, 20)), float(RNG.uniform(0.5, 5)))
        for _ in range(6)
    )
    msg = cv.no_fly_zones_to_msg(zones, 1.0)
    assert msg.header.frame_id == "map_ned"
    assert cv.msg_to_no_fly_zones(msg) == zones
