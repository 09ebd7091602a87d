"""Check a row plan's trajectories against the plant, stop by stop, at every clock sample.

Each stop's cycle (:meth:`RowPlan.trajectory`) is checked at every sample of the
controller clock with the stop's segment checker (:mod:`._mounted`): the
samples of a fruit's approach, cut and retreat leave that fruit out (the
cycle's ``touches``), the others check everything. It is a check of samples:
10 ms apart, a joint moves at most ``vmax * 10 ms`` between two of them.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from typing import Any, NamedTuple

import numpy as np

from .._errors import InvalidArgumentError
from .._validate import describe
from ..collision import EndEffector, Scene
from ._mounted import segment_checkers

__all__ = ["StopCollision", "check_plan"]

_TOUCHING_LEGS = ("approach", "joint move", "retreat")


class StopCollision(NamedTuple):
    """Where a stop's cycle first collides.

    Attributes:
        stop: The stop's index in the plan.
        time: The colliding sample's time in the stop's cycle [s].
        pair: The arm's shape and the obstacle that meet there.
    """

    stop: int
    time: float
    pair: tuple[str, str]


def check_plan(
    plan: Any,
    scene: Scene,
    *,
    margin: float = 0.0,
    end_effector: EndEffector | None = None,
    package_dirs: Iterable[str | os.PathLike[str]] | None = None,
) -> tuple[StopCollision, ...]:
    """The first collision of each stop's cycle that has one (none: the plan is free).

    Args:
        plan: A :class:`~cukekin.RowPlan` with its arm.
        scene: The plant, greenhouse frame (the one the table was made with).
        margin: Clearance [m] the samples keep.
        end_effector: The gripper; None for the arm's default.
        package_dirs: Folders of the URDF's collision meshes.

    Returns:
        One :class:`StopCollision` per colliding stop, in stop order.
    """
    if not isinstance(scene, Scene):
        raise InvalidArgumentError("scene", "a Scene", describe(scene))
    if plan.arm is None:
        raise InvalidArgumentError("arm", "the plan's arm (RowPlan.load(path, arm))", "None")
    rail = plan.rail
    segments = rail.segment(np.array([stop.s for stop in plan.stops])) if plan.stops else []
    checkers = segment_checkers(
        plan.arm,
        rail,
        scene,
        margin=margin,
        end_effector=end_effector,
        package_dirs=package_dirs,
        segments=sorted({int(k) for k in segments}),
    )
    index = {name: k for k, name in enumerate(scene.names)}
    found = []
    for k, stop in enumerate(plan.stops):
        cycle = plan.trajectory(k)
        touch = np.full(cycle.n_samples, -1, dtype=np.int64)
        for leg in cycle.legs:
            name = leg.waypoint
            if leg.leg not in _TOUCHING_LEGS or not name.startswith(("grasp", "cut")):
                continue
            fruit = int(name.removeprefix("grasp").removeprefix("cut"))
            obstacle = index.get(plan.names[fruit], -1) if plan.names[fruit] else -1
            first = round(leg.start / cycle.period)
            last = round(leg.end / cycle.period)
            touch[first : last + 1] = obstacle
        seg = checkers[int(segments[k])]
        q = seg.q(np.full(cycle.n_samples, stop.s), np.asarray(cycle.q))
        free = seg.checker.free_touching(q, touch)
        if free.all():
            continue
        j = int(np.flatnonzero(~free)[0])
        checker = seg.checker
        if touch[j] >= 0:
            checker = checker.without(scene.names[int(touch[j])])
        _, pair = checker.nearest(q[j])
        found.append(StopCollision(k, float(cycle.t[j]), pair))
    return tuple(found)
