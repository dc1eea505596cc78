"""The managed nodes through their lifecycle services (REP-2002), as a lifecycle manager would
drive them: with ``autostart:=false`` the controller waits unconfigured, ``~/change_state``
configures and activates it (it then tracks a plan), deactivation makes it hold the safe
command, cleanup and a second configure work; the estimator and planner take the same
transitions. Also: /diagnostics from each node."""

from __future__ import annotations

from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.node import Node
from rclpy.parameter import Parameter
from test_controller_node import Rig, _plan  # noqa: E402  (same directory; the rig's helpers)

from auv_dock_guidance.nodes import conversions as cv
from auv_dock_guidance.nodes import topics
from auv_dock_guidance.nodes.dock_estimator import DockEstimatorNode
from auv_dock_guidance.nodes.idvd_planner import IdvdPlannerNode


def _call(
    io: Node, executor: Any, spin_until: Any, service: str, srv_type: Any, request: Any
) -> Any:
    client = io.create_client(srv_type, service)
    assert spin_until(executor, client.service_is_ready, 10.0), service
    future = client.call_async(request)
    assert spin_until(executor, future.done, 10.0), service
    io.destroy_client(client)
    return future.result()


def _state(io: Node, executor: Any, spin_until: Any, node: str) -> str:
    return _call(
        io, executor, spin_until, f"/{node}/get_state", GetState, GetState.Request()
    ).current_state.label


def _transition(io: Node, executor: Any, spin_until: Any, node: str, transition: int) -> bool:
    request = ChangeState.Request()
    request.transition.id = transition
    return _call(io, executor, spin_until, f"/{node}/change_state", ChangeState, request).success


def test_controller_transitions_through_its_services(ros_context, ros_executor, spin_until) -> None:
    rig = Rig(
        ros_context,
        ros_executor,
        spin_until,
        overrides=[Parameter("scenario", value="s1"), Parameter("autostart", value=False)],
        wait=False,
    )
    io, ex = rig.io, ros_executor
    try:
        assert _state(io, ex, spin_until, "dock_controller") == "unconfigured"
        assert _transition(io, ex, spin_until, "dock_controller", Transition.TRANSITION_CONFIGURE)
        assert _state(io, ex, spin_until, "dock_controller") == "inactive"
        rig.wait_for_graph()
        # configured but inactive: the controller's timer runs and holds the safe command
        rig.odometry(1.0, [50.0, 50.0, 5.0, 0.0, 0.5, 0.0, 0.0])
        rig.tick(1.0)
        assert rig.node.safe_reason == "node inactive"
        assert _transition(io, ex, spin_until, "dock_controller", Transition.TRANSITION_ACTIVATE)
        assert _state(io, ex, spin_until, "dock_controller") == "active"
        t, x, u = _plan(rig.node.controller.vehicle, 0.0)
        rig.traj.publish(cv.trajectory_to_msg(t, x, u, 0.0, plan_id=7, method="test"))
        assert spin_until(ex, lambda: rig.node.plan_id == 7, 10.0)
        rig.odometry(2.0, x[2])
        rig.tick(2.0)
        assert rig.node.safe_reason == ""
        assert _transition(io, ex, spin_until, "dock_controller", Transition.TRANSITION_DEACTIVATE)
        rig.odometry(3.0, x[3])
        command: WrenchStamped = rig.tick(3.0)
        assert rig.node.safe_reason == "node inactive"
        assert command.wrench.force.x == 0.0  # safe_command: zero
        assert _transition(io, ex, spin_until, "dock_controller", Transition.TRANSITION_CLEANUP)
        assert _state(io, ex, spin_until, "dock_controller") == "unconfigured"
        assert rig.node.plan_id is None
        assert _transition(io, ex, spin_until, "dock_controller", Transition.TRANSITION_CONFIGURE)
        assert _state(io, ex, spin_until, "dock_controller") == "inactive"
    finally:
        rig.destroy()


def test_estimator_and_planner_configure_and_activate_on_request(
    ros_context, ros_executor, spin_until
) -> None:
    off = [Parameter("autostart", value=False), Parameter("use_sim_time", value=True)]
    estimator = DockEstimatorNode(context=ros_context, parameter_overrides=off)
    planner = IdvdPlannerNode(context=ros_context, parameter_overrides=off)
    io = Node("lifecycle_test_io", context=ros_context)
    diagnostics: list[DiagnosticArray] = []
    io.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, diagnostics.append, 50)
    for node in (estimator, planner, io):
        ros_executor.add_node(node)
    try:
        for name, node in (("dock_estimator", estimator), ("idvd_planner", planner)):
            assert not node.active
            assert _state(io, ros_executor, spin_until, name) == "unconfigured"
            for transition in (Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_ACTIVATE):
                assert _transition(io, ros_executor, spin_until, name, transition)
            assert _state(io, ros_executor, spin_until, name) == "active"
            assert node.active
        # each node reports itself on /diagnostics (wall-clock timer), with its lifecycle state
        names = {"/dock_estimator", "/idvd_planner"}

        def reported() -> set[str]:
            return {
                s.name
                for a in diagnostics
                for s in a.status
                if any(kv.key == "lifecycle_state" and kv.value == "active" for kv in s.values)
            }

        assert spin_until(ros_executor, lambda: names <= reported(), 10.0), reported()
    finally:
        for node in (estimator, planner, io):
            node.destroy_node()
