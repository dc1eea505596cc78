"""Validated configuration: vehicle, docking station and scenario files.

Every YAML file of the project goes through one generic validator, :func:`from_mapping`, which turns a
mapping into a frozen dataclass after checking required and unknown keys, types, finiteness and ranges.
The specific loaders (:func:`load_vehicle`, :func:`load_station`, :func:`load_scenario`) describe their
YAML schemas as private dataclasses and convert the validated values to the public parameter types
(SI units, radians; degrees only appear in YAML keys ending in ``_deg`` / ``_deg_s``).

Every problem raises :class:`ConfigError`, whose message is one line naming the file and the dotted key,
e.g. ``config/scenarios/s1.yaml: start.heading_deg: expected a finite number, got nan``.

Every physical quantity has a documented sane range (:class:`Quantity`: ``POSITION_M``, ``THRUST_N``,
...; field metadata ``min``/``max``/``gt``/``lt`` plus ``unit``), so a typo such as ``1.0e+308`` N is
a ConfigError naming the allowed range, not an overflow deep inside a solver. YAML is read with
YAML 1.2 number rules (:class:`ConfigLoader`): ``1e5``, ``1.0e5`` and ``.5`` are numbers, not strings.

The parameter sets implement docs/design.md §2, §3, §5 and §6: the reduced 4-DoF model (3-18)-(3-21),
the funnel docking station and its docking-enabling conditions (3-52), and the docking problem's
boundary data (3-22)-(3-25), constraints (3-42)/(3-43) and costs (3-35)/(3-36).
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import sys
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, TypeVar

import numpy as np
import yaml
from numpy.typing import NDArray

__all__ = [
    "ConfigError",
    "ConfigLoader",
    "DockPose",
    "Limits",
    "NoFlyZone",
    "Objective",
    "Quantity",
    "Scenario",
    "SimVehicleParams",
    "StartState",
    "StationParams",
    "UnknownNameError",
    "VehicleParams",
    "check_value",
    "default_config_dir",
    "describe_range",
    "display_path",
    "from_mapping",
    "load_scenario",
    "load_settings",
    "load_sim_vehicle",
    "load_station",
    "load_vehicle",
    "read_yaml",
    "scenario_names",
    "yaml_load",
]

T = TypeVar("T")

#: Environment variable that overrides the configuration directory.
CONFIG_DIR_ENV = "AUV_DOCK_CONFIG_DIR"


# --------------------------------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------------------------------


class ConfigError(ValueError):
    """Bad configuration.

    ``str()`` is one line: ``'<file>: <dotted.key>: <what is wrong>'`` (the key part is left out for
    file-level problems such as a missing file or a YAML syntax error).

    Parameters
    ----------
    source : Path or None
        The file the bad value came from (None for in-memory data).
    key : str
        Dotted key path of the bad value, e.g. ``limits.yaw_rate_deg_s`` or ``no_fly_zones[2].radius_m``;
        empty for problems with the file as a whole.
    detail : str
        What is wrong.

    Attributes
    ----------
    source : Path or None
    key : str
    detail : str
    """

    source: Path | None
    key: str
    detail: str
    #: The offending value (``_NO_VALUE`` when the problem is not one value, e.g. a missing key).
    value: object
    #: What was expected instead (``"a finite number"``, ``"one of zero, station_keeping"``; "" if
    #: the problem is not the value's type).
    expected: str
    #: The allowed range of the key (``"(0, 1000] Hz"``; "" if it has none).
    allowed: str
    #: True when the value has the right type but lies outside ``allowed``.
    out_of_range: bool

    def __init__(self, source: Path | None, key: str, detail: str, *, value: object = None,
                 expected: str = "", allowed: str = "", out_of_range: bool = False,
                 has_value: bool = False) -> None:
        self.source = Path(source) if source is not None else None
        self.key = key
        self.detail = " ".join(str(detail).split())
        self.value = value if has_value else _NO_VALUE
        self.expected, self.allowed, self.out_of_range = expected, allowed, out_of_range
        parts = [display_path(self.source)] if self.source is not None else []
        if key:
            parts.append(key)
        parts.append(self.detail)
        super().__init__(": ".join(parts))


class UnknownNameError(ConfigError):
    """A name (``scenario: s9``) that matches no file of ``<config_dir>/<kind>/``.

    Attributes
    ----------
    kind : str
        Singular kind, e.g. ``"scenario"``.
    name : str
        The name asked for.
    directory : Path
        Where it was looked for.
    available : tuple of str
        The names that exist there.
    """

    def __init__(self, kind: str, name: str, directory: Path, available: list[str]) -> None:
        self.kind, self.name, self.directory = kind, name, directory
        self.available = tuple(available)
        super().__init__(
            directory / f"{name}.yaml", "", f"file not found: no {kind} named {name!r} in "
            f"{directory} (available: {', '.join(available) or 'none'})", value=name,
            has_value=True, expected=f"the name of a {kind}",
            allowed=", ".join(available) or "none")


class _NoValue:
    def __repr__(self) -> str:
        return "<no value>"


_NO_VALUE = _NoValue()


def display_path(path: Path | None) -> str:
    """A path as messages show it: relative to the working directory when below it."""
    if path is None:
        return "<no file>"
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except (ValueError, OSError):
        return str(path)


def _join(prefix: str, name: str) -> str:
    """Dotted key path: ``_join('start', 'heading_deg') == 'start.heading_deg'``."""
    prefix = prefix.rstrip(".")
    return f"{prefix}.{name}" if prefix else name


def _describe(value: object) -> str:
    """Short one-line description of a YAML value for error messages."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, int):
        return repr(value)
    if isinstance(value, str):
        text = value if len(value) <= 40 else value[:37] + "..."
        return f"the string {text!r}"
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, (list, tuple)):
        return "a list"
    return type(value).__name__


def _num(value: float) -> str:
    """Compact number for messages (``2.0``, ``0.8``, ``1.234``)."""
    return repr(round(float(value), 3))


def _bound(value: float) -> str:
    """A range bound for messages: ``0``, ``1000``, ``0.5``, ``1e+06``."""
    if float(value).is_integer() and abs(value) < 1e6:
        return str(int(value))
    return f"{value:g}"


# --------------------------------------------------------------------------------------------------
# Sane ranges of physical quantities
# --------------------------------------------------------------------------------------------------

Sign = Literal["any", "positive", "nonneg", "negative", "nonpos"]


@dataclass(frozen=True)
class Quantity:
    """A kind of physical quantity with the largest magnitude a configuration may give it.

    Calling it makes the field metadata of one number (``field(metadata=THRUST_N("positive"))``):
    the range ``[-limit, limit]`` narrowed by ``sign``, with ``unit`` for the messages; explicit
    ``min``/``max``/``gt``/``lt`` tighten it further, other keywords (``description``) are
    carried over. The limits are far beyond any vehicle the project can model and far below
    where the numerics overflow, so a slip of the exponent is caught where it is written.

    Attributes
    ----------
    unit : str
        SI unit as written in messages (``"m"``, ``"N m"``, ``"deg/s"``).
    limit : float
        Largest magnitude accepted.
    why : str
        The physical reason for ``limit`` (README, configuration section).
    sign : str
        Default sign restriction: ``any`` [-limit, limit], ``positive`` (0, limit], ``nonneg``
        [0, limit], ``negative`` [-limit, 0), ``nonpos`` [-limit, 0].
    floor : float or None
        Lower bound of ``any`` instead of -limit (gravity).
    """

    unit: str
    limit: float
    why: str
    sign: Sign = "any"
    floor: float | None = None

    def __call__(self, sign: Sign | None = None, *, unit: str | None = None,
                 **extra: Any) -> dict[str, Any]:
        sign = sign or self.sign
        lowest = -self.limit if self.floor is None else self.floor
        lo: dict[str, float] = {"positive": {"gt": 0.0}, "nonneg": {"min": 0.0}}.get(
            sign, {"min": lowest})
        hi: dict[str, float] = {"negative": {"lt": 0.0}, "nonpos": {"max": 0.0}}.get(
            sign, {"max": self.limit})
        meta: dict[str, Any] = {**lo, **hi, "unit": self.unit if unit is None else unit}
        for low_key, high_key in (("min", "gt"), ("max", "lt")):
            if low_key in extra or high_key in extra:   # an explicit bound replaces that side
                meta.pop(low_key, None)
                meta.pop(high_key, None)
        meta.update(extra)
        return meta


#: North and east positions: 100 km is ten times the longest acoustic (USBL/LBL) homing range,
#: and the flat local NED frame of (3-1) is still good to ~0.1 % there.
POSITION_M = Quantity("m", 1.0e5, "10x the longest acoustic homing range; flat NED frame")
#: Depths (z down, >= 0): the deepest ocean (Challenger Deep, 10,935 m).
DEPTH_M = Quantity("m", 11_000.0, "the deepest ocean (Challenger Deep 10,935 m)", "nonneg")
#: Distances, radii, margins and ranges: as positions.
DISTANCE_M = Quantity("m", 1.0e5, "as positions", "nonneg")
#: Places on the vehicle (thruster positions, nose, metacentric height): the largest uncrewed
#: vehicles are about 25 m long.
BODY_M = Quantity("m", 100.0, "4x the largest uncrewed vehicles (XLUUV ~25 m)")
#: Speeds and currents: ~20 kn, above any AUV (0.5-2.5 m/s) and the strongest tidal races (~5 m/s).
SPEED_M_S = Quantity("m/s", 10.0, "above any AUV (0.5-2.5 m/s) and tidal race (~5 m/s)")
#: Headings and angles: one turn either way.
ANGLE_DEG = Quantity("deg", 360.0, "one turn")
#: Turn rates: one turn per second (AUVs turn at 5-30 deg/s).
RATE_DEG_S = Quantity("deg/s", 360.0, "one turn per second (AUVs: 5-30 deg/s)")
#: Times and durations: 11.6 days, 100 km at 0.1 m/s.
DURATION_S = Quantity("s", 1.0e6, "11.6 days: 100 km at 0.1 m/s", "nonneg")
#: Rates of loops and publishers: above any thruster or sensor bandwidth.
FREQUENCY_HZ = Quantity("Hz", 1000.0, "above any thruster or sensor bandwidth", "positive")
#: Thrusts and forces: several times the propulsion of the largest AUVs (1-3 kN).
THRUST_N = Quantity("N", 1.0e4, "several times the largest AUVs' thrust (1-3 kN)")
#: Moments: 10 kN on a 10 m lever.
MOMENT_NM = Quantity("N m", 1.0e5, "10 kN on a 10 m lever")
#: Thrust rates: full thrust within a second.
THRUST_RATE_N_S = Quantity("N/s", 1.0e4, "full thrust within 1 s", "positive")
#: Moment rates: full moment within a second.
MOMENT_RATE_NM_S = Quantity("N m/s", 1.0e5, "full moment within 1 s", "positive")
#: Masses: 100 t, the largest uncrewed underwater vehicles (~50 t) with their added mass.
MASS_KG = Quantity("kg", 1.0e5, "the largest UUVs (~50 t) with added mass")
#: Moments of inertia: m L^2 / 12 of 100 t over 25 m is 5e6 kg m^2.
INERTIA_KG_M2 = Quantity("kg m^2", 1.0e7, "m L^2/12 of 100 t over 25 m is 5e6")
#: Hydrodynamic coefficients (added mass, damping, lift; unit per key): those of a 100 t,
#: 25 m vehicle stay below this.
HYDRODYNAMIC = Quantity("SI", 1.0e7, "a 100 t, 25 m vehicle's coefficients stay below this")
#: Gravity: Earth's surface gravity is 9.780 (equator) to 9.832 m/s^2 (poles).
GRAVITY_M_S2 = Quantity("m/s^2", 9.9, "Earth's surface gravity 9.780-9.832 m/s^2", floor=9.7)
#: Control gains (``*_1_s``, ``*_1_s2``, ``*_m_s2``, ``*_deg_s2``) and the like: within what a
#: 1 kHz loop can realise.
GAIN = Quantity("SI", 1.0e4, "what a 1 kHz loop can realise", "nonneg")
#: Noise coefficients c of sigma = c D^2 (5-35): c = 1 gives 1 m at 1 m range (the thesis: 4.1e-6).
NOISE_COEFFICIENT_1_M2 = Quantity("1/m^2", 1.0, "1 m sigma at 1 m range (thesis 4.1e-6)", "nonneg")
#: Random-walk intensities (process noise): 100 m per square-root second.
DIFFUSION_M2_S = Quantity("m^2/s", 1.0e4, "a random walk of 100 m per sqrt(s)", "nonneg")
#: Dimensionless weights (objective weights, penalty factors).
WEIGHT = Quantity("", 1.0e12, "dimensionless weights", "nonneg")

#: Every kind, for the documentation (README, configuration section).
QUANTITIES: dict[str, Quantity] = {
    name: value for name, value in globals().items() if isinstance(value, Quantity)}


def describe_range(meta: Mapping[str, Any]) -> str:
    """The range of a field's metadata as text: ``(0, 1000] Hz``, ``[-100000, 100000] m``,
    ``[0, inf)``; "" if it has no bounds."""
    if not any(k in meta for k in ("min", "max", "gt", "lt")):
        return ""
    low = (f"[{_bound(meta['min'])}" if "min" in meta
           else f"({_bound(meta['gt'])}" if "gt" in meta else "(-inf")
    high = (f"{_bound(meta['max'])}]" if "max" in meta
            else f"{_bound(meta['lt'])})" if "lt" in meta else "inf)")
    unit = meta.get("unit", "")
    return f"{low}, {high}" + (f" {unit}" if unit and unit != "SI" else "")


# --------------------------------------------------------------------------------------------------
# Generic validator
# --------------------------------------------------------------------------------------------------


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _check_range(value: float, meta: Mapping[str, Any], source: Path | None, key: str) -> None:
    bounds = (
        ("min", lambda v, b: v >= b, ">="),
        ("max", lambda v, b: v <= b, "<="),
        ("gt", lambda v, b: v > b, ">"),
        ("lt", lambda v, b: v < b, "<"),
    )
    for name, ok, symbol in bounds:
        if name in meta and not ok(value, meta[name]):
            allowed = describe_range(meta)
            raise ConfigError(source, key, f"must be {symbol} {_bound(meta[name])}, got "
                              f"{_describe(value)} (allowed: {allowed})", value=value,
                              has_value=True, allowed=allowed, out_of_range=True)


def _bad_type(value: object, expected: str, meta: Mapping[str, Any], source: Path | None,
              key: str) -> ConfigError:
    return ConfigError(source, key, f"expected {expected}, got {_describe(value)}", value=value,
                       has_value=True, expected=expected, allowed=describe_range(meta))


def _convert(
    value: object, hint: Any, meta: Mapping[str, Any], source: Path | None, key: str
) -> object:
    """Check one value against a type hint and the field metadata; return the converted value."""
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        if len(args) != 1 or len(typing.get_args(hint)) != 2:
            raise TypeError(f"{key}: only 'X | None' unions are supported, got {hint!r}")
        none_word = meta.get("none_word")
        if value is None or (none_word is not None and value == none_word):
            return None
        try:
            return _convert(value, args[0], meta, source, key)
        except ConfigError as err:
            if err.key != key:  # a key inside a nested mapping: its own message is the point
                raise
            alternative = f"the word {none_word}" if none_word is not None else "null"
            raise ConfigError(source, key, f"{err.detail} (or {alternative})", value=value,
                              has_value=True, expected=err.expected, allowed=err.allowed,
                              out_of_range=err.out_of_range) from None
    if origin is Literal:
        choices = typing.get_args(hint)
        if not any(type(value) is type(c) and value == c for c in choices):
            allowed = ", ".join(str(c) for c in choices)
            raise ConfigError(source, key, f"expected one of {allowed}; got {_describe(value)}",
                              value=value, has_value=True, expected=f"one of {allowed}")
        return value
    if hint is Any:
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise _bad_type(value, "true or false", meta, source, key)
        return value
    if hint is int:
        if not isinstance(value, int) or isinstance(value, bool):
            raise _bad_type(value, "an integer", meta, source, key)
        _check_range(value, meta, source, key)
        return value
    if hint is float:
        if not _is_number(value) or not math.isfinite(value):  # type: ignore[arg-type]
            raise _bad_type(value, "a finite number", meta, source, key)
        result = float(value)  # type: ignore[arg-type]
        _check_range(result, meta, source, key)
        return result
    if hint is str:
        if not isinstance(value, str):
            raise _bad_type(value, "a string", meta, source, key)
        return value
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        return from_mapping(hint, value, source, key)  # type: ignore[arg-type]
    raise TypeError(f"{key}: unsupported field type {hint!r}")


def from_mapping(cls: type[T], data: Mapping[str, Any], source: Path | None, prefix: str) -> T:
    """Validate a mapping and build the frozen dataclass ``cls`` from it.

    Supported field annotations: ``float``, ``int``, ``str``, ``bool``, ``Literal[...]``, ``X | None``,
    ``Any`` (accepted as is; the caller validates it) and nested dataclasses (validated recursively,
    keys ``prefix.field.sub``). Field ``metadata`` may carry ``min``/``max`` (inclusive) and ``gt``/``lt``
    (exclusive) bounds for numbers, and for ``X | None`` fields a ``none_word`` (e.g. ``"free"``) that
    means None besides YAML ``null``. Fields with ``init=False`` are not read.

    Checks: the value is a mapping; every field without a default is present; no unknown keys (the
    message names them and lists the allowed keys); types (a bool is not a number, an int is accepted
    for a float, numeric strings are rejected); floats are finite (no ``.nan``/``.inf``); ranges;
    Literal membership.

    Parameters
    ----------
    cls : type
        A dataclass type (normally frozen).
    data : Mapping
        The values, e.g. one section of a YAML file.
    source : Path or None
        File the data came from, used in error messages.
    prefix : str
        Dotted key path of ``data`` inside the file ("" for the top level).

    Returns
    -------
    T
        An instance of ``cls``.

    Raises
    ------
    ConfigError
        If the data does not match ``cls``.
    TypeError
        If ``cls`` is not a dataclass or uses an unsupported annotation (a programming error).
    """
    if not (isinstance(cls, type) and dataclasses.is_dataclass(cls)):
        raise TypeError(f"from_mapping needs a dataclass type, got {cls!r}")
    if not isinstance(data, Mapping):
        where = prefix.rstrip(".")
        raise ConfigError(source, where, f"expected a mapping, got {_describe(data)}")
    hints = typing.get_type_hints(cls)
    fields = [f for f in dataclasses.fields(cls) if f.init]
    allowed = [f.name for f in fields]
    unknown = [k for k in data if not isinstance(k, str) or k not in allowed]
    if unknown:
        names = ", ".join(repr(str(k)) for k in unknown)
        plural = "keys" if len(unknown) > 1 else "key"
        raise ConfigError(
            source,
            _join(prefix, str(unknown[0])),
            f"unknown {plural} {names}; allowed keys: {', '.join(allowed)}",
        )
    values: dict[str, object] = {}
    for f in fields:
        key = _join(prefix, f.name)
        if f.name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ConfigError(source, key, "required key is missing")
            continue
        values[f.name] = _convert(data[f.name], hints[f.name], f.metadata, source, key)
    return cls(**values)


def check_value(cls: type, name: str, value: object, source: Path | None = None,
                key: str | None = None) -> object:
    """Validate one value for the field ``name`` of the dataclass ``cls`` (its type hint and
    metadata, as :func:`from_mapping` would) and return it converted (an int for a float field
    becomes a float). ``key`` (default ``name``) is the key the error names: a dotted YAML key, a
    ROS parameter or a command-line option such as ``--nodes``.

    Raises
    ------
    ConfigError
        The value does not fit the field.
    """
    fields = {f.name: f for f in dataclasses.fields(cls)}
    if name not in fields:
        raise TypeError(f"{cls.__name__} has no field {name!r}")
    hint = typing.get_type_hints(cls)[name]
    return _convert(value, hint, fields[name].metadata, source, key if key is not None else name)


# --------------------------------------------------------------------------------------------------
# Files
# --------------------------------------------------------------------------------------------------


_FLOAT_TAG = "tag:yaml.org,2002:float"
#: Floats of the YAML 1.2 core schema: a dot or an exponent (with or without its sign), digits on
#: at least one side of the dot; PyYAML's YAML 1.1 rule wants a dot and a signed exponent, so it
#: reads 1e5 and 1.0e5 as strings. Underscores between digits are kept, as PyYAML allows them.
_YAML12_FLOAT = re.compile(r"""^(?:
     [-+]?[0-9][0-9_]*\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+
    |[-+]?\.[0-9][0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""", re.X)


class ConfigLoader(yaml.SafeLoader):
    """The project's YAML loader: PyYAML's safe loader with YAML 1.2 floats (``1e5``, ``1.0e5``,
    ``.5``, ``-2.5E-3`` are numbers) that rejects duplicate keys in a mapping (PyYAML silently
    keeps the last one). Every configuration file is read through it (:func:`read_yaml`)."""

    yaml_implicit_resolvers = {
        first: [(tag, regexp) for tag, regexp in resolvers if tag != _FLOAT_TAG]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=deep)  # type: ignore[no-untyped-call]
            try:
                duplicate = key in seen
                seen.add(key)
            except TypeError:
                continue
            if duplicate:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r}", key_node.start_mark
                )
        return super().construct_mapping(node, deep=deep)


ConfigLoader.add_implicit_resolver(_FLOAT_TAG, _YAML12_FLOAT, list("-+0123456789."))


def yaml_load(text: str) -> Any:
    """Parse YAML text with :class:`ConfigLoader` (raises ``yaml.YAMLError``)."""
    return yaml.load(text, Loader=ConfigLoader)  # noqa: S506 (a SafeLoader subclass)


def read_yaml(path: Path) -> dict[str, Any]:
    """Read a YAML file whose top level is a mapping with :class:`ConfigLoader`.

    Raises
    ------
    ConfigError
        Missing or unreadable file, YAML syntax error, duplicate key, or a top level that is not
        a mapping (the message names the file, and the line of a syntax error).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(path, "", "file not found") from None
    except (OSError, UnicodeDecodeError) as err:
        raise ConfigError(path, "", f"cannot read file ({err})") from None
    try:
        data = yaml_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        problem = getattr(err, "problem", None) or str(err)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise ConfigError(path, "", f"YAML syntax error{where}: {problem}") from None
    if data is None:
        raise ConfigError(path, "", "the file is empty; expected a mapping at the top level")
    if not isinstance(data, dict):
        raise ConfigError(path, "", f"expected a mapping at the top level, got {_describe(data)}")
    return data


def default_config_dir() -> Path:
    """Directory holding ``vehicles/``, ``stations/`` and ``scenarios/``.

    Returns
    -------
    Path
        ``$AUV_DOCK_CONFIG_DIR`` if set; else the repository's ``config/`` (found relative to this
        file); else ``share/auv_dock_guidance/config`` of the install prefix holding this package
        (colcon), or of ``sys.prefix``.

    Raises
    ------
    ConfigError
        If ``$AUV_DOCK_CONFIG_DIR`` names no directory, or no candidate exists.
    """
    env = os.environ.get(CONFIG_DIR_ENV)
    if env:
        path = Path(env)
        if not path.is_dir():
            raise ConfigError(path, "", f"${CONFIG_DIR_ENV} does not name a directory")
        return path
    package = Path(__file__).resolve().parents[2]     # .../auv_dock_guidance (core/config/*.py)
    candidates = [
        package.parents[1] / "config",
        # an install prefix (colcon: install/auv_dock_guidance/lib/python3.x/site-packages/...)
        package.parents[3] / "share" / "auv_dock_guidance" / "config",
        Path(sys.prefix) / "share" / "auv_dock_guidance" / "config",
    ]
    for path in candidates:
        if (path / "vehicles").is_dir() or (path / "scenarios").is_dir():
            return path
    raise ConfigError(
        None, "", f"no configuration directory found (set ${CONFIG_DIR_ENV}; looked in "
        + ", ".join(str(p) for p in candidates) + ")"
    )


def scenario_names(config_dir: Path | None = None) -> list[str]:
    """Sorted names (file stems) of ``<config_dir>/scenarios/*.yaml``.

    Parameters
    ----------
    config_dir : Path, optional
        Configuration directory; :func:`default_config_dir` if None.

    Returns
    -------
    list of str
        E.g. ``['s1', 's2', 's3', 's4']``; empty if there is no ``scenarios/`` directory.
    """
    directory = (config_dir if config_dir is not None else default_config_dir()) / "scenarios"
    return sorted(p.stem for p in directory.glob("*.yaml") if p.is_file())


def _is_path_like(name_or_path: str | Path) -> bool:
    if isinstance(name_or_path, Path):
        return True
    return "/" in name_or_path or os.sep in name_or_path or Path(name_or_path).suffix != ""


def _resolve(
    name_or_path: str | Path,
    kind: str,
    config_dir: Path | None,
    relative_to: Path | None = None,
) -> Path:
    """File for a name (``<config_dir>/<kind>/<name>.yaml``, case-insensitive) or a path.

    Relative paths are taken relative to ``relative_to`` (the referring file's directory) if given,
    else to the working directory. A name that matches no file raises ConfigError(source=expected path).
    """
    if _is_path_like(name_or_path):
        path = Path(name_or_path).expanduser()
        if not path.is_absolute() and relative_to is not None:
            path = relative_to / path
        return path
    name = str(name_or_path)
    directory = (config_dir if config_dir is not None else default_config_dir()) / kind
    exact = directory / f"{name}.yaml"
    if exact.is_file():
        return exact
    if directory.is_dir():
        for candidate in sorted(directory.glob("*.yaml")):
            if candidate.stem.lower() == name.lower():
                return candidate
    available = sorted(p.stem for p in directory.glob("*.yaml")) if directory.is_dir() else []
    raise UnknownNameError(kind[:-1], name, directory, available)


def load_settings(cls: type[T], path: Path, section: str) -> T:
    """Load one section of a YAML file into the frozen dataclass ``cls``.

    Parameters
    ----------
    cls : type
        Dataclass describing the section (see :func:`from_mapping` for the supported fields).
    path : Path
        The YAML file. Other top-level sections are ignored.
    section : str
        Top-level key of the section. A dotted path (``"planner.ros__parameters"``) walks nested
        mappings, so ROS parameter files can be read with the same validator.

    Returns
    -------
    T
        The validated settings.

    Raises
    ------
    ConfigError
        Missing or unreadable file, YAML syntax error, missing section or invalid values.
    """
    path = Path(path)
    node: Any = read_yaml(path)
    walked: list[str] = []
    for part in section.split("."):
        parent = ".".join(walked)
        walked.append(part)
        if not isinstance(node, Mapping):
            raise ConfigError(path, parent, f"expected a mapping, got {_describe(node)}")
        if part not in node:
            raise ConfigError(path, ".".join(walked), "required section is missing")
        node = node[part]
    return from_mapping(cls, node, path, section)


# --------------------------------------------------------------------------------------------------
# Public parameter types
# --------------------------------------------------------------------------------------------------


def _wrap_angle(angle: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    wrapped = math.remainder(angle, 2.0 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


@dataclass(frozen=True)
class VehicleParams:
    """Reduced 4-DoF planning model (3-18)-(3-21), docs/design.md §3.

    Inertias are effective (rigid body plus added mass); drag coefficients are negative.

    Attributes
    ----------
    name : str
    mass_surge_kg : float
        m_u = m - X_udot (kg).
    mass_heave_kg : float
        m_w = m - Z_wdot (kg).
    inertia_yaw_kg_m2 : float
        I_r = I_z - N_rdot (kg m^2).
    x_u, x_uu : float
        Surge drag X_u (kg/s) and X_u|u| (kg/m).
    z_w, z_ww : float
        Heave drag Z_w (kg/s) and Z_w|w| (kg/m).
    n_r, n_rr : float
        Yaw drag N_r (kg m^2/s) and N_r|r| (kg m^2).
    source : Path or None
        File the parameters were loaded from.
    """

    name: str
    mass_surge_kg: float
    mass_heave_kg: float
    inertia_yaw_kg_m2: float
    x_u: float
    x_uu: float
    z_w: float
    z_ww: float
    n_r: float
    n_rr: float
    source: Path | None = None


@dataclass(frozen=True)
class StationParams:
    """Funnel docking station (docs/design.md §5, thesis Fig. 3.2) and its tolerances (3-52).

    Attributes
    ----------
    name : str
    mouth_radius_m : float
        R_d (m).
    throat_radius_m : float
        r_d (m), smaller than R_d.
    sector_length_m : float
        h_d (m).
    entrance_angle_rad : float
        alpha_d (rad), in (0, 2 pi].
    heading_tolerance_fraction : float
        Fraction of alpha_d allowed as heading error (0.15 in (3-52)).
    surge_tolerance_m_s, heave_tolerance_m_s : float
        eps_u, eps_w (m/s).
    yaw_rate_tolerance_rad_s : float
        eps_r (rad/s).
    source : Path or None
        File the parameters were loaded from.
    """

    name: str
    mouth_radius_m: float
    throat_radius_m: float
    sector_length_m: float
    entrance_angle_rad: float
    heading_tolerance_fraction: float
    surge_tolerance_m_s: float
    heave_tolerance_m_s: float
    yaw_rate_tolerance_rad_s: float
    source: Path | None = None

    @property
    def position_tolerance_m(self) -> float:
        """Arrival position tolerance h_d (m), (3-52)."""
        return self.sector_length_m

    @property
    def heading_tolerance_rad(self) -> float:
        """Arrival heading tolerance 0.15 alpha_d (rad), (3-52)."""
        return self.heading_tolerance_fraction * self.entrance_angle_rad


@dataclass(frozen=True)
class NoFlyZone:
    """Spherical no-fly zone (3-43): centre in {n} (NED, m) and radius (m)."""

    north_m: float = field(metadata=POSITION_M())
    east_m: float = field(metadata=POSITION_M())
    depth_m: float = field(metadata=DEPTH_M())
    radius_m: float = field(metadata=DISTANCE_M("positive"))

    @property
    def center(self) -> NDArray[np.float64]:
        """Centre [x, y, z] (m), shape (3,)."""
        return np.array([self.north_m, self.east_m, self.depth_m], dtype=np.float64)


@dataclass(frozen=True)
class StartState:
    """Initial state X(t0) of the 7-state model (3-22): position NED (m), heading (rad), velocities."""

    north_m: float
    east_m: float
    depth_m: float
    heading_rad: float
    surge_m_s: float
    heave_m_s: float
    yaw_rate_rad_s: float

    @property
    def as_array(self) -> NDArray[np.float64]:
        """State [x, y, z, psi, u, w, r] in the thesis's order, shape (7,)."""
        return np.array(
            [
                self.north_m,
                self.east_m,
                self.depth_m,
                self.heading_rad,
                self.surge_m_s,
                self.heave_m_s,
                self.yaw_rate_rad_s,
            ],
            dtype=np.float64,
        )

    @property
    def position(self) -> NDArray[np.float64]:
        """Position [x, y, z] (m), shape (3,)."""
        return np.array([self.north_m, self.east_m, self.depth_m], dtype=np.float64)


@dataclass(frozen=True)
class DockPose:
    """Docking-station pose: position NED (m) and heading psi_d (rad), the direction the mouth faces."""

    north_m: float
    east_m: float
    depth_m: float
    heading_rad: float

    @property
    def arrival_heading_rad(self) -> float:
        """Heading the vehicle must arrive with, psi_f = psi_d - pi wrapped to (-pi, pi] (rad)."""
        return _wrap_angle(self.heading_rad - math.pi)

    @property
    def position(self) -> NDArray[np.float64]:
        """Position [x, y, z] (m), shape (3,)."""
        return np.array([self.north_m, self.east_m, self.depth_m], dtype=np.float64)


@dataclass(frozen=True)
class Objective:
    """Cost weights: J = energy_weight * J_energy (3-35)/(4-9) + time_weight * t_f (3-36)."""

    energy_weight: float
    time_weight: float

    @property
    def kind(self) -> Literal["energy", "time", "mixed"]:
        """``"energy"`` (time weight 0), ``"time"`` (energy weight 0) or ``"mixed"``."""
        if self.time_weight == 0.0:
            return "energy"
        if self.energy_weight == 0.0:
            return "time"
        return "mixed"


@dataclass(frozen=True)
class Limits:
    """Actuator and path bounds (3-42), (4-17): thrust (N), moment (N m), yaw rate (rad/s), rates."""

    surge_thrust_n: float
    heave_thrust_n: float
    yaw_moment_nm: float
    yaw_rate_rad_s: float
    thrust_rate_n_s: float
    yaw_moment_rate_nm_s: float


@dataclass(frozen=True)
class Scenario:
    """One docking problem (3-22)-(3-25) with the vehicle and station it uses.

    Attributes
    ----------
    name, description : str
    vehicle : VehicleParams
    station : StationParams
    formulation : {"7-state", "10-state"}
        Controls as inputs (3-18)-(3-21) or as states with bounded rates (4-16)/(4-17).
    current_north_m_s, current_east_m_s : float
        Constant current (cx, cy) in {n} (m/s).
    start : StartState
    dock : DockPose
    arrival_surge_m_s : float or None
        u_f; None when free.
    arrival_time_s : float or None
        t_f; None when free.
    objective : Objective
    limits : Limits
    no_fly_zones : tuple of NoFlyZone
    source : Path or None
        File the scenario was loaded from.
    """

    name: str
    description: str
    vehicle: VehicleParams
    station: StationParams
    formulation: Literal["7-state", "10-state"]
    current_north_m_s: float
    current_east_m_s: float
    start: StartState
    dock: DockPose
    arrival_surge_m_s: float | None
    arrival_time_s: float | None
    objective: Objective
    limits: Limits
    no_fly_zones: tuple[NoFlyZone, ...]
    source: Path | None = None


# --------------------------------------------------------------------------------------------------
# YAML schemas (validated by from_mapping, then converted to the public types)
# --------------------------------------------------------------------------------------------------

_DRAG = HYDRODYNAMIC("nonpos")     # drag and added-mass coefficients are <= 0
_COUPLING = HYDRODYNAMIC()         # lift and coupling terms of either sign


@dataclass(frozen=True)
class _ReducedModelYaml:
    mass_surge_kg: float = field(metadata=MASS_KG("positive"))
    mass_heave_kg: float = field(metadata=MASS_KG("positive"))
    inertia_yaw_kg_m2: float = field(metadata=INERTIA_KG_M2("positive"))
    drag_surge_linear_kg_s: float = field(metadata=_DRAG)
    drag_surge_quadratic_kg_m: float = field(metadata=_DRAG)
    drag_heave_linear_kg_s: float = field(metadata=_DRAG)
    drag_heave_quadratic_kg_m: float = field(metadata=_DRAG)
    drag_yaw_linear_kg_m2_s: float = field(metadata=_DRAG)
    drag_yaw_quadratic_kg_m2: float = field(metadata=_DRAG)


@dataclass(frozen=True)
class _VehicleYaml:
    name: str
    reduced_model: _ReducedModelYaml
    description: str = ""
    sim: Any = None  # 6-DoF simulation section, read by the simulator (ignored here)


@dataclass(frozen=True)
class _GeometryYaml:
    mouth_radius_m: float = field(metadata=BODY_M("positive"))
    throat_radius_m: float = field(metadata=BODY_M("positive"))
    sector_length_m: float = field(metadata=BODY_M("positive"))
    entrance_angle_deg: float = field(metadata=ANGLE_DEG("positive"))


@dataclass(frozen=True)
class _EnablingYaml:
    heading_fraction_of_entrance_angle: float = field(metadata={"gt": 0.0, "max": 1.0})
    surge_m_s: float = field(metadata=SPEED_M_S("positive"))
    heave_m_s: float = field(metadata=SPEED_M_S("positive"))
    yaw_rate_deg_s: float = field(metadata=RATE_DEG_S("positive"))


@dataclass(frozen=True)
class _StationYaml:
    name: str
    geometry: _GeometryYaml
    docking_enabling: _EnablingYaml
    description: str = ""


@dataclass(frozen=True)
class _CurrentYaml:
    north: float = field(metadata=SPEED_M_S())
    east: float = field(metadata=SPEED_M_S())


@dataclass(frozen=True)
class _StartYaml:
    north_m: float = field(metadata=POSITION_M())
    east_m: float = field(metadata=POSITION_M())
    depth_m: float = field(metadata=DEPTH_M())
    heading_deg: float = field(metadata=ANGLE_DEG())
    surge_m_s: float = field(metadata=SPEED_M_S())
    heave_m_s: float = field(metadata=SPEED_M_S())
    yaw_rate_deg_s: float = field(metadata=RATE_DEG_S())


@dataclass(frozen=True)
class _DockYaml:
    north_m: float = field(metadata=POSITION_M())
    east_m: float = field(metadata=POSITION_M())
    depth_m: float = field(metadata=DEPTH_M())
    heading_deg: float = field(metadata=ANGLE_DEG())


@dataclass(frozen=True)
class _ArrivalYaml:
    surge_m_s: float | None = field(metadata=SPEED_M_S("positive", none_word="free"))
    time_s: float | None = field(metadata=DURATION_S("positive", none_word="free"))


@dataclass(frozen=True)
class _ObjectiveYaml:
    energy: float = field(default=0.0, metadata=WEIGHT())
    time: float = field(default=0.0, metadata=WEIGHT())


@dataclass(frozen=True)
class _LimitsYaml:
    surge_thrust_n: float = field(metadata=THRUST_N("positive"))
    heave_thrust_n: float = field(metadata=THRUST_N("positive"))
    yaw_moment_nm: float = field(metadata=MOMENT_NM("positive"))
    yaw_rate_deg_s: float = field(metadata=RATE_DEG_S("positive"))
    thrust_rate_n_s: float = field(metadata=THRUST_RATE_N_S())
    yaw_moment_rate_nm_s: float = field(metadata=MOMENT_RATE_NM_S())


@dataclass(frozen=True)
class _ScenarioYaml:
    name: str
    vehicle: str
    station: str
    formulation: Literal["7-state", "10-state"]
    current_m_s: _CurrentYaml
    start: _StartYaml
    dock: _DockYaml
    arrival: _ArrivalYaml
    objective: Any  # energy | time | {energy: w, time: w}: see _objective()
    limits: _LimitsYaml
    description: str = ""
    no_fly_zones: Any = None  # list of NoFlyZone mappings: see _no_fly_zones()


# --------------------------------------------------------------------------------------------------
# Loaders
# --------------------------------------------------------------------------------------------------


def load_vehicle(name_or_path: str | Path, config_dir: Path | None = None) -> VehicleParams:
    """Load the reduced-model parameters (3-18)-(3-21) of a vehicle.

    Top-level keys: ``name``, ``description`` (optional) and ``reduced_model`` (masses, inertia and the
    six drag coefficients; masses > 0, drags <= 0). A top-level ``sim`` section (the 6-DoF simulation
    model, read by the simulator) may be present and is ignored here; any other key is an error.

    Parameters
    ----------
    name_or_path : str or Path
        A name (``"flinders_auv"`` -> ``<config_dir>/vehicles/flinders_auv.yaml``) or a path (anything
        with a suffix or a path separator; relative to the working directory).
    config_dir : Path, optional
        Configuration directory; :func:`default_config_dir` if None.

    Returns
    -------
    VehicleParams

    Raises
    ------
    ConfigError
        Missing file, YAML syntax error or invalid values.
    """
    path = _resolve(name_or_path, "vehicles", config_dir)
    raw = from_mapping(_VehicleYaml, read_yaml(path), path, "")
    m = raw.reduced_model
    return VehicleParams(
        name=raw.name,
        mass_surge_kg=m.mass_surge_kg,
        mass_heave_kg=m.mass_heave_kg,
        inertia_yaw_kg_m2=m.inertia_yaw_kg_m2,
        x_u=m.drag_surge_linear_kg_s,
        x_uu=m.drag_surge_quadratic_kg_m,
        z_w=m.drag_heave_linear_kg_s,
        z_ww=m.drag_heave_quadratic_kg_m,
        n_r=m.drag_yaw_linear_kg_m2_s,
        n_rr=m.drag_yaw_quadratic_kg_m2,
        source=path,
    )


def load_station(name_or_path: str | Path, config_dir: Path | None = None) -> StationParams:
    """Load a funnel docking station and its docking-enabling tolerances (3-52).

    Top-level keys: ``name``, ``description`` (optional), ``geometry`` (``mouth_radius_m``,
    ``throat_radius_m`` < mouth radius, ``sector_length_m``, ``entrance_angle_deg`` in (0, 360]) and
    ``docking_enabling`` (``heading_fraction_of_entrance_angle`` in (0, 1], ``surge_m_s``,
    ``heave_m_s``, ``yaw_rate_deg_s``; all > 0).

    Parameters
    ----------
    name_or_path : str or Path
        A name (``<config_dir>/stations/<name>.yaml``) or a path.
    config_dir : Path, optional
        Configuration directory; :func:`default_config_dir` if None.

    Returns
    -------
    StationParams

    Raises
    ------
    ConfigError
        Missing file, YAML syntax error or invalid values.
    """
    path = _resolve(name_or_path, "stations", config_dir)
    raw = from_mapping(_StationYaml, read_yaml(path), path, "")
    g, e = raw.geometry, raw.docking_enabling
    if g.throat_radius_m >= g.mouth_radius_m:
        raise ConfigError(
            path,
            "geometry.throat_radius_m",
            f"must be smaller than mouth_radius_m ({_num(g.mouth_radius_m)} m), "
            f"got {_num(g.throat_radius_m)}",
        )
    return StationParams(
        name=raw.name,
        mouth_radius_m=g.mouth_radius_m,
        throat_radius_m=g.throat_radius_m,
        sector_length_m=g.sector_length_m,
        entrance_angle_rad=math.radians(g.entrance_angle_deg),
        heading_tolerance_fraction=e.heading_fraction_of_entrance_angle,
        surge_tolerance_m_s=e.surge_m_s,
        heave_tolerance_m_s=e.heave_m_s,
        yaw_rate_tolerance_rad_s=math.radians(e.yaw_rate_deg_s),
        source=path,
    )


def _objective(value: object, path: Path) -> Objective:
    words = {"energy": Objective(1.0, 0.0), "time": Objective(0.0, 1.0)}
    if isinstance(value, str):
        if value not in words:
            raise ConfigError(
                path,
                "objective",
                f"expected energy, time or a mapping {{energy: <weight>, time: <weight>}}; "
                f"got {_describe(value)}",
            )
        return words[value]
    if isinstance(value, Mapping):
        raw = from_mapping(_ObjectiveYaml, value, path, "objective")
        if raw.energy == 0.0 and raw.time == 0.0:
            raise ConfigError(path, "objective", "at least one of the weights energy, time must be > 0")
        return Objective(energy_weight=raw.energy, time_weight=raw.time)
    raise ConfigError(
        path,
        "objective",
        f"expected energy, time or a mapping {{energy: <weight>, time: <weight>}}; got {_describe(value)}",
    )


def _no_fly_zones(value: object, path: Path) -> tuple[NoFlyZone, ...]:
    if value is None:
        return ()
    if not isinstance(value, list):
        raise ConfigError(path, "no_fly_zones", f"expected a list of mappings, got {_describe(value)}")
    return tuple(
        from_mapping(NoFlyZone, item, path, f"no_fly_zones[{i}]") for i, item in enumerate(value)
    )


def _check_outside(
    zones: tuple[NoFlyZone, ...], point: NDArray[np.float64], what: str, path: Path
) -> None:
    for i, zone in enumerate(zones):
        distance = float(np.linalg.norm(point - zone.center))
        if distance <= zone.radius_m:
            relation = "<" if distance < zone.radius_m else "="
            raise ConfigError(
                path,
                f"no_fly_zones[{i}]",
                f"the {what} position lies inside this no-fly zone "
                f"(distance {_num(distance)} m {relation} radius {_num(zone.radius_m)} m)",
            )


def load_scenario(name_or_path: str | Path, config_dir: Path | None = None) -> Scenario:
    """Load a docking scenario (docs/design.md §7) with its vehicle and station.

    Schema (see ``config/scenarios/s1.yaml``): ``name``, ``description``, ``vehicle`` and ``station``
    (names in ``<config_dir>/vehicles|stations/``, or paths relative to the scenario file),
    ``formulation`` (``7-state`` | ``10-state``), ``current_m_s: {north, east}``, ``start`` (position,
    ``heading_deg``, ``surge_m_s``, ``heave_m_s``, ``yaw_rate_deg_s``), ``dock`` (position and
    ``heading_deg``, the direction the funnel mouth faces), ``arrival: {surge_m_s, time_s}`` (each a
    positive number or the word ``free``), ``objective`` (``energy`` | ``time`` |
    ``{energy: w, time: w}``), ``limits`` (all > 0) and optionally ``no_fly_zones`` (list of
    ``{north_m, east_m, depth_m, radius_m}``). Depths are >= 0; neither the start nor the dock
    position may lie inside (or on) a no-fly zone.

    Parameters
    ----------
    name_or_path : str or Path
        A name, case-insensitive (``"s1"`` or ``"S1"`` -> ``<config_dir>/scenarios/s1.yaml``), or a path
        (anything with a suffix or a path separator; relative to the working directory).
    config_dir : Path, optional
        Configuration directory used for the scenario name and the vehicle/station names;
        :func:`default_config_dir` if None (also for a scenario given by path).

    Returns
    -------
    Scenario
        Angles in radians, speeds in m/s; free arrival values are None.

    Raises
    ------
    ConfigError
        Missing file, YAML syntax error, invalid values, or a vehicle/station that cannot be loaded
        (a missing one is reported against the scenario's ``vehicle``/``station`` key).
    """
    path = _resolve(name_or_path, "scenarios", config_dir)
    raw = from_mapping(_ScenarioYaml, read_yaml(path), path, "")
    objective = _objective(raw.objective, path)
    zones = _no_fly_zones(raw.no_fly_zones, path)

    start = StartState(
        north_m=raw.start.north_m,
        east_m=raw.start.east_m,
        depth_m=raw.start.depth_m,
        heading_rad=math.radians(raw.start.heading_deg),
        surge_m_s=raw.start.surge_m_s,
        heave_m_s=raw.start.heave_m_s,
        yaw_rate_rad_s=math.radians(raw.start.yaw_rate_deg_s),
    )
    dock = DockPose(
        north_m=raw.dock.north_m,
        east_m=raw.dock.east_m,
        depth_m=raw.dock.depth_m,
        heading_rad=math.radians(raw.dock.heading_deg),
    )
    _check_outside(zones, start.position, "start", path)
    _check_outside(zones, dock.position, "dock", path)

    vehicle = _load_referenced(load_vehicle, raw.vehicle, "vehicle", path, config_dir)
    station = _load_referenced(load_station, raw.station, "station", path, config_dir)
    lim = raw.limits
    return Scenario(
        name=raw.name,
        description=raw.description,
        vehicle=vehicle,
        station=station,
        formulation=raw.formulation,
        current_north_m_s=raw.current_m_s.north,
        current_east_m_s=raw.current_m_s.east,
        start=start,
        dock=dock,
        arrival_surge_m_s=raw.arrival.surge_m_s,
        arrival_time_s=raw.arrival.time_s,
        objective=objective,
        limits=Limits(
            surge_thrust_n=lim.surge_thrust_n,
            heave_thrust_n=lim.heave_thrust_n,
            yaw_moment_nm=lim.yaw_moment_nm,
            yaw_rate_rad_s=math.radians(lim.yaw_rate_deg_s),
            thrust_rate_n_s=lim.thrust_rate_n_s,
            yaw_moment_rate_nm_s=lim.yaw_moment_rate_nm_s,
        ),
        no_fly_zones=zones,
        source=path,
    )


def _load_referenced(
    loader: typing.Callable[[str | Path, Path | None], T],
    ref: str,
    key: str,
    scenario_path: Path,
    config_dir: Path | None,
) -> T:
    """Load the vehicle/station a scenario names; a missing file is reported against the scenario."""
    kind = f"{key}s"
    if _is_path_like(ref):
        target = _resolve(ref, kind, config_dir, relative_to=scenario_path.parent)
        if not target.is_file():
            raise ConfigError(scenario_path, key, f"file not found: {target}")
        return loader(target, config_dir)
    try:
        target = _resolve(ref, kind, config_dir)
    except ConfigError as err:
        raise ConfigError(scenario_path, key, err.detail) from None
    return loader(target, config_dir)


# --------------------------------------------------------------------------------------------------
# 6-DoF simulation model (the vehicle file's ``sim:`` section)
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _SimRigidBodyYaml:
    mass_kg: float = field(metadata=MASS_KG("positive"))
    inertia_xx_kg_m2: float = field(metadata=INERTIA_KG_M2("positive"))
    inertia_yy_kg_m2: float = field(metadata=INERTIA_KG_M2("positive"))
    inertia_zz_kg_m2: float = field(metadata=INERTIA_KG_M2("positive"))
    gravity_m_s2: float = field(metadata=GRAVITY_M_S2())
    net_buoyancy_n: float = field(metadata=THRUST_N())
    metacentric_height_m: float = field(metadata=BODY_M("positive"))
    nose_x_m: float = field(metadata=BODY_M("positive"))


@dataclass(frozen=True)
class _SimAddedMassYaml:
    x_udot_kg: float = field(metadata=_DRAG)
    y_vdot_kg: float = field(metadata=_DRAG)
    z_wdot_kg: float = field(metadata=_DRAG)
    k_pdot_kg_m2: float = field(metadata=_DRAG)
    m_qdot_kg_m2: float = field(metadata=_DRAG)
    n_rdot_kg_m2: float = field(metadata=_DRAG)
    y_rdot_kg_m: float = field(metadata=_COUPLING)
    z_qdot_kg_m: float = field(metadata=_COUPLING)
    m_wdot_kg_m: float = field(metadata=_COUPLING)
    n_vdot_kg_m: float = field(metadata=_COUPLING)


@dataclass(frozen=True)
class _SimDampingYaml:
    sway_linear_kg_s: float = field(metadata=_DRAG)
    sway_quadratic_kg_m: float = field(metadata=_DRAG)
    roll_linear_kg_m2_s: float = field(metadata=_DRAG)
    roll_quadratic_kg_m2: float = field(metadata=_DRAG)
    pitch_linear_kg_m2_s: float = field(metadata=_DRAG)
    pitch_quadratic_kg_m2: float = field(metadata=_DRAG)


@dataclass(frozen=True)
class _SimLiftYaml:
    y_uv_kg_m: float = field(metadata=_COUPLING)
    z_uw_kg_m: float = field(metadata=_COUPLING)
    m_uw_kg: float = field(metadata=_COUPLING)
    n_uv_kg: float = field(metadata=_COUPLING)
    y_ur_kg: float = field(metadata=_COUPLING)
    z_uq_kg: float = field(metadata=_COUPLING)
    m_uq_kg_m: float = field(metadata=_COUPLING)
    n_ur_kg_m: float = field(metadata=_COUPLING)
    y_rr_kg_m: float = field(metadata=_COUPLING)
    z_qq_kg_m: float = field(metadata=_COUPLING)
    m_ww_kg: float = field(metadata=_COUPLING)
    n_vv_kg: float = field(metadata=_COUPLING)


@dataclass(frozen=True)
class _SimPairYaml:
    fore_x_m: float = field(metadata=BODY_M("positive"))
    aft_x_m: float = field(metadata=BODY_M("negative"))
    max_thrust_n: float = field(metadata=THRUST_N("positive"))


@dataclass(frozen=True)
class _SimPitchHoldYaml:
    stiffness_nm_rad: float = field(metadata=HYDRODYNAMIC("nonneg", unit="N m/rad"))
    damping_nm_s_rad: float = field(metadata=HYDRODYNAMIC("nonneg", unit="N m s/rad"))


@dataclass(frozen=True)
class _SimThrustersYaml:
    time_constant_s: float = field(metadata=DURATION_S("positive", max=10.0))
    main_max_thrust_n: float = field(metadata=THRUST_N("positive"))
    lateral: _SimPairYaml
    vertical: _SimPairYaml
    pitch_hold: _SimPitchHoldYaml


@dataclass(frozen=True)
class _SimYaml:
    rigid_body: _SimRigidBodyYaml
    added_mass: _SimAddedMassYaml
    damping: _SimDampingYaml
    lift: _SimLiftYaml
    thrusters: _SimThrustersYaml


@dataclass(frozen=True)
class _SimVehicleYaml:
    name: str
    reduced_model: Any  # validated by load_vehicle
    sim: _SimYaml
    description: str = ""


@dataclass(frozen=True)
class SimVehicleParams:
    """6-DoF simulation model (3-1)-(3-17) of a vehicle (the ``sim:`` section of its YAML file).

    Body frame {b} FRD with its origin at the centre of gravity (as (3-8) assumes); the centre of
    buoyancy lies ``metacentric_height_m`` above it. Coefficients use Fossen's / Prestero's (2001)
    symbols and signs (added masses and drags negative). The diagonal damping of surge, heave and
    yaw and the effective inertias are the reduced model's (``reduced``), so that with roll, pitch
    and sway suppressed and without the off-diagonal terms the model is (3-18)-(3-21).

    Attributes
    ----------
    reduced : VehicleParams
        The planning model the simulation model reduces to.
    mass_kg, inertia_xx_kg_m2, inertia_yy_kg_m2, inertia_zz_kg_m2 : float
        m, I_x, I_y, I_z of M_RB (3-8).
    weight_n, buoyancy_n : float
        W = m g and B (N).
    metacentric_height_m : float
        BG = z_g - z_b (m) of (3-15).
    nose_x_m : float
        Nose position ahead of the origin along x_b (m), for the capture check.
    x_udot ... n_vdot : float
        Added mass M_A (3-9) with the sway-yaw / heave-pitch couplings (kg, kg m, kg m^2).
    x_u ... n_rr : float
        Diagonal damping D(V) (3-14): linear and quadratic coefficient per axis.
    y_uv ... n_vv : float
        Body and fin lift and cross-flow drag (the parts of Prestero's combined terms that are not
        added mass): Y_uv u v, Z_uw u w, M_uw u w, N_uv u v, Y_ur u r, Z_uq u q, M_uq u q,
        N_ur u r, Y_r|r| r|r|, Z_q|q| q|q|, M_w|w| w|w|, N_v|v| v|v|.
    thruster_time_constant_s : float
        First-order lag of every thruster (s).
    main_max_thrust_n : float
        Saturation of the main propeller (N).
    lateral_fore_x_m, lateral_aft_x_m, lateral_max_thrust_n : float
        Lateral tunnel-thruster pair (sway force, yaw moment): positions on x_b (m), saturation (N).
    vertical_fore_x_m, vertical_aft_x_m, vertical_max_thrust_n : float
        Vertical tunnel-thruster pair (heave force, pitch moment).
    source : Path or None
    """

    reduced: VehicleParams
    mass_kg: float
    inertia_xx_kg_m2: float
    inertia_yy_kg_m2: float
    inertia_zz_kg_m2: float
    weight_n: float
    buoyancy_n: float
    metacentric_height_m: float
    nose_x_m: float
    x_udot: float
    y_vdot: float
    z_wdot: float
    k_pdot: float
    m_qdot: float
    n_rdot: float
    y_rdot: float
    z_qdot: float
    m_wdot: float
    n_vdot: float
    x_u: float
    x_uu: float
    y_v: float
    y_vv: float
    z_w: float
    z_ww: float
    k_p: float
    k_pp: float
    m_q: float
    m_qq: float
    n_r: float
    n_rr: float
    y_uv: float
    z_uw: float
    m_uw: float
    n_uv: float
    y_ur: float
    z_uq: float
    m_uq: float
    n_ur: float
    y_rr: float
    z_qq: float
    m_ww: float
    n_vv: float
    thruster_time_constant_s: float
    main_max_thrust_n: float
    lateral_fore_x_m: float
    lateral_aft_x_m: float
    lateral_max_thrust_n: float
    vertical_fore_x_m: float
    vertical_aft_x_m: float
    vertical_max_thrust_n: float
    pitch_hold_stiffness_nm_rad: float
    pitch_hold_damping_nm_s_rad: float
    source: Path | None = None

    #: Names of the hydrodynamic coefficients (added mass, damping, lift) that the uncertainty
    #: knob of the simulator scales.
    HYDRODYNAMIC_FIELDS: typing.ClassVar[tuple[str, ...]] = (
        "x_udot", "y_vdot", "z_wdot", "k_pdot", "m_qdot", "n_rdot", "y_rdot", "z_qdot", "m_wdot",
        "n_vdot", "x_u", "x_uu", "y_v", "y_vv", "z_w", "z_ww", "k_p", "k_pp", "m_q", "m_qq",
        "n_r", "n_rr", "y_uv", "z_uw", "m_uw", "n_uv", "y_ur", "z_uq", "m_uq", "n_ur", "y_rr",
        "z_qq", "m_ww", "n_vv",
    )

    @property
    def generalised_thrust_limits(self) -> NDArray[np.float64]:
        """[Tu, Tw, Tr] the thrusters can deliver at most (N, N, N m): main saturation, both
        vertical thrusters at saturation, the lateral pair at saturation times its lever arm."""
        lever = self.lateral_fore_x_m - self.lateral_aft_x_m
        return np.array([self.main_max_thrust_n, 2.0 * self.vertical_max_thrust_n,
                         lever * self.lateral_max_thrust_n])


def _check_reduction(path: Path, key: str, got: float, want: float, what: str) -> None:
    """The 6-DoF value implied by the sim section must equal the reduced model's (to 1e-6)."""
    if abs(got - want) > 1e-6 * max(1.0, abs(want)):
        raise ConfigError(path, key, f"{what} = {_num(got)} differs from the reduced model's "
                          f"{_num(want)}; the 6-DoF model must reduce to (3-18)-(3-21)")


def load_sim_vehicle(name_or_path: str | Path, config_dir: Path | None = None) -> SimVehicleParams:
    """Load the 6-DoF simulation model (3-1)-(3-17) of a vehicle: its file's ``sim:`` section.

    Sections: ``rigid_body`` (mass, inertias, gravity, net buoyancy B - W, metacentric height,
    nose position), ``added_mass`` (the diagonal of (3-9), <= 0, and the sway-yaw / heave-pitch
    couplings), ``damping`` (linear and quadratic drag of sway, roll and pitch, <= 0; surge, heave
    and yaw are taken from ``reduced_model``), ``lift`` (body/fin lift and cross-flow drag) and
    ``thrusters`` (lag time constant, saturations, pair positions on x_b, pitch-hold gains). The effective inertias
    m - X_udot, m - Z_wdot and I_z - N_rdot must equal the reduced model's ``mass_surge_kg``,
    ``mass_heave_kg`` and ``inertia_yaw_kg_m2``.

    Parameters
    ----------
    name_or_path : str or Path
        Vehicle name (``<config_dir>/vehicles/<name>.yaml``) or path.
    config_dir : Path, optional
        Configuration directory; :func:`default_config_dir` if None.

    Returns
    -------
    SimVehicleParams

    Raises
    ------
    ConfigError
        Missing file or ``sim`` section, invalid values, or a sim section that does not reduce
        to the reduced model.
    """
    path = _resolve(name_or_path, "vehicles", config_dir)
    reduced = load_vehicle(path, config_dir)
    raw = from_mapping(_SimVehicleYaml, read_yaml(path), path, "")
    s = raw.sim
    rb, am, d, lift, th = s.rigid_body, s.added_mass, s.damping, s.lift, s.thrusters
    _check_reduction(path, "sim.added_mass.x_udot_kg", rb.mass_kg - am.x_udot_kg,
                     reduced.mass_surge_kg, "m - X_udot")
    _check_reduction(path, "sim.added_mass.z_wdot_kg", rb.mass_kg - am.z_wdot_kg,
                     reduced.mass_heave_kg, "m - Z_wdot")
    _check_reduction(path, "sim.added_mass.n_rdot_kg_m2", rb.inertia_zz_kg_m2 - am.n_rdot_kg_m2,
                     reduced.inertia_yaw_kg_m2, "I_z - N_rdot")
    weight = rb.mass_kg * rb.gravity_m_s2
    return SimVehicleParams(
        reduced=reduced,
        mass_kg=rb.mass_kg,
        inertia_xx_kg_m2=rb.inertia_xx_kg_m2,
        inertia_yy_kg_m2=rb.inertia_yy_kg_m2,
        inertia_zz_kg_m2=rb.inertia_zz_kg_m2,
        weight_n=weight,
        buoyancy_n=weight + rb.net_buoyancy_n,
        metacentric_height_m=rb.metacentric_height_m,
        nose_x_m=rb.nose_x_m,
        x_udot=am.x_udot_kg, y_vdot=am.y_vdot_kg, z_wdot=am.z_wdot_kg, k_pdot=am.k_pdot_kg_m2,
        m_qdot=am.m_qdot_kg_m2, n_rdot=am.n_rdot_kg_m2, y_rdot=am.y_rdot_kg_m,
        z_qdot=am.z_qdot_kg_m, m_wdot=am.m_wdot_kg_m, n_vdot=am.n_vdot_kg_m,
        x_u=reduced.x_u, x_uu=reduced.x_uu,
        y_v=d.sway_linear_kg_s, y_vv=d.sway_quadratic_kg_m,
        z_w=reduced.z_w, z_ww=reduced.z_ww,
        k_p=d.roll_linear_kg_m2_s, k_pp=d.roll_quadratic_kg_m2,
        m_q=d.pitch_linear_kg_m2_s, m_qq=d.pitch_quadratic_kg_m2,
        n_r=reduced.n_r, n_rr=reduced.n_rr,
        y_uv=lift.y_uv_kg_m, z_uw=lift.z_uw_kg_m, m_uw=lift.m_uw_kg, n_uv=lift.n_uv_kg,
        y_ur=lift.y_ur_kg, z_uq=lift.z_uq_kg, m_uq=lift.m_uq_kg_m, n_ur=lift.n_ur_kg_m,
        y_rr=lift.y_rr_kg_m, z_qq=lift.z_qq_kg_m, m_ww=lift.m_ww_kg, n_vv=lift.n_vv_kg,
        thruster_time_constant_s=th.time_constant_s,
        main_max_thrust_n=th.main_max_thrust_n,
        lateral_fore_x_m=th.lateral.fore_x_m, lateral_aft_x_m=th.lateral.aft_x_m,
        lateral_max_thrust_n=th.lateral.max_thrust_n,
        vertical_fore_x_m=th.vertical.fore_x_m, vertical_aft_x_m=th.vertical.aft_x_m,
        vertical_max_thrust_n=th.vertical.max_thrust_n,
        pitch_hold_stiffness_nm_rad=th.pitch_hold.stiffness_nm_rad,
        pitch_hold_damping_nm_s_rad=th.pitch_hold.damping_nm_s_rad,
        source=path,
    )
