"""Batch cycloidal trajectories, against the time to write outputs of the same size."""

from __future__ import annotations

import numpy as np

import cukekin as ck

from ._timing import median_seconds


def _write_outputs(shape: tuple[int, ...]) -> None:
    """The floor: allocate and fill three float64 arrays of the output's size."""
    for _ in range(3):
        np.empty(shape).fill(1.0)


class CycloidalBatch:
    """1e4 moves x 200 samples x 4 joints, q, dq and ddq together."""

    params = [10_000]
    param_names = ["moves"]
    timeout = 300

    def setup(self, moves: int) -> None:
        rng = np.random.default_rng(0)
        self.q0 = rng.uniform(-1.5, 1.5, (moves, 4))
        self.qf = rng.uniform(-1.5, 1.5, (moves, 4))
        self.duration = rng.uniform(1.0, 2.0, moves)
        self.t = np.linspace(0.0, 2.0, 200)
        self.samples = moves * self.t.size * 4

    def time_cycloidal(self, moves: int) -> None:
        ck.cycloidal(self.q0, self.qf, self.duration, self.t)

    def time_write_outputs_baseline(self, moves: int) -> None:
        _write_outputs((moves, self.t.size, 4))

    def track_joint_samples_per_second(self, moves: int) -> float:
        seconds = median_seconds(lambda: self.time_cycloidal(moves), repeat=7)
        return self.samples / seconds

    track_joint_samples_per_second.unit = "joint-samples/s"  # type: ignore[attr-defined]

    def track_ratio_to_output_write(self, moves: int) -> float:
        ours = median_seconds(lambda: self.time_cycloidal(moves), repeat=7)
        floor = median_seconds(lambda: _write_outputs((moves, self.t.size, 4)), repeat=7)
        return ours / floor

    track_ratio_to_output_write.unit = "x"  # type: ignore[attr-defined]

    def teardown(self, moves: int) -> None:
        traj = ck.cycloidal(self.q0, self.qf, self.duration, self.t)
        if not (np.array_equal(traj.q[:, -1], self.qf) and np.array_equal(traj.q[:, 0], self.q0)):
            raise AssertionError("moves do not start and end exactly at q0 and qf")
        if not (np.isfinite(traj.q).all() and np.isfinite(traj.ddq).all()):
            raise AssertionError("non-finite samples")
