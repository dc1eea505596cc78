"""Node start-up errors: the console scripts, given a bad parameter, a missing scenario, an
unreadable parameter file or a ROS-argument syntax error, exit with status 2 and exactly one line
on stderr naming the parameter, its value and what is allowed, without a traceback; an integer
literal for a float parameter is accepted and declared (and read back by tools) as a DOUBLE.

The scripts run as subprocesses in this run's DDS domain (test/conftest.py sets the environment
they inherit)."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from rcl_interfaces.msg import ParameterType
from rcl_interfaces.srv import DescribeParameters, GetParameters
from rclpy.node import Node
from rclpy.parameter import Parameter

from auv_dock_guidance.core.config import default_config_dir
from auv_dock_guidance.nodes.entry import startup_error_message
from auv_dock_guidance.nodes.parameters import ParameterError

BIN = Path(sys.executable).parent
REPO = default_config_dir().parent


def _run(script: str, *ros_args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(BIN / script), "--ros-args", *ros_args],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=REPO,
    )


def _assert_one_line(run: subprocess.CompletedProcess, script: str, *words: str) -> str:
    assert run.returncode == 2, (run.returncode, run.stderr[-3000:])
    assert "Traceback" not in run.stderr, run.stderr
    lines = run.stderr.splitlines()
    assert len(lines) == 1, run.stderr
    assert lines[0].startswith(f"{script}: error: "), lines[0]
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


@pytest.fixture(scope="module")
def bad_files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("params")
    files = {"syntax": root / "syntax.yaml", "huge": root / "huge.yaml"}
    files["syntax"].write_text(
        "dock_controller:\n  ros__parameters:\n    rate_hz: [\n", encoding="utf-8"
    )
    files["huge"].write_text(
        "dock_controller:\n  ros__parameters:\n    rate_hz: 1e5\n", encoding="utf-8"
    )
    return files


CASES = [
    (
        "range",
        "dock_controller",
        ["-p", "rate_hz:=-5.0"],
        (
            "parameter rate_hz = -5.0 is out of range (0, 1000] Hz (config/nodes/dock_controller.yaml)",
        ),
    ),
    (
        "type",
        "dock_estimator",
        ["-p", "max_fix_age_s:=abc"],
        (
            "parameter max_fix_age_s = 'abc' is not a finite number in (0, 1e+06] s",
            "config/nodes/dock_estimator.yaml",
        ),
    ),
    (
        "choice",
        "dock_controller",
        ["-p", "safe_command:=drift"],
        ("parameter safe_command = 'drift' is not one of zero, station_keeping",),
    ),
    (
        "bool",
        "dock_estimator",
        ["-p", "use_scenario_prior:=2"],
        ("parameter use_scenario_prior = 2 is not true or false",),
    ),
    (
        "scenario",
        "idvd_planner",
        ["-p", "scenario:=nonexistent"],
        ("parameter scenario = 'nonexistent' names no scenario", "available: ", "s5"),
    ),
    (
        "scenario-controller",
        "dock_controller",
        ["-p", "scenario:=nonexistent"],
        ("parameter scenario = 'nonexistent'", "s1"),
    ),
    (
        "planner-method",
        "idvd_planner",
        ["-p", "method:=magic"],
        ("parameter method = 'magic' is not one of idvd, lgl, cgl, lgr-hp",),
    ),
    (
        "scenario-path",
        "dock_estimator",
        ["-p", "scenario:=/nonexistent/mine.yaml"],
        ("/nonexistent/mine.yaml: file not found",),
    ),
    (
        "planner-range",
        "idvd_planner",
        ["-p", "min_time_to_go_s:=1e9"],
        ("parameter min_time_to_go_s = 1000000000.0 is out of range [0, 1e+06] s",),
    ),
    (
        "missing-params-file",
        "dock_estimator",
        ["--params-file", "/nonexistent/params.yaml"],
        ("cannot read the parameters file /nonexistent/params.yaml",),
    ),
    (
        "syntax-params-file",
        "dock_controller",
        ["--params-file", "{syntax}"],
        ("cannot read the parameters file", "syntax.yaml"),
    ),
    (
        "params-file-value",
        "dock_controller",
        ["--params-file", "{huge}"],
        ("parameter rate_hz = 100000.0 is out of range (0, 1000] Hz",),
    ),
    (
        "override-syntax",
        "dock_controller",
        ["-p", "rate_hz"],
        ("invalid ROS argument '-p rate_hz'", "-p NAME:=VALUE"),
    ),
    ("remap-syntax", "idvd_planner", ["-r", "odometry"], ("invalid ROS argument '-r odometry'",)),
    (
        "unknown-ros-arg",
        "dock_estimator",
        ["--frobnicate"],
        ("unknown ROS argument", "--frobnicate"),
    ),
]


@pytest.fixture(scope="module")
def bad_starts(bad_files: dict[str, Path]) -> dict[str, subprocess.CompletedProcess]:
    """Every case's console script, run four at a time (each is mostly interpreter start-up)."""
    with ThreadPoolExecutor(max_workers=4) as pool:
        runs = {
            i: pool.submit(_run, s, *(a.format(**bad_files) for a in args))
            for i, s, args, _ in CASES
        }
        return {i: run.result() for i, run in runs.items()}


@pytest.mark.parametrize(
    ("case", "script", "words"), [pytest.param(i, s, w, id=i) for i, s, _, w in CASES]
)
def test_bad_start_is_one_line_and_exit_2(
    bad_starts: dict[str, subprocess.CompletedProcess],
    case: str,
    script: str,
    words: tuple[str, ...],
) -> None:
    _assert_one_line(bad_starts[case], script, *words)


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (
            ["-p", "usbl_period_s:=abc"],
            ("parameter usbl_period_s = 'abc' is not a finite number in (0, 1e+06] s",),
        ),
        (["-p", "scenario:=nonexistent"], ("parameter scenario = 'nonexistent'",)),
    ],
)
def test_vehicle_sim_bad_start_is_one_line(args: list[str], words: tuple[str, ...]) -> None:
    _assert_one_line(_run("vehicle_sim", *args), "vehicle_sim", *words)


def test_vehicle_sim_parameter_error_in_process(ros_context) -> None:
    from auv_dock_sim.nodes.vehicle_sim import VehicleSimNode

    with pytest.raises(ParameterError) as err:
        VehicleSimNode(
            context=ros_context, parameter_overrides=[Parameter("usbl_period_s", value="abc")]
        )
    message = startup_error_message(err.value)
    assert message == str(err.value)
    assert (
        message.startswith(
            "parameter usbl_period_s = 'abc' is not a finite number in (0, 1e+06] s ("
        )
        and "vehicle_sim.yaml" in message
    )
    assert err.value.parameter == "usbl_period_s" and err.value.value == "abc"


def _call(node: Node, executor, spin_until, srv_type, name: str, request):
    client = node.create_client(srv_type, name)
    assert spin_until(executor, client.service_is_ready, 30.0), f"no {name} service"
    future = client.call_async(request)
    assert spin_until(executor, future.done, 30.0)
    return future.result()


def test_integer_literal_for_a_float_parameter_starts_the_node(
    ros_context, ros_executor, spin_until
) -> None:
    """``-p rate_hz:=20``: the controller starts, and rate_hz is a DOUBLE 20.0 for tools (the
    parameter services); SIGINT stops it with status 0."""
    proc = subprocess.Popen(
        [str(BIN / "dock_controller"), "--ros-args", "-p", "rate_hz:=20", "-p", "lookahead_m:=2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=REPO,
    )
    try:
        probe = Node("startup_probe", context=ros_context)
        ros_executor.add_node(probe)
        got = _call(
            probe,
            ros_executor,
            spin_until,
            GetParameters,
            "/dock_controller/get_parameters",
            GetParameters.Request(names=["rate_hz", "lookahead_m"]),
        )
        assert [v.type for v in got.values] == [ParameterType.PARAMETER_DOUBLE] * 2
        assert [v.double_value for v in got.values] == [20.0, 2.0]
        described = _call(
            probe,
            ros_executor,
            spin_until,
            DescribeParameters,
            "/dock_controller/describe_parameters",
            DescribeParameters.Request(names=["rate_hz"]),
        ).descriptors[0]
        assert described.type == ParameterType.PARAMETER_DOUBLE
        assert described.floating_point_range[0].to_value == 1000.0
        assert "(range (0, 1000] Hz)" in described.description
        assert proc.poll() is None, proc.stderr.read()
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            _, err = proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            raise
    assert proc.returncode == 0, err
    assert "Traceback" not in err and "error:" not in err, err


def _lifecycle_script(raise_in: str) -> str:
    """A lifecycle node whose configure raises a ConfigError (``configure``), or whose own
    start-up wraps one in another exception (``chained``), run by run_node_main."""
    return textwrap.dedent(f"""
        import sys
        from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
        from auv_dock_guidance.core.config import ConfigError
        from auv_dock_guidance.nodes.entry import run_node_main

        class Managed(LifecycleNode):
            def __init__(self):
                super().__init__("managed")
                if {raise_in!r} == "chained":
                    try:
                        raise ConfigError(None, "solver", "must be sqp or ipopt, got 'magic'")
                    except ConfigError as err:
                        raise RuntimeError("managed: configure failed") from err

            def on_configure(self, state):
                if {raise_in!r} == "configure":
                    raise ConfigError(None, "nodes", "must be <= 5000, got 99999")
                return TransitionCallbackReturn.SUCCESS

        sys.exit(run_node_main(Managed, ["managed"], transitions=("configure", "activate")))
    """)


@pytest.mark.parametrize(
    ("raise_in", "words"),
    [
        ("configure", ("managed: error: nodes: must be <= 5000, got 99999",)),
        ("chained", ("managed: error: solver: must be sqp or ipopt, got 'magic'",)),
    ],
)
def test_lifecycle_start_errors_are_one_line(raise_in: str, words: tuple[str, ...]) -> None:
    run = subprocess.run(
        [sys.executable, "-c", _lifecycle_script(raise_in)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    _assert_one_line(run, "managed", *words)


def test_unrecognised_errors_keep_their_traceback() -> None:
    assert startup_error_message(KeyError("bug")) is None
    assert startup_error_message(RuntimeError("wrapped")) is None


def test_rclpy_parameter_exceptions_are_described(ros_context) -> None:
    """Nodes that declare parameters themselves (mcap_replay): rclpy's exceptions in one line."""
    from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor

    node = Node(
        "plain",
        context=ros_context,
        parameter_overrides=[Parameter("rate", value=-1.0), Parameter("name", value=3)],
    )
    try:
        descriptor = ParameterDescriptor(
            floating_point_range=[FloatingPointRange(from_value=0.001, to_value=1e4)]
        )
        with pytest.raises(Exception) as err:
            node.declare_parameter("rate", 1.0, descriptor)
        assert startup_error_message(err.value) == (
            "parameter rate = -1.0 is out of range [0.001, 10000.0]"
        )
        with pytest.raises(Exception) as err:
            node.declare_parameter("name", "x")
        assert startup_error_message(err.value) == (
            "parameter name = '3' has type INTEGER, expected STRING"
        )
    finally:
        node.destroy_node()


def test_init_output_is_kept_unless_an_error_replaces_it() -> None:
    """What is written to stderr while rclpy initialises reaches the user after a successful
    init (init_rclpy holds it back only to drop rcl's own line after an error it reports)."""
    script = textwrap.dedent("""
        import os
        import rclpy
        from auv_dock_guidance.nodes.entry import init_rclpy

        real_init = rclpy.init

        def noisy_init(**kwargs):
            os.write(2, b"written during init\\n")
            real_init(**kwargs)

        rclpy.init = noisy_init
        init_rclpy(["x", "--ros-args", "-p", "a:=1"])
        os.write(2, b"after init\\n")
        rclpy.shutdown()
    """)
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stderr.splitlines() == ["written during init", "after init"], run.stderr


def test_a_sigint_between_two_waits_is_a_clean_stop() -> None:
    """A SIGINT that shuts the context down while the executor builds its next wait set makes
    rclpy raise RCLError ("context is not valid"), not ExternalShutdownException (seen once in
    CI, from dock_controller): the node's main still stops with status 0, no traceback."""
    script = textwrap.dedent("""
        import sys
        import rclpy
        from rclpy.node import Node
        from auv_dock_guidance.nodes.entry import run_node_main

        def stop_between_waits(node, executor):
            node.create_timer(0.01, lambda: None)
            executor.spin_once(timeout_sec=0.05)
            rclpy.shutdown()  # what the SIGINT handler does
            executor._spin_once_impl(0.05)  # the executor's next wait set, as in spin()

        sys.exit(run_node_main(lambda: Node("sigint_race"), ["x"], run=stop_between_waits))
    """)
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert "Traceback" not in run.stderr, run.stderr


def test_a_teardown_that_hangs_ends_with_the_stacks_and_status_1() -> None:
    """A node whose destruction never returns (as a DDS deadlock in entity deletion would) does
    not outlive its stop: after the teardown's time limit the stacks are on stderr, naming where
    it hung, and the process exits with status 1 instead of waiting for SIGKILL."""
    script = textwrap.dedent("""
        import time
        import rclpy
        from rclpy.node import Node
        from auv_dock_guidance.nodes.entry import shut_down

        class Stuck(Node):
            def destroy_node(self):
                time.sleep(3600)

        rclpy.init()
        shut_down(Stuck("stuck_teardown"), timeout_s=1.0)
    """)
    start = time.monotonic()
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert run.returncode == 1, run.stderr
    assert time.monotonic() - start < 30.0
    assert "Timeout" in run.stderr and "in destroy_node" in run.stderr, run.stderr
    assert "in shut_down" in run.stderr, run.stderr
