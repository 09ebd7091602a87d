"""Deep hulls (collision/shapes.hpp's DeepHull) and the proof of crossed mesh surfaces.

A closed mesh's deep hull is a convex solid inside the mesh's solid: its hull's facet
planes moved in past the deepest any triangle reaches (winding number non-zero there,
every triangle farther than 1e-4 m). Two arm meshes of a self pair whose hulls meet are
proven colliding, without coal's traversal of their triangle pairs, when one's surface has
a vertex in the other's deep hull and another outside the other's box: the surfaces cross.
The answers stay coal's (``PRUNE_NONE``) and Pinocchio's (``collision_oracle.Oracle``):
on the Panda's random and near-contact rows, and on a small cube wholly inside a big one
(free to coal, whose meshes are surfaces) as well as through it.
"""

from __future__ import annotations

from pathlib import Path

import coal  # type: ignore[import-untyped]
import numpy as np
import pytest

import cukekin as ck
from tests.collision_oracle import all_answers, near_contact_rows, winding_number
from tests.panda_scene import shared_panda_checker
from tests.robots import CUBE, cube_stl

NO_GRIPPER = ck.EndEffector()
WITNESS_DEPTH = 1e-4  # spheres.hpp's kWitnessDepth: how deep a proof's point must lie


def _deep(checker: ck.CollisionChecker, g: int) -> np.ndarray:
    return np.array(checker._core.deep_hull(g), dtype=float).reshape(-1, 4)


def _mesh(vertices: np.ndarray, triangles: np.ndarray) -> object:
    mesh = coal.BVHModelOBBRSS()
    mesh.beginModel(len(triangles), len(vertices))
    mesh.addVertices(np.asarray(vertices, dtype=float))
    mesh.addTriangles(np.asarray(triangles))
    mesh.endModel()
    return mesh


def _distance_to(mesh: object, point: np.ndarray) -> float:
    request, result = coal.DistanceRequest(), coal.DistanceResult()
    where = coal.Transform3s(np.eye(3), point)
    coal.distance(coal.Sphere(1e-12), where, mesh, coal.Transform3s(), request, result)
    return float(result.min_distance)


# --- the deep hulls ----------------------------------------------------------------------


def test_the_panda_s_deep_hulls_lie_inside_its_link_meshes() -> None:
    checker = shared_panda_checker()
    rng = np.random.default_rng(5)
    meshes = [g for g, s in enumerate(checker.shapes) if s.kind == "mesh"]
    assert len(meshes) == 9
    for g in meshes:
        shape = checker.shapes[g]
        assert shape.vertices is not None and shape.triangles is not None
        vertices, triangles = np.asarray(shape.vertices), np.asarray(shape.triangles)
        planes = _deep(checker, g)
        assert len(planes) >= 4, shape.name  # every Panda link gets one
        assert np.allclose(np.linalg.norm(planes[:, :3], axis=1), 1.0)
        # Random points of the vertices' box that lie in the deep hull...
        lo, hi = vertices.min(axis=0), vertices.max(axis=0)
        points = rng.uniform(lo, hi, (4000, 3))
        inside = points[(points @ planes[:, :3].T < planes[:, 3]).all(axis=1)][:60]
        assert len(inside) >= 20, shape.name  # the deep hull is most of the link
        corners = vertices[triangles]
        mesh = _mesh(vertices, triangles)
        for x in inside:
            # ... are inside the mesh (winding number 1) and away from every triangle.
            assert abs(abs(winding_number(x, corners)) - 1.0) < 1e-6, shape.name
            assert _distance_to(mesh, x) > WITNESS_DEPTH - 1e-9, shape.name
        # And the deep hull is tight: every plane lies H + 1e-4 m in, H 0.05 to 1 mm.
        depth = (vertices @ planes[:, :3].T).max(axis=0) - planes[:, 3] - WITNESS_DEPTH
        assert np.ptp(depth) < 1e-12 and 5e-5 < depth[0] < 1e-3, shape.name


def test_the_panda_s_link_meshes_are_not_convex() -> None:
    # Each has a vertex 0.3 to 1.1 mm outside the plane of one of its own triangles: not
    # the solid of its hull (coal's Convex would call a near miss in the dent a collision).
    checker = shared_panda_checker()
    for shape in checker.shapes:
        if shape.kind != "mesh":
            continue
        assert shape.vertices is not None and shape.triangles is not None
        vertices, triangles = np.asarray(shape.vertices), np.asarray(shape.triangles)
        a, b, c = (vertices[triangles[:, k]] for k in range(3))
        normals = np.cross(b - a, c - a)
        normals /= np.linalg.norm(normals, axis=1)[:, None]
        outside = vertices @ normals.T - np.einsum("ij,ij->i", normals, a)
        assert 3e-4 < outside.max() < 1.1e-3, shape.name


_TWO_MESHES = """
<robot name="two">
  <link name="base"/>
  <link name="big"><collision><origin xyz="0.3 0 0"/>
    <geometry><mesh filename="{big}"/></geometry></collision></link>
  <link name="middle"/>
  <link name="small"><collision><geometry>{small}</geometry></collision></link>
  <link name="tool"/>
  <joint name="turn" type="revolute"><parent link="base"/><child link="big"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="swing" type="revolute"><parent link="big"/><child link="middle"/>
    <axis xyz="0 0 1"/><limit lower="-0.6" upper="0.6" velocity="1" effort="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="middle"/><child link="small"/>
    <axis xyz="1 0 0"/><limit lower="0.15" upper="0.45" velocity="1" effort="1"/></joint>
  <joint name="tip" type="fixed"><parent link="small"/><child link="tool"/></joint>
</robot>
"""


def _hollow_stl(path: Path) -> None:
    """A closed mesh with a cavity: the cube of side CUBE and, turned inward, one of CUBE/2."""
    cube_stl(path)
    outer = path.read_text().splitlines()[1:-2]
    inner = []
    for line in outer:
        if line.startswith("vertex"):
            inner.append("vertex " + " ".join(str(0.5 * float(v)) for v in line.split()[1:]))
        else:
            inner.append(line)
    # Each facet's corners in the other order: the cavity's faces point into it.
    for k in range(0, len(inner), 7):
        inner[k + 3], inner[k + 4] = inner[k + 4], inner[k + 3]
    path.write_text("\n".join(["solid hollow", *outer, *inner, "endsolid hollow", ""]))


# The small link's shape: a cube mesh of side 0.3 CUBE, or a primitive about as big.
SMALL = {
    "mesh": '<mesh filename="{file}" scale="0.3 0.3 0.3"/>',
    "box": '<box size="0.03 0.02 0.025"/>',
    "sphere": '<sphere radius="0.015"/>',
    "cylinder": '<cylinder radius="0.012" length="0.03"/>',
}


def _two_meshes(
    tmp_path: Path, small: str = "mesh", hollow: bool = False, scene: ck.Scene | None = None
) -> ck.CollisionChecker:
    """A cube mesh (or a hollow one) on a turning link, a smaller shape sliding past it."""
    big, file = tmp_path / ("hollow.stl" if hollow else "big.stl"), tmp_path / "small.stl"
    if hollow:
        _hollow_stl(big)
    else:
        cube_stl(big)
    cube_stl(file)
    urdf = _TWO_MESHES.format(big=big, small=SMALL[small].format(file=file))
    arm = ck.Arm.from_urdf(urdf, "tool")
    return ck.CollisionChecker(arm, scene or ck.Scene(), end_effector=NO_GRIPPER)


def test_a_closed_cube_s_deep_hull_is_the_cube_and_a_hollow_one_gets_none(
    tmp_path: Path,
) -> None:
    checker = _two_meshes(tmp_path)
    planes = _deep(checker, 0)
    # Its faces' planes, 1e-4 m in: the cube's triangles are its hull's.
    assert len(planes) == 12
    assert np.allclose(planes[:, 3], CUBE / 2 - WITNESS_DEPTH, atol=1e-9)
    hollow = _two_meshes(tmp_path, hollow=True)
    assert hollow.shapes[0].triangles is not None and len(hollow.shapes[0].triangles) == 24
    # The cavity's walls lie CUBE/4 deep in the hull: what is deeper is the cavity, outside
    # the solid, and no inner ball lies there, so the mesh gets no deep hull.
    assert len(_inner_balls(hollow, 0)) >= 1
    assert len(_deep(hollow, 0)) == 0


def _ball_stl(path: Path, radius: float, rings: int, sectors: int) -> None:
    """An ASCII STL of a closed UV sphere: 2 * sectors * (rings - 1) triangles."""
    points = [np.array([0.0, 0.0, radius])]
    for i in range(1, rings):
        t = np.pi * i / rings
        for j in range(sectors):
            f = 2 * np.pi * j / sectors
            points.append(
                radius * np.array([np.sin(t) * np.cos(f), np.sin(t) * np.sin(f), np.cos(t)])
            )
    points.append(np.array([0.0, 0.0, -radius]))
    last = len(points) - 1

    def ring(i: int, j: int) -> int:
        return 1 + (i - 1) * sectors + j % sectors

    faces = []
    for j in range(sectors):
        faces.append((0, ring(1, j), ring(1, j + 1)))
        faces.append((last, ring(rings - 1, j + 1), ring(rings - 1, j)))
        for i in range(1, rings - 1):
            a, b, c, d = ring(i, j), ring(i + 1, j), ring(i + 1, j + 1), ring(i, j + 1)
            faces += [(a, b, c), (a, c, d)]
    lines = ["solid ball"]
    for face in faces:
        lines += ["facet normal 0 0 0", "outer loop"]
        lines += ["vertex {} {} {}".format(*points[k]) for k in face]
        lines += ["endloop", "endfacet"]
    path.write_text("\n".join([*lines, "endsolid ball", ""]))


def test_a_mesh_of_many_hull_facets_gets_no_deep_hull(tmp_path: Path) -> None:
    # Each probe's test reads every plane: a hull of over 512 facets is left to coal.
    fine, coarse = tmp_path / "fine.stl", tmp_path / "coarse.stl"
    _ball_stl(fine, 0.05, 20, 24)  # 912 triangles, all on the hull
    _ball_stl(coarse, 0.05, 8, 12)  # 168
    small = SMALL["sphere"]
    for path, planes in ((fine, 0), (coarse, 168)):
        urdf = _TWO_MESHES.format(big=path, small=small)
        checker = ck.CollisionChecker(
            ck.Arm.from_urdf(urdf, "tool"), ck.Scene(), end_effector=NO_GRIPPER
        )
        assert len(_inner_balls(checker, 0)) >= 1
        assert len(_deep(checker, 0)) == planes
        q = np.array([[0.0, s, 0.3 + d] for s in (0.0, 0.2) for d in np.linspace(-0.09, 0.09, 37)])
        free = all_answers(checker, q + 1.3e-3, 0.0)
        assert free.any() and not free.all()


def _inner_balls(checker: ck.CollisionChecker, g: int) -> np.ndarray:
    return np.array(checker._core.inner_balls(g), dtype=float).reshape(-1, 4)


@pytest.mark.parametrize("margin", [0.0, 0.004])
@pytest.mark.parametrize("small", list(SMALL))
@pytest.mark.parametrize("hollow", [False, True])
def test_a_shape_inside_or_through_a_cube_is_coal_s_answer(
    tmp_path: Path, margin: float, small: str, hollow: bool
) -> None:
    # Inside, through and beside the cube, and among scene shapes inside it and through it.
    scene = ck.Scene()
    scene.add_sphere((0.3, 0.0, 0.0), 0.012, name="ball")
    scene.add_box((0.29, 0.0, 0.01), (0.02, 0.03, 0.015), np.eye(3), name="box")
    scene.add_capsule((0.3, 0.0, -0.01), (0.31, 0.01, -0.01), 0.005, name="pill")
    rod = 0.3 * np.array([np.cos(0.35), np.sin(0.35), 0.0])  # the cube's centre at turn 0.35
    up = np.array([0.0, 0.0, 0.2])
    scene.add_capsule(rod - up, rod + up, 0.004, name="rod")
    checker = _two_meshes(tmp_path, small, hollow=hollow)
    assert checker._core.pair_count == 1  # big against small: not parent and child
    turn, swing = np.meshgrid(np.linspace(-0.3, 0.3, 5), np.linspace(-0.6, 0.6, 9))
    slide = np.linspace(0.15, 0.44, 59) + 1.3e-3  # no face flush with another: no 0 distance
    q = np.array(
        [[a, b, s] for a, b in zip(turn.ravel(), swing.ravel(), strict=True) for s in slide]
    )
    free = all_answers(checker, q, margin)
    assert free.any() and not free.all()
    # Wholly inside the solid cube, or inside the hollow one's cavity (side CUBE/2), the
    # small cube (side 0.3 CUBE) touches no triangle: free to coal.
    inside = np.array([[0.0, 0.0, 0.3], [0.1, 0.0, 0.3], [0.0, 0.0, 0.303], [0.0, 0.01, 0.3]])
    assert all_answers(checker, inside, margin).all()
    # The scene's ball, box and pill lie in the cube at turn 0 (in its cavity when hollow),
    # the rod crosses it about turn 0.35.
    among = _two_meshes(tmp_path, small, hollow=hollow, scene=scene)
    turns = np.linspace(-0.5, 0.5, 41)
    rows = np.array([[t, 0.6, 0.45] for t in turns])  # the small shape far off
    free = all_answers(among, rows, margin)
    assert free[np.abs(turns) < 0.01].all() and not free[np.abs(turns - 0.35) < 0.05].any()
    all_answers(among, q, margin)
    # Half out of it, the small cube crosses the big one's faces: colliding. (Off the exact
    # middle of a face: Pinocchio's first GJK call, from its default guess along x,
    # calls a box centred on a face free, and its second call on the same row does not.)
    through = np.array([[0.0, 0.0013, 0.3513], [0.2, 0.0, 0.2613], [0.0, 0.0, 0.2513]])
    assert not all_answers(checker, through, margin).any()


def test_the_panda_s_rows_are_coal_s_answers_random_and_near_contact() -> None:
    checker = shared_panda_checker()
    arm = checker.arm
    rng = np.random.default_rng(11)
    q = rng.uniform(arm.lower, arm.upper, (1500, arm.n))
    for margin in (0.0, 0.005):  # the table lies 1 cm below the base
        free = all_answers(checker, q, margin)
        assert 0.1 < free.mean() < 0.9
    # Rows about the boundary, 1e-3 to 1e-9 rad either side of it.
    near = near_contact_rows(checker, rng, 200, 24)
    free = all_answers(checker, near, 0.0)
    assert free.any() and not free.all()
