"""What the viewer draws of a rail row: the rail, the stops and the fruit, coloured.

The view layer does not import :mod:`cukekin.rail` (the two sit side by side):
a reachability table and a row plan are read by their attributes, as the
scene's obstacles are. A table needs ``fruit`` ``(N, 3)``, ``stops`` ``(M,)``
and ``stops_reaching`` ``(N,)``; a plan needs ``rail``, ``fruit`` and
``stops`` (each with ``s`` and ``fruit``); a rail needs ``points`` ``(K, 3)``,
``carriage_to_greenhouse(s)`` and ``base_to_greenhouse(s)``.

Everything is drawn in the arm's base frame at one stop ``s`` (the viewer's arm
stands at its base's origin), so the arm stands where the vehicle would put it
and a stop's trajectory plays in place.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from .._errors import CukekinError, InvalidArgumentError
from .._typing import FloatArray
from .._validate import describe
from ._nodes import add_shapes, kind_rows
from ._shapes import Shape, read_scene

__all__ = [
    "RAIL_COLOR",
    "STOP_COLORS",
    "UNREACHABLE_COLOR",
    "RowDrawing",
    "add_row",
    "count_color",
    "plan_drawing",
    "reach_drawing",
]

RAIL_COLOR = (90, 90, 100)  # [RGB] dark grey: the rail's polyline
UNREACHABLE_COLOR = (200, 40, 200)  # [RGB] magenta: no stop reaches the fruit (not on any scale)
FEW_COLOR = np.array([230, 120, 20.0])  # orange: one stop reaches it (fragile)
MANY_COLOR = np.array([30, 110, 230.0])  # blue: the most stops of the row reach it
STOP_COLORS = (  # [RGB] one per stop of a plan, in turn (none is magenta, the unreachable's)
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (23, 190, 207),
    (188, 189, 34),
)
FRUIT_RADIUS = 0.025  # [m]
STOP_RADIUS = 0.04  # [m]
LEGEND_ROWS = 8  # the most count or stop entries the legend lists
MAX_SPHERES = 2000  # more fruit are one point cloud (a node each costs the page ~1 ms a frame)


@dataclass(frozen=True, eq=False)
class RowDrawing:
    """A row as the viewer draws it, in the base frame at ``s`` [m].

    Attributes:
        s: The stop whose base frame everything is in [m].
        rail: The rail's polyline [m], shape ``(K, 3)``.
        stops: The stop markers' positions [m], shape ``(M, 3)``.
        stop_colors: Their colours [RGB], ``M`` of them.
        fruit: The fruit [m], shape ``(N, 3)``.
        fruit_colors: Their colours [RGB], ``N`` of them.
        legend: ``(label, colour)`` rows for the panel's legend.
        shapes: The plant's obstacles, in the same frame.
    """

    s: float
    rail: FloatArray
    stops: FloatArray
    stop_colors: tuple[tuple[int, int, int], ...]
    fruit: FloatArray
    fruit_colors: tuple[tuple[int, int, int], ...]
    legend: tuple[tuple[str, tuple[int, int, int]], ...]
    shapes: tuple[Shape, ...] = ()


def _moved(scene: Any, transform: FloatArray) -> tuple[Shape, ...]:
    """The obstacles of ``scene`` (greenhouse frame), moved by ``transform``."""
    shapes, _ = read_scene(scene)
    rotation, offset = transform[:3, :3], transform[:3, 3]
    out = []
    for shape in shapes:
        points = _apply(transform, shape.points) if shape.kind == "points" else shape.points
        out.append(
            replace(
                shape,
                center=rotation @ shape.center + offset,
                rotation=rotation @ shape.rotation,
                points=points,
            )
        )
    return tuple(out)


def _attribute(value: Any, name: str, argument: str, expected: str) -> Any:
    out = getattr(value, name, None)
    if out is None:
        raise InvalidArgumentError(argument, expected, describe(value))
    return out


def _points(value: Any, argument: str, shape: str) -> FloatArray:
    try:
        out = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidArgumentError(argument, shape, describe(value)) from None
    if out.ndim != 2 or out.shape[1] != 3 or not np.isfinite(out).all():
        raise InvalidArgumentError(argument, f"finite {shape}", describe(out))
    return out


def _frame(rail: Any, s: float, argument: str) -> tuple[FloatArray, FloatArray]:
    """The rail's points and the transform greenhouse -> base at ``s``."""
    expected = "a Rail (points, base_to_greenhouse, carriage_to_greenhouse)"
    polyline = _points(_attribute(rail, "points", argument, expected), argument, "(K, 3) points")
    for name in ("base_to_greenhouse", "carriage_to_greenhouse"):
        if not callable(getattr(rail, name, None)):
            raise InvalidArgumentError(argument, expected, describe(rail))
    base = np.asarray(rail.base_to_greenhouse(s), dtype=np.float64)
    inverse = np.eye(4)
    inverse[:3, :3] = base[:3, :3].T
    inverse[:3, 3] = -base[:3, :3].T @ base[:3, 3]
    return polyline, inverse


def _apply(transform: FloatArray, points: FloatArray) -> FloatArray:
    out: FloatArray = points @ transform[:3, :3].T + transform[:3, 3]
    return out


def _on_rail(rail: Any, s: FloatArray, transform: FloatArray, argument: str) -> FloatArray:
    """The carriage's origin at each stop ``s``, in the base frame ``transform`` maps to."""
    if s.size == 0:
        return np.zeros((0, 3))
    try:
        origins = np.asarray(rail.carriage_to_greenhouse(s), dtype=np.float64)[..., :3, 3]
    except CukekinError as error:  # stops of another rail
        raise InvalidArgumentError(
            argument, "stops within the rail's limits (the same rail)", str(error)
        ) from None
    return _apply(transform, origins.reshape(-1, 3))


def count_color(count: int, most: int) -> tuple[int, int, int]:
    """The colour of a fruit that ``count`` of at most ``most`` stops reach [RGB].

    0: :data:`UNREACHABLE_COLOR`; 1 to ``most``: orange to blue, linearly.
    """
    if count <= 0:
        return UNREACHABLE_COLOR
    w = 0.0 if most <= 1 else (count - 1) / (most - 1)
    rgb = np.rint((1.0 - w) * FEW_COLOR + w * MANY_COLOR).astype(int)
    return int(rgb[0]), int(rgb[1]), int(rgb[2])


def _count_legend(counts: np.ndarray) -> list[tuple[str, tuple[int, int, int]]]:
    most = int(counts.max(initial=0))
    present = sorted({int(c) for c in counts if c > 0})
    if len(present) > LEGEND_ROWS:  # a few, evenly, the ends kept
        picks = np.linspace(0, len(present) - 1, LEGEND_ROWS).round().astype(int)
        present = sorted({present[k] for k in picks})
    rows = [
        (f"fruit: {c} stop{'s' if c != 1 else ''} reach it", count_color(c, most)) for c in present
    ]
    if (counts == 0).any():
        rows.insert(0, ("fruit: no stop reaches it", UNREACHABLE_COLOR))
    return [("rail", RAIL_COLOR), *rows]


def reach_drawing(table: Any, rail: Any, s: Any = None, scene: Any = None) -> RowDrawing:
    """What :meth:`cukekin.Viewer.show_reach` draws of a reachability table.

    Raises:
        InvalidArgumentError: a ``table`` or ``rail`` without the attributes
            it is read by, or shapes that disagree.
    """
    expected = "a RowReach (fruit, stops, stops_reaching)"
    fruit = _points(_attribute(table, "fruit", "table", expected), "table", "fruit (N, 3)")
    try:
        stops = np.array(_attribute(table, "stops", "table", expected), dtype=np.float64)
        counts = np.array(_attribute(table, "stops_reaching", "table", expected), dtype=np.int64)
    except (TypeError, ValueError):
        raise InvalidArgumentError("table", expected, describe(table)) from None
    if stops.ndim != 1 or counts.shape != (fruit.shape[0],) or fruit.shape[0] == 0:
        raise InvalidArgumentError(
            "table", "a table of N >= 1 fruit, M stops and N stop counts", repr(table)
        )
    if s is None:
        s = float(stops[stops.size // 2]) if stops.size else getattr(rail, "s_min", 0.0)
    polyline, transform = _frame(rail, s, "rail")
    most = int(counts.max(initial=0))
    shapes = _moved(scene, transform)
    return RowDrawing(
        s=float(s),
        rail=_apply(transform, polyline),
        stops=_on_rail(rail, stops, transform, "table"),
        stop_colors=(RAIL_COLOR,) * stops.size,
        fruit=_apply(transform, fruit),
        fruit_colors=tuple(count_color(int(c), most) for c in counts),
        legend=(*_count_legend(counts), *kind_rows(list(shapes))),
        shapes=shapes,
    )


def plan_drawing(plan: Any, stop: int = 0, scene: Any = None) -> RowDrawing:
    """What :meth:`cukekin.Viewer.show_row_plan` draws of a plan, in stop ``stop``'s base frame.

    Raises:
        InvalidArgumentError: not a plan (no ``rail``, ``fruit``, ``stops``),
            a plan without stops, or a bad ``stop``.
    """
    expected = "a RowPlan (rail, fruit, stops)"
    rail = _attribute(plan, "rail", "plan", expected)
    fruit = _points(_attribute(plan, "fruit", "plan", expected), "plan", "fruit (N, 3)")
    stops = _attribute(plan, "stops", "plan", expected)
    if not isinstance(stops, (tuple, list)) or not all(
        hasattr(x, "s") and hasattr(x, "fruit") for x in stops
    ):
        raise InvalidArgumentError("plan", expected, describe(plan))
    if not stops:
        raise InvalidArgumentError("plan", "a plan with at least one stop", repr(plan))
    if isinstance(stop, bool) or not isinstance(stop, (int, np.integer)):
        raise InvalidArgumentError("stop", f"a stop index in [0, {len(stops)})", describe(stop))
    if not 0 <= stop < len(stops):
        raise InvalidArgumentError("stop", f"a stop index in [0, {len(stops)})", repr(stop))
    s = np.array([float(x.s) for x in stops])
    try:
        polyline, transform = _frame(rail, float(s[stop]), "plan")
    except CukekinError as error:
        if getattr(error, "argument", None) == "plan":
            raise
        raise InvalidArgumentError("plan", "stops within its rail's limits", str(error)) from None
    colors = [UNREACHABLE_COLOR] * fruit.shape[0]
    for k, x in enumerate(stops):
        for i in x.fruit:
            if not 0 <= int(i) < fruit.shape[0]:
                raise InvalidArgumentError("plan", f"fruit indices < {fruit.shape[0]}", repr(i))
            colors[int(i)] = STOP_COLORS[k % len(STOP_COLORS)]
    rows = [("rail", RAIL_COLOR)]
    for k, x in enumerate(stops[:LEGEND_ROWS]):
        label = f"stop {k} (s = {float(x.s):.2f} m): {len(x.fruit)} fruit"
        rows.append((label, STOP_COLORS[k % len(STOP_COLORS)]))
    if len(stops) > LEGEND_ROWS:
        rows.append((f"... {len(stops) - LEGEND_ROWS} more stops, colours in turn", RAIL_COLOR))
    if UNREACHABLE_COLOR in colors:
        rows.append(("fruit no stop picks", UNREACHABLE_COLOR))
    shapes = _moved(scene, transform)
    return RowDrawing(
        s=float(s[stop]),
        rail=_apply(transform, polyline),
        stops=_on_rail(rail, s, transform, "plan"),
        stop_colors=tuple(STOP_COLORS[k % len(STOP_COLORS)] for k in range(len(stops))),
        fruit=_apply(transform, fruit),
        fruit_colors=tuple(colors),
        legend=(*rows, *kind_rows(list(shapes))),
        shapes=shapes,
    )


def add_row(server: Any, drawing: RowDrawing) -> list[Any]:
    """Add a row's nodes under ``/row`` to a viser server; returns their handles."""
    scene = server.scene
    handles = add_shapes(server, list(drawing.shapes), "/row/scene")[0]
    segments = np.stack([drawing.rail[:-1], drawing.rail[1:]], axis=1)
    handles.append(
        scene.add_line_segments(
            "/row/rail", segments, colors=RAIL_COLOR, thickness=4.0, thickness_units="screen"
        )
    )
    for k, (point, color) in enumerate(zip(drawing.stops, drawing.stop_colors, strict=True)):
        handles.append(
            scene.add_icosphere(
                f"/row/stops/{k}",
                radius=STOP_RADIUS,
                color=color,
                position=point,
                cast_shadow=False,
                receive_shadow=False,
            )
        )
    if len(drawing.fruit) > MAX_SPHERES:
        colors = np.array(drawing.fruit_colors, dtype=np.uint8).reshape(-1, 3)
        handles.append(
            scene.add_point_cloud(
                "/row/fruit",
                drawing.fruit,
                colors=colors,
                point_size=2 * FRUIT_RADIUS,
                point_shape="circle",
                precision="float32",  # float16 is 3 cm off 50 m down the row
            )
        )
        return handles
    for i, (point, color) in enumerate(zip(drawing.fruit, drawing.fruit_colors, strict=True)):
        handles.append(
            scene.add_icosphere(
                f"/row/fruit/{i}",
                radius=FRUIT_RADIUS,
                color=color,
                position=point,
                cast_shadow=False,
                receive_shadow=False,
            )
        )
    return handles
