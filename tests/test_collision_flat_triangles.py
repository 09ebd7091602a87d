"""Triangles of zero area in a mesh: left out, so a sphere beside one is free and clear.

coal's sphere-triangle test normalises the normal of a triangle of zero area (a repeated
index, three collinear or coincident vertices) to 0 and then calls any sphere its traversal
reaches colliding, 4 m away, at a penetration of the sphere's radius in its distance too.
The checker called such rows free (its balls prove the sphere apart) while its exact path
(``PRUNE_NONE``) and ``clearance`` gave coal's answer: the same row free, colliding and
0.05 m deep. The checker now takes the mesh as its triangles of positive area
(src/core/collision/shapes.hpp, ``kept_triangles``): every answer is the one of the mesh
without them, which coal computes right.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck
from cukekin._core.col import PRUNE_FUSED, PRUNE_NONE, PRUNE_UNFUSED
from cukekin.collision._obstacles import flat_triangles

RADIUS = 0.05  # [m] the link's ball

_SPHERE_ARM = f"""<robot name="ball"><link name="base"/>
<link name="l1"><collision><origin xyz="0.3 0 0"/>
<geometry><sphere radius="{RADIUS}"/></geometry></collision></link>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
<axis xyz="0 0 1"/><limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint></robot>"""

# A triangle of positive area 0.2 m above the ball's circle, then three of zero area near it.
_VERTICES = np.array(
    [[0.3, 0.0, 0.2], [0.4, 0.0, 0.2], [0.3, 0.1, 0.2], [0.35, 0.0, 0.2], [0.3, 0.0, 0.2]]
)
_GOOD = [[0, 1, 2]]
_FLAT = [[0, 1, 1], [0, 1, 3], [0, 4, 2]]  # a repeated index, collinear, coincident


def _checker(arm: ck.Arm, triangles: list[list[int]], margin: float = 0.0) -> ck.CollisionChecker:
    scene = ck.Scene()
    scene.add_mesh_arrays(_VERTICES, triangles, name="leaf")
    return ck.CollisionChecker(arm, scene, margin=margin)


def _rows(count: int) -> np.ndarray:
    return np.linspace(-3.1, 3.1, count)[:, None]


def test_flat_triangles_are_found() -> None:
    flat = flat_triangles(_VERTICES, np.array(_GOOD + _FLAT))
    assert flat.tolist() == [False, True, True, True]
    # A sliver of height 1e-20 m still has an area in double (coal tests it right).
    sliver = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1e-20, 0.0]])
    assert not flat_triangles(sliver, np.array([[0, 1, 2]])).any()
    tiny = np.array([[0.0, 0.0, 0.0], [1e-170, 0.0, 0.0], [0.0, 1e-170, 0.0]])
    assert flat_triangles(tiny, np.array([[0, 1, 2]])).all()  # its area underflows


@pytest.mark.parametrize("margin", [0.0, 0.01])
def test_a_ball_beside_flat_triangles_keeps_the_good_mesh_s_answers(margin: float) -> None:
    arm = ck.Arm.from_urdf(_SPHERE_ARM, tool_frame="l1")
    hostile = _checker(arm, _GOOD + _FLAT, margin)
    good = _checker(arm, _GOOD, margin)
    q = _rows(41)
    clearance = good.clearance(q)
    # The ball's centre runs on a circle of radius 0.3 m in z = 0: 0.2 m below the triangle.
    assert (clearance >= 0.2 - RADIUS - 1e-9).all()
    np.testing.assert_allclose(hostile.clearance(q), clearance, atol=1e-9)
    want = clearance > margin
    assert want.all()
    for prune in (PRUNE_NONE, PRUNE_UNFUSED, PRUNE_FUSED):
        assert np.array_equal(hostile._free(q, margin, prune), want)
    one = [hostile._free(np.ascontiguousarray(row[None]), margin, PRUNE_NONE)[0] for row in q]
    assert np.array_equal(np.array(one), want)
    assert np.array_equal(hostile.free(q), want)
    report = hostile.check_path(q)
    assert report.ok
    assert report.min_clearance == pytest.approx(float(clearance.min()), abs=1e-9)


def test_a_ball_that_reaches_the_good_triangle_still_collides() -> None:
    # The triangle lowered to the ball's circle: the rows near q = 0 collide, the others not.
    arm = ck.Arm.from_urdf(_SPHERE_ARM, tool_frame="l1")
    low = _VERTICES - np.array([0.0, 0.0, 0.2])
    q = _rows(63)
    answers = []
    for triangles in (_GOOD + _FLAT, _GOOD):
        scene = ck.Scene()
        scene.add_mesh_arrays(low, triangles, name="leaf")
        checker = ck.CollisionChecker(arm, scene)
        exact = checker._free(q, 0.0, PRUNE_NONE)
        assert np.array_equal(checker.free(q), exact)
        answers.append(exact)
    assert np.array_equal(answers[0], answers[1])
    assert answers[0].any() and not answers[0].all()


def test_random_meshes_with_flat_triangles_answer_as_without() -> None:
    arm = ck.Arm.from_urdf(_SPHERE_ARM, tool_frame="l1")
    rng = np.random.default_rng(3)
    q = _rows(97)
    for _ in range(6):
        vertices = rng.uniform(-0.4, 0.4, (12, 3))
        good = rng.integers(0, 12, (8, 3))
        good = good[~flat_triangles(vertices, good)]
        flat = np.repeat(rng.integers(0, 12, (4, 1)), 3, axis=1)
        flat[:, 2] = rng.integers(0, 12, 4)  # [a, a, b]
        mixed = np.concatenate([good, flat])[rng.permutation(len(good) + 4)]
        checkers = []
        for triangles in (mixed, good):
            scene = ck.Scene()
            scene.add_mesh_arrays(vertices, triangles, name="m")
            scene.add_sphere((0.0, 0.35, 0.0), 0.02, name="ball")  # a primitive too
            checkers.append(ck.CollisionChecker(arm, scene))
        hostile, clean = checkers
        # Apart: the same distance; overlapping, both (coal's depth of a mesh depends on
        # the order its traversal meets the triangles in).
        got, want = hostile.clearance(q), clean.clearance(q)
        apart = want > 0
        np.testing.assert_allclose(got[apart], want[apart], atol=1e-9)
        assert (got[~apart] <= 0).all()
        for prune in (PRUNE_NONE, PRUNE_FUSED):
            assert np.array_equal(hostile._free(q, 0.0, prune), clean._free(q, 0.0, prune))


def test_a_mesh_of_flat_triangles_only_is_refused() -> None:
    scene = ck.Scene()
    with pytest.raises(ck.InvalidArgumentError, match="vertices: expected positions giving a tri"):
        scene.add_mesh_arrays(_VERTICES, _FLAT, name="flat")


def _leaf_arm(folder: Path, faces: str, lift: float = 0.0) -> ck.Arm:
    """A link whose collision mesh is an OBJ of 5 vertices (4 in z = 0, one ``lift`` up)."""
    obj = folder / "leaf.obj"
    obj.write_text(f"v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0.05 0 0\nv 0.1 0.1 {lift!r}\n{faces}\n")
    urdf = _SPHERE_ARM.replace(f'<sphere radius="{RADIUS}"/>', f'<mesh filename="{obj}"/>')
    return ck.Arm.from_urdf(urdf, tool_frame="l1")


_FLAT_LINK = """
import sys
from pathlib import Path
import numpy as np
import cukekin as ck
from tests.test_collision_flat_triangles import _leaf_arm
arm = _leaf_arm(Path(sys.argv[1]), "f 1 2 3\\nf 2 5 3\\nf 1 2 4", float(sys.argv[2]))
scene = ck.Scene()
scene.add_sphere((0.3, 0.0, 0.2), 0.05, name="ball")
checker = ck.CollisionChecker(arm, scene)
print(checker.free(np.zeros((1, 1)))[0], checker.clearance(np.zeros((1, 1)))[0])
"""


@pytest.mark.parametrize("lift", [0.0, 1e-12, 1e-8, 1e-3])
def test_a_flat_link_mesh_is_checked(tmp_path: Path, lift: float) -> None:
    # qhull's report of a flat hull's first simplex went through a stream coal leaves
    # unset: the process died building the checker (a subprocess here, so it cannot take
    # pytest with it).
    run = subprocess.run(
        [sys.executable, "-c", _FLAT_LINK, str(tmp_path), repr(lift)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=Path(__file__).parents[1],
        check=False,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    free, clearance = run.stdout.split()
    assert free == "True"
    # The ball (0.3, 0, 0.2), r 0.05, 0.2 m above the leaf's nearest vertex (0.3, 0, 0).
    assert float(clearance) == pytest.approx(0.15, abs=1e-6)


def test_a_link_mesh_of_flat_triangles_only_is_refused(tmp_path: Path) -> None:
    arm = _leaf_arm(tmp_path, "f 1 2 4")  # collinear: (0, 0, 0), (0.1, 0, 0), (0.05, 0, 0)
    with pytest.raises(ck.InvalidArgumentError, match="arm: expected collision meshes"):
        ck.CollisionChecker(arm, ck.Scene())


def test_a_link_mesh_s_flat_triangles_are_left_out(tmp_path: Path) -> None:
    # A ball beside the link mesh's collinear triangle: free and clear, as without it.
    answers = []
    for faces in ("f 1 2 3\nf 1 2 4", "f 1 2 3"):
        scene = ck.Scene()
        scene.add_sphere((0.3, 0.0, 0.2), 0.05, name="ball")
        checker = ck.CollisionChecker(_leaf_arm(tmp_path, faces), scene)
        q = _rows(41)
        answers.append((checker._free(q, 0.0, PRUNE_NONE), checker.clearance(q)))
        assert np.array_equal(checker.free(q), answers[-1][0])
    assert np.array_equal(answers[0][0], answers[1][0]) and answers[0][0].all()
    np.testing.assert_allclose(answers[0][1], answers[1][1], atol=1e-9)


def test_a_mesh_file_of_flat_triangles_only_is_refused_by_name(tmp_path: Path) -> None:
    stl = tmp_path / "flat.stl"
    stl.write_text(
        "solid f\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
        "vertex 0.5 0 0\nendloop\nendfacet\nendsolid f\n"
    )
    with pytest.raises(ck.InvalidArgumentError, match=r"path: .*flat\.stl.*all of zero area"):
        ck.Scene().add_mesh(stl)
