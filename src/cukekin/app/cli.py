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

from .. import (
    IK_BRANCHES,
    CucumberArm,
    CukekinError,
    IKStatus,
    InvalidArgumentError,
    JointLimitError,
    min_duration,
    sampled_cycloidal,
)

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
    """Two decimals, as the paper prints angles and millimetres ("-0.00" as "0.00")."""
    texts = (f"{v:.2f}" for v in values)
    return " ".join("0.00" if text == "-0.00" else text for text in texts)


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
            for b, s, q in zip(IK_BRANCHES, solution.status, solution.q, strict=True)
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


def _cmd_plan(args: argparse.Namespace) -> int:
    length, angle = _units(args)
    arm = _arm(args)
    vmax, amax = args.vmax * angle, args.amax * angle
    if args.cycle:
        from .. import plan_cycle
        from ._demo_cycle import demo_waypoints

        traj = plan_cycle(
            arm, demo_waypoints(), vmax=vmax, amax=amax, period=args.period
        ).trajectory
    else:
        if args.start is None or (args.goal is None) == (args.goal_xyz is None):
            raise _UsageError("plan needs --start and one of --goal, --goal-xyz (or --cycle)")
        start = arm.require_within_limits(np.array(args.start) * angle, "start")
        if args.goal is not None:
            goal = arm.require_within_limits(np.array(args.goal) * angle, "goal")
        else:
            goal = arm.ik(np.array(args.goal_xyz) * length, q_near=start, strict=True).q
        duration = args.duration
        if duration is None:
            duration = max(float(min_duration(start, goal, vmax, amax)), args.period)
        traj = sampled_cycloidal(start, goal, duration, args.period)
    columns = ["t"] + [f"{k}{j}" for k in ("q", "dq", "ddq") for j in range(1, 5)]
    data = np.column_stack([traj.t, traj.q / angle, traj.dq / angle, traj.ddq / angle])
    if args.json:
        print(
            json.dumps(
                {
                    "columns": columns,
                    "units": "SI" if args.si else "s, deg, deg/s, deg/s^2",
                    "rows": data.tolist(),
                }
            )
        )
    else:
        print(",".join(columns))
        for row in data:
            print(",".join(f"{v:.6g}" for v in row))
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from .demo import run_demo

    return run_demo(None if args.no_figure else args.figure)


def _cmd_bench(args: argparse.Namespace) -> int:
    from .bench import quick_report

    rows = quick_report()
    if args.json:
        print(json.dumps([{"what": w, "value": v, "unit": u} for w, v, u in rows]))
    else:
        for what, value, unit in rows:
            print(f"{what:<45s} {value:10.3g} {unit}")
    return 0


class _UsageError(Exception):
    """A combination of arguments argparse cannot check."""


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
    plan = sub.add_parser("plan", help="a cycloidal move or harvest cycle on the 10 ms clock")
    _add_geometry(plan)
    plan.add_argument("--start", type=float, nargs=4, metavar="T", help="start angles")
    plan.add_argument("--goal", type=float, nargs=4, metavar="T", help="goal angles")
    plan.add_argument(
        "--goal-xyz",
        type=float,
        nargs=3,
        metavar=("X", "Y", "Z"),
        help="goal tool position (solved by IK)",
    )
    plan.add_argument("--cycle", action="store_true", help="the demo's harvest cycle")
    plan.add_argument("--duration", type=float, help="move duration [s] (default: the shortest)")
    plan.add_argument("--vmax", type=float, default=28.6, help="joint speed limit (deg/s)")
    plan.add_argument("--amax", type=float, default=57.3, help="joint acceleration limit (deg/s^2)")
    plan.add_argument("--period", type=float, default=0.01, help="sample period [s]")
    plan.set_defaults(func=_cmd_plan)
    demo = sub.add_parser("demo", help="the paper's system end to end (the main job)")
    demo.add_argument("--figure", default="cukekin_demo.png", help="figure to write")
    demo.add_argument("--no-figure", action="store_true", help="write no figure")
    demo.set_defaults(func=_cmd_demo)
    bench = sub.add_parser("bench", help="quick throughput figures with their baselines")
    bench.add_argument("--json", action="store_true", help="machine-readable output")
    bench.set_defaults(func=_cmd_bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code: int = args.func(args)
    except _UsageError as exc:
        print(f"cukekin {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except (InvalidArgumentError, JointLimitError) as exc:  # a bad or out-of-range argument
        print(f"cukekin {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # e.g. urdf --output into a missing folder
        print(f"cukekin {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except CukekinError as exc:  # a valid question whose answer is no (unreachable, ...)
        print(f"cukekin {args.command}: {exc}", file=sys.stderr)
        return 1
    return code


def _entry() -> Any:  # pragma: no cover - console script
    sys.exit(main())
