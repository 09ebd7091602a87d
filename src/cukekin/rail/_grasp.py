"""Which of these fruit can the arm grasp, collision-free: the batch check of one base.

A fruit is graspable when the IK puts the tool on it within the joint limits,
the tool's approach axis there agrees with the fruit's approach direction (when
one is given), every point of the straight approach line (``approach`` long,
back along that axis; the retreat runs back along the same line) is solved
too, on the same IK branch, and the arm is free of the scene at every sample of
the line, the fruit itself excepted (the cycle's ``touches``). The checks run
in order, each batch only on what passed the one before: the IK in one
compiled call, the line's IK in one, the collision checks in two (the line's
ends first, then the samples between them).
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, BoolArray, FloatArray, Int8Array, IntArray
from .._validate import as_float, as_float_array, describe, frozen
from ..collision import CollisionChecker
from ..cucumber import CucumberArm, approach_column
from ..model import Arm
from ._fields import floats, integers

__all__ = ["APPROACH", "GraspCheck", "Reach", "graspable"]

APPROACH = 0.10
"""[m] The default approach (and retreat) line: 100 mm along the approach axis (the demo's)."""
_STEP = 0.01  # [m] default sample spacing along the line
_TOLERANCE = np.radians(25.0)  # default angle between the approach axis and a given direction


class Reach(enum.IntEnum):
    """Why a fruit can or cannot be harvested from a stop (higher: it got further)."""

    OK = 0
    """Graspable: IK, direction, line and collisions all pass."""
    OUT_OF_REACH = 1
    """The fruit is beyond the arm's reach (or on its base axis)."""
    OUT_OF_LIMITS = 2
    """Reached only outside the joint limits."""
    APPROACH_ANGLE = 3
    """The approach axis at the fruit misses the fruit's approach direction."""
    LINE_OUT_OF_REACH = 4
    """The approach line leaves the reachable, in-limits workspace."""
    APPROACH_BLOCKED = 5
    """The approach or retreat line hits the plant (or the arm itself)."""
    TRANSIT_BLOCKED = 6
    """The joint move between home and the line's far end hits the plant."""


Collide = Callable[[FloatArray, IntArray, bool], BoolArray]
"""``free(q (B, n), rows (B,), touching)``: whether each configuration of target ``rows[b]``
is free (with ``touching``, that target's fruit left out)."""
TRANSIT_STEP = 0.01  # [rad] largest joint step between the samples of the move from home


def transit_samples(a: FloatArray, b: FloatArray, step: float) -> tuple[FloatArray, IntArray]:
    """Samples of the straight joint segments ``a[k] -> b[k]`` (ends excluded), each row's owner.

    Args:
        a: Start configurations, ``(K, n)``.
        b: End configurations, ``(K, n)``.
        step: Largest joint step between samples [rad].

    Returns:
        ``(q (S, n), owner (S,))``.
    """
    span = np.abs(b - a).max(axis=1) if a.size else np.zeros(0)
    count = np.maximum(np.ceil(span / step).astype(np.int64) - 1, 0)  # inner samples
    owner = np.repeat(np.arange(a.shape[0]), count)
    first = np.cumsum(count) - count
    k = np.arange(owner.size) - first[owner] + 1
    fraction = k / (count[owner] + 1)
    q = a[owner] + fraction[:, None] * (b[owner] - a[owner])
    return np.ascontiguousarray(q), owner


@dataclass(frozen=True, eq=False)
class GraspCheck:
    """Per target: the verdict, the grasp and pre-grasp configurations, the line's joint travel.

    Attributes:
        status: :class:`Reach` codes, shape ``(K,)``.
        q_grasp: Joint values at the fruit [rad], shape ``(K, n)`` (0 where not OK).
        q_pre: Joint values at the line's far end [rad], shape ``(K, n)`` (0 where not OK).
        line_travel: Summed absolute joint steps along the line [rad], shape ``(K, n)``.
        pitch: The wrist pitch held [rad], shape ``(K,)``.
    """

    status: Int8Array
    q_grasp: FloatArray
    q_pre: FloatArray
    line_travel: FloatArray
    pitch: FloatArray

    def __post_init__(self) -> None:
        status = integers(self, "status", (None,), np.int8)
        if status.size and not ((status >= 0) & (status < len(Reach))).all():
            raise InvalidArgumentError("status", "Reach codes", "others")
        k = status.size
        q = floats(self, "q_grasp", (k, None))
        floats(self, "q_pre", (k, q.shape[1]))
        floats(self, "line_travel", (k, q.shape[1]))
        floats(self, "pitch", (k,))

    @property
    def ok(self) -> BoolArray:
        """Whether each target is graspable, shape ``(K,)``."""
        out: BoolArray = self.status == Reach.OK
        return out

    def __repr__(self) -> str:
        counts = np.bincount(self.status, minlength=len(Reach))
        parts = ", ".join(f"{r.name}: {counts[r]}" for r in Reach if counts[r])
        return f"GraspCheck({self.status.size} targets; {parts or 'none'})"


def _pitches(arm: Arm, directions: FloatArray | None, count: int) -> FloatArray:
    if directions is None or not isinstance(arm, CucumberArm):
        return np.zeros(count)
    # The cucumber arm's approach axis is tilted up by the pitch (its x axis).
    out: FloatArray = np.arcsin(np.clip(directions[:, 2], -1.0, 1.0))
    return out


def _ik(
    arm: Arm, targets: FloatArray, pitch: FloatArray, near: FloatArray | None
) -> tuple[BoolArray, FloatArray, Int8Array]:
    if targets.shape[0] == 0:
        return np.zeros(0, bool), np.zeros((0, arm.n)), np.zeros(0, np.int8)
    if isinstance(arm, CucumberArm):
        solution = arm.ik(targets, pitch=pitch, q_near=near)
    else:
        solution = arm.ik(targets, q_near=near)
    ok = np.array(solution.ok, dtype=bool).reshape(-1)
    q = np.asarray(solution.q, dtype=np.float64).reshape(-1, arm.n)
    status = np.asarray(solution.status).reshape(-1)
    # A NaN row is never a solution: only the ok rows are read.
    ok &= np.isfinite(q).all(axis=1)
    return ok, np.where(ok[:, None], q, 0.0), status


def grasp_rows(
    arm: Arm,
    targets: FloatArray,
    directions: FloatArray | None,
    collide: Collide | None,
    *,
    approach: float = APPROACH,
    step: float = _STEP,
    tolerance: float = float(_TOLERANCE),
    home: FloatArray | None = None,
) -> GraspCheck:
    """The checks of :func:`graspable` on validated rows (targets in their own base frames).

    Args:
        arm: The arm.
        targets: Fruit positions [m], each in the frame of its base, ``(K, 3)``.
        directions: Unit approach directions in the same frames, ``(K, 3)``, or None.
        collide: The collision check of configurations (see :data:`Collide`), or None.
        approach: Line length [m] > 0.
        step: Largest spacing of the line's samples [m] > 0.
        tolerance: Largest angle [rad] between the approach axis and a direction.
        home: With ``collide``, the rest configuration ``(n,)`` whose straight joint
            move to each line's far end must be free too; None: not checked.

    Returns:
        A :class:`GraspCheck`.
    """
    from ..ik import IKStatus

    count, n = targets.shape[0], arm.n
    status = np.full(count, Reach.OUT_OF_REACH, dtype=np.int8)
    q_grasp, q_pre = np.zeros((count, n)), np.zeros((count, n))
    travel = np.zeros((count, n))
    pitch = _pitches(arm, directions, count)
    ok, q, ik_status = _ik(arm, targets, pitch, None)
    limits = ik_status == int(IKStatus.JOINT_LIMIT)
    status[~ok & limits] = Reach.OUT_OF_LIMITS
    rows = np.flatnonzero(ok)
    if rows.size == 0:
        return _result(status, q_grasp, q_pre, travel, pitch)
    q_rows = q[rows]
    axis = np.asarray(arm.fk(q_rows))[..., :3, approach_column(arm)].reshape(-1, 3)
    if directions is not None:
        cosine = np.einsum("ki,ki->k", axis, directions[rows])
        aligned = cosine >= np.cos(tolerance)
        status[rows[~aligned]] = Reach.APPROACH_ANGLE
        rows, q_rows, axis = rows[aligned], q_rows[aligned], axis[aligned]
    samples = max(2, int(np.ceil(approach / step - 1e-9)) + 1)
    fraction = np.linspace(0.0, 1.0, samples)  # 0: the line's far end, 1: the fruit
    points = targets[rows, None, :] - approach * (1.0 - fraction)[None, :, None] * axis[:, None, :]
    line_ok, line_q, _ = _ik(
        arm,
        points[:, :-1].reshape(-1, 3),
        np.repeat(pitch[rows], samples - 1),
        np.repeat(q_rows, samples - 1, axis=0),
    )
    line_ok = np.asarray(line_ok.reshape(rows.size, samples - 1).all(axis=1))
    line_q = np.concatenate([line_q.reshape(rows.size, samples - 1, n), q_rows[:, None]], axis=1)
    if rows.size:  # the same branch all along: no joint jumps between neighbouring samples
        jump = np.abs(np.diff(line_q, axis=1)).max(axis=(1, 2))
        line_ok &= jump < 0.5
    status[rows[~line_ok]] = Reach.LINE_OUT_OF_REACH
    rows, line_q = rows[line_ok], line_q[line_ok]
    if collide is not None and rows.size:
        both = collide(
            np.ascontiguousarray(line_q[:, [-1, 0]].reshape(-1, n)), np.repeat(rows, 2), True
        )
        ends = np.asarray(both.reshape(-1, 2).all(axis=1))
        middle = line_q[:, 1:-1]
        if middle.shape[1] and ends.any():
            free = collide(
                np.ascontiguousarray(middle[ends].reshape(-1, n)),
                np.repeat(rows[ends], middle.shape[1]),
                True,
            )
            ends[np.flatnonzero(ends)] = free.reshape(-1, middle.shape[1]).all(axis=1)
        status[rows[~ends]] = Reach.APPROACH_BLOCKED
        rows, line_q = rows[ends], line_q[ends]
        if home is not None and rows.size:
            starts = np.broadcast_to(home, line_q[:, 0].shape)
            q_transit, owner = transit_samples(starts, line_q[:, 0], TRANSIT_STEP)
            clear = np.ones(rows.size, dtype=bool)
            if owner.size:
                hit = ~collide(q_transit, rows[owner], False)
                clear[np.unique(owner[hit])] = False
            home_free = collide(np.ascontiguousarray(starts[:1]), rows[:1], False)
            clear &= bool(home_free[0])
            status[rows[~clear]] = Reach.TRANSIT_BLOCKED
            rows, line_q = rows[clear], line_q[clear]
    status[rows] = Reach.OK
    q_grasp[rows], q_pre[rows] = line_q[:, -1], line_q[:, 0]
    travel[rows] = np.abs(np.diff(line_q, axis=1)).sum(axis=1)
    return _result(status, q_grasp, q_pre, travel, pitch)


def _result(
    status: Int8Array, qg: FloatArray, qp: FloatArray, travel: FloatArray, pitch: FloatArray
) -> GraspCheck:
    return GraspCheck(frozen(status), frozen(qg), frozen(qp), frozen(travel), frozen(pitch))


def _touch_indices(
    checker: CollisionChecker, touches: Sequence[str | None] | None, count: int
) -> IntArray:
    if touches is None:
        return np.full(count, -1, dtype=np.int64)
    if isinstance(touches, str) or len(touches) != count:
        raise InvalidArgumentError(
            "touches", f"{count} obstacle names (or None each)", describe(touches)
        )
    names = {name: k for k, name in enumerate(checker.scene.names)}
    out = np.full(count, -1, dtype=np.int64)
    for k, name in enumerate(touches):
        if name is None or name == "":
            continue
        if not isinstance(name, str) or name not in names:
            raise InvalidArgumentError("touches", "names of the checker's obstacles", repr(name))
        out[k] = names[name]
    return out


def unit_directions(
    directions: ArrayLike | None, count: int, name: str = "directions"
) -> FloatArray | None:
    """Validated unit approach directions ``(count, 3)``, or None."""
    if directions is None:
        return None
    d = as_float_array(directions, name, last=3)
    if d.shape != (count, 3):
        raise ShapeError(name, f"one direction per fruit, shape ({count}, 3)", f"shape {d.shape}")
    largest = np.abs(d).max(axis=1) if d.size else np.zeros(0)
    if not (largest > 0.0).all():
        raise InvalidArgumentError(name, "non-zero vectors", "a zero one")
    scaled = d / largest[:, None]  # no overflow in the norm of a huge vector
    out: FloatArray = scaled / np.linalg.norm(scaled, axis=1)[:, None]
    return out


def graspable(
    arm: Arm,
    targets: ArrayLike,
    *,
    checker: CollisionChecker | None = None,
    directions: ArrayLike | None = None,
    touches: Sequence[str | None] | None = None,
    approach: float = APPROACH,
    step: float = _STEP,
    tolerance: float = float(_TOLERANCE),
    home: ArrayLike | None = None,
) -> GraspCheck:
    """Which of these fruit can the arm grasp collision-free, in one batch.

    Args:
        arm: The arm (:class:`~cukekin.CucumberArm`: closed-form IK at the
            pitch of each direction, 0 without one; any other: its numerical IK).
        targets: Fruit positions [m] in the base frame, shape ``(K, 3)``.
        checker: The scene's :class:`~cukekin.CollisionChecker` of ``arm``;
            None: no collision check.
        directions: Approach directions (toward the fruit) in the base frame,
            shape ``(K, 3)`` (normalised here); None: whatever axis the IK gives.
        touches: Per target, the obstacle name the gripper may touch (its
            fruit), or None; None: none anywhere.
        approach: Length [m] of the straight approach and retreat line.
        step: Largest spacing [m] of the line's collision samples (the check is
            of samples: keep ``step`` below the margin that matters).
        tolerance: Largest angle [rad] between the approach axis and a direction.
        home: With a checker, the rest configuration [rad] ``(n,)``: the
            straight joint move from it to each line (and back) must be free
            too (sampled every 0.01 rad); None: not checked.

    Returns:
        A :class:`GraspCheck` (``status`` a :class:`Reach` per target).

    Raises:
        ShapeError: ``targets`` is not ``(K, 3)``, or ``directions`` not of its shape.
        InvalidArgumentError: a bad value (non-finite, an unknown obstacle name,
            a checker of another arm).

    Example:
        >>> import cukekin
        >>> check = cukekin.graspable(cukekin.CucumberArm(), [[0.7, 0.2, 0.67], [2.0, 0.0, 0.5]])
        >>> [cukekin.Reach(s).name for s in check.status]
        ['OK', 'OUT_OF_REACH']
    """
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "an Arm", describe(arm))
    p = as_float_array(targets, "targets", last=3)
    if p.ndim != 2:
        raise ShapeError("targets", "fruit positions [m] of shape (K, 3)", f"shape {p.shape}")
    d = unit_directions(directions, p.shape[0])
    length = as_float(approach, "approach", positive=True, maximum=10.0, unit="m")
    spacing = as_float(step, "step", positive=True, maximum=10.0, unit="m")
    angle = as_float(tolerance, "tolerance", nonnegative=True, maximum=np.pi, unit="rad")
    if length / spacing > 10_000:
        raise InvalidArgumentError(
            "step", f"at least approach / 10000 = {length / 1e4:g} m", repr(spacing)
        )
    collide: Collide | None = None
    if checker is not None:
        if not isinstance(checker, CollisionChecker) or (
            checker.arm is not arm and checker.arm.urdf != arm.urdf
        ):
            raise InvalidArgumentError(
                "checker", "a CollisionChecker of this arm", describe(checker)
            )
        index = _touch_indices(checker, touches, p.shape[0])

        def collide(q: FloatArray, rows: IntArray, touching: bool) -> BoolArray:
            return checker.free_touching(q, index[rows] if touching else np.full(rows.size, -1))

    elif touches is not None:
        raise InvalidArgumentError("touches", "None without a checker", describe(touches))
    q_home = None if home is None else arm.require_within_limits(arm.check_q(home, "home"), "home")
    if q_home is not None and q_home.shape != (arm.n,):
        raise ShapeError("home", f"one configuration ({arm.n},)", f"shape {q_home.shape}")
    return grasp_rows(
        arm, p, d, collide, approach=length, step=spacing, tolerance=angle, home=q_home
    )
