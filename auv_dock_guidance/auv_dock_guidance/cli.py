"""The ``auv-dock`` command: plan, verify and simulate AUV docking.

Sub-commands come from the installed packages through the entry-point group ``auv_dock.commands``
(``COMMAND_GROUP``; each package's setup.py): an entry point names a command and its
``register(subparsers)`` function, which adds the command's parser and sets ``handler``
(``args -> exit status``) as a default. auv_dock_guidance registers ``plan`` and ``compare``
(``auv_dock_guidance.commands.<name>``), so an install without the simulator has them;
auv_dock_sim adds its own (``demo``, ``sitl``, ``campaign``, ...). Exit status: 0 success, 1 the
solver (or the mission) failed, 2 bad input (one-line message, no traceback).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterable, Sequence
from importlib.metadata import EntryPoint, entry_points

from .commands.common import EXIT_BAD_INPUT
from .core.config import ConfigError

#: The entry-point group every package registers its ``auv-dock`` sub-commands in.
COMMAND_GROUP = "auv_dock.commands"
#: Help order of the project's commands; another command follows them, by name.
HELP_ORDER = ("demo", "plan", "sitl", "compare", "campaign", "report", "replay", "recover")


class _Parser(argparse.ArgumentParser):
    """argparse with the project's one-line errors and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def ordered_commands(commands: Iterable[EntryPoint]) -> list[EntryPoint]:
    """``commands`` in help order (``HELP_ORDER``, then by name), each name once.

    Raises
    ------
    RuntimeError
        Two entry points give one command name different functions (two packages claim it).
    """
    found: dict[str, EntryPoint] = {}
    for ep in commands:
        other = found.setdefault(ep.name, ep)
        if other.value != ep.value:
            raise RuntimeError(
                f"auv-dock command {ep.name!r} is registered twice: {other.value} and {ep.value}"
            )
    rank = {name: k for k, name in enumerate(HELP_ORDER)}
    return sorted(found.values(), key=lambda ep: (rank.get(ep.name, len(rank)), ep.name))


def installed_commands() -> list[EntryPoint]:
    """The sub-commands the installed packages register (``COMMAND_GROUP``), in help order."""
    return ordered_commands(entry_points(group=COMMAND_GROUP))


def build_parser(commands: Iterable[EntryPoint] | None = None) -> argparse.ArgumentParser:
    """The ``auv-dock`` parser with ``commands`` (default: the installed ones) as sub-commands."""
    parser = _Parser(prog="auv-dock", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for ep in installed_commands() if commands is None else ordered_commands(commands):
        ep.load()(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``auv-dock`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.handler(args))
    except ConfigError as err:  # the loader's message already names the file and key
        print(f"auv-dock: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as err:  # an output or input path the system refuses (--out, --plot, ...)
        where = f"{err.filename}: " if err.filename else ""
        print(f"auv-dock: error: {where}{err.strerror or err}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
