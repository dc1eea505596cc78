"""The ``auv-dock`` command: plan, verify and simulate AUV docking.

Each sub-command lives in ``auv_dock_sim.commands.<name>``. Exit status: 0 success, 1 the solver
(or the mission) failed, 2 bad input (one-line message, no traceback).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from auv_dock_guidance.core.config import ConfigError

from .commands import COMMAND_MODULES
from .commands.common import EXIT_BAD_INPUT


class _Parser(argparse.ArgumentParser):
    """argparse with the project's one-line errors and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="auv-dock", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__package__}.commands.{name}").register(sub)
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
