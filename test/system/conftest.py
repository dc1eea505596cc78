"""Fixtures of the system tests.

* ``colcon_install``: the three packages built once per session with real ``colcon build`` (as a ROS
  user would: a workspace whose ``src/auv-dock`` holds the packages and config/, non-symlink
  install), the venv's interpreter and ROS wheels standing in for ``/opt/ros/jazzy``. It returns a
  :class:`ColconInstall`: the install directory and ``env``, the environment that
  ``source install/setup.bash`` gives, to start nodes from ``install/`` as separate processes::

      def test_x(colcon_install):
          exe = colcon_install.executable("auv_dock_guidance", "dock_estimator")
          subprocess.run([exe, "--ros-args", ...], env=colcon_install.env, cwd=tmp_path)

* ``node_source``, ``process_graph``, ``graph_probe``: the process harness of graph_processes.py
  (each node its own process; from .venv/bin, or from ``colcon_install`` with
  ``AUV_DOCK_NODES=colcon``) and an rclpy probe in the test process.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

if TYPE_CHECKING:
    from graph_processes import GraphProbe, NodeSource, ProcessGraph

REPO = Path(__file__).resolve().parents[2]
VENV = Path(sys.prefix)
#: what a workspace's src/auv-dock needs: the three packages and the configuration they install
WORKSPACE_ITEMS = ("auv_dock_msgs", "auv_dock_guidance", "auv_dock_sim", "config")
COLCON_TIMEOUT_S = 600.0


@dataclass(frozen=True)
class ColconInstall:
    """A colcon workspace built from this repository."""

    workspace: Path  # colcon ran here: src/, build/, install/, log/
    install: Path  # workspace / "install"
    env: Mapping[str, str]  # os.environ after `source install/setup.bash` (+ the venv on PATH)
    build_env: Mapping[str, str]  # what colcon build ran with (and colcon test should)
    build_seconds: float

    def executable(self, package: str, name: str) -> Path:
        """A console script as ``ros2 run <package> <name>`` finds it: install/<pkg>/lib/<pkg>/."""
        path = self.install / package / "lib" / package / name
        assert path.is_file(), f"{name} is not installed at {path}"
        return path

    def colcon(
        self, *args: str, timeout_s: float = COLCON_TIMEOUT_S, log_name: str | None = None
    ) -> subprocess.CompletedProcess[str]:
        """Run ``colcon ARGS`` in the workspace with the build environment (output captured, and
        written to ``workspace/<log_name>`` if given)."""
        done = subprocess.run(
            [str(VENV / "bin" / "colcon"), *args],
            cwd=self.workspace,
            env=dict(self.build_env),
            capture_output=True,
            text=True,
            timeout=timeout_s,
            stdin=subprocess.DEVNULL,
        )
        if log_name:
            (self.workspace / log_name).write_text(done.stdout + done.stderr, encoding="utf-8")
        return done


def colcon_build_env(workspace: Path) -> dict[str, str]:
    """The environment of ``colcon build``: the venv's interpreter first on PATH, the venv as the
    underlay prefix (the ROS wheels install their share/ and cmake files there, as /opt/ros/jazzy
    would hold them; scripts/bootstrap.sh has already pointed their exported include dirs at the
    venv), and no user colcon configuration (COLCON_HOME in the workspace)."""
    env = dict(os.environ)
    env["PATH"] = f"{VENV / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    env["AMENT_PREFIX_PATH"] = str(VENV)
    env["CMAKE_PREFIX_PATH"] = str(VENV)
    env["COLCON_HOME"] = str(workspace / ".colcon")
    for name in ("PYTHONPATH", "COLCON_DEFAULTS_FILE", "PYTEST_ADDOPTS"):
        env.pop(name, None)
    return env


def sourced_env(install: Path, base: Mapping[str, str]) -> dict[str, str]:
    """The environment ``source install/setup.bash`` leaves in a shell started with ``base``."""
    done = subprocess.run(
        ["bash", "-c", 'source "$1/setup.bash" && env -0', "bash", str(install)],
        env=dict(base),
        capture_output=True,
        timeout=60,
        check=True,
    )
    env = {}
    for item in done.stdout.split(b"\0"):
        if item:
            key, _, value = item.decode().partition("=")
            env[key] = value
    return env


@pytest.fixture(scope="session")
def colcon_install(tmp_path_factory: pytest.TempPathFactory) -> ColconInstall:
    """``colcon build`` of auv_dock_msgs, auv_dock_guidance and auv_dock_sim, once per session."""
    workspace = tmp_path_factory.mktemp("colcon_ws")
    src = workspace / "src" / "auv-dock"
    src.mkdir(parents=True)
    for item in WORKSPACE_ITEMS:
        (src / item).symlink_to(REPO / item, target_is_directory=True)
    env = colcon_build_env(workspace)
    start = time.monotonic()
    done = subprocess.run(
        [str(VENV / "bin" / "colcon"), "build", "--event-handlers", "console_cohesion+"],
        cwd=workspace,
        env=env,
        capture_output=True,
        text=True,
        timeout=COLCON_TIMEOUT_S,
        stdin=subprocess.DEVNULL,
    )
    seconds = time.monotonic() - start
    (workspace / "colcon_build.log").write_text(done.stdout + done.stderr, encoding="utf-8")
    assert done.returncode == 0, f"colcon build failed:\n{(done.stdout + done.stderr)[-6000:]}"
    install = workspace / "install"
    return ColconInstall(
        workspace=workspace,
        install=install,
        env=sourced_env(install, env),
        build_env=env,
        build_seconds=seconds,
    )


# -- process graphs (test/system/graph_processes.py) -----------------------------------------------
#: ``AUV_DOCK_NODES=colcon`` runs the process tests' nodes from the ``colcon_install`` workspace
#: instead of the venv's console scripts (same harness, same tests).
NODES_FROM_ENV = "AUV_DOCK_NODES"


@pytest.fixture(scope="session")
def node_source(request: pytest.FixtureRequest) -> NodeSource:
    """Where the process tests start the nodes from: ``.venv/bin`` and the repository's config/
    (default), or with ``AUV_DOCK_NODES=colcon`` the install/ of the ``colcon_install`` fixture
    and the config installed there."""
    from graph_processes import NodeSource

    where = os.environ.get(NODES_FROM_ENV, "venv")
    if where == "colcon":
        return NodeSource.colcon(request.getfixturevalue("colcon_install"))
    if where != "venv":
        raise pytest.UsageError(f"{NODES_FROM_ENV} must be venv or colcon, got {where!r}")
    return NodeSource.venv()


@pytest.fixture
def process_graph(tmp_path: Path, node_source: NodeSource) -> Iterator[ProcessGraph]:
    """A :class:`ProcessGraph` logging to ``tmp_path/graph``; every node still running at the
    end of the test gets SIGINT (SIGKILL if it does not stop)."""
    from graph_processes import ProcessGraph

    with ProcessGraph(tmp_path / "graph", node_source) as graph:
        yield graph


@pytest.fixture
def graph_probe() -> Iterator[GraphProbe]:
    """A :class:`GraphProbe`: an rclpy node in the test process following /clock, the docking
    report and /diagnostics (own context, background thread)."""
    from graph_processes import GraphProbe

    with GraphProbe() as probe:
        yield probe
