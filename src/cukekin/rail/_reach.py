"""Reachability of a row: N fruit by M stops, batched over every pair at once.

Every fruit is put in the base frame of every stop (one array operation), the
pairs beyond a sphere that bounds the arm's reach are dropped, and the rest go
through :func:`~cukekin.rail._grasp.grasp_rows` as one batch: one compiled IK
call for the grasps, one for the approach lines, and the collision checks of
one checker per straight segment of the rail (the arm behind a prismatic
joint, :mod:`._mounted`), each fruit's own obstacle left out.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._typing import ArrayLike, BoolArray, FloatArray, IntArray
from .._validate import as_float, as_float_array, describe, frozen
from ..collision import EndEffector, Scene
from ..cucumber import CucumberArm
from ..model import Arm
from ._grasp import APPROACH, Reach, grasp_rows, unit_directions
from ._mounted import segment_checkers
from ._rail import Rail
from ._table import RowReach
from ._timing import MoveLaw, move_time

__all__ = ["DWELL", "PARK", "park", "rate_limits", "reach_radius", "row_reach"]

DWELL = 0.5
"""[s] Time at the fruit to cut its peduncle (the demo cycle's)."""
MAX_PAIRS = 4_000_000  # fruit x stops beyond this are refused (memory: ~50 bytes a pair)


def reach_radius(arm: Arm) -> float:
    """A radius [m] about the base's origin that holds every tool position of ``arm``.

    The sum of the joint placements' offsets and the tool frame's: a bound, not the reach.
    """
    model = arm.model
    total = sum(
        float(np.linalg.norm(model.jointPlacements[j].translation)) for j in range(1, model.njoints)
    )
    frame = model.frames[arm.tool_frame_id]
    total += float(np.linalg.norm(frame.placement.translation))
    for j in range(1, model.njoints):  # a prismatic joint adds its stroke
        if model.joints[j].shortname().startswith(("JointModelP", "JointModelTranslation")):
            k = model.joints[j].idx_q
            stroke = np.abs([model.lowerPositionLimit[k], model.upperPositionLimit[k]]).max()
            total += float(stroke)  # inf for an unbounded one: nothing is pruned
    return total


PARK = (-1.5, 1.5, -1.5, 1.5)
"""[rad] The cucumber arm's rest between fruit: turned along the rail, the forearm level and the
wrist up, out of the row (the demo's ``ROW_HOME``)."""


def park(arm: Arm) -> FloatArray:
    """The default rest configuration, clipped to the joint limits.

    :data:`PARK` for an arm that holds a wrist pitch (the cucumber arm), else
    the middle of the joint limits (0 where unbounded).
    """
    lo, hi = arm.lower, arm.upper
    middle = np.where(np.isfinite(lo) & np.isfinite(hi), 0.5 * (lo + hi), 0.0)
    wanted = np.array(PARK) if isinstance(arm, CucumberArm) else middle
    out: FloatArray = np.clip(wanted, lo, hi)
    return out


def rate_limits(
    arm: Arm, vmax: ArrayLike | None, amax: ArrayLike | None
) -> tuple[FloatArray, FloatArray]:
    """Finite joint velocity and acceleration limits, ``(n,)`` each (the arm's when None)."""
    out = []
    for value, name, default in (
        (vmax, "vmax", arm.velocity_limit),
        (amax, "amax", arm.acceleration_limit),
    ):
        limit = np.broadcast_to(
            as_float_array(default if value is None else value, name, finite=False), (arm.n,)
        ).astype(np.float64)
        if not (np.isfinite(limit) & (limit > 0)).all():
            raise InvalidArgumentError(
                name,
                f"{arm.n} finite limits > 0 (the arm's are not: give {name})",
                str(limit.tolist()),
            )
        out.append(limit)
    return out[0], out[1]


def _names(names: Sequence[str] | None, count: int, scene: Scene | None) -> tuple[str, ...]:
    if names is None:
        return ("",) * count
    if isinstance(names, str) or len(names) != count:
        raise InvalidArgumentError(
            "names", f"{count} obstacle names (one per fruit, '' for none)", describe(names)
        )
    out = tuple("" if n is None else n for n in names)
    if not all(isinstance(n, str) for n in out):
        raise InvalidArgumentError("names", "strings", describe(names))
    known = set(scene.names) if scene is not None else set()
    for name in out:
        if name and name not in known:
            raise InvalidArgumentError(
                "names", "names of the scene's obstacles (or '')", repr(name)
            )
    return out


def _beyond(rail: Rail, fruit: FloatArray) -> BoolArray:
    """Whether each fruit's nearest point of the rail's line is beyond ``[s_min, s_max]``."""
    s = rail.project(fruit)
    out: BoolArray = (s < rail.s_min - 1e-9) | (s > rail.s_max + 1e-9)
    return out


def row_reach(
    arm: Arm,
    rail: Rail,
    fruit: ArrayLike,
    *,
    stops: ArrayLike | None = None,
    spacing: float = 0.25,
    scene: Scene | None = None,
    names: Sequence[str] | None = None,
    directions: ArrayLike | None = None,
    approach: float = APPROACH,
    step: float = 0.01,
    tolerance: float = float(np.radians(25.0)),
    margin: float = 0.0,
    end_effector: EndEffector | None = None,
    package_dirs: Iterable[str | os.PathLike[str]] | None = None,
    home: ArrayLike | None = None,
    law: MoveLaw = "time-optimal",
    vmax: ArrayLike | None = None,
    amax: ArrayLike | None = None,
    dwell: float = DWELL,
) -> RowReach:
    """Which stops can harvest which fruit of a row, and the cycle time of each pair.

    Args:
        arm: The arm on the carriage.
        rail: The rail.
        fruit: Fruit positions [m] (where the gripper grasps), greenhouse
            frame, shape ``(N, 3)``, N >= 1.
        stops: Candidate stops along the rail [m], shape ``(M,)`` within its
            limits (sorted here); None: every ``spacing`` from ``s_min`` to ``s_max``.
        spacing: The candidate stops' spacing [m] when ``stops`` is None.
        scene: The plant's obstacles, greenhouse frame; None: no collision check.
        names: Per fruit, its obstacle in ``scene`` (the gripper may touch it), or "".
            Give them with a scene that holds the fruit: the default gripper's
            cutter meets the fruit it grasps, so without its name every
            approach is blocked by its own fruit.
        directions: Approach directions (toward the fruit), greenhouse frame,
            shape ``(N, 3)``; None: the arm's own axis at the IK's solution.
        approach: The approach (and retreat) line's length [m].
        step: Largest spacing [m] of the line's collision samples.
        tolerance: Largest angle [rad] between the approach axis and a direction.
        margin: Clearance [m] the collision checks keep.
        end_effector: The gripper; None for the arm's default.
        package_dirs: Folders of the URDF's collision meshes.
        home: The arm's rest configuration between fruit [rad], ``(n,)``; its
            straight joint moves to each line's far end and back are checked
            too (with a scene). None: :func:`park`'s.
        law: Time law of the moves: ``"time-optimal"`` or ``"cycloid"``.
        vmax: Joint velocity limits [rad/s]; None: the arm's.
        amax: Joint acceleration limits [rad/s^2]; None: the arm's.
        dwell: Time at the fruit for the cut [s] >= 0.

    Returns:
        A :class:`RowReach`.

    Raises:
        InvalidArgumentError: an empty row, a stop outside the rail, a bad
            value (the message names the argument).
        ShapeError: arrays of the wrong shape.

    Example:
        >>> import cukekin
        >>> rail = cukekin.Rail.line((0.0, -1.0, 0.0), (0.0, 1.0, 0.0))
        >>> table = cukekin.row_reach(cukekin.CucumberArm(), rail, [[0.7, 0.2, 0.67]], spacing=0.5)
        >>> table.reachable.astype(int).tolist()
        [[0, 0, 1, 1, 0]]
    """
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "an Arm", describe(arm))
    if not isinstance(rail, Rail):
        raise InvalidArgumentError("rail", "a Rail", describe(rail))
    if scene is not None and not isinstance(scene, Scene):
        raise InvalidArgumentError("scene", "a Scene or None", describe(scene))
    p = as_float_array(fruit, "fruit", last=3)
    if p.ndim != 2:
        raise ShapeError("fruit", "fruit positions [m] of shape (N, 3)", f"shape {p.shape}")
    if p.shape[0] == 0:
        raise InvalidArgumentError("fruit", "at least one fruit (the row is empty)", "none")
    if not (np.abs(p) <= 1e5).all():
        raise InvalidArgumentError("fruit", "coordinates within +-1e5 m", "larger ones (mm?)")
    s = (
        rail.stops(spacing)
        if stops is None
        else np.unique(np.asarray(rail._s(stops, "stops"), dtype=np.float64).reshape(-1))
    )
    if s.size == 0:
        raise InvalidArgumentError("stops", "at least one stop", "none")
    n_fruit, n_stops = p.shape[0], s.size
    if n_fruit * n_stops > MAX_PAIRS:
        raise InvalidArgumentError(
            "stops", f"fruit x stops <= {MAX_PAIRS}", f"{n_fruit} x {n_stops}"
        )
    d = unit_directions(directions, n_fruit)
    fruit_names = _names(names, n_fruit, scene)
    length = as_float(approach, "approach", positive=True, maximum=10.0, unit="m")
    spacing_line = as_float(step, "step", positive=True, maximum=10.0, unit="m")
    if length / spacing_line > 1000:
        raise InvalidArgumentError(
            "step", f"at least approach / 1000 = {length / 1e3:g} m", repr(step)
        )
    angle = as_float(tolerance, "tolerance", nonnegative=True, maximum=np.pi, unit="rad")
    rest = as_float(dwell, "dwell", nonnegative=True, maximum=3600.0, unit="s")
    if law not in ("time-optimal", "cycloid"):
        raise InvalidArgumentError("law", "one of ['time-optimal', 'cycloid']", repr(law))
    v_lim, a_lim = rate_limits(arm, vmax, amax)
    if home is None:
        q_home = park(arm)
    else:
        q_home = arm.require_within_limits(arm.check_q(home, "home"), "home")

    local = rail.to_base(s, p).reshape(n_fruit, n_stops, 3)  # (N, M, 3)
    near = np.linalg.norm(local, axis=2) <= reach_radius(arm) + 1e-9
    fi, sj = np.nonzero(near)
    status = np.full((n_fruit, n_stops), Reach.OUT_OF_REACH, dtype=np.int8)
    targets = np.ascontiguousarray(local[fi, sj])
    dirs = None
    if d is not None:
        dirs = rail.directions_to_base(s, d)[fi, sj]
    collide = None
    if scene is not None:
        segment = rail.segment(s[sj]) if sj.size else np.zeros(0, np.int64)
        checkers = segment_checkers(
            arm,
            rail,
            scene,
            margin=margin,
            end_effector=end_effector,
            package_dirs=package_dirs,
            segments=np.unique(segment).tolist(),
        )
        index = {name: k for k, name in enumerate(scene.names)}
        touch = np.array(
            [index.get(name, -1) if name else -1 for name in fruit_names], dtype=np.int64
        )

        def collide(q: FloatArray, rows: IntArray, touching: bool) -> BoolArray:
            free = np.zeros(rows.size, dtype=bool)
            for k, seg in checkers.items():
                mine = np.flatnonzero(segment[rows] == k)
                if mine.size:
                    q_aug = seg.q(s[sj[rows[mine]]], q[mine])
                    skip = touch[fi[rows[mine]]] if touching else np.full(mine.size, -1)
                    free[mine] = seg.checker.free_touching(q_aug, skip)
            return free

    check = grasp_rows(
        arm,
        targets,
        dirs,
        collide,
        approach=length,
        step=spacing_line,
        tolerance=angle,
        home=q_home,
    )
    status[fi, sj] = check.status
    ok = check.ok
    pairs = np.stack([fi[ok], sj[ok]], axis=1).astype(np.int64)
    line = move_time(check.line_travel[ok], v_lim, a_lim, law)
    q_pre = check.q_pre[ok]
    to_line = move_time(q_pre - q_home, v_lim, a_lim, law)
    cycle = np.full((n_fruit, n_stops), np.inf)
    cycle[pairs[:, 0], pairs[:, 1]] = 2.0 * to_line + 2.0 * line + rest
    return RowReach(
        fruit=frozen(np.array(p)),
        stops=frozen(np.array(s)),
        status=frozen(status),
        cycle_time=frozen(cycle),
        pairs=frozen(pairs),
        q_grasp=frozen(np.array(check.q_grasp[ok])),
        q_pre=frozen(np.array(q_pre)),
        service_time=frozen(2.0 * line + rest),
        transit_time=frozen(to_line),
        pitch=frozen(np.array(check.pitch[ok])),
        names=fruit_names,
        beyond_rail=frozen(_beyond(rail, p)),
        home=frozen(np.array(q_home, dtype=np.float64)),
        approach=length,
        dwell=rest,
        law=law,
        vmax=frozen(np.array(v_lim)),
        amax=frozen(np.array(a_lim)),
    )
