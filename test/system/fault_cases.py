"""Fault-injection cases of the auv-dock graph: one definition, used by test/system/test_faults.py
(which asserts on each outcome) and bench/bench_faults.py (which prints the table).

Each case builds what it needs, injects one kind of fault and returns a :class:`FaultOutcome`
with what it measured; it asserts nothing itself. Nodes run in-process in one executor on sim
time (:class:`NodeRig`: a fault injector node publishes the clock and the faulty messages on the
graph's topics with the graph's QoS, and an in-process ``McapRecorderNode`` records everything,
so the messages a case injected can be counted in the recording), except where the fault is a
process's death (:func:`case_sim_death`: vehicle_sim runs as its own process and is SIGKILLed).

Rejections are read from the nodes' own counters (``node.health.rejected[source]``, the values
they publish on ``/diagnostics``); "deaths" are exceptions that escaped a node into the executor
(the guarded callbacks should make that impossible) and processes that exited non-zero without
being killed by the case.
"""

from __future__ import annotations

import itertools
import math
import time
from collections import Counter
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, PoseWithCovarianceStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.context import Context
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.estimation import position_to_fix
from auv_dock_guidance.core.model import equilibrium_thrust
from auv_dock_guidance.nodes import conversions as cv
from auv_dock_guidance.nodes import topics
from auv_dock_guidance.nodes.base import ManagedNode
from auv_dock_guidance.nodes.dock_controller import DockControllerNode
from auv_dock_guidance.nodes.dock_estimator import DockEstimatorNode
from auv_dock_guidance.nodes.idvd_planner import IdvdPlannerNode
from auv_dock_msgs.msg import PlannerStatus, ReferenceTrajectory, UsblFix
from auv_dock_sim.core.simulator import Simulator, SimulatorSettings
from auv_dock_sim.core.sitl import SitlSettings
from auv_dock_sim.nodes.mcap_recorder import McapRecorderNode
from auv_dock_sim.nodes.vehicle_sim import VehicleSimNode, run_lockstep

SCENARIO = "s5_thesis"
SIM_TIME = Parameter("use_sim_time", value=True)
#: the values a corrupted field takes: not a number, and finite but absurd
BAD_VALUES = (math.nan, 1e308)
#: in the rigs, the injector publishes like vehicle_sim (reliable; the nodes' sensor QoS is best
#: effort, which matches it) and latched where the graph latches
QOS = {
    topics.ODOMETRY: topics.RELIABLE,
    topics.USBL_FIX: topics.RELIABLE,
    topics.THRUST_COMMAND: topics.RELIABLE,
    topics.DOCK_ESTIMATE: topics.LATCHED,
    topics.TRAJECTORY: topics.LATCHED,
    topics.CLOCK: topics.RELIABLE,
}
#: the topics a rig's recorder records (in the rig's namespace)
GRAPH_TOPICS = (
    topics.CLOCK,
    topics.ODOMETRY,
    topics.ODOMETRY_TRUTH,
    topics.USBL_FIX,
    topics.THRUST_COMMAND,
    topics.DOCK_ESTIMATE,
    topics.TRAJECTORY,
    topics.PLANNED_PATH,
    topics.PLANNER_STATUS,
    topics.NO_FLY_ZONES,
    topics.ACTIVE_PLAN,
    topics.WAYPOINT,
    topics.DOCKING_REPORT,
)
_RIG_IDS = itertools.count(1)
TYPES = {
    topics.ODOMETRY: Odometry,
    topics.USBL_FIX: UsblFix,
    topics.THRUST_COMMAND: WrenchStamped,
    topics.DOCK_ESTIMATE: PoseWithCovarianceStamped,
    topics.TRAJECTORY: ReferenceTrajectory,
    topics.CLOCK: Clock,
}


@dataclass
class FaultOutcome:
    """What one fault case measured.

    ``tried``: faulty inputs injected (messages, or kills); ``deaths``: node processes that exited
    non-zero unasked plus in-process nodes whose exception escaped into the executor;
    ``callback_errors``: unexpected exceptions the guarded callbacks caught (``health.errors``);
    ``rejections``: rejections the nodes counted for the faulty inputs; ``result``: ``docked``,
    ``not docked``, ``held safely`` (the safe command, or the previous plan kept), ``tracking``
    (flying a plan) or ``alive`` (the nodes stay up and keep their state);
    ``lost``: injected or published messages missing from the case's recording (None: nothing
    recorded); ``details``: the case's own measurements (what the test asserts on).
    """

    case: str
    tried: int
    deaths: int
    callback_errors: int
    rejections: int
    result: str
    lost: int | None
    wall_s: float = 0.0
    details: dict[str, Any] = field(default_factory=dict)


def seen(node: ManagedNode, source: str) -> int:
    """Messages of ``source`` a node's guarded callback has been called with so far."""
    h = node.health
    return h.handled[source] + h.rejected[source] + h.errors[source] + h.inactive[source]


def start_state() -> tuple[np.ndarray, np.ndarray]:
    """S5's true state at t = 0 (eta NED, nu FRD over ground) from the simulator core."""
    sim = Simulator(
        load_scenario(SCENARIO), SimulatorSettings(scenario=SCENARIO), SitlSettings.load()
    )
    return sim.truth()


def straight_plan(
    t0: float,
    plan_id: int,
    north: float = 50.0,
    east: float = 50.0,
    depth: float = 5.0,
    surge: float = 0.5,
    duration_s: float = 60.0,
) -> ReferenceTrajectory:
    """A valid ReferenceTrajectory: straight north at ``surge`` with its equilibrium thrust."""
    vehicle = load_scenario(SCENARIO).vehicle
    t = np.linspace(0.0, duration_s, 61)
    x = np.zeros((t.size, 7))
    x[:, 0], x[:, 1], x[:, 2], x[:, 4] = north + surge * t, east, depth, surge
    u = np.tile(equilibrium_thrust(surge, 0.0, 0.0, vehicle), (t.size, 1))
    return cv.trajectory_to_msg(t, x, u, t0, plan_id=plan_id, method="straight")


class NodeRig:
    """Nodes in one executor (own rclpy context) with a fault injector and a recorder.

    ``executor``: ``"single"`` (SingleThreadedExecutor) or ``"events"`` (rclpy's
    EventsExecutor, the demo's: fast enough for whole missions). Add nodes with :meth:`add`,
    then :meth:`ready` waits for discovery. ``published`` counts what the injector sent per
    topic; :meth:`lost` compares it (and ``expect``) with the recording.
    """

    def __init__(
        self,
        workdir: Path,
        *,
        executor: str = "single",
        record: bool = True,
        injector_topics: Iterable[str] = (topics.CLOCK,),
        namespace: str = "",
        extra_topics: Iterable[str] = (),
    ) -> None:
        self.workdir = Path(workdir)
        self.workdir.mkdir(parents=True, exist_ok=True)
        # each rig in a namespace of its own, its clock too: rigs (and anything else on the
        # domain) cannot hear each other, latched messages included
        self.ns = "/" + (namespace or f"fault_{next(_RIG_IDS)}").strip("/")
        self.context = Context()
        rclpy.init(context=self.context, args=[])
        self.executor: Executor = (
            EventsExecutor(context=self.context)
            if executor == "events"
            else SingleThreadedExecutor(context=self.context)
        )
        self.nodes: dict[str, Node] = {}
        self.raised: list[str] = []
        self.published: Counter[str] = Counter()
        #: other publishers' counts of topics the recording is checked on (``lost``)
        self.expect: dict[str, Callable[[], int]] = {}
        self.io = Node("fault_injector", context=self.context, **self.node_kwargs())
        self.pub = {
            name: self.io.create_publisher(TYPES[name], name, QOS[name]) for name in injector_topics
        }
        self.diagnostics: dict[str, dict[str, str]] = {}
        self.io.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self._on_diagnostics, 50)
        self.executor.add_node(self.io)
        self.recorder: McapRecorderNode | None = None
        self.mcap = self.workdir / "faults.mcap"
        if record:
            self.recorder = McapRecorderNode(
                context=self.context,
                **self.node_kwargs(),
                parameter_overrides=[
                    SIM_TIME,
                    Parameter("output", value=str(self.mcap)),
                    Parameter(
                        "topics",
                        Parameter.Type.STRING_ARRAY,
                        [self.name(t) for t in (*GRAPH_TOPICS, *extra_topics)],
                    ),
                ],
            )
            self.executor.add_node(self.recorder)
        self.t = 0.0  # the injector's sim time (only increases)

    def node_kwargs(self, *remaps: str) -> dict[str, Any]:
        """``namespace`` and ``cli_args`` (the clock and ``remaps``) of a node of this rig."""
        rules = [f"{topics.CLOCK}:={self.ns}{topics.CLOCK}", *remaps]
        return {
            "namespace": self.ns,
            "cli_args": ["--ros-args", *(a for r in rules for a in ("-r", r))],
        }

    def name(self, topic: str) -> str:
        """The absolute name of ``topic`` in this rig (its clock included)."""
        return (
            f"{self.ns}{topics.CLOCK}" if topic == topics.CLOCK else topics.resolve(topic, self.ns)
        )

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            self.diagnostics[status.name] = {kv.key: kv.value for kv in status.values}

    # -- nodes -----------------------------------------------------------------------------------
    def add(self, key: str, node: Node) -> Node:
        self.nodes[key] = node
        self.executor.add_node(node)
        return node

    def remove(self, key: str) -> None:
        node = self.nodes.pop(key)
        self.executor.remove_node(node)
        node.destroy_node()

    def _make(
        self, cls: type, remaps: Iterable[str], params: Mapping[str, object], sim_time: bool = True
    ) -> Any:
        return cls(
            context=self.context,
            **self.node_kwargs(*remaps),
            parameter_overrides=[
                *([SIM_TIME] if sim_time else []),
                *(Parameter(k, value=v) for k, v in params.items()),
            ],
        )

    def estimator(self, remaps: Iterable[str] = (), **params: object) -> DockEstimatorNode:
        return self.add("estimator", self._make(DockEstimatorNode, remaps, params))

    def planner(self, remaps: Iterable[str] = (), **params: object) -> IdvdPlannerNode:
        return self.add("planner", self._make(IdvdPlannerNode, remaps, params))

    def controller(self, remaps: Iterable[str] = (), **params: object) -> DockControllerNode:
        return self.add("controller", self._make(DockControllerNode, remaps, params))

    def sim(self, key: str = "sim", remaps: Iterable[str] = (), **params: object) -> VehicleSimNode:
        """A vehicle_sim (it owns the rig's clock); it does not wait for the graph (the rig's
        :meth:`ready` / the mission's ``await_graph`` do)."""
        return self.add(
            key,
            self._make(VehicleSimNode, remaps, {"await_graph_s": 0.0, **params}, sim_time=False),
        )

    def managed(self) -> list[ManagedNode]:
        return [n for n in self.nodes.values() if isinstance(n, ManagedNode)]

    # -- spinning --------------------------------------------------------------------------------
    def spin_once(self, timeout_s: float = 0.05) -> None:
        try:
            self.executor.spin_once(timeout_sec=timeout_s)
        except Exception as err:  # noqa: BLE001 - a node's exception escaped: a "death"
            self.raised.append(f"{type(err).__name__}: {err}")

    def spin_until(self, predicate: Callable[[], bool], timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while not predicate():
            if time.monotonic() >= deadline:
                return bool(predicate())
            self.spin_once(0.02)
        return True

    def spin_for(self, seconds: float) -> None:
        self.spin_until(lambda: False, seconds)

    def ready(self, timeout_s: float = 30.0) -> bool:
        """Wait until every injector publisher matches each subscriber the nodes have on it and
        the recorder subscribes to every topic with a publisher (latched data included)."""

        def matched() -> bool:
            if self.recorder is not None:
                self.recorder.refresh()
                wanted = set(self.recorder.get_parameter("topics").value)
                names = {
                    t
                    for t, _ in self.io.get_topic_names_and_types()
                    if t in wanted and self.io.get_publishers_info_by_topic(t)
                }
                if not names <= set(self.recorder.recorded_topics):
                    return False
            return all(
                p.get_subscription_count() >= self.io.count_subscribers(p.topic_name)
                and p.get_subscription_count() > 0
                for p in self.pub.values()
            ) and not any(getattr(n, "awaiting_resume", False) for n in self.nodes.values())

        return self.spin_until(matched, timeout_s)

    # -- injection -------------------------------------------------------------------------------
    def publish(self, topic: str, msg: Any) -> None:
        self.pub[topic].publish(msg)
        self.published[self.name(topic)] += 1

    def set_time(self, t: float, timeout_s: float = 10.0) -> None:
        """Publish the clock at ``t`` and spin until every sim-time node reads it."""
        self.t = max(self.t, t)
        self.publish(topics.CLOCK, Clock(clock=cv.seconds_to_time(t)))
        clocked = [n for n in self.nodes.values() if n.get_parameter("use_sim_time").value]
        self.spin_until(
            lambda: all(abs(n.get_clock().now().nanoseconds * 1e-9 - t) < 1e-6 for n in clocked),
            timeout_s,
        )

    def deliver(
        self, topic: str, msg: Any, receivers: Mapping[str, str], timeout_s: float = 10.0
    ) -> bool:
        """Publish ``msg`` and spin until each ``receivers`` node (key -> guarded source) has
        been called with it."""
        before = {k: seen(self.nodes[k], s) for k, s in receivers.items()}
        self.publish(topic, msg)
        return self.spin_until(
            lambda: all(seen(self.nodes[k], s) > before[k] for k, s in receivers.items()), timeout_s
        )

    # -- outcome ---------------------------------------------------------------------------------
    def rejected(self) -> dict[str, Counter[str]]:
        return {
            k: Counter(n.health.rejected)
            for k, n in self.nodes.items()
            if isinstance(n, ManagedNode)
        }

    def callback_errors(self) -> int:
        return sum(n.health.total_errors for n in self.managed())

    def alive(self) -> bool:
        """Every managed node still active (lifecycle) and nothing escaped into the executor."""
        return not self.raised and all(n.lifecycle_state == "active" for n in self.managed())

    def lost(self) -> int | None:
        """Close the recording; the injected messages (and ``expect``'s) missing from it."""
        if self.recorder is None:
            return None
        # what was published up to now; then time for the recorder to take the last of it
        expected = {**self.published, **{t: f() for t, f in self.expect.items()}}
        self.spin_for(0.3)
        self.recorder.close()
        counts = self.recorder.counts
        return sum(max(0, n - counts.get(t, 0)) for t, n in expected.items())

    def close(self) -> None:
        if self.recorder is not None:
            self.recorder.close()
        for node in list(self.nodes.values()) + ([self.recorder] if self.recorder else []):
            self.executor.remove_node(node)
            node.destroy_node()
        self.io.destroy_node()
        self.executor.shutdown()
        rclpy.try_shutdown(context=self.context)


def _timed(fn: Callable[..., FaultOutcome]) -> Callable[..., FaultOutcome]:
    def run(*args: Any, **kwargs: Any) -> FaultOutcome:
        start = time.perf_counter()
        outcome = fn(*args, **kwargs)
        outcome.wall_s = time.perf_counter() - start
        return outcome

    run.__name__, run.__doc__ = fn.__name__, fn.__doc__
    return run


# --------------------------------------------------------------------------------------------
# Input faults: the estimator, planner, controller and a (not stepping) vehicle_sim of one rig


class InputRig(NodeRig):
    """The rig of the input cases: estimator, planner, controller and vehicle_sim (which only
    listens: it is never stepped, its clock stays at 0) in one executor, the injector publishing
    every input topic. The nodes' outputs are remapped away from the graph's topics
    (``estimator_output``, ``planner_output``, ``controller_output``), so that each input topic
    carries the injector's messages alone. Cases run one after another on the same nodes (the
    planner's NLP is built once), each on later stamps than the one before."""

    INPUTS = (
        topics.CLOCK,
        topics.ODOMETRY,
        topics.USBL_FIX,
        topics.THRUST_COMMAND,
        topics.DOCK_ESTIMATE,
        topics.TRAJECTORY,
    )

    def __init__(self, workdir: Path) -> None:
        super().__init__(workdir, injector_topics=self.INPUTS)
        self.estimator(remaps=(f"{topics.DOCK_ESTIMATE}:=estimator_output",))
        self.planner(remaps=(f"{topics.TRAJECTORY}:=planner_output",))
        self.controller(remaps=(f"{topics.THRUST_COMMAND}:=controller_output",))
        self.sim()
        self.eta, self.nu = start_state()
        if not self.ready():
            raise RuntimeError("the input rig's graph did not come up")
        self.set_time(1.0)

    def odometry(
        self, t: float, eta: np.ndarray | None = None, nu: np.ndarray | None = None
    ) -> Odometry:
        return cv.state_to_odometry(
            self.eta if eta is None else eta, self.nu if nu is None else nu, t
        )

    def fix(self, t: float) -> UsblFix:
        """A noise-free fix of S5's station from the start pose."""
        return fix_from(self.eta, t, load_scenario(SCENARIO).dock.position)

    def good_odometry(self, t: float) -> None:
        assert self.deliver(topics.ODOMETRY, self.odometry(t), ODOMETRY_RECEIVERS)


ODOMETRY_RECEIVERS = {"estimator": "odometry", "planner": "odometry", "controller": "odometry"}


@_timed
def case_zero_quaternion(rig: InputRig, n: int = 10) -> FaultOutcome:
    """Odometry whose orientation is the zero quaternion (no rotation at all: undefined), ``n``
    times between good messages, to the estimator, planner and controller."""
    before = rig.rejected()
    t = rig.t + 1.0
    rig.set_time(t)
    rig.good_odometry(t)
    for k in range(n):
        msg = rig.odometry(t + 0.05 * (k + 1))
        msg.pose.pose.orientation.x = msg.pose.pose.orientation.y = 0.0
        msg.pose.pose.orientation.z = msg.pose.pose.orientation.w = 0.0
        rig.deliver(topics.ODOMETRY, msg, ODOMETRY_RECEIVERS)
    last = t + 0.05 * (n + 1)
    rig.good_odometry(last)
    after = rig.rejected()
    per_node = {k: after[k]["odometry"] - before[k]["odometry"] for k in ODOMETRY_RECEIVERS}
    est, planner, ctl = (rig.nodes[k] for k in ("estimator", "planner", "controller"))
    # the nodes' /diagnostics (1 s of wall time apart) show the same counts
    names = {k: rig.nodes[k].get_fully_qualified_name() for k in ODOMETRY_RECEIVERS}
    want = {k: str(after[k]["odometry"]) for k in ODOMETRY_RECEIVERS}
    rig.spin_until(
        lambda: all(
            rig.diagnostics.get(names[k], {}).get("rejected.odometry") == want[k] for k in names
        ),
        5.0,
    )
    diagnostics = {k: rig.diagnostics.get(names[k], {}).get("rejected.odometry") for k in names}
    state_kept = {
        "estimator": est._navigation.latest.stamp_s == last,
        "planner": planner._t_state == last,
        "controller": ctl._state_t == last and bool(np.all(np.isfinite(ctl._state))),
    }
    return FaultOutcome(
        "zero quaternion odometry",
        n,
        len(rig.raised),
        rig.callback_errors(),
        sum(per_node.values()),
        "alive" if rig.alive() else "node down",
        None,
        details={
            "rejected_per_node": per_node,
            "diagnostics": diagnostics,
            "state_kept": state_kept,
            "last_rejection": ctl.health.last_rejection,
        },
    )


def _odometry_fault(rig: InputRig, t: float, where: str, value: float) -> Odometry:
    msg = rig.odometry(t)
    if where == "position":
        msg.pose.pose.position.x = value
    else:
        msg.twist.twist.linear.x = value
    return msg


@_timed
def case_non_finite(rig: InputRig) -> FaultOutcome:
    """NaN and 1e308 in every input a node takes: odometry (position, velocity), USBL fixes
    (range, azimuth), thrust commands, station estimates (position, covariance) and
    trajectories, each once per value; every receiver must reject (count) each."""
    before = rig.rejected()
    t = rig.t + 1.0
    rig.set_time(t)
    rig.good_odometry(t)
    good_fix = rig.fix(t)
    assert rig.deliver(topics.USBL_FIX, good_fix, {"estimator": "usbl_fix"})
    plan_id = 7
    assert rig.deliver(
        topics.TRAJECTORY,
        straight_plan(t, plan_id),
        {"controller": "trajectory", "sim": "trajectory"},
    )
    est, planner, ctl, sim = (rig.nodes[k] for k in ("estimator", "planner", "controller", "sim"))
    flying, station = ctl.plan_id, est.estimator.position.copy()
    cases: list[tuple[str, str, Any, dict[str, str]]] = []
    k = 0
    for value in BAD_VALUES:
        for where in ("position", "velocity"):
            k += 1
            cases.append(
                (
                    f"odometry {where} {value:g}",
                    topics.ODOMETRY,
                    _odometry_fault(rig, t + 0.01 * k, where, value),
                    ODOMETRY_RECEIVERS,
                )
            )
        for fld in ("slant_range_m", "azimuth_rad"):
            k += 1
            fix = rig.fix(t + 0.01 * k)
            setattr(fix, fld, value)
            cases.append((f"fix {fld} {value:g}", topics.USBL_FIX, fix, {"estimator": "usbl_fix"}))
        wrench = cv.thrust_to_wrench([5.0, 0.0, 0.0], t)
        wrench.wrench.force.x = value
        cases.append(
            (
                f"thrust {value:g}",
                topics.THRUST_COMMAND,
                wrench,
                {"planner": "thrust_command", "sim": "thrust_command"},
            )
        )
        for part in ("position", "covariance"):
            estimate = cv.dock_estimate_to_msg(station, np.eye(3), 0.0, t)
            if part == "position":
                estimate.pose.pose.position.x = value
            else:
                cov = list(estimate.pose.covariance)
                cov[0] = value
                estimate.pose.covariance = cov
            cases.append(
                (
                    f"estimate {part} {value:g}",
                    topics.DOCK_ESTIMATE,
                    estimate,
                    {"planner": "dock_estimate"},
                )
            )
        plan = straight_plan(t, plan_id + 1 + len(cases))
        plan.points[10].north_m = value
        cases.append(
            (f"trajectory {value:g}", topics.TRAJECTORY, plan, {"controller": "trajectory"})
        )
    accepted: list[str] = []
    undelivered: list[str] = []
    for label, topic, msg, receivers in cases:
        counts = {key: rig.nodes[key].health.rejected[src] for key, src in receivers.items()}
        if not rig.deliver(topic, msg, receivers):
            undelivered.append(label)
        for key, src in receivers.items():
            if rig.nodes[key].health.rejected[src] != counts[key] + 1:
                accepted.append(f"{key} took {label}")
    rig.good_odometry(t + 0.01 * (k + 1))
    after = rig.rejected()
    rejections = sum(sum(after[key].values()) - sum(before[key].values()) for key in after)
    state_kept = {
        "controller plan": ctl.plan_id == flying,
        "controller state": bool(np.all(np.isfinite(ctl._state))),
        "estimator station": est.estimator.position is not None
        and bool(np.allclose(est.estimator.position, station)),
        "planner dock": planner.replanner is not None
        and planner.replanner.dock_position is None,  # it never had a valid estimate
        "sim command": bool(np.all(np.isfinite(sim.sim.command))),
    }
    return FaultOutcome(
        "NaN / 1e308 inputs",
        len(cases),
        len(rig.raised),
        rig.callback_errors(),
        rejections,
        "alive" if rig.alive() else "node down",
        None,
        details={
            "taken": accepted,
            "undelivered": undelivered,
            "state_kept": state_kept,
            "expected_rejections": sum(len(r) for *_, r in cases),
        },
    )


@_timed
def case_duplicates_reorders(rig: InputRig, n: int = 10) -> FaultOutcome:
    """Duplicated (same stamp) and reordered (older stamp) odometry to the estimator, planner
    and controller, and thrust commands to the planner and vehicle_sim: each is rejected by the
    nodes that order their streams, and none changes a node's state."""
    before = rig.rejected()
    t = rig.t + 1.0
    rig.set_time(t)
    stamps = [t + 0.05 * k for k in range(n)]
    for s in stamps:
        rig.good_odometry(s)
    newest = stamps[-1]
    faults = [
        ("odometry duplicate", rig.odometry(newest)),
        ("odometry reordered", rig.odometry(stamps[n // 2], eta=rig.eta + 1.0)),
    ]
    for _, msg in faults:
        rig.deliver(topics.ODOMETRY, msg, ODOMETRY_RECEIVERS)
    est, planner, ctl, sim = (rig.nodes[k] for k in ("estimator", "planner", "controller", "sim"))
    odometry_kept = {
        "estimator": est._navigation.latest.stamp_s == newest,
        "planner": planner._t_state == newest,
        "controller": ctl._state_t == newest,
    }
    # commands: stamped within 1 s of the (never stepped) simulator's clock, t = 0: a command
    # stamped further ahead of a receiver's clock than that makes an older one a clock restart
    cmd_stamps = [0.05 * (k + 1) for k in range(n)]
    receivers = {"planner": "thrust_command", "sim": "thrust_command"}
    for k, s in enumerate(cmd_stamps):
        rig.deliver(topics.THRUST_COMMAND, cv.thrust_to_wrench([1.0 + k, 0.0, 0.0], s), receivers)
    last_cmd = np.array([float(n), 0.0, 0.0])
    command_faults = [
        cv.thrust_to_wrench([99.0, 0.0, 0.0], cmd_stamps[-1]),  # duplicate
        cv.thrust_to_wrench([-99.0, 0.0, 0.0], cmd_stamps[n // 2]),
    ]  # reordered
    for msg in command_faults:
        rig.deliver(topics.THRUST_COMMAND, msg, receivers)
    command_kept = {
        "sim": bool(np.allclose(sim.sim.command, last_cmd)),
        "planner": planner._thrust is not None and bool(np.allclose(planner._thrust, last_cmd)),
    }
    after = rig.rejected()
    per_node = {k: sum(after[k].values()) - sum(before[k].values()) for k in after}
    return FaultOutcome(
        "duplicated / reordered odometry and commands",
        len(faults) + len(command_faults),
        len(rig.raised),
        rig.callback_errors(),
        sum(per_node.values()),
        "alive" if rig.alive() else "node down",
        None,
        details={
            "rejected_per_node": per_node,
            "odometry_kept": odometry_kept,
            "command_kept": command_kept,
        },
    )


# --------------------------------------------------------------------------------------------
# USBL faults: an estimator of its own


def _estimator_rig(workdir: Path, **params: object) -> NodeRig:
    rig = NodeRig(workdir, injector_topics=(topics.CLOCK, topics.ODOMETRY, topics.USBL_FIX))
    rig.estimator(**params)
    if not rig.ready():
        rig.close()
        raise RuntimeError("the estimator rig did not come up")
    return rig


def fix_from(eta: np.ndarray, t: float, target: np.ndarray) -> UsblFix:
    """A noise-free UsblFix of ``target`` (NED) seen from the pose ``eta``, stamped ``t``."""
    rho, az, el = position_to_fix(eta[0:3], eta[3:6], target)
    msg = UsblFix(
        slant_range_m=rho,
        azimuth_rad=az,
        elevation_rad=el,
        sound_speed_m_s=1500.0,
        range_noise_std_m=1.0,
        bearing_noise_std_rad=0.01,
    )
    msg.header.stamp = cv.seconds_to_time(t)
    msg.header.frame_id = topics.BODY_FRAME
    return msg


@_timed
def case_azimuth_first_fix(workdir: Path) -> FaultOutcome:
    """The first fix ever has azimuth 100 rad (no bearing sensor gives that: rejected, not
    wrapped); the estimate then comes from the next, good fix alone."""
    eta, nu = start_state()
    station = load_scenario(SCENARIO).dock.position
    rig = _estimator_rig(workdir)
    try:
        est = rig.nodes["estimator"]
        estimates: list[PoseWithCovarianceStamped] = []
        rig.io.create_subscription(
            PoseWithCovarianceStamped, topics.DOCK_ESTIMATE, estimates.append, topics.LATCHED
        )
        rig.set_time(1.0)
        assert rig.deliver(
            topics.ODOMETRY, cv.state_to_odometry(eta, nu, 1.0), {"estimator": "odometry"}
        )
        bad = fix_from(eta, 1.0, station)
        bad.azimuth_rad = 100.0
        rig.deliver(topics.USBL_FIX, bad, {"estimator": "usbl_fix"})
        rig.spin_for(0.2)
        after_bad = {
            "rejected": est.health.rejected["usbl_fix"],
            "estimates": len(estimates),
            "locked": est.estimator.position is not None,
            "reason": est.updates[-1].reason if est.updates else "",
        }
        rig.set_time(1.5)
        rig.deliver(topics.ODOMETRY, cv.state_to_odometry(eta, nu, 1.5), {"estimator": "odometry"})
        rig.deliver(topics.USBL_FIX, fix_from(eta, 1.5, station), {"estimator": "usbl_fix"})
        rig.spin_until(lambda: len(estimates) >= 1, 5.0)
        error = (
            float(np.linalg.norm(cv.msg_to_dock_estimate(estimates[-1])[1] - station))
            if estimates
            else math.inf
        )
        lost = rig.lost()
        return FaultOutcome(
            "azimuth 100 rad first fix",
            1,
            len(rig.raised),
            rig.callback_errors(),
            after_bad["rejected"],
            "alive" if rig.alive() else "node down",
            lost,
            details={
                "after_bad": after_bad,
                "estimates": len(estimates),
                "estimate_error_m": error,
            },
        )
    finally:
        rig.close()


@_timed
def case_fix_burst(workdir: Path, n: int = 1000, queue_depth: int | None = None) -> FaultOutcome:
    """``n`` USBL fixes published back to back (a driver flushing its buffer): every one is
    accepted, rejected or counted lost by the estimator (``queue_depth``: its
    ``fix_queue_depth``; default the configured 0, KEEP_ALL)."""
    eta, nu = start_state()
    station = load_scenario(SCENARIO).dock.position
    params = {} if queue_depth is None else {"fix_queue_depth": queue_depth}
    rig = _estimator_rig(workdir, **params)
    try:
        est = rig.nodes["estimator"]
        rig.set_time(1.0)
        assert rig.deliver(
            topics.ODOMETRY, cv.state_to_odometry(eta, nu, 1.0), {"estimator": "odometry"}
        )
        rng = np.random.default_rng(0)
        for k in range(n):
            # every tenth fix an outlier 50 m off: the gate has something to reject
            target = station + (
                np.array([0.0, 50.0, 0.0]) if k % 10 == 9 else rng.normal(0.0, 0.05, 3)
            )
            rig.publish(topics.USBL_FIX, fix_from(eta, 1.0 + 2e-4 * k, target))

        def counted() -> int:
            s = est.estimator.stats
            return s.processed + est.fixes_lost + len(est._waiting)

        # until all are counted, or nothing more comes for 1 s (the rest is gone uncounted)
        last = [-1, time.monotonic()]

        def settled() -> bool:
            c = counted()
            if c != last[0]:
                last[:] = [c, time.monotonic()]
            return c >= n or time.monotonic() - last[1] > 1.0

        rig.spin_until(settled, 60.0)
        rig.spin_for(0.5)  # anything late would show as more than n
        s = est.estimator.stats
        lost = rig.lost()
        return FaultOutcome(
            f"burst of {n} fixes" + (f" (queue {queue_depth})" if queue_depth else ""),
            n,
            len(rig.raised),
            rig.callback_errors(),
            s.rejected,
            "alive" if rig.alive() else "node down",
            lost,
            details={
                "accepted": s.accepted,
                "held": s.held,
                "rejected": s.rejected,
                "lost": est.fixes_lost,
                "waiting": len(est._waiting),
                "recorded": (
                    rig.recorder.counts.get(rig.name(topics.USBL_FIX), 0) if rig.recorder else None
                ),
            },
        )
    finally:
        rig.close()


# --------------------------------------------------------------------------------------------
# Planner: a solve that fails


@_timed
def case_solver_fallback(workdir: Path, far_m: float = 300.0) -> FaultOutcome:
    """A good plan, then a station estimate ``far_m`` beyond the true one (out of reach in the
    time left: the solver fails): the plan is rejected, the previous one stays active and the
    status says ``fallback_in_use``."""
    eta, nu = start_state()
    scenario = load_scenario(SCENARIO)
    rig = NodeRig(workdir, injector_topics=(topics.CLOCK, topics.ODOMETRY, topics.DOCK_ESTIMATE))
    try:
        planner = rig.planner(resume_timeout_s=0.0)  # no controller to resume from
        statuses: list[PlannerStatus] = []
        plans: list[ReferenceTrajectory] = []
        rig.io.create_subscription(PlannerStatus, topics.PLANNER_STATUS, statuses.append, 10)
        rig.io.create_subscription(
            ReferenceTrajectory, topics.TRAJECTORY, plans.append, topics.LATCHED
        )
        rig.expect[rig.name(topics.PLANNER_STATUS)] = lambda: len(statuses)
        rig.ready()
        rig.set_time(0.0)
        rig.deliver(topics.ODOMETRY, cv.state_to_odometry(eta, nu, 0.0), {"planner": "odometry"})
        cov = np.diag([13.0, 4.7, 0.7]) ** 2
        rig.publish(
            topics.DOCK_ESTIMATE,
            cv.dock_estimate_to_msg(scenario.dock.position, cov, scenario.dock.heading_rad, 0.0),
        )
        rig.spin_until(lambda: len(statuses) >= 1, 30.0)
        first = statuses[0] if statuses else None
        # later (past min_replan_interval_s) the station is reported far beyond
        rig.set_time(5.0)
        rig.deliver(topics.ODOMETRY, cv.state_to_odometry(eta, nu, 5.0), {"planner": "odometry"})
        far = scenario.dock.position + np.array([far_m, 0.0, 0.0])
        started = time.perf_counter()
        rig.publish(
            topics.DOCK_ESTIMATE, cv.dock_estimate_to_msg(far, cov, scenario.dock.heading_rad, 5.0)
        )
        rig.spin_until(lambda: len(statuses) >= 2, 60.0)
        failed_after_s = time.perf_counter() - started
        rig.spin_for(0.3)
        second = statuses[1] if len(statuses) >= 2 else None
        lost = rig.lost()
        held = (
            first is not None
            and first.accepted
            and second is not None
            and not second.accepted
            and second.fallback_in_use
            and second.active_plan_id == first.plan_id
            and len(plans) == 1
        )
        return FaultOutcome(
            "solver failure -> fallback plan",
            1,
            len(rig.raised),
            rig.callback_errors(),
            sum(1 for s in statuses if not s.accepted),
            "held safely" if held else "no fallback",
            lost,
            details={
                "first": _status(first),
                "second": _status(second),
                "trajectories": [p.plan_id for p in plans],
                "failed_after_s": failed_after_s,
                "planner_fallback_in_use": planner.replanner is not None
                and planner.replanner.fallback_in_use,
            },
        )
    finally:
        rig.close()


def _status(s: PlannerStatus | None) -> dict[str, Any] | None:
    if s is None:
        return None
    return {
        "plan_id": s.plan_id,
        "accepted": s.accepted,
        "reason": s.reason,
        "fallback_in_use": s.fallback_in_use,
        "active_plan_id": s.active_plan_id,
        "solve_time_s": s.solve_time_s,
    }


# --------------------------------------------------------------------------------------------
# Whole missions in one process (lockstep, EventsExecutor as the demo)


class MissionRig(NodeRig):
    """vehicle_sim, estimator, planner and controller in-process on the EventsExecutor,
    recorded; ``usbl_remap`` puts the simulator's fixes on another topic (relative name: a relay
    in between)."""

    def __init__(
        self,
        workdir: Path,
        usbl_remap: str | None = None,
        executor: str = "events",
        **sim_params: object,
    ) -> None:
        super().__init__(
            workdir,
            executor=executor,
            injector_topics=(),
            extra_topics=(usbl_remap,) if usbl_remap else (),
        )
        self.usbl_remap = usbl_remap
        self.sim_params = sim_params
        self.estimator()
        self.planner()
        self.controller()
        self.sims: list[VehicleSimNode] = []
        self.new_sim()

    def new_sim(self) -> VehicleSimNode:
        """A (new) simulator: the mission starts at t = 0 (again)."""
        key = f"sim{len(self.sims) + 1}"
        remap = () if self.usbl_remap is None else (f"{topics.USBL_FIX}:={self.usbl_remap}",)
        sim = self.sim(key, remaps=remap, **self.sim_params)
        self.sims.append(sim)
        return sim

    def await_graph(self, timeout_s: float = 30.0) -> bool:
        sim = self.sims[-1]
        return self.spin_until(
            lambda: (
                sim.graph_ready()
                and not self.nodes["planner"].awaiting_resume
                and self._recording_all()
            ),
            timeout_s,
        )

    def _recording_all(self) -> bool:
        if self.recorder is None:
            return True
        self.recorder.refresh()
        return {
            self.name(t)
            for t in (
                topics.ODOMETRY,
                topics.USBL_FIX,
                topics.THRUST_COMMAND,
                topics.TRAJECTORY,
                topics.DOCK_ESTIMATE,
            )
        } <= set(self.recorder.recorded_topics)

    def run(
        self,
        until_s: float | None = None,
        wall_timeout_s: float = 120.0,
        on_step: Callable[[VehicleSimNode], None] | None = None,
    ) -> Any:
        """Lockstep from the simulator's first step to the end of the mission (or to sim time
        ``until_s``; once per simulator: a second call would publish its state again);
        ``on_step(sim)`` after each step. Returns the report (None before the end)."""
        sim = self.sims[-1]
        assert sim.steps == 0, "run() drives a simulator from its first step only"

        class Stop(Exception):
            pass

        def progress(node: VehicleSimNode) -> None:
            if on_step is not None:
                on_step(node)
            if until_s is not None and node.sim.t >= until_s:
                raise Stop

        try:
            run_lockstep(self.executor, [sim], wall_timeout_s, progress)
        except Stop:
            pass
        return sim.report


def _mission_result(report: Any) -> str:
    if report is None:
        return "no report"
    return "docked" if report.success else "not docked"


@_timed
def case_usbl_dropout(
    workdir: Path, start_s: float = 10.0, duration_s: float = 60.0
) -> FaultOutcome:
    """No USBL fix reaches the estimator for ``duration_s`` (an acoustic dropout, from
    ``start_s``): a relay between vehicle_sim and the estimator drops them. With S5's 40 s fix
    period that is the t = 40 s fix: the vehicle flies the plan of the t = 0 fix until the
    t = 80 s one."""
    raw = "auv/usbl_fix/raw"
    rig = MissionRig(workdir, usbl_remap=raw)
    try:
        relay = rig.io.create_publisher(UsblFix, topics.USBL_FIX, topics.RELIABLE)
        dropped: list[float] = []
        passed: list[float] = []

        def forward(msg: UsblFix) -> None:
            stamp = cv.time_to_seconds(msg.header.stamp)
            if start_s <= stamp < start_s + duration_s:
                dropped.append(stamp)
            else:
                passed.append(stamp)
                relay.publish(msg)

        rig.io.create_subscription(UsblFix, raw, forward, topics.RELIABLE)
        sim, planner = rig.sims[-1], rig.nodes["planner"]
        rig.expect[rig.name(topics.USBL_FIX)] = lambda: len(passed)
        rig.expect[rig.name(raw)] = lambda: sim.fixes_published
        rig.expect[rig.name(topics.TRAJECTORY)] = lambda: len(planner.latencies_s)
        rig.expect[rig.name(topics.DOCKING_REPORT)] = lambda: int(sim.report is not None)
        if not rig.await_graph():
            raise RuntimeError("the mission graph did not come up")
        report = rig.run()
        rp = planner.replanner
        outcomes = [(o.plan_id, round(o.t0, 2), o.accepted, o.trigger) for o in rp.outcomes]
        during = [o for o in rp.outcomes if start_s <= o.t0 < start_s + duration_s]
        est = rig.nodes["estimator"]
        lost = rig.lost()
        return FaultOutcome(
            f"USBL dropout {duration_s:g} s",
            len(dropped),
            len(rig.raised),
            rig.callback_errors(),
            sum(sum(n.health.rejected.values()) for n in rig.managed()),
            _mission_result(report),
            lost,
            details={
                "dropped": dropped,
                "passed": passed,
                "plans": outcomes,
                "plans_during_dropout": [(o.plan_id, o.trigger) for o in during],
                "estimates": est.estimator.stats.accepted,
                "position_error_m": report.position_error_m if report else math.nan,
                "sim_time_s": sim.sim.t,
            },
        )
    finally:
        rig.close()


@_timed
def case_clock_jump(
    workdir: Path, restart_at_s: float = 5.0, until_s: float = 22.0, usbl_period_s: float = 20.0
) -> FaultOutcome:
    """vehicle_sim restarted at ``restart_at_s``: the clock jumps back to 0 and the vehicle is
    back at the start. The nodes take the new clock (their ordered streams start afresh: the
    jump is counted as a reset, not as a flood of out-of-order rejections), the controller flies
    its plan again from the start, and the planner replans on the new mission's second fix
    (fixes every ``usbl_period_s``, 20 s here to keep the case short); the second mission is
    flown to ``until_s`` (the vehicle still on its plan: no deviation replan, the traveling
    waypoint one lookahead ahead of it again, not where the old run had left it). On the
    SingleThreadedExecutor, as the console scripts spin: rclpy's EventsExecutor does not re-arm
    a sim-time timer after a backward jump (the controller's control timer stays silent until
    the clock is back past its old next call)."""
    rig = MissionRig(workdir, executor="single", usbl_period_s=usbl_period_s)
    try:
        if not rig.await_graph():
            raise RuntimeError("the mission graph did not come up")
        first = rig.sims[-1]
        rig.run(until_s=restart_at_s)
        t_before = first.sim.t
        est, ctl, planner = (rig.nodes[k] for k in ("estimator", "controller", "planner"))
        rejected_before = {
            k: sum(n.health.rejected.values())
            for k, n in rig.nodes.items()
            if isinstance(n, ManagedNode)
        }
        plans_before = len(planner.replanner.outcomes)
        waypoints: list[Any] = []
        rig.io.create_subscription(PointStamped, topics.WAYPOINT, waypoints.append, topics.RELIABLE)
        rig.remove("sim1")
        second = rig.new_sim()
        rig.await_graph()
        # 2 s into the new run: how far ahead of the vehicle the traveling waypoint is (the
        # lookahead, 1 m, once it has started again from the vehicle's place)
        leads: list[float] = []

        def measure(node: VehicleSimNode) -> None:
            if not leads and node.sim.t >= 2.0 and waypoints:
                p = waypoints[-1].point
                leads.append(
                    float(np.linalg.norm(cv.enu_to_ned([p.x, p.y, p.z]) - node.sim.truth()[0][:3]))
                )

        rig.run(until_s=until_s, on_step=measure)
        lead = leads[0] if leads else math.nan
        rejected_after = {
            k: sum(n.health.rejected.values()) - rejected_before.get(k, 0)
            for k, n in rig.nodes.items()
            if isinstance(n, ManagedNode)
        }
        resets = {
            "estimator": est._odometry_order.resets,
            "controller": ctl._odometry_order.resets,
            "planner": planner._odometry_order.resets,
        }
        after = [
            (o.plan_id, round(o.t0, 2), o.accepted, o.trigger)
            for o in planner.replanner.outcomes[plans_before:]
        ]
        lookahead = ctl.settings.lookahead_m
        tracking = (
            ctl.safe_reason == ""
            and any(a for _, _, a, _ in after)
            and not any(tr.startswith("deviation") for *_, tr in after)
            and lead < lookahead + 0.5
        )
        lost = rig.lost()
        return FaultOutcome(
            "clock jump back (restarted vehicle_sim)",
            1,
            len(rig.raised),
            rig.callback_errors(),
            sum(rejected_after.values()),
            "tracking" if tracking else "lost its plan",
            lost,
            details={
                "t_before_s": t_before,
                "t_after_s": second.sim.t,
                "waypoint_lead_m": lead,
                "stream_resets": resets,
                "rejected_after_jump": rejected_after,
                "plans_after_jump": after,
                "plan_flown": ctl.plan_id,
                "safe_reason": ctl.safe_reason,
                "commands_to_sim2": second.health.handled["thrust_command"],
                "last_rejections": {
                    k: n.health.last_rejection
                    for k, n in rig.nodes.items()
                    if isinstance(n, ManagedNode)
                },
            },
        )
    finally:
        rig.close()


# --------------------------------------------------------------------------------------------
# vehicle_sim dies: its own process


@_timed
def case_sim_death(
    workdir: Path, kill_at_s: float = 12.0, real_time_factor: float = 8.0, watch_s: float = 2.5
) -> FaultOutcome:
    """vehicle_sim (its own process, ``real_time_factor``) SIGKILLed at sim time
    ``kill_at_s`` while the in-process controller tracks a plan: the clock and the odometry
    stop, and the controller's wall-clock watchdog publishes the safe command (zero thrust) every
    0.2 s; watched for ``watch_s`` from a subscription to the thrust topic."""
    from graph_processes import ProcessGraph  # noqa: PLC0415 - test/system on sys.path

    rig = NodeRig(workdir, executor="events", injector_topics=())
    graph = ProcessGraph(workdir / "processes")
    try:
        rig.estimator()
        rig.planner()
        ctl = rig.controller()
        commands: list[tuple[float, WrenchStamped]] = []
        # why the controller published each command, read as it arrives (same executor): one
        # odometry late by 0.5 s of sim time (62 ms of wall time at 8x) on a loaded machine makes
        # one safe command, so "tracking" is the share of the last commands, not the last one
        reasons: list[str] = []

        def on_command(m: WrenchStamped) -> None:
            commands.append((time.monotonic(), m))
            reasons.append(ctl.safe_reason)

        rig.io.create_subscription(
            WrenchStamped, topics.THRUST_COMMAND, on_command, topics.RELIABLE
        )
        rig.expect[rig.name(topics.THRUST_COMMAND)] = lambda: ctl.commands_published
        if not rig.ready():
            raise RuntimeError("the in-process nodes did not come up")
        sim = graph.start(
            "vehicle_sim",
            real_time_factor=real_time_factor,
            args=["-r", f"__ns:={rig.ns}", "-r", f"{topics.CLOCK}:={rig.name(topics.CLOCK)}"],
        )
        clock = [math.nan]
        rig.io.create_subscription(
            Clock, topics.CLOCK, lambda m: clock.__setitem__(0, cv.time_to_seconds(m.clock)), 10
        )
        # the process starts, waits for the graph (and settles), then runs at 8x real time
        rig.spin_until(lambda: clock[0] >= kill_at_s or not sim.alive, 60.0)
        last = reasons[-20:]
        tracking_share = last.count("") / len(last) if last else 0.0
        tracking = ctl.plan_id is not None and tracking_share >= 0.5
        before = [cv.wrench_to_thrust(m) for _, m in commands[-20:]]
        sim.kill()
        killed = time.monotonic()
        rig.spin_for(watch_s)
        after = [(w - killed, cv.wrench_to_thrust(m)) for w, m in commands if w > killed]
        # the commands still in flight at the kill come first; the watchdog's follow
        watchdog = [(dt, u) for dt, u in after if dt > 0.1]
        gaps = np.diff([0.0] + [dt for dt, _ in watchdog]) if watchdog else np.array([math.inf])
        safe = bool(watchdog) and all(np.allclose(u, 0.0) for _, u in watchdog)
        lost = rig.lost()
        deaths = len(rig.raised) + sum(len(v) for v in graph.deaths().values())
        return FaultOutcome(
            "vehicle_sim death (SIGKILL)",
            1,
            deaths,
            rig.callback_errors(),
            0,
            "held safely" if safe else "unsafe",
            lost,
            details={
                "tracking_before": tracking,
                "tracking_share_before": tracking_share,
                "safe_reasons_before": sorted(set(last) - {""}),
                "plan_id": ctl.plan_id,
                # the last tracking command before the kill
                "thrust_before": [
                    np.asarray(u).tolist() for u, why in zip(before, last, strict=True) if not why
                ][-1:],
                "first_after_s": watchdog[0][0] if watchdog else None,
                "max_gap_s": float(np.max(gaps)),
                "commands_after": len(watchdog),
                "watchdog_commands": ctl.watchdog_commands,
                "safe_reason": ctl.safe_reason,
                "sim_exit": sim.exits[-1].returncode if sim.exits else None,
                "sim_t_at_kill": clock[0],
            },
        )
    finally:
        graph.stop()
        rig.close()


#: every case by name: how the test and the bench run them (input cases take the shared rig)
INPUT_CASES: dict[str, Callable[[InputRig], FaultOutcome]] = {
    "zero_quaternion": case_zero_quaternion,
    "non_finite": case_non_finite,
    "duplicates_reorders": case_duplicates_reorders,
}
CASES: dict[str, Callable[[Path], FaultOutcome]] = {
    "azimuth_first_fix": case_azimuth_first_fix,
    "fix_burst": case_fix_burst,
    "solver_fallback": case_solver_fallback,
    "usbl_dropout": case_usbl_dropout,
    "clock_jump": case_clock_jump,
    "sim_death": case_sim_death,
}
