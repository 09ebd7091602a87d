"""A Pinocchio + coal oracle of a CollisionChecker's geometry (test code, not the library's).

:func:`geometry_model` rebuilds the checker's shapes as a ``pinocchio.GeometryModel``
with its collision pairs (every arm shape against every scene shape, and the self
pairs when the checker checks them); :func:`oracle_free` is Pinocchio's own loop over
it (``computeCollisions``, stopping at the first collision as ``free`` does). The tests
and the benchmarks compare the checker with them. Its requests are yes/no ones
(``coal::NO_REQUEST``), which may call shapes free that overlap within GJK's tolerance of
its own estimate (two boxes 0.19 mm deep: tests/test_review_col4.py); the checker asks
coal's signed distance there, so the two may differ on such rows.
"""

from __future__ import annotations

from typing import Any

import coal  # type: ignore[import-untyped]
import numpy as np
import pinocchio as pin

import cukekin as ck
from cukekin._core.col import PRUNE_FUSED, PRUNE_NONE, PRUNE_SPHERES, PRUNE_UNFUSED
from cukekin.collision._obstacles import flat_triangles

__all__ = ["Oracle", "all_answers", "geometry_model", "in_balls", "near_contact_rows"]


def geometry_model(checker: ck.CollisionChecker) -> Any:
    """The same geometry as a ``pinocchio.GeometryModel`` with its collision pairs.

    Every arm shape against every scene shape, and the self pairs when the checker
    checks self-collision.
    """
    model = pin.GeometryModel()

    def mesh(shape: Any) -> Any:  # an ArmShape or a MeshObstacle
        assert shape.vertices is not None and shape.triangles is not None
        # The checker's mesh: its triangles of positive area (coal calls a sphere colliding
        # with a triangle of zero area wherever its traversal reaches it).
        vertices = np.asarray(shape.vertices)
        triangles = np.asarray(shape.triangles)
        triangles = triangles[~flat_triangles(vertices, triangles)]
        bvh = coal.BVHModelOBBRSS()
        bvh.beginModel(triangles.shape[0], vertices.shape[0])
        bvh.addVertices(vertices)
        bvh.addTriangles(triangles)
        bvh.endModel()
        return bvh

    def make(kind: str, p: Any) -> Any:
        if kind == "sphere":
            return coal.Sphere(p[0])
        if kind == "box":
            return coal.Box(p[0], p[1], p[2])
        if kind == "capsule":
            return coal.Capsule(p[0], p[1])
        return coal.Cylinder(p[0], p[1])

    frames = checker._arm.model.frames
    for shape in checker._shapes:
        parent_frame = next(
            (k for k, f in enumerate(frames) if int(f.parentJoint) == shape.joint), 0
        )
        obj = pin.GeometryObject(
            shape.name,
            shape.joint,
            parent_frame,
            pin.SE3(np.asarray(shape.transform_shape_to_joint)),
            mesh(shape) if shape.kind == "mesh" else make(shape.kind, shape.params),
        )
        model.addGeometryObject(obj)
    names = ("sphere", "box", "capsule", "cylinder")
    arm_count = len(checker._shapes)
    for row in range(checker._rows.kinds.shape[0]):
        obstacle = checker._obstacles[int(checker._rows.owner[row])]
        obj = pin.GeometryObject(
            f"scene/{row}",
            0,
            0,
            pin.SE3(checker._rows.placements[row]),
            mesh(obstacle)
            if obstacle.kind == "mesh"
            else make(names[int(checker._rows.kinds[row])], checker._rows.params[row]),
        )
        model.addGeometryObject(obj)
        for g in range(arm_count):
            model.addCollisionPair(pin.CollisionPair(g, arm_count + row))
    if checker._self:
        for a, b in checker._pairs:
            model.addCollisionPair(pin.CollisionPair(a, b))
    return model


class Oracle:
    """Pinocchio's own loop over a checker's geometry (:func:`geometry_model`)."""

    def __init__(self, checker: ck.CollisionChecker) -> None:
        self.model = checker.arm.model
        self.data = self.model.createData()
        self.geometry = geometry_model(checker)
        self.gdata = pin.GeometryData(self.geometry)
        for request in self.gdata.collisionRequests:
            request.security_margin = checker.margin
        for request in self.gdata.distanceRequests:
            request.gjk_tolerance = checker.gjk_tolerance

    def free(self, q: np.ndarray) -> np.ndarray:
        """Whether each row of ``q`` (B, n) is free: no pair within the margin."""
        m, d, g, gd = self.model, self.data, self.geometry, self.gdata
        return np.array([not pin.computeCollisions(m, d, g, gd, row, True) for row in q], bool)

    def clearance(self, q: np.ndarray) -> np.ndarray:
        """The smallest distance [m] over the pairs, per row of ``q`` (B, n)."""
        out = np.empty(len(q))
        for i, row in enumerate(q):
            pin.computeDistances(self.model, self.data, self.geometry, self.gdata, row)
            out[i] = min(r.min_distance for r in self.gdata.distanceResults)
        return out


def in_balls(
    points: np.ndarray, balls: tuple[np.ndarray, np.ndarray, np.ndarray], grow: float = 0.0
) -> np.ndarray:
    """Whether each point (N, 3) is in a coarse ball grown by ``grow`` and one of its fine ones.

    ``balls``: a shape's coarse and fine balls (x, y, z, radius) [m] and the fine balls'
    group starts (``Checker.balls`` / ``ball_groups``); a fine ball is grown by ``grow`` too.
    """
    coarse, fine, first = balls

    def inside(b: np.ndarray) -> np.ndarray:
        d = np.linalg.norm(points[:, None, :] - b[None, :, :3], axis=2)
        within: np.ndarray = d <= b[None, :, 3] + grow
        return within

    in_coarse, in_fine = inside(coarse), inside(fine)
    ok = np.zeros(len(points), bool)
    for i in range(len(coarse)):
        ok |= in_coarse[:, i] & in_fine[:, first[i] : first[i + 1]].any(axis=1)
    return ok


def winding_number(point: np.ndarray, corners: np.ndarray) -> float:
    """The winding number of a closed mesh (triangle corners (t, 3, 3)) about a point."""
    x, y, z = (corners[:, k] - point for k in range(3))
    lx, ly, lz = (np.linalg.norm(v, axis=1) for v in (x, y, z))
    numerator = np.einsum("ij,ij->i", x, np.cross(y, z))  # Van Oosterom and Strackee
    denominator = (
        lx * ly * lz
        + np.einsum("ij,ij->i", x, y) * lz
        + np.einsum("ij,ij->i", x, z) * ly
        + np.einsum("ij,ij->i", y, z) * lx
    )
    return float(2 * np.arctan2(numerator, denominator).sum() / (4 * np.pi))


def near_contact_rows(
    checker: ck.CollisionChecker, rng: np.random.Generator, pairs: int, boundaries: int
) -> np.ndarray:
    """Rows 1e-3 to 1e-9 rad either side of the exact path's free/colliding boundary.

    ``pairs`` random row pairs are drawn in the joint limits; of those whose answers
    differ, the first ``boundaries`` are bisected (40 halvings, margin 0, no pruning), and
    seven rows are taken on the line through each boundary, clipped to the limits.

    Returns:
        The rows, shape ``(7 * k, n)`` for the k <= ``boundaries`` boundaries found.
    """
    arm = checker.arm
    a = rng.uniform(arm.lower, arm.upper, (pairs, arm.n))
    b = rng.uniform(arm.lower, arm.upper, (pairs, arm.n))
    fa, fb = (checker._free(np.ascontiguousarray(x), 0.0, PRUNE_NONE) for x in (a, b))
    rows = []
    for i in np.flatnonzero(fa != fb)[:boundaries]:
        lo, hi = (a[i], b[i]) if fa[i] else (b[i], a[i])
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            if checker._free(mid[None], 0.0, PRUNE_NONE)[0]:
                lo = mid
            else:
                hi = mid
        step = (hi - lo) / np.linalg.norm(hi - lo)
        rows += [lo + t * step for t in (-1e-3, -1e-6, -1e-9, 0.0, 1e-9, 1e-6, 1e-3)]
    near: np.ndarray = np.clip(np.array(rows).reshape(-1, arm.n), arm.lower, arm.upper)
    return near


def all_answers(checker: ck.CollisionChecker, q: np.ndarray, margin: float) -> np.ndarray:
    """``free`` of the rows ``q`` (B, n) on every pruning, ``free_one`` row by row and
    Pinocchio's loop, asserted equal; the answers, shape ``(B,)``."""
    q = np.ascontiguousarray(q, dtype=float)
    exact = checker._free(q, margin, PRUNE_NONE)
    for prune in (PRUNE_SPHERES, PRUNE_FUSED, PRUNE_UNFUSED):  # unfused: the exact path alone
        assert np.array_equal(checker._free(q, margin, prune), exact), prune
    one = np.array([checker._core.free_one(row, margin, True) for row in q], dtype=bool)
    assert np.array_equal(one, exact)
    oracle = Oracle(checker)
    for request in oracle.gdata.collisionRequests:
        request.security_margin = margin
    assert np.array_equal(oracle.free(q), exact)
    return exact
