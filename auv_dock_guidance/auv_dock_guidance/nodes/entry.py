"""The console entry shared by the nodes: init rclpy from the command line (``--ros-args``), build
one node, spin it until SIGINT, SIGTERM or shutdown, destroy it, shut down (all in the main
thread), and turn start-up errors into the project's one-line message with exit status 2.

A node that cannot start because of its input (a parameter out of range or of the wrong type, a
scenario that does not exist, an unreadable ``--params-file``, a ROS-argument syntax error) prints
exactly one line on stderr, ``<program>: error: <what>``, and exits with status 2, without a
traceback; e.g. ``dock_controller: error: parameter rate_hz = -5.0 is out of range (0, 1000] Hz
(config/nodes/dock_controller.yaml)``. Any other exception is a bug and keeps its traceback.

Three entry points, from the most to the least complete:

* :func:`spin_node` / :func:`run_node_main`: the whole main of a node console script (the guidance
  nodes use it): ``return spin_node(MyNode, argv)``.
* :func:`startup_errors`: a context manager for mains that run their own loop (``vehicle_sim``,
  ``mcap_recorder``, ``mcap_replay``): errors raised inside it become the one line and
  ``SystemExit(2)``; wrap the start-up (``init_rclpy`` and the node constructor, or the whole
  main: only start-up kinds of errors are mapped).
* :func:`startup_error_message`: the mapping itself (exception -> one line, or None).
* :func:`shut_down`: the end of every node main, bounded in time (a hung DDS teardown prints the
  stacks and exits 1 after :data:`TEARDOWN_TIMEOUT_S`).

Errors raised while a lifecycle node is configured or activated are mapped too: through
:func:`run_node_main`'s ``transitions`` (which records the exception that rclpy's lifecycle
machinery would swallow), or when a node's own start-up raises an exception whose ``__cause__``
(``raise NodeStartupError(...) from err``) is one of the kinds above.
"""

from __future__ import annotations

import ast
import faulthandler
import os
import re
import signal
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import rclpy
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterException,
)
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from ..core.config import ConfigError, UnknownNameError, display_path

__all__ = [
    "EXIT_BAD_INPUT",
    "StartupFailure",
    "init_rclpy",
    "run_node_main",
    "shut_down",
    "spin_node",
    "spin_until_stopped",
    "startup_error_message",
    "startup_errors",
]

#: Exit status of a node that cannot start because of its input.
EXIT_BAD_INPUT = 2
#: Longest wall time the teardown of a node console script may take (:func:`shut_down`).
TEARDOWN_TIMEOUT_S = 20.0
#: Longest wait of a node main's loop, so that its signal handlers run this soon (s).
SIGNAL_POLL_S = 0.1

_RCL_PARSE = re.compile(
    r"Couldn't parse (?P<what>[\w ]+?): '(?P<arg>.*?)'\.(?: Error: "
    r"(?P<error>.*?))?(?:, at /.*)?$"
)
_RCL_LOCATION = re.compile(r", at /\S+:\d+")
_HINTS = {
    "parameter override rule": "-p NAME:=VALUE",
    "remap rule": "-r FROM:=TO",
    "log level": "--log-level [LOGGER:=]LEVEL",
}
_VALUE = re.compile(
    r"Invalid parameter value \((?P<value>.*)\) for parameter\. "
    r"Reason: (?P<reason>.*): (?P<name>[^:]+)$"
)
_RANGE = re.compile(r"out of range Min: (?P<lo>\S+), Max: (?P<hi>\S+), value")
_TYPE = re.compile(
    r"Trying to set parameter '(?P<name>.*)' to '(?P<value>.*)' of type "
    r"'(?P<got>\w+)', expecting type '(?P<want>\w+)'"
)


class StartupFailure(RuntimeError):
    """A lifecycle transition that :func:`run_node_main` triggered did not succeed (returned
    FAILURE or ERROR); its ``__cause__`` is the exception the transition raised, if any."""


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _causes(err: BaseException) -> Iterator[BaseException]:
    """``err``, then its explicit causes (``raise ... from``), then its implicit context."""
    seen: set[int] = set()
    current: BaseException | None = err
    while current is not None and id(current) not in seen:
        seen.add(id(current))
        yield current
        current = current.__cause__ or current.__context__


def _rcl_message(text: str) -> str | None:
    """An rcl argument-parsing failure (``failed to initialize rcl: Couldn't parse ...``) as one
    line without its C source locations; None for other rcl errors."""
    text = _one_line(text).removeprefix("failed to initialize rcl: ")
    match = _RCL_PARSE.search(text)
    if match is None:
        if text.startswith("Couldn't parse"):
            return "invalid ROS arguments: " + _RCL_LOCATION.sub("", text).rstrip(", .")
        return None
    what, arg, error = match["what"], match["arg"], match["error"] or ""
    error = _RCL_LOCATION.sub("", error).strip()
    if what == "params file":
        path = arg.removeprefix("--params-file").strip()
        return f"cannot read the parameters file {path}: {error or 'invalid file'}"
    hint = _HINTS.get(what)
    return f"invalid ROS argument {arg!r} ({what}" + (f"; expected {hint}" if hint else "") + ")"


def startup_error_message(
    err: BaseException, extra: tuple[type[BaseException], ...] = ()
) -> str | None:
    """The one-line message for a node start-up error, or None if ``err`` is not one.

    Recognised (in ``err`` or its chain of causes): :class:`ConfigError` (with
    :class:`~auv_dock_guidance.nodes.parameters.ParameterError`, its parameter flavour), rclpy's
    parameter exceptions (``InvalidParameterValueException``, ``InvalidParameterTypeException``
    and other ``ParameterException``), rcl's argument and parameter-file parsing errors
    (``RCLError``, ``UnknownROSArgsError``) and the types in ``extra`` (their ``str()``).
    """
    for cause in _causes(err):
        if isinstance(cause, UnknownNameError):
            return (
                f"parameter {cause.kind} = {cause.name!r} names no {cause.kind} in "
                f"{display_path(cause.directory)} (available: "
                f"{', '.join(cause.available) or 'none'})"
            )
        if isinstance(cause, ConfigError):
            return _one_line(str(cause))
        if isinstance(cause, InvalidParameterValueException):
            match = _VALUE.match(_one_line(str(cause)))
            if match is None:
                return _one_line(str(cause))
            name, value, reason = match["name"], match["value"], match["reason"]
            limits = _RANGE.search(reason)
            if limits:
                return (
                    f"parameter {name} = {value} is out of range [{limits['lo']}, {limits['hi']}]"
                )
            return f"parameter {name} = {value} is invalid: {reason}"
        if isinstance(cause, InvalidParameterTypeException):
            match = _TYPE.search(_one_line(str(cause)))
            if match is None:
                return _one_line(str(cause))
            return (
                f"parameter {match['name']} = {match['value']!r} has type {match['got']}, "
                f"expected {match['want']}"
            )
        if isinstance(cause, ParameterException):
            return _one_line(str(cause))
        if isinstance(cause, _rclpy.UnknownROSArgsError):
            text = str(cause)
            try:  # rclpy passes the list's repr
                words = [str(w) for w in ast.literal_eval(text)]
            except (ValueError, SyntaxError, TypeError):
                words = [text]
            return "unknown ROS argument(s): " + " ".join(words)
        if isinstance(cause, _rclpy.RCLError):
            message = _rcl_message(str(cause))
            if message is not None:
                return message
        if extra and isinstance(cause, extra):
            return _one_line(str(cause))
    return None


def _program(argv: Sequence[str] | None) -> str:
    first = (argv if argv is not None else sys.argv)[:1]
    return Path(first[0]).name if first and first[0] else "node"


@contextmanager
def startup_errors(
    program: str | None = None, extra: tuple[type[BaseException], ...] = ()
) -> Iterator[None]:
    """Map start-up errors raised in the block to one stderr line and ``SystemExit(2)``.

    ``program`` (default: the script name, ``sys.argv[0]``) starts the line; ``extra`` adds
    exception types whose ``str()`` is the message (e.g. ``RecordingError``). Exceptions that
    :func:`startup_error_message` does not recognise propagate unchanged (with a traceback).
    ``finally`` blocks around the ``with`` still run (the exit is a ``SystemExit``)::

        with startup_errors("vehicle_sim"):
            init_rclpy(argv)
            node = VehicleSimNode()
    """
    try:
        yield
    except Exception as err:  # noqa: BLE001 - filtered by startup_error_message
        message = startup_error_message(err, extra)
        if message is None:
            raise
        print(f"{program or _program(None)}: error: {message}", file=sys.stderr, flush=True)
        raise SystemExit(EXIT_BAD_INPUT) from None


def init_rclpy(args: Sequence[str] | None = None, **kwargs: Any) -> None:
    """``rclpy.init(args=args, **kwargs)`` with what rcl writes to stderr while it runs held
    back: rcl logs ``Failed to parse global arguments`` itself before it raises, which would
    make a second line next to :func:`startup_errors`' message. The held text is written out
    unless the init failed with an error :func:`startup_error_message` describes."""
    sys.stderr.flush()
    try:
        saved = os.dup(2)
    except OSError:  # no stderr to protect
        rclpy.init(args=list(args) if args is not None else None, **kwargs)
        return
    with tempfile.TemporaryFile() as held:
        os.dup2(held.fileno(), 2)
        failure: BaseException | None = None
        try:
            rclpy.init(args=list(args) if args is not None else None, **kwargs)
        except BaseException as err:
            failure = err
            raise
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
            if failure is None or startup_error_message(failure) is None:
                held.seek(0)
                text = held.read()
                if text:
                    os.write(2, text)


def _recording_transitions(node: Node) -> list[BaseException]:
    """Wrap a lifecycle node's transition callbacks so that the exception a callback raises is
    recorded (rclpy's lifecycle machinery turns it into ERROR and drops it)."""
    raised: list[BaseException] = []
    callbacks = getattr(node, "_callbacks", None)
    if not isinstance(callbacks, dict):
        return raised

    def recording(callback: Callable[[Any], Any]) -> Callable[[Any], Any]:
        def run(state: Any) -> Any:
            try:
                return callback(state)
            except Exception as err:
                raised.append(err)
                raise

        return run

    for state_id, callback in list(callbacks.items()):
        callbacks[state_id] = recording(callback)
    return raised


def _transition(node: Node, name: str, raised: list[BaseException]) -> None:
    from rclpy.lifecycle import TransitionCallbackReturn

    before = len(raised)
    result = getattr(node, f"trigger_{name}")()
    if result != TransitionCallbackReturn.SUCCESS:
        cause = raised[before] if len(raised) > before else None
        raise StartupFailure(f"{node.get_name()}: {name} failed") from cause


def run_node_main(
    make_node: Callable[[], Node],
    argv: Sequence[str] | None = None,
    *,
    executor: Callable[[], Executor] = SingleThreadedExecutor,
    transitions: Sequence[str] = (),
    program: str | None = None,
    run: Callable[[Node, Executor], None] | None = None,
    extra_errors: tuple[type[BaseException], ...] = (),
) -> int:
    """The main of a node console script.

    ``rclpy.init`` from ``argv`` (default ``sys.argv``); ``node = make_node()``; the lifecycle
    ``transitions`` in turn (e.g. ``("configure", "activate")`` for a lifecycle node that does not
    start itself); ``run(node, executor)`` (default: :func:`spin_until_stopped`) until SIGINT,
    SIGTERM or an external shutdown; then the node is destroyed and rclpy shut down, all in the
    main thread (rclpy's signal handlers are not installed).

    Returns
    -------
    int
        0, or :data:`EXIT_BAD_INPUT` (2) after a start-up error from the init, the constructor or
        a transition, reported as one line ``<program>: error: <message>`` on stderr (see
        :func:`startup_error_message`; ``extra_errors`` adds exception types). A transition that
        fails without an exception raises :class:`StartupFailure` (a traceback: the node should
        have logged why).
    """
    args = list(argv) if argv is not None else list(sys.argv)
    name = program or _program(args)
    node: Node | None = None
    runner: Executor | None = None
    # SIGINT and SIGTERM stop the node from the main thread: KeyboardInterrupt there, and the
    # teardown below. rclpy's own handlers would shut the context down from a thread of their
    # own while the main thread stops, two threads tearing the same DDS entities down.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    try:
        with startup_errors(name, extra_errors):
            init_rclpy(args, signal_handler_options=SignalHandlerOptions.NO)
            node = make_node()
            raised = _recording_transitions(node) if transitions else []
            for transition in transitions:
                _transition(node, transition, raised)
        runner = executor()
        runner.add_node(node)
        if run is not None:
            run(node, runner)
        else:
            spin_until_stopped(runner)
    except SystemExit as stop:
        if stop.code == EXIT_BAD_INPUT:
            return EXIT_BAD_INPUT
        raise
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except _rclpy.RCLError:
        # a context shut down elsewhere while the executor builds its next wait set surfaces
        # as "context is not valid" instead of ExternalShutdownException: still a stop
        if rclpy.ok():
            raise
    finally:
        # shutting down already: a SIGINT or SIGTERM from now on (a second Ctrl-C, or a
        # supervisor's stop racing the node's own exit) must not interrupt the teardown; this is
        # a console main, so the process only exits after it, and both stay ignored
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        shut_down(node, runner)
    return 0


def spin_until_stopped(executor: Executor) -> None:
    """``executor.spin()``, waking at least every :data:`SIGNAL_POLL_S`: a Python signal handler
    runs only when the main thread is back from a wait."""
    while rclpy.ok():
        executor.spin_once(timeout_sec=SIGNAL_POLL_S)


def shut_down(
    node: Node | None, executor: Executor | None = None, timeout_s: float = TEARDOWN_TIMEOUT_S
) -> None:
    """The end of a node console script, bounded in time: ``node.destroy_node()`` (what a
    node's own does first, such as the recorder finalising its file, included), the executor's
    and rclpy's shutdown, and the release of the process's DDS participant (the node's context),
    which would otherwise happen at interpreter exit.

    DDS entity and participant deletion can deadlock (Fast DDS has known ones; a
    ``dock_controller`` once hung on SIGINT in CI until it was killed, without a word). If the
    teardown takes longer than ``timeout_s``, :mod:`faulthandler` writes every thread's stack to
    stderr and the process exits with status 1: a supervisor's stop always ends the process, and
    says where it was stuck.
    """
    context = node.context if node is not None else None
    armed = _arm_exit_after(timeout_s)
    try:
        if node is not None:
            node.destroy_node()
        if executor is not None:
            executor.shutdown()
        rclpy.try_shutdown()
        if context is not None:
            context.destroy()
    finally:
        if armed:
            faulthandler.cancel_dump_traceback_later()


def _arm_exit_after(timeout_s: float) -> bool:
    """Have faulthandler dump the stacks and exit with status 1 after ``timeout_s`` (False when
    there is no usable stderr to write them to: then nothing is armed)."""
    try:
        faulthandler.dump_traceback_later(timeout_s, exit=True)
    except (RuntimeError, ValueError, OSError, AttributeError):  # stderr None, closed, no fileno
        return False
    return True


def spin_node(
    make_node: Callable[[], Node],
    argv: Sequence[str] | None = None,
    executor: Callable[[], Executor] = SingleThreadedExecutor,
) -> int:
    """Run the node ``make_node()`` builds on ``executor()`` (see :func:`run_node_main`);
    returns 0, or 2 after a one-line start-up error."""
    return run_node_main(make_node, argv, executor=executor)
