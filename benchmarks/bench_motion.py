"""Straight lines and via-moves, against the batch IK and the stop-at-every-point plan."""

from __future__ import annotations

import math

import numpy as np

import cukekin as ck

from ._timing import median_seconds

PERIOD = 0.01
SWEEP = np.array(  # five waypoints along a plant row: the waist sweeps, the arm folds in
    [
        [0.0, 0.8, -1.2, 0.4],
        [0.2, 0.7, -0.9, 0.2],
        [0.4, 0.6, -0.7, 0.1],
        [0.6, 0.5, -0.6, 0.1],
        [0.8, 0.45, -0.5, 0.05],
    ]
)
ZIGZAG = np.array(  # five waypoints where most joints turn back at every one
    [
        [0.0, 0.8, -1.2, 0.4],
        [0.5, 0.3, -0.3, 0.0],
        [0.0, 0.8, -1.2, 0.4],
        [-0.5, 0.6, -0.9, 0.3],
        [0.3, 0.9, -0.8, 0.2],
    ]
)


def _stop_at_every_point(waypoints: np.ndarray, vmax: float, amax: float) -> float:
    """Cycle time of cycloids at rest at every waypoint, each on whole periods [s]."""
    durations = ck.min_duration(waypoints[:-1], waypoints[1:], vmax, amax)
    return float(sum(max(1, math.ceil(float(T) / PERIOD - 1e-9)) * PERIOD for T in durations))


class LineMove:
    """A 0.11 m line of the cucumber arm; ``samples`` on the 10 ms clock."""

    params = [10, 1000]
    param_names = ["samples"]

    def setup(self, samples: int) -> None:
        self.arm = ck.CucumberArm()
        self.q_start = np.array(self.arm.ik([0.60, 0.20, 0.67]).q)
        self.goal = np.array([0.68, 0.14, 0.72])
        self.duration = (samples - 1) * PERIOD
        # A short line at its 10 samples needs fast joints: give it the limits to match.
        self.vmax: float | None = None if samples >= 200 else 1e3
        self.amax: float | None = None if samples >= 200 else 1e5
        move = self._move()
        assert move.n_samples == samples and move.positions is not None
        self.points = np.array(move.positions)

    def _move(self) -> ck.Trajectory:
        return ck.line_move(
            self.arm,
            self.q_start,
            self.goal,
            duration=self.duration,
            vmax=self.vmax,
            amax=self.amax,
        )

    def time_line_move(self, samples: int) -> None:
        self._move()

    def time_line_move_shortest(self, samples: int) -> None:
        ck.line_move(self.arm, self.q_start, self.goal, vmax=self.vmax, amax=self.amax)

    def time_batch_ik_baseline(self, samples: int) -> None:
        """The batch IK of the same samples, seeded by q_start (the brief's baseline)."""
        self.arm.ik(self.points, pitch=0.0, q_near=self.q_start)

    def time_batch_ik_default_branch(self, samples: int) -> None:
        """The IK's fast path (first valid branch, no q_near), which line_move tries first."""
        self.arm.ik(self.points, pitch=0.0)

    def time_refused_line(self, samples: int) -> None:
        """The hard case: a line out of the workspace, refused at its first bad sample."""
        try:
            ck.line_move(self.arm, self.q_start, [1.0, 0.2, 0.67], duration=self.duration)
        except ck.UnreachableTarget:
            return
        raise AssertionError("the line past full stretch was not refused")

    def track_ratio_to_batch_ik(self, samples: int) -> float:
        ours = median_seconds(self._move, repeat=15)
        baseline = median_seconds(lambda: self.time_batch_ik_baseline(samples), repeat=15)
        return ours / baseline

    track_ratio_to_batch_ik.unit = "x"  # type: ignore[attr-defined]

    def track_ratio_to_batch_ik_default_branch(self, samples: int) -> float:
        ours = median_seconds(self._move, repeat=15)
        baseline = median_seconds(lambda: self.time_batch_ik_default_branch(samples), repeat=15)
        return ours / baseline

    track_ratio_to_batch_ik_default_branch.unit = "x"  # type: ignore[attr-defined]

    def track_ratio_shortest_to_batch_ik(self, samples: int) -> float:
        """Without a duration: the shortest within the limits (a coarse pass, then the clock)."""
        ours = median_seconds(lambda: self.time_line_move_shortest(samples), repeat=15)
        n = ck.line_move(self.arm, self.q_start, self.goal, vmax=self.vmax, amax=self.amax)
        points = np.array(n.positions)
        baseline = median_seconds(
            lambda: self.arm.ik(points, pitch=0.0, q_near=self.q_start), repeat=15
        )
        return ours / baseline

    track_ratio_shortest_to_batch_ik.unit = "x"  # type: ignore[attr-defined]

    def track_max_tool_deviation(self, samples: int) -> float:
        move = self._move()
        assert move.positions is not None
        return float(np.linalg.norm(self.arm.tool_position(move.q) - move.positions, axis=-1).max())

    track_max_tool_deviation.unit = "m"  # type: ignore[attr-defined]

    def teardown(self, samples: int) -> None:
        move = self._move()
        if self.track_max_tool_deviation(samples) > 1e-9:
            raise AssertionError("the tool left the line by more than 1e-9 m")
        if not ck.check_limits(move, self.arm, vmax=self.vmax, amax=self.amax).ok:
            raise AssertionError("a joint limit is exceeded")
        if np.any(move.dq[[0, -1]] != 0.0) or not np.array_equal(move.q[0], self.q_start):
            raise AssertionError("not at rest on q_start at the ends")


class LineMoveAnyArm:
    """A 6-joint D-H arm (the UR5's table): line_move against a loop of single IK solves."""

    params = [100]
    param_names = ["samples"]

    def setup(self, samples: int) -> None:
        rows = [
            (0.0, math.pi / 2, 0.089159),
            (-0.425, 0.0, 0.0),
            (-0.39225, 0.0, 0.0),
            (0.0, math.pi / 2, 0.10915),
            (0.0, -math.pi / 2, 0.09465),
            (0.0, 0.0, 0.0823),
        ]
        links = tuple(
            ck.DHLink(a=a, alpha=al, d=d, name=f"j{i}", velocity=1.0, acceleration=2.0)
            for i, (a, al, d) in enumerate(rows)
        )
        self.arm = ck.Arm(ck.DHTable(links), name="ur5")
        self.q_start = np.array([0.3, -1.2, 1.4, -1.6, -1.5, 0.2])
        self.goal = self.arm.fk(self.q_start)[:3, 3] + np.array([0.05, -0.03, 0.04])
        self.duration = (samples - 1) * PERIOD
        move = self._move()
        assert move.positions is not None
        self.rotation = np.array(self.arm.fk(self.q_start)[:3, :3])
        self.points = np.array(move.positions)

    def _move(self) -> ck.Trajectory:
        return ck.line_move(self.arm, self.q_start, self.goal, duration=self.duration)

    def _loop(self) -> None:
        """Baseline: a Python loop of single numerical IK solves of the same poses.

        Each solve is the compiled solver on one target (``Arm.ik``), warm-started
        from the sample before, as a sample-by-sample line follower would run.
        """
        previous = self.q_start
        for point in self.points:
            pose = np.eye(4)
            pose[:3, :3], pose[:3, 3] = self.rotation, point
            previous = self.arm.ik(pose, q_near=previous, restarts=0).q

    def track_ratio_loop_to_line_move(self, samples: int) -> float:
        return median_seconds(self._loop, repeat=3) / median_seconds(self._move, repeat=3)

    track_ratio_loop_to_line_move.unit = "x"  # type: ignore[attr-defined]

    def teardown(self, samples: int) -> None:
        move = self._move()
        assert move.positions is not None
        tool = self.arm.fk(move.q)[:, :3, 3]
        if np.linalg.norm(tool - move.positions, axis=-1).max() > 1e-9:
            raise AssertionError("the tool left the line by more than 1e-9 m")


class ViaMoves:
    """Five waypoints at 0.5 rad/s and 1 rad/s^2: through them, or stopping at each."""

    params = ["sweep", "zigzag"]
    param_names = ["path"]

    def setup(self, path: str) -> None:
        self.waypoints = SWEEP if path == "sweep" else ZIGZAG

    def time_via_moves(self, path: str) -> None:
        ck.via_moves(self.waypoints, vmax=0.5, amax=1.0)

    def track_cycle_time_via(self, path: str) -> float:
        return ck.via_moves(self.waypoints, vmax=0.5, amax=1.0).duration

    track_cycle_time_via.unit = "s"  # type: ignore[attr-defined]

    def track_cycle_time_stop_at_every_point(self, path: str) -> float:
        return _stop_at_every_point(self.waypoints, 0.5, 1.0)

    track_cycle_time_stop_at_every_point.unit = "s"  # type: ignore[attr-defined]

    def track_time_saved_percent(self, path: str) -> float:
        via = self.track_cycle_time_via(path)
        return 100.0 * (1.0 - via / self.track_cycle_time_stop_at_every_point(path))

    track_time_saved_percent.unit = "%"  # type: ignore[attr-defined]

    def teardown(self, path: str) -> None:
        move = ck.via_moves(self.waypoints, vmax=0.5, amax=1.0)
        if not ck.check_limits(move, vmax=0.5, amax=1.0).ok:
            raise AssertionError("a limit is exceeded")
        if np.abs(np.diff(move.dq, axis=0)).max() > 1.0 * PERIOD * (1 + 1e-4):
            raise AssertionError("dq jumps by more than amax * period")
