"""The optional ``online:`` section of a scenario (docs/design.md §13): how the vehicle senses the
station, and how its guidance is tuned for that sensing. Without it a scenario is offline (the
thesis's sensing: the ``vehicle_sim`` and node files' keys).

::

    online:
      usbl: {period_s: 1.0, range_sigma_fraction: 0.001, bearing_sigma_deg: 0.5,
             processing_delay_s: 0.2, dropout: 0.1, outlier_rate: 0.02, max_range_m: 500}
      estimator: {lock_fixes: 3}            # dock_estimator parameters for this scenario
      planner: {dock_change_sigmas: 1.0}    # idvd_planner parameters for this scenario
      controller: {terminal_los_weight: 0.3}  # dock_controller parameters for this scenario

``usbl`` is the sensor (:class:`UsblSettings`): the simulator makes its fixes with it, and the
estimator takes its noise model from it (the data-sheet figures a vehicle's integrator knows).
``estimator``, ``planner`` and ``controller`` override the node files' values of those parameters (each key is
validated against the node's settings when the scenario is loaded); a ROS parameter given on the
command line or in a params file still overrides both. ``dock`` stays the TRUE station: the
guidance learns it only from the fixes.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Protocol

from .validation import (
    ANGLE_DEG,
    DISTANCE_M,
    DURATION_S,
    NOISE_COEFFICIENT_1_M2,
    ConfigError,
    check_value,
    from_mapping,
)


class DataclassInstance(Protocol):
    """Any dataclass instance (what :func:`dataclasses.fields` takes)."""

    __dataclass_fields__: ClassVar[dict[str, dataclasses.Field[Any]]]


__all__ = [
    "DataclassInstance",
    "OnlineScenario",
    "SOUND_SPEED_M_S",
    "THESIS_NOISE_COEFFICIENT",
    "UsblSettings",
    "apply_overrides",
    "load_online",
    "noise_form_error",
]

#: sigma(D_r) = THESIS_NOISE_COEFFICIENT * D_r^2 (1/m^2), thesis (5-35).
THESIS_NOISE_COEFFICIENT = 4.1e-6
#: Nominal speed of sound in sea water (m/s).
SOUND_SPEED_M_S = 1500.0


def noise_form_error(
    noise_coefficient: object, range_sigma_fraction: object, bearing_sigma_deg: object
) -> tuple[str, str] | None:
    """(key, message) when the noise keys of a USBL section do not give one noise form."""
    if noise_coefficient is not None and (
        range_sigma_fraction is not None or bearing_sigma_deg is not None
    ):
        return (
            "range_sigma_fraction",
            "noise_coefficient and range_sigma_fraction/"
            "bearing_sigma_deg exclude each other: give one noise form",
        )
    if (range_sigma_fraction is None) != (bearing_sigma_deg is None):
        missing = "bearing_sigma_deg" if bearing_sigma_deg is None else "range_sigma_fraction"
        return (
            missing,
            "the range + bearing noise form needs both range_sigma_fraction and bearing_sigma_deg",
        )
    return None


@dataclass(frozen=True)
class UsblSettings:
    """The USBL sensor (``online.usbl``; the model: ``auv_dock_sim.core.usbl``).

    ``noise_coefficient`` (the (5-35) form) and the pair ``range_sigma_fraction`` +
    ``bearing_sigma_deg`` (range + bearing, as data sheets quote it) exclude each other; with
    neither, (5-35) with the thesis's coefficient. Latency: 2 D_r / ``sound_speed_m_s`` +
    ``processing_delay_s``; ``sound_speed_m_s`` = inf (code only) delivers a fix at its ping, the
    thesis's idealisation. ``max_range_m`` inf (the default) = no range limit.
    """

    period_s: float = field(default=40.0, metadata=DURATION_S("positive"))
    first_fix_s: float = field(default=0.0, metadata=DURATION_S())
    noise_coefficient: float | None = field(default=None, metadata=NOISE_COEFFICIENT_1_M2())
    range_sigma_fraction: float | None = field(default=None, metadata={"gt": 0.0, "max": 1.0})
    bearing_sigma_deg: float | None = field(default=None, metadata=ANGLE_DEG("positive", max=90.0))
    processing_delay_s: float = field(default=0.0, metadata=DURATION_S(max=60.0))
    sound_speed_m_s: float = field(
        default=SOUND_SPEED_M_S, metadata={"min": 1000.0, "max": 2000.0, "unit": "m/s"}
    )
    dropout: float = field(default=0.0, metadata={"min": 0.0, "lt": 1.0})
    outlier_rate: float = field(default=0.0, metadata={"min": 0.0, "max": 1.0})
    max_range_m: float = field(default=math.inf, metadata=DISTANCE_M("positive"))

    def __post_init__(self) -> None:
        problem = noise_form_error(
            self.noise_coefficient, self.range_sigma_fraction, self.bearing_sigma_deg
        )
        if problem is not None:
            raise ValueError(problem[1])

    @property
    def range_bearing(self) -> bool:
        """True for the range + bearing noise form, False for (5-35)."""
        return self.range_sigma_fraction is not None

    @property
    def coefficient(self) -> float:
        """C of (5-35) (1/m^2): the given one, or the thesis's when no noise form is given."""
        return (
            THESIS_NOISE_COEFFICIENT
            if self.noise_coefficient is None
            else float(self.noise_coefficient)
        )

    def latency_s(self, range_m: float) -> float:
        """Delay from the ping to the delivery of its fix at slant range ``range_m`` (s)."""
        return 2.0 * range_m / self.sound_speed_m_s + self.processing_delay_s

    def estimator_noise(self) -> dict[str, Any]:
        """The estimator parameters that describe this sensor's noise (its noise model)."""
        if self.range_bearing:
            return {
                "noise_model": "range_bearing",
                "range_sigma_fraction": self.range_sigma_fraction,
                "bearing_sigma_deg": self.bearing_sigma_deg,
            }
        return {"noise_model": "thesis", "noise_coefficient": self.coefficient}


@dataclass(frozen=True)
class OnlineScenario:
    """The ``online:`` section (module docstring): the sensor and the parameter overrides of the
    estimator and planner nodes (validated values by parameter name)."""

    usbl: UsblSettings
    estimator: Mapping[str, Any] = field(default_factory=dict)
    planner: Mapping[str, Any] = field(default_factory=dict)
    controller: Mapping[str, Any] = field(default_factory=dict)

    def estimator_parameters(self) -> dict[str, Any]:
        """The estimator's values for this scenario: the sensor's noise model, then the
        ``estimator`` overrides."""
        return {**self.usbl.estimator_noise(), **self.estimator}


def apply_overrides[S](settings: S, overrides: Mapping[str, Any]) -> S:
    """``settings`` (a frozen dataclass) with the values of ``overrides`` it has a field for
    (validated values, e.g. :meth:`OnlineScenario.estimator_parameters`); the rest is ignored."""
    names = {f.name for f in dataclasses.fields(settings)}  # type: ignore[arg-type]
    own = {k: v for k, v in overrides.items() if k in names}
    return dataclasses.replace(settings, **own) if own else settings  # type: ignore[type-var]


def _settings_classes() -> dict[str, tuple[type[DataclassInstance], ...]]:
    # imported here: the node settings live with their cores, which import this package
    from ..control import ControllerSettings
    from ..estimation import EstimatorSettings
    from ..replanner import ReplannerSettings

    return {
        "estimator": (EstimatorSettings,),
        "planner": (ReplannerSettings,),
        "controller": (ControllerSettings,),
    }


def _overrides(section: str, value: object, path: Path) -> dict[str, Any]:
    key = f"online.{section}"
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ConfigError(
            path,
            key,
            "expected a mapping of parameter names to values",
            value=value,
            has_value=True,
        )
    classes = _settings_classes()[section]
    names = {c: {f.name for f in dataclasses.fields(c)} for c in classes}
    out: dict[str, Any] = {}
    for name, item in value.items():
        owner = next((c for c in classes if name in names[c]), None)
        if owner is None:
            known = sorted(n for c in classes for n in names[c])
            raise ConfigError(
                path, f"{key}.{name}", "unknown parameter; one of: " + ", ".join(known)
            )
        out[str(name)] = check_value(owner, str(name), item, path, f"{key}.{name}")
    return out


def load_online(value: object, path: Path) -> OnlineScenario | None:
    """The ``online`` section of the scenario file ``path`` (None when absent).

    Raises
    ------
    ConfigError
        Naming the file and the dotted key of the first bad value.
    """
    if value is None:
        return None
    if not isinstance(value, Mapping):
        raise ConfigError(
            path,
            "online",
            "expected a mapping with usbl (and optionally estimator, planner)",
            value=value,
            has_value=True,
        )
    unknown = sorted(set(value) - {"usbl", "estimator", "planner", "controller"})
    if unknown:
        raise ConfigError(
            path,
            f"online.{unknown[0]}",
            "unknown key; one of: controller, estimator, planner, usbl",
        )
    if "usbl" not in value:
        raise ConfigError(path, "online.usbl", "missing: the sensor of an online scenario")
    usbl_raw = value["usbl"]
    if not isinstance(usbl_raw, Mapping):
        raise ConfigError(path, "online.usbl", "expected a mapping", value=usbl_raw, has_value=True)
    problem = noise_form_error(
        usbl_raw.get("noise_coefficient"),
        usbl_raw.get("range_sigma_fraction"),
        usbl_raw.get("bearing_sigma_deg"),
    )
    if problem is not None:
        raise ConfigError(path, f"online.usbl.{problem[0]}", problem[1])
    usbl = from_mapping(UsblSettings, usbl_raw, path, "online.usbl")
    return OnlineScenario(
        usbl=usbl,
        estimator=_overrides("estimator", value.get("estimator"), path),
        planner=_overrides("planner", value.get("planner"), path),
        controller=_overrides("controller", value.get("controller"), path),
    )
