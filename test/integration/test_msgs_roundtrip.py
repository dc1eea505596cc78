"""auv_dock_msgs: every message survives a real publisher/subscriber pair and CDR serialization.

Each sample sets every field to a non-default value (checked), so a field dropped or mangled on the
way fails the comparison.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import pytest
from builtin_interfaces.msg import Time
from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Header

from auv_dock_msgs.msg import (
    DockingReport,
    NoFlyZone,
    NoFlyZoneArray,
    PlannerStatus,
    ReferencePoint,
    ReferenceTrajectory,
    UsblFix,
)


def _header(sec: int) -> Header:
    return Header(stamp=Time(sec=sec, nanosec=123_456_789), frame_id='map_ned')


def _point(k: int) -> ReferencePoint:
    return ReferencePoint(
        time_from_start_s=0.5 + k,
        north_m=10.25 + k,
        east_m=-3.5 - k,
        depth_m=7.75 + 0.5 * k,
        heading_rad=0.3 - 0.1 * k,
        surge_m_s=1.5 + 0.01 * k,
        heave_m_s=-0.125 * (k + 1),
        yaw_rate_rad_s=0.02 * (k + 1),
        surge_thrust_n=45.0 + k,
        heave_thrust_n=-12.5 - k,
        yaw_moment_nm=3.25 * (k + 1),
    )


def _usbl_fix() -> UsblFix:
    return UsblFix(
        header=_header(11),
        slant_range_m=123.456,
        azimuth_rad=-0.7853981633974483,
        elevation_rad=0.2617993877991494,
        sound_speed_m_s=1500.5,
        range_noise_std_m=0.25,
        bearing_noise_std_rad=math.radians(0.5),
    )


def _reference_point() -> ReferencePoint:
    return _point(1)


def _reference_trajectory() -> ReferenceTrajectory:
    return ReferenceTrajectory(
        header=_header(12),
        plan_id=42,
        method='lgl',
        formulation='10-state',
        cost=17.125,
        status=ReferenceTrajectory.STATUS_FALLBACK,
        points=[_point(k) for k in range(5)],
    )


def _planner_status() -> PlannerStatus:
    return PlannerStatus(
        header=_header(13),
        plan_id=7,
        method='idvd',
        accepted=True,
        reason='cost decreased by 12 %',
        solve_time_s=0.0375,
        iterations=23,
        cost=4.5,
        fallback_in_use=True,
        active_plan_id=6,
        phase='terminal',
    )


def _no_fly_zone() -> NoFlyZone:
    return NoFlyZone(north_m=50.5, east_m=-20.25, depth_m=12.0, radius_m=5.5)


def _no_fly_zone_array() -> NoFlyZoneArray:
    return NoFlyZoneArray(
        header=_header(14),
        zones=[
            NoFlyZone(north_m=50.5, east_m=-20.25, depth_m=12.0, radius_m=5.5),
            NoFlyZone(north_m=-8.0, east_m=31.0, depth_m=4.5, radius_m=2.0),
        ],
    )


def _docking_report() -> DockingReport:
    return DockingReport(
        header=_header(15),
        position_error_m=0.31,
        heading_error_rad=0.05,
        surge_error_m_s=0.12,
        heave_error_m_s=0.04,
        yaw_rate_error_rad_s=0.01,
        position_tolerance_m=0.5,
        heading_tolerance_rad=0.0872664626,
        surge_tolerance_m_s=0.2,
        heave_tolerance_m_s=0.1,
        yaw_rate_tolerance_rad_s=0.02,
        position_ok=True,
        heading_ok=True,
        surge_ok=True,
        heave_ok=True,
        yaw_rate_ok=True,
        arrived=True,
        capture_radial_m=0.21,
        approach_angle_rad=0.03,
        mouth_radius_m=0.5,
        approach_tolerance_rad=0.5236,
        captured=True,
        nfz_min_clearance_m=1.25,
        success=True,
        message="docked",
    )


SAMPLES: dict[str, Callable[[], Any]] = {
    'UsblFix': _usbl_fix,
    'ReferencePoint': _reference_point,
    'ReferenceTrajectory': _reference_trajectory,
    'PlannerStatus': _planner_status,
    'NoFlyZone': _no_fly_zone,
    'NoFlyZoneArray': _no_fly_zone_array,
    'DockingReport': _docking_report,
}


def _is_message(value: Any) -> bool:
    return hasattr(type(value), 'get_fields_and_field_types')


def as_tree(msg: Any) -> dict[str, Any]:
    """Nested dict of every field of a generated message (sequences become lists)."""
    tree: dict[str, Any] = {}
    for name in type(msg).get_fields_and_field_types():
        value = getattr(msg, name)
        if _is_message(value):
            value = as_tree(value)
        elif isinstance(value, (list, tuple)):
            value = [as_tree(v) if _is_message(v) else v for v in value]
        tree[name] = value
    return tree


def default_leaves(msg: Any, path: str = '') -> list[str]:
    """Paths of the leaf fields of ``msg`` that still hold their default value."""
    found = []
    default = type(msg)()
    for name in type(msg).get_fields_and_field_types():
        value, dflt = getattr(msg, name), getattr(default, name)
        where = f'{path}{name}'
        if _is_message(value):
            found += default_leaves(value, where + '.')
        elif isinstance(value, (list, tuple)):
            if len(value) == 0:
                found.append(where)
            for k, v in enumerate(value):
                if _is_message(v):
                    found += default_leaves(v, f'{where}[{k}].')
        elif value == dflt:
            found.append(where)
    return found


@pytest.mark.parametrize('name', sorted(SAMPLES))
def test_samples_set_every_field(name: str) -> None:
    # Guards the round-trip tests: a field left at its default could not reveal a loss.
    # ReferencePoint k=0 starts with time_from_start_s=0.5, so no sample leaf is zero.
    assert default_leaves(SAMPLES[name]()) == []


def test_reference_trajectory_status_constants() -> None:
    assert (
        ReferenceTrajectory.STATUS_OK,
        ReferenceTrajectory.STATUS_INFEASIBLE,
        ReferenceTrajectory.STATUS_SOLVER_FAILED,
        ReferenceTrajectory.STATUS_FALLBACK,
    ) == (0, 1, 2, 3)


@pytest.mark.parametrize('name', sorted(SAMPLES))
def test_serialization_roundtrip(name: str) -> None:
    sent = SAMPLES[name]()
    data = serialize_message(sent)
    assert isinstance(data, bytes) and len(data) > 0
    received = deserialize_message(data, type(sent))
    assert as_tree(received) == as_tree(sent)
    assert received == sent


@pytest.mark.parametrize('name', sorted(SAMPLES))
def test_publish_subscribe_roundtrip(name, ros_context, ros_executor, spin_until) -> None:
    from rclpy.node import Node

    sent = SAMPLES[name]()
    msg_type = type(sent)
    qos = QoSProfile(
        depth=10, reliability=QoSReliabilityPolicy.RELIABLE, durability=QoSDurabilityPolicy.VOLATILE
    )
    received: list[Any] = []
    pub_node = Node('roundtrip_pub', context=ros_context)
    sub_node = Node('roundtrip_sub', context=ros_context)
    try:
        topic = f'roundtrip/{name.lower()}'
        publisher = pub_node.create_publisher(msg_type, topic, qos)
        sub_node.create_subscription(msg_type, topic, received.append, qos)
        ros_executor.add_node(pub_node)
        ros_executor.add_node(sub_node)

        assert spin_until(ros_executor, lambda: publisher.get_subscription_count() >= 1, 10.0), (
            'subscriber was not discovered'
        )
        publisher.publish(sent)
        assert spin_until(ros_executor, lambda: len(received) >= 1, 10.0), 'nothing received'
    finally:
        pub_node.destroy_node()
        sub_node.destroy_node()

    assert len(received) == 1
    assert type(received[0]) is msg_type
    assert as_tree(received[0]) == as_tree(sent)
