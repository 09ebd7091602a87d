"""The argument parser of ``cukekin``: units and defaults in the active unit system."""

from __future__ import annotations

import argparse
import math
from importlib.metadata import PackageNotFoundError, version
from typing import NoReturn

from .. import CAN_PERIOD, CucumberArm
from ._batch import MAX_LINE
from ._servo import add_servo_parser
from ._units import ANGLE_UNITS, LENGTH_UNITS, CliError, Units, decimal, number

__all__ = ["build_parser", "finite", "port", "positive"]

DESCRIPTION = (
    "Kinematics, inverse kinematics and cycloidal planning of the 4-DOF cucumber-harvesting "
    "arm of Zhang et al. (2009). Lengths in mm and angles in deg, or in m and rad with --si; "
    "--length-unit and --angle-unit set one of them (degrees with metres)."
)
EPILOG = (
    "Exit codes: 0 done; 1 a valid question whose answer is no (an unreachable target); "
    "2 bad input. Run 'cukekin COMMAND --help' (add --si for SI units) for a command's options."
)


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error as a :class:`CliError`, never a usage dump."""

    def error(self, message: str) -> NoReturn:
        raise CliError(message)


def finite(text: str) -> float:
    """A finite number from the command line (argparse ``type``)."""
    try:
        value = decimal(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected an ASCII decimal number, got {text!r}"
        ) from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def positive(text: str) -> float:
    """A finite number > 0 from the command line (argparse ``type``)."""
    value = finite(text)
    if not value > 0.0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
    return value


def port(text: str) -> int:
    """A TCP port 0..65535 from the command line (argparse ``type``)."""
    if not (text.isascii() and text.isdigit()) or len(text) > 5:
        raise argparse.ArgumentTypeError(f"expected a port number (ASCII digits), got {text!r}")
    value = int(text)
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"expected a port from 0 to 65535, got {text!r}")
    return value


def _version() -> str:
    try:
        return version("cukekin")
    except PackageNotFoundError:  # pragma: no cover - run from a bare source tree
        return "unknown"


def _common(
    parser: argparse.ArgumentParser, units: Units, arm: CucumberArm, json: bool = True
) -> None:
    """``--si``, the unit options, ``--json`` (unless the output is a document) and the lengths."""
    parser.add_argument(
        "--si", action="store_true", help="lengths in m and angles in rad (default: mm and deg)"
    )
    parser.add_argument(
        "--length-unit",
        choices=LENGTH_UNITS,
        help="lengths in this unit, whatever --si says (e.g. m with degrees)",
    )
    parser.add_argument(
        "--angle-unit",
        choices=ANGLE_UNITS,
        help="angles in this unit, whatever --si says (e.g. deg with metres)",
    )
    if json:
        parser.add_argument(
            "--json",
            action="store_true",
            help="JSON output; a failure prints a JSON object with status and message",
        )
    for name, default in zip(("l1", "l2", "l3", "l4"), arm.lengths, strict=True):
        parser.add_argument(
            f"--{name}",
            type=positive,
            metavar="LENGTH",
            help=f"link length {name} [{units.length}] (default {number(default * units.metre)})",
        )


def build_parser(units: Units) -> argparse.ArgumentParser:
    """The argument parser of ``cukekin``, its help in ``units``."""
    arm = CucumberArm()
    joints = tuple(name.upper() for name in arm.joint_names)
    angle, length = units.angle, units.length
    parser = _Parser(prog="cukekin", description=DESCRIPTION, epilog=EPILOG)
    parser.add_argument("--version", action="version", version=f"cukekin {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    urdf = sub.add_parser("urdf", help="write the arm's URDF", description="Write the URDF.")
    _common(urdf, units, arm, json=False)
    urdf.add_argument("--output", "-o", metavar="FILE", help="file to write (default: stdout)")

    fk = sub.add_parser(
        "fk", help="tool position of joint angles", description="Tool position of joint angles."
    )
    _common(fk, units, arm)
    for joint, metavar in zip(arm.joint_names, joints, strict=True):
        fk.add_argument(joint, type=finite, metavar=metavar, help=f"{joint} angle [{angle}]")

    ik = sub.add_parser(
        "ik",
        help="joint angles of tool positions",
        usage=(
            "cukekin ik [options] X Y Z\n"
            "       cukekin ik [options] -            (targets from stdin)\n"
            "       cukekin ik [options] --file FILE"
        ),
        description=(
            f"Joint angles [{angle}] of a tool position X Y Z [{length}] in the base frame. "
            "With '-' or --file, one target per line (x y z, separated by spaces or commas; "
            "'#' starts a comment): one output line per target with its status (CSV with a "
            "header and a units line, or JSON lines with --json; with --all one line per IK "
            f"branch). Lines are read one at a time, each at most {MAX_LINE} characters; a bad "
            "line is "
            "reported on stderr by its number and the others are still solved. Exit 0 if all "
            "are solved, 1 if some are unreachable, 2 if a line is bad."
        ),
    )
    _common(ik, units, arm)
    ik.add_argument(
        "target", nargs="*", metavar="X Y Z", help=f"tool position [{length}], or '-' for stdin"
    )
    ik.add_argument("--file", "-f", metavar="FILE", help="read the targets from FILE")
    ik.add_argument(
        "--pitch",
        type=finite,
        default=0.0,
        metavar="ANGLE",
        help=f"wrist pitch theta2+theta3+theta4 [{angle}] (default 0: tool horizontal)",
    )
    ik.add_argument(
        "--all", action="store_true", help="every IK branch with its status (also for a batch)"
    )

    plan = sub.add_parser(
        "plan",
        help="a cycloidal move or the harvest cycle, sampled on the 10 ms clock",
        description=(
            "A cycloidal move from --start (default: the harvest cycle's home) to --goal (or "
            "--goal-xyz, solved by IK), or the demo's harvest cycle (--cycle, from --start if "
            "given), as CSV (a header of joint "
            "names, a units line, one row per sample) or JSON."
        ),
    )
    _common(plan, units, arm)
    plan.add_argument(
        "--start",
        type=finite,
        nargs=4,
        metavar=joints,
        help=f"start angles [{angle}] (default: the harvest cycle's home, what --cycle starts at)",
    )
    plan.add_argument("--goal", type=finite, nargs=4, metavar=joints, help=f"goal angles [{angle}]")
    plan.add_argument(
        "--goal-xyz",
        type=finite,
        nargs=3,
        metavar=("X", "Y", "Z"),
        help=f"goal tool position [{length}], solved by IK",
    )
    plan.add_argument("--cycle", action="store_true", help="the demo's harvest cycle")
    plan.add_argument(
        "--scene",
        metavar="FILE",
        help=(
            "obstacles (a cukekin scene JSON file, in m): the move or the cycle is planned "
            "around them and checked between its samples"
        ),
    )
    plan.add_argument(
        "--touch",
        action="append",
        default=[],
        metavar="NAME",
        help=(
            "an obstacle of --scene the gripper may touch at the goal (the fruit it grasps; "
            "with --cycle at the grasp and the cut); repeat for several"
        ),
    )
    plan.add_argument(
        "--law",
        choices=("cycloid", "time-optimal"),
        default="cycloid",
        help=(
            "time law: the paper's cycloid (default) or the fastest within the limits "
            "(every joint on its time-optimal profile, jerk-limited with --jmax)"
        ),
    )
    plan.add_argument(
        "--jmax",
        type=positive,
        metavar="JERK",
        help=f"joint jerk limit [{angle}/s^3], every joint, with --law time-optimal (default none)",
    )
    plan.add_argument(
        "--duration",
        type=positive,
        metavar="SECONDS",
        help="move duration [s] (default: the shortest within the limits)",
    )
    plan.add_argument(
        "--vmax",
        type=positive,
        metavar="SPEED",
        help=(
            f"joint velocity limit [{angle}/s], every joint "
            f"(default: the arm's, {units.speed_text(arm.velocity_limit)})"
        ),
    )
    plan.add_argument(
        "--amax",
        type=positive,
        metavar="ACCEL",
        help=(
            f"joint acceleration limit [{angle}/s^2], every joint "
            f"(default: the arm's, {units.speed_text(arm.acceleration_limit, '^2')})"
        ),
    )
    plan.add_argument(
        "--period",
        type=positive,
        default=CAN_PERIOD,
        metavar="SECONDS",
        help=f"sample period [s] (default {number(CAN_PERIOD)}, the CAN set-point period)",
    )

    calib = sub.add_parser(
        "calibrate",
        help="fit the arm to measured tool positions; write the calibrated URDF",
        description=(
            f"Calibrate from a CSV of measurements: a header of the joint names then x, y, z, "
            f"one row per measurement of the encoder angles [{angle}] and the tool position the "
            f"instrument read [{length}], in its own frame; a unit in the header ('x [m]', "
            "'waist [rad]') is the one read for its column. Prints the identified parameters "
            "with their standard errors and the RMS error before and after, and writes the "
            "calibrated URDF."
        ),
    )
    _common(calib, units, arm)
    calib.add_argument("measurements", metavar="FILE", help="the measurements (CSV)")
    calib.add_argument(
        "--compliance",
        action="store_true",
        help="also identify each joint's compliance under gravity",
    )
    calib.add_argument(
        "--urdf",
        metavar="FILE",
        help="calibrated URDF to write (default: OUTPUT/NAME_calibrated.urdf, NAME the CSV's)",
    )
    calib.add_argument(
        "--output",
        metavar="FOLDER",
        help="folder of the default URDF (default: the current folder, never the CSV's)",
    )
    calib.add_argument("--save", metavar="FILE", help="also write the whole calibration (JSON)")

    demo = sub.add_parser(
        "demo",
        help="the paper's system end to end on a virtual CAN bus",
        description="The paper's system end to end: IK, planning, CAN streaming, a table.",
    )
    demo.add_argument(
        "--figure", default="cukekin_demo.png", metavar="FILE", help="figure to write (PNG)"
    )
    demo.add_argument("--no-figure", action="store_true", help="write no figure")
    demo.add_argument(
        "--view", action="store_true", help="then open the harvest cycle in the 3-D viewer"
    )
    demo.add_argument("--port", type=port, default=8080, help="the viewer's port (default 8080)")

    view = sub.add_parser(
        "view",
        help="the harvest cycle in a 3-D viewer in the browser, or as one HTML page",
        description=(
            "Serve the demo harvest cycle (the plant, the target fruit, the approach and the "
            "retreat), animated, to a browser at http://HOST:PORT until Ctrl-C; or, with "
            "--html, write it as one self-contained page that plays offline. Over SSH: "
            "ssh -L 8080:localhost:8080 HOST, then open http://localhost:8080."
        ),
    )
    view.add_argument("--port", type=port, default=8080, help="TCP port (default 8080; 0: any)")
    view.add_argument(
        "--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)"
    )
    view.add_argument("--no-open", action="store_true", help="do not open a browser")
    view.add_argument("--html", metavar="FILE", help="write a self-contained HTML page instead")
    view.add_argument(
        "--trajectory",
        metavar="FILE",
        help=(
            "play this trajectory of the cucumber arm (a CSV as `cukekin plan` writes it, or "
            "an .npz of Trajectory.save) instead of the demo cycle"
        ),
    )
    scene = "obstacles and targets (JSON) instead of the demo plant; see docs/viewer.md"
    view.add_argument("--scene", metavar="FILE", help=scene)

    add_servo_parser(sub, units)
    row = sub.add_parser(
        "row",
        help="where the vehicle stops along a plant row, what it picks there, in what order",
        description=(
            f"Plan a plant row's harvest from a rail: read the fruit (a CSV with a header of "
            f"x, y, z [{length}], optionally name (the fruit's obstacle in --scene) and dx, dy, dz "
            "(an approach direction)), check which candidate stop reaches which fruit (IK within "
            "the limits, a straight approach and retreat free of the scene), choose the stops "
            "(the least total time, or the fewest stops), order each stop's fruit, print the "
            "plan and write it as JSON. The greenhouse frame is the scene's. Exit 0 if every "
            "fruit is picked, 1 if some cannot be (each listed with its reason), 2 on bad input."
        ),
    )
    _common(row, units, arm)
    row.add_argument("fruit", metavar="FRUIT", help=f"the fruit (CSV, positions in {length})")
    row.add_argument(
        "--scene", metavar="FILE", help="the plant's obstacles (a cukekin scene JSON file, in m)"
    )
    row.add_argument(
        "--rail",
        type=finite,
        nargs="+",
        required=True,
        metavar="X Y Z",
        help=f"the rail's polyline, two or more points X Y Z [{length}] in the greenhouse frame",
    )
    row.add_argument(
        "--output",
        "-o",
        default="row_plan.json",
        metavar="FILE",
        help="the plan to write (JSON; default row_plan.json in the current folder)",
    )
    row.add_argument(
        "--objective",
        choices=("time", "stops"),
        default="time",
        help="least total time (default) or fewest stops",
    )
    row.add_argument(
        "--method",
        choices=("auto", "exact", "greedy"),
        default="auto",
        help="exact (HiGHS, needs scipy: the rail extra), greedy, or auto (default)",
    )
    row.add_argument(
        "--spacing",
        type=positive,
        default=0.25 * units.metre,
        metavar="LENGTH",
        help=f"candidate stops' spacing [{length}] (default {number(0.25 * units.metre)})",
    )
    row.add_argument(
        "--approach",
        type=positive,
        default=0.1 * units.metre,
        metavar="LENGTH",
        help=f"approach and retreat line [{length}] (default {number(0.1 * units.metre)})",
    )
    row.add_argument(
        "--margin",
        type=finite,
        default=0.0,
        metavar="LENGTH",
        help=f"clearance the checks keep [{length}] (default 0)",
    )
    row.add_argument(
        "--speed",
        type=positive,
        default=0.3 * units.metre,
        metavar="SPEED",
        help=f"vehicle speed [{length}/s] (default {number(0.3 * units.metre)})",
    )
    row.add_argument(
        "--stop-time",
        type=finite,
        default=3.0,
        metavar="SECONDS",
        help="cost of one stop [s]: brake, settle, start (default 3)",
    )
    row.add_argument(
        "--check",
        action="store_true",
        help="also plan every stop's cycle on the 10 ms clock and check each sample against "
        "the scene (exit 1 if one collides)",
    )
    row.add_argument(
        "--law",
        choices=("time-optimal", "cycloid"),
        default="time-optimal",
        help="time law of the arm's moves (default time-optimal)",
    )

    bench = sub.add_parser(
        "bench",
        help="quick throughput figures with their baselines",
        description="Quick throughput figures, each beside its baseline.",
    )
    bench.add_argument("--json", action="store_true", help="JSON output")
    return parser
