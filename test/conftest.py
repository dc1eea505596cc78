"""Session-wide ROS 2 environment and fixtures for the whole test suite.

Isolation of DDS traffic, set here at import time, i.e. before any test module imports rclpy:

* ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` keeps discovery on this host (it still works across
  processes, so system tests may start nodes in subprocesses that inherit the environment).
* ``ROS_DOMAIN_ID`` is distinct per pytest process (a run, or each of its xdist workers, which
  import this file themselves): each takes an exclusive ``flock`` on
  ``$TMPDIR/auv_dock_ros_domain_<id>.lock`` for the first free id, starting from an offset derived from
  the pid, in 1..101 (the Fast DDS port range; 0 is the default domain that interactive ROS sessions
  use). The lock is released when the process exits. ``AUV_DOCK_TEST_DOMAIN_ID=<id>`` forces an id
  (xdist worker ``gw<k>``: id + k).

Fixtures (no imports needed in tests):

* ``ros_context``: a fresh, initialised ``rclpy.context.Context`` per test, shut down afterwards.
* ``ros_executor``: a ``SingleThreadedExecutor`` on ``ros_context``, shut down afterwards.
* ``spin_until``: the :func:`spin_until` helper below.

Markers (``pytest.ini``), set here from each test's directory: ``ros`` for ``integration/`` and
``system/``, ``slow`` for ``system/`` too. ``-m "not slow"`` or ``-m "not ros"`` selects; ``make
test`` and CI run everything.

Garbage is collected before every ``ros`` test and the survivors frozen for its duration
(:func:`_no_collector_pauses`). Otherwise the cyclic collector frees the earlier tests' garbage
whenever it runs: in a full suite run one such collection took 1.65 s (38 398 objects freed) in the
middle of ``test_faults``' SIGKILL case, whose in-process rig then fell behind a vehicle_sim
running at 8x real time, and another 5.9 s.
"""

from __future__ import annotations

import fcntl
import gc
import os
import tempfile
import time
from collections.abc import Callable, Iterator
from typing import IO, TYPE_CHECKING

import pytest

if TYPE_CHECKING:
    from rclpy.context import Context
    from rclpy.executors import Executor

_DOMAIN_IDS = range(1, 102)
_domain_locks: list[IO[str]] = []  # held open for the whole session


def _claim_domain_id(forced_env: str | None = 'AUV_DOCK_TEST_DOMAIN_ID') -> int:
    """Return a ROS domain id no other concurrent pytest run on this host holds (nor this one:
    each call claims another)."""
    forced = os.environ.get(forced_env) if forced_env else None
    if forced:  # xdist worker gw<k> takes the forced id + k: workers never share a domain
        worker = os.environ.get('PYTEST_XDIST_WORKER', 'gw0')
        return int(forced) + int(worker.removeprefix('gw') or 0)
    n = len(_DOMAIN_IDS)
    start = os.getpid() % n
    for k in range(n):
        domain_id = _DOMAIN_IDS[(start + k) % n]
        path = os.path.join(tempfile.gettempdir(), f'auv_dock_ros_domain_{domain_id}.lock')
        lock = open(path, 'a')  # noqa: SIM115 - kept open on purpose: the lock lives with the fd
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            lock.close()
            continue
        _domain_locks.append(lock)
        return domain_id
    raise RuntimeError(f'all ROS domain ids {_DOMAIN_IDS.start}..{_DOMAIN_IDS.stop - 1} are in use')


os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['ROS_DOMAIN_ID'] = str(_claim_domain_id())


def pytest_report_header(config: pytest.Config) -> str:
    return (
        f"ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']} "
        f"ROS_AUTOMATIC_DISCOVERY_RANGE={os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE']}"
    )


def spin_until(
    executor: Executor,
    predicate: Callable[[], bool],
    timeout_s: float,
    *,
    spin_period_s: float = 0.05,
) -> bool:
    """Spin ``executor`` until ``predicate()`` is true or ``timeout_s`` of wall time has passed.

    Parameters
    ----------
    executor
        Executor with the nodes under test added.
    predicate
        Condition to wait for; evaluated before each spin.
    timeout_s
        Deadline in seconds of wall-clock time.
    spin_period_s
        Upper bound of one ``spin_once`` wait, in seconds.

    Returns
    -------
    bool
        ``predicate()`` at return: callers assert on it.
    """
    deadline = time.monotonic() + timeout_s
    while not predicate():
        remaining = deadline - time.monotonic()
        if remaining <= 0.0:
            return bool(predicate())
        executor.spin_once(timeout_sec=min(spin_period_s, remaining))
    return True


@pytest.fixture(scope='session')
def private_domain_id() -> int:
    """A second domain id of this run's own, for a whole graph that must not meet anything
    else the suite started (the demo refuses a domain with another auv-dock graph on it)."""
    return _claim_domain_id(forced_env=None)


@pytest.fixture(name='spin_until')
def spin_until_fixture() -> Callable[..., bool]:
    """The :func:`spin_until` helper."""
    return spin_until


@pytest.fixture
def ros_context() -> Iterator[Context]:
    """A fresh rclpy Context, initialised for this test and shut down after it."""
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context)
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)


@pytest.fixture
def ros_executor(ros_context: Context) -> Iterator[Executor]:
    """A SingleThreadedExecutor on ``ros_context``; nodes added to it are the test's to destroy."""
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor(context=ros_context)
    try:
        yield executor
    finally:
        executor.shutdown()


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        kind = item.path.parent.name
        if kind in ('integration', 'system'):
            item.add_marker(pytest.mark.ros)
        if kind == 'system':
            item.add_marker(pytest.mark.slow)


@pytest.fixture(autouse=True)
def _no_collector_pauses(request: pytest.FixtureRequest) -> Iterator[None]:
    """For ``ros`` tests: collect before the test, freeze what survives, unfreeze after (module
    docstring). Unit tests are left alone: they time nothing against a clock."""
    if request.node.get_closest_marker('ros') is None:
        yield
        return
    gc.collect()
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()
