"""Inner balls (collision/inner.hpp) and the fused kernel's proofs of a collision.

A shape's inner balls lie inside its solid: a primitive's exactly, a closed mesh's inside
its triangles (winding number non-zero, every triangle farther than the radius), an open
mesh gets none. The kernel's verdicts (``fused_verdicts``) hold to coal on every pair
(``PRUNE_NONE``): a row proven free is free, a row proven colliding collides, at margins
from -0.2 m to 5 cm, among random primitives, for scene pairs and self pairs, with a
shape wholly inside a link mesh (free to coal: its triangles are a surface) never called
a collision.
"""

from __future__ import annotations

from pathlib import Path

import coal  # type: ignore[import-untyped]
import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from cukekin._core.col import FUSED_FREE, FUSED_HIT, FUSED_OPEN, PRUNE_NONE
from tests.collision_oracle import geometry_model, winding_number
from tests.panda_scene import shared_panda_checker, shared_row_checker
from tests.robots import CUBE, PANDA_URDF, cube_stl, robot_arm, robot_file

NO_GRIPPER = ck.EndEffector()


_panda, _cucumber = shared_panda_checker, shared_row_checker


def _inner(checker: ck.CollisionChecker, g: int) -> np.ndarray:
    return np.array(checker._core.inner_balls(g), dtype=float).reshape(-1, 4)


def _verdicts(
    checker: ck.CollisionChecker, q: np.ndarray, margin: float, self: bool = True
) -> np.ndarray:
    out = np.empty(len(q), np.uint8)
    checker._core.fused_verdicts(np.ascontiguousarray(q, dtype=float), margin, self, out)
    return out


def _configs(arm: ck.Arm, count: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(arm.lower, arm.upper, (count, arm.n))


def _assert_coal_agrees(checker: ck.CollisionChecker, q: np.ndarray, margin: float) -> np.ndarray:
    """The verdicts of q, after checking them against coal on every pair."""
    q = np.ascontiguousarray(q, dtype=float)
    verdicts = _verdicts(checker, q, margin, checker.self_collision)
    assert set(np.unique(verdicts)) <= {FUSED_FREE, FUSED_OPEN, FUSED_HIT}
    exact = checker._free(q, margin, PRUNE_NONE)
    assert exact[verdicts == FUSED_FREE].all(), "a row proven free collides"
    assert not exact[verdicts == FUSED_HIT].any(), "a row proven colliding is free"
    return verdicts


def _panda_among(scene: ck.Scene, self_collision: bool = True) -> ck.CollisionChecker:
    """The Panda of tests/panda_scene.py among another scene."""
    urdf = robot_file(PANDA_URDF)
    return ck.CollisionChecker(
        robot_arm("panda"),
        scene,
        self_collision=self_collision,
        package_dirs=[urdf.parents[4]],
        srdf=robot_file("panda_description/srdf/panda.srdf"),
    )


# --- the balls -------------------------------------------------------------------------


def _signed_distance(kind: str, params: tuple[float, ...], x: np.ndarray) -> np.ndarray:
    """The signed distance [m] of points x (n, 3) to a primitive in its frame (numpy)."""
    out: np.ndarray
    if kind == "sphere":
        out = np.linalg.norm(x, axis=1) - params[0]
    elif kind == "box":
        d = np.abs(x) - 0.5 * np.asarray(params)
        out = np.linalg.norm(np.maximum(d, 0.0), axis=1) + np.minimum(d.max(axis=1), 0.0)
    elif kind == "capsule":
        z = np.clip(x[:, 2], -0.5 * params[1], 0.5 * params[1])
        out = np.linalg.norm(x - np.c_[0 * z, 0 * z, z], axis=1) - params[0]
    else:
        radial = np.hypot(x[:, 0], x[:, 1]) - params[0]
        axial = np.abs(x[:, 2]) - 0.5 * params[1]
        outside = np.hypot(np.maximum(radial, 0), np.maximum(axial, 0))
        out = outside + np.minimum(np.maximum(radial, axial), 0.0)
    return np.asarray(out, dtype=float)


def _tool(kind: str, params: tuple[float, ...]) -> ck.CollisionChecker:
    shape = ck.EndEffectorShape("tool", kind, params)  # type: ignore[arg-type]
    return ck.CollisionChecker(ck.CucumberArm(), ck.Scene(), end_effector=ck.EndEffector((shape,)))


sizes = st.floats(0.002, 0.4)


@settings(max_examples=40, deadline=None)
@given(
    kind=st.sampled_from(["sphere", "box", "capsule", "cylinder"]),
    a=sizes,
    b=sizes,
    c=sizes,
)
def test_a_primitive_s_inner_balls_lie_inside_it(kind: str, a: float, b: float, c: float) -> None:
    params = {"sphere": (a,), "box": (a, b, c), "capsule": (a, b), "cylinder": (a, b)}[kind]
    checker = _tool(kind, params)
    g = len(checker.shapes) - 1
    balls = _inner(checker, g)
    assert 1 <= len(balls) <= 8
    assert (balls[:, 3] > 0).all()
    # Deep enough for its radius: every point of each ball inside the primitive.
    depth = _signed_distance(kind, params, balls[:, :3])
    assert (depth + balls[:, 3] <= 1e-12).all()
    # And they reach far: the largest fits the primitive's smallest half-size.
    smallest = {"sphere": a, "box": 0.5 * min(a, b, c), "capsule": a, "cylinder": min(a, 0.5 * b)}
    assert balls[:, 3].max() == pytest.approx(smallest[kind], rel=1e-9, abs=1e-11)


def test_a_closed_mesh_s_inner_balls_lie_inside_its_triangles() -> None:
    checker = _panda()
    meshes = [g for g, s in enumerate(checker.shapes) if s.kind == "mesh"]
    assert len(meshes) == 9
    for g in meshes:
        shape = checker.shapes[g]
        assert shape.vertices is not None and shape.triangles is not None
        corners = np.asarray(shape.vertices)[np.asarray(shape.triangles)]
        balls = _inner(checker, g)
        assert 2 <= len(balls) <= 8, shape.name
        mesh = coal.BVHModelOBBRSS()
        mesh.beginModel(len(shape.triangles), len(shape.vertices))
        mesh.addVertices(np.asarray(shape.vertices))
        mesh.addTriangles(np.asarray(shape.triangles))
        mesh.endModel()
        for x, y, z, r in balls:
            # Inside (coal's own distance to the triangles, and the winding number)...
            assert abs(abs(winding_number(np.array([x, y, z]), corners)) - 1.0) < 1e-6
            request, result = coal.DistanceRequest(), coal.DistanceResult()
            where = coal.Transform3s(np.eye(3), np.array([x, y, z]))
            coal.distance(coal.Sphere(r), where, mesh, coal.Transform3s(), request, result)
            assert result.min_distance > 0.0, shape.name
            # ... and as large as the mesh lets it be, to 1 %: a bigger ball touches.
            result = coal.DistanceResult()
            coal.distance(
                coal.Sphere(1.01 * r + 1e-6), where, mesh, coal.Transform3s(), request, result
            )
            assert result.min_distance < 1e-5, shape.name


_MESH_URDF = """
<robot name="m">
  <link name="base"/>
  <link name="arm"><collision><geometry><mesh filename="{file}"/></geometry></collision></link>
  <link name="tool"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="1"/>
  </joint>
  <joint name="tip" type="fixed"><parent link="arm"/><child link="tool"/>
    <origin xyz="0 0 0.1"/></joint>
</robot>
"""


def _cube_checker(
    tmp_path: Path, scene: ck.Scene, *, open_face: bool, flipped: bool = False
) -> ck.CollisionChecker:
    """A revolute joint at 0.5 m carrying a cube of side CUBE (one facet left out or turned)."""
    path = tmp_path / ("open.stl" if open_face else "flipped.stl" if flipped else "cube.stl")
    cube_stl(path)
    lines = path.read_text().splitlines()
    if open_face:  # the last facet (7 lines) removed
        path.write_text("\n".join([*lines[:-8], lines[-1], ""]))
    if flipped:  # the last facet's corners in the other order: the edges no longer cancel
        lines[-5], lines[-4] = lines[-4], lines[-5]
        path.write_text("\n".join([*lines, ""]))
    arm = ck.Arm.from_urdf(_MESH_URDF.format(file=str(path)), "tool")
    return ck.CollisionChecker(arm, scene, end_effector=NO_GRIPPER)


def test_an_open_mesh_gets_no_inner_balls_and_a_closed_one_does(tmp_path: Path) -> None:
    closed = _cube_checker(tmp_path, ck.Scene(), open_face=False)
    opened = _cube_checker(tmp_path, ck.Scene(), open_face=True)
    assert closed.shapes[0].triangles is not None and opened.shapes[0].triangles is not None
    assert len(opened.shapes[0].triangles) == len(closed.shapes[0].triangles) - 1 == 11
    balls = _inner(closed, 0)
    assert len(balls) >= 1 and balls[:, 3].max() == pytest.approx(CUBE / 2, rel=1e-6)
    assert len(_inner(opened, 0)) == 0
    flipped = _cube_checker(tmp_path, ck.Scene(), open_face=False, flipped=True)
    assert flipped.shapes[0].triangles is not None and len(flipped.shapes[0].triangles) == 12
    assert len(_inner(flipped, 0)) == 0


# --- a shape inside a mesh is free to coal -----------------------------------------------


@pytest.mark.parametrize("margin", [0.0, 0.004])
def test_a_primitive_wholly_inside_a_link_mesh_is_not_a_collision(
    tmp_path: Path, margin: float
) -> None:
    # Coal tests a mesh's triangles: a ball or box inside the cube touches none of them.
    inside = ck.Scene()
    inside.add_sphere((0.0, 0.0, 0.5), 0.03, name="ball")
    inside.add_box((0.01, 0.0, 0.5), (0.05, 0.04, 0.06), name="box")
    inside.add_capsule((0.0, -0.02, 0.49), (0.0, 0.02, 0.51), 0.01, name="capsule")
    checker = _cube_checker(tmp_path, inside, open_face=False)
    q = np.linspace(-3.0, 3.0, 64)[:, None]
    assert checker._free(q, margin, PRUNE_NONE).all()  # coal: free
    verdicts = _assert_coal_agrees(checker, q, margin)
    assert not (verdicts == FUSED_HIT).any()
    assert checker._free(q, margin, 4).all() and checker.free(q).all()  # PRUNE_FUSED
    # One that also reaches outside the cube crosses its surface: proven colliding.
    through = ck.Scene()
    through.add_capsule((-0.2, 0.0, 0.5), (0.2, 0.0, 0.5), 0.01, name="rod")
    checker = _cube_checker(tmp_path, through, open_face=False)
    assert not checker._free(q, margin, PRUNE_NONE).any()
    assert (_assert_coal_agrees(checker, q, margin) == FUSED_HIT).all()
    # An open cube gets no inner balls; the rod crosses a face left, so the witnesses (points
    # on its triangles, spheres.hpp) inside the rod prove it colliding, as coal finds.
    opened = _cube_checker(tmp_path, through, open_face=True)
    assert len(_inner(opened, 0)) == 0
    _assert_coal_agrees(opened, q, margin)


def test_a_shape_inside_a_panda_link_is_free_and_one_through_it_collides() -> None:
    base = _panda()
    q0 = np.array([0.3, -0.6, 0.2, -2.0, 0.1, 1.6, 0.5, 0.02])  # the finger joint last
    model = base.arm.model
    data = model.createData()
    geometry = geometry_model(base)
    gdata = pin.GeometryData(geometry)
    pin.updateGeometryPlacements(model, data, geometry, gdata, q0)
    free_inside = hits = 0
    for g, shape in enumerate(base.shapes):
        if shape.kind != "mesh" or shape.joint == 0:
            continue
        x, y, z, r = _inner(base, g)[0]
        centre = gdata.oMg[g].act(np.array([x, y, z]))
        inside = ck.Scene()
        inside.add_sphere(centre, 0.5 * r, name="inside")
        checker = _panda_among(inside, self_collision=False)
        row = q0[None]
        # Free to coal unless a neighbouring link's triangles reach the ball too.
        verdict = _assert_coal_agrees(checker, row, 0.0)[0]
        if checker._free(row, 0.0, PRUNE_NONE)[0]:
            free_inside += 1
            assert verdict != FUSED_HIT and checker.free(q0)
        # A rod through the same point along the link's axis: proven colliding.
        axis = gdata.oMg[g].rotation[:, 2]
        through = ck.Scene()
        through.add_capsule(centre - 0.5 * axis, centre + 0.5 * axis, 0.005, name="rod")
        checker = _panda_among(through, self_collision=False)
        assert not checker._free(row, 0.0, PRUNE_NONE).any()
        hits += _assert_coal_agrees(checker, row, 0.0)[0] == FUSED_HIT
    assert free_inside >= 3 and hits >= 6, (free_inside, hits)


# --- the verdicts against coal -------------------------------------------------------------


@pytest.mark.parametrize("scene", ["panda", "cucumber"])
@pytest.mark.parametrize("margin", [0.0, 0.003, 0.02])
def test_verdicts_of_random_rows_hold_to_coal(scene: str, margin: float) -> None:
    checker = _panda() if scene == "panda" else _cucumber()
    q = _configs(checker.arm, 3000, seed=5)
    verdicts = _assert_coal_agrees(checker, q, margin)
    exact = checker._free(q, margin, PRUNE_NONE)
    hits = (verdicts == FUSED_HIT).sum()
    # The inner balls prove most colliding rows (the Panda's mesh-mesh self pairs and the
    # rows within kInnerDepth of contact stay with coal).
    assert hits >= 0.6 * (~exact).sum() and hits > 50, hits


def test_self_pairs_alone_hold_to_coal() -> None:
    # The cucumber arm's cylinders and gripper boxes (primitive pairs), the Panda's links
    # and finger boxes (mesh-primitive pairs: the box must reach outside the link).
    # Angles beyond the joints' limits (the checks take any): the arms fold. Most of the
    # Panda's collisions are then mesh-mesh pairs (nothing proves two surfaces meet).
    cases = (
        (ck.CollisionChecker(ck.CucumberArm(), ck.Scene()), 0.8),
        (_panda_among(ck.Scene()), 0),
    )
    for checker, share in cases:
        q = np.random.default_rng(6).uniform(-3.0, 3.0, (4000, checker.arm.n))
        for margin in (0.0, 0.01):
            exact = checker._free(q, margin, PRUNE_NONE)
            verdicts = _assert_coal_agrees(checker, q, margin)
            hits = (verdicts == FUSED_HIT).sum()
            assert hits >= share * (~exact).sum() and hits > 0


def _near_scene(arm: ck.Arm, rng: np.random.Generator, count: int) -> ck.Scene:
    """Primitives of every scene kind where the arm's tool and links pass."""
    q = _configs(arm, 40, int(rng.integers(1 << 30)))
    reach = np.concatenate([arm.fk(q)[:, :3, 3], 0.5 * arm.fk(q)[:, :3, 3]])
    scene = ck.Scene()
    for k in range(count):
        c = reach[rng.integers(len(reach))] + rng.normal(0.0, 0.05, 3)
        if k % 3 == 0:
            scene.add_sphere(c, float(rng.uniform(0.005, 0.15)), name=f"s{k}")
        elif k % 3 == 1:
            axes, _ = np.linalg.qr(rng.normal(size=(3, 3)))
            scene.add_box(
                c, rng.uniform(0.005, 0.4, 3), axes * np.sign(np.linalg.det(axes)), name=f"b{k}"
            )
        else:
            scene.add_capsule(
                c, c + rng.normal(0.0, 0.2, 3), float(rng.uniform(0.003, 0.08)), name=f"c{k}"
            )
    return scene


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    count=st.integers(1, 6),
    margin=st.sampled_from([-0.2, -0.05, -0.01, -1e-4, 0.0, 1e-4, 0.01, 0.05]),
)
def test_verdicts_among_random_primitives_hold_to_coal(
    seed: int, count: int, margin: float
) -> None:
    rng = np.random.default_rng(seed)
    arm = ck.CucumberArm()
    scene = _near_scene(arm, rng, count)
    q = _configs(arm, 300, seed)
    for self_collision in (True, False):
        checker = ck.CollisionChecker(arm, scene, self_collision=self_collision)
        _assert_coal_agrees(checker, q, margin)


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), margin=st.sampled_from([0.0, 1e-4, 0.01]))
def test_panda_verdicts_among_random_primitives_hold_to_coal(seed: int, margin: float) -> None:
    rng = np.random.default_rng(seed)
    arm = _panda().arm
    checker = _panda_among(_near_scene(arm, rng, 5))
    _assert_coal_agrees(checker, _configs(arm, 200, seed), margin)


def test_a_fixed_shape_s_hit_needs_coal_s_collision_test_to_agree() -> None:
    # The cucumber arm's base link (fixed) 0.8 m from a cable 120 km long: coal's GJK at
    # the checker's tolerance (1e-8) stops at 0 m for that pair, a distance its collision
    # test does not share. A hit from that distance called every row colliding at a 1 cm
    # margin; only a distance that coal's collision test confirms proves a collision.
    # (Coal's collision test itself errs on so long a capsule, calling a few free rows
    # colliding: the reference is a 200 m piece of the same cable.)
    p0 = np.array([-18359.41105184343, -46256.40334242318, 20929.959820316737])
    p1 = np.array([22658.93338193909, 57083.71315297025, -25828.9652297083])
    axis = (p1 - p0) / np.linalg.norm(p1 - p0)
    near = p0 - (p0 @ axis) * axis  # the cable's point nearest the base
    checkers = []
    for a, b in ((p0, p1), (near - 100.0 * axis, near + 100.0 * axis)):
        scene = ck.Scene()
        scene.add_capsule(a, b, 0.02964148892871176, name="cable")
        checkers.append(
            ck.CollisionChecker(ck.CucumberArm(), scene, margin=0.01, self_collision=False)
        )
    checker, piece = checkers
    q = _configs(checker.arm, 200, seed=141)
    reference = piece._free(q, 0.01, PRUNE_NONE)
    exact = checker._free(q, 0.01, PRUNE_NONE)
    assert reference.sum() >= 150 and (reference & exact).sum() >= 100
    verdicts = _assert_coal_agrees(checker, q, 0.01)
    assert (verdicts[reference] != FUSED_HIT).all()
    assert checker.free(q)[reference & exact].all()
    # A cable through the base is still proven colliding (the distance confirmed).
    through = ck.Scene()
    through.add_capsule((-1.0, 0.0, -0.015), (1.0, 0.0, -0.015), 0.005, name="cable")
    checker = ck.CollisionChecker(ck.CucumberArm(), through, margin=0.01, self_collision=False)
    assert not checker._free(q, 0.01, PRUNE_NONE).any()
    assert (_assert_coal_agrees(checker, q, 0.01) == FUSED_HIT).all()


def test_a_fixed_link_mesh_through_a_scene_shape_is_proven_colliding() -> None:
    # The Panda's link0 (a fixed mesh) through a ball and a box: coal's distance is
    # negative there, and the confirmation asks coal's collision test at margin 0 (it
    # takes no negative margin with a mesh): the checker builds, every row collides.
    base = _panda()
    g = next(k for k, s in enumerate(base.shapes) if s.kind == "mesh" and s.joint == 0)
    x, y, z, _ = _inner(base, g)[0]
    centre = np.asarray(base.shapes[g].transform_shape_to_joint)[:3] @ np.array([x, y, z, 1.0])
    scene = ck.Scene()
    scene.add_sphere(centre + np.array([0.3, 0.0, 0.0]), 0.3, name="ball")
    scene.add_box(centre, (0.02, 0.02, 1.0), name="post")
    checker = _panda_among(scene, self_collision=False)
    q = _configs(checker.arm, 64, seed=3)
    assert not checker._free(q, 0.0, PRUNE_NONE).any()
    for margin in (0.0, 0.01):
        assert (_assert_coal_agrees(checker, q, margin) == FUSED_HIT).all()


@pytest.mark.parametrize("scene", ["panda", "cucumber"])
def test_a_row_s_verdict_is_the_same_alone_and_among_any_rows(scene: str) -> None:
    # The inner balls are tested per lane (the lanes open after a pair's outer test, the
    # pair within their reach), so a row's verdict never depends on the rows of its block.
    checker = _panda() if scene == "panda" else _cucumber()
    q = _configs(checker.arm, 400, seed=11)
    together = _verdicts(checker, q, 0.0)
    alone = np.concatenate([_verdicts(checker, row[None], 0.0) for row in q])
    shuffled = np.random.default_rng(0).permutation(len(q))
    mixed = np.empty_like(together)
    mixed[shuffled] = _verdicts(checker, q[shuffled], 0.0)
    np.testing.assert_array_equal(together, alone)
    np.testing.assert_array_equal(together, mixed)
    assert (together == FUSED_HIT).any() and (together == FUSED_OPEN).any()
