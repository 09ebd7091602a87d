"""The arm's own collision geometry: its URDF's ``<collision>`` shapes and the end-effector.

A D-H arm's generated URDF carries a cylinder along every link (and the base
plate); a URDF arm brings its own ``<collision>`` elements, primitives or
meshes (STL, DAE, OBJ: see :mod:`._meshes`); an arm built from a
bare ``pinocchio.Model`` has none, so it gets a capsule from each joint to the
next one (radius :data:`MODEL_LINK_RADIUS`). The end-effector (the gripper
with its cutter) rides on the tool frame and is described by the user, or is
:func:`default_end_effector`.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pinocchio as pin

from .._core.col import SHAPE_BOX, SHAPE_CAPSULE, SHAPE_CYLINDER, SHAPE_MESH, SHAPE_SPHERE
from .._errors import CukekinError, InvalidArgumentError, quantities, quantity
from .._typing import FloatArray, IntArray
from .._validate import as_float_array, as_transform, describe, frozen
from ..cucumber import approach_column
from ..model import Arm
from ..model._urdf import segment_frame
from ._mesh_file import read_mesh
from ._meshes import package_directories, resolve_meshes
from ._obstacles import _name, _size

__all__ = [
    "MODEL_LINK_RADIUS",
    "ArmShape",
    "ArmShapeKindName",
    "EndEffector",
    "EndEffectorShape",
    "ShapeKindName",
    "arm_shapes",
    "default_end_effector",
    "link_geometry",
    "link_shapes",
    "rows12",
    "self_pairs",
    "tool_shapes",
]

ShapeKindName = Literal["sphere", "box", "capsule", "cylinder"]
ArmShapeKindName = Literal["sphere", "box", "capsule", "cylinder", "mesh"]
KIND_CODES: dict[str, int] = {  # the compiled core's codes
    "sphere": int(SHAPE_SPHERE),
    "box": int(SHAPE_BOX),
    "capsule": int(SHAPE_CAPSULE),
    "cylinder": int(SHAPE_CYLINDER),
    "mesh": int(SHAPE_MESH),
}
_PRIMITIVE_SIZES = {"sphere": 1, "box": 3, "capsule": 2, "cylinder": 2}
MODEL_LINK_RADIUS = 0.03
"""[m] Radius of the capsules along the links of an arm built from a bare model."""


def _params(kind: str, params: Any) -> tuple[float, float, float]:
    if not isinstance(kind, str) or kind not in _PRIMITIVE_SIZES:
        raise InvalidArgumentError("kind", f"one of {sorted(_PRIMITIVE_SIZES)}", describe(kind))
    wanted = _PRIMITIVE_SIZES[kind]
    array = as_float_array(params, "params", expected=f"{wanted} sizes [m] for a {kind}")
    if array.shape != (wanted,):
        raise InvalidArgumentError(
            "params", f"{wanted} sizes [m] for a {kind}", f"shape {array.shape}"
        )
    values = tuple(float(v) for v in array)
    sizes = [_size(v, "params") for v in values]
    sizes += [0.0] * (3 - len(sizes))
    return (sizes[0], sizes[1], sizes[2])


@dataclass(frozen=True, eq=False)
class EndEffectorShape:
    """One shape of the end-effector, placed in the tool frame.

    Attributes:
        name: Its name (unique in the end-effector).
        kind: ``"sphere"`` (radius), ``"box"`` (full sides x, y, z),
            ``"capsule"`` or ``"cylinder"`` (radius, axis length along z).
        params: The sizes [m] > 0, as above.
        transform_shape_to_tool: Shape-to-tool transform, shape ``(4, 4)``.
    """

    name: str
    kind: ShapeKindName
    params: tuple[float, ...]
    transform_shape_to_tool: FloatArray = field(default_factory=lambda: np.eye(4))

    def __post_init__(self) -> None:
        object.__setattr__(self, "name", _name(self.name))
        object.__setattr__(self, "params", _params(self.kind, self.params))
        transform = as_transform(self.transform_shape_to_tool, "transform_shape_to_tool")
        object.__setattr__(self, "transform_shape_to_tool", transform)

    def __repr__(self) -> str:
        """One line: name, kind, sizes [mm] and where in the tool frame [mm]."""
        origin = _mm(np.asarray(self.transform_shape_to_tool)[:3, 3])
        return (
            f"EndEffectorShape({self.name!r}, {_sizes(self.kind, self.params)}, "
            f"at {quantities(origin, 'mm')} in the tool frame)"
        )

    def summary(self) -> str:
        """The detail: :func:`repr`, then the shape-to-tool transform (rows, translation in m)."""
        return "\n".join([repr(self), _matrix(self.transform_shape_to_tool)])


@dataclass(frozen=True, eq=False)
class EndEffector:
    """The gripper and cutter on the tool frame: shapes checked like the links'.

    Attributes:
        shapes: Its shapes (names unique), possibly none.
    """

    shapes: tuple[EndEffectorShape, ...] = ()

    def __post_init__(self) -> None:
        shapes = tuple(self.shapes)
        if not all(isinstance(s, EndEffectorShape) for s in shapes):
            raise InvalidArgumentError("shapes", "EndEffectorShape records", describe(shapes))
        names = [s.name for s in shapes]
        if len(set(names)) != len(names):
            raise InvalidArgumentError("shapes", "unique names", repr(names))
        object.__setattr__(self, "shapes", shapes)

    def __repr__(self) -> str:
        """One line: the shapes' names."""
        names = ", ".join(s.name for s in self.shapes) or "-"
        return f"EndEffector({len(self.shapes)} shapes: {names})"

    def summary(self) -> str:
        """The detail: one line per shape (:meth:`EndEffectorShape.summary` for its transform)."""
        return "\n".join([repr(self), *(f"  {shape!r}" for shape in self.shapes)])


def _box_at(
    name: str, sides: tuple[float, float, float], center: FloatArray, axes: FloatArray
) -> EndEffectorShape:
    """A box whose own x, y, z are the tool axes ``axes`` (a permutation), centred at ``center``."""
    transform = np.eye(4)
    transform[:3, :3] = axes
    transform[:3, 3] = center
    return EndEffectorShape(name, "box", sides, transform)


def default_end_effector(arm: Arm) -> EndEffector:
    """The default gripper with its cutter, sized like the paper's PVC prototype.

    In the tool frame, with ``a`` the approach axis (the arm's
    :func:`~cukekin.approach_column`: the wrist direction for the cucumber
    arm, z otherwise), ``w`` the next axis (the fingers' opening) and ``h``
    the third:

    * ``palm``: a box 40 mm along a, 80 mm along w, 50 mm along h, from 80 to
      40 mm behind the tool point;
    * ``finger_left``, ``finger_right``: boxes 60 mm along a, 10 mm thick,
      40 mm high, from 40 mm behind to 20 mm past the tool point, 35 mm
      either side of it (a 60 mm opening around a fruit of 36 mm);
    * ``cutter``: a box 30 mm along a, 50 mm along w, 8 mm along h, just
      above the fingers (the blade that cuts the peduncle).

    Args:
        arm: The arm (its approach column picks the axes).

    Returns:
        An :class:`EndEffector` of four boxes.
    """
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "an Arm", describe(arm))
    c = approach_column(arm)
    a, w, h = np.eye(3)[c], np.eye(3)[(c + 1) % 3], np.eye(3)[(c + 2) % 3]
    axes = np.column_stack([a, w, h])  # box x along a, y along w, z along h
    return EndEffector(
        (
            _box_at("palm", (0.04, 0.08, 0.05), -0.06 * a, axes),
            _box_at("finger_left", (0.06, 0.01, 0.04), -0.01 * a + 0.035 * w, axes),
            _box_at("finger_right", (0.06, 0.01, 0.04), -0.01 * a - 0.035 * w, axes),
            _box_at("cutter", (0.03, 0.05, 0.008), -0.01 * a + 0.026 * h, axes),
        )
    )


@dataclass(frozen=True, eq=False)
class ArmShape:
    """One collision shape of the arm, on a Pinocchio joint.

    Attributes:
        name: Unique name (the URDF geometry's, or ``end_effector/<name>``).
        kind: ``"sphere"``, ``"box"``, ``"capsule"``, ``"cylinder"`` or ``"mesh"``.
        params: Sizes [m] (padded with zeros to 3 values); for a mesh its
            vertex and triangle counts and 0.
        joint: Index of the Pinocchio joint it moves with (0: the fixed base).
        transform_shape_to_joint: Its placement in the joint's frame, ``(4, 4)``.
        link: The URDF link (Pinocchio frame) it belongs to, ``""`` for the
            end-effector's shapes and a bare model's capsules.
        vertices: A mesh's vertices [m] in the shape's frame (the URDF's
            ``scale`` applied), shape ``(V, 3)``; None for a primitive.
        triangles: A mesh's triangles (indices of ``vertices``), shape
            ``(T, 3)``; None for a primitive.
    """

    name: str
    kind: ArmShapeKindName
    params: tuple[float, float, float]
    joint: int
    transform_shape_to_joint: FloatArray
    link: str = ""
    vertices: FloatArray | None = field(default=None, repr=False)
    triangles: IntArray | None = field(default=None, repr=False)

    def __repr__(self) -> str:
        """One line: name, kind, sizes, joint, link and origin in the joint's frame [mm]."""
        if self.kind == "mesh":
            vertices, triangles = int(self.params[0]), int(self.params[1])
            sizes = f"mesh of {vertices} vertices and {triangles} triangles"
        else:
            sizes = _sizes(self.kind, self.params)
        link = f", link {self.link!r}" if self.link else ""
        origin = _mm(np.asarray(self.transform_shape_to_joint)[:3, 3])
        return (
            f"ArmShape({self.name!r}, {sizes}, joint {self.joint}{link}, "
            f"at {quantities(origin, 'mm')})"
        )

    def summary(self) -> str:
        """The detail: :func:`repr`, then the shape-to-joint transform (translation in m)."""
        return "\n".join([repr(self), _matrix(self.transform_shape_to_joint)])

    @property
    def bounding_radius(self) -> float:
        """Radius [m] of a ball about the shape's origin that holds it."""
        p = self.params
        if self.vertices is not None:
            return float(np.linalg.norm(self.vertices, axis=1).max())
        if self.kind == "sphere":
            return p[0]
        if self.kind == "box":
            return 0.5 * float(np.linalg.norm(p))
        if self.kind == "capsule":
            return p[0] + 0.5 * p[1]
        return float(np.hypot(p[0], 0.5 * p[1]))


def _mm(values: FloatArray) -> FloatArray:
    """Metres to millimetres, rounded to the nanometre (no ``7.8e-15 mm`` of rounding noise)."""
    out: FloatArray = np.round(np.asarray(values, dtype=np.float64) * 1e3, 6) + 0.0
    return out


def _sizes(kind: str, params: tuple[float, ...]) -> str:
    """``box (40, 80, 50) mm``, ``cylinder radius 20 mm, length 270 mm``, ``sphere radius 5 mm``."""
    sizes = _mm(np.array(params, dtype=np.float64))
    if kind == "box":
        return f"box {quantities(sizes[:3], 'mm')}"
    if kind == "sphere":
        return f"sphere radius {quantity(sizes[0], 'mm')}"
    return f"{kind} radius {quantity(sizes[0], 'mm')}, length {quantity(sizes[1], 'mm')}"


def _matrix(transform: FloatArray) -> str:
    """A 4x4 transform as four indented rows of 6 significant digits."""
    rounded = np.round(np.asarray(transform, dtype=np.float64), 12) + 0.0  # no 2.2e-16 noise
    return "\n".join(f"  [{' '.join(f'{v:>10.6g}' for v in row)}]" for row in rounded)


def _from_coal(name: str, geometry: Any) -> tuple[ArmShapeKindName, tuple[float, float, float]]:
    kind = type(geometry).__name__
    if kind.startswith("BVHModel"):
        count = (float(geometry.num_vertices), float(geometry.num_tris), 0.0)
        return "mesh", count
    if kind == "Sphere":
        return "sphere", (float(geometry.radius), 0.0, 0.0)
    if kind == "Box":
        sides = 2.0 * np.asarray(geometry.halfSide, dtype=np.float64)
        return "box", (float(sides[0]), float(sides[1]), float(sides[2]))
    if kind in ("Capsule", "Cylinder"):
        length = 2.0 * float(geometry.halfLength)
        return kind.lower(), (float(geometry.radius), length, 0.0)  # type: ignore[return-value]
    raise CukekinError(
        f"collision geometry {name!r} is a {kind}: the checker takes spheres, boxes, capsules, "
        "cylinders and meshes"
    )


def _loader_message(exc: Exception) -> str:
    """The mesh loader's error without its source-file trace (the resource and the reason)."""
    trace = ("From file", "in function", "at line", "Hint")
    lines = [line.strip() for line in str(exc).splitlines()]
    kept = [line.removeprefix("message: ") for line in lines if line and not line.startswith(trace)]
    return " ".join(kept) or type(exc).__name__


# A mesh's stand-in for Pinocchio: a sphere of radius _PLACEHOLDER + k for the k-th mesh, so
# Pinocchio never opens a mesh file (ours are read through the core's checked opens).
_PLACEHOLDER = float(2**40)


def _read_meshes(urdf: str, element: str) -> tuple[str, list[tuple[FloatArray, IntArray]]]:
    """The URDF with each ``element`` mesh replaced by a stand-in, and the meshes read.

    Each file (already resolved to an absolute path by :func:`resolve_meshes`) is
    read by :func:`._mesh_file.read_mesh`, the URDF's ``scale`` applied.
    """
    root = ET.fromstring(urdf)
    meshes: list[tuple[FloatArray, IntArray]] = []
    for link in root.iter("link"):
        for geometry in link.findall(f"{element}/geometry"):
            mesh = geometry.find("mesh")
            if mesh is None:
                continue
            factors = [float(v) for v in (mesh.get("scale") or "1 1 1").split()]
            what = f"the {element} mesh {{path}} of link {link.get('name', '?')!r}"
            path = Path(mesh.get("filename", ""))
            meshes.append(read_mesh(path, (factors[0], factors[1], factors[2]), what))
            geometry.remove(mesh)
            ET.SubElement(geometry, "sphere", radius=repr(_PLACEHOLDER + len(meshes) - 1))
    return ET.tostring(root, encoding="unicode"), meshes


def checked_geometry(
    arm: Arm, visual: bool, folders: list[Path]
) -> tuple[Any, dict[int, tuple[FloatArray, IntArray]]]:
    """The URDF's collision (or visual) ``pinocchio.GeometryModel``, its meshes read by us.

    Every mesh file is found in ``folders`` and read through the core's checked
    opens (:mod:`._mesh_file`); Pinocchio gets a stand-in sphere for it and opens
    no file. The model's placements are the URDF's.

    Args:
        arm: An arm with URDF text.
        visual: The ``<visual>`` elements; False: the ``<collision>`` ones.
        folders: Where ``package://`` and relative mesh names are found.

    Returns:
        The geometry model, and per index of its objects that is a mesh, the
        mesh's vertices ``(V, 3)`` [m] (the URDF's scale applied) and triangles ``(T, 3)``.

    Raises:
        CukekinError: a mesh file that is missing, refused or unreadable, or a
            geometry Pinocchio cannot load.
    """
    element = "visual" if visual else "collision"
    urdf, meshes = _read_meshes(resolve_meshes(arm.urdf, folders, element), element)
    kind = pin.GeometryType.VISUAL if visual else pin.GeometryType.COLLISION
    try:
        geometry = pin.buildGeomFromUrdfString(arm.model, urdf, kind)
    except Exception as exc:  # Boost.Python / std exceptions
        raise CukekinError(
            f"Pinocchio could not load the URDF's {element} geometry: {_loader_message(exc)}"
        ) from None
    found = {}
    for k, obj in enumerate(geometry.geometryObjects):
        shape = obj.geometry
        if type(shape).__name__ == "Sphere" and float(shape.radius) >= _PLACEHOLDER:
            found[k] = meshes[int(float(shape.radius) - _PLACEHOLDER)]
    return geometry, found


def _urdf_shapes(arm: Arm, folders: list[Path]) -> list[ArmShape]:
    geometry, meshes = checked_geometry(arm, False, folders)
    root = ET.fromstring(arm.urdf)
    wanted = sum(1 for link in root.iter("link") for _ in link.findall("collision"))
    if len(geometry.geometryObjects) < wanted:
        raise CukekinError(
            f"Pinocchio loaded {len(geometry.geometryObjects)} of the URDF's {wanted} collision "
            "shapes: a <collision> it could not read would be lost"
        )
    shapes = []
    for k, obj in enumerate(geometry.geometryObjects):
        vertices, triangles = meshes.get(k, (None, None))
        if vertices is not None and triangles is not None:
            kind: ArmShapeKindName = "mesh"
            params = (float(len(vertices)), float(len(triangles)), 0.0)
        else:
            kind, params = _from_coal(obj.name, obj.geometry)
        shapes.append(
            ArmShape(
                obj.name,
                kind,
                params,
                int(obj.parentJoint),
                frozen(obj.placement.homogeneous),
                link=str(arm.model.frames[int(obj.parentFrame)].name),
                vertices=None if vertices is None else frozen(vertices),
                triangles=None if triangles is None else frozen(triangles),
            )
        )
    return shapes


def _chain_shapes(model: Any) -> list[ArmShape]:
    """A capsule from each joint to each child joint (arms without a URDF)."""
    shapes = []
    for child in range(1, model.njoints):
        parent = int(model.parents[child])
        offset = np.asarray(model.jointPlacements[child].translation, dtype=np.float64)
        length = float(np.linalg.norm(offset))
        if length < 1e-6:
            continue
        transform = segment_frame(offset)
        name = f"{model.names[parent]}_to_{model.names[child]}"
        shapes.append(
            ArmShape(name, "capsule", (MODEL_LINK_RADIUS, length, 0.0), parent, frozen(transform))
        )
    return shapes


def rows12(transforms: FloatArray) -> FloatArray:
    """``(E, 4, 4) -> (E, 12)``: the rotation row-major, then the translation (the core's rows)."""
    flat = np.empty((transforms.shape[0], 12))
    flat[:, :9] = transforms[:, :3, :3].reshape(-1, 9)
    flat[:, 9:] = transforms[:, :3, 3]
    return np.ascontiguousarray(flat)


def _transforms(rows: FloatArray) -> FloatArray:
    """``(E, 12) -> (E, 4, 4)``: :func:`rows12` undone."""
    out = np.broadcast_to(np.eye(4), (rows.shape[0], 4, 4)).copy()
    out[:, :3, :3] = rows[:, :9].reshape(-1, 3, 3)
    out[:, :3, 3] = rows[:, 9:]
    return out


def _geometry_key(folders: list[Path]) -> str:
    """The mesh folders as the key the Robot keeps the geometry under (any path, any bytes)."""
    return repr([os.fspath(folder) for folder in folders])


def link_geometry(arm: Arm, folders: list[Path]) -> Any:
    """The arm's own shapes (its links', not the end-effector's) as its Robot keeps them.

    Built on the first call for an arm and mesh folders (its URDF's
    ``<collision>`` elements, meshes read from ``folders``; a bare model's
    capsules) and kept by the arm's compiled Robot (:attr:`Arm.core`): every
    later checker of the arm with the same folders takes the same shapes in
    C++, with no URDF parsed and no mesh file read again (a mesh file changed
    since is not read again either: a new Arm reads it).

    Args:
        arm: The arm.
        folders: Where ``package://`` and relative mesh names are found
            (:func:`._meshes.package_directories`'s list).

    Returns:
        The ``cukekin._core.robot.Geometry`` kept.

    Raises:
        CukekinError: a mesh file that is missing, empty, too large or not a
            mesh, or a geometry Pinocchio cannot load.
    """
    robot = arm.core
    key = _geometry_key(folders)
    kept = robot.geometry(key)
    if kept is not None:
        return kept
    try:
        urdf: str | None = arm.urdf
    except CukekinError:
        urdf = None
    shapes = _urdf_shapes(arm, folders) if urdf is not None else _chain_shapes(arm.model)
    meshes = [s for s in shapes if s.vertices is not None and s.triangles is not None]
    placements = np.array([s.transform_shape_to_joint for s in shapes]).reshape(-1, 4, 4)
    vertices = [s.vertices for s in meshes if s.vertices is not None]
    triangles = [s.triangles for s in meshes if s.triangles is not None]
    return robot.keep_geometry(
        key,
        [s.name for s in shapes],
        [s.link for s in shapes],
        np.array([KIND_CODES[s.kind] for s in shapes], dtype=np.int32),
        np.array([s.params for s in shapes], dtype=np.float64).reshape(-1, 3),
        rows12(placements),
        np.array([s.joint for s in shapes], dtype=np.int32),
        np.ascontiguousarray(np.concatenate([*vertices, np.zeros((0, 3))]), dtype=np.float64),
        np.ascontiguousarray(np.concatenate([*triangles, np.zeros((0, 3), np.int64)]), np.int32),
    )


_KIND_NAMES: dict[int, ArmShapeKindName] = {
    int(SHAPE_SPHERE): "sphere",
    int(SHAPE_BOX): "box",
    int(SHAPE_CAPSULE): "capsule",
    int(SHAPE_CYLINDER): "cylinder",
    int(SHAPE_MESH): "mesh",
}


def link_shapes(geometry: Any) -> list[ArmShape]:
    """The :class:`ArmShape` records of a kept geometry (:func:`link_geometry`), in its order."""
    kinds, params = geometry.kinds, geometry.params
    placements = _transforms(geometry.placements)
    joints = geometry.joints
    vertices, triangles = geometry.vertices, geometry.triangles
    shapes = []
    vertex = triangle = 0
    for k, (name, link) in enumerate(zip(geometry.names, geometry.links, strict=True)):
        kind = _KIND_NAMES[int(kinds[k])]
        size = (float(params[k, 0]), float(params[k, 1]), float(params[k, 2]))
        mesh_vertices = mesh_triangles = None
        if kind == "mesh":
            nv, nt = int(size[0]), int(size[1])
            mesh_vertices = frozen(vertices[vertex : vertex + nv].copy())
            mesh_triangles = frozen(triangles[triangle : triangle + nt].astype(np.int64))
            vertex, triangle = vertex + nv, triangle + nt
        shapes.append(
            ArmShape(
                name,
                kind,
                size,
                int(joints[k]),
                frozen(placements[k]),
                link=link,
                vertices=mesh_vertices,
                triangles=mesh_triangles,
            )
        )
    return shapes


def tool_shapes(arm: Arm, end_effector: EndEffector) -> list[ArmShape]:
    """The end-effector's shapes on the tool frame's joint, named ``end_effector/<name>``."""
    frame = arm.model.frames[arm.tool_frame_id]
    tool_to_joint = np.asarray(frame.placement.homogeneous, dtype=np.float64)
    return [
        ArmShape(
            f"end_effector/{shape.name}",
            shape.kind,
            shape.params,  # type: ignore[arg-type]
            int(frame.parentJoint),
            frozen(tool_to_joint @ np.asarray(shape.transform_shape_to_tool)),
        )
        for shape in end_effector.shapes
    ]


def arm_shapes(
    arm: Arm,
    end_effector: EndEffector,
    package_dirs: Iterable[str | os.PathLike[str]] | None = None,
) -> tuple[ArmShape, ...]:
    """Every collision shape of the arm: its links' and the end-effector's.

    Args:
        arm: The arm.
        end_effector: The shapes on its tool frame.
        package_dirs: Folders where the URDF's mesh files are looked up
            (``package://PKG/...`` is ``DIR/PKG/...``; relative names are
            ``DIR/name``), before ``ROS_PACKAGE_PATH``'s.

    Returns:
        The shapes, links first (in the URDF's order), then the end-effector's.

    Raises:
        CukekinError: a mesh file that is missing, empty, too large or not a
            mesh.
        InvalidArgumentError: ``package_dirs`` is not a sequence of folders.
    """
    folders = package_directories(package_dirs)
    return (*link_shapes(link_geometry(arm, folders)), *tool_shapes(arm, end_effector))


def self_pairs(
    model: Any,
    shapes: tuple[ArmShape, ...],
    disabled: frozenset[frozenset[str]] = frozenset(),
) -> list[tuple[int, int]]:
    """Pairs of shapes on non-adjacent bodies: neither on the same joint nor parent and child.

    Joints that move together (a fixed offset: no joint between them in
    Pinocchio's tree) count as one body. A pair of links in ``disabled`` (an
    SRDF's ``disable_collisions``) is left out too.
    """
    pairs = []
    for i, a in enumerate(shapes):
        for j in range(i + 1, len(shapes)):
            b = shapes[j]
            ja, jb = a.joint, b.joint
            if ja == jb or int(model.parents[ja]) == jb or int(model.parents[jb]) == ja:
                continue
            if a.link and b.link and frozenset((a.link, b.link)) in disabled:
                continue
            pairs.append((i, j))
    return pairs
