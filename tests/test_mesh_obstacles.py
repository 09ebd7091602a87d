"""Mesh obstacles in the checker: free, clearance and path checks against Pinocchio + coal.

The reference takes the arm and the primitive obstacles from a checker without the
meshes and adds each mesh as coal's own loader reads the file (a BVH, as the checker
takes it), placed by its pose: so the file's reading, its scale and its pose are checked
too, not only the core's narrow phase.
"""

from __future__ import annotations

from pathlib import Path

import coal  # type: ignore[import-untyped]
import numpy as np
import pinocchio as pin
import pytest

import cukekin as ck
from tests.collision_oracle import geometry_model


def _sheet_stl(path: Path) -> Path:
    """A wavy sheet [mm] (a leaf hanging from the wire), 12 x 12 cells, as an ASCII STL."""
    u, v = np.meshgrid(np.linspace(0.0, 300.0, 13), np.linspace(0.0, 500.0, 13))
    grid = np.stack([30.0 * np.sin(u / 60.0) * np.cos(v / 90.0), u, v], axis=-1).reshape(-1, 3)
    lines = ["solid sheet"]
    for i in range(12):
        for j in range(12):
            a, b, c, d = 13 * i + j, 13 * i + j + 1, 13 * (i + 1) + j, 13 * (i + 1) + j + 1
            for tri in ((a, b, d), (a, d, c)):
                lines += ["facet normal 0 0 0", "outer loop"]
                lines += [f"vertex {x:.9g} {y:.9g} {z:.9g}" for x, y, z in grid[list(tri)]]
                lines += ["endloop", "endfacet"]
    path.write_text("\n".join([*lines, "endsolid sheet", ""]))
    return path


def _box_obj(path: Path) -> Path:
    """A closed box 0.1 x 0.16 x 0.12 m (a crate) as an OBJ, in m."""
    corners = np.array([[x, y, z] for x in (0, 0.1) for y in (0, 0.16) for z in (0, 0.12)])
    faces = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1)]
    faces += [(2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    text = [f"v {x} {y} {z}" for x, y, z in corners]
    text += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    path.write_text("\n".join(text) + "\n")
    return path


def _poses() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    sheet = np.eye(4)
    sheet[:3, :3] = pin.rpy.rpyToMatrix(0.1, 0.0, -0.3)
    sheet[:3, 3] = (0.5, -0.25, 0.1)
    crate = np.eye(4)
    crate[:3, :3] = pin.rpy.rpyToMatrix(0.0, 0.2, 0.6)
    crate[:3, 3] = (0.35, 0.25, 0.3)
    small = crate.copy()
    small[:3, 3] = (-0.3, 0.3, 0.4)
    return sheet, crate, small


def _scene(tmp_path: Path, meshes: bool = True) -> ck.Scene:
    """A plant row, a box, a cloud and, with ``meshes``, a leaf sheet and a crate."""
    scene = ck.plant_row(plants=3, fruit_per_plant=1, seed=2).scene
    scene.add_box((0.3, -0.4, 0.5), (0.1, 0.1, 0.1), name="box")
    rng = np.random.default_rng(0)
    scene.add_points(rng.uniform((0.55, 0.0, 0.6), (0.65, 0.1, 0.7), (30, 3)), 0.01, name="cloud")
    if meshes:
        sheet, crate, small = _poses()
        scene.add_mesh(_sheet_stl(tmp_path / "leaf.stl"), scale=1e-3, pose=sheet, name="leaf")
        scene.add_mesh(_box_obj(tmp_path / "crate.obj"), pose=crate, name="crate")
        # the same counts of vertices and triangles, other vertices: not the same BVH
        scene.add_mesh(tmp_path / "crate.obj", scale=(0.5, 2.0, 1.0), pose=small, name="small")
    return scene


def _reference(
    checker: ck.CollisionChecker, tmp_path: Path, q: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio's minimum distance and collision flag per configuration (a Python loop)."""
    plain = ck.CollisionChecker(
        checker.arm, _scene(tmp_path, meshes=False), margin=checker.margin, self_collision=False
    )
    geometry = geometry_model(plain)
    arm_count = len(plain.shapes)
    sheet, crate, small = _poses()
    for name, scale, pose in (
        ("leaf.stl", np.full(3, 1e-3), sheet),
        ("crate.obj", np.ones(3), crate),
        ("crate.obj", np.array([0.5, 2.0, 1.0]), small),
    ):
        mesh = coal.MeshLoader().load(str(tmp_path / name), scale)
        index = geometry.addGeometryObject(pin.GeometryObject(name, 0, 0, pin.SE3(pose), mesh))
        for g in range(arm_count):
            geometry.addCollisionPair(pin.CollisionPair(g, index))
    return _pinocchio(checker, geometry, q)


def _pinocchio(
    checker: ck.CollisionChecker, geometry: pin.GeometryModel, q: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    model = checker.arm.model
    data, gdata = model.createData(), pin.GeometryData(geometry)
    for collision, distance in zip(gdata.collisionRequests, gdata.distanceRequests, strict=True):
        collision.security_margin = checker.margin
        distance.gjk_tolerance = checker.gjk_tolerance
    rows = []
    for row in q:
        pin.computeDistances(model, data, geometry, gdata, row)
        collides = pin.computeCollisions(model, data, geometry, gdata, row, False)
        rows.append((min(r.min_distance for r in gdata.distanceResults), collides))
    nearest, collides = np.array(rows, dtype=np.float64).T
    return nearest, collides.astype(bool)


@pytest.mark.parametrize("margin", [0.0, 0.02])
def test_matches_pinocchio_with_meshes_a_cloud_and_primitives(
    tmp_path: Path, margin: float
) -> None:
    arm = ck.CucumberArm()
    checker = ck.CollisionChecker(arm, _scene(tmp_path), margin=margin, self_collision=False)
    q = np.random.default_rng(1).uniform(arm.lower, arm.upper, (250, arm.n))
    ours, pairs = checker.clearance(q), [checker.nearest(row)[1][1] for row in q]
    free = checker.free(q)
    reference, collides = _reference(checker, tmp_path, q)
    positive = reference > 0.0
    assert positive.sum() > 50 and (~free).sum() > 20  # both cases are exercised
    assert {"leaf", "crate", "small"} <= set(pairs)  # the meshes are the nearest for some
    np.testing.assert_allclose(ours[positive], reference[positive], rtol=0.0, atol=1e-6)
    np.testing.assert_array_equal(free, ~collides)


def _leaf(tmp_path: Path) -> ck.Scene:
    scene = ck.Scene()
    pose = np.eye(4)
    pose[:3, 3] = (0.45, -0.15, 0.1)
    scene.add_mesh(_sheet_stl(tmp_path / "leaf.stl"), scale=1e-3, pose=pose, name="leaf")
    return scene


def test_a_mesh_collision_names_the_mesh(tmp_path: Path) -> None:
    arm = ck.CucumberArm()
    scene = _leaf(tmp_path)
    checker = ck.CollisionChecker(arm, scene, self_collision=False)
    q = np.random.default_rng(3).uniform(arm.lower, arm.upper, (400, arm.n))
    distance = checker.clearance(q)
    hit = q[int(np.argmin(distance))]
    assert distance.min() <= 0.0 and not checker.free(hit)
    assert checker.nearest(hit)[1][1] == "leaf"
    assert bool(checker.without("leaf").free(hit))


def test_a_path_through_a_mesh_is_caught_between_samples(tmp_path: Path) -> None:
    # Two free configurations on either side of a thin sheet: the straight joint-space
    # step between them crosses it, and the check finds that between the samples.
    arm = ck.CucumberArm()
    checker = ck.CollisionChecker(arm, _leaf(tmp_path), self_collision=False)
    rng = np.random.default_rng(4)
    q = rng.uniform(arm.lower, arm.upper, (600, arm.n))
    free = checker.free(q)
    dense = np.linspace(0.0, 1.0, 400)[:, None]
    for a, b in zip(q[free][::2], q[free][1::2], strict=False):
        line = a + dense * (b - a)
        if checker.free(line).all():
            continue
        report = checker.check_path(np.stack([a, b]))
        assert not report.ok and report.between and report.pair is not None
        assert report.pair[1] == "leaf"
        break
    else:
        pytest.fail("no free pair of samples whose segment crosses the sheet")
    ok = next(
        (a, b)
        for a, b in zip(q[free][::2], q[free][1::2], strict=False)
        if checker.free(a + dense * (b - a)).all()
    )
    assert checker.check_path(np.stack(ok)).ok
