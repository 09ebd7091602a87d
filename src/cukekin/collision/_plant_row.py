"""A greenhouse plant row from a few numbers: stems, hanging fruit, a support wire.

High-wire cucumber crops grow along a row of vertical stems, each held up by a
string from a horizontal support wire; the fruit hang beside the stems. The row
runs along the base frame's y axis at ``x = row_distance``, in front of the arm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import FloatArray
from .._validate import as_float, as_int, frozen
from ._scene import Scene

__all__ = ["PlantRow", "plant_row"]

_STEM_RADIUS = 0.006  # [m] a cucumber stem
_FRUIT_RADIUS = 0.018  # [m] a harvest-ready cucumber
_FRUIT_LENGTH = 0.25  # [m] its axis (the capsule is two radii longer)
_WIRE_RADIUS = 0.003  # [m] the support wire
_MAX = 1000.0  # [m] larger lengths are a unit mistake
_FRUIT_OFFSET = 0.05  # [m] fruit axis from the stem axis, toward the aisle and sideways


@dataclass(frozen=True, eq=False)
class PlantRow:
    """A plant row's scene and where its fruit hang.

    Attributes:
        scene: The obstacles: ``stem<i>``, ``fruit<i>_<k>``, ``wire``.
        fruit_names: The fruit obstacles' names, plant by plant.
        fruit_centers: Each fruit's centre [m], base frame, shape ``(F, 3)``:
            where the gripper grasps it.
        aisle_direction: Unit vector from the row toward the arm (the
            direction a fruit is approached from, reversed), shape ``(3,)``.
    """

    scene: Scene
    fruit_names: tuple[str, ...]
    fruit_centers: FloatArray
    aisle_direction: FloatArray


def plant_row(
    *,
    row_distance: float = 0.75,
    plant_spacing: float = 0.35,
    plants: int = 5,
    stem_height: float = 1.4,
    fruit_per_plant: int = 2,
    fruit_height: tuple[float, float] = (0.45, 0.85),
    wire_height: float = 1.5,
    seed: int = 0,
) -> PlantRow:
    """Build a row of ``plants`` stems along y, centred on y = 0, with hanging fruit.

    Each stem is a vertical capsule (radius 6 mm) from the floor to
    ``stem_height``; each fruit a vertical capsule (radius 18 mm, 25 cm axis)
    5 cm in front of its stem (toward the arm) and 5 cm to one side, its
    centre at a height drawn uniformly from ``fruit_height`` (seeded: the same
    ``seed`` gives the same row); the wire a horizontal capsule (radius 3 mm)
    along the row at ``wire_height``.

    Args:
        row_distance: Distance of the stems from the base's z axis [m] > 0.
        plant_spacing: Distance between stems along the row [m] > 0.
        plants: Number of stems, >= 1.
        stem_height: Top of the stems [m] > 0.
        fruit_per_plant: Fruit per stem, >= 0.
        fruit_height: Range ``(low, high)`` of the fruit centres' heights [m].
        wire_height: Height of the support wire [m] > 0.
        seed: Seed of the fruit heights and sides.

    Returns:
        A :class:`PlantRow`.

    Raises:
        InvalidArgumentError: a value that is not finite and > 0, a count
            below its minimum, a fruit height range that is not increasing
            or leaves the stem.

    Example:
        >>> row = plant_row(plants=3, fruit_per_plant=1)
        >>> row.scene.names
        ('stem0', 'stem1', 'stem2', 'fruit0_0', 'fruit1_0', 'fruit2_0', 'wire')
    """
    distance = as_float(row_distance, "row_distance", positive=True, maximum=_MAX, unit="m")
    spacing = as_float(plant_spacing, "plant_spacing", positive=True, maximum=_MAX, unit="m")
    count = as_int(plants, "plants", minimum=1, maximum=10_000)
    height = as_float(stem_height, "stem_height", positive=True, maximum=_MAX, unit="m")
    per_plant = as_int(fruit_per_plant, "fruit_per_plant", minimum=0, maximum=100)
    wire = as_float(wire_height, "wire_height", positive=True, maximum=_MAX, unit="m")
    try:
        low, high = (as_float(v, "fruit_height", unit="m") for v in fruit_height)
    except (TypeError, ValueError) as exc:
        raise InvalidArgumentError(
            "fruit_height", "a pair (low, high) [m]", repr(fruit_height)
        ) from exc
    half = 0.5 * _FRUIT_LENGTH + _FRUIT_RADIUS
    if not half <= low <= high <= height:
        raise InvalidArgumentError(
            "fruit_height",
            f"{half:g} m <= low <= high <= stem_height ({height:g} m)",
            repr(fruit_height),
        )
    seed = as_int(seed, "seed", minimum=0)
    rng = np.random.default_rng(seed)
    scene = Scene()
    ys = (np.arange(count) - 0.5 * (count - 1)) * spacing
    for i, y in enumerate(ys):
        scene.add_capsule((distance, y, 0.0), (distance, y, height), _STEM_RADIUS, f"stem{i}")
    names: list[str] = []
    centers: list[FloatArray] = []
    for i, y in enumerate(ys):
        heights = np.sort(rng.uniform(low, high, per_plant))
        sides = rng.choice([-1.0, 1.0], per_plant)
        for k in range(per_plant):
            center = np.array([distance - _FRUIT_OFFSET, y + sides[k] * _FRUIT_OFFSET, heights[k]])
            half_axis = np.array([0.0, 0.0, 0.5 * _FRUIT_LENGTH])
            top, bottom = center + half_axis, center - half_axis
            names.append(scene.add_capsule(bottom, top, _FRUIT_RADIUS, f"fruit{i}_{k}"))
            centers.append(center)
    reach = 0.5 * (count - 1) * spacing + 0.2
    scene.add_capsule((distance, -reach, wire), (distance, reach, wire), _WIRE_RADIUS, "wire")
    fruit = np.array(centers, dtype=np.float64).reshape(-1, 3)
    return PlantRow(scene, tuple(names), frozen(fruit), frozen(np.array([-1.0, 0.0, 0.0])))
