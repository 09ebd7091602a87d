"""The arm's visual geometry as triangle meshes, and where each sits for a configuration.

The URDF's ``<visual>`` elements, read by Pinocchio into a visual
``GeometryModel`` (cylinders, boxes, spheres, capsules, and the meshes coal
loads: STL, DAE, OBJ...); placements from Pinocchio's forward kinematics of the arm's own
model. An arm without a URDF (:meth:`cukekin.Arm.from_model`), or whose
visuals cannot be loaded (a mesh file that is not there), is drawn as a
skeleton: a capsule from each joint's origin to the next and to the tool.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .._errors import CukekinError
from .._typing import FloatArray, IntArray
from ..collision import EndEffector
from ..collision._geometry import checked_geometry
from ..collision._meshes import package_directories
from ..model._arm import Arm
from ._meshes import box_mesh, capsule_mesh, cylinder_mesh, sphere_mesh
from ._shapes import frame_of_axis

__all__ = ["ARM_COLOR", "END_EFFECTOR_COLOR", "ArmGeometry", "Part"]

ARM_COLOR = (235, 120, 20)  # [RGB] orange: the arm, where its URDF gives no colour
END_EFFECTOR_COLOR = (70, 70, 80)  # [RGB] dark grey: the gripper and cutter the checker checks
SKELETON_RADIUS = 0.02  # [m]
_DEFAULT_PIN_COLOR = (0.9, 0.9, 0.9, 1.0)  # what Pinocchio gives a visual with no material


@dataclass(frozen=True, eq=False)
class Part:
    """One rigid visual of the arm.

    Attributes:
        name: Its name (the URDF's geometry name).
        vertices: Vertices in the part's own frame [m], shape ``(V, 3)``.
        faces: Triangles, indices into ``vertices``, shape ``(F, 3)``.
        color: RGB, 0..255.
    """

    name: str
    vertices: FloatArray
    faces: IntArray
    color: tuple[int, int, int]


def _color(rgba: Any) -> tuple[int, int, int]:
    values = tuple(float(v) for v in np.asarray(rgba).ravel()[:4])
    if len(values) < 3 or np.allclose(values, _DEFAULT_PIN_COLOR[: len(values)]):
        return ARM_COLOR
    r, g, b = (round(255 * min(max(v, 0.0), 1.0)) for v in values[:3])
    return (r, g, b)


def _mesh_of(obj: Any) -> tuple[FloatArray, IntArray]:
    """Triangles of one Pinocchio ``GeometryObject`` in its own frame."""
    shape = obj.geometry
    kind = type(shape).__name__
    if kind == "Cylinder":
        return cylinder_mesh(float(shape.radius), 2.0 * float(shape.halfLength))
    if kind == "Capsule":
        return capsule_mesh(float(shape.radius), 2.0 * float(shape.halfLength))
    if kind == "Sphere":
        return sphere_mesh(float(shape.radius))
    if kind == "Box":
        return box_mesh(2.0 * np.asarray(shape.halfSide))
    if hasattr(shape, "num_tris") and hasattr(shape, "vertices"):  # a mesh coal loaded, scaled
        vertices = np.array(shape.vertices(), dtype=np.float64).reshape(-1, 3)
        triangles = (shape.tri_indices(i) for i in range(int(shape.num_tris)))
        faces = np.array([(t[0], t[1], t[2]) for t in triangles], dtype=np.int64).reshape(-1, 3)
        return vertices, faces
    raise CukekinError(f"cannot draw a visual of type {kind} ({obj.name})")


def _end_effector_part(shape: Any) -> Part:
    """One end-effector shape (:class:`cukekin.EndEffectorShape`) as a mesh in its own frame."""
    params = shape.params
    if shape.kind == "sphere":
        vertices, faces = sphere_mesh(params[0])
    elif shape.kind == "box":
        vertices, faces = box_mesh(np.asarray(params))
    elif shape.kind == "capsule":
        vertices, faces = capsule_mesh(params[0], params[1])
    else:
        vertices, faces = cylinder_mesh(params[0], params[1])
    return Part(f"end_effector_{shape.name}", vertices, faces, END_EFFECTOR_COLOR)


def _warn_meshes(arm: Arm, error: Exception) -> None:
    """Warn that a URDF's meshes were not drawn (a silent stick figure misleads)."""
    try:
        text = arm.urdf
    except CukekinError:  # an arm from a Pinocchio model: no visuals to miss
        return
    if "<mesh" in text:
        warnings.warn(
            f"the arm's visual meshes could not be loaded ({error}): it is drawn as a "
            "skeleton; pass mesh_dirs=[the folder that holds its package folder]",
            UserWarning,
            stacklevel=4,
        )


class ArmGeometry:
    """The arm's visual parts and their placements in the base frame.

    The parts are the URDF's visuals (or the skeleton), then the
    end-effector's shapes, each placed in the tool frame, as a
    :class:`cukekin.CollisionChecker` checks them.

    Args:
        arm: The arm.
        mesh_dirs: Folders in which the URDF's ``package://`` mesh paths are
            found (a package's parent folder), besides ``ROS_PACKAGE_PATH``.
        end_effector: The end-effector to draw on the tool frame, or None.

    Warns:
        UserWarning: the URDF names meshes that were not found (the arm is
            drawn as a skeleton: pass ``mesh_dirs``).
    """

    def __init__(
        self,
        arm: Arm,
        mesh_dirs: Sequence[str | os.PathLike[str]] = (),
        end_effector: EndEffector | None = None,
    ) -> None:
        self._arm = arm
        self._model = arm.model
        self._data = self._model.createData()
        self._visual: Any = None
        parts: list[Part] = []
        meshes: dict[int, tuple[FloatArray, IntArray]] = {}
        try:
            # The mesh files are read through the collision layer's checked opens (a
            # FIFO or a 3 GB file a visual names is refused, never waited on).
            dirs = package_directories([d for d in mesh_dirs if Path(d).is_dir()])
            visual, meshes = checked_geometry(arm, True, dirs)
        except Exception as error:  # no URDF text, or a visual that cannot be loaded: a skeleton
            visual = None
            _warn_meshes(arm, error)
        if visual is not None:
            try:
                for k, obj in enumerate(visual.geometryObjects):
                    vertices, faces = meshes[k] if k in meshes else _mesh_of(obj)
                    parts.append(Part(obj.name, vertices, faces, _color(obj.meshColor)))
                if parts:  # a URDF without visuals is drawn as a skeleton too
                    self._visual = visual
                    self._visual_data = pin.GeometryData(visual)
            except Exception as error:  # a shape coal gives no triangles of
                parts = []
                _warn_meshes(arm, error)
        if not parts:
            parts = self._skeleton_parts()
        self._links = len(parts)
        tool_shapes = () if end_effector is None else end_effector.shapes
        self._tool_placements = [np.asarray(s.transform_shape_to_tool) for s in tool_shapes]
        parts += [_end_effector_part(s) for s in tool_shapes]
        self.parts: tuple[Part, ...] = tuple(parts)

    def _origins(self) -> list[FloatArray]:
        """Base, each joint's origin and the tool point [m], after a forward kinematics."""
        data = self._data
        origins = [np.zeros(3)]
        origins += [np.array(data.oMi[i].translation) for i in range(1, self._model.njoints)]
        origins.append(np.array(data.oMf[self._arm.tool_frame_id].translation))
        return origins

    def _skeleton_parts(self) -> list[Part]:
        # The distance between consecutive joint origins is fixed by the links.
        pin.framesForwardKinematics(self._model, self._data, pin.neutral(self._model))
        origins = self._origins()
        names = [self._model.names[i] for i in range(1, self._model.njoints)] + ["tool"]
        parts = []
        for name, a, b in zip(names, origins[:-1], origins[1:], strict=True):
            length = max(float(np.linalg.norm(b - a)), 1e-3)
            parts.append(Part(f"link_{name}", *cylinder_mesh(SKELETON_RADIUS, length), ARM_COLOR))
        return parts

    def _skeleton_poses(self) -> FloatArray:
        origins = self._origins()
        poses = np.tile(np.eye(4), (len(origins) - 1, 1, 1))
        for pose, a, b in zip(poses, origins[:-1], origins[1:], strict=True):
            length = float(np.linalg.norm(b - a))
            axis = (b - a) / length if length > 1e-9 else np.array([0.0, 0.0, 1.0])
            pose[:3, :3] = frame_of_axis(axis)
            pose[:3, 3] = (a + b) / 2.0
        return poses

    def poses(self, q: FloatArray) -> FloatArray:
        """Where each part sits for a configuration.

        Args:
            q: A configuration of the arm, shape ``(n,)``.

        Returns:
            Part-to-base transforms, shape ``(P, 4, 4)`` (a skeleton's capsules
            carry their length as a scale of local z).
        """
        model, data = self._model, self._data
        pin.framesForwardKinematics(model, data, np.asarray(q, dtype=np.float64))
        if self._visual is None:
            links = self._skeleton_poses()
        else:
            pin.updateGeometryPlacements(model, data, self._visual, self._visual_data)
            links = np.array([np.asarray(m.homogeneous) for m in self._visual_data.oMg])
        if not self._tool_placements:
            return links
        tool = np.asarray(data.oMf[self._arm.tool_frame_id].homogeneous)
        tools = np.array([tool @ placement for placement in self._tool_placements])
        return np.concatenate([links.reshape(-1, 4, 4), tools])

    def tool(self, q: FloatArray) -> FloatArray:
        """The tool-to-base transform of a configuration, shape ``(4, 4)``.

        Args:
            q: A configuration of the arm, shape ``(n,)``.
        """
        return np.asarray(self._arm.fk(q))
