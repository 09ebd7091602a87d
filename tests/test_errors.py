"""Errors carry their data and say what to do."""

from __future__ import annotations

import cukekin as ck


def test_joint_limit_error_carries_data() -> None:
    err = ck.JointLimitError("elbow", 0.5, -1.5, 0.0)
    assert (err.joint, err.value, err.lower, err.upper) == ("elbow", 0.5, -1.5, 0.0)
    assert "elbow" in str(err) and "0.5" in str(err)


def test_unreachable_target_carries_data() -> None:
    err = ck.UnreachableTarget((1.0, 2.0, 3.0), "too far", joint="wrist", limit=(-1.0, 1.0))
    assert err.target == (1.0, 2.0, 3.0)
    assert err.joint == "wrist" and err.limit == (-1.0, 1.0)
    assert "too far" in str(err)


def test_ik_not_converged_tells_the_fix() -> None:
    err = ck.IKNotConverged(1e-3, 50)
    assert err.residual == 1e-3 and err.iterations == 50
    assert "max_iterations" in str(err)


def test_frame_not_found_lists_frames() -> None:
    err = ck.FrameNotFound("tcp", ["universe", "tool"])
    assert "tool" in str(err) and err.available == ("universe", "tool")


def test_invalid_argument_names_argument() -> None:
    err = ck.ShapeError("q", "shape (..., 4)", "shape (3,)")
    assert str(err).startswith("q: expected shape (..., 4)")
    assert isinstance(err, ck.InvalidArgumentError)
