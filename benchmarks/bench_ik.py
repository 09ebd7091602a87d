"""Analytic IK throughput and memory, against numerical IK in the same run."""

from __future__ import annotations

import tracemalloc

import numpy as np

import cukekin as ck

from ._timing import median_seconds

NUMERIC_SAMPLES = 20


def _targets(arm: ck.CucumberArm, n: int, seed: int = 0) -> np.ndarray:
    """Targets spread over the joint-limited workspace (wrist constraint, pitch 0)."""
    rng = np.random.default_rng(seed)
    q = np.empty((n, 4))
    q[:, 0] = rng.uniform(-1.5, 1.5, n)
    q[:, 1] = rng.uniform(0.0, 1.5, n)
    q[:, 2] = rng.uniform(-1.5, 0.0, n)
    q[:, 3] = -(q[:, 1] + q[:, 2])
    out = np.empty((n, 3))
    step = 1_000_000
    for lo in range(0, n, step):
        out[lo : lo + step] = arm.tool_position(q[lo : lo + step])
    return out


class AnalyticIK:
    """Batch IK in one call; batch 1 is a single target of shape (3,)."""

    params = [1, 1_000_000, 10_000_000]
    param_names = ["batch"]
    timeout = 300

    def setup(self, batch: int) -> None:
        self.arm = ck.CucumberArm()
        targets = _targets(self.arm, batch)
        self.targets = targets[0] if batch == 1 else targets

    def time_ik(self, batch: int) -> None:
        self.arm.ik(self.targets)

    def track_solves_per_second(self, batch: int) -> float:
        return batch / median_seconds(lambda: self.arm.ik(self.targets), repeat=5)

    track_solves_per_second.unit = "targets/s"  # type: ignore[attr-defined]

    def track_seconds_per_solve(self, batch: int) -> float:
        return median_seconds(lambda: self.arm.ik(self.targets), repeat=5) / batch

    track_seconds_per_solve.unit = "s"  # type: ignore[attr-defined]

    def track_speedup_vs_numeric_ik(self, batch: int) -> float:
        points = np.atleast_2d(self.targets)[:NUMERIC_SAMPLES]

        def numeric() -> None:
            for p in points:
                self.arm.numeric_ik(p)

        per_numeric = median_seconds(numeric, repeat=3) / points.shape[0]
        per_analytic = median_seconds(lambda: self.arm.ik(self.targets), repeat=5) / batch
        return per_numeric / per_analytic

    track_speedup_vs_numeric_ik.unit = "x"  # type: ignore[attr-defined]

    def track_working_set_bytes(self, batch: int) -> float:
        """Peak bytes allocated by one call beyond its outputs (q and status)."""
        tracemalloc.start()
        tracemalloc.reset_peak()
        before, _ = tracemalloc.get_traced_memory()
        solution = self.arm.ik(self.targets)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        outputs = solution.q.nbytes + solution.status.nbytes
        return float(peak - before - outputs)

    track_working_set_bytes.unit = "bytes"  # type: ignore[attr-defined]

    def track_scratch_bytes_per_thread(self, batch: int) -> float:
        """The buffers each thread keeps for its chunks: the same for any batch."""
        from cukekin import _parallel
        from cukekin.ik import _closed_form as _analytic_ik

        return float(_analytic_ik._Scratch(_parallel.THREAD_CHUNK, self.arm._geometry).nbytes)

    track_scratch_bytes_per_thread.unit = "bytes"  # type: ignore[attr-defined]

    def teardown(self, batch: int) -> None:
        solution = self.arm.ik(self.targets)
        if not solution.all_ok:
            raise AssertionError("targets inside the workspace were not all solved")
        if not np.isfinite(solution.q).all():
            raise AssertionError("non-finite angles marked ok")
        picks = np.atleast_2d(self.targets)[:: max(1, batch // 1000)]
        if np.max(self.arm.ik(picks).residual) > 1e-12:
            raise AssertionError("FK(IK(p)) is not p")


class NumericIK:
    """One numerical IK solve (Levenberg-Marquardt on Pinocchio), the baseline."""

    def setup(self) -> None:
        self.arm = ck.CucumberArm()
        self.targets = _targets(self.arm, NUMERIC_SAMPLES, seed=1)

    def time_numeric_ik(self) -> None:
        for p in self.targets:
            self.arm.numeric_ik(p)

    def track_seconds_per_solve(self) -> float:
        def run() -> None:
            for p in self.targets:
                self.arm.numeric_ik(p)

        return median_seconds(run, repeat=3) / len(self.targets)

    track_seconds_per_solve.unit = "s"  # type: ignore[attr-defined]
