"""ROS parameters mirrored from the frozen settings dataclasses (docs/conventions.md §4).

A node's parameters are the fields of one or more settings dataclasses. Their defaults are the
values loaded from ``config/nodes/<node>.yaml`` (section ``<node>: ros__parameters:``) through the
project's validator; each is declared with a ``ParameterDescriptor`` whose description is the
YAML line's comment plus the allowed range, and whose range comes from the field's
``min``/``max``/``gt``/``lt`` metadata (ROS ranges are inclusive: exclusive bounds are checked by
the validator; a field's ``description`` metadata serves keys the file does not hold).

Overrides (``-p``, ``--params-file``, ``parameter_overrides``) are validated *before* they are
declared, field by field, with :func:`auv_dock_guidance.core.config.check_value`, so a bad one
raises :class:`ParameterError` (a ``ConfigError``): one line naming the parameter, its value and
the allowed range, e.g. ``parameter rate_hz = -5.0 is out of range (0, 1000] Hz
(config/nodes/dock_controller.yaml)``, instead of rclpy's exception. An integer override of a
float parameter (``-p rate_hz:=20``, which rclpy refuses for a DOUBLE parameter) is replaced by
the equal float before the declaration, so the parameter is declared, and reads back, as a DOUBLE.
"""

from __future__ import annotations

import dataclasses
import re
import sys
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter

from ..core.config import (
    ConfigError,
    DataclassInstance,
    apply_overrides,
    check_value,
    describe_range,
    display_path,
    from_mapping,
    load_node_settings,
)

__all__ = [
    "ParameterError",
    "declare_settings",
    "given_parameters",
    "load_node_settings",
    "scenario_name",
    "with_scenario_overrides",
    "yaml_comments",
]

_KEY = re.compile(r"^(\s*)([A-Za-z_][\w]*):\s*([^#]*?)\s*(?:#\s?(.*))?$")
_COMMENT = re.compile(r"^(\s*)#\s?(.*)$")


def yaml_comments(path: Path, section: str) -> dict[str, str]:
    """Trailing comments of the keys under ``section`` (dotted, e.g. ``node.ros__parameters``)
    of a YAML file, with indented comment lines right below a key appended to it."""
    result: dict[str, str] = {}
    stack: list[tuple[int, str]] = []
    last: tuple[int, str] | None = None
    prefix = section + "."
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        key = _KEY.match(line)
        if key:
            indent = len(key.group(1))
            while stack and stack[-1][0] >= indent:
                stack.pop()
            stack.append((indent, key.group(2)))
            dotted = ".".join(name for _, name in stack)
            last = (indent, dotted)
            if key.group(4) and dotted.startswith(prefix):
                result[dotted[len(prefix) :]] = key.group(4).strip()
            continue
        comment = _COMMENT.match(line)
        if comment and last is not None and len(comment.group(1)) > last[0]:
            name = last[1][len(prefix) :] if last[1].startswith(prefix) else None
            if name is not None and name in result:
                result[name] += " " + comment.group(2).strip()
            continue
        last = None
    return result


class ParameterError(ConfigError):
    """A ROS parameter whose value does not fit its settings field.

    ``str()`` is one line: ``parameter <name> = <value> is out of range <range> (<file>)``, or
    ``... is not <expected> [in <range>] (<file>)`` for a value of the wrong type; ``<file>`` is
    the node's parameter file (which documents the parameter). ``source`` and ``key`` are those of
    the validator's error (the file and the dotted key in it); ``parameter`` is the ROS name.
    """

    def __init__(self, parameter: str, error: ConfigError, source: Path) -> None:
        super().__init__(
            source,
            error.key,
            error.detail,
            value=error.value,
            has_value=True,
            expected=error.expected,
            allowed=error.allowed,
            out_of_range=error.out_of_range,
        )
        self.parameter = parameter
        value = _show(error.value)
        if error.out_of_range:
            text = f"is out of range {error.allowed}"
        elif error.expected:
            text = f"is not {error.expected}" + (f" in {error.allowed}" if error.allowed else "")
        else:
            text = f"is invalid: {error.detail}"
        self.args = (f"parameter {parameter} = {value} {text} ({display_path(Path(source))})",)


def _show(value: object) -> str:
    """A parameter value as typed on the command line would show it: strings quoted."""
    return repr(value) if isinstance(value, str) else str(value)


def _descriptor(f: dataclasses.Field, hint: Any, description: str) -> ParameterDescriptor:
    meta = f.metadata
    lo = meta.get("min", meta.get("gt"))
    hi = meta.get("max", meta.get("lt"))
    allowed = describe_range(meta)
    desc = ParameterDescriptor(
        description=description + (f" (range {allowed})" if allowed else ""), read_only=True
    )
    if typing.get_origin(hint) is Literal:
        desc.description += " (one of: " + ", ".join(map(str, typing.get_args(hint))) + ")"
        desc.additional_constraints = "one of " + ", ".join(map(str, typing.get_args(hint)))
    elif hint is float and (lo is not None or hi is not None):
        desc.floating_point_range = [
            FloatingPointRange(
                from_value=float(lo) if lo is not None else -sys.float_info.max,
                to_value=float(hi) if hi is not None else sys.float_info.max,
                step=0.0,
            )
        ]
    elif hint is int and (lo is not None or hi is not None):
        desc.integer_range = [
            IntegerRange(
                from_value=int(lo) if lo is not None else -(2**63),
                to_value=int(hi) if hi is not None else 2**63 - 1,
                step=0,
            )
        ]
    return desc


def _overrides(node: Node) -> dict[str, Parameter]:
    """The node's parameter overrides (command line, parameter files, ``parameter_overrides``),
    merged by rclpy into ``Node._parameter_overrides`` in the constructor; rclpy has no public
    accessor, and this is the map ``declare_parameter`` takes an override from."""
    overrides = getattr(node, "_parameter_overrides", None)
    return overrides if isinstance(overrides, dict) else {}


def with_scenario_overrides[T](node: Node, defaults: T, overrides: Mapping[str, Any]) -> T:
    """``defaults`` with a scenario's parameter values (``online.estimator`` / ``.planner``,
    docs/design.md §13) for the fields the node was not given a value of on its command line or
    in a parameter file: file < scenario < ROS parameter."""
    given = _overrides(node)
    return apply_overrides(defaults, {k: v for k, v in overrides.items() if k not in given})


def given_parameters(node: Node) -> set[str]:
    """Names of the parameters the node was given a value of (command line, parameter files,
    ``parameter_overrides``)."""
    return set(_overrides(node))


def scenario_name(node: Node, default: str) -> str:
    """The ``scenario`` parameter the node will declare: its override, else ``default``."""
    given = _overrides(node).get("scenario")
    return str(given.value) if given is not None else default


def _is_float(hint: Any) -> bool:
    """``float`` or ``float | None``."""
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    return hint is float or (typing.get_origin(hint) is not None and args == [float])


_RCLPY_VALUE = re.compile(
    r"Invalid parameter value \((?P<value>.*)\) for parameter\. "
    r"Reason: (?P<reason>.*): (?P<name>[^:]+)$"
)


def declare_settings[T: DataclassInstance](
    node: Node, defaults: T, source: Path, section: str | None = None, prefix: str = ""
) -> T:
    """Declare every field of the settings ``defaults`` on ``node`` (nested dataclasses as
    ``field.sub``), then read the parameters back and validate them into a new instance.

    Each override is checked against its field before it is declared (see the module doc); an
    integer override of a float field is declared as the equal float.

    Parameters
    ----------
    node : the node.
    defaults : a settings instance (normally loaded from ``source``).
    source : the node's YAML file (descriptions; named in errors).
    section : the YAML section; default ``<node name>.ros__parameters``.

    Raises
    ------
    ParameterError
        An override does not fit its field (one line: parameter, value, allowed range, file).
    """
    section = section if section is not None else f"{node.get_name()}.ros__parameters"
    comments = yaml_comments(source, section) if Path(source).is_file() else {}
    cls = type(defaults)
    hints = typing.get_type_hints(cls)
    overrides = _overrides(node)
    values: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        value = getattr(defaults, f.name)
        name = prefix + f.name
        # nested settings: an instance (is_dataclass is true of the class as well)
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            values[f.name] = dataclasses.asdict(
                declare_settings(node, value, source, section, prefix=name + ".")
            )
            continue
        if name in overrides:
            given = overrides[name].value
            try:
                checked = check_value(cls, f.name, given, Path(source), f"{section}.{name}")
            except ConfigError as err:
                raise ParameterError(name, err, Path(source)) from None
            if _is_float(hints[f.name]) and isinstance(given, int):
                overrides[name] = Parameter(name, Parameter.Type.DOUBLE, checked)
        text = (
            comments.get(name, "")
            or f.metadata.get("description", "")
            or f"see {Path(source).name}"
        )
        try:
            node.declare_parameter(name, value, _descriptor(f, hints[f.name], text))
        except ParameterException as err:  # a refusal the check above did not foresee
            given = overrides[name].value if name in overrides else value
            raise ParameterError(
                name, _rclpy_error(err, f"{section}.{name}", given), Path(source)
            ) from err
        values[f.name] = node.get_parameter(name).value
    key = section + ("." + prefix.rstrip(".") if prefix else "")
    try:
        return from_mapping(cls, values, Path(source), key)
    except ConfigError as err:
        parameter = err.key[len(section) + 1 :] if err.key.startswith(section + ".") else err.key
        raise ParameterError(parameter, err, Path(source)) from None


def _rclpy_error(err: ParameterException, key: str, value: object) -> ConfigError:
    """The refusal of rclpy as a validator error (its reason as the detail)."""
    match = _RCLPY_VALUE.match(str(err))
    detail = match["reason"] if match else str(err)
    return ConfigError(None, key, detail, value=value, has_value=True)
