"""``vehicle_sim``: the simulated vehicle on topics (thesis 3.4 SITLSP), a thin adapter over
:class:`auv_dock_sim.core.simulator.Simulator`.

Owns the clock: it runs on wall time (``use_sim_time`` must stay false) and publishes
``rosgraph_msgs/Clock`` on :data:`topics.CLOCK`, one step at a time. Per step it publishes the
estimated odometry (:data:`topics.ODOMETRY`) and the ground truth (:data:`topics.ODOMETRY_TRUTH`)
(``map`` ENU / ``base_link`` FLU, velocity over ground; the truth only while subscribed) before
the clock, a ``UsblFix``
(:data:`topics.USBL_FIX`) every ``usbl_period_s``, and once, at the arrival at the funnel or the
mission timeout, a ``DockingReport`` (:data:`topics.DOCKING_REPORT`, latched): the simulator's
:class:`~auv_dock_sim.core.docking.DockingVerdict` whole (:func:`verdict_to_msg`). It applies the
latest ``WrenchStamped`` (:data:`topics.THRUST_COMMAND`) at the next step (zero-order hold) and
reads the planned arrival surge from :data:`topics.TRAJECTORY` when the scenario leaves it free.

Pacing: ``real_time_factor`` X > 0 steps on a wall timer of period dt / X. With 0 (as fast as
possible) :meth:`VehicleSimNode.run_until_done` drives the executor: publish, then spin until a
thrust command stamped at the new time has arrived (lockstep; the controller's rate should equal
``step_rate_hz``, at most ``lockstep_timeout_s`` of wall time per step), run every other callback
that is ready (:func:`drain`; rclpy's EventsExecutor runs its events in arrival order, so one
``spin_until_future_complete`` that the command ends does both), then step again. A controller
that disappears mid-run (killed, restarting) pauses the lockstep for up to ``await_graph_s``
until a thrust-command publisher is back.

Start order: before the first step the simulator waits (at most ``await_graph_s`` of wall time;
0: not at all) for its graph: a subscriber matched to its USBL fixes (the estimator), at least
``await_odometry_subscribers`` matched to its odometry (estimator, planner, controller) and a
thrust-command publisher. So a graph started as separate processes in any order loses neither the
t = 0 fix nor the first plan. Topic names are relative (``__ns`` puts a vehicle in its own
namespace); ``/clock`` is absolute (remap it for a second simulated vehicle).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.executors import Executor, TimeoutException
from rclpy.node import Node
from rclpy.task import Future
from rosgraph_msgs.msg import Clock

from auv_dock_guidance.core.config import (
    DURATION_S,
    FREQUENCY_HZ,
    SOUND_SPEED_M_S,
    default_config_dir,
    load_scenario,
)
from auv_dock_guidance.nodes import conversions as conv
from auv_dock_guidance.nodes import topics
from auv_dock_guidance.nodes.base import ManagedNode, StampOrder
from auv_dock_guidance.nodes.entry import run_node_main, spin_until_stopped
from auv_dock_guidance.nodes.parameters import (
    declare_settings,
    given_parameters,
    load_node_settings,
)
from auv_dock_msgs.msg import DockingReport, ReferenceTrajectory, UsblFix

from ..core.docking import DockingVerdict
from ..core.simulator import Simulator, SimulatorSettings
from ..core.sitl import SitlSettings

__all__ = [
    "VehicleSimNode",
    "VehicleSimNodeSettings",
    "drain",
    "main",
    "run_lockstep",
    "verdict_to_msg",
]

NODE_NAME = "vehicle_sim"
SECTION = f"{NODE_NAME}.ros__parameters"
#: Wall time the graph must have been ready before the first step: endpoints that have just
#: appeared still exchange their latched data, and a planner waits for the controller's latched
#: active plan (at most its resume_timeout_s after it configured) before its first plan;
#: stepping earlier lets sim time run meanwhile (at 8x real time, 16 s with zero thrust).
GRAPH_SETTLE_S = 2.5


@dataclass(frozen=True)
class VehicleSimNodeSettings:
    """Node-level keys of ``config/nodes/vehicle_sim.yaml`` (pacing and publishing)."""

    real_time_factor: float = field(default=0.0, metadata={"min": 0.0, "max": 1000.0})
    odometry_rate_hz: float = field(default=20.0, metadata=FREQUENCY_HZ())
    lockstep_timeout_s: float = field(default=2.0, metadata=DURATION_S("positive", max=600.0))
    await_graph_s: float = field(default=30.0, metadata=DURATION_S(max=3600.0))
    await_odometry_subscribers: int = field(default=3, metadata={"min": 0, "max": 100})


def config_file(config_dir: Path | None = None) -> Path:
    """``<config_dir>/nodes/vehicle_sim.yaml``."""
    return (
        Path(config_dir if config_dir is not None else default_config_dir())
        / "nodes"
        / f"{NODE_NAME}.yaml"
    )


def verdict_to_msg(verdict: DockingVerdict, frame_id: str = topics.MAP_NED_FRAME) -> DockingReport:
    """auv_dock_msgs/DockingReport carrying a core :class:`DockingVerdict` whole (``map_ned``;
    stamped with the verdict's time: the arrival, else the end of the mission)."""
    nan = math.nan
    e, w, c, station = verdict.errors, verdict.within, verdict.capture, verdict.station
    msg = DockingReport(
        arrived=verdict.arrived,
        position_error_m=e.position_m if e else nan,
        heading_error_rad=e.heading_rad if e else nan,
        surge_error_m_s=e.surge_m_s if e else nan,
        heave_error_m_s=e.heave_m_s if e else nan,
        yaw_rate_error_rad_s=e.yaw_rate_rad_s if e else nan,
        position_tolerance_m=station.position_tolerance_m,
        heading_tolerance_rad=station.heading_tolerance_rad,
        surge_tolerance_m_s=station.surge_tolerance_m_s,
        heave_tolerance_m_s=station.heave_tolerance_m_s,
        yaw_rate_tolerance_rad_s=station.yaw_rate_tolerance_rad_s,
        position_ok=w.get("position_m", False),
        heading_ok=w.get("heading_deg", False),
        surge_ok=w.get("surge_m_s", False),
        heave_ok=w.get("heave_m_s", False),
        yaw_rate_ok=w.get("yaw_rate_deg_s", False),
        capture_radial_m=c.radial_m,
        approach_angle_rad=math.radians(c.approach_deg),
        mouth_radius_m=station.mouth_radius_m,
        approach_tolerance_rad=0.5 * station.entrance_angle_rad,
        captured=c.captured,
        nfz_min_clearance_m=verdict.nfz_min_clearance_m,
        success=verdict.docked,
        message=verdict.message,
    )
    msg.header.stamp = conv.seconds_to_time(verdict.t_s)
    msg.header.frame_id = frame_id
    return msg


class VehicleSimNode(ManagedNode):
    """The simulator node; ``kwargs`` go to :class:`rclpy.node.Node` (``context``,
    ``parameter_overrides``, ``namespace``, ...). A managed node like the others (guarded
    callbacks, diagnostics); it steps only while active.

    Attributes
    ----------
    sim : the core :class:`~auv_dock_sim.core.simulator.Simulator`.
    report : the DockingReport once published (None before).
    fixes_published, steps : counters.
    """

    def __init__(self, *, config_dir: Path | None = None, **kwargs) -> None:
        super().__init__(NODE_NAME, **kwargs)
        if self.get_parameter("use_sim_time").value:
            raise ValueError("vehicle_sim owns /clock: it must run with use_sim_time false")
        source = config_file(config_dir)
        sim_defaults, node_defaults = load_node_settings(
            source, SECTION, (SimulatorSettings, VehicleSimNodeSettings)
        )
        settings: SimulatorSettings = declare_settings(self, sim_defaults, source, SECTION)
        self.node_settings: VehicleSimNodeSettings = declare_settings(
            self, node_defaults, source, SECTION
        )
        scenario = load_scenario(settings.scenario, config_dir)
        # an online scenario's sensor, with the usbl_* parameters given on the command line
        usbl = Simulator.usbl_settings(scenario, settings, given_parameters(self))
        self.sim = Simulator(
            scenario, settings, SitlSettings.load(config_dir), config_dir=config_dir, usbl=usbl
        )
        # what the fixes say they used (the thesis's instant delivery has no finite speed)
        self._sound_speed = (
            usbl.sound_speed_m_s if math.isfinite(usbl.sound_speed_m_s) else SOUND_SPEED_M_S
        )
        self._odom_every = max(
            1, round(settings.step_rate_hz / self.node_settings.odometry_rate_hz)
        )
        self.report: DockingReport | None = None
        self.fixes_published = 0
        self.steps = 0
        self._command_t = -math.inf
        self._command_order = StampOrder("thrust command")
        self._had_controller = False
        #: the lockstep wait on an EventsExecutor: (step time, future the command completes)
        self._awaited: tuple[float, Future] | None = None
        self._odom_msg, self._truth_msg, self._clock_msg = Odometry(), Odometry(), Clock()
        self._clock_pub = self.create_publisher(Clock, topics.CLOCK, topics.RELIABLE)
        self._odom_pub = self.create_publisher(Odometry, topics.ODOMETRY, topics.RELIABLE)
        self._truth_pub = self.create_publisher(Odometry, topics.ODOMETRY_TRUTH, topics.RELIABLE)
        self._fix_pub = self.create_publisher(UsblFix, topics.USBL_FIX, topics.RELIABLE)
        self._report_pub = self.create_publisher(
            DockingReport, topics.DOCKING_REPORT, topics.LATCHED
        )
        self.create_subscription(
            WrenchStamped,
            topics.THRUST_COMMAND,
            self.guarded("thrust_command", self._on_command),
            topics.RELIABLE,
        )
        self.create_subscription(
            ReferenceTrajectory,
            topics.TRAJECTORY,
            self.guarded("trajectory", self._on_trajectory),
            topics.LATCHED,
        )
        self._timer = None
        self._graph_deadline: float | None = None
        self._graph_ready_since: float | None = None
        if self.node_settings.real_time_factor > 0.0:
            self._timer = self.create_timer(
                self.sim.dt / self.node_settings.real_time_factor,
                self.guarded("step", self._on_timer),
            )
        self.get_logger().info(
            f"{scenario.name}: true station {self.sim.true_dock.tolist()} m, USBL every "
            f"{settings.usbl_period_s:g} s, timeout {self.sim.timeout_s:g} s, real-time factor "
            f"{self.node_settings.real_time_factor:g} (0 = as fast as possible)"
        )
        self.start()

    # -- inputs -----------------------------------------------------------------------------------
    def _on_command(self, msg: WrenchStamped) -> None:
        stamp = conv.time_to_seconds(msg.header.stamp)
        thrust = conv.wrench_to_thrust(msg)  # ValueError: refused, the last one is held
        self._command_order.check(stamp, self.sim.t)
        self.sim.set_command(thrust)
        self._command_t = stamp
        self._had_controller = True
        awaited = self._awaited
        if awaited is not None and stamp >= awaited[0] - 1e-9:
            self._awaited = None
            awaited[1].set_result(stamp)  # ends the lockstep wait's spin (_await_command)

    def _on_trajectory(self, msg: ReferenceTrajectory) -> None:
        if msg.status == ReferenceTrajectory.STATUS_OK and msg.points:
            self.sim.set_planned_arrival_surge(msg.points[-1].surge_m_s)

    # -- output -----------------------------------------------------------------------------------
    def publish_state(self) -> None:
        """Odometry (estimate and truth) at the current time, then the clock."""
        t = self.sim.t
        if self.sim.k % self._odom_every == 0:
            f = self.frames
            # the outgoing messages are reused (publish serialises them at once)
            self._odom_pub.publish(
                conv.state_to_odometry(*self.sim.estimate(), t, f.map, f.body, out=self._odom_msg)
            )
            if self._truth_pub.get_subscription_count() > 0:  # serialising costs ~0.1 ms
                self._truth_pub.publish(
                    conv.state_to_odometry(*self.sim.truth(), t, f.map, f.body, out=self._truth_msg)
                )
        conv.set_stamp(self._clock_msg.clock, t)
        self._clock_pub.publish(self._clock_msg)

    def step(self) -> bool:
        """Advance one step, publish; returns True while the mission goes on."""
        if self.sim.done:
            return False
        fixes = self.sim.step()
        self.steps += 1
        self.publish_state()
        for fix in fixes:
            msg = UsblFix(
                slant_range_m=fix.slant_range_m,
                azimuth_rad=fix.azimuth_rad,
                elevation_rad=fix.elevation_rad,
                sound_speed_m_s=self._sound_speed,
                range_noise_std_m=fix.range_noise_std_m,
                bearing_noise_std_rad=fix.bearing_noise_std_rad,
            )
            msg.header.stamp = conv.seconds_to_time(fix.stamp_s)
            msg.header.frame_id = self.frames.body
            self._fix_pub.publish(msg)
            self.fixes_published += 1
        if self.sim.verdict is not None and self.report is None:
            v = self.sim.verdict
            self.report = verdict_to_msg(v, self.frames.map_ned)
            self._report_pub.publish(self.report)
            e, c = v.errors, v.capture
            assert e is not None  # the simulator judges the flown history (judge_docking)
            self.get_logger().info(
                f"{v.message} at t = {v.t_s:.2f} s: position {e.position_m:.3f} m, heading "
                f"{math.degrees(e.heading_rad):.2f} deg, surge {e.surge_m_s:.3f} m/s, heave "
                f"{e.heave_m_s:.3f} m/s, yaw rate {math.degrees(e.yaw_rate_rad_s):.2f} deg/s; "
                f"nose {c.radial_m:.3f} m off the axis, approach {c.approach_deg:.2f} deg; "
                f"no-fly clearance {v.nfz_min_clearance_m:.2f} m"
            )
        return not self.sim.done

    def graph_ready(self) -> bool:
        """The graph the first step needs is matched (module docstring)."""
        s = self.node_settings
        return (
            self._fix_pub.get_subscription_count() >= 1
            and self._odom_pub.get_subscription_count() >= s.await_odometry_subscribers
            and self.count_publishers(topics.THRUST_COMMAND) >= 1
        )

    def _waiting_for_graph(self) -> bool:
        """True while the first step should still wait for the graph (logs once)."""
        if self.steps > 0 or self.node_settings.await_graph_s <= 0.0:
            return False
        now = time.monotonic()
        if self.graph_ready():
            if self._graph_ready_since is None:
                self._graph_ready_since = now
                self.get_logger().info(f"graph ready: first step in {GRAPH_SETTLE_S:g} s")
            return now - self._graph_ready_since < GRAPH_SETTLE_S
        self._graph_ready_since = None
        if self._graph_deadline is None:
            self._graph_deadline = now + self.node_settings.await_graph_s
            self.get_logger().info(
                f"waiting up to {self.node_settings.await_graph_s:g} s for "
                f"the estimator, planner and controller"
            )
        if now < self._graph_deadline:
            return True
        self.get_logger().warning(
            f"graph incomplete after {self.node_settings.await_graph_s:g} s (USBL subscribers "
            f"{self._fix_pub.get_subscription_count()}, odometry subscribers "
            f"{self._odom_pub.get_subscription_count()}, thrust publishers "
            f"{self.count_publishers(topics.THRUST_COMMAND)}): starting anyway"
        )
        self._graph_deadline = math.inf
        return False

    def _on_timer(self) -> None:
        if not self.active or self._waiting_for_graph():
            return
        if not self.step() and self._timer is not None:
            self._timer.cancel()

    def run_until_done(
        self, executor: Executor, wall_timeout_s: float = math.inf, progress=None
    ) -> DockingReport | None:
        """Run the mission as fast as possible on ``executor`` (which holds this node and the
        rest of the graph): publish the state, spin until the command for it arrives (lockstep,
        while a thrust command publisher exists), step; until the mission ends or
        ``wall_timeout_s`` passes. ``progress(node)`` is called after each step if given.

        Returns
        -------
        The DockingReport, or None if the wall timeout came first.
        """
        return run_lockstep(executor, [self], wall_timeout_s, progress)[0]

    def _await_command(self, executor: Executor, deadline: float) -> None:
        t = self.sim.t
        controllers = self.count_publishers(topics.THRUST_COMMAND)  # a graph query: ~20 us
        if controllers == 0 and self._had_controller:
            # the controller went away mid-run: pause the mission until one is back
            self.get_logger().warning(
                f"no controller at t = {t:.2f} s: pausing up to "
                f"{self.node_settings.await_graph_s:g} s for one"
            )
            back = min(deadline, time.monotonic() + self.node_settings.await_graph_s)
            while controllers == 0 and time.monotonic() < back:
                executor.spin_once(timeout_sec=0.05)
                controllers = self.count_publishers(topics.THRUST_COMMAND)
        if controllers == 0:
            drain(executor)
            return
        limit = min(deadline, time.monotonic() + self.node_settings.lockstep_timeout_s)
        events = _is_events_executor(executor)
        while self._command_t < t - 1e-9:
            remaining = limit - time.monotonic()
            if remaining <= 0.0:
                self._awaited = None
                self.get_logger().warning(
                    f"no thrust command for t = {t:.2f} s within "
                    f"{self.node_settings.lockstep_timeout_s:g} s: holding "
                    f"the last",
                    throttle_duration_sec=5.0,
                )
                return
            if events:
                # one call runs the events in arrival order until the command completes the
                # future: a spin_once per event costs ~6 us more, an idle one ~60 us
                future = Future()
                self._awaited = (t, future)
                executor.spin_until_future_complete(future, timeout_sec=remaining)
            else:
                # one constant timeout: the executor keeps its generator of ready callbacks
                # between calls instead of waiting anew (the limit may be overshot by < 50 ms)
                executor.spin_once(timeout_sec=0.05)
        if not events:  # an EventsExecutor runs what came before the command first anyway
            drain(executor)


def run_lockstep(
    executor: Executor, sims: list[VehicleSimNode], wall_timeout_s: float = math.inf, progress=None
) -> list[DockingReport | None]:
    """Run several simulators (vehicles with their own namespaces and clocks, all on
    ``executor``) as fast as possible, each in lockstep with its controller (see
    :meth:`VehicleSimNode.run_until_done`), step by step side by side until every mission has
    ended or ``wall_timeout_s`` passes. Returns their DockingReports (None: timed out)."""
    deadline = time.monotonic() + wall_timeout_s
    while any(sim._waiting_for_graph() for sim in sims) and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    for sim in sims:
        sim.publish_state()
    executor.spin_once(timeout_sec=0.0)
    for sim in sims:
        sim.step()  # the controller's first tick is one period after its start
    while time.monotonic() < deadline:
        running = [sim for sim in sims if not sim.sim.done]
        if not running:
            break
        for sim in running:
            sim._await_command(executor, deadline)
            sim.step()
            if progress is not None:
                progress(sim)
    executor.spin_once(timeout_sec=0.0)
    return [sim.report for sim in sims]


def _is_events_executor(executor: Executor) -> bool:
    """Whether ``executor`` is rclpy's EventsExecutor (it runs events in arrival order and has no
    query of what is ready, unlike the waitset executors)."""
    return not hasattr(executor, "wait_for_ready_callbacks")


def drain(executor: Executor, limit: int = 1000) -> int:
    """Run the callbacks that are ready now (at most ``limit``), in this thread, so that no
    subscriber falls behind the stepping (a recorder with a bounded queue would lose messages);
    returns how many ran. rclpy's EventsExecutor has no such query (it runs its events in
    arrival order, so the lockstep wait already runs everything published before the command):
    one non-blocking spin there, and 0 is returned."""
    if _is_events_executor(executor):
        executor.spin_once(timeout_sec=0.0)
        return 0
    for n in range(limit):
        try:
            handler, _, _ = executor.wait_for_ready_callbacks(timeout_sec=0.0)
        except TimeoutException:
            return n
        handler()
        if handler.exception() is not None:
            raise handler.exception()
    return limit


def main(argv: list[str] | None = None) -> int:
    """Console entry: ``vehicle_sim --ros-args --params-file config/nodes/vehicle_sim.yaml``.
    As fast as possible (``real_time_factor`` 0) it exits after the DockingReport; a bad
    parameter is one line on stderr and exit status 2."""
    return run_node_main(VehicleSimNode, argv, run=_run)


def _run(node: Node, executor: Executor) -> None:
    if not isinstance(node, VehicleSimNode):  # run_node_main passes the node main() made
        raise TypeError(f"expected a VehicleSimNode, got {type(node).__name__}")
    if node.node_settings.real_time_factor > 0.0:
        spin_until_stopped(executor)
        return
    node.run_until_done(executor)
    end = time.monotonic() + 1.0  # let late subscribers take the latched report
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.1)
