"""``cukekin urdf``, ``fk``, ``ik``, ``demo`` and ``bench``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from .. import IK_BRANCHES, IKStatus
from ._batch import run_batch
from ._common import dump, make_arm, unreachable
from ._units import CliError, Units, decimal

__all__ = ["cmd_bench", "cmd_demo", "cmd_fk", "cmd_ik", "cmd_urdf"]


def cmd_urdf(args: argparse.Namespace, units: Units) -> int:
    """Write the arm's URDF to ``--output`` or stdout."""
    text = make_arm(args, units).urdf
    if args.output:
        try:
            Path(args.output).write_text(text)
        except OSError as error:
            raise CliError(f"cannot write {args.output}: {error.strerror}", 1, "ERROR") from None
    else:
        sys.stdout.write(text)
    return 0


def cmd_fk(args: argparse.Namespace, units: Units) -> int:
    """Tool position of four joint angles."""
    arm = make_arm(args, units)
    angles = [getattr(args, joint) for joint in arm.joint_names]
    transform = arm.fk(np.array(angles) / units.radian)
    position = transform[:3, 3] * units.metre
    if args.json:
        dump(
            {
                "q": angles,
                "position": position,
                "transform_tool_to_base": transform,
                "units": {
                    "q": units.angle,
                    "position": units.length,
                    "transform_tool_to_base": "m",
                },
            }
        )
    else:
        print(units.row(position))
    return 0


def _parse_target(texts: list[str], units: Units) -> list[float]:
    if len(texts) != 3:
        raise CliError(f"expected a target X Y Z [{units.length}] (3 numbers), '-' or --file")
    values = []
    for axis, text in zip("xyz", texts, strict=True):
        try:
            value = decimal(text)
        except ValueError:
            raise CliError(
                f"{axis}: expected an ASCII decimal number [{units.length}], got {text!r}"
            ) from None
        if not np.isfinite(value):
            raise CliError(f"{axis}: expected a finite number [{units.length}], got {text!r}")
        values.append(value)
    return values


def cmd_ik(args: argparse.Namespace, units: Units) -> int:
    """Joint angles of one target, every branch of it, or a batch from stdin or a file."""
    if args.file is not None or args.target == ["-"]:
        if args.file is not None and args.target:
            raise CliError("give the targets either on the command line or with --file")
        return run_batch(args, units)
    target = _parse_target(args.target, units)
    arm = make_arm(args, units)
    point = np.array(target) / units.metre
    pitch = args.pitch / units.radian
    unit_names = {"target": units.length, "q": units.angle}
    if args.all:
        solution = arm.ik_all(point, pitch=pitch)
        rows = []
        for branch, code, q in zip(IK_BRANCHES, solution.status, solution.q, strict=True):
            status = IKStatus(int(code))
            solved = status <= IKStatus.SINGULAR
            rows.append((branch, status.name, q * units.radian if solved else None))
        if args.json:
            branches = [{"branch": list(b), "status": s, "q": q} for b, s, q in rows]
            dump({"target": target, "branches": branches, "units": unit_names})
        else:
            for (waist, elbow), status_name, q in rows:
                text = "-" if q is None else units.row(q)
                print(f"waist {waist:+d} elbow {elbow:+d}: {status_name:<13} {text}")
        return 0 if bool(np.any(solution.ok)) else 1
    solution = arm.ik(point, pitch=pitch)
    if not solution.all_ok:
        name = IKStatus(int(solution.status)).name
        raise CliError(unreachable(arm, solution, units), 1, name)
    q = solution.q * units.radian
    if args.json:
        dump(
            {
                "target": target,
                "status": IKStatus(int(solution.status)).name,
                "q": q,
                "residual": float(solution.residual) * units.metre,
                "units": unit_names | {"residual": units.length},
            }
        )
    else:
        print(units.row(q))
    return 0


def cmd_demo(args: argparse.Namespace, units: Units) -> int:
    """The paper's system end to end."""
    from ._view import serve_cycle
    from .demo import run_demo

    code = run_demo(None if args.no_figure else args.figure)
    if code == 0 and args.view:
        return serve_cycle(args.port, True, None, "127.0.0.1")
    return code


def cmd_bench(args: argparse.Namespace, units: Units) -> int:
    """Quick throughput figures."""
    from .bench import quick_report

    rows = quick_report()
    if args.json:
        dump([{"what": w, "value": v, "unit": u} for w, v, u in rows])
    else:
        for what, value, unit in rows:
            print(f"{what:<45s} {value:10.3g} {unit}")
    return 0
