"""The configuration validator: one-line errors naming file and key, the sane ranges of physical
quantities, and the conversion of mappings into frozen dataclasses (docs/conventions.md §4).

:func:`from_mapping` turns a mapping into a frozen dataclass after checking required and unknown
keys, types, finiteness and ranges; :func:`check_value` checks one value (a CLI option, a ROS
parameter) against a field. Every problem raises :class:`ConfigError`, whose message is one line
naming the file and the dotted key, e.g. ``config/scenarios/s1.yaml: start.heading_deg: expected a
finite number, got nan``.

Every physical quantity has a documented sane range (:class:`Quantity`: ``POSITION_M``,
``THRUST_N``, ...; field metadata ``min``/``max``/``gt``/``lt`` plus ``unit``), so a typo such as
``1.0e+308`` N is a ConfigError naming the allowed range, not an overflow deep inside a solver.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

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

    def __init__(
        self,
        source: Path | None,
        key: str,
        detail: str,
        *,
        value: object = None,
        expected: str = "",
        allowed: str = "",
        out_of_range: bool = False,
        has_value: bool = False,
    ) -> None:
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
            directory / f"{name}.yaml",
            "",
            f"file not found: no {kind} named {name!r} in "
            f"{directory} (available: {', '.join(available) or 'none'})",
            value=name,
            has_value=True,
            expected=f"the name of a {kind}",
            allowed=", ".join(available) or "none",
        )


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


def format_number(value: float) -> str:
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

    def __call__(
        self, sign: Sign | None = None, *, unit: str | None = None, **extra: Any
    ) -> dict[str, Any]:
        sign = sign or self.sign
        lowest = -self.limit if self.floor is None else self.floor
        lo: dict[str, float] = {"positive": {"gt": 0.0}, "nonneg": {"min": 0.0}}.get(
            sign, {"min": lowest}
        )
        hi: dict[str, float] = {"negative": {"lt": 0.0}, "nonpos": {"max": 0.0}}.get(
            sign, {"max": self.limit}
        )
        meta: dict[str, Any] = {**lo, **hi, "unit": self.unit if unit is None else unit}
        for low_key, high_key in (("min", "gt"), ("max", "lt")):
            if low_key in extra or high_key in extra:  # an explicit bound replaces that side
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

#: Metadata of drag and added-mass coefficients (<= 0) and of lift and coupling terms (either sign).
DRAG = HYDRODYNAMIC("nonpos")
COUPLING = HYDRODYNAMIC()

#: Every kind, for the documentation (README, configuration section).
QUANTITIES: dict[str, Quantity] = {
    name: value for name, value in globals().items() if isinstance(value, Quantity)
}


def describe_range(meta: Mapping[str, Any]) -> str:
    """The range of a field's metadata as text: ``(0, 1000] Hz``, ``[-100000, 100000] m``,
    ``[0, inf)``; "" if it has no bounds."""
    if not any(k in meta for k in ("min", "max", "gt", "lt")):
        return ""
    low = (
        f"[{_bound(meta['min'])}"
        if "min" in meta
        else f"({_bound(meta['gt'])}"
        if "gt" in meta
        else "(-inf"
    )
    high = (
        f"{_bound(meta['max'])}]"
        if "max" in meta
        else f"{_bound(meta['lt'])})"
        if "lt" in meta
        else "inf)"
    )
    unit = meta.get("unit", "")
    return f"{low}, {high}" + (f" {unit}" if unit and unit != "SI" else "")


# --------------------------------------------------------------------------------------------------
# Generic validator
# --------------------------------------------------------------------------------------------------


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _check_range(value: float, meta: Mapping[str, Any], source: Path | None, key: str) -> None:
    bounds: tuple[tuple[str, Callable[[float, Any], bool], str], ...] = (
        ("min", lambda v, b: v >= b, ">="),
        ("max", lambda v, b: v <= b, "<="),
        ("gt", lambda v, b: v > b, ">"),
        ("lt", lambda v, b: v < b, "<"),
    )
    for name, ok, symbol in bounds:
        if name in meta and not ok(value, meta[name]):
            allowed = describe_range(meta)
            raise ConfigError(
                source,
                key,
                f"must be {symbol} {_bound(meta[name])}, got "
                f"{_describe(value)} (allowed: {allowed})",
                value=value,
                has_value=True,
                allowed=allowed,
                out_of_range=True,
            )


def _bad_type(
    value: object, expected: str, meta: Mapping[str, Any], source: Path | None, key: str
) -> ConfigError:
    return ConfigError(
        source,
        key,
        f"expected {expected}, got {_describe(value)}",
        value=value,
        has_value=True,
        expected=expected,
        allowed=describe_range(meta),
    )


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
            raise ConfigError(
                source,
                key,
                f"{err.detail} (or {alternative})",
                value=value,
                has_value=True,
                expected=err.expected,
                allowed=err.allowed,
                out_of_range=err.out_of_range,
            ) from None
    if origin is Literal:
        choices = typing.get_args(hint)
        if not any(type(value) is type(c) and value == c for c in choices):
            allowed = ", ".join(str(c) for c in choices)
            raise ConfigError(
                source,
                key,
                f"expected one of {allowed}; got {_describe(value)}",
                value=value,
                has_value=True,
                expected=f"one of {allowed}",
            )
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


def from_mapping[T](cls: type[T], data: Mapping[str, Any], source: Path | None, prefix: str) -> T:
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


def check_value(
    cls: type, name: str, value: object, source: Path | None = None, key: str | None = None
) -> object:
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
