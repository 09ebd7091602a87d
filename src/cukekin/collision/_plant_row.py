"""A greenhouse plant row from a few numbers: stems, hanging fruit, a support wire.

High-wire cucumber crops grow along a row of vertical stems, each held up by a
string from a horizontal support wire; the fruit hang beside the stems. The row
runs along the base frame's y axis at ``x = row_distance``, in front of the arm,
and the harvester's rail runs beside it along y: the fruit hang where the arm
meets them from a stop of the rail (see :func:`plant_row`), and never overlap.
"""

from __future__ import annotations

import math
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
_FRUIT_OFFSET = 0.06  # [m] fruit axis from the stem axis
_SLOTS = (-60.0, 0.0, 60.0)  # [deg] where around the stem a fruit hangs: 0 toward the aisle
_GAP = 0.005  # [m] least clearance between two fruit, and a fruit and a stem
_TRIES = 64  # random heights tried per fruit before the row is refused as too crowded
_HALF_AXIS = np.array([0.0, 0.0, 0.5 * _FRUIT_LENGTH])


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


def _gaps(bottom: FloatArray, top: FloatArray, bottoms: FloatArray, tops: FloatArray) -> FloatArray:
    """Distances [m] from a vertical segment to vertical segments ``(K, 3)``, bottoms below tops."""
    horizontal = np.hypot(bottoms[:, 0] - bottom[0], bottoms[:, 1] - bottom[1])
    vertical = np.maximum(0.0, np.maximum(bottoms[:, 2] - top[2], bottom[2] - tops[:, 2]))
    gaps: FloatArray = np.hypot(horizontal, vertical)
    return gaps


def plant_row(
    *,
    row_distance: float = 0.75,
    plant_spacing: float = 0.35,
    plants: int = 5,
    stem_height: float = 1.4,
    fruit_per_plant: int = 2,
    fruit_height: tuple[float, float] = (0.35, 0.55),
    wire_height: float = 1.5,
    seed: int = 0,
) -> PlantRow:
    """Build a row of ``plants`` stems along y, centred on y = 0, with hanging fruit.

    Each stem is a vertical capsule (radius 6 mm) from the floor to
    ``stem_height``; the wire a horizontal capsule (radius 3 mm) along the row
    at ``wire_height``. Each fruit is a vertical capsule (radius 18 mm, 25 cm
    axis) 6 cm from its stem's axis, in one of three places around it on the
    aisle side (toward the arm, or 60 degrees to either side), its centre at a
    height drawn uniformly from ``fruit_height``; a plant's first three fruit
    take the three places in a seeded order. No two fruit, and no fruit and
    stem, come within 5 mm of each other: a fruit whose drawn height would
    touch another is drawn again (seeded: the same ``seed`` gives the same row).

    Where the harvester meets them: the default heights, 0.35 to 0.55 m, are
    those the default :class:`~cukekin.CucumberArm` reaches with the wrist level
    from a stop of its rail (the base at ``y = y_stop``, x = z = 0) at every
    fruit within 0.4 m of the stop along the row. From the default base (the
    origin) that is every fruit of the three middle plants of the default five,
    6 of the 10; the rail's next stops, ``y = +-0.7`` m (two plant spacings),
    meet the others. tests/test_plant_row.py checks both over seeds.

    Args:
        row_distance: Distance of the stems from the base's z axis [m] > 0.
        plant_spacing: Distance between stems along the row [m] > 0.
        plants: Number of stems, >= 1.
        stem_height: Top of the stems [m] > 0.
        fruit_per_plant: Fruit per stem, >= 0.
        fruit_height: Range ``(low, high)`` of the fruit centres' heights [m].
        wire_height: Height of the support wire [m] > 0.
        seed: Seed of the fruit heights and places.

    Returns:
        A :class:`PlantRow`.

    Raises:
        InvalidArgumentError: a value that is not finite and > 0, a count
            below its minimum, a fruit height range that is not increasing
            or leaves the stem, or more fruit than fit without touching
            (``fruit_per_plant`` is named: widen ``fruit_height`` or space
            the plants further apart).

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
    stems = [(np.array([distance, y, 0.0]), np.array([distance, y, height])) for y in ys]
    for i, (bottom, top) in enumerate(stems):
        scene.add_capsule(bottom, top, _STEM_RADIUS, f"stem{i}")
    stem_bottoms = np.array([b for b, _ in stems]).reshape(-1, 3)
    stem_tops = np.array([t for _, t in stems]).reshape(-1, 3)
    # Only plants this close (in indices) can hold a fruit or stem within reach of a fruit.
    # How many neighbours a fruit can touch (a subnormal spacing gives inf: every plant).
    reach_in_plants = (2.0 * _FRUIT_OFFSET + 2.0 * _FRUIT_RADIUS + _GAP) / spacing
    near = count if reach_in_plants >= count else math.ceil(reach_in_plants)
    fruit: list[FloatArray] = []  # the centres, plant by plant
    first: list[int] = []  # index of each plant's first fruit in ``fruit``
    names: list[str] = []
    for i, y in enumerate(ys):
        first.append(len(fruit))
        order = rng.permutation(len(_SLOTS))
        lo, hi = max(0, i - near), min(count, i + near + 1)
        for k in range(per_plant):
            angle = math.radians(_SLOTS[int(order[k % len(_SLOTS)])])
            xy = (distance - _FRUIT_OFFSET * math.cos(angle), y + _FRUIT_OFFSET * math.sin(angle))
            others = np.array(fruit[first[lo] :]).reshape(-1, 3)
            center = _free_place(
                rng, xy, (low, high), others, (stem_bottoms[lo:hi], stem_tops[lo:hi])
            )
            if center is None:
                raise InvalidArgumentError(
                    "fruit_per_plant",
                    f"as many fruit as fit {_GAP * 1e3:g} mm apart in fruit_height "
                    f"({low:g} .. {high:g} m) with plant_spacing {spacing:g} m (widen the "
                    "heights or space the plants further apart)",
                    f"{per_plant}: fruit {k} of plant {i} has no free place",
                )
            bottom, top = center - _HALF_AXIS, center + _HALF_AXIS
            names.append(scene.add_capsule(bottom, top, _FRUIT_RADIUS, f"fruit{i}_{k}"))
            fruit.append(center)
    reach = 0.5 * (count - 1) * spacing + 0.2
    scene.add_capsule((distance, -reach, wire), (distance, reach, wire), _WIRE_RADIUS, "wire")
    centers = np.array(fruit, dtype=np.float64).reshape(-1, 3)
    return PlantRow(scene, tuple(names), frozen(centers), frozen(np.array([-1.0, 0.0, 0.0])))


def _free_place(
    rng: np.random.Generator,
    xy: tuple[float, float],
    heights: tuple[float, float],
    others: FloatArray,
    stems: tuple[FloatArray, FloatArray],
) -> FloatArray | None:
    """A fruit centre at ``xy`` and a drawn height clear of the fruit ``others`` and the stems.

    None when :data:`_TRIES` drawn heights all touch something.
    """
    fruit_clear = 2.0 * _FRUIT_RADIUS + _GAP
    stem_clear = _FRUIT_RADIUS + _STEM_RADIUS + _GAP
    other_bottoms, other_tops = others - _HALF_AXIS, others + _HALF_AXIS
    for _ in range(_TRIES):
        center = np.array([xy[0], xy[1], rng.uniform(*heights)])
        bottom, top = center - _HALF_AXIS, center + _HALF_AXIS
        if (_gaps(bottom, top, other_bottoms, other_tops) >= fruit_clear).all() and (
            _gaps(bottom, top, *stems) >= stem_clear
        ).all():
            return center
    return None
