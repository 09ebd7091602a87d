"""Closed-form IK throughput and memory, against a compiled reference loop in the same run.

Every batch benchmark runs on three target sets: ``reachable`` (FK images of
in-limit configurations), ``mixed`` (a box of candidate targets, about 43 %
unreachable) and ``box`` (x 0.3..0.9, y -0.5..0.5, z 0..0.9 m, about 66 %
unreachable: what fruit detection gives). The reference is
benchmarks/reference/ik_loop.cpp, the paper's branch of the same closed form
with no statuses, built here with this machine's g++ (-O3 -march=native
-ffast-math, glibc's vector atan2) into a temporary directory and run over the
same targets on all cores.
"""

from __future__ import annotations

import functools
import shutil
import subprocess
import tempfile
import tracemalloc
from collections.abc import Callable
from pathlib import Path

import numpy as np

import cukekin as ck

from ._timing import median_seconds

NUMERIC_SAMPLES = 20
SETS = ["reachable", "mixed", "box"]
BOXES = {
    "mixed": ((0.5, -0.3, 0.2), (0.85, 0.3, 0.7)),
    "box": ((0.3, -0.5, 0.0), (0.9, 0.5, 0.9)),
}
REFERENCE = Path(__file__).resolve().parent / "reference" / "ik_loop.cpp"


def _targets(arm: ck.CucumberArm, kind: str, n: int, seed: int = 0) -> np.ndarray:
    """``n`` targets of set ``kind`` (see the module docstring), shape (n, 3) [m]."""
    rng = np.random.default_rng(seed)
    if kind in BOXES:
        lo, hi = BOXES[kind]
        return rng.uniform(lo, hi, (n, 3))
    q = np.empty((n, 4))
    q[:, 0] = rng.uniform(-1.5, 1.5, n)
    q[:, 1] = rng.uniform(0.0, 1.5, n)
    q[:, 2] = rng.uniform(-1.5, 0.0, n)
    q[:, 3] = -(q[:, 1] + q[:, 2])
    return np.ascontiguousarray(arm.tool_position(q))  # C order, like the boxes


@functools.lru_cache(maxsize=1)
def _reference_binary() -> Path:
    """Build the reference loop once per process (g++ from PATH)."""
    compiler = shutil.which("g++")
    if compiler is None:
        raise NotImplementedError("no g++ on PATH: the reference loop cannot be built")
    folder = Path(tempfile.mkdtemp(prefix="cukekin-ik-reference-"))
    binary = folder / "ik_loop"
    flags = ["-O3", "-march=native", "-ffast-math", "-fopenmp-simd", "-pthread"]
    subprocess.run([compiler, *flags, str(REFERENCE), "-o", str(binary)], check=True)
    return binary


def _reference_seconds(targets: np.ndarray, repeat: int = 5) -> float:
    """Median seconds of the reference loop over all of ``targets`` (n, 3)."""
    with tempfile.NamedTemporaryFile(suffix=".bin") as file:
        np.ascontiguousarray(targets).tofile(file.name)
        out = subprocess.run(
            [str(_reference_binary()), file.name, str(targets.shape[0]), str(repeat)],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    return float(out.split()[0])


@functools.lru_cache(maxsize=8)
def _reference_seconds_per_target(kind: str, n: int) -> float:
    """Median seconds per target of the reference loop over set ``kind``."""
    return _reference_seconds(_targets(ck.CucumberArm(), kind, n), repeat=7) / n


def _ratio_to_reference(targets: np.ndarray, solve: Callable[[], object]) -> float:
    """Reference seconds / kernel seconds, timed alternately (medians of 5 rounds)."""
    reference, kernel = [], []
    for _ in range(5):
        reference.append(_reference_seconds(targets, repeat=3))
        kernel.append(median_seconds(solve, repeat=3))
    return float(np.median(reference) / np.median(kernel))


def _check(arm: ck.CucumberArm, targets: np.ndarray, solution: ck.IKSolution) -> None:
    """Raise unless the solution is right: OK rows exact, others NaN, within limits."""
    ok = np.asarray(solution.ok)
    if not np.isfinite(solution.q[ok]).all() or not np.isnan(solution.q[~ok]).all():
        raise AssertionError("NaN rule broken")
    if not bool(np.all(arm.within_limits(solution.q[ok]))):
        raise AssertionError("an OK row is outside the limits")
    picks = np.atleast_2d(targets)[:: max(1, targets.size // 3000)]
    residual = np.asarray(arm.ik(picks).residual)
    if np.nanmax(residual, initial=0.0) > 1e-12:
        raise AssertionError("FK(IK(p)) is not p")


class BatchIK:
    """Batch IK in one call, per target set, with the ratio to the reference loop."""

    params = [SETS, [1_000_000]]
    param_names = ["targets", "batch"]
    timeout = 300

    def setup(self, targets: str, batch: int) -> None:
        self.arm = ck.CucumberArm()
        self.targets = _targets(self.arm, targets, batch)
        self.reachable = _targets(self.arm, "reachable", batch)

    def time_ik(self, targets: str, batch: int) -> None:
        self.arm.ik(self.targets)

    def _seconds(self) -> float:
        return median_seconds(lambda: self.arm.ik(self.targets), repeat=7)

    def track_targets_per_second(self, targets: str, batch: int) -> float:
        return batch / self._seconds()

    track_targets_per_second.unit = "targets/s"  # type: ignore[attr-defined]

    def track_unreachable_fraction(self, targets: str, batch: int) -> float:
        return float(1.0 - np.mean(self.arm.ik(self.targets).ok))

    track_unreachable_fraction.unit = ""  # type: ignore[attr-defined]

    def track_ratio_to_reference_loop(self, targets: str, batch: int) -> float:
        """Reference seconds / kernel seconds on the same targets (1 = as fast)."""
        return _ratio_to_reference(self.targets, lambda: self.arm.ik(self.targets))

    track_ratio_to_reference_loop.unit = "x"  # type: ignore[attr-defined]

    def track_time_vs_reachable(self, targets: str, batch: int) -> float:
        """Seconds on this set / seconds on reachable targets, measured alternately."""
        mine, reachable = [], []
        for _ in range(5):
            mine.append(median_seconds(lambda: self.arm.ik(self.targets), repeat=1))
            reachable.append(median_seconds(lambda: self.arm.ik(self.reachable), repeat=1))
        return float(np.median(mine) / np.median(reachable))

    track_time_vs_reachable.unit = "x"  # type: ignore[attr-defined]

    def track_working_set_bytes(self, targets: str, batch: int) -> float:
        """Peak bytes one call allocates beyond its result (q, status, its copy of target)."""
        tracemalloc.start()
        tracemalloc.reset_peak()
        before, _ = tracemalloc.get_traced_memory()
        solution = self.arm.ik(self.targets)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        outputs = solution.q.nbytes + solution.status.nbytes + solution.target.nbytes
        return float(peak - before - outputs)

    track_working_set_bytes.unit = "bytes"  # type: ignore[attr-defined]

    def teardown(self, targets: str, batch: int) -> None:
        solution = self.arm.ik(self.targets)
        _check(self.arm, self.targets, solution)
        if targets == "reachable" and not solution.all_ok:
            raise AssertionError("targets inside the workspace were not all solved")


class NearestIK:
    """Batch IK with one ``q_near`` for all rows (every valid branch is compared)."""

    params = [SETS, [1_000_000]]
    param_names = ["targets", "batch"]
    timeout = 300

    def setup(self, targets: str, batch: int) -> None:
        self.arm = ck.CucumberArm()
        self.targets = _targets(self.arm, targets, batch)
        self.near = np.radians([10.0, 45.0, -30.0, -15.0])

    def time_ik_q_near(self, targets: str, batch: int) -> None:
        self.arm.ik(self.targets, q_near=self.near)

    def track_ratio_to_reference_loop(self, targets: str, batch: int) -> float:
        return _ratio_to_reference(
            self.targets, lambda: self.arm.ik(self.targets, q_near=self.near)
        )

    track_ratio_to_reference_loop.unit = "x"  # type: ignore[attr-defined]

    def teardown(self, targets: str, batch: int) -> None:
        _check(self.arm, self.targets, self.arm.ik(self.targets, q_near=self.near))


class TinyBatchIK:
    """Small batches: the per-call cost, with the ratio to the reference loop's cost."""

    params = [SETS, [1, 8, 64, 1000]]
    param_names = ["targets", "batch"]

    def setup(self, targets: str, batch: int) -> None:
        self.arm = ck.CucumberArm()
        self.targets = _targets(self.arm, targets, batch)  # shape (batch, 3)

    def time_ik(self, targets: str, batch: int) -> None:
        self.arm.ik(self.targets)

    def track_seconds_per_call(self, targets: str, batch: int) -> float:
        return median_seconds(lambda: self.arm.ik(self.targets), repeat=5)

    track_seconds_per_call.unit = "s"  # type: ignore[attr-defined]

    def track_ratio_to_reference_loop(self, targets: str, batch: int) -> float:
        """Reference time for this many targets (in its 1e6 run) / one call's time."""
        reference = _reference_seconds_per_target(targets, 1_000_000) * batch
        return reference / self.track_seconds_per_call(targets, batch)

    track_ratio_to_reference_loop.unit = "x"  # type: ignore[attr-defined]

    def teardown(self, targets: str, batch: int) -> None:
        _check(self.arm, self.targets, self.arm.ik(self.targets))


def _ratio_to_fk_calls(
    arm: ck.CucumberArm, calls: int, run: Callable[[], None], rounds: int
) -> float:
    """Median time of ``run`` / of ``calls`` ``pin.forwardKinematics`` calls, alternately."""
    import pinocchio as pin

    model = arm.model
    data = model.createData()
    q = np.zeros(model.nq)

    def fk() -> None:
        for _ in range(calls):
            pin.forwardKinematics(model, data, q)

    mine, theirs = [], []
    for _ in range(rounds):
        mine.append(median_seconds(run, repeat=3))
        theirs.append(median_seconds(fk, repeat=3))
    return float(np.median(mine) / np.median(theirs))


class SingleIK:
    """One target per call, shape (3,) float64 array or a list of 3 floats."""

    params = [SETS, ["array", "list"]]
    param_names = ["targets", "given_as"]

    def setup(self, targets: str, given_as: str) -> None:
        self.arm = ck.CucumberArm()
        rows = _targets(self.arm, targets, 64, seed=2)
        self.points = list(rows) if given_as == "array" else rows.tolist()

    def _run(self) -> None:
        ik = self.arm.ik
        for p in self.points:
            ik(p)

    def time_ik(self, targets: str, given_as: str) -> None:
        self._run()

    def track_seconds_per_call(self, targets: str, given_as: str) -> float:
        return median_seconds(self._run, repeat=7) / len(self.points)

    track_seconds_per_call.unit = "s"  # type: ignore[attr-defined]

    def track_ratio_to_reference_loop(self, targets: str, given_as: str) -> float:
        """Reference seconds per target (its 1e6 run) / seconds per single call."""
        reference = _reference_seconds_per_target(targets, 1_000_000)
        return reference / self.track_seconds_per_call(targets, given_as)

    track_ratio_to_reference_loop.unit = "x"  # type: ignore[attr-defined]

    def track_ratio_to_pinocchio_fk_call(self, targets: str, given_as: str) -> float:
        """Seconds per single IK / seconds per ``pin.forwardKinematics`` call, alternately."""
        return _ratio_to_fk_calls(self.arm, len(self.points), self._run, rounds=5)

    track_ratio_to_pinocchio_fk_call.unit = "x"  # type: ignore[attr-defined]

    def track_bytes_per_call(self, targets: str, given_as: str) -> float:
        """Peak bytes one single solve allocates (the result included)."""
        p = self.points[0]
        self.arm.ik(p)
        tracemalloc.start()
        tracemalloc.reset_peak()
        before, _ = tracemalloc.get_traced_memory()
        solution = self.arm.ik(p)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        del solution
        return float(peak - before)

    track_bytes_per_call.unit = "bytes"  # type: ignore[attr-defined]

    def teardown(self, targets: str, given_as: str) -> None:
        for p in self.points[:8]:
            one = self.arm.ik(p)
            if one.status != self.arm.ik(np.atleast_2d(p)).status[0]:
                raise AssertionError("single and batch disagree")


class SingleIKLayers:
    """One target, layer by layer: each / one ``pin.forwardKinematics`` call, alternately.

    ``point``: the closed form's one-target entry (``ClosedFormIK.solve_point``: the
    kernel and the ``CucumberIKSolution`` made in C, one builtin call); ``arm_ik``:
    ``CucumberArm.ik``, what a user calls (its Python front and that call).
    """

    params = [["point", "arm_ik"]]
    param_names = ["layer"]

    def setup(self, layer: str) -> None:
        self.arm = ck.CucumberArm()
        self.points = _targets(self.arm, "mixed", 64, seed=2).tolist()
        solver = self.arm.ik_solver
        calls: dict[str, Callable[[list[float]], object]] = {
            "point": lambda p: solver.solve_point(p, 0.0),
            "arm_ik": self.arm.ik,
        }
        self.call = calls[layer]

    def _run(self) -> None:
        call = self.call
        for p in self.points:
            call(p)

    def track_ratio_to_pinocchio_fk_call(self, layer: str) -> float:
        """Seconds per call / seconds per ``pin.forwardKinematics`` call, alternately."""
        return _ratio_to_fk_calls(self.arm, len(self.points), self._run, rounds=7)

    track_ratio_to_pinocchio_fk_call.unit = "x"  # type: ignore[attr-defined]

    def teardown(self, layer: str) -> None:
        if self.call(self.points[0]) is None:
            raise AssertionError("the one-target path refused a plain target")


class NumericIK:
    """One numerical IK solve (Levenberg-Marquardt on Pinocchio), the old baseline."""

    def setup(self) -> None:
        self.arm = ck.CucumberArm()
        self.targets = _targets(self.arm, "reachable", NUMERIC_SAMPLES, seed=1)

    def time_numeric_ik(self) -> None:
        for p in self.targets:
            self.arm.numeric_ik(p)

    def track_seconds_per_solve(self) -> float:
        def run() -> None:
            for p in self.targets:
                self.arm.numeric_ik(p)

        return median_seconds(run, repeat=3) / len(self.targets)

    track_seconds_per_solve.unit = "s"  # type: ignore[attr-defined]
