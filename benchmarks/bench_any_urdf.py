"""Any URDF: batched FK, Jacobian and numerical IK of example-robot-data's UR5 and Panda.

Baselines in the same run: a Python loop over Pinocchio (FK, Jacobian) and, when
installed (the ``bench`` extra), roboticstoolbox-python's C++ ``ik_LM`` called per
target with its URDF loader on the same robots (visual and collision meshes
stripped). Success: pose error (position [m] and rotation angle [rad]) <= 1e-10
with every joint inside its limits, checked by Pinocchio's FK.
"""

from __future__ import annotations

import importlib.metadata
import io
import math
import re
import time
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

import cukekin as ck

from ._timing import median_seconds

ROBOTS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "tool0"),
    "panda": ("panda_description/urdf/panda.urdf", "panda_hand"),
}
LOOP_SAMPLES = 2000  # configurations timed through the Pinocchio loop
IK_TARGETS = 1000
SUCCESS_TOLERANCE = 1e-10  # [m] and [rad]
# ik_LM stops when E = 0.5 e^T e is below this: an error of ~1.4e-11 (5e-19 gives ~1e-9).
RTB_TOLERANCE = 1e-22
BUDGET = (30, 50)  # (max_iterations, restarts) of cukekin's IK: its defaults


def _urdf_path(robot: str) -> Path:
    dist = importlib.metadata.distribution("example-robot-data")
    for file in dist.files or ():
        if str(file).endswith(ROBOTS[robot][0]):
            return Path(str(file.locate()))
    raise FileNotFoundError(ROBOTS[robot][0])


def _arm(robot: str) -> ck.Arm:
    return ck.Arm.from_urdf(_urdf_path(robot), tool_frame=ROBOTS[robot][1])


def _in_limit_q(arm: ck.Arm, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(arm.lower, arm.upper, (count, arm.n))


def _pinocchio_loop(arm: ck.Arm, q: np.ndarray, jacobian: bool) -> np.ndarray:
    model, data, frame = arm.model, arm.data(), arm.tool_frame_id
    out = np.empty((q.shape[0], 6, arm.nv) if jacobian else (q.shape[0], 4, 4))
    for i in range(q.shape[0]):
        if jacobian:
            out[i] = pin.computeFrameJacobian(model, data, q[i], frame, pin.LOCAL_WORLD_ALIGNED)
        else:
            pin.forwardKinematics(model, data, q[i])
            out[i] = pin.updateFramePlacement(model, data, frame).homogeneous
    return out


def _pose_error(reached: np.ndarray, goal: np.ndarray, position_only: bool) -> np.ndarray:
    """Position error [m], or the larger of it and the rotation angle [rad], per row."""
    error = np.linalg.norm(reached[:, :3, 3] - goal[:, :3, 3], axis=-1)
    if not position_only:
        relative = np.swapaxes(goal[:, :3, :3], -1, -2) @ reached[:, :3, :3]
        angle = np.array([np.linalg.norm(pin.log3(r)) for r in relative])
        error = np.maximum(error, angle)
    return error


def _success(arm: ck.Arm, q: np.ndarray, goal: np.ndarray, position_only: bool) -> np.ndarray:
    solved = np.isfinite(q).all(axis=-1)
    good = np.zeros(q.shape[0], dtype=bool)
    rows = np.flatnonzero(solved)
    if rows.size:
        reached = _pinocchio_loop(arm, q[rows], jacobian=False)
        error = _pose_error(reached, goal[rows], position_only)
        good[rows] = (error <= SUCCESS_TOLERANCE) & arm.within_limits(q[rows])
    return good


class AnyUrdfKinematics:
    """Batched FK and frame Jacobian against a Python loop over Pinocchio."""

    params = [["ur5", "panda"], [1, 100_000]]
    param_names = ["robot", "batch"]

    def setup(self, robot: str, batch: int) -> None:
        self.arm = _arm(robot)
        q = _in_limit_q(self.arm, batch, 0)
        self.q = q[0] if batch == 1 else q
        self.loop_q = _in_limit_q(self.arm, LOOP_SAMPLES, 1)
        self.batch = batch

    def time_fk(self, robot: str, batch: int) -> None:
        self.arm.fk(self.q)

    def time_jacobian(self, robot: str, batch: int) -> None:
        self.arm.jacobian(self.q)

    def _speedup(self, jacobian: bool) -> float:
        call = self.arm.jacobian if jacobian else self.arm.fk
        ours = median_seconds(lambda: call(self.q)) / self.batch
        loop = median_seconds(lambda: _pinocchio_loop(self.arm, self.loop_q, jacobian), repeat=3)
        return loop / LOOP_SAMPLES / ours

    def track_fk_speedup_vs_pinocchio_loop(self, robot: str, batch: int) -> float:
        return self._speedup(jacobian=False)

    track_fk_speedup_vs_pinocchio_loop.unit = "x"  # type: ignore[attr-defined]

    def track_jacobian_speedup_vs_pinocchio_loop(self, robot: str, batch: int) -> float:
        return self._speedup(jacobian=True)

    track_jacobian_speedup_vs_pinocchio_loop.unit = "x"  # type: ignore[attr-defined]

    def teardown(self, robot: str, batch: int) -> None:
        q = np.atleast_2d(self.q)[:200]
        fk_error = np.abs(self.arm.fk(q) - _pinocchio_loop(self.arm, q, False)).max()
        jac_error = np.abs(self.arm.jacobian(q) - _pinocchio_loop(self.arm, q, True)).max()
        if not (fk_error <= 1e-12 and jac_error <= 1e-10):
            raise AssertionError(f"{robot}: FK off by {fk_error}, Jacobian by {jac_error}")


def _rtb_ets(robot: str) -> Any:
    """Roboticstoolbox's ETS of the robot from the same URDF, or None when not installed."""
    try:
        import roboticstoolbox as rtb
        from roboticstoolbox.models.URDF.URDFRobot import URDF_file
    except ImportError:
        return None
    text = _urdf_path(robot).read_text()
    text = re.sub(r"<(visual|collision)\b.*?</\1>", "", text, flags=re.S)  # no meshes to load
    elinks, name, _ = URDF_file(io.StringIO(text))
    return rtb.Robot(elinks, name=name).ets(end=ROBOTS[robot][1])


class AnyUrdfIK:
    """Numerical IK of 1000 FK images of random in-limit configurations, against rtb ik_LM."""

    params = [["ur5", "panda"], ["pose", "position"]]
    param_names = ["robot", "target"]

    def setup(self, robot: str, target: str) -> None:
        self.arm = _arm(robot)
        self.goal = self.arm.fk(_in_limit_q(self.arm, IK_TARGETS, 2))
        self.position_only = target == "position"
        self.targets = self.goal[:, :3, 3].copy() if self.position_only else self.goal
        self.ets = _rtb_ets(robot)
        self.rtb_measured: tuple[float, float] | None = None
        self.rtb_cpu_seconds = math.nan  # per solve, set with rtb_measured

    def _solve(self) -> ck.IKSolution:
        return self.arm.ik(self.targets, max_iterations=BUDGET[0], restarts=BUDGET[1])

    def time_ik(self, robot: str, target: str) -> None:
        self._solve()

    def track_success_percent(self, robot: str, target: str) -> float:
        q = np.asarray(self._solve().q)
        return 100.0 * float(_success(self.arm, q, self.goal, self.position_only).mean())

    track_success_percent.unit = "%"  # type: ignore[attr-defined]

    def track_solves_per_second(self, robot: str, target: str) -> float:
        return IK_TARGETS / median_seconds(self._solve)

    track_solves_per_second.unit = "solves/s"  # type: ignore[attr-defined]

    def track_iterations_per_target(self, robot: str, target: str) -> float:
        """Mean Levenberg-Marquardt iterations a target, over all its starts."""
        return float(np.mean(self._solve().iterations))

    track_iterations_per_target.unit = "iterations"  # type: ignore[attr-defined]

    def track_iterations_per_target_without_bank(self, robot: str, target: str) -> float:
        """The same with ``seed_bank=0``: the neutral first start, random restarts."""
        solution = self.arm.ik(
            self.targets, max_iterations=BUDGET[0], restarts=BUDGET[1], seed_bank=0
        )
        return float(np.mean(solution.iterations))

    track_iterations_per_target_without_bank.unit = "iterations"  # type: ignore[attr-defined]

    def _rtb(self) -> tuple[float, float]:
        """(success %, solves/s) of rtb's ik_LM on the same targets, one call per target."""
        if self.ets is None:
            return math.nan, math.nan
        if self.rtb_measured is None:
            mask = [1, 1, 1, 0, 0, 0] if self.position_only else [1, 1, 1, 1, 1, 1]
            qs = np.full((IK_TARGETS, self.arm.n), np.nan)
            start, cpu = time.perf_counter(), time.process_time()
            for i, pose in enumerate(self.goal):
                solution = self.ets.ik_LM(pose, tol=RTB_TOLERANCE, mask=mask, joint_limits=True)
                if solution.success:
                    qs[i, : self.ets.n] = solution.q
            seconds = time.perf_counter() - start
            self.rtb_cpu_seconds = (time.process_time() - cpu) / IK_TARGETS
            qs[:, self.ets.n :] = np.where(np.isfinite(qs[:, :1]), 0.0, np.nan)  # fingers
            success = _success(self.arm, qs, self.goal, self.position_only)
            self.rtb_measured = (100.0 * float(success.mean()), IK_TARGETS / seconds)
        return self.rtb_measured

    def track_rtb_success_percent(self, robot: str, target: str) -> float:
        return self._rtb()[0]

    track_rtb_success_percent.unit = "%"  # type: ignore[attr-defined]

    def track_rtb_solves_per_second(self, robot: str, target: str) -> float:
        return self._rtb()[1]

    track_rtb_solves_per_second.unit = "solves/s"  # type: ignore[attr-defined]

    def track_speedup_vs_rtb(self, robot: str, target: str) -> float:
        return self.track_solves_per_second(robot, target) / self._rtb()[1]

    track_speedup_vs_rtb.unit = "x"  # type: ignore[attr-defined]

    def _cpu_seconds_per_solve(self) -> float:
        """Our CPU seconds per solve, every thread's (the process's CPU time over 3 calls)."""
        start = time.process_time()
        for _ in range(3):
            self._solve()
        return (time.process_time() - start) / (3 * IK_TARGETS)

    def track_cpu_us_per_solve(self, robot: str, target: str) -> float:
        return 1e6 * self._cpu_seconds_per_solve()

    track_cpu_us_per_solve.unit = "us"  # type: ignore[attr-defined]

    def track_cpu_speedup_vs_rtb(self, robot: str, target: str) -> float:
        """The CPU seconds of rtb per solve over ours (both of our threads charged): the work."""
        self._rtb()
        return self.rtb_cpu_seconds / self._cpu_seconds_per_solve()

    track_cpu_speedup_vs_rtb.unit = "x"  # type: ignore[attr-defined]

    def teardown(self, robot: str, target: str) -> None:
        solution = self._solve()
        q = np.asarray(solution.q)
        rate = float(_success(self.arm, q, self.goal, self.position_only).mean())
        if rate < 0.995 or not self.arm.within_limits(q[np.asarray(solution.ok)]).all():
            raise AssertionError(f"{robot} {target}: success {100 * rate:.1f} % < 99.5 %")


class AnyUrdfIKHard:
    """The hard inputs: unreachable targets (the full budget each) and a single target."""

    params = [["ur5", "panda"]]
    param_names = ["robot"]

    def setup(self, robot: str) -> None:
        self.arm = _arm(robot)
        goal = self.arm.fk(_in_limit_q(self.arm, 100, 3))
        self.unreachable = goal[:, :3, 3] * 10.0  # 10x the reach: beyond the reach bound
        self.one = goal[0]
        # Out of reach but inside the IK's reach bound (which ends a target beyond it at
        # once): the goals' directions from the first joint at 1.1x the largest distance of
        # 4000 sampled configurations (the bound is 1.3x it on both arms), so that every
        # start runs to its end.
        model, frame = self.arm.model, self.arm.model.frames[self.arm.tool_frame_id]
        first = model.supports[frame.parentJoint][1]
        centre = np.asarray(model.jointPlacements[first].translation)
        sampled = self.arm.fk(_in_limit_q(self.arm, 4000, 4))[:, :3, 3] - centre
        offsets = goal[:, :3, 3] - centre
        radius = 1.1 * float(np.linalg.norm(sampled, axis=-1).max())
        self.outside = centre + radius * offsets / np.linalg.norm(offsets, axis=-1)[:, None]

    def time_unreachable_100(self, robot: str) -> None:
        self.arm.ik(self.unreachable, max_iterations=BUDGET[0], restarts=BUDGET[1])

    def time_single_pose(self, robot: str) -> None:
        self.arm.ik(self.one)

    def track_seed_bank_build_ms(self, robot: str) -> float:
        """A fresh arm's first solve of one pose less its second: building the bank."""
        arm = _arm(robot)
        start = time.perf_counter()
        arm.ik(self.one)
        first = time.perf_counter() - start
        second = median_seconds(lambda: arm.ik(self.one), repeat=5)
        return 1e3 * (first - second)

    track_seed_bank_build_ms.unit = "ms"  # type: ignore[attr-defined]

    def _ms_per_target(self, targets: np.ndarray) -> float:
        """Median milliseconds a target of ``targets``, solved at the full budget."""
        seconds = median_seconds(
            lambda: self.arm.ik(targets, max_iterations=BUDGET[0], restarts=BUDGET[1]), repeat=3
        )
        return 1e3 * seconds / targets.shape[0]

    def track_unreachable_ms_per_target(self, robot: str) -> float:
        return self._ms_per_target(self.unreachable)

    track_unreachable_ms_per_target.unit = "ms"  # type: ignore[attr-defined]

    def track_unreachable_inside_bound_ms_per_target(self, robot: str) -> float:
        """Targets out of reach inside the reach bound: the whole budget each."""
        return self._ms_per_target(self.outside)

    track_unreachable_inside_bound_ms_per_target.unit = "ms"  # type: ignore[attr-defined]

    def teardown(self, robot: str) -> None:
        budget = BUDGET[0] * (BUDGET[1] + 1)
        for targets in (self.unreachable, self.outside):
            solution = self.arm.ik(targets, max_iterations=BUDGET[0], restarts=BUDGET[1])
            if targets is self.outside and np.asarray(solution.ok).any():
                raise AssertionError(f"{robot}: a target outside the sampled reach was OK")
            if int(np.max(solution.iterations)) > budget:
                raise AssertionError(f"{robot}: an unreachable target overran its budget")
