"""Building a CollisionChecker: an arm's first checker against a later one of the same arm.

``CheckerBuild`` times, in the same run, ``CollisionChecker(arm, Scene())`` on a fresh arm
(its first checker: the URDF's collision geometry parsed and its mesh files read, then kept
by the arm's compiled Robot) and again on the same arm (a later checker: the links' shapes
taken from the Robot in C++; coal's shapes, bounds and sphere models are still built per
checker), for the cucumber arm and example-robot-data's UR5 (its collision meshes). Run
``python -m benchmarks.bench_checker_build`` from the checkout for the figures.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import cukekin as ck

from .bench_any_urdf import _arm

REPEAT = 7


def _maker(robot: str) -> Callable[[], ck.Arm]:
    if robot == "cucumber":
        return ck.CucumberArm
    return lambda: _arm(robot)


class CheckerBuild:
    """An arm's first CollisionChecker against a later one, in the same run."""

    params = ["cucumber", "ur5"]
    param_names = ["robot"]
    timeout = 300.0

    def setup(self, robot: str) -> None:
        self.make_arm = _maker(robot)
        self.dirs = [ck.example_robot_data_folder()] if robot == "ur5" else []
        self.arm = self.make_arm()
        self._build(self.arm)  # the geometry kept: later checkers take it

    def _build(self, arm: ck.Arm) -> ck.CollisionChecker:
        return ck.CollisionChecker(arm, ck.Scene(), package_dirs=self.dirs)

    def first_seconds(self) -> float:
        """Median time of the first checker of a fresh arm (the arm made outside the timing)."""
        times = []
        for _ in range(REPEAT):
            arm = self.make_arm()
            started = time.perf_counter()
            self._build(arm)
            times.append(time.perf_counter() - started)
        return statistics.median(times)

    def later_seconds(self) -> float:
        """Median time of a later checker of the same arm."""
        times = []
        for _ in range(REPEAT):
            started = time.perf_counter()
            self._build(self.arm)
            times.append(time.perf_counter() - started)
        return statistics.median(times)

    def time_later_checker(self, robot: str) -> None:
        self._build(self.arm)

    def track_first_ms(self, robot: str) -> float:
        return 1e3 * self.first_seconds()

    track_first_ms.unit = "ms"  # type: ignore[attr-defined]

    def track_later_ms(self, robot: str) -> float:
        return 1e3 * self.later_seconds()

    track_later_ms.unit = "ms"  # type: ignore[attr-defined]


def main() -> None:
    """Print both medians for each robot, measured in this run."""
    for robot in CheckerBuild.params:
        bench = CheckerBuild()
        bench.setup(robot)
        first, later = bench.first_seconds(), bench.later_seconds()
        print(
            f"{robot}: first checker of an arm {1e3 * first:.2f} ms, "
            f"a later one {1e3 * later:.2f} ms ({first / later:.1f}x)"
        )


if __name__ == "__main__":
    main()
