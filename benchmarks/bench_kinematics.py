"""FK and Jacobian: fill ratios, the single call, and a Python loop over Pinocchio.

Targets (issue 13): batch FK and Jacobian <= 1.5x the time to allocate and fill
outputs of the same size (measured in the same run, alternating with the
kernel); one FK call <= 1 us from Python; 6-joint D-H batch FK >= 20x a Python
loop over Pinocchio; no allocation beyond the outputs (tracemalloc's peak over
the output's bytes).
"""

from __future__ import annotations

import math
import statistics
import time
import timeit
import tracemalloc
from collections.abc import Callable

import numpy as np
import pinocchio as pin

import cukekin as ck

from ._timing import median_seconds

LOOP_SAMPLES = 2000  # configurations timed through the Pinocchio loop


def paired_ratio(
    fn: Callable[[], object], baseline: Callable[[], object], repeat: int = 9
) -> float:
    """Median of time(fn) / time(baseline), the two timed alternately (noise cancels)."""
    fn(), baseline()
    ratios = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        middle = time.perf_counter()
        baseline()
        end = time.perf_counter()
        ratios.append((middle - start) / max(end - middle, 1e-9))
    return statistics.median(ratios)


def paired_cpu_ratio(
    fn: Callable[[], object], baseline: Callable[[], object], repeat: int = 9
) -> float:
    """As :func:`paired_ratio`, in the process's CPU seconds (every thread's, the system's too).

    On a shared machine a busy core stretches the wall-clock times of both calls at random;
    CPU time counts the work each call did: a kernel on two threads is charged for both.
    """
    fn(), baseline()
    ratios = []
    for _ in range(repeat):
        start = time.process_time()
        fn()
        middle = time.process_time()
        baseline()
        end = time.process_time()
        ratios.append((middle - start) / max(end - middle, 1e-9))
    return statistics.median(ratios)


def fill(shape: tuple[int, ...]) -> Callable[[], object]:
    """The floor: allocate a float64 array of ``shape`` and write every element."""
    return lambda: np.empty(shape).fill(1.0)


def single_call_seconds(fn: Callable[[], object]) -> float:
    """Median time of one call [s] over 7 runs of 20,000 calls."""
    return statistics.median(timeit.repeat(fn, number=20_000, repeat=7)) / 20_000


def peak_over_output(fn: Callable[[], np.ndarray]) -> float:
    """Tracemalloc's peak during one call over the bytes of what it returns (1.0: nothing else)."""
    fn()
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        out = fn()
        peak = tracemalloc.get_traced_memory()[1] - base
    finally:
        tracemalloc.stop()
    return peak / out.nbytes


def _pinocchio_loop_fk(arm: ck.Arm, q: np.ndarray) -> np.ndarray:
    model, data, frame = arm.model, arm.data(), arm.tool_frame_id
    out = np.empty((q.shape[0], 4, 4))
    for i in range(q.shape[0]):
        pin.forwardKinematics(model, data, q[i])
        out[i] = pin.updateFramePlacement(model, data, frame).homogeneous
    return out


def _pinocchio_loop_jacobian(arm: ck.Arm, q: np.ndarray) -> np.ndarray:
    model, data, frame = arm.model, arm.data(), arm.tool_frame_id
    out = np.empty((q.shape[0], 6, arm.n))
    for i in range(q.shape[0]):
        out[i] = pin.computeFrameJacobian(model, data, q[i], frame, pin.LOCAL_WORLD_ALIGNED)
    return out


class CucumberFK:
    """Batch FK and Jacobian of the cucumber arm, tiny to large batches."""

    params = [1, 16, 1_000_000]
    param_names = ["batch"]

    def setup(self, batch: int) -> None:
        self.arm = ck.CucumberArm()
        rng = np.random.default_rng(0)
        self.q = rng.uniform(self.arm.dh.lower, self.arm.dh.upper, (batch, 4))
        self.batch = batch

    def time_fk(self, batch: int) -> None:
        self.arm.fk(self.q)

    def time_jacobian(self, batch: int) -> None:
        self.arm.jacobian(self.q)

    def track_fk_per_second(self, batch: int) -> float:
        return batch / median_seconds(lambda: self.arm.fk(self.q))

    track_fk_per_second.unit = "configurations/s"  # type: ignore[attr-defined]

    def track_fk_ratio_to_fill(self, batch: int) -> float:
        return paired_ratio(lambda: self.arm.fk(self.q), fill((batch, 4, 4)))

    track_fk_ratio_to_fill.unit = "x"  # type: ignore[attr-defined]

    def track_jacobian_ratio_to_fill(self, batch: int) -> float:
        return paired_ratio(lambda: self.arm.jacobian(self.q), fill((batch, 6, 4)))

    track_jacobian_ratio_to_fill.unit = "x"  # type: ignore[attr-defined]

    def track_fk_cpu_ratio_to_fill(self, batch: int) -> float:
        return paired_cpu_ratio(lambda: self.arm.fk(self.q), fill((batch, 4, 4)))

    track_fk_cpu_ratio_to_fill.unit = "x"  # type: ignore[attr-defined]

    def track_jacobian_cpu_ratio_to_fill(self, batch: int) -> float:
        return paired_cpu_ratio(lambda: self.arm.jacobian(self.q), fill((batch, 6, 4)))

    track_jacobian_cpu_ratio_to_fill.unit = "x"  # type: ignore[attr-defined]

    def track_tool_position_ratio_to_fill(self, batch: int) -> float:
        return paired_ratio(lambda: self.arm.tool_position(self.q), fill((batch, 3)))

    track_tool_position_ratio_to_fill.unit = "x"  # type: ignore[attr-defined]

    def track_fk_speedup_vs_pinocchio_loop(self, batch: int) -> float:
        q = self.q[:LOOP_SAMPLES]
        loop = median_seconds(lambda: _pinocchio_loop_fk(self.arm, q)) / q.shape[0]
        return loop / (median_seconds(lambda: self.arm.fk(self.q)) / batch)

    track_fk_speedup_vs_pinocchio_loop.unit = "x"  # type: ignore[attr-defined]

    def track_jacobian_speedup_vs_pinocchio_loop(self, batch: int) -> float:
        q = self.q[:LOOP_SAMPLES]
        loop = median_seconds(lambda: _pinocchio_loop_jacobian(self.arm, q)) / q.shape[0]
        return loop / (median_seconds(lambda: self.arm.jacobian(self.q)) / batch)

    track_jacobian_speedup_vs_pinocchio_loop.unit = "x"  # type: ignore[attr-defined]

    def track_fk_peak_memory_over_output(self, batch: int) -> float:
        return peak_over_output(lambda: self.arm.fk(self.q))

    track_fk_peak_memory_over_output.unit = "x"  # type: ignore[attr-defined]

    def track_jacobian_peak_memory_over_output(self, batch: int) -> float:
        return peak_over_output(lambda: self.arm.jacobian(self.q))

    track_jacobian_peak_memory_over_output.unit = "x"  # type: ignore[attr-defined]

    def teardown(self, batch: int) -> None:
        fk = self.arm.fk(self.q)
        if not np.isfinite(fk).all():
            raise AssertionError("non-finite FK")
        picks = self.q[:: max(1, batch // 20)]
        if np.abs(self.arm.fk(picks) - _pinocchio_loop_fk(self.arm, picks)).max() > 1e-12:
            raise AssertionError("batch FK disagrees with Pinocchio")
        jac = _pinocchio_loop_jacobian(self.arm, picks)
        if np.abs(self.arm.jacobian(picks) - jac).max() > 1e-12:
            raise AssertionError("batch Jacobian disagrees with Pinocchio")


class SingleCall:
    """One configuration, a (4,) float64 array, from Python: against Pinocchio's own call."""

    def setup(self) -> None:
        self.arm = ck.CucumberArm()
        self.general = ck.Arm(self.arm.dh)
        self.q = np.radians([15.95, 55.82, -33.48, -22.34])
        model, data, frame = self.arm.model, self.arm.data(), self.arm.tool_frame_id
        self.model, self.data, self.frame = model, data, frame

    def _pinocchio(self) -> object:
        pin.forwardKinematics(self.model, self.data, self.q)
        return pin.updateFramePlacement(self.model, self.data, self.frame)

    def track_fk_us(self) -> float:
        return 1e6 * single_call_seconds(lambda: self.arm.fk(self.q))

    track_fk_us.unit = "us"  # type: ignore[attr-defined]

    def track_tool_position_us(self) -> float:
        return 1e6 * single_call_seconds(lambda: self.arm.tool_position(self.q))

    track_tool_position_us.unit = "us"  # type: ignore[attr-defined]

    def track_jacobian_us(self) -> float:
        return 1e6 * single_call_seconds(lambda: self.arm.jacobian(self.q))

    track_jacobian_us.unit = "us"  # type: ignore[attr-defined]

    def track_dh_arm_fk_us(self) -> float:
        return 1e6 * single_call_seconds(lambda: self.general.fk(self.q))

    track_dh_arm_fk_us.unit = "us"  # type: ignore[attr-defined]

    def track_pinocchio_fk_us(self) -> float:
        """ForwardKinematics + updateFramePlacement: Pinocchio's own Python call."""
        return 1e6 * single_call_seconds(self._pinocchio)

    track_pinocchio_fk_us.unit = "us"  # type: ignore[attr-defined]

    def track_fk_ratio_to_pinocchio_call(self) -> float:
        return paired_ratio(
            lambda: [self.arm.fk(self.q) for _ in range(2000)],
            lambda: [self._pinocchio() for _ in range(2000)],
        )

    track_fk_ratio_to_pinocchio_call.unit = "x"  # type: ignore[attr-defined]

    def teardown(self) -> None:
        if np.abs(self.arm.fk(self.q) - np.asarray(self._pinocchio().homogeneous)).max() > 1e-12:
            raise AssertionError("single FK disagrees with Pinocchio")


def six_joint_table() -> ck.DHTable:
    """The UR5's published standard D-H table: a 6-joint arm."""
    rows = [
        (0.0, math.pi / 2, 0.089159),
        (-0.425, 0.0, 0.0),
        (-0.39225, 0.0, 0.0),
        (0.0, math.pi / 2, 0.10915),
        (0.0, -math.pi / 2, 0.09465),
        (0.0, 0.0, 0.0823),
    ]
    return ck.DHTable(
        tuple(ck.DHLink(a=a, alpha=al, d=d, name=f"j{i}") for i, (a, al, d) in enumerate(rows))
    )


class SixJointFK:
    """Batch FK and Jacobian of a 6-joint D-H arm: the Pinocchio loop and the fill."""

    params = [100_000, 1_000_000]
    param_names = ["batch"]

    def setup(self, batch: int) -> None:
        self.arm = ck.Arm(six_joint_table())
        self.q = np.random.default_rng(0).uniform(-math.pi, math.pi, (batch, 6))

    def time_fk(self, batch: int) -> None:
        self.arm.fk(self.q)

    def track_fk_per_second(self, batch: int) -> float:
        return batch / median_seconds(lambda: self.arm.fk(self.q))

    track_fk_per_second.unit = "configurations/s"  # type: ignore[attr-defined]

    def track_fk_speedup_vs_pinocchio_loop(self, batch: int) -> float:
        q = self.q[:LOOP_SAMPLES]
        loop = median_seconds(lambda: _pinocchio_loop_fk(self.arm, q)) / q.shape[0]
        return loop / (median_seconds(lambda: self.arm.fk(self.q)) / batch)

    track_fk_speedup_vs_pinocchio_loop.unit = "x"  # type: ignore[attr-defined]

    def track_fk_ratio_to_fill(self, batch: int) -> float:
        return paired_ratio(lambda: self.arm.fk(self.q), fill((batch, 4, 4)))

    track_fk_ratio_to_fill.unit = "x"  # type: ignore[attr-defined]

    def track_jacobian_ratio_to_fill(self, batch: int) -> float:
        return paired_ratio(lambda: self.arm.jacobian(self.q), fill((batch, 6, 6)))

    track_jacobian_ratio_to_fill.unit = "x"  # type: ignore[attr-defined]

    def track_fk_cpu_ratio_to_fill(self, batch: int) -> float:
        return paired_cpu_ratio(lambda: self.arm.fk(self.q), fill((batch, 4, 4)))

    track_fk_cpu_ratio_to_fill.unit = "x"  # type: ignore[attr-defined]

    def teardown(self, batch: int) -> None:
        picks = self.q[:: batch // 20]
        if np.abs(self.arm.fk(picks) - _pinocchio_loop_fk(self.arm, picks)).max() > 1e-12:
            raise AssertionError("batch FK disagrees with Pinocchio")
        jac = _pinocchio_loop_jacobian(self.arm, picks)
        if np.abs(self.arm.jacobian(picks) - jac).max() > 1e-12:
            raise AssertionError("batch Jacobian disagrees with Pinocchio")


KERNELS = [
    "cucumber closed form",
    "cucumber dh",
    "cucumber chain",
    "six-joint dh",
    "six-joint chain",
]
"""Each kernel family on one arm: the paper's closed form (kinematics/cucumber.cpp), the
D-H product (kinematics/dh.cpp) and the chain of the same arm's URDF (pinocchio/chain.cpp)."""


def kernel_arm(kernel: str) -> ck.Arm:
    """The arm whose FK and Jacobian run on ``kernel`` (one of :data:`KERNELS`)."""
    geometry, family = kernel.split(" ", 1)
    table = ck.CucumberArm().dh if geometry == "cucumber" else six_joint_table()
    if family == "closed form":
        return ck.CucumberArm()
    dh_arm = ck.Arm(table)
    if family == "dh":
        return dh_arm
    return ck.Arm.from_urdf(dh_arm.urdf, tool_frame=dh_arm.tool_frame)


class KernelFamilies:
    """The D-H and closed-form kernels beside the chain kernel, on the same arm, same run.

    ``*_ratio_to_chain`` is the kernel's CPU time over the chain kernel's on the same
    configurations through the same public call (``arm.fk``, ``arm.jacobian``), timed
    alternately (below 1: the separate kernel is faster than the chain); the chain's own
    case gives about 1. ``*_ratio_to_fill`` is wall-clock time over the fill's.
    docs/architecture.md decides from these whether a kernel keeps its own file.
    """

    params = [KERNELS, [1, 16, 1_000_000]]
    param_names = ["kernel", "batch"]

    def setup(self, kernel: str, batch: int) -> None:
        self.arm = kernel_arm(kernel)
        self.chain = kernel_arm(kernel.split(" ", 1)[0] + " chain")
        lower, upper = np.asarray(self.arm.lower), np.asarray(self.arm.upper)
        q = np.random.default_rng(0).uniform(
            np.maximum(lower, -3.0), np.minimum(upper, 3.0), (batch, self.arm.n)
        )
        self.q = q

    def _paired(
        self,
        fn: Callable[[], object],
        baseline: Callable[[], object],
        batch: int,
        *,
        cpu: bool = False,
    ) -> float:
        ratio = paired_cpu_ratio if cpu else paired_ratio
        if batch >= 100_000:
            return ratio(fn, baseline)
        calls = 500  # a tiny batch's call is microseconds: time many, alternately

        def many(call: Callable[[], object]) -> Callable[[], None]:
            def run() -> None:
                for _ in range(calls):
                    call()

            return run

        return ratio(many(fn), many(baseline), repeat=31)

    def time_fk(self, kernel: str, batch: int) -> None:
        self.arm.fk(self.q)

    def time_jacobian(self, kernel: str, batch: int) -> None:
        self.arm.jacobian(self.q)

    def track_fk_ratio_to_chain(self, kernel: str, batch: int) -> float:
        """In CPU seconds (every thread's): the work, not the wait for a shared core."""
        return self._paired(
            lambda: self.arm.fk(self.q), lambda: self.chain.fk(self.q), batch, cpu=True
        )

    track_fk_ratio_to_chain.unit = "x"  # type: ignore[attr-defined]

    def track_jacobian_ratio_to_chain(self, kernel: str, batch: int) -> float:
        """In CPU seconds, as :meth:`track_fk_ratio_to_chain`."""
        return self._paired(
            lambda: self.arm.jacobian(self.q),
            lambda: self.chain.jacobian(self.q),
            batch,
            cpu=True,
        )

    track_jacobian_ratio_to_chain.unit = "x"  # type: ignore[attr-defined]

    def track_fk_ratio_to_fill(self, kernel: str, batch: int) -> float:
        return self._paired(lambda: self.arm.fk(self.q), fill((batch, 4, 4)), batch)

    track_fk_ratio_to_fill.unit = "x"  # type: ignore[attr-defined]

    def track_jacobian_ratio_to_fill(self, kernel: str, batch: int) -> float:
        shape = (batch, 6, self.arm.n)
        return self._paired(lambda: self.arm.jacobian(self.q), fill(shape), batch)

    track_jacobian_ratio_to_fill.unit = "x"  # type: ignore[attr-defined]

    def track_fk_seconds_per_call(self, kernel: str, batch: int) -> float:
        return median_seconds(lambda: self.arm.fk(self.q))

    track_fk_seconds_per_call.unit = "s"  # type: ignore[attr-defined]

    def teardown(self, kernel: str, batch: int) -> None:
        picks = self.q[:: max(1, batch // 20)]
        if np.abs(self.arm.fk(picks) - self.chain.fk(picks)).max() > 1e-12:
            raise AssertionError(f"{kernel}: FK disagrees with the chain kernel")
        if np.abs(self.arm.jacobian(picks) - self.chain.jacobian(picks)).max() > 1e-12:
            raise AssertionError(f"{kernel}: the Jacobian disagrees with the chain kernel")
