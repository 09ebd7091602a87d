"""``cukekin ik -`` and ``cukekin ik --file F``: one target per line, one result per line.

The input is read line by line, never whole: a line longer than
:data:`MAX_LINE` characters is a bad line (its first :data:`ECHO` characters
are echoed), so a huge line costs no more memory than a short one. A bad line
does not drop the batch: the good lines are solved and printed, each bad one
is reported on stderr by its line number (the first :data:`MAX_REPORTED` of
them), and the exit code is 2.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import TextIO

import numpy as np

from .. import IK_BRANCHES, IKStatus
from ._common import dump, make_arm
from ._units import CliError, Units, decimal, number

__all__ = ["ECHO", "MAX_LINE", "MAX_REPORTED", "Targets", "parse_targets", "run_batch"]

MAX_LINE = 1024
"""The longest target line read [characters]; a longer one is reported as bad."""
ECHO = 60
"""How many characters of a bad line its error echoes."""
MAX_REPORTED = 20
"""How many bad lines are reported one by one; the rest are counted."""

_SEPARATOR = re.compile(r"[,\s]+", re.ASCII)


@dataclass
class Targets:
    """What a batch's lines hold: the good targets by line, and the bad lines' errors.

    Attributes:
        lines: Line number of each target.
        values: The targets, in the input's length unit.
        errors: ``(line, message)`` of each bad line.
    """

    lines: list[int] = field(default_factory=list)
    values: list[list[float]] = field(default_factory=list)
    errors: list[tuple[int, str]] = field(default_factory=list)


def _echo(text: str) -> str:
    """The start of ``text`` for a message, marked when cut."""
    text = text.strip()
    return repr(text) if len(text) <= ECHO else f"{text[:ECHO]!r}..."


def _lines(stream: TextIO) -> Iterator[tuple[str, bool]]:
    """Each line of ``stream`` (at most ``MAX_LINE + 1`` characters) and whether it was longer."""
    while True:
        raw = stream.readline(MAX_LINE + 1)
        if not raw:
            return
        if len(raw) <= MAX_LINE or raw.endswith("\n"):
            yield raw, False
            continue
        rest = raw
        while rest and not rest.endswith("\n"):  # skip the rest of the line, unkept
            rest = stream.readline(MAX_LINE + 1)
        yield raw, True


def parse_targets(stream: TextIO, source: str, units: Units) -> Targets:
    """The targets of ``stream``: x y z per line, spaces or commas, ``#`` comments.

    Args:
        stream: The text to read, line by line.
        source: Its name for messages (``stdin`` or the file's path).
        units: The active unit system (for messages).

    Raises:
        CliError: the stream is not text.
    """
    found = Targets()
    expected = (
        f"expected x y z [{units.length}], three finite numbers separated by spaces or commas"
    )
    try:
        for n, (raw, too_long) in enumerate(_lines(stream), 1):
            if too_long:
                message = f"longer than {MAX_LINE} characters (the cap), starting {_echo(raw)}"
                found.errors.append((n, f"{source} line {n}: {message}"))
                continue
            body = raw.split("#", 1)[0].strip().strip(",")
            if not body:
                continue
            fields = _SEPARATOR.split(body)
            bad = _bad_field(fields, units)
            if bad is not None:
                found.errors.append((n, f"{source} line {n}: {bad}"))
                continue
            if len(fields) != 3:
                found.errors.append((n, f"{source} line {n}: {expected}, got {_echo(raw)}"))
                continue
            values = [decimal(v) for v in fields]
            found.lines.append(n)
            found.values.append(values)
    except UnicodeDecodeError:
        raise CliError(f"{source}: not text (expected UTF-8 lines of x y z)") from None
    if not found.values and not found.errors:
        raise CliError(f"{source}: no target (one x y z [{units.length}] per line)")
    return found


def _bad_field(fields: list[str], units: Units) -> str | None:
    """What is wrong with the first of ``fields`` that is no finite ASCII decimal number."""
    for k, text in enumerate(fields[:3]):
        try:
            value = decimal(text)
        except ValueError:
            value = math.nan
            what = "an ASCII decimal number"
        else:
            what = "a finite number"
        if not math.isfinite(value):
            return (
                f"field {k + 1} ({'xyz'[k]}): expected {what} [{units.length}], got {_echo(text)}"
            )
    return None


def _read(args: argparse.Namespace, units: Units) -> Targets:
    if args.file is None:
        return parse_targets(sys.stdin, "stdin", units)
    try:
        with open(args.file, encoding="utf-8") as stream:
            return parse_targets(stream, args.file, units)
    except OSError as error:
        raise CliError(f"cannot read {args.file}: {error.strerror or error}") from None


def _report(errors: list[tuple[int, str]]) -> None:
    """The bad lines on stderr, one by one up to ``MAX_REPORTED``."""
    for _, message in errors[:MAX_REPORTED]:
        print(f"cukekin ik: error: {message}", file=sys.stderr)
    if len(errors) > MAX_REPORTED:
        more = len(errors) - MAX_REPORTED
        print(f"cukekin ik: error: {more} more bad lines not shown", file=sys.stderr)


Record = tuple[int, str | dict[str, object]]
"""One output record: its line number, and a CSV line or a JSON document."""


def _rows(args: argparse.Namespace, units: Units, found: Targets) -> tuple[list[Record], bool]:
    """The output records by line number, and whether every target has a solution."""
    arm = make_arm(args, units)
    n_joints = arm.n
    pitch = args.pitch / units.radian
    points = np.array(found.values).reshape(-1, 3) / units.metre
    branches = len(IK_BRANCHES) if args.all else 1
    solution = arm.ik_all(points, pitch=pitch) if args.all else arm.ik(points, pitch=pitch)
    codes = np.asarray(solution.status).reshape(-1, branches)
    q_all = np.asarray(solution.q).reshape(-1, branches, n_joints) * units.radian
    every = bool((codes <= IKStatus.SINGULAR).any(axis=1).all())
    records: list[Record] = []
    for n, target, row_codes, row_q in zip(found.lines, found.values, codes, q_all, strict=True):
        statuses = [IKStatus(int(code)) for code in row_codes]
        solved = [
            q if s <= IKStatus.SINGULAR else None for s, q in zip(statuses, row_q, strict=True)
        ]
        if args.json:
            document: dict[str, object] = {"line": n, "target": target}
            if args.all:
                document["branches"] = [
                    {"branch": list(b), "status": s.name, "q": q}
                    for b, s, q in zip(IK_BRANCHES, statuses, solved, strict=True)
                ]
            else:
                document |= {"status": statuses[0].name, "q": solved[0]}
            document["units"] = {"target": units.length, "q": units.angle}
            records.append((n, document))
            continue
        xyz = [str(n), *(number(v) for v in target)]
        for k, (status, q) in enumerate(zip(statuses, solved, strict=True)):
            angles = [""] * n_joints if q is None else [units.fmt(float(v)) for v in q]
            branch = [f"{b:+d}" for b in IK_BRANCHES[k]] if args.all else []
            records.append((n, ",".join([*xyz, *branch, status.name, *angles])))
    return records, every


def _header(args: argparse.Namespace, units: Units) -> list[str]:
    """The CSV's header and units lines."""
    joints = list(make_arm(args, units).joint_names)
    branch = ["waist_branch", "elbow_branch"] if args.all else []
    blank = [""] * len(branch)
    return [
        ",".join(["line", "x", "y", "z", *branch, "status", *joints]),
        ",".join(["", *[units.length] * 3, *blank, "", *[units.angle] * len(joints)]),
    ]


def run_batch(args: argparse.Namespace, units: Units) -> int:
    """Solve every good line; exit 0 if all are solved, 1 if some are not, 2 if a line is bad.

    With ``--all`` each target gets one output line per IK branch; it counts
    as solved if any branch is.
    """
    found = _read(args, units)
    records, every = _rows(args, units, found) if found.values else ([], True)
    if args.json:
        bad: list[Record] = [
            (n, {"line": n, "status": "INVALID_ARGUMENT", "message": message})
            for n, message in found.errors
        ]
        for _, document in sorted(records + bad, key=lambda item: item[0]):
            dump(document)
    elif records:
        lines = [*_header(args, units), *(str(text) for _, text in records)]
        sys.stdout.write("\n".join(lines) + "\n")
    _report(found.errors)
    if found.errors:
        return 2
    return 0 if every else 1
