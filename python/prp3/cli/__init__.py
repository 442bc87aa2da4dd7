"""The ``prp3`` console command (also ``python -m prp3``).

Each subcommand lives in its own module with ``add_parser(subparsers)`` and ``run(args)``.
Exit codes: 0 success, 1 failure while running, 2 bad usage or bad input.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from types import ModuleType

from .. import __version__
from ..errors import Prp3Error
from . import fuzzy, joints, plan, reproduce, sweep, tune

#: The subcommands, in the order ``--help`` lists them.
COMMANDS: list[ModuleType] = [reproduce, plan, joints, sweep, fuzzy, tune]


class UsageError(Exception):
    """Bad usage or bad input of a subcommand: printed, exit code 2."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="prp3",
        description="Planning, kinematics and servo simulation of 3-PRP parallel robots with PI and fuzzy-PI control.",
    )
    parser.add_argument("--version", action="version", version=f"prp3 {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in COMMANDS:
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return int(args.run(args) or 0)
    except (UsageError, ValueError) as exc:
        print(f"prp3 {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except Prp3Error as exc:
        print(f"prp3 {args.command}: failed: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"prp3 {args.command}: interrupted", file=sys.stderr)
        return 130
