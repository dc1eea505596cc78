"""A process harness for system tests: each node of the auv-dock graph as its own OS process.

Every node is started as a user starts it: its console script with ``--ros-args --params-file
<config>/nodes/<node>.yaml -p key:=value ...``, in the test's environment (``ROS_DOMAIN_ID``
and ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` as test/conftest.py set them), stdout and stderr
to files in the test's directory (one pair per start of a node: ``<node>.<n>.out`` / ``.err``).
The estimator, planner and controller run on sim time (``use_sim_time:=true``); vehicle_sim owns
``/clock``; the recorder logs on wall time (the rmw receive time, as rosbag2 does), so that what
a SIGKILL cost it can be measured against the wall clock.

Where the executables come from is a parameter (:class:`NodeSource`): the venv's console scripts
(``.venv/bin``, the default) or a colcon ``install/`` (:meth:`NodeSource.colcon`, from the
``colcon_install`` fixture of conftest.py), with the config directory that goes with them.

Outcomes are read without rclpy from the recording (:func:`read_recording`: ``load_run``, which
scans unfinalised files), or live with :class:`GraphProbe`, an rclpy node in the test process
(own context, spun in a background thread) that follows ``/clock``, the docking report and any
other topic.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[2]
VENV_BIN = Path(sys.executable).parent

#: console script -> its ROS package (where ``ros2 run`` and colcon's install/ put it)
PACKAGES: dict[str, str] = {
    "vehicle_sim": "auv_dock_sim",
    "mcap_recorder": "auv_dock_sim",
    "mcap_replay": "auv_dock_sim",
    "dock_estimator": "auv_dock_guidance",
    "idvd_planner": "auv_dock_guidance",
    "dock_controller": "auv_dock_guidance",
}
#: the nodes that run on the simulator's clock
SIM_TIME_NODES = frozenset({"dock_estimator", "idvd_planner", "dock_controller"})
#: S5's graph: the four nodes a docking run needs
GRAPH_NODES = ("vehicle_sim", "dock_estimator", "idvd_planner", "dock_controller")
#: a stopped node's teardown is bounded at TEARDOWN_TIMEOUT_S (20 s: then it prints its stacks
#: and exits 1); a node still running after this long is hung elsewhere, and gets SIGABRT (its
#: stacks, PYTHONFAULTHANDLER) before SIGKILL
STOP_TIMEOUT_S = 30.0


def ros_value(value: object) -> str:
    """A Python value as a ``-p name:=value`` literal (YAML: true/false, repr of floats)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return (
            "[" + ", ".join(f"'{v}'" if isinstance(v, str) else ros_value(v) for v in value) + "]"
        )
    return str(value)


@dataclass(frozen=True)
class NodeSource:
    """Where the node executables and their parameter files come from.

    ``executable(package, name)`` gives a console script's path; ``config_dir`` holds
    ``nodes/<node>.yaml``; ``env`` is the environment the nodes start with (the test's
    ``ROS_DOMAIN_ID`` and discovery range are put on top of it by :class:`ProcessGraph`).
    """

    executable: Callable[[str, str], Path]
    config_dir: Path
    env: Mapping[str, str]
    label: str

    @classmethod
    def venv(cls) -> NodeSource:
        """The console scripts of this venv (``.venv/bin``) and the repository's config/."""
        return cls(
            lambda _package, name: VENV_BIN / name,
            REPO / "config",
            dict(os.environ),
            f"venv {VENV_BIN}",
        )

    @classmethod
    def colcon(cls, install: Any) -> NodeSource:
        """The executables of a colcon ``install/``: ``install`` is the ``colcon_install``
        fixture's :class:`ColconInstall` (``executable(package, name)``, ``install``, ``env``).
        The config is the one installed with auv_dock_guidance."""
        config = install.install / "auv_dock_guidance" / "share" / "auv_dock_guidance" / "config"
        return cls(install.executable, config, dict(install.env), f"colcon {install.install}")

    def command(self, name: str) -> Path:
        return Path(self.executable(PACKAGES[name], name))

    def params_file(self, name: str) -> Path:
        return self.config_dir / "nodes" / f"{name}.yaml"


@dataclass
class Exit:
    """How one start of a node ended."""

    start: int  # 1 for the first start, 2 after a restart, ...
    returncode: int
    signal_sent: str  # "SIGKILL", "SIGINT", "SIGINT+SIGABRT"/"SIGINT+SIGKILL" (hung) or ""


class NodeProcess:
    """One node of the graph as an OS process; it can be killed, interrupted and restarted
    (the same command line each time)."""

    def __init__(self, name: str, cmd: list[str], env: Mapping[str, str], log_dir: Path) -> None:
        self.name = name
        self.cmd = cmd
        self._env = {**env, "PYTHONFAULTHANDLER": "1"}
        self._log_dir = log_dir
        self.popen: subprocess.Popen[bytes] | None = None
        self.starts = 0
        self.exits: list[Exit] = []
        self.started_wall: list[float] = []
        self._signal_sent = ""
        self._logs: list[tuple[Path, Path]] = []

    # -- control ---------------------------------------------------------------------------------
    def start(self) -> NodeProcess:
        """Start (or start again, after it ended)."""
        if self.alive:
            raise RuntimeError(f"{self.name} is running (pid {self.popen.pid})")
        self._collect()
        self.starts += 1
        out = self._log_dir / f"{self.name}.{self.starts}.out"
        err = self._log_dir / f"{self.name}.{self.starts}.err"
        self._logs.append((out, err))
        with open(out, "wb") as stdout, open(err, "wb") as stderr:
            self.popen = subprocess.Popen(
                self.cmd,
                env=self._env,
                cwd=self._log_dir,
                stdout=stdout,
                stderr=stderr,
                stdin=subprocess.DEVNULL,
            )
        self.started_wall.append(time.monotonic())
        self._signal_sent = ""
        return self

    def kill(self, timeout_s: float = 10.0) -> int:
        """SIGKILL it and wait; returns the exit status (-9)."""
        return self._signal(signal.SIGKILL, "SIGKILL", timeout_s)

    def interrupt(self, timeout_s: float = STOP_TIMEOUT_S) -> int:
        """SIGINT (Ctrl-C) and wait; SIGKILL if it has not exited within ``timeout_s`` (then
        the end counts as a death: it did not stop when asked)."""
        try:
            return self._signal(signal.SIGINT, "SIGINT", timeout_s)
        except subprocess.TimeoutExpired:
            return self.force_stop()

    def force_stop(self, abort_wait_s: float = 5.0) -> int:
        """End a node that did not stop when asked: SIGABRT first (faulthandler writes its
        stacks to its stderr log), then SIGKILL if that did not end it; its exit status."""
        assert self.popen is not None, f"{self.name} was never started"
        if self.alive:
            self._signal_sent = "SIGINT+SIGABRT"
            self.popen.send_signal(signal.SIGABRT)
            try:
                self.popen.wait(timeout=abort_wait_s)
            except subprocess.TimeoutExpired:
                return self._signal(signal.SIGKILL, "SIGINT+SIGKILL", 10.0)
        self._collect()
        return self.popen.returncode

    def send(self, signum: int, label: str) -> None:
        """Send ``signum`` (recorded as ``label``) without waiting."""
        if self.alive:
            self._signal_sent = label
            self.popen.send_signal(signum)

    def restart(self) -> NodeProcess:
        """Start it again (after it was killed or has ended)."""
        if self.alive:
            raise RuntimeError(f"{self.name} still runs: kill or interrupt it first")
        return self.start()

    def wait(self, timeout_s: float) -> int | None:
        """Wait for it to exit by itself; its exit status, or None if it still runs."""
        if self.popen is None:
            return None
        try:
            self.popen.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            return None
        self._collect()
        return self.popen.returncode

    def _signal(self, signum: int, label: str, timeout_s: float) -> int:
        assert self.popen is not None, f"{self.name} was never started"
        if self.popen.poll() is None:
            self._signal_sent = label
            self.popen.send_signal(signum)
        self.popen.wait(timeout=timeout_s)
        self._collect()
        return self.popen.returncode

    def _collect(self) -> None:
        """Record the exit of the current start once it has ended."""
        p = self.popen
        if p is not None and p.poll() is not None and len(self.exits) < self.starts:
            self.exits.append(Exit(self.starts, p.returncode, self._signal_sent))

    # -- state -----------------------------------------------------------------------------------
    @property
    def alive(self) -> bool:
        return self.popen is not None and self.popen.poll() is None

    @property
    def pid(self) -> int | None:
        return self.popen.pid if self.popen is not None else None

    @property
    def deaths(self) -> list[Exit]:
        """Ends that were not asked for: a non-zero exit without a signal from the harness (a
        SIGINT that ends in a non-zero status counts too: the node did not stop cleanly)."""
        self._collect()
        return [e for e in self.exits if e.returncode != 0 and e.signal_sent != "SIGKILL"]

    def log(self, start: int | None = None) -> str:
        """The stdout + stderr of one start (default: all of them, in order)."""
        picked = self._logs if start is None else [self._logs[start - 1]]
        parts = []
        for k, (out, err) in enumerate(picked, start=1 if start is None else start):
            text = (out.read_text(errors="replace") if out.exists() else "") + (
                err.read_text(errors="replace") if err.exists() else ""
            )
            parts.append(f"--- {self.name} start {k} ---\n{text}")
        return "\n".join(parts)


class ProcessGraph:
    """A set of node processes started in the test's ROS environment.

    >>> with ProcessGraph(tmp_path) as graph:
    ...     graph.recorder(tmp_path / "run.mcap")
    ...     graph.start("vehicle_sim", real_time_factor=8.0)
    ...     graph.start("dock_controller")
    ...     graph["dock_controller"].kill(); graph["dock_controller"].restart()

    On exit every node still running gets SIGINT (SIGABRT and SIGKILL after ``STOP_TIMEOUT_S``).
    """

    def __init__(
        self, workdir: Path, source: NodeSource | None = None, env: Mapping[str, str] | None = None
    ) -> None:
        self.workdir = Path(workdir)
        self.workdir.mkdir(parents=True, exist_ok=True)
        self.source = source or NodeSource.venv()
        base = dict(self.source.env)
        # the test's DDS isolation (test/conftest.py) wins over the source's environment
        for key in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE"):
            if key in os.environ:
                base[key] = os.environ[key]
        base.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        base["PYTHONUNBUFFERED"] = "1"
        base.update(env or {})
        self.env = base
        self.nodes: dict[str, NodeProcess] = {}
        self.order: list[str] = []  # the start order (restarts not repeated)

    def command(
        self, name: str, params: Mapping[str, object] | None = None, args: Sequence[str] = ()
    ) -> list[str]:
        """The command line of node ``name``: console script, its params file, sim time for the
        nodes on the simulator's clock, then ``params`` as ``-p`` overrides and ``args``."""
        node = name.split("#")[0]
        merged: dict[str, object] = {"use_sim_time": True} if node in SIM_TIME_NODES else {}
        merged.update(params or {})
        cmd = [
            str(self.source.command(node)),
            "--ros-args",
            "--params-file",
            str(self.source.params_file(node)),
        ]
        for key, value in merged.items():
            cmd += ["-p", f"{key}:={ros_value(value)}"]
        return cmd + list(args)

    def start(self, name: str, *, args: Sequence[str] = (), **params: object) -> NodeProcess:
        """Start node ``name`` (``vehicle_sim``, ``dock_estimator``, ... ; ``name#2`` for a second
        instance) with parameter overrides ``params``."""
        if name in self.nodes:
            raise ValueError(f"{name} exists: use graph[{name!r}].restart()")
        process = NodeProcess(name, self.command(name, params, args), self.env, self.workdir)
        self.nodes[name] = process
        self.order.append(name)
        return process.start()

    def recorder(self, output: Path, **params: object) -> NodeProcess:
        """Start ``mcap_recorder`` writing ``output`` (wall-clock log times)."""
        return self.start("mcap_recorder", output=str(output), **params)

    def __getitem__(self, name: str) -> NodeProcess:
        return self.nodes[name]

    def stop(self, timeout_s: float = STOP_TIMEOUT_S) -> dict[str, int | None]:
        """SIGINT every running node, the recorders once the others have ended (so they record
        the end), wait; SIGKILL what does not stop in ``timeout_s`` (a death: see
        :attr:`NodeProcess.deaths`). Returns each node's last exit status."""
        recorders = [n for n in self.order if n.startswith("mcap_recorder")]
        for group in ([n for n in self.order if n not in recorders], recorders):
            for name in group:
                self.nodes[name].send(signal.SIGINT, "SIGINT")
            deadline = time.monotonic() + timeout_s
            for name in group:
                p = self.nodes[name]
                if p.alive and p.wait(max(0.1, deadline - time.monotonic())) is None:
                    p.force_stop()
                p._collect()
        return {
            name: (p.popen.returncode if p.popen is not None else None)
            for name, p in self.nodes.items()
        }

    def deaths(self) -> dict[str, list[Exit]]:
        """Every node's unrequested ends (see :attr:`NodeProcess.deaths`)."""
        return {name: p.deaths for name, p in self.nodes.items() if p.deaths}

    def logs(self, names: Iterable[str] | None = None, tail: int = 4000) -> str:
        """The last ``tail`` characters of each node's logs (for assertion messages)."""
        return "\n".join(self.nodes[n].log()[-tail:] for n in (names or self.order))

    def __enter__(self) -> ProcessGraph:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


def wait_until(predicate: Callable[[], bool], timeout_s: float, period_s: float = 0.05) -> bool:
    """Poll ``predicate`` until true or ``timeout_s`` of wall time; returns its last value."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() >= deadline:
            return bool(predicate())
        time.sleep(period_s)
    return True


def read_recording(path: Path) -> Any:
    """The recording as :class:`auv_dock_sim.recording.RecordedRun` (read by scanning when it
    is unfinalised: a killed recorder's file too). Imports no rclpy."""
    from auv_dock_sim.recording import load_run

    return load_run(path)


@dataclass
class Received:
    """Messages of one topic as the probe received them: ``(wall monotonic time, message)``."""

    topic: str
    items: list[tuple[float, Any]] = field(default_factory=list)

    @property
    def messages(self) -> list[Any]:
        return [m for _, m in self.items]

    def since(self, wall: float) -> list[tuple[float, Any]]:
        return [(t, m) for t, m in self.items if t >= wall]


class GraphProbe:
    """An rclpy node in the test process (its own context, spun in a background thread) that
    follows the graph: ``/clock`` (:attr:`sim_time`), the latched docking report
    (:attr:`report`), ``/diagnostics`` per node (:meth:`diagnostics`), and any topic passed to
    :meth:`follow`. It publishes nothing the graph's nodes wait for.
    """

    def __init__(self, namespace: str = "/") -> None:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rosgraph_msgs.msg import Clock

        from auv_dock_guidance.nodes import topics
        from auv_dock_msgs.msg import DockingReport

        self._topics = topics
        self.namespace = namespace
        self.context = Context()
        rclpy.init(context=self.context, args=[])
        self.node = rclpy.create_node(
            "graph_probe", context=self.context, namespace=namespace, start_parameter_services=False
        )
        self._lock = threading.Lock()
        self.sim_time = math.nan
        self.clock_wall = math.nan  # monotonic wall time of the last /clock
        self.report: Any = None
        self._diagnostics: dict[str, dict[str, str]] = {}
        self.received: dict[str, Received] = {}
        self.node.create_subscription(Clock, topics.CLOCK, self._on_clock, 10)
        self.node.create_subscription(
            DockingReport, topics.DOCKING_REPORT, self._on_report, topics.LATCHED
        )
        self.node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self._on_diagnostics, 50)
        self._executor = SingleThreadedExecutor(context=self.context)
        self._executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, name="graph_probe", daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        from rclpy.executors import ExternalShutdownException

        try:
            while self.context.ok():
                self._executor.spin_once(timeout_sec=0.05)
        except (ExternalShutdownException, Exception):  # noqa: BLE001 - shut down under us
            pass

    def _on_clock(self, msg: Any) -> None:
        self.sim_time = msg.clock.sec + 1e-9 * msg.clock.nanosec
        self.clock_wall = time.monotonic()

    def _on_report(self, msg: Any) -> None:
        self.report = msg

    def _on_diagnostics(self, msg: Any) -> None:
        with self._lock:
            for status in msg.status:
                self._diagnostics[status.name] = {kv.key: kv.value for kv in status.values}

    def follow(self, name: str, msg_type: type, qos: Any = 100) -> Received:
        """Keep every message of topic ``name`` (relative to the probe's namespace)."""
        received = Received(self.node.resolve_topic_name(name))
        self.received[name] = received

        def keep(msg: Any) -> None:
            received.items.append((time.monotonic(), msg))

        self.node.create_subscription(msg_type, name, keep, qos)
        return received

    def diagnostics(self, node: str) -> dict[str, str]:
        """The last diagnostic values of ``node`` (fully qualified name, e.g.
        ``/dock_controller``; {} before the first)."""
        with self._lock:
            return dict(self._diagnostics.get(node, {}))

    def wait_sim_time(self, t_s: float, timeout_s: float) -> bool:
        """Wait until ``/clock`` has reached ``t_s``."""
        return wait_until(lambda: self.sim_time >= t_s, timeout_s)

    def wait_report(self, timeout_s: float) -> Any:
        wait_until(lambda: self.report is not None, timeout_s, period_s=0.1)
        return self.report

    def close(self) -> None:
        import rclpy

        rclpy.try_shutdown(context=self.context)
        self._thread.join(timeout=5.0)
        self._executor.shutdown()
        self.node.destroy_node()

    def __enter__(self) -> GraphProbe:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
