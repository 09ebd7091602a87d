"""cukekin.view._shapes: obstacles read by duck typing, and the errors of bad ones."""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import cukekin as ck
from cukekin.view._shapes import frame_of_axis, read_scene, read_shape

unit = st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(
    lambda v: float(np.linalg.norm(v)) > 1e-3
)


@given(unit)
def test_frame_of_axis_is_a_rotation_with_that_z(axis: list[float]) -> None:
    z = np.asarray(axis) / np.linalg.norm(axis)
    r = frame_of_axis(z)
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)
    np.testing.assert_allclose(r[:, 2], z, atol=1e-12)


def test_keep_out_box_is_an_axis_aligned_box() -> None:
    shape = read_shape(ck.KeepOutBox((0.1, -0.2, 0.0), (0.3, 0.2, 1.0)))
    assert shape.kind == "box"
    np.testing.assert_allclose(shape.center, [0.2, 0.0, 0.5])
    np.testing.assert_allclose(shape.size, [0.2, 0.4, 1.0])
    np.testing.assert_array_equal(shape.rotation, np.eye(3))


def test_half_space_is_a_plane_through_its_nearest_point() -> None:
    shape = read_shape(ck.KeepOutHalfSpace(normal=(2, 0, 0), offset=0.9))
    assert shape.kind == "plane"
    np.testing.assert_allclose(shape.center, [0.9, 0.0, 0.0])
    np.testing.assert_allclose(shape.rotation[:, 2], [1.0, 0.0, 0.0])


def test_a_capsule_of_a_later_scene_is_read_by_its_attributes() -> None:
    @dataclass
    class Capsule:  # what cukekin.Scene.add_capsule may keep: p0, p1, radius, name
        p0: tuple[float, float, float]
        p1: tuple[float, float, float]
        radius: float
        name: str

    shape = read_shape(Capsule((0.7, 0.2, 0.0), (0.7, 0.2, 1.2), 0.01, "stem0"))
    assert (shape.kind, shape.name) == ("capsule", "stem0")
    np.testing.assert_allclose(shape.center, [0.7, 0.2, 0.6])
    np.testing.assert_allclose(shape.size, [0.01, 0.01, 1.2])
    np.testing.assert_allclose(shape.rotation[:, 2], [0.0, 0.0, 1.0])


def test_records_of_every_kind() -> None:
    rotation = frame_of_axis(np.array([0.0, 1.0, 0.0]))
    scene = SimpleNamespace(
        obstacles=[
            {"type": "sphere", "center": [0.5, 0, 0.5], "radius": 0.05},
            {"type": "box", "center": [0.5, 0, 0.1], "size": [0.1, 0.2, 0.3], "rotation": rotation},
            {"points": [[0, 0, 0], [1, 1, 1]], "radius": 0.01},
        ],
        targets=[0.7, 0.2, 0.67],
    )
    shapes, targets = read_scene(scene, targets=[[0.6, 0.0, 0.5]])
    assert [s.kind for s in shapes] == ["sphere", "box", "points"]
    assert [s.name for s in shapes] == ["sphere0", "box1", "points2"]
    np.testing.assert_allclose(shapes[1].rotation, rotation)
    np.testing.assert_allclose(shapes[2].points, [[0, 0, 0], [1, 1, 1]])
    np.testing.assert_allclose(targets, [[0.7, 0.2, 0.67], [0.6, 0.0, 0.5]])


def test_a_mesh_is_read_with_its_pose() -> None:
    scene = ck.Scene()
    pose = np.eye(4)
    pose[:3, :3] = frame_of_axis(np.array([0.0, 1.0, 0.0]))
    pose[:3, 3] = (0.5, 0.1, 0.2)
    vertices = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]])
    scene.add_mesh_arrays(vertices, [[0, 1, 2]], pose=pose, name="leaf")
    (shape,), _ = read_scene(scene)
    assert shape.kind == "mesh" and shape.name == "leaf"
    np.testing.assert_allclose(shape.center, (0.5, 0.1, 0.2))
    np.testing.assert_allclose(shape.rotation, pose[:3, :3])
    np.testing.assert_array_equal(shape.points, vertices)
    np.testing.assert_array_equal(shape.faces, [[0, 1, 2]])
    record = {"vertices": vertices.tolist(), "triangles": [[0, 1, 2]]}  # no pose: the identity
    np.testing.assert_allclose(read_shape(record).rotation, np.eye(3))
    for bad, argument in [
        ({**record, "triangles": [[0, 1, 3]]}, "scene[0].triangles"),
        ({**record, "triangles": [[0.0, 1.0, 2.0]]}, "scene[0].triangles"),
        ({**record, "triangles": [[0, 1, 2], [0, 1]]}, "scene[0].triangles"),
        ({**record, "pose": np.diag([1.0, 1.0, -1.0, 1.0]).tolist()}, "scene[0].pose"),
    ]:
        with pytest.raises(ck.CukekinError) as info:
            read_shape(bad)
        assert info.value.argument == argument  # type: ignore[attr-defined]


def test_a_scene_may_be_none_one_obstacle_or_a_sequence() -> None:
    box = ck.KeepOutBox((0, 0, 0), (1, 1, 1))
    assert read_scene(None)[0] == []
    assert read_scene(None)[1].shape == (0, 3)
    assert len(read_scene(box)[0]) == 1
    assert len(read_scene((box, box))[0]) == 2
    assert len(read_scene({"obstacles": [box], "targets": [[0, 0, 1]]})[1]) == 1


@pytest.mark.parametrize(
    ("obstacle", "error", "words"),
    [
        (object(), ck.InvalidArgumentError, "scene[0]"),
        ({"center": [0, 0, 0], "radius": -1.0}, ck.InvalidArgumentError, "scene[0].radius"),
        ({"center": [0, 0, np.nan], "radius": 1.0}, ck.NonFiniteError, "scene[0].center"),
        ({"center": [0, 0], "size": 1.0}, ck.ShapeError, "scene[0].center"),
        ({"center": [0, 0, 0], "size": [1, 0, 1]}, ck.InvalidArgumentError, "scene[0].size"),
        (
            {"center": [0, 0, 0], "size": 1.0, "rotation": np.ones((3, 3))},
            ck.InvalidArgumentError,
            "scene[0].rotation",
        ),
        ({"lower": [0, 0, 1], "upper": [1, 1, 0]}, ck.InvalidArgumentError, "scene[0].upper"),
        ({"normal": [0, 0, 0], "offset": 1.0}, ck.InvalidArgumentError, "scene[0].normal"),
        ({"p0": [0, 0, 0], "p1": [0, 0, 1], "radius": 0}, ck.InvalidArgumentError, "radius"),
    ],
)
def test_bad_obstacles_are_refused_naming_their_place(
    obstacle: object, error: type[Exception], words: str
) -> None:
    with pytest.raises(error, match=words.replace("[", r"\[").replace("]", r"\]")):
        read_scene([obstacle])


def test_bad_targets_and_a_string_scene() -> None:
    with pytest.raises(ck.ShapeError, match="targets"):
        read_scene(None, targets=[1.0, 2.0])
    with pytest.raises(ck.InvalidArgumentError, match="scene"):
        read_scene("plant.json")
