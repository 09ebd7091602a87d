"""calibration_poses: inside the limits, reproducible, and better observed than random poses."""

from __future__ import annotations

import numpy as np
import pytest

import cukekin as ck


def test_chosen_poses_beat_random_ones(arm: ck.CucumberArm) -> None:
    chosen = ck.calibration_poses(arm, 30, seed=0)
    assert chosen.shape == (30, 4) and arm.within_limits(chosen).all()
    assert len({tuple(row) for row in chosen}) == 30
    index = ck.observability_index(arm, chosen)
    rng = np.random.default_rng(0)
    random = [
        ck.observability_index(arm, rng.uniform(arm.lower, arm.upper, (30, 4))) for _ in range(5)
    ]
    assert index > 1.2 * float(np.median(random))


def test_poses_are_reproducible(arm: ck.CucumberArm) -> None:
    np.testing.assert_array_equal(
        ck.calibration_poses(arm, 12, seed=4, candidates=200),
        ck.calibration_poses(arm, 12, seed=4, candidates=200),
    )


def test_too_few_poses_cannot_identify_everything(arm: ck.CucumberArm) -> None:
    q = ck.calibration_poses(arm, 3, candidates=100)
    assert ck.observability_index(arm, q) == pytest.approx(0.0, abs=1e-6)


def test_bad_arguments(arm: ck.CucumberArm) -> None:
    with pytest.raises(ck.InvalidArgumentError, match="n: expected an integer from 1 to 100"):
        ck.calibration_poses(arm, 101, candidates=100)
    with pytest.raises(ck.InvalidArgumentError, match="candidates"):
        ck.calibration_poses(arm, 5, candidates=5)
    with pytest.raises(ck.InvalidArgumentError, match="arm"):
        ck.calibration_poses(None, 5)  # type: ignore[arg-type]
    with pytest.raises(ck.ShapeError, match="q"):
        ck.observability_index(arm, np.zeros((5, 3)))
