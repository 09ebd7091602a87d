"""cukekin.Rail: the base pose along a line or a polyline, its limits, the mount."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck


def test_line_with_the_default_mount_faces_right() -> None:
    rail = ck.Rail.line((0.0, -2.0, 0.1), (0.0, 2.0, 0.1))
    assert rail.length == pytest.approx(4.0)
    frame = rail.base_to_greenhouse(1.5)
    # Along +y, the base's x points to the right of the travel (+x), y along it, z up.
    np.testing.assert_allclose(frame[:3, :3], np.eye(3), atol=1e-15)
    np.testing.assert_allclose(frame[:3, 3], [0.0, -0.5, 0.1])
    np.testing.assert_allclose(rail.to_base(1.5, [0.7, -0.5, 0.6]), [0.7, 0.0, 0.5])


def test_polyline_frames_turn_with_the_segments() -> None:
    rail = ck.Rail(np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [2.0, 3.0, 0.0]]))
    assert rail.length == pytest.approx(5.0)
    np.testing.assert_array_equal(rail.segment([0.0, 1.0, 2.0, 4.0, 5.0]), [0, 0, 1, 1, 1])
    first, second = rail.carriage_to_greenhouse([1.0, 3.5])
    np.testing.assert_allclose(first[:3, 0], [1.0, 0.0, 0.0])
    np.testing.assert_allclose(second[:3, 0], [0.0, 1.0, 0.0])
    np.testing.assert_allclose(second[:3, 3], [2.0, 1.5, 0.0])
    for frame in (first, second):  # rigid, z up
        np.testing.assert_allclose(frame[:3, :3].T @ frame[:3, :3], np.eye(3), atol=1e-14)
        np.testing.assert_allclose(frame[:3, 2], [0.0, 0.0, 1.0])
    np.testing.assert_allclose(
        rail.project([[1.0, 0.5, 0.0], [2.5, 2.0, 1.0], [-1.0, 0.0, 0.0]]), [1.0, 4.0, -1.0]
    )


@settings(max_examples=40, deadline=None)
@given(st.floats(0.0, 5.0), st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3))
def test_to_base_inverts_base_to_greenhouse(s: float, point: list[float]) -> None:
    rail = ck.Rail(np.array([[0.0, 0.0, 0.2], [2.0, 0.0, 0.2], [2.0, 3.0, 0.4]]))
    local = rail.to_base(s, point)
    back = rail.base_to_greenhouse(s) @ np.append(local, 1.0)
    np.testing.assert_allclose(back[:3], point, atol=1e-12)


def test_tool_pose_composes_base_and_arm() -> None:
    arm = ck.CucumberArm()
    rail = ck.Rail.line((1.0, 0.0, 0.0), (1.0, 10.0, 0.0))
    q = np.array([0.1, 0.5, -0.4, -0.1])
    pose = rail.tool_to_greenhouse(arm, 3.0, q)
    np.testing.assert_allclose(pose, rail.base_to_greenhouse(3.0) @ arm.fk(q))


def test_stops_cover_the_limits() -> None:
    rail = ck.Rail(np.array([[0.0, 0.0, 0.0], [0.0, 10.0, 0.0]]), s_min=1.0, s_max=4.0)
    stops = rail.stops(0.7)
    assert stops[0] == 1.0 and stops[-1] == 4.0 and np.diff(stops).max() <= 0.7 + 1e-12


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"points": [[0, 0, 0]]}, "points"),
        ({"points": [[0, 0, 0], [0, 0, 0]]}, "points"),
        ({"points": [[0, 0, 0], [0, 0, 1]]}, "points"),
        ({"points": [[0, 0, 0], [np.nan, 1, 0]]}, "points"),
        ({"points": [[0, 0, 0], [0, 2e6, 0]]}, "points"),
        ({"points": np.c_[np.zeros(1001), np.arange(1001.0), np.zeros(1001)]}, "points"),
        ({"points": [[0, 0, 0], [0, 1, 0]], "s_min": -1.0}, "s_min"),
        ({"points": [[0, 0, 0], [0, 1, 0]], "s_max": 2.0}, "s_max"),
        ({"points": [[0, 0, 0], [0, 1, 0]], "s_min": 0.5, "s_max": 0.5}, "s_max"),
        (
            {"points": [[0, 0, 0], [0, 1, 0]], "transform_base_to_carriage": np.ones((4, 4))},
            "transform_base_to_carriage",
        ),
    ],
)
def test_bad_rails(kwargs: dict[str, object], argument: str) -> None:
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.Rail(**kwargs)  # type: ignore[arg-type]
    assert info.value.argument == argument


def test_positions_outside_the_limits_are_refused() -> None:
    rail = ck.Rail.line((0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    with pytest.raises(ck.InvalidArgumentError, match="limits") as info:
        rail.base_to_greenhouse(1.5)
    assert info.value.argument == "s"
    assert "length 1.000 m" in repr(rail)
