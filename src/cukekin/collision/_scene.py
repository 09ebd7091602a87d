"""The scene: named obstacles in the arm's base frame [m], saved and loaded as JSON."""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from .._errors import CukekinError, InvalidArgumentError
from .._typing import ArrayLike
from .._validate import describe, read_text_capped, write_text_atomic
from . import _obstacles as records
from ._mesh_file import load_mesh_file, mesh_path
from ._obstacles import MAX_SCENE_POINTS, MeshObstacle, Obstacle, _scale, flat_triangles

__all__ = ["MAX_SCENE_BYTES", "MAX_SCENE_POINTS", "Scene"]

MAX_SCENE_BYTES = 64 * 1024 * 1024
"""A scene file larger than this [bytes] is refused by :meth:`Scene.load` (64 MiB)."""

_FORMAT = "cukekin-scene"
_VERSION = 1
_KINDS: dict[str, type[Any]] = {
    "capsule": records.CapsuleObstacle,
    "box": records.BoxObstacle,
    "sphere": records.SphereObstacle,
    "points": records.PointsObstacle,
    "mesh": MeshObstacle,
}
_BOM = "\ufeff"  # what a Windows editor puts before UTF-8 text


class Scene:
    """Obstacles around the arm, in its base frame [m].

    Every ``add_*`` validates its arguments (a NaN, a radius that is not > 0,
    a capsule of zero length, a matrix that is not a rotation raise an
    :class:`~cukekin.InvalidArgumentError` naming the argument) and returns
    the obstacle's name, which is unique in the scene (given, or the kind and
    a number: ``"capsule3"``). :attr:`obstacles` is the sequence of records
    (frozen dataclasses: ``kind``, ``name`` and the shape's parameters), the
    one view of a scene that checkers, viewers and files read.

    Example:
        >>> scene = Scene()
        >>> scene.add_sphere((0.6, 0.0, 0.5), 0.05, name="fruit")
        'fruit'
        >>> scene.add_capsule((0.8, 0.0, 0.0), (0.8, 0.0, 1.5), 0.01)
        'capsule1'
        >>> scene.names
        ('fruit', 'capsule1')
        >>> Scene.from_json(scene.to_json()).obstacles == scene.obstacles
        True
    """

    def __init__(self) -> None:
        self._obstacles: dict[str, Obstacle] = {}
        self._counter = 0

    @property
    def obstacles(self) -> tuple[Obstacle, ...]:
        """The obstacle records, in the order they were added."""
        return tuple(self._obstacles.values())

    @property
    def names(self) -> tuple[str, ...]:
        """The obstacles' names, in the order they were added."""
        return tuple(self._obstacles)

    def __len__(self) -> int:
        return len(self._obstacles)

    def __iter__(self) -> Iterator[Obstacle]:
        return iter(self.obstacles)

    def __getitem__(self, name: str) -> Obstacle:
        if not isinstance(name, str) or name not in self._obstacles:
            raise InvalidArgumentError("name", f"one of {list(self._obstacles)}", describe(name))
        return self._obstacles[name]

    def __repr__(self) -> str:
        return f"Scene({len(self)} obstacles)"

    def _name(self, name: str | None, kind: str) -> str:
        if name is None:
            while True:
                self._counter += 1
                name = f"{kind}{self._counter}"
                if name not in self._obstacles:
                    return name
        if not isinstance(name, str):
            raise InvalidArgumentError("name", "a str or None", describe(name))
        if name in self._obstacles:
            raise InvalidArgumentError("name", "a name not yet in the scene", repr(name))
        return name

    def add(self, obstacle: Obstacle) -> str:
        """Add an obstacle record (its name must be new to the scene).

        Args:
            obstacle: A :class:`CapsuleObstacle`, :class:`BoxObstacle`,
                :class:`SphereObstacle`, :class:`PointsObstacle` or
                :class:`MeshObstacle`.

        Returns:
            Its name.

        Raises:
            InvalidArgumentError: not an obstacle record, or its name is taken.
        """
        if not isinstance(obstacle, tuple(_KINDS.values())):
            raise InvalidArgumentError("obstacle", "an obstacle record", describe(obstacle))
        self._name(obstacle.name, obstacle.kind)
        if isinstance(obstacle, records.PointsObstacle):
            total = obstacle.points.shape[0] + sum(
                o.points.shape[0]
                for o in self._obstacles.values()
                if isinstance(o, records.PointsObstacle)
            )
            if total > MAX_SCENE_POINTS:
                raise InvalidArgumentError(
                    "points",
                    f"at most {MAX_SCENE_POINTS} points (MAX_SCENE_POINTS) in a scene's clouds "
                    "together: thin the clouds",
                    f"{total} with {obstacle.name!r}",
                )
        self._obstacles[obstacle.name] = obstacle
        return obstacle.name

    def add_capsule(
        self, p0: ArrayLike, p1: ArrayLike, radius: float, name: str | None = None
    ) -> str:
        """Add a capsule around the segment ``p0``-``p1``.

        Args:
            p0: One end of the axis [m], shape ``(3,)``.
            p1: The other end [m], at least 1 um from ``p0``.
            radius: Radius [m] > 0.
            name: Unique name; None for ``"capsule<k>"``.

        Returns:
            Its name.
        """
        return self.add(records.CapsuleObstacle(self._name(name, "capsule"), p0, p1, radius))  # type: ignore[arg-type]

    def add_box(
        self,
        center: ArrayLike,
        size: ArrayLike,
        rotation: ArrayLike | None = None,
        name: str | None = None,
    ) -> str:
        """Add a box.

        Args:
            center: Centre [m], shape ``(3,)``.
            size: Full side lengths [m] > 0 along the box's axes, shape ``(3,)``.
            rotation: Box-to-base rotation matrix, shape ``(3, 3)``; None for
                axis-aligned.
            name: Unique name; None for ``"box<k>"``.

        Returns:
            Its name.
        """
        box = records.BoxObstacle(self._name(name, "box"), center, size, rotation)  # type: ignore[arg-type]
        return self.add(box)

    def add_sphere(self, center: ArrayLike, radius: float, name: str | None = None) -> str:
        """Add a ball.

        Args:
            center: Centre [m], shape ``(3,)``.
            radius: Radius [m] > 0.
            name: Unique name; None for ``"sphere<k>"``.

        Returns:
            Its name.
        """
        return self.add(records.SphereObstacle(self._name(name, "sphere"), center, radius))  # type: ignore[arg-type]

    def add_points(self, points: ArrayLike, radius: float, name: str | None = None) -> str:
        """Add a point cloud: a ball of ``radius`` around each point.

        The checker keeps the balls in a bounding-volume tree, so clouds of
        10^5 points are checked without visiting every point.

        Args:
            points: Positions [m], shape ``(P, 3)``.
            radius: Radius [m] > 0 around each point.
            name: Unique name; None for ``"points<k>"``.

        Returns:
            Its name.
        """
        return self.add(records.PointsObstacle(self._name(name, "points"), points, radius))  # type: ignore[arg-type]

    def add_mesh(
        self,
        path: str | os.PathLike[str],
        *,
        scale: float | ArrayLike = 1.0,
        pose: ArrayLike | None = None,
        name: str | None = None,
    ) -> str:
        """Add a triangle mesh read from an STL, OBJ or COLLADA file (:data:`MESH_FORMATS`).

        assimp reads it through the core's checked opens: the file and every
        file it names (an OBJ's ``mtllib``) must be regular files, together
        within ``MAX_MESH_BYTES``; the triangles are those coal's loader gives.
        The checker takes the mesh's triangles as coal's BVH, as Pinocchio
        does (exact triangle geometry, a surface: not its convex hull, and a
        shape wholly inside a closed mesh does not touch it).

        Args:
            path: The mesh file; a relative path is taken from the working folder
                (kept absolute in the record).
            scale: Factor [m per file unit] from 1e-6 to 1e3, or 3 of them (x, y,
                z); ``1e-3`` for a file in millimetres.
            pose: Mesh-to-base transform, shape ``(4, 4)``; None for the identity.
            name: Unique name; None for ``"mesh<k>"``.

        Returns:
            Its name.

        Raises:
            CukekinError: the file does not exist or cannot be read, is not a
                regular file, is empty, larger than 64 MiB (``MAX_MESH_BYTES``, with
                the files it names), of another format, names a file that is not a
                regular file, is not readable by assimp, or its mesh has no
                triangles, none of positive area (those of zero area are left out),
                more than 200 000 (``MAX_MESH_TRIANGLES``) or non-finite vertices; the
                message names the file.
            InvalidArgumentError: a bad ``scale``, ``pose`` or ``name``.
        """
        return self.add(_mesh_from_file(self._name(name, "mesh"), path, scale, pose, None))

    def add_mesh_arrays(
        self,
        vertices: ArrayLike,
        triangles: ArrayLike,
        *,
        pose: ArrayLike | None = None,
        name: str | None = None,
    ) -> str:
        """Add a triangle mesh given as arrays (saved in the JSON with its arrays).

        Args:
            vertices: Vertices [m] in the mesh's frame, shape ``(V, 3)``, V >= 3.
            triangles: Vertex indices (integers), shape ``(T, 3)``, 1 <= T <= 200 000,
                one of positive area or more (those of zero area are left out of the
                checker's mesh: docs/collisions.md).
            pose: Mesh-to-base transform, shape ``(4, 4)``; None for the identity.
            name: Unique name; None for ``"mesh<k>"``.

        Returns:
            Its name.
        """
        record = MeshObstacle(
            self._name(name, "mesh"),
            vertices,  # type: ignore[arg-type]
            triangles,  # type: ignore[arg-type]
            _IDENTITY if pose is None else pose,  # type: ignore[arg-type]
        )
        return self.add(record)

    def remove(self, name: str) -> None:
        """Remove the obstacle ``name``.

        Raises:
            InvalidArgumentError: no obstacle has that name (the message lists them).
        """
        self[name]
        del self._obstacles[name]

    def to_json(self) -> str:
        """The scene as JSON text (``{"format": "cukekin-scene", "version": 1, ...}``).

        A mesh read from a file is written by its absolute path, scale and
        pose (its triangles are read again on loading); one from arrays with
        its arrays.
        """
        return self._json(None)

    def _json(self, folder: Path | None) -> str:
        """The JSON, a mesh file under ``folder`` written relative to it."""
        items = []
        for obstacle in self._obstacles.values():
            item: dict[str, Any] = {"kind": obstacle.kind, "name": obstacle.name}
            for key, value in vars(obstacle).items():
                if key != "name":
                    item[key] = value.tolist() if isinstance(value, np.ndarray) else value
            if isinstance(obstacle, MeshObstacle):
                _mesh_item(item, obstacle, folder)
            items.append(item)
        return json.dumps({"format": _FORMAT, "version": _VERSION, "obstacles": items})

    @classmethod
    def from_json(
        cls,
        text: str,
        *,
        folder: str | os.PathLike[str] | None = None,
        allow_outside: bool = False,
    ) -> Scene:
        """A scene from :meth:`to_json`'s text (a leading UTF-8 byte-order mark is skipped).

        A mesh file must lie in ``folder`` or below it (its real path, symbolic
        links followed): a scene file that names ``../../x.stl`` or
        ``/home/x.stl`` is refused unless ``allow_outside`` is True.

        Args:
            text: The JSON text.
            folder: Where a mesh's relative ``path`` is taken from; None for the
                working folder (:meth:`load` passes the JSON file's folder).
            allow_outside: Whether mesh files outside ``folder`` are read.

        Raises:
            InvalidArgumentError: not such JSON, an unknown kind, a missing or
                bad field (the message names it and the obstacle), or a mesh
                path outside ``folder`` without ``allow_outside``.
            CukekinError: a mesh file that is missing or cannot be read (the
                message names the file and the obstacle).
        """
        if folder is not None:
            _check_path(folder, "folder")
        if not isinstance(allow_outside, bool):
            raise InvalidArgumentError("allow_outside", "a bool", describe(allow_outside))
        base = None if folder is None else Path(folder)
        if isinstance(text, str) and text.startswith(_BOM):
            text = text[len(_BOM) :]
        try:
            data = json.loads(text, object_pairs_hook=_unique_keys)
        except _DuplicateKeyError as exc:
            raise InvalidArgumentError(
                "text", "scene JSON without repeated keys", f"the key {exc.key!r} twice"
            ) from None
        except RecursionError as exc:
            raise InvalidArgumentError(
                "text", "scene JSON", "JSON nested too deeply to read"
            ) from exc
        except (TypeError, ValueError) as exc:
            raise InvalidArgumentError("text", "scene JSON", f"{describe(text)} ({exc})") from exc
        if not isinstance(data, dict) or data.get("format") != _FORMAT:
            raise InvalidArgumentError("text", f'JSON with "format": "{_FORMAT}"', describe(data))
        version = data.get("version")
        if type(version) is not int or version != _VERSION:  # true == 1 and 1.0 == 1 in Python
            raise InvalidArgumentError("text", f"version {_VERSION}", repr(version))
        items = data.get("obstacles")
        if not isinstance(items, list):
            raise InvalidArgumentError("text", 'an "obstacles" list', describe(items))
        scene = cls()
        for k, item in enumerate(items):
            kind = item.get("kind") if isinstance(item, dict) else None
            if not isinstance(kind, str) or kind not in _KINDS:
                raise InvalidArgumentError(
                    f"obstacles[{k}].kind", f"one of {sorted(_KINDS)}", describe(kind)
                )
            fields = {key: value for key, value in item.items() if key != "kind"}
            points = fields.get("points")
            if kind == "points" and isinstance(points, list) and len(points) > MAX_SCENE_POINTS:
                raise InvalidArgumentError(  # before numpy reads millions of lists
                    f"obstacles[{k}].points",
                    f"at most {MAX_SCENE_POINTS} points (MAX_SCENE_POINTS)",
                    f"{len(points)} points",
                )
            try:
                if kind == "mesh" and fields.get("path") is not None:
                    scene.add(_mesh_fields(fields, base, k, allow_outside))
                else:
                    scene.add(_KINDS[kind](**fields))
            except CukekinError:
                raise
            except (TypeError, ValueError, RecursionError, OverflowError) as exc:
                # a missing or an unknown field, or a value numpy cannot read
                raise InvalidArgumentError(
                    f"obstacles[{k}]", f"the fields of a {kind} obstacle", f"{fields} ({exc})"
                ) from exc
        return scene

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write :meth:`to_json` to ``path``, whole or not at all.

        A mesh file in the JSON file's folder (or below it) is written by its
        path relative to that folder, so the two move together. The text goes
        to a temporary file that then replaces ``path`` (a reader never sees
        half a scene); a FIFO, socket, device or folder at ``path`` is refused
        (writing into a FIFO without a reader blocked for ever).

        Args:
            path: The scene file (a str path or ``os.PathLike``).

        Raises:
            InvalidArgumentError: ``path`` is not a path, names something other
                than a regular file, or the file cannot be written.
        """
        _check_path(path)
        name = os.fspath(path)
        if not isinstance(name, str):
            raise InvalidArgumentError("path", "a writable file (a str path)", describe(name))
        try:
            folder = Path(os.path.abspath(name)).parent
        except ValueError as exc:  # a NUL in the path
            raise InvalidArgumentError("path", "a writable file", f"{name!r} ({exc})") from exc
        write_text_atomic(name, self._json(folder), "path", "a writable scene file")

    @classmethod
    def load(cls, path: str | os.PathLike[str], *, allow_outside: bool = False) -> Scene:
        """Read a scene written by :meth:`save`.

        A mesh's relative ``path`` is taken from the JSON file's folder; its
        file is read again. It must lie in that folder or below it, unless
        ``allow_outside`` (see :meth:`from_json`).

        Args:
            path: The scene file.
            allow_outside: Whether mesh files outside the scene file's folder are read.

        Raises:
            InvalidArgumentError: ``path`` is not a path, the file cannot be
                read, is larger than :data:`MAX_SCENE_BYTES` or is not a scene.
            CukekinError: a mesh file that is missing or cannot be read (the
                message names the file and the obstacle).
        """
        text = read_text_capped(
            path, "path", "a readable scene file", cap=MAX_SCENE_BYTES, cap_name="MAX_SCENE_BYTES"
        )
        folder = Path(os.path.abspath(os.fspath(path))).parent
        return cls.from_json(text, folder=folder, allow_outside=allow_outside)


_IDENTITY = tuple(float(v) for v in np.eye(4).reshape(-1))
_MESH_FILE_FIELDS = frozenset({"name", "path", "scale", "pose"})


class _DuplicateKeyError(ValueError):
    """A JSON object with a key twice (``json`` would keep the last silently)."""

    def __init__(self, key: str) -> None:
        super().__init__(key)
        self.key = key


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """A JSON object's dict, refusing a repeated key."""
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _DuplicateKeyError(key)
        out[key] = value
    return out


def _check_path(path: object, argument: str = "path") -> None:
    if not isinstance(path, (str, os.PathLike)):
        raise InvalidArgumentError(argument, "a file path (str or os.PathLike)", describe(path))


def _mesh_from_file(
    name: str, path: object, scale: object, pose: object, folder: Path | None
) -> MeshObstacle:
    """A mesh obstacle read from ``path`` (relative: from ``folder``), ``scale`` applied."""
    where = mesh_path(path, folder)
    factors = _scale(scale)  # before the file is read
    vertices, triangles = load_mesh_file(where)
    scaled = vertices * np.array(factors)
    if flat_triangles(scaled, triangles).all():  # the record's refusal, naming the file
        raise InvalidArgumentError(
            "path",
            "a mesh with a triangle of positive area (those of zero area are left out)",
            f"{str(where)!r}, its {len(triangles)} triangles all of zero area",
        )
    return MeshObstacle(
        name,
        scaled,
        triangles,
        _pose(pose),  # type: ignore[arg-type]
        str(where),
        factors,
    )


def _pose(pose: object) -> object:
    return _IDENTITY if pose is None else pose


def _mesh_fields(
    fields: dict[str, Any], folder: Path | None, index: int, allow_outside: bool
) -> MeshObstacle:
    """A mesh obstacle from a JSON item that names its file (inside ``folder``, unless allowed)."""
    unknown = sorted(set(fields) - _MESH_FILE_FIELDS)
    if unknown or "name" not in fields:
        raise InvalidArgumentError(
            f"obstacles[{index}]",
            f"the fields of a mesh obstacle from a file ({sorted(_MESH_FILE_FIELDS)})",
            f"{sorted(fields)}",
        )
    if not allow_outside:
        base = os.path.realpath(Path.cwd() if folder is None else folder)
        where = os.path.realpath(mesh_path(fields["path"], folder))
        if os.path.commonpath([base, where]) != base:
            raise InvalidArgumentError(
                f"obstacles[{index}].path",
                f"a mesh file in the scene's folder {base!r} or below it (pass "
                "allow_outside=True to read others)",
                repr(fields["path"]),
            )
    try:
        return _mesh_from_file(
            fields["name"],
            fields["path"],
            fields.get("scale", 1.0),
            fields.get("pose"),
            folder,
        )
    except CukekinError as exc:
        if isinstance(exc, InvalidArgumentError):
            raise
        raise CukekinError(f"obstacles[{index}] ({fields['name']!r}): {exc}") from None


def _mesh_item(item: dict[str, Any], obstacle: MeshObstacle, folder: Path | None) -> None:
    """Write a mesh read from a file by its path, scale and pose (not its arrays)."""
    if obstacle.path is None:
        del item["path"], item["scale"]
        return
    del item["vertices"], item["triangles"]
    if folder is not None:
        relative = os.path.relpath(obstacle.path, folder)
        if not relative.startswith(os.pardir):
            item["path"] = relative
