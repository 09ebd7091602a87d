"""cukekin.plant_row: the greenhouse row the demo, docs and benchmarks use."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck


def test_row_layout() -> None:
    row = ck.plant_row(plants=4, plant_spacing=0.3, fruit_per_plant=3, row_distance=0.8)
    names = row.scene.names
    assert names[:4] == ("stem0", "stem1", "stem2", "stem3") and names[-1] == "wire"
    assert len(row.fruit_names) == 12 and row.fruit_centers.shape == (12, 3)
    stems = [row.scene[f"stem{i}"] for i in range(4)]
    ys = [s.p0[1] for s in stems if isinstance(s, ck.CapsuleObstacle)]
    np.testing.assert_allclose(ys, [-0.45, -0.15, 0.15, 0.45])
    # Fruit hang 6 cm from their stems on the aisle side, at heights inside the range.
    stem_y = np.repeat([-0.45, -0.15, 0.15, 0.45], 3)
    offset = np.hypot(row.fruit_centers[:, 0] - 0.8, row.fruit_centers[:, 1] - stem_y)
    np.testing.assert_allclose(offset, 0.06, atol=1e-12)
    assert (row.fruit_centers[:, 0] < 0.8).all()  # toward the arm
    assert ((row.fruit_centers[:, 2] >= 0.35) & (row.fruit_centers[:, 2] <= 0.55)).all()
    for name, center in zip(row.fruit_names, row.fruit_centers, strict=True):
        fruit = row.scene[name]
        assert isinstance(fruit, ck.CapsuleObstacle)
        np.testing.assert_allclose(0.5 * (np.array(fruit.p0) + np.array(fruit.p1)), center)
    assert not row.fruit_centers.flags.writeable


def test_seeded() -> None:
    a, b, c = ck.plant_row(seed=3), ck.plant_row(seed=3), ck.plant_row(seed=4)
    np.testing.assert_array_equal(a.fruit_centers, b.fruit_centers)
    assert not np.array_equal(a.fruit_centers, c.fruit_centers)


@pytest.mark.parametrize(
    ("options", "argument"),
    [
        ({"row_distance": -1.0}, "row_distance"),
        ({"plants": 0}, "plants"),
        ({"fruit_per_plant": -1}, "fruit_per_plant"),
        ({"fruit_height": (0.9, 0.5)}, "fruit_height"),
        ({"fruit_height": (0.5, 2.0)}, "fruit_height"),
        ({"wire_height": float("nan")}, "wire_height"),
        ({"seed": -1}, "seed"),
    ],
)
def test_bad_input(options: dict[str, object], argument: str) -> None:
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.plant_row(**options)  # type: ignore[arg-type]
    assert info.value.argument == argument


def _capsule_gap(a: ck.CapsuleObstacle, b: ck.CapsuleObstacle) -> float:
    """Surface distance [m] of two capsules, by dense sampling of both axes (not the code's)."""
    t = np.linspace(0.0, 1.0, 201)[:, None]
    pa = np.array(a.p0) + t * (np.array(a.p1) - np.array(a.p0))
    pb = np.array(b.p0) + t * (np.array(b.p1) - np.array(b.p0))
    axes = float(np.linalg.norm(pa[:, None] - pb[None], axis=-1).min())
    return axes - a.radius - b.radius


def _no_overlaps(row: ck.PlantRow) -> None:
    shapes = [row.scene[name] for name in row.scene.names if name != "wire"]
    capsules = [s for s in shapes if isinstance(s, ck.CapsuleObstacle)]
    for k, one in enumerate(capsules):
        for other in capsules[k + 1 :]:
            if one.name.startswith("stem") and other.name.startswith("stem"):
                continue
            if abs(one.p0[1] - other.p0[1]) > 0.5:  # far apart along the row
                continue
            assert _capsule_gap(one, other) > 0.004, (one.name, other.name)


def test_seed_0_has_no_overlapping_fruit() -> None:
    # was: fruit0_0 and fruit0_1 overlapped (same side, heights 0.2 m apart)
    _no_overlaps(ck.plant_row(seed=0))


@settings(deadline=None, max_examples=30)
@given(st.integers(0, 2**32 - 1))
def test_default_rows_have_no_overlaps_and_the_stated_reach(seed: int) -> None:
    # was: 7 of the 10 fruit of plant_row(seed=0) out of reach of the default arm
    row = ck.plant_row(seed=seed)
    _no_overlaps(row)
    arm = ck.CucumberArm()
    centers = row.fruit_centers
    middle = np.abs(centers[:, 1]) <= 0.41  # the three middle plants
    assert middle.sum() == 6
    assert arm.ik(centers[middle]).ok.all()  # from the default base: 6 of the 10
    for stop in (-0.7, 0.7):  # the rail's next stops meet the others
        near = np.abs(centers[:, 1] - stop) <= 0.41
        assert arm.ik(centers[near] - [0.0, stop, 0.0]).ok.all()


@settings(deadline=None, max_examples=20)
@given(
    st.integers(0, 10_000),
    st.integers(1, 6),
    st.integers(0, 3),
    st.floats(0.12, 0.6),
)
def test_rows_never_overlap(seed: int, plants: int, per_plant: int, spacing: float) -> None:
    try:
        row = ck.plant_row(
            seed=seed, plants=plants, fruit_per_plant=per_plant, plant_spacing=spacing
        )
    except ck.InvalidArgumentError as error:  # too crowded: said, never built overlapping
        assert error.argument == "fruit_per_plant"
        return
    _no_overlaps(row)


def test_too_many_fruit_are_refused() -> None:
    with pytest.raises(ck.InvalidArgumentError, match=r"^fruit_per_plant: expected as many fruit"):
        ck.plant_row(fruit_per_plant=8)
    row = ck.plant_row(fruit_per_plant=6, fruit_height=(0.2, 1.3))  # tall enough for two levels
    _no_overlaps(row)
