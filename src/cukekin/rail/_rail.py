"""The rail: where the arm's base is when the vehicle stands at ``s`` along it.

A harvesting vehicle runs on the greenhouse's heating-pipe rails. The rail is
a polyline in the greenhouse frame; ``s`` is the distance travelled along it
[m]. At ``s`` the *carriage frame* has its origin on the polyline, its x axis
along the travel, its z axis up (the greenhouse's z) and its y axis to the
left of the travel; the arm's base is fixed on the carriage by
``transform_base_to_carriage``. The default mount turns the base so that its
x axis points to the right of the travel and its y axis along it: a row of
plants on the right of a rail that runs along the greenhouse's y axis is then
in front of the arm, as :func:`cukekin.plant_row` builds it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, FloatArray
from .._validate import as_float, as_float_array, as_transform, describe, frozen_copy
from ..model import Arm

__all__ = ["DEFAULT_MOUNT", "Rail"]

_MAX = 1e5  # [m] coordinates beyond this are a unit slip (millimetres)
MAX_VERTICES = 1000  # a rail's polyline vertices at most (a greenhouse's rails are straight)
_MIN_SEGMENT = 1e-6  # [m] shorter segments are repeated points


def _points(value: ArrayLike, name: str) -> FloatArray:
    """Points [m] of shape ``(N, 3)`` (or one, ``(3,)``) within +-1e5 m, as ``(N, 3)``."""
    p = np.atleast_2d(as_float_array(value, name, last=3))
    if p.ndim != 2:
        raise ShapeError(name, "points [m] of shape (N, 3)", str(np.shape(value)))
    if not (np.abs(p) <= _MAX).all():
        raise InvalidArgumentError(name, f"coordinates within +-{_MAX:g} m", "larger ones (mm?)")
    return p


def _default_mount() -> FloatArray:
    mount = np.eye(4)
    mount[:3, :3] = [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]  # Rz(-90 deg)
    mount.setflags(write=False)
    return mount


DEFAULT_MOUNT = _default_mount()
"""The default base-to-carriage transform: the base's x axis to the right of the travel."""


@dataclass(frozen=True, eq=False)
class Rail:
    """A polyline rail in the greenhouse frame and the arm's base on its carriage.

    Attributes:
        points: The polyline's vertices [m] in the greenhouse frame, shape
            ``(K, 3)``, K >= 2; no segment vertical or shorter than 1 um.
        s_min: The first position the vehicle may stand at [m] (0: the first vertex).
        s_max: The last [m]; ``inf`` (the default) for the polyline's length.
        transform_base_to_carriage: The arm's mount, shape ``(4, 4)``
            (:data:`DEFAULT_MOUNT` by default).

    Raises:
        InvalidArgumentError: points that are not finite numbers within
            +-1e5 m, a vertical or repeated segment, limits outside
            ``[0, length]`` or not increasing, a mount that is not a rigid transform.
        ShapeError: ``points`` is not ``(K, 3)`` with K >= 2.

    Example:
        >>> rail = Rail.line((0.0, 0.0, 0.1), (0.0, 10.0, 0.1))
        >>> rail.length, rail.base_to_greenhouse(2.5)[:3, 3].tolist()
        (10.0, [0.0, 2.5, 0.1])
    """

    points: FloatArray
    s_min: float = 0.0
    s_max: float = math.inf
    transform_base_to_carriage: FloatArray = field(default_factory=lambda: DEFAULT_MOUNT)

    def __post_init__(self) -> None:
        points = as_float_array(self.points, "points", expected="polyline vertices [m] (K, 3)")
        if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < 2:
            raise ShapeError(
                "points", "polyline vertices [m] of shape (K, 3), K >= 2", str(points.shape)
            )
        if points.shape[0] > MAX_VERTICES:
            raise InvalidArgumentError(
                "points", f"at most MAX_VERTICES = {MAX_VERTICES} vertices", str(points.shape[0])
            )
        if not (np.abs(points) <= _MAX).all():
            raise InvalidArgumentError(
                "points", f"coordinates within +-{_MAX:g} m", "larger ones (mm?)"
            )
        steps = np.diff(points, axis=0)
        lengths = np.linalg.norm(steps, axis=1)
        horizontal = np.linalg.norm(steps[:, :2], axis=1)
        if not (lengths >= _MIN_SEGMENT).all():
            raise InvalidArgumentError("points", "segments at least 1 um long", "a repeated vertex")
        if not (horizontal >= 1e-3 * lengths).all():
            raise InvalidArgumentError("points", "segments that are not vertical", "a vertical one")
        object.__setattr__(self, "points", frozen_copy(points))
        total = float(lengths.sum())
        low = as_float(self.s_min, "s_min", minimum=0.0, maximum=total, unit="m")
        default = isinstance(self.s_max, float) and self.s_max == math.inf
        high = total if default else as_float(self.s_max, "s_max", maximum=total, unit="m")
        if not low < high:
            raise InvalidArgumentError("s_max", f"a number > s_min ({low:g} m)", repr(high))
        object.__setattr__(self, "s_min", low)
        object.__setattr__(self, "s_max", high)
        mount = as_transform(self.transform_base_to_carriage, "transform_base_to_carriage")
        object.__setattr__(self, "transform_base_to_carriage", frozen_copy(mount))

    @classmethod
    def line(
        cls,
        start: ArrayLike,
        end: ArrayLike,
        *,
        transform_base_to_carriage: ArrayLike | None = None,
    ) -> Rail:
        """A straight rail from ``start`` to ``end`` [m], greenhouse frame.

        Args:
            start: The first point [m], 3 values.
            end: The last point [m], 3 values.
            transform_base_to_carriage: The arm's mount, ``(4, 4)``; None for
                :data:`DEFAULT_MOUNT`.

        Returns:
            A :class:`Rail` with ``s`` from 0 to the distance between them.
        """
        ends = []
        for value, name in ((start, "start"), (end, "end")):
            point = as_float_array(value, name, last=3)
            if point.shape != (3,):
                raise ShapeError(name, "a point [m], 3 values", f"shape {point.shape}")
            ends.append(point)
        points = np.stack(ends)
        mount = DEFAULT_MOUNT if transform_base_to_carriage is None else transform_base_to_carriage
        return cls(points, transform_base_to_carriage=np.asarray(mount, dtype=np.float64))

    @property
    def length(self) -> float:
        """The polyline's length [m]."""
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=1).sum())

    @property
    def _starts(self) -> FloatArray:
        """Arc length [m] at each vertex, shape ``(K,)``."""
        lengths = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        return np.concatenate([[0.0], np.cumsum(lengths)])

    def segment(self, s: ArrayLike) -> np.ndarray:
        """The index of the segment each ``s`` lies on (a vertex: the segment after it).

        Args:
            s: Positions [m], any shape, within ``[s_min, s_max]``.

        Returns:
            Integers, the shape of ``s``.
        """
        values = self._s(s)
        starts = self._starts
        index = np.searchsorted(starts, values, side="right") - 1
        return np.clip(index, 0, self.points.shape[0] - 2)

    def _s(self, s: ArrayLike, name: str = "s") -> FloatArray:
        values = as_float_array(s, name)
        slack = 1e-9 * max(1.0, self.length)
        if not ((values >= self.s_min - slack) & (values <= self.s_max + slack)).all():
            raise InvalidArgumentError(
                name,
                f"positions within the rail's limits [{self.s_min:g}, {self.s_max:g}] m",
                "one outside them",
            )
        return np.clip(values, self.s_min, self.s_max)

    def carriage_to_greenhouse(self, s: ArrayLike) -> FloatArray:
        """The carriage frame at ``s``: ``transform_carriage_to_greenhouse``.

        Args:
            s: Positions along the rail [m], shape ``()`` or ``(...)``.

        Returns:
            Transforms, shape ``(4, 4)`` or ``(..., 4, 4)``.

        Raises:
            InvalidArgumentError: a position outside ``[s_min, s_max]``.
        """
        values = self._s(s)
        k = self.segment(values)
        a, b = self.points[k], self.points[k + 1]
        step = b - a
        along = step / np.linalg.norm(step, axis=-1, keepdims=True)
        origin = a + (values - self._starts[k])[..., None] * along
        heading = step[..., :2] / np.linalg.norm(step[..., :2], axis=-1, keepdims=True)
        x = along
        y = np.stack([-heading[..., 1], heading[..., 0], np.zeros_like(heading[..., 0])], axis=-1)
        z = np.cross(x, y)
        out = np.zeros((*values.shape, 4, 4))
        out[..., :3, 0], out[..., :3, 1], out[..., :3, 2], out[..., :3, 3] = x, y, z, origin
        out[..., 3, 3] = 1.0
        return out

    def base_to_greenhouse(self, s: ArrayLike) -> FloatArray:
        """The arm's base at ``s``: ``transform_base_to_greenhouse``, shape ``(..., 4, 4)``.

        Args:
            s: Positions along the rail [m], shape ``()`` or ``(...)``.

        Returns:
            Transforms that map base-frame coordinates to greenhouse ones.
        """
        return self.carriage_to_greenhouse(s) @ self.transform_base_to_carriage

    def to_base(self, s: ArrayLike, points: ArrayLike) -> FloatArray:
        """Greenhouse points [m] in the base frame at each ``s``.

        Args:
            s: Positions along the rail [m], shape ``(M,)`` (or ``()``).
            points: Points [m] in the greenhouse frame, shape ``(N, 3)`` (or ``(3,)``).

        Returns:
            Shape ``(N, M, 3)`` (axes of size 1 dropped where ``s`` or
            ``points`` were single).
        """
        where = self._s(s)
        if where.ndim > 1:
            raise ShapeError("s", "positions [m] of shape (M,)", f"shape {where.shape}")
        frames = self.base_to_greenhouse(np.atleast_1d(where))
        p = _points(points, "points")
        rotation, origin = frames[:, :3, :3], frames[:, :3, 3]
        local = np.einsum("mji,nmj->nmi", rotation, p[:, None, :] - origin[None])
        shape = (() if np.ndim(points) == 1 else (p.shape[0],)) + (
            () if np.ndim(s) == 0 else (frames.shape[0],)
        )
        out: FloatArray = local.reshape((*shape, 3))
        return out

    def directions_to_base(self, s: ArrayLike, directions: ArrayLike) -> FloatArray:
        """Greenhouse directions in the base frame at each ``s``, shape ``(N, M, 3)``.

        Args:
            s: Positions along the rail [m], shape ``(M,)``.
            directions: Vectors in the greenhouse frame, shape ``(N, 3)``.

        Returns:
            The same vectors in each stop's base axes.
        """
        frames = self.base_to_greenhouse(np.atleast_1d(self._s(s)))
        d = np.atleast_2d(as_float_array(directions, "directions", last=3))
        out: FloatArray = np.einsum("mji,nj->nmi", frames[:, :3, :3], d)
        return out

    def tool_to_greenhouse(self, arm: Arm, s: float, q: ArrayLike) -> FloatArray:
        """The arm's tool pose in the greenhouse frame with the vehicle at ``s``.

        Args:
            arm: The arm on the carriage.
            s: Position along the rail [m].
            q: Joint values [rad], shape ``(n,)`` or ``(..., n)``.

        Returns:
            ``transform_tool_to_greenhouse``, shape ``(4, 4)`` or ``(..., 4, 4)``.
        """
        if not isinstance(arm, Arm):
            raise InvalidArgumentError("arm", "an Arm", describe(arm))
        frame = self.base_to_greenhouse(as_float(s, "s", unit="m"))
        out: FloatArray = frame @ arm.fk(q)
        return out

    def project(self, points: ArrayLike) -> FloatArray:
        """The arc length [m] of the polyline point nearest each point (not clipped to the limits).

        Args:
            points: Points [m] in the greenhouse frame, shape ``(N, 3)``.

        Returns:
            Shape ``(N,)``; below ``s_min`` or above ``s_max`` for points beyond the rail's ends.
        """
        p = _points(points, "points")
        a, b = self.points[:-1], self.points[1:]
        step = b - a
        length = np.linalg.norm(step, axis=1)
        low, high = np.zeros(step.shape[0]), np.ones(step.shape[0])
        low[0], high[-1] = -np.inf, np.inf  # the end segments go on past the ends
        out: FloatArray = np.empty(p.shape[0])
        chunk = max(1, 2**20 // step.shape[0])  # (chunk, K, 3) arrays of a few MB
        for first in range(0, p.shape[0], chunk):
            q = p[first : first + chunk]
            t = np.einsum("nki,ki->nk", q[:, None] - a[None], step) / length**2
            inner = np.clip(t, low, high)
            nearest = a[None] + inner[..., None] * step[None]
            k = np.linalg.norm(q[:, None] - nearest, axis=2).argmin(axis=1)
            out[first : first + chunk] = (
                self._starts[k] + inner[np.arange(q.shape[0]), k] * length[k]
            )
        return out

    def stops(self, spacing: float) -> FloatArray:
        """Candidate stops from ``s_min`` to ``s_max``, at most ``spacing`` [m] apart.

        Args:
            spacing: The largest gap between neighbouring stops [m] > 0.

        Returns:
            Positions [m], shape ``(M,)``, both limits included.
        """
        gap = as_float(spacing, "spacing", positive=True, unit="m")
        steps = (self.s_max - self.s_min) / gap
        if not steps < 1_000_000:
            raise InvalidArgumentError("spacing", "at most 1e6 stops along the rail", f"{gap!r} m")
        count = int(np.ceil(steps - 1e-9)) + 1
        if count > 1_000_000:
            raise InvalidArgumentError("spacing", "at most 1e6 stops along the rail", f"{gap!r} m")
        return np.linspace(self.s_min, self.s_max, max(count, 2))

    def __repr__(self) -> str:
        return (
            f"Rail({self.points.shape[0]} vertices, length {self.length:.3f} m, "
            f"s in [{self.s_min:.3f}, {self.s_max:.3f}] m)"
        )
