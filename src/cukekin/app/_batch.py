"""``cukekin ik -`` and ``cukekin ik --file F``: one target per line, one result per line."""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

import numpy as np

from .. import IKStatus
from ._common import dump, make_arm
from ._units import CliError, Units, number

__all__ = ["parse_targets", "run_batch"]

_SEPARATOR = re.compile(r"[,\s]+")


def parse_targets(text: str, source: str, units: Units) -> tuple[list[int], list[list[float]]]:
    """Line numbers and targets of ``text``: x y z per line, spaces or commas, ``#`` comments.

    Raises:
        CliError: a line is not three finite numbers, or there is no target.
    """
    lines, targets = [], []
    for n, raw in enumerate(text.splitlines(), 1):
        body = raw.split("#", 1)[0].strip().strip(",")
        if not body:
            continue
        fields = _SEPARATOR.split(body)
        try:
            values = [float(v) for v in fields]
        except ValueError:
            values = []
        if len(values) != 3 or not all(math.isfinite(v) for v in values):
            raise CliError(
                f"{source} line {n}: expected x y z [{units.length}], three finite numbers "
                f"separated by spaces or commas, got {raw.strip()!r}"
            )
        lines.append(n)
        targets.append(values)
    if not targets:
        raise CliError(f"{source}: no target (one x y z [{units.length}] per line)")
    return lines, targets


def _read(args: argparse.Namespace) -> tuple[str, str]:
    if args.file is None:
        return sys.stdin.read(), "stdin"
    try:
        return Path(args.file).read_text(), args.file
    except (OSError, UnicodeDecodeError) as error:
        reason = getattr(error, "strerror", None) or "not a text file"
        raise CliError(f"cannot read {args.file}: {reason}") from None


def run_batch(args: argparse.Namespace, units: Units) -> int:
    """Solve every target read; exit 0 if all are solved, 1 if some are not."""
    text, source = _read(args)
    lines, targets = parse_targets(text, source, units)
    arm = make_arm(args, units)
    solution = arm.ik(np.array(targets) / units.metre, pitch=args.pitch / units.radian)
    joints = list(arm.joint_names)
    q_all = solution.q * units.radian
    out = []
    if not args.json:
        out.append(",".join(["line", "x", "y", "z", "status", *joints]))
        out.append(",".join(["", *[units.length] * 3, "", *[units.angle] * len(joints)]))
    names = {"target": units.length, "q": units.angle}
    for n, target, code, q in zip(lines, targets, solution.status, q_all, strict=True):
        status = IKStatus(int(code))
        solved = status <= IKStatus.SINGULAR
        if args.json:
            dump(
                {
                    "line": n,
                    "target": target,
                    "status": status.name,
                    "q": q if solved else None,
                    "units": names,
                }
            )
            continue
        angles = [units.fmt(float(v)) for v in q] if solved else [""] * len(joints)
        out.append(",".join([str(n), *(number(v) for v in target), status.name, *angles]))
    if out:
        sys.stdout.write("\n".join(out) + "\n")
    return 0 if solution.all_ok else 1
