"""``dock_estimator``: docking-station position from USBL fixes and the vehicle's odometry
(thesis 5.4, (5-35)), a thin managed-node adapter over :mod:`auv_dock_guidance.core.estimation`.

Subscribes ``auv_dock_msgs/UsblFix`` (:data:`topics.USBL_FIX`) and ``nav_msgs/Odometry``
(:data:`topics.ODOMETRY`), both with the sensor QoS ``sensor_qos`` (best effort by default: it
matches reliable and best-effort drivers); publishes ``geometry_msgs/PoseWithCovarianceStamped``
on :data:`topics.DOCK_ESTIMATE` (``map``, ENU; reliable, transient local) after each accepted
fix: the filtered position with its covariance and, as orientation, the station heading (the
scenario's, or ``station_heading_deg``; the USBL gives position only). With the
constant-velocity model (a moving station, docs/design.md §17) it first publishes the velocity
estimate as ``geometry_msgs/TwistWithCovarianceStamped`` on :data:`topics.DOCK_VELOCITY`, with
the pose's stamp. Each rejected fix is
counted and logged (rate-limited) with the estimator's reason. The fix queue keeps every fix
until it is processed (``fix_queue_depth: 0``, KEEP_ALL), so a burst is never dropped unseen;
fixes the middleware reports lost (gaps of a best-effort stream) are counted (diagnostics
``fixes_lost``). A finite ``fix_queue_depth`` drops the oldest of a full queue without notice.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from geometry_msgs.msg import PoseWithCovarianceStamped, TwistWithCovarianceStamped
from nav_msgs.msg import Odometry
from rclpy.event_handler import QoSMessageLostInfo, SubscriptionEventCallbacks

from auv_dock_msgs.msg import UsblFix

from ..core.config import ANGLE_DEG, default_config_dir, load_scenario
from ..core.estimation import (
    HELD,
    DockEstimator,
    EstimateUpdate,
    EstimatorSettings,
    NavigationHistory,
    NavigationPose,
    UsblMeasurement,
)
from . import conversions as conv
from . import topics
from .base import OK, WARN, ManagedNode, StampOrder
from .entry import spin_node
from .parameters import declare_settings, load_node_settings, scenario_name, with_scenario_overrides

__all__ = ["DockEstimatorNode", "DockEstimatorNodeSettings", "main"]

NODE_NAME = "dock_estimator"
SECTION = f"{NODE_NAME}.ros__parameters"


@dataclass(frozen=True)
class DockEstimatorNodeSettings:
    """Node-level keys of ``config/nodes/dock_estimator.yaml`` (the filter's are
    :class:`~auv_dock_guidance.core.estimation.EstimatorSettings`)."""

    scenario: str = "s5_thesis"
    station_heading_from_scenario: bool = True
    station_heading_deg: float = field(default=225.0, metadata=ANGLE_DEG())
    use_scenario_prior: bool = False
    sensor_qos: topics.SensorQos = topics.sensor_qos_field()
    fix_queue_depth: int = field(default=0, metadata={"min": 0, "max": 100000})


def config_file(config_dir: Path | None = None) -> Path:
    """``<config_dir>/nodes/dock_estimator.yaml``."""
    return (
        Path(config_dir if config_dir is not None else default_config_dir())
        / "nodes"
        / f"{NODE_NAME}.yaml"
    )


class DockEstimatorNode(ManagedNode):
    """The estimator node; ``kwargs`` go to :class:`rclpy.node.Node` (``context``,
    ``parameter_overrides``, ``namespace``, ...).

    Parameters
    ----------
    config_dir : configuration directory (default :func:`default_config_dir`).
    """

    def __init__(self, *, config_dir: Path | None = None, **kwargs) -> None:
        super().__init__(NODE_NAME, **kwargs)
        source = config_file(config_dir)
        node_defaults, filter_defaults = load_node_settings(
            source, SECTION, (DockEstimatorNodeSettings, EstimatorSettings)
        )
        scenario = load_scenario(scenario_name(self, node_defaults.scenario), config_dir)
        if scenario.online is not None:  # the sensor's noise model, the scenario's tuning
            filter_defaults = with_scenario_overrides(
                self, filter_defaults, scenario.online.estimator_parameters()
            )
        self.node_settings: DockEstimatorNodeSettings = declare_settings(
            self, node_defaults, source, SECTION
        )
        self.filter_settings: EstimatorSettings = declare_settings(
            self, filter_defaults, source, SECTION
        )
        self.station_heading_rad = (
            float(scenario.dock.heading_rad)
            if self.node_settings.station_heading_from_scenario
            else math.radians(self.node_settings.station_heading_deg)
        )
        self._prior = scenario.dock.position if self.node_settings.use_scenario_prior else None
        self.estimator = DockEstimator(self.filter_settings, prior_position=self._prior)
        self._navigation = NavigationHistory(self.filter_settings.navigation_buffer_s)
        #: fixes that came before any odometry, held for the first one
        self._waiting: list[UsblMeasurement] = []
        #: every processed fix's outcome, in order (for tests and diagnostics)
        self.updates: list[EstimateUpdate] = []
        self.fixes_lost = 0
        self._odometry_order = StampOrder("odometry")
        self._endpoints: list = []
        self.start()

    # -- lifecycle --------------------------------------------------------------------------------
    def configure(self) -> None:
        s = self.node_settings
        self._pub = self.create_lifecycle_publisher(
            PoseWithCovarianceStamped, topics.DOCK_ESTIMATE, topics.LATCHED
        )
        #: a moving station's velocity (motion_model constant_velocity), before each pose
        self._velocity_pub = (
            self.create_lifecycle_publisher(
                TwistWithCovarianceStamped, topics.DOCK_VELOCITY, topics.LATCHED
            )
            if self.filter_settings.motion_model == "constant_velocity"
            else None
        )
        lost = SubscriptionEventCallbacks(message_lost=self._on_fixes_lost)
        self._endpoints = [
            self._pub,
            *([self._velocity_pub] if self._velocity_pub is not None else []),
            self.create_subscription(
                Odometry,
                topics.ODOMETRY,
                self.guarded("odometry", self._on_odometry),
                topics.sensor_qos(s.sensor_qos),
                raw=True,  # read by conv.decode_odometry
            ),
            self.create_subscription(
                UsblFix,
                topics.USBL_FIX,
                self.guarded("usbl_fix", self._on_fix),
                topics.sensor_qos(s.sensor_qos, s.fix_queue_depth),
                event_callbacks=lost,
            ),
        ]

    def cleanup(self) -> None:
        self.release(self._endpoints)
        self.estimator = DockEstimator(self.filter_settings, prior_position=self._prior)
        self._navigation.clear()
        self._waiting = []

    # -- inputs -----------------------------------------------------------------------------------
    def _on_fixes_lost(self, info: QoSMessageLostInfo) -> None:
        self.fixes_lost = int(info.total_count)
        self.reject(
            "usbl_fix",
            f"{info.total_count_change} fixes lost in the middleware "
            f"({info.total_count} in all): the queue is too short for the burst",
        )

    def _on_odometry(self, raw: bytes) -> None:
        odometry = conv.decode_odometry(raw)
        eta, _ = conv.odometry_to_eta_nu(odometry)
        stamp = odometry.stamp_s
        if self._odometry_order.check(stamp, self._now()):
            self._navigation.clear()  # the clock went back: a new run
        elif self._navigation.latest is not None and stamp <= self._navigation.latest.stamp_s:
            return  # a repeated or late stamp (within the order tolerance)
        self._navigation.append(NavigationPose(stamp, eta[0:3], eta[3:6]))
        self._release_waiting(stamp)

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_fix(self, msg: UsblFix) -> None:
        fix = conv.usbl_fix_to_measurement(msg)
        self._release_waiting(math.inf)  # a newer fix: held ones wait no longer
        if not self._navigation:
            # no odometry yet: at start-up the first one may still be on its way (topics are
            # not ordered with each other), so the fix waits for it
            self._waiting.append(fix)
            return
        self._process(fix)

    def _release_waiting(self, up_to_s: float) -> None:
        """Process the held fixes stamped at or before ``up_to_s``, in order."""
        ready = [f for f in self._waiting if f.stamp_s <= up_to_s]
        self._waiting = [f for f in self._waiting if f.stamp_s > up_to_s]
        for fix in ready:
            self._process(fix)

    def _process(self, fix: UsblMeasurement) -> None:
        update = self.estimator.update(fix, self._navigation.at(fix.stamp_s), self._now())
        self.updates.append(update)
        if update.category == HELD:  # kept for the consensus of the first fixes
            self.get_logger().info(f"USBL fix stamped {fix.stamp_s:.3f} s held: {update.reason}")
            return
        if not update.accepted:
            self.reject("usbl_fix", f"{update.reason} (fix stamped {fix.stamp_s:.3f} s)")
            return
        position, covariance = self.estimator.position, self.estimator.covariance
        assert position is not None and covariance is not None
        velocity, velocity_cov = self.estimator.velocity, self.estimator.velocity_covariance
        if self._velocity_pub is not None and velocity is not None and velocity_cov is not None:
            # first: a planner holds a moving station's pose until its velocity is there
            self._velocity_pub.publish(
                conv.dock_velocity_to_msg(
                    velocity, velocity_cov, fix.stamp_s, frame_id=self.frames.map
                )
            )
        self._pub.publish(
            conv.dock_estimate_to_msg(
                position,
                covariance,
                self.station_heading_rad,
                fix.stamp_s,
                frame_id=self.frames.map,
            )
        )
        sd = np.sqrt(np.diag(covariance))
        # one line per fix (1 Hz with a real USBL, ~1 ms each in rclpy): debug level
        self.get_logger().debug(
            f"DS estimate (NED) {np.round(position, 2).tolist()} m, 1-sigma "
            f"{np.round(sd, 2).tolist()} m from a fix at {fix.slant_range_m:.1f} m; {update.reason}"
        )

    # -- diagnostics ------------------------------------------------------------------------------
    def diagnostic_values(self) -> tuple[int, str, dict[str, object]]:
        e = self.estimator
        position, covariance = e.position, e.covariance
        locked = position is not None and covariance is not None
        values: dict[str, object] = {
            "locked": locked,
            "fixes_lost": self.fixes_lost,
            "fixes_waiting_for_odometry": len(self._waiting),
            **{f"fixes_{k}": v for k, v in e.stats.as_dict().items()},
        }
        if position is not None and covariance is not None:  # locked
            sd = np.sqrt(np.diag(covariance))
            values.update(
                {
                    "north_m": position[0],
                    "east_m": position[1],
                    "depth_m": position[2],
                    "sigma_north_m": sd[0],
                    "sigma_east_m": sd[1],
                    "sigma_depth_m": sd[2],
                    "last_fix_s": e.stamp_s,
                }
            )
            return OK, "station locked", values
        return WARN, "no station estimate yet", values


def main(argv: list[str] | None = None) -> int:
    """Console entry:
    ``dock_estimator --ros-args --params-file config/nodes/dock_estimator.yaml``."""
    return spin_node(DockEstimatorNode, argv)
