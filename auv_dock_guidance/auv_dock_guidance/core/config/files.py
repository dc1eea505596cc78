"""Configuration files: the YAML loader, reading a file, the configuration directory and the
resolution of names to files (docs/conventions.md §4).

YAML is read with YAML 1.2 number rules (:class:`ConfigLoader`): ``1e5``, ``1.0e5`` and ``.5`` are
numbers, not strings, and a duplicate key is an error. :func:`load_settings` reads one (dotted)
section of a file into a settings dataclass through :func:`.validation.from_mapping`.
"""

from __future__ import annotations

import dataclasses
import os
import re
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from .validation import ConfigError, UnknownNameError, _describe, from_mapping

#: Environment variable that overrides the configuration directory.
CONFIG_DIR_ENV = "AUV_DOCK_CONFIG_DIR"


_FLOAT_TAG = "tag:yaml.org,2002:float"
#: Floats of the YAML 1.2 core schema: a dot or an exponent (with or without its sign), digits on
#: at least one side of the dot; PyYAML's YAML 1.1 rule wants a dot and a signed exponent, so it
#: reads 1e5 and 1.0e5 as strings. Underscores between digits are kept, as PyYAML allows them.
_YAML12_FLOAT = re.compile(
    r"""^(?:
     [-+]?[0-9][0-9_]*\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+
    |[-+]?\.[0-9][0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""",
    re.X,
)


# PyYAML's safe loader on libyaml's parser where PyYAML was built with it (5x faster: a scenario
# with its vehicle and station files loads in ~8 ms instead of ~40 ms), else in Python
if TYPE_CHECKING:
    _SafeLoader = yaml.SafeLoader
else:
    _SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class ConfigLoader(_SafeLoader):
    """The project's YAML loader: PyYAML's safe loader with YAML 1.2 floats (``1e5``, ``1.0e5``,
    ``.5``, ``-2.5E-3`` are numbers) that rejects duplicate keys in a mapping (PyYAML silently
    keeps the last one). Every configuration file is read through it (:func:`read_yaml`)."""

    yaml_implicit_resolvers = {
        first: [(tag, regexp) for tag, regexp in resolvers if tag != _FLOAT_TAG]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=deep)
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
    package = Path(__file__).resolve().parents[2]  # .../auv_dock_guidance (core/config/files.py)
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
        None,
        "",
        f"no configuration directory found (set ${CONFIG_DIR_ENV}; looked in "
        + ", ".join(str(p) for p in candidates)
        + ")",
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


def load_settings[T](cls: type[T], path: Path, section: str) -> T:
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


def load_node_settings(
    path: Path, section: str, classes: tuple[type, ...], *, partial: bool = False
) -> tuple[Any, ...]:
    """Load one section of a node's parameter file into several settings dataclasses (each key
    belongs to the class that has that field; a key no class has is a ``ConfigError``, or, with
    ``partial``, left to the node that reads the rest of the section). The file is read with the
    project's YAML loader (YAML 1.2 floats, duplicate keys rejected)."""
    path = Path(path)
    data: Any = read_yaml(path)
    for part in section.split("."):
        if not isinstance(data, Mapping) or part not in data:
            raise ConfigError(path, section, "required section is missing")
        data = data[part]
    if not isinstance(data, Mapping):
        raise ConfigError(path, section, "expected a mapping")
    names = [{f.name for f in dataclasses.fields(c)} for c in classes]
    allowed = set().union(*names)
    for key in data:
        if key not in allowed and not partial:
            raise ConfigError(
                path, f"{section}.{key}", f"unknown key; allowed keys: {', '.join(sorted(allowed))}"
            )
    return tuple(
        from_mapping(c, {k: v for k, v in data.items() if k in n}, path, section)
        for c, n in zip(classes, names)
    )
