"""Review of the yes/no collision requests (queries.cpp, shapes.hpp's ``collides``).

coal's yes/no request (no contact, so no EPA after GJK) calls shapes free where GJK ends
with its estimate of the distance inside its tolerance, and such shapes may overlap: boxes
0.2 mm into each other were called free so. The checker takes a yes/no "free" only when
coal's bound on the distance clears the margin by ten GJK tolerances, and asks coal's
signed distance (GJK, then EPA) otherwise. These rows, each a box slid a little into a
turned box, collide on every path wherever they overlap by more than GJK's tolerance.
"""

from __future__ import annotations

import coal  # type: ignore[import-untyped]
import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from cukekin._core.col import PRUNE_FUSED, PRUNE_NONE, PRUNE_SPHERES, PRUNE_UNFUSED
from tests.collision_oracle import geometry_model

_SLIDER = """
<robot name="slider">
  <link name="base"/>
  <link name="block"><collision><origin rpy="{r} {p} {y}"/>
    <geometry><box size="{sx} {sy} {sz}"/></geometry></collision></link>
  <link name="tool"/>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="block"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.4" velocity="1" effort="1"/></joint>
  <joint name="tip" type="fixed"><parent link="block"/><child link="tool"/></joint>
</robot>
"""


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    out: np.ndarray = q if np.linalg.det(q) > 0 else -q
    return out


def _answers(
    checker: ck.CollisionChecker, q: np.ndarray, flag: object
) -> tuple[np.ndarray, np.ndarray]:
    """coal's collision of the block and the obstacle per row, under ``flag``; distances."""
    model = checker.arm.model
    data = model.createData()
    geometry = geometry_model(checker)
    gdata = pin.GeometryData(geometry)
    (pair,) = list(geometry.collisionPairs)
    a, b = (geometry.geometryObjects[k] for k in (pair.first, pair.second))
    hits, distances = [], []
    for row in q:
        pin.updateGeometryPlacements(model, data, geometry, gdata, row)
        ta, tb = gdata.oMg[pair.first], gdata.oMg[pair.second]
        request, result = coal.CollisionRequest(flag, 1), coal.CollisionResult()
        coal.collide(a.geometry, ta, b.geometry, tb, request, result)
        hits.append(result.isCollision())
        dreq, dres = coal.DistanceRequest(), coal.DistanceResult()
        coal.distance(a.geometry, ta, b.geometry, tb, dreq, dres)
        distances.append(dres.min_distance)
    return np.array(hits), np.array(distances)


@pytest.mark.parametrize("seed", [0, 1])
def test_boxes_slid_just_into_each_other_collide(seed: int) -> None:
    rng = np.random.default_rng(seed)
    sizes = rng.uniform(0.02, 0.08, 3)
    angles = rng.uniform(-np.pi, np.pi, 3)
    urdf = _SLIDER.format(
        r=angles[0], p=angles[1], y=angles[2], sx=sizes[0], sy=sizes[1], sz=sizes[2]
    )
    arm = ck.Arm.from_urdf(urdf, "tool")
    for k in range(30):
        scene = ck.Scene()
        centre = np.array([0.3, *rng.uniform(-0.02, 0.02, 2)])
        scene.add_box(centre, rng.uniform(0.02, 0.08, 3), _rotation(rng), name="wall")
        checker = ck.CollisionChecker(
            arm, scene, self_collision=False, end_effector=ck.EndEffector()
        )
        # The slide at contact (bisected on coal's distance), then 1e-7 to 1e-4 m further.
        lo, hi = 0.0, 0.4
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            _, d = _answers(checker, np.array([[mid]]), coal.CollisionRequestFlag.CONTACT)
            lo, hi = (mid, hi) if d[0] > 0 else (lo, mid)
        q = np.array([[hi + depth] for depth in 10.0 ** rng.uniform(-7, -4, 12)])
        contact, distances = _answers(checker, q, coal.CollisionRequestFlag.CONTACT)
        yes_no, _ = _answers(checker, q, coal.CollisionRequestFlag.NO_REQUEST)
        # Overlapping by more than GJK's tolerance (coal's signed distance, and its contact
        # request, agree): colliding, though the yes/no request may call it free.
        deep = distances < -1e-6
        assert contact[deep].all(), k
        q = np.ascontiguousarray(q)
        exact = checker._free(q, 0.0, PRUNE_NONE)
        assert not exact[deep].any(), k
        # Within the tolerance: coal's distance below the margin (0.0 there is GJK's "within
        # my tolerance": free), the same on every path.
        assert np.array_equal(exact, ~yes_no & ~(distances < 0.0)), k
        for prune in (PRUNE_SPHERES, PRUNE_FUSED, PRUNE_UNFUSED):
            assert np.array_equal(checker._free(q, 0.0, prune), exact), (k, prune)
        one = np.array([checker._core.free_one(row, 0.0, False) for row in q], bool)
        assert np.array_equal(one, exact), k
        assert np.array_equal(checker.free(q), exact), k


# Two boxes 0.19 mm into each other that coal's yes/no request calls free (its distance
# bound 6e-7 m, within GJK's tolerance), found by a random search: the block at the slide's
# 0, the wall turned and placed so in the block's frame.
_BLOCK_HALF = (0.03083972, 0.04856662, 0.04645405)
_WALL_HALF = (0.01807853, 0.02015823, 0.00661035)
_WALL = np.array(
    [
        [0.8653589498555071, 0.4330096694723043, -0.2523024257680842, -0.03442698479486931],
        [-0.34746961354515077, 0.15562008556860482, -0.9246876535514053, 0.04977332381326822],
        [-0.3611353701422188, 0.887854163199737, 0.285124936336927, 0.07257547315369771],
    ]
)


def test_boxes_0_2_mm_into_each_other_that_the_yes_no_request_calls_free_collide() -> None:
    sx, sy, sz = (2 * h for h in _BLOCK_HALF)
    arm = ck.Arm.from_urdf(_SLIDER.format(r=0, p=0, y=0, sx=sx, sy=sy, sz=sz), "tool")
    scene = ck.Scene()
    rotation = _WALL[:, :3]
    scene.add_box(_WALL[:, 3], [2 * h for h in _WALL_HALF], rotation, name="wall")
    checker = ck.CollisionChecker(arm, scene, self_collision=False, end_effector=ck.EndEffector())
    q = np.ascontiguousarray(np.linspace(0.0, 2e-5, 5)[:, None])
    yes_no, distances = _answers(checker, q, coal.CollisionRequestFlag.NO_REQUEST)
    assert (distances < -1.8e-4).all()
    assert not yes_no[0]  # coal's yes/no answer at the slide's 0: free
    for prune in (PRUNE_NONE, PRUNE_SPHERES, PRUNE_FUSED, PRUNE_UNFUSED):
        assert not checker._free(q, 0.0, prune).any(), prune
    assert not any(checker._core.free_one(row, 0.0, False) for row in q)
    assert not checker.free(q).any() and not checker.free(q[0]).any()
    assert not checker.check_segment(q[0], q[-1]).ok
