"""The ``cukekin`` command line: operators' units (mm, deg) unless ``--si``."""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from ._analytic_ik import BRANCHES
from ._cucumber import CucumberArm
from ._errors import CukekinError
from ._ik_solution import IKStatus

__all__ = ["main"]


class _Parser(argparse.ArgumentParser):
    """argparse that exits 2 with one line, never a traceback or usage dump."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


def _units(args: argparse.Namespace) -> tuple[float, float]:
    """(metres per length unit, radians per angle unit)."""
    return (1.0, 1.0) if args.si else (1e-3, math.pi / 180.0)


def _arm(args: argparse.Namespace) -> CucumberArm:
    length, _ = _units(args)
    kwargs = {
        k: getattr(args, k) * length
        for k in ("l1", "l2", "l3", "l4")
        if getattr(args, k) is not None
    }
    return CucumberArm(**kwargs)


def _fmt(values: Sequence[float]) -> str:
    return " ".join(f"{v:.2f}" if abs(v) >= 0.005 or v == 0 else f"{v:.2e}" for v in values)


def _cmd_urdf(args: argparse.Namespace) -> int:
    text = _arm(args).urdf
    if args.output:
        Path(args.output).write_text(text)
    else:
        sys.stdout.write(text)
    return 0


def _cmd_fk(args: argparse.Namespace) -> int:
    length, angle = _units(args)
    arm = _arm(args)
    q = np.array(args.angles) * angle
    transform = arm.fk(q)
    position = transform[:3, 3] / length
    if args.json:
        print(
            json.dumps(
                {
                    "position": position.tolist(),
                    "transform": transform.tolist(),
                    "units": "m" if args.si else "mm",
                }
            )
        )
    else:
        print(_fmt(position.tolist()))
    return 0


def _cmd_ik(args: argparse.Namespace) -> int:
    length, angle = _units(args)
    arm = _arm(args)
    target = np.array([args.x, args.y, args.z]) * length
    pitch = args.pitch * angle
    if args.all:
        solution = arm.ik_all(target, pitch=pitch)
        rows = [
            {
                "branch": list(b),
                "status": IKStatus(int(s)).name,
                "q": (np.asarray(q) / angle).tolist(),
            }
            for b, s, q in zip(BRANCHES, solution.status, solution.q, strict=True)
        ]
        if args.json:
            print(json.dumps({"branches": rows, "units": "rad" if args.si else "deg"}))
        else:
            for row in rows:
                q_text = _fmt(row["q"]) if row["status"] in ("OK", "SINGULAR") else "-"
                waist, elbow = row["branch"]
                print(f"waist {waist:+d} elbow {elbow:+d}: {row['status']:<13} {q_text}")
        return 0 if bool(np.any(solution.ok)) else 1
    solution = arm.ik(target, pitch=pitch, strict=True)
    q = (solution.q / angle).tolist()
    if args.json:
        print(
            json.dumps(
                {
                    "q": q,
                    "status": IKStatus(int(solution.status)).name,
                    "residual_m": float(solution.residual),
                    "units": "rad" if args.si else "deg",
                }
            )
        )
    else:
        print(_fmt(q))
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from ._demo import run_demo

    return run_demo(args)


def _add_geometry(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--si", action="store_true", help="lengths in m and angles in rad")
    parser.add_argument("--json", action="store_true", help="machine-readable output")
    for name, default in (("l1", 270.0), ("l2", 284.6), ("l3", 433.0), ("l4", 167.6)):
        parser.add_argument(
            f"--{name}", type=float, default=None, help=f"link length (default {default} mm)"
        )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``cukekin``."""
    parser = _Parser(prog="cukekin", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    urdf = sub.add_parser("urdf", help="write the arm's URDF")
    _add_geometry(urdf)
    urdf.add_argument("--output", "-o", help="file to write (default: stdout)")
    urdf.set_defaults(func=_cmd_urdf)
    fk = sub.add_parser("fk", help="tool position of joint angles")
    _add_geometry(fk)
    fk.add_argument("angles", type=float, nargs=4, metavar="T", help="theta1..theta4")
    fk.set_defaults(func=_cmd_fk)
    ik = sub.add_parser("ik", help="joint angles of a tool position")
    _add_geometry(ik)
    for axis in ("x", "y", "z"):
        ik.add_argument(axis, type=float)
    ik.add_argument("--pitch", type=float, default=0.0, help="theta2+theta3+theta4")
    ik.add_argument("--all", action="store_true", help="every branch with its status")
    ik.set_defaults(func=_cmd_ik)
    demo = sub.add_parser("demo", help="the paper's system end to end")
    _add_geometry(demo)
    demo.set_defaults(func=_cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code: int = args.func(args)
    except CukekinError as exc:
        print(f"cukekin {args.command}: {exc}", file=sys.stderr)
        return 1
    return code


def _entry() -> Any:  # pragma: no cover - console script
    sys.exit(main())
