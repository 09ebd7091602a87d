"""Random arms with hands of primitives on prismatic fingers, and rows about coal's boundary.

Shared by tests/test_review_col6.py and tests/test_collision_open_pairs.py.
"""

from __future__ import annotations

import numpy as np

import cukekin as ck
from cukekin._core.col import PRUNE_NONE

_AXES = ("0 0 1", "0 1 0", "1 0 0", "0 0 -1", "0 -1 0", "-1 0 0", "0 1 1", "1 2 3", "0 0 2")


def _words(values: np.ndarray) -> str:
    return " ".join(f"{v:.3f}" for v in values)


def _rpy(rng: np.random.Generator) -> str:
    return _words(rng.uniform(-np.pi, np.pi, 3)) if rng.random() < 0.6 else "0 0 0"


def _geometry(rng: np.random.Generator) -> str:
    kind = int(rng.integers(4))
    if kind == 0:
        return f'<box size="{_words(rng.uniform(0.01, 0.15, 3))}"/>'
    if kind == 1:
        r, length = rng.uniform(0.01, 0.05), rng.uniform(0.02, 0.2)
        return f'<cylinder radius="{r:.3f}" length="{length:.3f}"/>'
    if kind == 2:
        return f'<sphere radius="{rng.uniform(0.01, 0.06):.3f}"/>'
    sides = (rng.uniform(0.005, 0.03), rng.uniform(0.005, 0.3), rng.uniform(0.005, 0.03))
    return f'<box size="{_words(np.array(sides))}"/>'  # a long thin finger


def _link(rng: np.random.Generator, name: str, count: int) -> str:
    shapes = "".join(
        f'<collision><origin xyz="{_words(rng.normal(0, 0.05, 3))}" rpy="{_rpy(rng)}"/>'
        f"<geometry>{_geometry(rng)}</geometry></collision>"
        for _ in range(count)
    )
    return f'<link name="{name}">{shapes}</link>'


def hand_urdf(rng: np.random.Generator) -> str:
    """A chain of 3-5 joints (revolute or prismatic, any axis), a hand of 2-5 primitives
    and two prismatic fingers of 1-3 primitives each, the second a mimic of the first."""
    links, joints, parent = ['<link name="base"/>'], [], "base"
    for i in range(int(rng.integers(3, 6))):
        links.append(_link(rng, f"l{i}", int(rng.integers(1, 3))))
        prismatic = i > 0 and rng.random() < 0.2
        low, high = (-0.1, 0.2) if prismatic else (-2.5, 2.5)
        joints.append(
            f'<joint name="j{i}" type="{"prismatic" if prismatic else "revolute"}">'
            f'<parent link="{parent}"/><child link="l{i}"/>'
            f'<origin xyz="{_words(rng.normal(0, 0.15, 3))}" rpy="{_rpy(rng)}"/>'
            f'<axis xyz="{rng.choice(_AXES)}"/>'
            f'<limit lower="{low}" upper="{high}" velocity="1" effort="1"/></joint>'
        )
        parent = f"l{i}"
    links.append(_link(rng, "hand", int(rng.integers(2, 6))))
    joints.append(
        f'<joint name="jh" type="fixed"><parent link="{parent}"/><child link="hand"/>'
        f'<origin xyz="{_words(rng.normal(0, 0.05, 3))}" rpy="{_rpy(rng)}"/></joint>'
    )
    for side, multiplier in (("fl", ""), ("fr", "-1" if rng.random() < 0.5 else "1.3")):
        links.append(_link(rng, side, int(rng.integers(1, 4))))
        offset = rng.uniform(-0.02, 0.02)
        mimic = (
            f'<mimic joint="jfl" multiplier="{multiplier}" offset="{offset:.3f}"/>'
            if multiplier
            else ""
        )
        joints.append(
            f'<joint name="j{side}" type="prismatic"><parent link="hand"/><child link="{side}"/>'
            f'<origin xyz="{_words(rng.normal(0, 0.04, 3))}" rpy="{_rpy(rng)}"/>'
            f'<axis xyz="{rng.choice(_AXES)}"/>'
            f'<limit lower="0" upper="0.04" velocity="1" effort="1"/>{mimic}</joint>'
        )
    return '<robot name="r">' + "".join(links) + "".join(joints) + "</robot>"


def rows_in_limits(arm: ck.Arm, rng: np.random.Generator, count: int) -> np.ndarray:
    """Rows in the limits, a fifth of their entries at a limit (fingers shut or open)."""
    q = rng.uniform(arm.lower, arm.upper, (count, arm.n))
    at = rng.random(q.shape) < 0.2
    column = np.nonzero(at)[1]
    q[at] = np.where(rng.random(len(column)) < 0.5, arm.lower[column], arm.upper[column])
    return q


def boundary_rows(
    checker: ck.CollisionChecker, rng: np.random.Generator, q: np.ndarray, margin: float
) -> np.ndarray:
    """Rows 1e-12 to 1e-6 either side of coal's boundary on 10 lines between q's rows."""
    exact = checker._free(np.ascontiguousarray(q), margin, PRUNE_NONE)
    free, hit = q[exact], q[~exact]
    assert len(free) and len(hit)
    rows = []
    for _ in range(10):
        lo, hi = free[rng.integers(len(free))], hit[rng.integers(len(hit))]
        for _ in range(45):
            mid = 0.5 * (lo + hi)
            if checker._free(mid[None], margin, PRUNE_NONE)[0]:
                lo = mid
            else:
                hi = mid
        step = (hi - lo) / max(float(np.linalg.norm(hi - lo)), 1e-300)
        rows += [lo + t * step for t in (-1e-6, -1e-9, -1e-12, 0.0, 1e-12, 1e-9, 1e-6)]
    arm = checker.arm
    near = np.clip(np.array(rows), arm.lower, arm.upper)
    mixed = np.concatenate([near, q[: len(near)]])  # blocks of near and far rows
    return np.ascontiguousarray(mixed[rng.permutation(len(mixed))])


def hand_checker(rng: np.random.Generator) -> ck.CollisionChecker:
    """A :func:`hand_urdf` arm among two boxes and two capsules where its hand reaches."""
    arm = ck.Arm.from_urdf(hand_urdf(rng), tool_frame="hand")
    reach = arm.fk(rows_in_limits(arm, rng, 40))[:, :3, 3]
    scene = ck.Scene()
    for k in range(4):
        c = reach[rng.integers(len(reach))] + rng.normal(0.0, 0.05, 3)
        if k % 2:
            scene.add_box(c, rng.uniform(0.02, 0.1, 3), name=f"b{k}")
        else:
            scene.add_capsule(c, c + rng.normal(0.0, 0.1, 3), 0.02, name=f"c{k}")
    return ck.CollisionChecker(arm, scene)
