"""``cukekin plan``: a cycloidal move or the harvest cycle, within the arm's limits."""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from typing import Literal

import numpy as np

from .. import (
    CollisionChecker,
    CucumberArm,
    CukekinError,
    IKStatus,
    InvalidArgumentError,
    PlanningFailed,
    Scene,
    Trajectory,
    UnreachableTarget,
    Waypoint,
    min_duration,
    plan_cycle,
    sampled_cycloidal,
)
from ._common import dump, make_arm, require_within, unreachable
from ._units import CliError, Units, number
from .demo_cycle import HOME as DEFAULT_START
from .demo_cycle import ROW_HOME, demo_waypoints

__all__ = ["HOMES", "MAX_MOVE", "MIN_PERIOD", "cmd_plan", "shortest_duration"]

MAX_MOVE = 86_400.0
"""[s] Limits under which a move across the whole joint range takes longer (a day) are
refused: they are a unit mistake, not a plan."""
MIN_PERIOD = 1e-6
"""[s] The shortest sample period (a microsecond; the CAN set-point period is 10 ms)."""


def _limits(arm: CucumberArm, units: Units, args: argparse.Namespace) -> str:
    """The limits in force, as the user typed them or as the arm has them."""
    a = units.angle
    vmax = units.speed_text(arm.velocity_limit)
    amax = units.speed_text(arm.acceleration_limit, "^2")
    if args.vmax is not None:
        vmax = f"{number(args.vmax)} {a}/s"
    if args.amax is not None:
        amax = f"{number(args.amax)} {a}/s^2"
    return f"vmax {vmax}, amax {amax}"


def _check_usable(arm: CucumberArm, units: Units, args: argparse.Namespace) -> None:
    """Refuse limits so low that the planner's clock would overflow."""
    with np.errstate(over="ignore", divide="ignore"):  # a denormal limit: an infinite move
        full = shortest_duration(arm, arm.lower, arm.upper)
    if not full <= MAX_MOVE:
        raise CliError(
            f"--vmax/--amax: limits too low ({_limits(arm, units, args)}): a move across the joint "
            f"range would take {number(full)} s, more than {number(MAX_MOVE)} s"
        )


def shortest_duration(arm: CucumberArm, start: np.ndarray, goal: np.ndarray) -> float:
    """[s] The shortest cycloidal move from ``start`` to ``goal`` within the arm's limits."""
    return float(min_duration(start, goal, arm.velocity_limit, arm.acceleration_limit))


HOMES = (DEFAULT_START, ROW_HOME)
"""[rad] The homes a plan without ``--start`` may start from, the first free one of the scene:
the demo cycle's, then the one parked along a plant row (the demo's home reaches into a row)."""


def _start(
    args: argparse.Namespace, units: Units, arm: CucumberArm, checker: CollisionChecker | None
) -> np.ndarray:
    """[rad] ``--start``, or the first home free of the scene (what ``--cycle`` starts from)."""
    if args.start is not None:
        start: np.ndarray = np.array(args.start, dtype=float) / units.radian
        require_within(arm, start.tolist(), "start", units)
        if checker is not None:
            report = checker.check_path(start[None, :])
            if not report.ok:
                raise CliError(
                    f"--start collides with the scene ({' and '.join(report.pair or ())}): "
                    "pass a start free of it",
                    1,
                    "COLLISION",
                )
        return start
    if checker is None:
        return np.array(DEFAULT_START)
    pairs = []
    for home in HOMES:
        report = checker.check_path(np.array(home)[None, :])
        if report.ok:
            return np.array(home)
        pairs.append(" and ".join(report.pair or ()))
    raise CliError(
        "--scene: every home collides with the scene "
        f"({'; '.join(pairs)}): pass --start, a configuration free of it",
        1,
        "COLLISION",
    )


def _jmax(args: argparse.Namespace, units: Units) -> float | None:
    """[rad/s^3] ``--jmax``, refused without ``--law time-optimal`` (a cycloid has none)."""
    if args.jmax is None:
        return None
    if args.law != "time-optimal":
        raise CliError("--jmax: limits the jerk of --law time-optimal only (add it)")
    return float(args.jmax) / units.radian


def _touches(args: argparse.Namespace, checker: CollisionChecker | None) -> tuple[str, ...]:
    """``--touch`` names, each an obstacle of ``--scene``."""
    names = tuple(dict.fromkeys(args.touch))
    if not names:
        return ()
    if checker is None:
        raise CliError("--touch: names an obstacle of --scene (give one)")
    known = checker.scene.names
    for name in names:
        if name not in known:
            raise CliError(
                f"--touch: {name!r} is not an obstacle of the scene; its names: "
                f"{', '.join(sorted(known)) or 'none'}"
            )
    return names


def _move(args: argparse.Namespace, arm: CucumberArm, units: Units) -> Trajectory:
    if (args.goal is None) == (args.goal_xyz is None):
        raise CliError("plan needs one of --goal, --goal-xyz (or --cycle)")
    checker = _checker(args, arm)
    touches = _touches(args, checker)
    jmax = _jmax(args, units)
    start = _start(args, units, arm, checker)
    if args.goal is not None:
        goal = np.array(args.goal) / units.radian
        require_within(arm, goal.tolist(), "goal", units)
    else:
        solution = arm.ik(np.array(args.goal_xyz) / units.metre, q_near=start)
        if not solution.all_ok:
            status = IKStatus(int(solution.status)).name
            raise CliError(unreachable(arm, solution, units), 1, status)
        goal = np.asarray(solution.q)
    duration = args.duration
    if args.law == "cycloid":
        shortest = shortest_duration(arm, start, goal)
        if duration is None:
            duration = max(shortest, args.period)
        elif duration < shortest * (1.0 - 1e-12):
            allowed = math.ceil(shortest * 1e3) / 1e3
            raise CliError(
                f"--duration: {number(duration)} s is too short for the limits "
                f"({_limits(arm, units, args)}): the shortest allowed is {number(allowed)} s"
            )
        if checker is None:
            return sampled_cycloidal(start, goal, duration, args.period, arm=arm)
    # What the API plans: plan_cycle's joint move (around the scene, what --touch allows).
    waypoints = [
        Waypoint("start", q=tuple(start.tolist())),
        Waypoint("goal", q=tuple(goal.tolist()), duration=duration, touches=touches),
    ]
    return _planned(arm, waypoints, args, units, checker, jmax, "the move")


def _planned(
    arm: CucumberArm,
    waypoints: list[Waypoint],
    args: argparse.Namespace,
    units: Units,
    checker: CollisionChecker | None,
    jmax: float | None,
    what: str,
) -> Trajectory:
    """plan_cycle with the command line's limits, law and scene; its errors in the user's terms."""
    try:
        cycle = plan_cycle(
            arm,
            waypoints,
            period=args.period,
            vmax=arm.velocity_limit,
            amax=arm.acceleration_limit,
            law=args.law,
            jmax=jmax,
            checker=checker,
        )
    except PlanningFailed as error:
        raise CliError(f"{what}: {error}", 1, "COLLISION") from None
    except UnreachableTarget as error:  # a Cartesian waypoint, told in the user's units
        solution = arm.ik(np.array(error.target))
        status = IKStatus(int(solution.status)).name
        raise CliError(f"{what}: {unreachable(arm, solution, units)}", 1, status) from None
    except InvalidArgumentError as error:  # a duration too short for the law, say
        raise CliError(f"{what}: {error}") from None
    return cycle.trajectory


def _checker(args: argparse.Namespace, arm: CucumberArm) -> CollisionChecker | None:
    """The checker of ``--scene FILE``, or None without it."""
    if args.scene is None:
        return None
    try:
        return CollisionChecker(arm, Scene.load(args.scene))
    except CukekinError as error:
        raise CliError(f"--scene: {error}") from None


def _cycle(args: argparse.Namespace, arm: CucumberArm, units: Units) -> Trajectory:
    if args.goal is not None or args.goal_xyz is not None or args.duration is not None:
        raise CliError(
            "--cycle plans its own goals and durations: drop --goal, --goal-xyz and --duration"
        )
    checker = _checker(args, arm)
    touches = _touches(args, checker)
    jmax = _jmax(args, units)
    start = tuple(_start(args, units, arm, checker).tolist())
    waypoints = [
        dataclasses.replace(w, touches=w.touches + touches) if w.position is not None else w
        for w in demo_waypoints()
    ]
    waypoints[0] = Waypoint("start" if args.start is not None else "home", q=start)
    if args.start is None:  # back to the home it started from
        waypoints[-1] = Waypoint("home", q=start)
    return _planned(arm, waypoints, args, units, checker, jmax, "harvest cycle")


def cmd_plan(args: argparse.Namespace, units: Units) -> int:
    """Plan and print the samples (CSV with a header and a units line, or JSON)."""
    if args.period < MIN_PERIOD:
        raise CliError(
            f"--period: expected at least {number(MIN_PERIOD)} s, got {number(args.period)} s"
        )
    arm = make_arm(args, units)
    _check_usable(arm, units, args)
    traj = _cycle(args, arm, units) if args.cycle else _move(args, arm, units)
    angle: Literal["rad", "deg"] = units.angle
    if args.json:
        columns, unit_row, data = traj.csv_columns(angle)
        dump({"columns": columns, "units": unit_row, "rows": data})
        return 0
    # The one trajectory CSV writer: `Trajectory.load` reads this output back.
    traj.write_csv(sys.stdout, angle=angle, number=number, waypoints=False)
    return 0
