"""Scene.add_mesh and its file: what coal's loader reads, what is refused, JSON by path."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck
from cukekin.collision._meshes import MAX_MESH_BYTES, MAX_MESH_TRIANGLES

# A tetrahedron [mm]: 4 vertices, 4 triangles.
_VERTICES = np.array([[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [0.0, 50.0, 0.0], [0.0, 0.0, 20.0]])
_TRIANGLES = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def write_stl(path: Path, vertices: np.ndarray, triangles: np.ndarray) -> Path:
    """An ASCII STL of the triangles."""
    lines = ["solid test"]
    for a, b, c in triangles:
        lines += ["facet normal 0 0 0", "outer loop"]
        lines += [f"vertex {x:.17g} {y:.17g} {z:.17g}" for x, y, z in vertices[[a, b, c]]]
        lines += ["endloop", "endfacet"]
    path.write_text("\n".join([*lines, "endsolid test", ""]))
    return path


def _sorted_triangles(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """The triangles as sorted rows of their corners (independent of vertex order)."""
    corners = vertices[triangles]  # (T, 3, 3)
    rows = np.sort(corners.reshape(len(triangles), 9).round(9), axis=1)
    return rows[np.lexsort(rows.T[::-1])]


@pytest.mark.parametrize("suffix", ["stl", "obj"])
def test_a_file_is_read_scaled_and_placed(tmp_path: Path, suffix: str) -> None:
    if suffix == "stl":
        path = write_stl(tmp_path / "tet.stl", _VERTICES, _TRIANGLES)
    else:
        path = tmp_path / "tet.obj"
        text = [f"v {x} {y} {z}" for x, y, z in _VERTICES]
        text += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in _TRIANGLES]
        path.write_text("\n".join(text) + "\n")
    pose = np.eye(4)
    pose[:3, :3] = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    pose[:3, 3] = (0.5, 0.1, 0.3)
    scene = ck.Scene()
    assert scene.add_mesh(path, scale=1e-3, pose=pose) == "mesh1"
    mesh = scene["mesh1"]
    assert isinstance(mesh, ck.MeshObstacle) and mesh.kind == "mesh"
    assert mesh.path == str(path) and mesh.scale == (1e-3, 1e-3, 1e-3)
    assert mesh.triangles.shape == (4, 3) and not mesh.vertices.flags.writeable
    assert not mesh.triangles.flags.writeable
    expected = _sorted_triangles(_VERTICES * 1e-3, _TRIANGLES)
    np.testing.assert_allclose(_sorted_triangles(mesh.vertices, mesh.triangles), expected)
    np.testing.assert_allclose(mesh.transform_mesh_to_base, pose)
    np.testing.assert_allclose(mesh.vertices_in_base.min(axis=0), (0.45, 0.1, 0.3), atol=1e-12)


def test_a_relative_path_is_taken_from_the_working_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    write_stl(tmp_path / "tet.stl", _VERTICES, _TRIANGLES)
    monkeypatch.chdir(tmp_path)
    scene = ck.Scene()
    scene.add_mesh("tet.stl", name="pot")
    assert scene["pot"].path == str(tmp_path / "tet.stl")  # type: ignore[union-attr]


def _refused(tmp_path: Path, case: str) -> Path:
    path = tmp_path / f"{case}.stl"
    if case == "empty":
        path.write_bytes(b"")
    elif case == "garbage":
        path.write_text("this is no mesh\n")
    elif case == "no-triangles":
        path.write_text("solid t\nendsolid t\n")
    elif case == "nan":
        vertices = _VERTICES.copy()
        vertices[1, 0] = np.nan
        write_stl(path, vertices, _TRIANGLES)
    elif case == "folder":
        path.mkdir()
    elif case == "too-large":
        with path.open("wb") as stream:  # sparse: costs no disk
            stream.truncate(MAX_MESH_BYTES + 1)
    return path


@pytest.mark.parametrize(
    ("case", "reason"),
    [
        ("missing", "does not exist"),
        ("empty", "empty"),
        ("garbage", "assimp"),
        ("no-triangles", "assimp|no triangles"),
        ("nan", "non-finite"),
        ("folder", "not a regular file"),
        ("too-large", f"{MAX_MESH_BYTES}"),
    ],
)
def test_a_bad_file_is_refused_naming_it(tmp_path: Path, case: str, reason: str) -> None:
    path = _refused(tmp_path, case)
    scene = ck.Scene()
    with pytest.raises(ck.CukekinError, match=reason) as info:
        scene.add_mesh(path)
    assert str(path) in str(info.value)
    assert len(scene) == 0


def test_too_many_triangles_are_refused_before_loading(tmp_path: Path) -> None:
    # A binary STL of MAX_MESH_TRIANGLES + 1 copies of one triangle (10 MB): its header
    # says so, and it is refused before assimp reads it.
    count = MAX_MESH_TRIANGLES + 1
    record = np.zeros(1, dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    record["v"] = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    path = tmp_path / "huge.stl"
    with path.open("wb") as stream:
        stream.write(b"\0" * 80 + np.uint32(count).tobytes())
        stream.write(np.repeat(record, count).tobytes())
    with pytest.raises(ck.CukekinError, match=f"{count} triangles") as info:
        ck.Scene().add_mesh(path)
    assert str(path) in str(info.value)


def test_too_many_triangles_are_refused_after_loading(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Any format: the loaded mesh's count (the cap lowered to 2 for two quads: 4 triangles,
    # which the count of face lines before loading lets through).
    monkeypatch.setattr("cukekin.collision._meshes.MAX_MESH_TRIANGLES", 2)
    path = tmp_path / "quads.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nf 1 2 3 4\nf 1 2 5 4\n")
    with pytest.raises(ck.CukekinError, match="4 triangles, more than the 2") as info:
        ck.Scene().add_mesh(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize(
    ("lines", "what"), [("f 1 2 3\n" * 11, "10 faces"), ("v 0 0 0\n" * 31, "30 vertices")]
)
def test_text_meshes_with_too_many_lines_are_refused_before_loading(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, lines: str, what: str
) -> None:
    # assimp's OBJ parser holds many times the bytes of the face lines it reads.
    monkeypatch.setattr("cukekin.collision._meshes.MAX_MESH_TRIANGLES", 10)
    path = tmp_path / "many.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n" + lines)
    with pytest.raises(ck.CukekinError, match=f"more than {what}"):
        ck.Scene().add_mesh(path)
    stl = tmp_path / "many.stl"
    corners = "vertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
    facet = f"facet normal 0 0 1\nouter loop\n{corners}endloop\nendfacet\n"
    stl.write_text("solid s\n" + facet * 11 + "endsolid s\n")
    with pytest.raises(ck.CukekinError, match="more than 10 faces"):
        ck.Scene().add_mesh(stl)


@pytest.mark.parametrize(
    ("keywords", "argument"),
    [
        ({"scale": 0.0}, "scale"),
        ({"scale": (1.0, np.nan, 1.0)}, "scale"),
        ({"scale": (1.0, 1.0)}, "scale"),
        ({"pose": np.diag([1.0, 1.0, -1.0, 1.0])}, "pose"),
        ({"pose": np.eye(3)}, "pose"),
        ({"name": " pot"}, "name"),
    ],
)
def test_bad_arguments_name_them(
    tmp_path: Path, keywords: dict[str, object], argument: str
) -> None:
    path = write_stl(tmp_path / "tet.stl", _VERTICES, _TRIANGLES)
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.Scene().add_mesh(path, **keywords)  # type: ignore[arg-type]
    assert info.value.argument == argument


@pytest.mark.parametrize("path", [3, b"tet.stl", "a\0b.stl", ""])
def test_a_path_that_is_no_path(path: object) -> None:
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.Scene().add_mesh(path)  # type: ignore[arg-type]
    assert info.value.argument == "path"


def test_arrays(tmp_path: Path) -> None:
    scene = ck.Scene()
    name = scene.add_mesh_arrays(_VERTICES * 1e-3, _TRIANGLES, name="leaf")
    mesh = scene[name]
    assert isinstance(mesh, ck.MeshObstacle) and mesh.path is None
    back = ck.Scene.from_json(scene.to_json())["leaf"]
    assert isinstance(back, ck.MeshObstacle) and back.path is None
    np.testing.assert_array_equal(back.vertices, mesh.vertices)
    np.testing.assert_array_equal(back.triangles, mesh.triangles)
    bad: list[tuple[object, object, str]] = [
        (_VERTICES[:2], _TRIANGLES[:1] % 2, "vertices"),
        (np.full((4, 3), np.nan), _TRIANGLES, "vertices"),
        (_VERTICES, _TRIANGLES + 1, "triangles"),
        (_VERTICES, _TRIANGLES * 1.0, "triangles"),
        (_VERTICES, [[0, 1, 2], [0, 1]], "triangles"),
        (_VERTICES, np.zeros((0, 3), dtype=int), "triangles"),
    ]
    for vertices, triangles, argument in bad:
        with pytest.raises(ck.CukekinError) as info:
            scene.add_mesh_arrays(vertices, triangles)  # type: ignore[arg-type]
        assert info.value.argument == argument  # type: ignore[attr-defined]


def test_json_keeps_the_path_and_reads_the_file_again(tmp_path: Path) -> None:
    folder = tmp_path / "scenes"
    (folder / "meshes").mkdir(parents=True)
    inside = write_stl(folder / "meshes" / "tet.stl", _VERTICES, _TRIANGLES)
    outside = write_stl(tmp_path / "other.stl", _VERTICES, _TRIANGLES)
    pose = np.eye(4)
    pose[:3, 3] = (0.6, 0.0, 0.4)
    scene = ck.Scene()
    scene.add_mesh(inside, scale=(1e-3, 2e-3, 1e-3), pose=pose, name="pot")
    scene.add_mesh(outside, scale=1e-3, name="crate")
    scene.add_sphere((0.5, 0.0, 0.5), 0.05, name="fruit")
    item = json.loads(scene.to_json())["obstacles"][0]
    assert item == {
        "kind": "mesh",
        "name": "pot",
        "pose": list(pose.reshape(-1)),
        "path": str(inside),
        "scale": [1e-3, 2e-3, 1e-3],
    }
    saved = folder / "scene.json"
    scene.save(saved)
    items = json.loads(saved.read_text())["obstacles"]
    assert items[0]["path"] == os.path.join("meshes", "tet.stl")  # relative to the JSON's folder
    assert items[1]["path"] == str(outside)
    with pytest.raises(ck.InvalidArgumentError, match=r"obstacles\[1\]\.path.*allow_outside"):
        ck.Scene.load(saved)  # the crate's file is outside the scene's folder
    back = ck.Scene.load(saved, allow_outside=True)
    assert back.names == ("pot", "crate", "fruit")
    for name in ("pot", "crate"):
        a, b = back[name], scene[name]
        assert isinstance(a, ck.MeshObstacle) and isinstance(b, ck.MeshObstacle)
        assert (a.path, a.scale, a.pose) == (b.path, b.scale, b.pose)
        np.testing.assert_array_equal(a.vertices, b.vertices)
    # from_json takes a relative path from `folder` (default: the working folder)
    text = saved.read_text()
    back = ck.Scene.from_json(text, folder=folder, allow_outside=True)
    assert back["pot"].path == str(inside)  # type: ignore[union-attr]
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.Scene.from_json(text, folder=3)  # type: ignore[arg-type]
    assert info.value.argument == "folder"


def test_a_mesh_file_missing_on_load_is_a_clear_error(tmp_path: Path) -> None:
    path = write_stl(tmp_path / "tet.stl", _VERTICES, _TRIANGLES)
    scene = ck.Scene()
    scene.add_mesh(path, name="pot")
    saved = tmp_path / "scene.json"
    scene.save(saved)
    path.unlink()
    with pytest.raises(ck.CukekinError, match=r"obstacles\[0\] \('pot'\)") as info:
        ck.Scene.load(saved)
    assert str(path) in str(info.value)
    head = '{"format": "cukekin-scene", "version": 1, "obstacles": '
    bad = head + '[{"kind": "mesh", "name": "pot", "path": "tet.stl", "radius": 1}]}'
    with pytest.raises(ck.InvalidArgumentError) as invalid:
        ck.Scene.from_json(bad)
    assert invalid.value.argument == "obstacles[0]"


def test_a_byte_order_mark_is_skipped(tmp_path: Path) -> None:
    scene = ck.Scene()
    scene.add_sphere((0.5, 0.0, 0.5), 0.05, name="fruit")
    path = tmp_path / "scene.json"
    path.write_text(scene.to_json(), encoding="utf-8-sig")  # as a Windows editor saves it
    assert path.read_bytes().startswith(b"\xef\xbb\xbf")
    assert ck.Scene.load(path).names == ("fruit",)
    assert ck.Scene.from_json("\ufeff" + scene.to_json()).names == ("fruit",)


def test_an_obj_whose_material_file_is_a_fifo_is_refused(tmp_path: Path) -> None:
    # assimp opened the FIFO named by mtllib and blocked forever (Ctrl-C could not stop it).
    os.mkfifo(tmp_path / "pipe")
    mesh = tmp_path / "m.obj"
    mesh.write_text("mtllib pipe\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    code = (
        "import sys, cukekin as ck\n"
        "try:\n    ck.Scene().add_mesh(sys.argv[1])\n"
        "except ck.CukekinError as e:\n    print(e)\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", code, str(mesh)], capture_output=True, text=True, timeout=30
    )
    assert "not a regular file" in run.stdout and "pipe" in run.stdout, run.stderr
