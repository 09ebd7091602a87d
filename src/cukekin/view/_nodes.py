"""The scene nodes a viewer adds: obstacles, targets, the ground, the camera, and their colours."""

from __future__ import annotations

import html
import math
from typing import Any

import numpy as np

from .._typing import FloatArray
from ._arm_geometry import END_EFFECTOR_COLOR
from ._meshes import box_mesh, capsule_mesh, sphere_mesh
from ._shapes import Shape

__all__ = [
    "FRUIT_COLOR",
    "OBSTACLE_COLOR",
    "PATH_COLOR",
    "STEM_COLOR",
    "TARGET_COLOR",
    "WIRE_COLOR",
    "add_scene",
    "add_shapes",
    "kind_rows",
    "legend",
    "legend_html",
    "legend_rows",
    "shape_color",
    "frame_camera",
    "shape_mesh",
    "shape_points",
    "wxyz",
]

OBSTACLE_COLOR = (40, 150, 60)  # [RGB] green: the plant (leaves, and any obstacle not named)
FRUIT_COLOR = (175, 205, 40)  # [RGB] yellow-green: a fruit obstacle (named "fruit...")
STEM_COLOR = (120, 95, 60)  # [RGB] brown-grey: a stem ("stem...")
WIRE_COLOR = (150, 150, 160)  # [RGB] grey: the support wire, posts, the crate ("wire...")
PLANE_COLOR = (120, 200, 120)
TARGET_COLOR = (220, 30, 30)  # red: the fruit to pick
PATH_COLOR = (30, 90, 220)  # blue: where the tool goes
TARGET_RADIUS = 0.03  # [m]
PLANE_SIZE = 2.0  # [m] edge of the square that stands for a half-space's plane
VIEW_DIRECTION = np.array([-1.0, -0.9, 0.8])  # from the look-at point: behind the arm, left


def wxyz(rotation: FloatArray) -> FloatArray:
    """The unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method)."""
    m = rotation
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(1.0 + trace)
        q = [s / 4, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] >= m[1, 1] and m[0, 0] >= m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] >= m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4]
    quat = np.array(q, dtype=np.float64)
    return np.asarray(quat / np.linalg.norm(quat), dtype=np.float64)


_KINDS = (  # (name prefixes, what the legend calls them, colour), first match first
    (("fruit", "cucumber"), "fruit (obstacle)", FRUIT_COLOR),
    (("stem",), "stems", STEM_COLOR),
    (("leaf", "leaves"), "leaves", OBSTACLE_COLOR),
    (("wire", "post", "crate"), "wires, posts, crates", WIRE_COLOR),
)


def _kind(shape: Shape) -> tuple[str, tuple[int, int, int]]:
    name = shape.name.lower()
    if shape.kind == "plane":
        return "keep-out planes", PLANE_COLOR
    for prefixes, label, color in _KINDS:
        if name.startswith(prefixes):
            return label, color
    return "plant, other obstacles", OBSTACLE_COLOR


def shape_color(shape: Shape) -> tuple[int, int, int]:
    """An obstacle's colour [RGB], by its name: fruit, stems, leaves, wires, the rest."""
    return _kind(shape)[1]


def _swatch(color: tuple[int, int, int]) -> str:
    r, g, b = color
    return (
        f'<span style="display:inline-block;width:0.9em;height:0.9em;margin-right:0.4em;'
        f'vertical-align:middle;background:rgb({r},{g},{b})"></span>'
    )


def legend(shapes: list[Shape], targets: int, arm_color: tuple[int, int, int], tool: bool) -> str:
    """The panel's legend: one swatch per colour on the page (HTML); see :func:`legend_rows`."""
    return legend_html(legend_rows(shapes, targets, arm_color, tool))


def legend_rows(
    shapes: list[Shape], targets: int, arm_color: tuple[int, int, int], tool: bool
) -> list[tuple[str, tuple[int, int, int]]]:
    """The legend's ``(label, colour)`` rows: one per colour on the page.

    Args:
        shapes: The obstacles drawn.
        targets: How many target points are drawn.
        arm_color: The arm's colour [RGB].
        tool: Whether an end-effector is drawn.
    """
    rows = [("arm", arm_color)]
    if tool:
        rows.append(("gripper and cutter (checked)", END_EFFECTOR_COLOR))
    rows += kind_rows(shapes)
    if targets:
        rows.append(("targets", TARGET_COLOR))
    rows.append(("tool path", PATH_COLOR))
    return rows


def legend_html(rows: list[tuple[str, tuple[int, int, int]]]) -> str:
    """A legend of ``(label, colour [RGB])`` rows, one swatch each (HTML; labels escaped)."""
    lines = "".join(f"<div>{_swatch(color)}{html.escape(label)}</div>" for label, color in rows)
    return f'<div style="font-size:0.85em;line-height:1.5">{lines}</div>'


def kind_rows(shapes: list[Shape]) -> list[tuple[str, tuple[int, int, int]]]:
    """The legend's ``(label, colour)`` rows of the obstacles' kinds, in order of appearance."""
    seen: dict[str, tuple[int, int, int]] = {}
    for shape in shapes:
        label, color = _kind(shape)
        seen.setdefault(label, color)
    return list(seen.items())


def shape_mesh(shape: Shape) -> tuple[FloatArray, Any]:
    if shape.kind == "mesh":
        return shape.points, shape.faces
    if shape.kind == "box":
        return box_mesh(shape.size)
    if shape.kind == "capsule":
        return capsule_mesh(float(shape.size[0]), float(shape.size[2]))
    if shape.kind == "sphere":
        return sphere_mesh(float(shape.size[0]))
    if shape.kind == "plane":
        return box_mesh((PLANE_SIZE, PLANE_SIZE, 0.002))
    raise AssertionError(shape.kind)  # pragma: no cover - points are a cloud


def shape_points(shape: Shape) -> FloatArray:
    """Points that bound a shape (none for a plane: it is unbounded)."""
    if shape.kind == "plane":
        return np.zeros((0, 3))
    if shape.kind == "points":
        return shape.points
    vertices, _ = shape_mesh(shape)
    return np.asarray(vertices @ shape.rotation.T + shape.center)


def add_scene(server: Any, shapes: list[Shape], targets: FloatArray) -> FloatArray:
    """Add the ground grid, the obstacles and the targets to a viser server.

    Args:
        server: The viser server.
        shapes: The obstacles.
        targets: Target points [m], shape ``(K, 3)``.

    Returns:
        Points that bound what was added [m], shape ``(M, 3)`` (planes are unbounded).
    """
    scene = server.scene
    scene.add_grid("/ground", width=2.0, height=2.0, cell_size=0.1, section_size=0.5)
    points = [np.zeros((1, 3)), targets, *add_shapes(server, shapes, "/scene")[1]]
    for k, target in enumerate(targets):
        scene.add_icosphere(
            f"/targets/{k}",
            radius=TARGET_RADIUS,
            color=TARGET_COLOR,
            position=target,
            cast_shadow=False,
            receive_shadow=False,
        )
    return np.concatenate(points)


def add_shapes(server: Any, shapes: list[Shape], prefix: str) -> tuple[list[Any], list[FloatArray]]:
    """Add obstacles as ``{prefix}/{k}_{name}`` nodes, coloured by kind.

    Returns:
        Their handles, and the points that bound each one [m].
    """
    scene = server.scene
    handles, points = [], []
    for k, shape in enumerate(shapes):
        name = f"{prefix}/{k}_{shape.name}"
        if shape.kind == "points":
            handle = scene.add_point_cloud(
                name, shape.points, colors=shape_color(shape), point_size=2 * float(shape.size[0])
            )
        else:
            vertices, faces = shape_mesh(shape)
            plane = shape.kind == "plane"
            handle = scene.add_mesh_simple(
                name,
                vertices,
                faces,
                color=shape_color(shape),
                opacity=0.35 if plane else None,
                side="double" if plane else "front",
                position=shape.center,
                wxyz=wxyz(shape.rotation),
                cast_shadow=False,
                receive_shadow=False,
            )
        handles.append(handle)
        points.append(shape_points(shape))
    return handles, points


def frame_camera(server: Any, points: FloatArray, clients: bool = False) -> None:
    """Aim the camera at the bounding sphere of ``points`` [m], shape ``(K, 3)``.

    Args:
        server: The viser server.
        points: What to frame [m], shape ``(K, 3)``.
        clients: Whether to move the cameras of the pages already open too.
    """
    low, high = points.min(axis=0), points.max(axis=0)
    center = (low + high) / 2.0
    radius = max(float(np.linalg.norm(high - low)) / 2.0, 0.1)
    camera = server.initial_camera
    distance = 0.9 * radius / math.sin(float(camera.fov) / 2.0)
    position = center + distance * VIEW_DIRECTION / np.linalg.norm(VIEW_DIRECTION)
    camera.look_at = center
    camera.position = position
    camera.up = (0.0, 0.0, 1.0)
    if clients:
        for client in server.get_clients().values():
            client.camera.look_at = center
            client.camera.position = position
