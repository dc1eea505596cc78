"""Pieces the sub-commands share: exit statuses, argument types, scenario selection (the
simulator's own argument types: ``auv_dock_sim.commands.common``)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from auv_dock_guidance.core.config import Scenario, load_scenario

EXIT_OK, EXIT_SOLVER_FAILED, EXIT_BAD_INPUT = 0, 1, 2


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f"expected a positive finite number, got {text}")
    return value


def figure_file(text: str) -> Path:
    """A figure path whose suffix is a format matplotlib writes (png, pdf, svg, ...): checked
    when the arguments are parsed, not after the solve."""
    from matplotlib.backend_bases import FigureCanvasBase

    formats = FigureCanvasBase.get_supported_filetypes()
    suffix = Path(text).suffix.lstrip(".").lower()
    if suffix not in formats:
        raise argparse.ArgumentTypeError(
            f"{text!r}: the file name must end in one of .{', .'.join(sorted(formats))}"
        )
    return Path(text)


def add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    """``--scenario NAME | --scenario-file PATH`` (one required) and ``--config-dir DIR``."""
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument(
        "--scenario",
        metavar="NAME",
        help="a scenario of config/scenarios (s1, s2, ..., case-insensitive)",
    )
    where.add_argument(
        "--scenario-file", metavar="PATH", type=Path, help="a scenario YAML file of your own"
    )
    parser.add_argument(
        "--config-dir",
        type=Path,
        metavar="DIR",
        help="configuration directory (default: the repository's config/)",
    )


def selected_scenario(args: argparse.Namespace) -> str | None:
    """What ``--scenario NAME`` or ``--scenario-file PATH`` selects: the name, the path, or None
    when neither was given (a command's default then applies)."""
    if args.scenario_file is not None:
        return str(args.scenario_file)
    return str(args.scenario) if args.scenario is not None else None


def scenario_from_args(args: argparse.Namespace) -> Scenario:
    """The scenario the arguments of ``add_scenario_arguments`` name (ConfigError if bad)."""
    name_or_path = selected_scenario(args)
    assert name_or_path is not None  # the group is required
    return load_scenario(name_or_path, args.config_dir)


def finite_or_none(value: float) -> float | None:
    """JSON has no inf/NaN: report them as null."""
    return value if math.isfinite(value) else None
