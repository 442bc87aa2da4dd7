"""The ``prp3`` console command (also ``python -m prp3``).

Each subcommand lives in its own module with ``add_parser(subparsers)`` and ``run(args)``.
Exit codes: 0 success, 1 an unexpected internal error, 2 bad usage, bad input or a
failure prp3 names (every :class:`~prp3.errors.Prp3Error`, ``OSError``, ``ValueError``
and a missing optional dependency, printed as one line on stderr), 130 Ctrl-C, 143 SIGTERM. ``--debug``
prints the traceback too.
"""

from __future__ import annotations

import argparse
import signal
import sys
import traceback
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from types import FrameType, ModuleType

from .. import __version__
from ..errors import Prp3Error
from . import fuzzy, joints, plan, reproduce, sweep, tune

#: The subcommands, in the order ``--help`` lists them.
COMMANDS: list[ModuleType] = [reproduce, plan, joints, sweep, fuzzy, tune]


class UsageError(Exception):
    """Bad usage or bad input of a subcommand: printed, exit code 2."""


#: Set when the run was stopped by SIGTERM (exit 143), not Ctrl-C (exit 130).
_terminated = False


def interrupted_status() -> int:
    """The exit status of an interrupted run: 143 after SIGTERM, 130 after Ctrl-C."""
    return 143 if _terminated else 130


def _on_sigterm(signum: int, frame: FrameType | None) -> None:
    # Stop like Ctrl-C: long calls in the core see it at their next signal check.
    global _terminated
    _terminated = True
    raise KeyboardInterrupt


@contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    global _terminated
    _terminated = False
    try:
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:  # not the main thread (a test calling main): leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="prp3",
        description="Planning, kinematics and servo simulation of 3-PRP parallel robots with PI and fuzzy-PI control.",
    )
    parser.add_argument("--version", action="version", version=f"prp3 {__version__}")
    parser.add_argument("--debug", action="store_true", help="print the traceback of an error")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in COMMANDS:
        module.add_parser(sub)
    for command in sub.choices.values():
        # Also after the subcommand; SUPPRESS keeps a --debug given before it.
        command.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS)
    return parser


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    with _sigterm_as_interrupt():
        try:
            code = _run(args)
        except KeyboardInterrupt:  # a signal in the instant between the run and the next line
            code = interrupted_status()
    return code


def entry() -> None:
    """The ``prp3`` command: :func:`main`, then exit with its status. Once the run is over
    a late Ctrl-C or SIGTERM is ignored: it must not turn the status into a kill."""
    try:
        code = main()
    except KeyboardInterrupt:
        code = interrupted_status()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    sys.exit(code)


def _run(args: argparse.Namespace) -> int:
    """Run the subcommand; every error a user can act on is one line and status 2."""
    try:
        return int(args.run(args) or 0)
    except KeyboardInterrupt:
        print(f"prp3 {args.command}: interrupted", file=sys.stderr)
        return interrupted_status()
    except MemoryError as exc:
        if args.debug:
            traceback.print_exc()
        print(f"prp3 {args.command}: error: out of memory ({_one_line(exc)})", file=sys.stderr)
        return 2
    except (UsageError, Prp3Error, OSError, ValueError, ImportError) as exc:
        if args.debug:
            traceback.print_exc()
        print(f"prp3 {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except Exception as exc:
        if args.debug:
            traceback.print_exc()
        hint = "" if args.debug else " (rerun with --debug for the traceback)"
        print(f"prp3 {args.command}: internal error: {type(exc).__name__}: {_one_line(exc)}{hint}", file=sys.stderr)
        return 1
