"""cukekin.plant_row: the greenhouse row the demo, docs and benchmarks use."""

from __future__ import annotations

import numpy as np
import pytest

import cukekin as ck


def test_row_layout() -> None:
    row = ck.plant_row(plants=4, plant_spacing=0.3, fruit_per_plant=3, row_distance=0.8)
    names = row.scene.names
    assert names[:4] == ("stem0", "stem1", "stem2", "stem3") and names[-1] == "wire"
    assert len(row.fruit_names) == 12 and row.fruit_centers.shape == (12, 3)
    stems = [row.scene[f"stem{i}"] for i in range(4)]
    ys = [s.p0[1] for s in stems if isinstance(s, ck.CapsuleObstacle)]
    np.testing.assert_allclose(ys, [-0.45, -0.15, 0.15, 0.45])
    # Fruit hang 5 cm in front of their stems, at heights inside the range, centred.
    np.testing.assert_allclose(row.fruit_centers[:, 0], 0.75)
    assert ((row.fruit_centers[:, 2] >= 0.45) & (row.fruit_centers[:, 2] <= 0.85)).all()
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
