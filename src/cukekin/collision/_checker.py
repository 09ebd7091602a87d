"""CollisionChecker: batched collision checks of an arm against a scene and itself.

The batches run in the compiled core (``cukekin._core.col``): Pinocchio places
the arm's shapes, boxes, capsule bounds and conservative sphere models of the
arm's shapes prove most pairs apart, and coal's narrow phase checks the rest
(the answer is coal's: see docs/collisions.md). A scene of up to 64 shapes is
scanned shape by shape; a larger one (10^4 obstacles, 10^5 points) goes
through coal's dynamic AABB tree, so that a link meets only the obstacles near
it. The GIL is released and the batch is split over the cores; one plain
configuration takes a fast path on the calling thread.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Iterable, Sequence
from typing import Any, Protocol

import numpy as np

from .._core.col import GJK_TOLERANCE, PRUNE_SPHERES
from .._errors import BatchIndexError, InvalidArgumentError, ShapeError
from .._typing import ArrayLike, BoolArray, FloatArray
from .._validate import as_float, describe, frozen
from ..model import Arm
from ._bound import JointReads, motion_weights, pair_weights
from ._core import SceneArrays, core_checker
from ._geometry import (
    ArmShape,
    EndEffector,
    default_end_effector,
    link_geometry,
    link_shapes,
    self_pairs,
    tool_shapes,
)
from ._meshes import package_directories
from ._path import check_samples
from ._report import CollisionReport
from ._scene import Scene
from ._srdf import disabled_pairs

__all__ = ["CollisionChecker", "SampledPath"]


_MAX_JOINT = 1e6  # [rad or m] a path check refuses joint values beyond this (a unit mistake)


def _frozen_bool(value: bool) -> BoolArray:
    """A read-only 0-d boolean array (what ``free`` returns for one configuration).

    A view of immutable bytes: shared between calls, so that no caller may make it
    writeable again (``flags.writeable = True`` raises) and change later answers.
    """
    out: BoolArray = np.frombuffer(bytes([bool(value)]), dtype=np.bool_).reshape(())
    return out


_FREE, _NOT_FREE = _frozen_bool(True), _frozen_bool(False)


def _path_q(values: FloatArray, name: str) -> FloatArray:
    """``values`` if every joint value is within +-1e6 (steps between them stay finite)."""
    if not (np.abs(values) <= _MAX_JOINT).all():
        raise InvalidArgumentError(name, f"joint values within +-{_MAX_JOINT:g}", "larger ones")
    return values


class SampledPath(Protocol):
    """What a path check reads of a trajectory: sample times and joint values."""

    @property
    def t(self) -> FloatArray:
        """Sample times [s], shape ``(N,)``."""

    @property
    def q(self) -> FloatArray:
        """Joint values [rad], shape ``(N, n)``."""


class CollisionChecker:
    """Collision checks of ``arm`` against ``scene`` (and itself), batched over configurations.

    The arm's shapes are its URDF's ``<collision>`` elements, primitives or
    meshes (a capsule per link for an arm built from a bare model), and the
    end-effector's, on the tool frame. Self-collision checks the pairs of
    shapes on non-adjacent bodies (:attr:`self_pairs`), less the link pairs
    an SRDF disables.

    Args:
        arm: The arm.
        scene: The obstacles, in the arm's base frame. The checker takes a
            snapshot: later changes to the scene do not reach it.
        margin: Clearance [m] >= 0 a configuration must keep to be free.
        self_collision: Whether the arm's own non-adjacent pairs are checked.
        end_effector: The gripper's shapes on the tool frame. None: the
            paper's gripper and cutter (:func:`default_end_effector`) on a
            :class:`~cukekin.CucumberArm`, none on any other arm (its own
            geometry only; pass ``default_end_effector(arm)`` or an
            :class:`EndEffector` of its own to add one).
        package_dirs: Folders where the URDF's collision meshes are found:
            ``package://PKG/rest`` is ``DIR/PKG/rest``, a relative name is
            ``DIR/name`` (pass the URDF's own folder); ``ROS_PACKAGE_PATH``'s
            folders are searched after them.
        srdf: An SRDF file (or its text) whose ``<disable_collisions>`` link
            pairs the self-collision check leaves out; None: adjacency only.

    Raises:
        InvalidArgumentError: an argument of the wrong type or value.
        CukekinError: a collision mesh file that is missing, empty, too large
            or unreadable.

    Example:
        >>> import cukekin
        >>> row = cukekin.plant_row()
        >>> checker = cukekin.CollisionChecker(cukekin.CucumberArm(), row.scene)
        >>> checker.free([[-1.5, 1.5, -1.5, 1.5], [0.0, 0.3, -0.6, 0.3]]).tolist()
        [True, False]
    """

    def __init__(
        self,
        arm: Arm,
        scene: Scene,
        *,
        margin: float = 0.0,
        self_collision: bool = True,
        end_effector: EndEffector | None = None,
        package_dirs: Iterable[str | os.PathLike[str]] | None = None,
        srdf: str | os.PathLike[str] | None = None,
    ) -> None:
        if not isinstance(arm, Arm):
            raise InvalidArgumentError("arm", "an Arm", describe(arm))
        if not isinstance(scene, Scene):
            raise InvalidArgumentError("scene", "a Scene", describe(scene))
        if not isinstance(self_collision, (bool, np.bool_)):
            raise InvalidArgumentError("self_collision", "a bool", describe(self_collision))
        if end_effector is None:
            end_effector = default_end_effector(arm) if arm.paper_gripper else EndEffector()
        elif not isinstance(end_effector, EndEffector):
            raise InvalidArgumentError(
                "end_effector", "an EndEffector or None", describe(end_effector)
            )
        self._arm = arm
        self._margin = as_float(margin, "margin", nonnegative=True, unit="m")
        self._self = bool(self_collision)
        self._end_effector = end_effector
        self._obstacles = scene.obstacles
        self._package_dirs = package_directories(package_dirs)
        self._srdf = srdf
        disabled = frozenset() if srdf is None else disabled_pairs(srdf)
        # The links' shapes are built once per arm and kept by its Robot (shared by its
        # checkers); the end-effector's are this checker's.
        links = link_geometry(arm, self._package_dirs)
        tool = tool_shapes(arm, end_effector)
        self._shapes = (*link_shapes(links), *tool)
        self._pairs = self_pairs(arm.model, self._shapes, disabled)
        pairs = np.array(self._pairs, dtype=np.int64).reshape(-1, 2)
        self._pair_columns = (pairs[:, 0].copy(), pairs[:, 1].copy())
        self._rows = SceneArrays(self._obstacles)
        robot = arm.core  # the arm's compiled Robot, shared with its kinematics and IK
        self._reads: JointReads = robot.joint_reads()
        self._core = core_checker(robot, links, tool, self._rows, self._pairs)
        # One plain configuration goes straight to the core (free_one) unless joint values
        # need checks of their own (unit-circle pairs).
        self._free1 = None if arm.unit_spans else self._core.free_one
        self._weights: FloatArray | None = None
        self._pair_bounds: FloatArray | None = None
        self._plan_arrays: Any = None  # plan_path's arrays (see _planner._arrays)

    def __reduce__(self) -> tuple[Any, ...]:
        # The compiled core cannot be pickled: rebuild from the arm, the scene and the
        # options (so a checker crosses to a spawn pool's workers, and deep-copies).
        options = {
            "margin": self._margin,
            "self_collision": self._self,
            "end_effector": self._end_effector,
            "package_dirs": [str(folder) for folder in self._package_dirs],
            "srdf": self._srdf,
        }
        return (_rebuild_checker, (self._arm, self.scene, options))

    @property
    def arm(self) -> Arm:
        """The arm."""
        return self._arm

    @property
    def scene(self) -> Scene:
        """A copy of the scene the checker was built with."""
        scene = Scene()
        for obstacle in self._obstacles:
            scene.add(obstacle)
        return scene

    @property
    def margin(self) -> float:
        """Clearance [m] a free configuration keeps."""
        return self._margin

    @property
    def self_collision(self) -> bool:
        """Whether non-adjacent pairs of the arm's own shapes are checked."""
        return self._self

    @property
    def gjk_tolerance(self) -> float:
        """GJK's convergence tolerance [m] of the distance queries (coal's default in ``free``)."""
        return float(GJK_TOLERANCE)

    @property
    def end_effector(self) -> EndEffector:
        """The end-effector's shapes."""
        return self._end_effector

    @property
    def shapes(self) -> tuple[ArmShape, ...]:
        """The arm's collision shapes, links first, then the end-effector's."""
        return self._shapes

    @property
    def _slow_clearance(self) -> bool:
        """Whether clearances cost far more than ``free`` (meshes on the arm or in the scene).

        Path checks and the planner then prove steps by the sweep test first (:mod:`._sweep`).
        """
        return any(shape.kind == "mesh" for shape in self._shapes) or any(
            obstacle.kind == "mesh" for obstacle in self._obstacles
        )

    @property
    def self_pairs(self) -> tuple[tuple[str, str], ...]:
        """Names of the pairs of the arm's shapes checked against each other."""
        return tuple((self._shapes[a].name, self._shapes[b].name) for a, b in self._pairs)

    def without(self, *names: str) -> CollisionChecker:
        """The same checker without the obstacles ``names`` (the fruit being grasped).

        Raises:
            InvalidArgumentError: a name that is not an obstacle of the scene.
        """
        scene = self.scene
        for name in names:
            scene.remove(name)
        return CollisionChecker(
            self._arm,
            scene,
            margin=self._margin,
            self_collision=self._self,
            end_effector=self._end_effector,
            package_dirs=self._package_dirs,
            srdf=self._srdf,
        )

    def _batch(self, q: ArrayLike) -> tuple[FloatArray, tuple[int, ...]]:
        values = self._arm.check_q(q)
        shape = values.shape[:-1]
        return np.ascontiguousarray(values.reshape(-1, self._arm.n)), shape

    def free(self, q: ArrayLike) -> BoolArray:
        """Whether each configuration keeps ``margin`` from the scene (and from itself).

        Args:
            q: Joint values [rad], shape ``(n,)`` or ``(..., n)``.

        Returns:
            Booleans, shape ``()`` or ``(...)``. For one configuration, a
            read-only 0-d array (shared between calls).

        Raises:
            ShapeError: the last axis is not ``n`` long.
            NonFiniteError: NaN or infinite entries.
        """
        # One plain configuration (a contiguous float64 (n,) array, or a list of n floats):
        # checked on this thread, about 1 us beyond the check itself.
        if self._free1 is not None:
            one = self._free1(q, self._margin, self._self)
            if one is not None:
                return _FREE if one else _NOT_FREE
        flat, shape = self._batch(q)
        if shape == ():
            return _FREE if self._free(flat, self._margin)[0] else _NOT_FREE
        result: BoolArray = self._free(flat, self._margin).reshape(shape)
        return result

    def free_touching(self, q: ArrayLike, touches: ArrayLike) -> BoolArray:
        """:meth:`free` with, per configuration, one obstacle the gripper may touch left out.

        The batch form of a harvest cycle's ``touches`` (the grasped fruit):
        row ``i`` is checked against every obstacle but ``scene.names[touches[i]]``.

        Args:
            q: Joint values [rad], shape ``(n,)`` or ``(..., n)``.
            touches: Obstacle indices (in the order of the scene's ``names``),
                -1 for none, shape ``()`` or the batch shape ``(...)`` of ``q``.

        Returns:
            Booleans, shape ``()`` or ``(...)``.

        Raises:
            ShapeError: the last axis of ``q`` is not ``n`` long, or ``touches``
                is not of its batch shape.
            InvalidArgumentError: ``touches`` is not integers in ``[-1, obstacles)``.

        Example:
            >>> import cukekin
            >>> row = cukekin.plant_row(plants=1, fruit_per_plant=1)
            >>> checker = cukekin.CollisionChecker(cukekin.CucumberArm(), row.scene)
            >>> checker.free_touching([0.0, 0.3, -0.6, 0.3], -1).tolist()
            False
        """
        flat, shape = self._batch(q)
        index = np.asarray(touches)
        if index.dtype.kind not in "iu" and not (index.dtype.kind in "bf" and index.size == 0):
            raise InvalidArgumentError(
                "touches", "obstacle indices (integers), -1 for none", describe(touches)
            )
        if index.shape != shape:
            raise ShapeError("touches", f"the batch shape of q, {shape}", f"shape {index.shape}")
        count = len(self._obstacles)
        # Compared before the cast: a uint64 2**64 - 1 would wrap to -1 ("none") in int64.
        low = np.zeros(index.shape, bool) if index.dtype.kind == "u" else index < -1
        if index.size and (low | (index >= count)).any():
            raise InvalidArgumentError("touches", f"indices in [-1, {count})", "others")
        index = index.reshape(-1).astype(np.int64)
        first = np.append(self._rows.first, self._rows.kinds.shape[0])
        skip = np.zeros((index.size, 2), dtype=np.int32)
        some = index >= 0
        skip[some, 0] = first[index[some]]
        skip[some, 1] = first[index[some] + 1]
        out = np.empty(flat.shape[0], dtype=np.uint8)
        self._core.free_skip(flat, self._margin, self._self, skip, out)
        result: BoolArray = out.astype(bool).reshape(shape)
        return result

    def _free(self, q: FloatArray, margin: float, prune: int = PRUNE_SPHERES) -> BoolArray:
        """Whether each row of ``q`` (B, n), validated, keeps ``margin`` [m] (the core's batch).

        ``prune``: how the core prunes pairs before coal (``_core.col.PRUNE_*``: the same
        answers; the tests and benchmarks compare them).
        """
        out = np.empty(q.shape[0], dtype=np.uint8)
        self._core.free(q, margin, self._self, out, prune)
        result: BoolArray = out.astype(bool)
        return result

    def _free_extra(self, q: FloatArray, extra: FloatArray) -> BoolArray:
        """Whether each row of ``q`` (B, n) keeps the margin plus ``extra`` (B, S + P) [m].

        ``extra``: per row, one margin per arm shape (against the scene), then one per
        self pair (the core's order).
        """
        out = np.empty(q.shape[0], dtype=np.uint8)
        self._core.free_extra(q, self._margin, self._self, extra, out)
        result: BoolArray = out.astype(bool)
        return result

    def _clearance(self, q: FloatArray) -> tuple[FloatArray, Any, Any]:
        """Clearance [m] of each row of ``q`` (B, n), validated, and its pair (the core's codes)."""
        n = q.shape[0]
        distance = np.empty(n)
        arm = np.empty(n, dtype=np.int32)
        other = np.empty(n, dtype=np.int32)
        self._core.clearance(q, self._self, distance, arm, other)
        return distance, arm, other

    def clearance(self, q: ArrayLike) -> FloatArray:
        """Signed minimum distance [m] from the arm to the scene (and between self pairs).

        Negative where shapes interpenetrate (coal's penetration depth); +inf
        when there is nothing to be near. The margin is not subtracted: a
        configuration is free where the clearance exceeds :attr:`margin`.

        Args:
            q: Joint values [rad], shape ``(n,)`` or ``(..., n)``.

        Returns:
            Distances [m], shape ``()`` or ``(...)``.
        """
        flat, shape = self._batch(q)
        distance, _, _ = self._clearance(flat)
        result: FloatArray = distance.reshape(shape)
        return result

    def nearest(self, q: ArrayLike) -> tuple[float, tuple[str, str]]:
        """The clearance of one configuration and the pair of shapes that sets it.

        Args:
            q: Joint values [rad], shape ``(n,)``.

        Returns:
            ``(clearance [m], (arm shape, obstacle or arm shape))``; the pair is
            ``("", "")`` when there is nothing to be near.

        Raises:
            ShapeError: ``q`` is not one configuration.
        """
        flat, shape = self._batch(q)
        if shape != ():
            raise ShapeError(
                "q", f"one configuration, shape ({self._arm.n},)", f"shape {(*shape, self._arm.n)}"
            )
        distance, arm, other = self._clearance(flat)
        return float(distance[0]), self.pair_names(int(arm[0]), int(other[0]))

    def pair_names(self, arm: int, other: int) -> tuple[str, str]:
        """Names of a pair as the core reports it (an arm shape; a scene row or ``-1 - shape``).

        Args:
            arm: Index of an arm shape in :attr:`shapes`, or -1 (with ``other``
                -1) for "nothing near".
            other: A scene row (a point of a cloud is a row of its own), or
                ``-1 - shape`` for the arm shape ``shape``.

        Returns:
            ``(arm shape, obstacle or arm shape)``; ``("", "")`` for ``(-1, -1)``.

        Raises:
            BatchIndexError: ``arm`` or ``other`` is not an integer index of a
                shape or a scene row (or only one of them is -1).
        """
        shapes, rows = len(self._shapes), int(self._rows.owner.shape[0])
        for name, value in (("arm", arm), ("other", other)):
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
                raise BatchIndexError(name, "an integer index", describe(value))
        arm, other = int(arm), int(other)
        if arm == -1 and other == -1:
            return ("", "")
        if not 0 <= arm < shapes:
            raise BatchIndexError("arm", f"an arm shape's index in [0, {shapes})", f"{arm}")
        if not -shapes <= other < rows:
            raise BatchIndexError(
                "other",
                f"a scene row in [0, {rows}) or -1 - an arm shape's index, in [{-shapes}, -1]",
                f"{other}",
            )
        if other < 0:
            return (self._shapes[arm].name, self._shapes[-1 - other].name)
        owner = int(self._rows.owner[other])
        obstacle = self._obstacles[owner]
        name = obstacle.name
        if obstacle.kind == "points":
            name = f"{name}[{other - int(self._rows.first[owner])}]"
        return (self._shapes[arm].name, name)

    def check(self, trajectory: SampledPath) -> CollisionReport:
        """Check a sampled trajectory, between its samples too.

        Between two samples the joints are taken to move on the straight
        joint-space segment joining them (each joint monotone between them,
        as on a cycloid sampled by the controller clock); the check then
        guarantees no collision anywhere on the path (see :mod:`._path`).

        Args:
            trajectory: A :class:`~cukekin.Trajectory` (its ``t`` and ``q``
                of shape ``(N, n)``).

        Returns:
            A :class:`CollisionReport` naming the first colliding sample, its
            time and the pair.

        Raises:
            InvalidArgumentError: not a trajectory of this arm's joints.
        """
        t = getattr(trajectory, "t", None)
        q = getattr(trajectory, "q", None)
        if not isinstance(t, np.ndarray) or not isinstance(q, np.ndarray):
            raise InvalidArgumentError("trajectory", "a Trajectory", describe(trajectory))
        if q.ndim != 2 or q.shape[1] != self._arm.n:
            raise InvalidArgumentError(
                "trajectory",
                f"a single trajectory of {self._arm.n} joints",
                f"q of shape {q.shape}",
            )
        values = _path_q(np.asarray(q, dtype=np.float64), "trajectory")
        times = np.asarray(t, dtype=np.float64)
        spans = getattr(trajectory, "allowed_contacts", ())
        if not spans:
            return check_samples(self, values, times)
        return self._check_spans(values, times, spans)

    def _check_spans(
        self, q: FloatArray, t: FloatArray, spans: Sequence[tuple[int, int, tuple[str, ...]]]
    ) -> CollisionReport:
        """Check a trajectory piece by piece: each span without what it may touch.

        A sample that ends one span and starts the next is checked in both; the
        samples outside every span are checked against the whole scene.
        """
        count = q.shape[0]
        pieces: list[tuple[int, int, CollisionChecker]] = []
        covered = np.zeros(count, dtype=bool)
        segment_covered = np.zeros(max(count - 1, 0), dtype=bool)
        known = {o.name for o in self._obstacles}
        for first, last, names in spans:
            first, last = max(0, int(first)), min(count - 1, int(last))
            if first > last:
                continue
            present = [n for n in dict.fromkeys(names) if n in known]
            pieces.append((first, last, self.without(*present) if present else self))
            covered[first : last + 1] = True
            segment_covered[first:last] = True
        if count == 1 and not covered[0]:
            pieces.append((0, 0, self))
        k = 0
        while k < count - 1:  # the runs of segments no span covers, against the whole scene
            if segment_covered[k]:
                k += 1
                continue
            end = k
            while end + 1 < count - 1 and not segment_covered[end + 1]:
                end += 1
            pieces.append((k, end + 1, self))
            k = end + 1
        reports = []
        for first, last, checker in sorted(pieces, key=lambda p: p[0]):
            report = check_samples(checker, q[first : last + 1], t[first : last + 1])
            if report.sample is not None:
                report = dataclasses.replace(report, sample=report.sample + first)
            reports.append(report)
        failed = [r for r in reports if not r.ok]
        evaluations = sum(r.evaluations for r in reports)
        if failed:
            first_failure = min(failed, key=lambda r: r.time if r.time is not None else 0.0)
            return dataclasses.replace(first_failure, evaluations=evaluations)
        best = min(reports, key=lambda r: r.min_clearance)
        return dataclasses.replace(best, evaluations=evaluations)

    def check_path(self, q: ArrayLike) -> CollisionReport:
        """Check the joint-space polyline through the rows of ``q``, between them too.

        Args:
            q: Waypoints [rad], shape ``(K, n)``, K >= 1 (one row: that configuration).

        Returns:
            A :class:`CollisionReport`; its ``time`` is the row index (fractional
            between rows).

        Raises:
            ShapeError: not of shape ``(K, n)``.
        """
        values = _path_q(np.array(self._arm.check_q(q, "q"), dtype=np.float64), "q")
        if values.ndim != 2 or values.shape[0] == 0:
            raise ShapeError("q", f"waypoints of shape (K, {self._arm.n})", f"shape {values.shape}")
        return check_samples(self, values, np.arange(values.shape[0], dtype=np.float64))

    def check_segment(
        self, q_start: ArrayLike, q_goal: ArrayLike, *, duration: float | None = None
    ) -> CollisionReport:
        """Check the straight joint-space segment from ``q_start`` to ``q_goal``.

        Args:
            q_start: Configuration [rad], shape ``(n,)``.
            q_goal: Configuration [rad], shape ``(n,)``.
            duration: The segment's duration [s] >= 0 when it is a timed move
                (the joints moving on the segment); None: untimed.

        Returns:
            A :class:`CollisionReport`: for a collision, ``fraction`` says where
            on the segment (0 at ``q_start``, 1 at ``q_goal``), ``time`` is
            ``fraction * duration`` [s] (None for an untimed segment), and
            ``clearance`` and ``min_clearance`` are the colliding
            configuration's (at most the margin).

        Raises:
            ShapeError: ``q_start`` or ``q_goal`` is not one configuration.
            InvalidArgumentError: a bad ``duration``.
        """
        a = _path_q(self._arm.check_q(q_start, "q_start"), "q_start")
        b = _path_q(self._arm.check_q(q_goal, "q_goal"), "q_goal")
        for name, value in (("q_start", a), ("q_goal", b)):
            if value.shape != (self._arm.n,):
                raise ShapeError(name, f"shape ({self._arm.n},)", f"shape {value.shape}")
        seconds = None if duration is None else as_float(duration, "duration", nonnegative=True)
        report = check_samples(self, np.stack([a, b]), np.array([0.0, 1.0]))
        if report.ok:
            return report
        fraction = 0.0 if report.fraction is None else report.fraction
        if report.sample == 1:  # q_goal itself collides
            fraction = 1.0
        return dataclasses.replace(
            report,
            time=None if seconds is None else fraction * seconds,
            fraction=fraction,
        )

    def motion_weights(self) -> FloatArray:
        """Bounds on how far each shape moves per unit of each joint, shape ``(S, n)``.

        Row ``g``, column ``i``: an upper bound [m per rad, or m per m] on the
        distance any point of shape ``g`` travels when joint value ``i`` moves
        by one unit, whatever the other joints. A straight joint-space step
        ``dq`` moves every point of shape ``g`` by at most ``W[g] @ |dq|``.
        """
        if self._weights is None:
            self._weights = frozen(motion_weights(self._arm, self._shapes, self._reads))
        return self._weights

    def _pair_weights(self) -> FloatArray:
        """Sweep bounds of the self pairs, shape ``(P, n)`` (:func:`._bound.pair_weights`)."""
        if self._pair_bounds is None:
            self._pair_bounds = frozen(
                pair_weights(
                    self._arm,
                    self._shapes,
                    self.motion_weights(),
                    *self._pair_columns,
                    self._reads,
                )
            )
        return self._pair_bounds

    def __repr__(self) -> str:
        return (
            f"CollisionChecker({len(self._shapes)} arm shapes, {len(self._obstacles)} obstacles, "
            f"margin={self._margin!r}, self_collision={self._self})"
        )


def _rebuild_checker(arm: Arm, scene: Scene, options: dict[str, Any]) -> CollisionChecker:
    """Unpickle (and deep-copy) a checker through its constructor."""
    return CollisionChecker(arm, scene, **options)
