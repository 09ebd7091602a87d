"""Batch cycloidal trajectories, against the time to write outputs of the same size.

Target (issue 13): the sampler <= 1.2x the time to allocate and fill its three
outputs, timed alternately in the same run; no allocation beyond the outputs.
"""

from __future__ import annotations

from typing import Any

import numpy as np

import cukekin as ck

from ._timing import median_seconds
from .bench_kinematics import paired_ratio


def _write_outputs(shape: tuple[int, ...], dtype: Any = np.float64) -> list[np.ndarray]:
    """The floor: allocate and fill three arrays of the output's size.

    All three are alive at once, as the sampler's are (one array filled and freed
    three times would reuse the same pages: a floor no call returning three can reach).
    """
    arrays = [np.empty(shape, dtype=dtype) for _ in range(3)]
    for array in arrays:
        array.fill(1.0)
    return arrays


class CycloidalBatch:
    """1e4 moves x 200 samples x 4 joints (and 1 move x 1e5 samples), q, dq and ddq."""

    params = [["moves", "samples"], ["float64", "float32"]]
    param_names = ["shape", "dtype"]
    timeout = 300

    def setup(self, shape: str, dtype: str) -> None:
        moves, samples = (10_000, 200) if shape == "moves" else (1, 100_000)
        rng = np.random.default_rng(0)
        self.q0 = rng.uniform(-1.5, 1.5, (moves, 4))
        self.qf = rng.uniform(-1.5, 1.5, (moves, 4))
        self.duration = rng.uniform(1.0, 2.0, moves)
        self.t = np.linspace(0.0, 2.0, samples)
        self.dtype = np.dtype(dtype).type
        self.shape = (moves, samples, 4)
        self.samples = moves * samples * 4

    def _run(self) -> ck.Trajectory:
        return ck.cycloidal(self.q0, self.qf, self.duration, self.t, dtype=self.dtype)

    def time_cycloidal(self, shape: str, dtype: str) -> None:
        self._run()

    def time_write_outputs_baseline(self, shape: str, dtype: str) -> None:
        _write_outputs(self.shape, self.dtype)

    def track_joint_samples_per_second(self, shape: str, dtype: str) -> float:
        return self.samples / median_seconds(self._run, repeat=7)

    track_joint_samples_per_second.unit = "joint-samples/s"  # type: ignore[attr-defined]

    def track_ratio_to_output_write(self, shape: str, dtype: str) -> float:
        return paired_ratio(self._run, lambda: _write_outputs(self.shape, self.dtype))

    track_ratio_to_output_write.unit = "x"  # type: ignore[attr-defined]

    def track_peak_memory_over_outputs(self, shape: str, dtype: str) -> float:
        import tracemalloc

        self._run()
        tracemalloc.start()
        try:
            tracemalloc.reset_peak()
            base = tracemalloc.get_traced_memory()[0]
            traj = self._run()
            peak = tracemalloc.get_traced_memory()[1] - base
        finally:
            tracemalloc.stop()
        return peak / (traj.q.nbytes + traj.dq.nbytes + traj.ddq.nbytes)

    track_peak_memory_over_outputs.unit = "x"  # type: ignore[attr-defined]

    def teardown(self, shape: str, dtype: str) -> None:
        traj = self._run()
        last = traj.t >= self.duration[:, None]
        for b in range(0, self.q0.shape[0], 997):
            if not np.array_equal(
                traj.q[b, last[b]],
                np.broadcast_to(self.qf[b].astype(self.dtype), traj.q[b, last[b]].shape),
            ):
                raise AssertionError("moves do not end exactly at qf")
        if not np.array_equal(traj.q[:, 0], self.q0.astype(self.dtype)):
            raise AssertionError("moves do not start exactly at q0")
        if not (np.isfinite(traj.q).all() and np.isfinite(traj.ddq).all()):
            raise AssertionError("non-finite samples")
