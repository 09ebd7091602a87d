"""cukekin.Scene and its obstacle records: validation, names, JSON."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck


def _scene() -> ck.Scene:
    scene = ck.Scene()
    scene.add_capsule((0.8, 0.0, 0.0), (0.8, 0.0, 1.4), 0.006, name="stem")
    rotation = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    scene.add_box((0.5, 0.5, 0.2), (0.1, 0.2, 0.3), rotation)
    scene.add_sphere((0.6, -0.2, 0.7), 0.05)
    scene.add_points(np.array([[0.9, 0.1, 0.5], [0.9, 0.12, 0.5]]), 0.01, name="cloud")
    return scene


def test_names_are_listed_unique_and_generated() -> None:
    scene = _scene()
    assert scene.names == ("stem", "box1", "sphere2", "cloud")
    assert [o.kind for o in scene.obstacles] == ["capsule", "box", "sphere", "points"]
    stem = scene["stem"]
    assert len(scene) == 4 and isinstance(stem, ck.CapsuleObstacle) and stem.radius == 0.006
    with pytest.raises(ck.InvalidArgumentError, match="name"):
        scene.add_sphere((0, 0, 0), 0.1, name="stem")
    scene.add_sphere((0, 0, 1), 0.1, name="sphere5")
    assert scene.add_sphere((0, 0, 2), 0.1) == "sphere3"  # skips nothing it need not
    scene.remove("stem")
    assert "stem" not in scene.names
    with pytest.raises(ck.InvalidArgumentError, match="name"):
        scene.remove("stem")


def test_records_are_frozen_and_carry_base_frame_parameters() -> None:
    scene = _scene()
    stem = scene["stem"]
    assert isinstance(stem, ck.CapsuleObstacle)
    assert stem.p1 == (0.8, 0.0, 1.4) and math.isclose(stem.length, 1.4)
    with pytest.raises(dataclasses.FrozenInstanceError):
        stem.radius = 1.0  # type: ignore[misc]
    box = scene["box1"]
    assert isinstance(box, ck.BoxObstacle)
    np.testing.assert_array_equal(box.rotation_matrix[0], [0.0, -1.0, 0.0])
    cloud = scene["cloud"]
    assert isinstance(cloud, ck.PointsObstacle)
    assert not cloud.points.flags.writeable


@pytest.mark.parametrize(
    ("call", "argument"),
    [
        (lambda s: s.add_sphere((0, 0, math.nan), 0.1), "center"),
        (lambda s: s.add_sphere((0, 0, 0), -0.1), "radius"),
        (lambda s: s.add_sphere((0, 0, 0), 0.0), "radius"),
        (lambda s: s.add_sphere((0, 0), 0.1), "center"),
        (lambda s: s.add_capsule((0, 0, 0), (0, 0, 0), 0.1), "p1"),
        (lambda s: s.add_capsule((0, 0, 0), (0, 0, 1), math.inf), "radius"),
        (lambda s: s.add_box((0, 0, 0), (0.1, 0.1, -0.1)), "size"),
        (lambda s: s.add_box((0, 0, 0), (0.1, 0.1, 0.1), np.diag([1.0, 1.0, -1.0])), "rotation"),
        (lambda s: s.add_box((0, 0, 0), (0.1, 0.1, 0.1), 2.0 * np.eye(3)), "rotation"),
        (lambda s: s.add_box((0, 0, 0), (0.1, 0.1, 0.1), np.eye(2)), "rotation"),
        (lambda s: s.add_points(np.zeros((0, 3)), 0.01), "points"),
        (lambda s: s.add_points([[0, 0, math.nan]], 0.01), "points"),
        (lambda s: s.add_points([[0, 0, 0]], -1.0), "radius"),
        (lambda s: s.add_sphere((0, 0, 0), 0.1, name=""), "name"),
        (lambda s: s.add("sphere"), "obstacle"),
    ],
)
def test_bad_input_names_the_argument(call: object, argument: str) -> None:
    scene = ck.Scene()
    with pytest.raises(ck.InvalidArgumentError) as info:
        call(scene)  # type: ignore[operator]
    assert info.value.argument == argument
    assert argument in str(info.value)
    assert len(scene) == 0


def test_json_round_trip(tmp_path: Path) -> None:
    scene = _scene()
    back = ck.Scene.from_json(scene.to_json())
    assert back.names == scene.names
    for a, b in zip(back.obstacles, scene.obstacles, strict=True):
        if isinstance(a, ck.PointsObstacle):
            assert isinstance(b, ck.PointsObstacle)
            np.testing.assert_array_equal(a.points, b.points)
        else:
            assert a == b
    path = tmp_path / "scene.json"
    scene.save(path)
    assert ck.Scene.load(path).names == scene.names


def test_save_refuses_a_fifo_and_replaces_a_file_whole(tmp_path: Path) -> None:
    # Scene.save opened a FIFO at `path` and blocked for ever, waiting for a reader.
    import os

    scene = _scene()
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(ck.InvalidArgumentError, match=r"^path: .*not a pipe"):
        scene.save(fifo)
    with pytest.raises(ck.InvalidArgumentError, match=r"^path"):
        scene.save(tmp_path)  # a folder
    with pytest.raises(ck.InvalidArgumentError, match=r"^path"):
        scene.save(tmp_path / "missing" / "scene.json")
    with pytest.raises(ck.InvalidArgumentError, match=r"^path"):
        scene.save(os.fsencode(tmp_path / "b.json"))  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match=r"^path"):
        scene.save(str(tmp_path / "a\0b.json"))
    # A symlink at the path is replaced by the file; its target is left alone.
    target = tmp_path / "target.json"
    target.write_text("keep")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    scene.save(link)
    assert target.read_text() == "keep" and not link.is_symlink()
    assert ck.Scene.load(link).names == scene.names
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fifo", "link.json", "target.json"]


_HEAD = '{"format": "cukekin-scene", "version": 1, "obstacles": '


@pytest.mark.parametrize(
    ("text", "argument"),
    [
        ("not json", "text"),
        ('{"format": "other"}', "text"),
        ('{"format": "cukekin-scene", "version": 2, "obstacles": []}', "text"),
        (_HEAD + '[{"kind": "cone"}]}', "obstacles[0].kind"),
        (_HEAD + '[{"kind": "sphere", "name": "a"}]}', "obstacles[0]"),
        (_HEAD + '[{"kind": "sphere", "name": "a", "center": [0, 0, 0], "radius": -1}]}', "radius"),
    ],
)
def test_bad_json(text: str, argument: str) -> None:
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.Scene.from_json(text)
    assert info.value.argument == argument


def test_unreadable_file(tmp_path: Path) -> None:
    with pytest.raises(ck.InvalidArgumentError, match="path"):
        ck.Scene.load(tmp_path / "missing.json")


@pytest.mark.parametrize("version", ["true", "1.0"])
def test_a_version_that_only_equals_1_is_refused(version: str) -> None:
    # Python's True == 1 and 1.0 == 1: "version": true was read as version 1.
    text = f'{{"format": "cukekin-scene", "version": {version}, "obstacles": []}}'
    with pytest.raises(ck.InvalidArgumentError, match=r"^text: expected version 1"):
        ck.Scene.from_json(text)


@pytest.mark.parametrize(
    ("obstacles", "key"),
    [
        (
            '[{"kind": "sphere", "name": "a", "center": [0, 0, 0], "radius": 0.1, "radius": 2}]',
            "radius",
        ),
        (
            '[], "obstacles": [{"kind": "sphere", "name": "a", "center": [0, 0, 0], "radius": 1}]',
            "obstacles",
        ),
    ],
)
def test_a_repeated_key_is_refused_naming_it(obstacles: str, key: str) -> None:
    # json keeps the last of a repeated key silently: a sphere's radius read as 2, not 0.1.
    text = f'{{"format": "cukekin-scene", "version": 1, "obstacles": {obstacles}}}'
    with pytest.raises(ck.InvalidArgumentError, match=rf"^text: .*repeated keys.*'{key}' twice"):
        ck.Scene.from_json(text)


@pytest.mark.parametrize(
    "add",
    [
        lambda s: s.add_sphere((0.5, 0.0, 0.5), 20),
        lambda s: s.add_capsule((0, 0, 0), (0, 0, 1), 15.0),
        lambda s: s.add_points([[0.5, 0.0, 0.5]], 30.0),
    ],
)
def test_a_radius_in_millimetres_is_refused_as_a_unit_slip(add: object) -> None:
    # add_sphere(c, 20) was a 20 m ball; CucumberArm(l4=200) was already refused.
    with pytest.raises(ck.InvalidArgumentError, match=r"^radius: .*metres.*in mm, pass 0\.0"):
        add(ck.Scene())  # type: ignore[operator]


def test_big_boxes_and_long_capsules_stay_allowed() -> None:
    scene = ck.Scene()
    scene.add_box((0.0, 0.0, -0.05), (40.0, 40.0, 0.1), name="floor")
    scene.add_capsule((0.0, -25.0, 1.5), (0.0, 25.0, 1.5), 0.003, name="wire")
    scene.add_sphere((0.5, 0.0, 0.5), 10.0, name="dome")
    assert len(scene) == 3


def test_point_clouds_are_capped_by_name() -> None:
    cap = ck.MAX_SCENE_POINTS
    with pytest.raises(
        ck.InvalidArgumentError, match=rf"^points: .*{cap} points \(MAX_SCENE_POINTS\)"
    ):
        ck.Scene().add_points(np.zeros((cap + 1, 3)), 0.01)
    scene = ck.Scene()
    scene.add_points(np.zeros((cap // 2 + 1, 3)), 0.01, name="a")
    with pytest.raises(ck.InvalidArgumentError, match=r"MAX_SCENE_POINTS.*together") as info:
        scene.add_points(np.zeros((cap // 2 + 1, 3)), 0.01, name="b")
    assert "'b'" in str(info.value) and scene.names == ("a",)


def test_a_scene_file_of_too_many_points_is_refused_before_reading_them() -> None:
    cloud = {"kind": "points", "name": "c", "radius": 0.01, "points": [[0, 0, 0]] * 500_001}
    text = json.dumps({"format": "cukekin-scene", "version": 1, "obstacles": [cloud]})
    with pytest.raises(
        ck.InvalidArgumentError, match=r"^obstacles\[0\]\.points: .*MAX_SCENE_POINTS"
    ):
        ck.Scene.from_json(text)
