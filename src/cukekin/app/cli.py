"""The ``cukekin`` command line: operators' units (mm, deg) unless ``--si`` (m, rad).

``main`` parses, runs one command and turns every failure into one line on
stderr (and a JSON object on stdout under ``--json``) with its exit code:
0 done, 1 a valid question whose answer is no, 2 bad input. The commands live
in ``_commands`` (urdf, fk, ik, demo, bench), ``_batch`` (ik from stdin or a
file), ``_plan``, ``_row``, ``_calibrate``, ``_view`` and ``_servo``; the parser, with
units and defaults in the active unit system, in ``_parser``.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence
from typing import Any

from .. import CukekinError, InvalidArgumentError, JointLimitError
from ._calibrate import cmd_calibrate
from ._commands import cmd_bench, cmd_demo, cmd_fk, cmd_ik, cmd_urdf
from ._common import dump
from ._parser import build_parser
from ._plan import cmd_plan
from ._row import cmd_row
from ._servo import cmd_servo
from ._units import CliError, Units
from ._view import cmd_view

__all__ = ["build_parser", "main"]

COMMANDS: dict[str, Callable[[argparse.Namespace, Units], int]] = {
    "urdf": cmd_urdf,
    "fk": cmd_fk,
    "ik": cmd_ik,
    "plan": cmd_plan,
    "calibrate": cmd_calibrate,
    "demo": cmd_demo,
    "bench": cmd_bench,
    "view": cmd_view,
    "servo": cmd_servo,
    "row": cmd_row,
}


def _quiet_stdout() -> None:
    """After a closed pipe (``cukekin plan | head``): drop what is left, say nothing."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # stdout is not a file (a test's capture)
        pass


def _fail(prefix: str, error: CliError, as_json: bool) -> int:
    word = ": error" if error.code == 2 else ""
    print(f"{prefix}{word}: {error.message}", file=sys.stderr)
    if as_json:
        try:
            dump({"status": error.status, "message": error.message})
        except BrokenPipeError:
            _quiet_stdout()
    return error.code


def _run(parser: argparse.ArgumentParser, argv: list[str], units: Units) -> int:
    try:
        args = parser.parse_args(argv)
    except SystemExit as done:  # --help and --version
        return done.code if isinstance(done.code, int) else 0
    if args.command is None:
        parser.print_help()
        return 0
    try:
        return COMMANDS[args.command](args, units)
    except JointLimitError as error:
        raise CliError(str(error)) from None
    except InvalidArgumentError as error:  # with its subclasses ShapeError, NonFiniteError
        raise CliError(str(error)) from None
    except CukekinError as error:  # a valid question whose answer is no
        raise CliError(str(error), 1, type(error).__name__) from None


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    args = list(sys.argv[1:] if argv is None else argv)
    units = Units.from_argv(args)
    command = next((a for a in args if not a.startswith("-")), None)
    prefix = f"cukekin {command}" if command in COMMANDS else "cukekin"
    as_json = "--json" in args
    parser = build_parser(units)
    if not args:
        parser.print_help()
        return 0
    try:
        code = _run(parser, args, units)
        sys.stdout.flush()
    except CliError as error:
        return _fail(prefix, error, as_json)
    except BrokenPipeError:
        _quiet_stdout()
        return 0
    except KeyboardInterrupt:
        return 130
    return code


def _entry() -> Any:  # pragma: no cover - console script
    sys.exit(main())
