"""How long plan_path takes against its timeout on the UR5 among a plant row (issue 34.8).

Usage: python benchmarks/plan_timeout.py [--timeout 4.0] [--problems 3]

For the UR5 with its meshes before the benchmarks' plant row (as in bench_collision.py),
from upright to 10 cm in front of the first fruit whose pre-grasp is free and whose
straight line collides: the wall time of each plan_path call, with the paper's gripper
asked for and with the UR5's own geometry only (the default now), and what it returned.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import cukekin as ck


def main() -> None:
    """Print one line per problem and end-effector."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timeout", type=float, default=4.0)
    parser.add_argument("--problems", type=int, default=3)
    options = parser.parse_args()
    share = ck.example_robot_data_folder()
    robots = share / "example-robot-data/robots"
    ur5 = ck.Arm.from_urdf(robots / "ur_description/urdf/ur5_robot.urdf", "tool0")
    row = ck.plant_row(row_distance=0.45, plants=7, fruit_per_plant=3, seed=0)
    home = np.array([0.0, -1.57, 0.0, -1.57, 0.0, 0.0])
    pose = np.eye(4)
    pose[:3, :3] = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]
    srdf = robots / "ur_description/srdf/ur5.srdf"
    for label, gripper in (("gripper", ck.default_end_effector(ur5)), ("own geometry", None)):
        checker = ck.CollisionChecker(
            ur5, row.scene, package_dirs=[share], srdf=srdf, end_effector=gripper
        )
        done = 0
        for center in row.fruit_centers:
            pose[:3, 3] = center - (0.1, 0.0, 0.0)
            goal = np.asarray(ur5.ik(pose, q_near=home).q)
            if not (np.isfinite(goal).all() and checker.free(goal)):
                continue
            if checker.check_segment(home, goal).ok:
                continue
            started = time.perf_counter()
            try:
                path = ck.plan_path(checker, home, goal, timeout=options.timeout)
                outcome = f"{len(path)} waypoints, first after {path.time_to_first_solution:.2f} s"
            except ck.PlanningFailed as exc:
                outcome = f"PlanningFailed, pair {exc.pair}"
            wall = time.perf_counter() - started
            print(f"{label}: {wall:.2f} s (timeout {options.timeout:g} s): {outcome}", flush=True)
            done += 1
            if done == options.problems:
                break


if __name__ == "__main__":
    main()
