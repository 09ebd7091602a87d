"""FK and Jacobian throughput, against a Python loop over Pinocchio in the same run."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

import cukekin as ck

from ._timing import median_seconds

LOOP_SAMPLES = 2000  # configurations timed through the Pinocchio loop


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
    """Batch FK and Jacobian of the cucumber arm; batch 1 is one call (q of shape (4,))."""

    params = [1, 100_000]
    param_names = ["batch"]

    def setup(self, batch: int) -> None:
        self.arm = ck.CucumberArm()
        rng = np.random.default_rng(0)
        q = rng.uniform(self.arm.dh.lower, self.arm.dh.upper, (batch, 4))
        self.q = q[0] if batch == 1 else q
        self.batch = batch

    def time_fk(self, batch: int) -> None:
        self.arm.fk(self.q)

    def time_jacobian(self, batch: int) -> None:
        self.arm.jacobian(self.q)

    def track_fk_per_second(self, batch: int) -> float:
        return batch / median_seconds(lambda: self.arm.fk(self.q))

    track_fk_per_second.unit = "configurations/s"  # type: ignore[attr-defined]

    def track_jacobian_per_second(self, batch: int) -> float:
        return batch / median_seconds(lambda: self.arm.jacobian(self.q))

    track_jacobian_per_second.unit = "configurations/s"  # type: ignore[attr-defined]

    def track_fk_speedup_vs_pinocchio_loop(self, batch: int) -> float:
        q = np.atleast_2d(self.q)[:LOOP_SAMPLES]
        loop = median_seconds(lambda: _pinocchio_loop_fk(self.arm, q)) / q.shape[0]
        return loop / (median_seconds(lambda: self.arm.fk(self.q)) / batch)

    track_fk_speedup_vs_pinocchio_loop.unit = "x"  # type: ignore[attr-defined]

    def track_jacobian_speedup_vs_pinocchio_loop(self, batch: int) -> float:
        q = np.atleast_2d(self.q)[:LOOP_SAMPLES]
        loop = median_seconds(lambda: _pinocchio_loop_jacobian(self.arm, q)) / q.shape[0]
        return loop / (median_seconds(lambda: self.arm.jacobian(self.q)) / batch)

    track_jacobian_speedup_vs_pinocchio_loop.unit = "x"  # type: ignore[attr-defined]

    def teardown(self, batch: int) -> None:
        q = np.atleast_2d(self.q)
        fk = self.arm.fk(q)
        if not np.isfinite(fk).all():
            raise AssertionError("non-finite FK")
        picks = q[:: max(1, q.shape[0] // 20)]
        reference = _pinocchio_loop_fk(self.arm, picks)
        if np.abs(self.arm.fk(picks) - reference).max() > 1e-12:
            raise AssertionError("batch FK disagrees with Pinocchio")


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
    """Batch FK of a 6-joint D-H arm against the Pinocchio loop."""

    params = [100_000]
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

    def teardown(self, batch: int) -> None:
        picks = self.q[::5000]
        if np.abs(self.arm.fk(picks) - _pinocchio_loop_fk(self.arm, picks)).max() > 1e-12:
            raise AssertionError("batch FK disagrees with Pinocchio")
