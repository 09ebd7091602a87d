"""A long plant row beside a rail: :func:`cukekin.plant_row` placed where the vehicle meets it."""

from __future__ import annotations

import math

from .._validate import as_float, as_int
from ..collision import PlantRow, plant_row
from ._rail import Rail

__all__ = ["rail_row"]

ROW_DISTANCE = 0.75  # [m] stems from the rail's line: the fruit 0.70 m in front of the arm
FRUIT_HEIGHT = (0.42, 0.72)  # [m] fruit centres above the rail, within the cucumber arm's reach
RAIL_OVERHANG = 0.5  # [m] the rail goes on this far past the first and the last stem


def rail_row(
    fruit: int,
    *,
    seed: int = 0,
    plant_spacing: float = 0.25,
    fruit_per_plant: int = 1,
    row_distance: float = ROW_DISTANCE,
    overhang: float = RAIL_OVERHANG,
) -> tuple[PlantRow, Rail]:
    """A plant row of at least ``fruit`` fruit along the greenhouse's y axis and its rail.

    The row is :func:`cukekin.plant_row` with its stems ``row_distance`` from
    the y axis and its fruit from 0.42 to 0.72 m high (the reach of the
    cucumber arm on the rail); the rail runs along the y axis at height 0,
    ``overhang`` past the first and the last stem, the arm (the default mount)
    facing the row. ``ceil(fruit / fruit_per_plant)`` plants. One fruit per
    plant by default: two on one side of a stem overlap where their heights
    differ by less than a fruit's length, and block each other's approach.

    Args:
        fruit: How many fruit at least, >= 1.
        seed: The row's seed (fruit heights and sides).
        plant_spacing: Between stems [m] > 0.
        fruit_per_plant: Fruit per stem, >= 1.
        row_distance: The stems' distance from the rail's line [m] > 0.
        overhang: The rail past the end stems [m] >= 0 (negative: a rail shorter than the row).

    Returns:
        ``(row, rail)``; the row's ``scene``, ``fruit_names`` and
        ``fruit_centers`` are in the greenhouse frame.

    Example:
        >>> row, rail = rail_row(10)
        >>> len(row.fruit_names), round(rail.length, 2)
        (10, 3.25)
    """
    count = as_int(fruit, "fruit", minimum=1, maximum=100_000)
    per = as_int(fruit_per_plant, "fruit_per_plant", minimum=1, maximum=100)
    spacing = as_float(plant_spacing, "plant_spacing", positive=True, maximum=100.0, unit="m")
    past = as_float(overhang, "overhang", minimum=-1e3, maximum=1e3, unit="m")
    plants = math.ceil(count / per)
    row = plant_row(
        row_distance=row_distance,
        plant_spacing=spacing,
        plants=plants,
        fruit_per_plant=per,
        fruit_height=FRUIT_HEIGHT,
        seed=seed,
    )
    half = 0.5 * (plants - 1) * spacing + past
    if not half > 0:
        half = 1e-3
    rail = Rail.line((0.0, -half, 0.0), (0.0, half, 0.0))
    return row, rail
