"""One source of defaults (docs/conventions.md §4): every settings dataclass read from a shipped
YAML file has code defaults equal to that file's values, so a settings object built in code
(``SitlSettings()``, a node without its ``--params-file``) behaves as the shipped configuration.

The comparison is generic: each file section is split over its classes as the loaders split it
(a key belongs to the class with that field), validated by the project's validator, and every
field the file sets is compared with the field's default, recursing into nested settings whose
default is itself a dataclass. Nothing here repeats a number of the files.
"""

from __future__ import annotations

import dataclasses
import importlib
import pkgutil
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

from auv_dock_guidance.core.config import ConfigError, default_config_dir, from_mapping, read_yaml

CONFIG_DIR = default_config_dir()

#: (file below config/, dotted section, "module:Class" of every settings class of the section).
SECTIONS: list[tuple[str, str, tuple[str, ...]]] = [
    ("generators/idvd.yaml", "idvd", ("auv_dock_guidance.core.idvd:IdvdSettings",)),
    (
        "generators/pseudospectral.yaml",
        "pseudospectral",
        ("auv_dock_guidance.core.pseudospectral.generator:PseudospectralSettings",),
    ),
    (
        "nodes/dock_controller.yaml",
        "dock_controller.ros__parameters",
        (
            "auv_dock_guidance.core.control:ControllerSettings",
            "auv_dock_guidance.nodes.dock_controller:DockControllerNodeSettings",
        ),
    ),
    (
        "nodes/dock_estimator.yaml",
        "dock_estimator.ros__parameters",
        (
            "auv_dock_guidance.core.estimation:EstimatorSettings",
            "auv_dock_guidance.nodes.dock_estimator:DockEstimatorNodeSettings",
        ),
    ),
    (
        "nodes/idvd_planner.yaml",
        "idvd_planner.ros__parameters",
        (
            "auv_dock_guidance.core.replanner:ReplannerSettings",
            "auv_dock_guidance.nodes.idvd_planner:IdvdPlannerNodeSettings",
        ),
    ),
    (
        "nodes/vehicle_sim.yaml",
        "vehicle_sim.ros__parameters",
        (
            "auv_dock_sim.core.simulator:SimulatorSettings",
            "auv_dock_sim.nodes.vehicle_sim:VehicleSimNodeSettings",
        ),
    ),
    ("sim/sitl.yaml", "sitl", ("auv_dock_sim.core.sitl:SitlSettings",)),
    ("campaigns/mc.yaml", "campaign", ("auv_dock_sim.campaigns.sampling:CampaignConfig",)),
]

#: Packages whose ``*Settings`` dataclasses must all be in SECTIONS or here.
PACKAGES = ("auv_dock_guidance", "auv_dock_sim")

#: Settings classes that no settings file holds, and why.
NOT_IN_SETTINGS_FILES = {
    "auv_dock_guidance.core.pseudospectral.mesh:MeshSettings": "built from PseudospectralSettings",
    "auv_dock_guidance.core.config.online:UsblSettings": "a scenario's online.usbl (per scenario)",
}


def _class(spec: str) -> type:
    module, name = spec.split(":")
    return getattr(importlib.import_module(module), name)


def _section(path: Path, section: str) -> Mapping[str, Any]:
    node: Any = read_yaml(path)
    for part in section.split("."):
        node = node[part]
    assert isinstance(node, Mapping), (path, section)
    return node


def _default(f: dataclasses.Field) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return dataclasses.MISSING


def drift(
    cls: type, data: Mapping[str, Any], source: Path | None, prefix: str, defaults: object = None
) -> list[str]:
    """``key: default X, file Y`` for every field of ``cls`` that ``data`` sets to a value other
    than its default (values compared after validation, so ``1e-3`` equals ``0.001``): the
    field's default, or the attribute of ``defaults`` (the default of an enclosing field).
    Fields without a default, and optional sections whose default is None, have nothing to
    drift from."""
    fields = {f.name: f for f in dataclasses.fields(cls) if f.name in data}
    loaded = from_mapping(cls, data, source, prefix)
    found = []
    for name, f in fields.items():
        key = f"{prefix}.{name}" if prefix else name
        default = _default(f) if defaults is None else getattr(defaults, name)
        if default is dataclasses.MISSING:
            continue
        if dataclasses.is_dataclass(default) and isinstance(data[name], Mapping):
            found += drift(type(default), data[name], source, key, default)
            continue
        if default is None and dataclasses.is_dataclass(getattr(loaded, name)):
            continue
        value = getattr(loaded, name)
        if type(value) is not type(default) or value != default:
            found.append(f"{key}: default {default!r}, file {value!r}")
    return found


@pytest.mark.parametrize(("relative", "section", "classes"), SECTIONS, ids=[s[0] for s in SECTIONS])
def test_code_defaults_equal_the_shipped_file(
    relative: str, section: str, classes: tuple[str, ...]
) -> None:
    path = CONFIG_DIR / relative
    data = _section(path, section)
    owners = [_class(spec) for spec in classes]
    names = [{f.name for f in dataclasses.fields(c)} for c in owners]
    assert set(data) <= set().union(*names), f"{relative}: keys no class reads"
    found = [
        d
        for cls, own in zip(owners, names)
        for d in drift(cls, {k: v for k, v in data.items() if k in own}, path, section)
    ]
    assert not found, f"{relative}: code defaults differ from the file:\n" + "\n".join(found)


def test_every_settings_class_is_compared() -> None:
    """A new ``XxxSettings`` dataclass must be added to SECTIONS (or it escapes the check)."""
    listed = {_class(spec) for _, _, specs in SECTIONS for spec in specs}
    found = set()
    for package in PACKAGES:
        root = importlib.import_module(package)
        for info in pkgutil.walk_packages(root.__path__, f"{package}."):
            module = importlib.import_module(info.name)
            found |= {
                v
                for k, v in vars(module).items()
                if k.endswith("Settings")
                and isinstance(v, type)
                and dataclasses.is_dataclass(v)
                and v.__module__ == info.name
            }
    assert found, "no settings classes found"
    missing = {f"{c.__module__}:{c.__qualname__}" for c in found - listed}
    assert missing <= NOT_IN_SETTINGS_FILES.keys(), sorted(missing - NOT_IN_SETTINGS_FILES.keys())


# -- the checker itself ------------------------------------------------------------------------


@dataclass(frozen=True)
class _Inner:
    sigma_m: float = field(default=0.0, metadata={"min": 0.0, "max": 10.0})


@dataclass(frozen=True)
class _Outer:
    rate_hz: float = field(default=20.0, metadata={"gt": 0.0, "max": 100.0})
    mode: str = "zero"
    count: int = field(default=3, metadata={"min": 0})
    inner: _Inner = field(default_factory=_Inner)
    tuned: _Inner = field(default_factory=lambda: _Inner(sigma_m=0.5))
    optional: _Inner | None = None
    required: float = field(default=1.0, metadata={"min": 0.0, "max": 2.0})


def test_drift_flags_every_kind_of_difference() -> None:
    same = {
        "rate_hz": 20,
        "mode": "zero",
        "count": 3,
        "inner": {"sigma_m": 0.0},
        "tuned": {"sigma_m": 0.5},
        "optional": {"sigma_m": 5.0},
    }
    assert drift(_Outer, same, None, "s") == []
    found = drift(
        _Outer,
        {
            "rate_hz": 2.0e1,
            "mode": "hold",
            "count": 4,
            "inner": {"sigma_m": 0.02},
            "tuned": {"sigma_m": 0.0},
        },
        None,
        "s",
    )
    assert found == [
        "s.mode: default 'zero', file 'hold'",
        "s.count: default 3, file 4",
        "s.inner.sigma_m: default 0.0, file 0.02",
        "s.tuned.sigma_m: default 0.5, file 0.0",
    ]
    with pytest.raises(ConfigError):
        drift(_Outer, {"rate_hz": -1.0}, None, "s")
