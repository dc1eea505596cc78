"""The packages as a ROS user gets them: ``colcon build`` (non-symlink install, once per session:
the ``colcon_install`` fixture of conftest.py), every console script started from ``install/``
with the environment of ``source install/setup.bash``, and ``colcon test`` + ``colcon
test-result``."""

from __future__ import annotations

import json
import math
import re
import signal
import subprocess
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

if TYPE_CHECKING:
    from conftest import ColconInstall  # test/system/conftest.py

REPO = Path(__file__).resolve().parents[2]

PYTHON_PACKAGES = ("auv_dock_guidance", "auv_dock_sim")
#: node console scripts that spin until SIGINT, and their arguments (each in its own namespace, so
#: that they do not form a graph: this checks that each starts from install/ and finds its config)
SPINNING = {
    "dock_estimator": ("auv_dock_guidance", ["-p", "use_sim_time:=true"]),
    "idvd_planner": ("auv_dock_guidance", ["-p", "use_sim_time:=true"]),
    "dock_controller": ("auv_dock_guidance", ["-p", "use_sim_time:=true"]),
    "vehicle_sim": ("auv_dock_sim", []),  # owns /clock: wall time; waits for a graph to step
    "mcap_recorder": ("auv_dock_sim", []),  # + output:=<tmp>/run.mcap
}
#: console scripts that run to completion (tests below)
FINITE = {"auv-dock": "auv_dock_guidance", "mcap_replay": "auv_dock_sim"}
#: the sub-commands of the installed auv-dock, in help order: both packages' entry points
AUV_DOCK_COMMANDS = ["demo", "plan", "sitl", "compare", "campaign", "report", "replay", "recover"]
HOLD_S = 2.0  # how long every node must stay up once it is in the ROS graph
STARTUP_TIMEOUT_S = 120.0  # imports (casadi, scipy) and the planner's solver builds, 2 busy cores


def test_console_scripts_are_installed_where_ros2_run_finds_them(
    colcon_install: ColconInstall,
) -> None:
    installed = {
        (pkg, p.name)
        for pkg in PYTHON_PACKAGES
        for p in (colcon_install.install / pkg / "lib" / pkg).iterdir()
    }
    tested = {(pkg, name) for name, (pkg, _) in SPINNING.items()} | {
        (pkg, name) for name, pkg in FINITE.items()
    }
    assert installed == tested


def test_every_config_file_is_installed(colcon_install: ColconInstall) -> None:
    share = colcon_install.install / "auv_dock_guidance" / "share" / "auv_dock_guidance" / "config"
    repo_files = {
        p.relative_to(REPO / "config") for p in (REPO / "config").rglob("*") if p.is_file()
    }
    assert repo_files and {"nodes", "sim", "campaigns"} <= {p.parts[0] for p in repo_files}
    installed = {p.relative_to(share) for p in share.rglob("*") if p.is_file()}
    assert installed == repo_files
    for rel in repo_files:  # a copy, not a link into the repository
        assert not (share / rel).is_symlink()
        assert (share / rel).read_bytes() == (REPO / "config" / rel).read_bytes()


def _interpreter(script: Path) -> str:
    """The interpreter of a console script (its ``#!`` line)."""
    first = script.read_text(encoding="utf-8").splitlines()[0]
    assert first.startswith("#!"), first
    return first[2:].strip()


def test_installed_copies_are_imported_and_find_the_installed_config(
    colcon_install: ColconInstall, tmp_path: Path
) -> None:
    code = (
        "import json, auv_dock_guidance, auv_dock_sim, auv_dock_msgs.msg\n"
        "from auv_dock_guidance.core.config import default_config_dir\n"
        "print(json.dumps({m.__name__: m.__file__ for m in "
        "(auv_dock_guidance, auv_dock_sim, auv_dock_msgs.msg)} | "
        "{'config': str(default_config_dir())}))\n"
    )
    python = _interpreter(colcon_install.executable("auv_dock_guidance", "dock_estimator"))
    done = subprocess.run(
        [python, "-c", code],
        env=dict(colcon_install.env),
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    found = json.loads(done.stdout)
    install = colcon_install.install.resolve()
    for module in ("auv_dock_guidance", "auv_dock_sim", "auv_dock_msgs.msg"):
        path = Path(found[module]).resolve()
        assert path.is_relative_to(install), (module, path)  # not the repository's editable copy
        assert "site-packages" in path.parts
    assert (
        Path(found["config"])
        == colcon_install.install / "auv_dock_guidance" / "share" / "auv_dock_guidance" / "config"
    )


@dataclass
class NodeRun:
    """One console script started from install/ and stopped with SIGINT."""

    name: str
    namespace: str
    seen_after_s: float | None  # wall time until the node was in the ROS graph
    alive_after_hold: bool
    returncode: int | None
    stdout: str
    stderr: str


@dataclass
class SpinningNodes:
    runs: dict[str, NodeRun]
    recording: Path  # mcap_recorder's output


def _graph_namespaces(node: Any) -> set[str]:
    return {ns for _, ns in node.get_node_names_and_namespaces()}


@pytest.fixture(scope="module")
def spinning_nodes(
    colcon_install: ColconInstall, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[SpinningNodes]:
    """Every spinning console script started at once from install/ (own namespace each), watched
    in the ROS graph until all are up, held HOLD_S, then SIGINT."""
    import rclpy
    from rclpy.context import Context

    cwd = tmp_path_factory.mktemp("colcon_nodes")
    recording = cwd / "run.mcap"
    procs: dict[str, subprocess.Popen[str]] = {}
    namespaces = {name: f"/colcon_{name}" for name in SPINNING}
    context = Context()
    rclpy.init(context=context)
    probe = rclpy.create_node("colcon_probe", context=context)
    try:
        start = time.monotonic()
        for name, (package, args) in SPINNING.items():
            extra = ["-p", f"output:={recording}"] if name == "mcap_recorder" else []
            cmd = [
                str(colcon_install.executable(package, name)),
                "--ros-args",
                "-r",
                f"__ns:={namespaces[name]}",
                *args,
                *extra,
            ]
            procs[name] = subprocess.Popen(
                cmd,
                cwd=cwd,
                env={**colcon_install.env, "PYTHONFAULTHANDLER": "1"},
                text=True,
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                stdin=subprocess.DEVNULL,
            )
        seen: dict[str, float] = {}
        while len(seen) < len(procs) and time.monotonic() - start < STARTUP_TIMEOUT_S:
            if any(p.poll() is not None for n, p in procs.items() if n not in seen):
                break  # one died before it was seen
            up = _graph_namespaces(probe)
            seen |= {
                n: time.monotonic() - start
                for n, ns in namespaces.items()
                if ns in up and n not in seen
            }
            time.sleep(0.1)
        time.sleep(HOLD_S)
        alive = {name: p.poll() is None for name, p in procs.items()}
        for p in procs.values():
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        runs = {}
        for name, p in procs.items():
            try:
                out, err = p.communicate(timeout=60)
            except subprocess.TimeoutExpired:  # hung: SIGABRT makes faulthandler print the stacks
                p.send_signal(signal.SIGABRT)
                try:
                    out, err = p.communicate(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()
                    out, err = p.communicate()
            runs[name] = NodeRun(
                name, namespaces[name], seen.get(name), alive[name], p.returncode, out, err
            )
        yield SpinningNodes(runs, recording)
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.kill()
                p.wait()
        probe.destroy_node()
        rclpy.try_shutdown(context=context)


@pytest.mark.parametrize("name", sorted(SPINNING))
def test_node_starts_from_install_and_stops_cleanly_on_sigint(
    spinning_nodes: SpinningNodes, name: str
) -> None:
    run = spinning_nodes.runs[name]
    logs = f"stdout:\n{run.stdout[-3000:]}\nstderr:\n{run.stderr[-3000:]}"
    assert run.seen_after_s is not None, f"{name} never joined the ROS graph\n{logs}"
    assert run.alive_after_hold, f"{name} exited within {HOLD_S} s of starting\n{logs}"
    assert run.returncode == 0, logs
    for bad in ("Traceback", "[ERROR]", "No such file", "file not found"):
        assert bad not in run.stderr + run.stdout, logs


def test_recorder_from_install_writes_a_file_replay_from_install_plays_it(
    spinning_nodes: SpinningNodes, colcon_install: ColconInstall, tmp_path: Path
) -> None:
    recording = spinning_nodes.recording
    assert recording.is_file() and recording.stat().st_size > 0
    exe = colcon_install.executable("auv_dock_sim", "mcap_replay")
    done = subprocess.run(
        [
            str(exe),
            "--ros-args",
            "-r",
            "__ns:=/colcon_mcap_replay",
            "-p",
            f"input:={recording}",
            "-p",
            "wait_for_graph:=false",
        ],
        cwd=tmp_path,
        env=dict(colcon_install.env),
        capture_output=True,
        text=True,
        timeout=120,
        stdin=subprocess.DEVNULL,
    )
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr and "replay finished" in done.stderr, done.stderr


def test_auv_dock_from_install_has_both_packages_commands(
    colcon_install: ColconInstall, tmp_path: Path
) -> None:
    """auv_dock_guidance's console script finds auv_dock_sim's sub-commands through the entry
    points of its install/ prefix (``auv_dock.commands``)."""
    exe = colcon_install.executable("auv_dock_guidance", "auv-dock")
    done = subprocess.run(
        [str(exe), "--help"],
        cwd=tmp_path,
        env=dict(colcon_install.env),
        capture_output=True,
        text=True,
        timeout=120,
        stdin=subprocess.DEVNULL,
    )
    assert done.returncode == 0, done.stderr
    listed = re.search(r"\{([a-z,-]+)\}", done.stdout)
    assert listed is not None, done.stdout
    assert listed.group(1).split(",") == AUV_DOCK_COMMANDS


def test_auv_dock_plan_from_install(colcon_install: ColconInstall, tmp_path: Path) -> None:
    exe = colcon_install.executable("auv_dock_guidance", "auv-dock")
    done = subprocess.run(
        [str(exe), "plan", "--scenario", "s1", "--json"],
        cwd=tmp_path,
        env=dict(colcon_install.env),
        capture_output=True,
        text=True,
        timeout=180,
        stdin=subprocess.DEVNULL,
    )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["scenario"] == "s1" and report["success"] is True
    assert math.isfinite(report["J"]) and report["J"] > 0.0


# colcon test-result's counts ("1 failure", "2 failures": the plural follows the number)
_SUMMARY = re.compile(
    r"^Summary: (\d+) tests?, (\d+) errors?, (\d+) failures?, (\d+) skipped$", re.M
)
_PER_FILE = re.compile(
    r"^build/(\w+)/pytest\.xml: (\d+) tests?, (\d+) errors?, (\d+) failures?", re.M
)


def test_colcon_test_runs_each_packages_share_of_the_suite(colcon_install: ColconInstall) -> None:
    start = time.monotonic()
    test = colcon_install.colcon(
        "test",
        "--packages-select",
        *PYTHON_PACKAGES,
        "--event-handlers",
        "console_cohesion+",
        log_name="colcon_test.log",
    )
    seconds = time.monotonic() - start
    assert test.returncode == 0, test.stdout[-6000:] + test.stderr[-3000:]
    # --all: a line per result file, also those without failures (--verbose: the failures' text)
    result = colcon_install.colcon(
        "test-result", "--all", "--verbose", log_name="colcon_test_result.log"
    )
    out = result.stdout
    summary = _SUMMARY.search(out)
    assert summary is not None, out
    tests, errors, failures, _ = map(int, summary.groups())
    per_package = {m[0]: tuple(map(int, m[1:])) for m in _PER_FILE.findall(out)}
    print(
        f"colcon build {colcon_install.build_seconds:.1f} s, colcon test {seconds:.1f} s: "
        f"{per_package}"
    )
    assert set(per_package) == set(PYTHON_PACKAGES), out
    assert all(n > 0 for n, _, _ in per_package.values()), out
    assert tests == sum(n for n, _, _ in per_package.values()) > 0
    assert errors == 0 and failures == 0, out[-6000:]
    assert result.returncode == 0, out[-6000:]
