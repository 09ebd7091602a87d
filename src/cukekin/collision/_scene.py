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
from .._validate import describe, read_text_capped
from ._obstacles import (
    BoxObstacle,
    CapsuleObstacle,
    Obstacle,
    PointsObstacle,
    SphereObstacle,
)

__all__ = ["MAX_SCENE_BYTES", "Scene"]

MAX_SCENE_BYTES = 64 * 1024 * 1024
"""A scene file larger than this [bytes] is refused by :meth:`Scene.load` (64 MiB)."""

_FORMAT = "cukekin-scene"
_VERSION = 1
_KINDS: dict[str, type[Any]] = {
    "capsule": CapsuleObstacle,
    "box": BoxObstacle,
    "sphere": SphereObstacle,
    "points": PointsObstacle,
}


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
                :class:`SphereObstacle` or :class:`PointsObstacle`.

        Returns:
            Its name.

        Raises:
            InvalidArgumentError: not an obstacle record, or its name is taken.
        """
        if not isinstance(obstacle, tuple(_KINDS.values())):
            raise InvalidArgumentError("obstacle", "an obstacle record", describe(obstacle))
        self._name(obstacle.name, obstacle.kind)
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
        return self.add(CapsuleObstacle(self._name(name, "capsule"), p0, p1, radius))  # type: ignore[arg-type]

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
        box = BoxObstacle(self._name(name, "box"), center, size, rotation)  # type: ignore[arg-type]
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
        return self.add(SphereObstacle(self._name(name, "sphere"), center, radius))  # type: ignore[arg-type]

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
        return self.add(PointsObstacle(self._name(name, "points"), points, radius))  # type: ignore[arg-type]

    def remove(self, name: str) -> None:
        """Remove the obstacle ``name``.

        Raises:
            InvalidArgumentError: no obstacle has that name (the message lists them).
        """
        self[name]
        del self._obstacles[name]

    def to_json(self) -> str:
        """The scene as JSON text (``{"format": "cukekin-scene", "version": 1, ...}``)."""
        items = []
        for obstacle in self._obstacles.values():
            item: dict[str, Any] = {"kind": obstacle.kind, "name": obstacle.name}
            for key, value in vars(obstacle).items():
                if key != "name":
                    item[key] = value.tolist() if isinstance(value, np.ndarray) else value
            items.append(item)
        return json.dumps({"format": _FORMAT, "version": _VERSION, "obstacles": items})

    @classmethod
    def from_json(cls, text: str) -> Scene:
        """A scene from :meth:`to_json`'s text.

        Raises:
            InvalidArgumentError: not such JSON, an unknown kind, a missing or
                bad field (the message names it and the obstacle).
        """
        try:
            data = json.loads(text)
        except RecursionError as exc:
            raise InvalidArgumentError(
                "text", "scene JSON", "JSON nested too deeply to read"
            ) from exc
        except (TypeError, ValueError) as exc:
            raise InvalidArgumentError("text", "scene JSON", f"{describe(text)} ({exc})") from exc
        if not isinstance(data, dict) or data.get("format") != _FORMAT:
            raise InvalidArgumentError("text", f'JSON with "format": "{_FORMAT}"', describe(data))
        if data.get("version") != _VERSION:
            raise InvalidArgumentError("text", f"version {_VERSION}", repr(data.get("version")))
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
            try:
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
        """Write :meth:`to_json` to ``path``.

        Raises:
            InvalidArgumentError: ``path`` is not a path, or the file cannot be
                written.
        """
        _check_path(path)
        try:
            Path(path).write_text(self.to_json())
        except (OSError, ValueError) as exc:  # ValueError: a NUL in the path
            raise InvalidArgumentError("path", "a writable file", f"{path!s} ({exc})") from exc

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Scene:
        """Read a scene written by :meth:`save`.

        Raises:
            InvalidArgumentError: ``path`` is not a path, the file cannot be
                read, is larger than :data:`MAX_SCENE_BYTES` or is not a scene.
        """
        text = read_text_capped(
            path, "path", "a readable scene file", cap=MAX_SCENE_BYTES, cap_name="MAX_SCENE_BYTES"
        )
        return cls.from_json(text)


def _check_path(path: object) -> None:
    if not isinstance(path, (str, os.PathLike)):
        raise InvalidArgumentError("path", "a file path (str or os.PathLike)", describe(path))
