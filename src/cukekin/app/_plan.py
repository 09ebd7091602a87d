"""``cukekin plan``: a cycloidal move or the harvest cycle, within the arm's limits."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Literal

import numpy as np

from .. import (
    CollisionChecker,
    CucumberArm,
    CukekinError,
    IKStatus,
    PlanningFailed,
    Scene,
    Trajectory,
    UnreachableTarget,
    Waypoint,
    min_duration,
    plan_cycle,
    plan_path,
    sampled_cycloidal,
    via_moves,
)
from ._common import dump, make_arm, require_within, unreachable
from ._units import CliError, Units, number
from .demo_cycle import HOME as DEFAULT_START
from .demo_cycle import demo_waypoints

__all__ = ["MAX_MOVE", "MIN_PERIOD", "cmd_plan", "shortest_duration"]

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


def _start(args: argparse.Namespace, units: Units, arm: CucumberArm) -> np.ndarray:
    """[rad] ``--start``, or the harvest cycle's home (what ``--cycle`` starts from)."""
    if args.start is None:
        return np.array(DEFAULT_START)
    start: np.ndarray = np.array(args.start, dtype=float) / units.radian
    require_within(arm, start.tolist(), "start", units)
    return start


def _move(args: argparse.Namespace, arm: CucumberArm, units: Units) -> Trajectory:
    if (args.goal is None) == (args.goal_xyz is None):
        raise CliError("plan needs one of --goal, --goal-xyz (or --cycle)")
    start = _start(args, units, arm)
    if args.goal is not None:
        goal = np.array(args.goal) / units.radian
        require_within(arm, goal.tolist(), "goal", units)
    else:
        solution = arm.ik(np.array(args.goal_xyz) / units.metre, q_near=start)
        if not solution.all_ok:
            status = IKStatus(int(solution.status)).name
            raise CliError(unreachable(arm, solution, units), 1, status)
        goal = np.asarray(solution.q)
    shortest = shortest_duration(arm, start, goal)
    duration = args.duration
    if duration is None:
        duration = max(shortest, args.period)
    elif duration < shortest * (1.0 - 1e-12):
        allowed = math.ceil(shortest * 1e3) / 1e3
        raise CliError(
            f"--duration: {number(duration)} s is too short for the limits "
            f"({_limits(arm, units, args)}): the shortest allowed is {number(allowed)} s"
        )
    checker = _checker(args, arm)
    if checker is not None:
        return _around(checker, start, goal, duration, args.period)
    return sampled_cycloidal(start, goal, duration, args.period, arm=arm)


def _checker(args: argparse.Namespace, arm: CucumberArm) -> CollisionChecker | None:
    """The checker of ``--scene FILE``, or None without it."""
    if args.scene is None:
        return None
    try:
        return CollisionChecker(arm, Scene.load(args.scene))
    except CukekinError as error:
        raise CliError(f"--scene: {error}") from None


def _around(
    checker: CollisionChecker, start: np.ndarray, goal: np.ndarray, duration: float, period: float
) -> Trajectory:
    """The move planned around the scene: the cycloid if its line is free, else a detour."""
    try:
        path = plan_path(checker, start, goal)
    except PlanningFailed as error:
        raise CliError(f"--scene: {error}", 1, "COLLISION") from None
    arm = checker.arm
    if path.shape[0] == 2:
        return sampled_cycloidal(start, goal, duration, period, arm=arm)
    move = via_moves(
        path, vmax=arm.velocity_limit, amax=arm.acceleration_limit, period=period, arm=arm
    )
    report = checker.check(move)
    if not report.ok:
        raise CliError(
            f"--scene: the timed detour collides at t = {number(report.time or 0.0)} s "
            f"({report.pair}); plan it with cukekin.plan_cycle",
            1,
            "COLLISION",
        )
    return move


def _cycle(args: argparse.Namespace, arm: CucumberArm, units: Units) -> Trajectory:
    if args.goal is not None or args.goal_xyz is not None or args.duration is not None:
        raise CliError(
            "--cycle plans its own goals and durations: drop --goal, --goal-xyz and --duration"
        )
    waypoints = demo_waypoints()
    if args.start is not None:
        start = _start(args, units, arm)
        waypoints = [Waypoint("start", q=tuple(start.tolist())), *waypoints[1:]]
    checker = _checker(args, arm)
    try:
        cycle = plan_cycle(
            arm,
            waypoints,
            period=args.period,
            vmax=arm.velocity_limit,
            amax=arm.acceleration_limit,
            checker=checker,
        )
    except PlanningFailed as error:
        raise CliError(f"harvest cycle: {error}", 1, "COLLISION") from None
    except UnreachableTarget as error:  # a Cartesian waypoint, told in the user's units
        solution = arm.ik(np.array(error.target))
        status = IKStatus(int(solution.status)).name
        raise CliError(f"harvest cycle: {unreachable(arm, solution, units)}", 1, status) from None
    return cycle.trajectory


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
