"""Hostile mesh files: what a mesh names is opened only through our checks, within the caps.

Each case that hung or ate gigabytes before runs in a child process with a timeout.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck
from cukekin.collision._meshes import MAX_MESH_BYTES
from tests.robots import robot_file

_TET_OBJ = "v 0 0 0\nv 0.1 0 0\nv 0 0.05 0\nv 0 0 0.02\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"


def _child(script: str, timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    """Run ``script`` in a fresh interpreter; a hang fails the test instead of stalling it."""
    try:
        return subprocess.run(
            [sys.executable, "-c", textwrap.dedent(script)],
            capture_output=True,
            text=True,
            timeout=timeout,
            cwd=Path(__file__).parents[1],
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"the child did not finish within {timeout} s (a hang)")


def _add_mesh_in_child(path: Path) -> str:
    """What ``Scene.add_mesh(path)`` raised in a child (its message), or 'loaded'."""
    result = _child(
        f"""
        import cukekin as ck
        try:
            ck.Scene().add_mesh({str(path)!r})
        except ck.CukekinError as exc:
            print("refused:", exc)
        else:
            print("loaded")
        """
    )
    assert result.returncode == 0, result.stderr
    return result.stdout.strip()


def _gltf(path: Path, uri: str) -> Path:
    document = {
        "asset": {"version": "2.0"},
        "buffers": [{"uri": uri, "byteLength": 36}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
        "accessors": [
            {
                "bufferView": 0,
                "componentType": 5126,
                "count": 3,
                "type": "VEC3",
                "min": [0, 0, 0],
                "max": [1, 1, 0],
            }
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0,
    }
    path.write_text(json.dumps(document))
    return path


def test_a_gltf_whose_buffer_is_a_fifo_is_refused_not_waited_on(tmp_path: Path) -> None:
    os.mkfifo(tmp_path / "fifo.bin")
    message = _add_mesh_in_child(_gltf(tmp_path / "leaf.gltf", "fifo.bin"))
    assert message.startswith("refused:") and "leaf.gltf" in message
    assert "dae, obj, stl" in message  # the formats read, named


def test_an_x3d_whose_inline_is_a_fifo_is_refused(tmp_path: Path) -> None:
    os.mkfifo(tmp_path / "part.x3d")
    scene = tmp_path / "scene.x3d"
    scene.write_text(
        '<?xml version="1.0"?><X3D><Scene><Inline url=\'"part.x3d"\'/></Scene></X3D>\n'
    )
    message = _add_mesh_in_child(scene)
    assert message.startswith("refused:") and "scene.x3d" in message


def test_a_3mf_zip_is_refused_before_it_inflates(tmp_path: Path) -> None:
    import zipfile

    path = tmp_path / "pot.3mf"
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("3D/3dmodel.model", b"<model>" + b" " * 10_000_000 + b"</model>")
    with pytest.raises(ck.CukekinError, match=r"pot\.3mf.*formats read are dae, obj, stl"):
        ck.Scene().add_mesh(path)


def test_an_obj_whose_material_file_is_huge_and_sparse_is_refused(tmp_path: Path) -> None:
    # A 70-byte OBJ whose mtllib names a 3 GB sparse file: assimp read all of it (3.3 GB).
    with (tmp_path / "big.mtl").open("wb") as stream:
        stream.truncate(3 * 1024**3)
    obj = tmp_path / "tet.obj"
    obj.write_text("mtllib big.mtl\n" + _TET_OBJ)
    message = _add_mesh_in_child(obj)
    assert message.startswith("refused:") and "big.mtl" in message, message
    assert f"{MAX_MESH_BYTES} (MAX_MESH_BYTES)" in message


def test_the_bytes_of_every_file_read_count_together(tmp_path: Path) -> None:
    # Each file under the cap, both together over it.
    half = MAX_MESH_BYTES // 2 + 1
    obj = tmp_path / "tet.obj"
    obj.write_text("mtllib a.mtl\n" + _TET_OBJ + "#" * (half - len(_TET_OBJ)) + "\n")
    (tmp_path / "a.mtl").write_text("newmtl a\n" + "#" * half + "\n")
    with pytest.raises(ck.CukekinError, match=r"a\.mtl.*with the .* files read before"):
        ck.Scene().add_mesh(obj)


@pytest.mark.parametrize("target", ["fifo", "zero", "folder"])
def test_an_obj_material_that_is_not_a_regular_file_is_refused(tmp_path: Path, target: str) -> None:
    if target == "fifo":
        os.mkfifo(tmp_path / "fifo.mtl")
        name = "fifo.mtl"
    elif target == "folder":
        (tmp_path / "dir.mtl").mkdir()
        name = "dir.mtl"
    else:  # a link to a device that never ends
        (tmp_path / "zero.mtl").symlink_to("/dev/zero")
        name = "zero.mtl"
    obj = tmp_path / "tet.obj"
    obj.write_text(f"mtllib {name}\n" + _TET_OBJ)
    message = _add_mesh_in_child(obj)
    assert message.startswith("refused:") and "not a regular file" in message, message


def test_a_missing_material_file_is_no_error(tmp_path: Path) -> None:
    obj = tmp_path / "tet.obj"
    obj.write_text("mtllib gone.mtl\n" + _TET_OBJ)
    ck.Scene().add_mesh(obj)


def test_a_mesh_name_that_links_to_a_fifo_is_refused(tmp_path: Path) -> None:
    os.mkfifo(tmp_path / "fifo")
    (tmp_path / "pot.stl").symlink_to(tmp_path / "fifo")
    message = _add_mesh_in_child(tmp_path / "pot.stl")
    assert message.startswith("refused:") and "not a regular file" in message


def test_an_arm_mesh_whose_material_is_a_fifo_is_refused(tmp_path: Path) -> None:
    # Pinocchio's loader read the arm's meshes with assimp's own file access.
    os.mkfifo(tmp_path / "fifo.mtl")
    (tmp_path / "link.obj").write_text("mtllib fifo.mtl\n" + _TET_OBJ)
    (tmp_path / "leaf.gltf").write_text("{}")
    for mesh in ("link.obj", "leaf.gltf"):
        urdf = tmp_path / f"arm_{mesh}.urdf"
        urdf.write_text(
            f"""<robot name="r"><link name="base"/><link name="l1"><collision><geometry>
            <mesh filename="{mesh}"/></geometry></collision></link>
            <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
            <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
            </robot>"""
        )
        result = _child(
            f"""
            import cukekin as ck
            arm = ck.Arm.from_urdf({str(urdf)!r}, "l1")
            try:
                ck.CollisionChecker(arm, ck.Scene(), package_dirs=[{str(tmp_path)!r}])
            except ck.CukekinError as exc:
                print("refused:", exc)
            """
        )
        assert result.stdout.startswith("refused:"), result.stdout + result.stderr
        assert "link 'l1'" in result.stdout and mesh in result.stdout


def test_instances_of_one_mesh_count_toward_the_triangle_cap(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # One 4-triangle mesh instanced by 5 nodes: 20 triangles once placed.
    monkeypatch.setattr("cukekin.collision._meshes.MAX_MESH_TRIANGLES", 10)
    nodes = "".join(
        f'<node id="n{k}"><translate>{k} 0 0</translate><instance_geometry url="#tet"/></node>'
        for k in range(5)
    )
    path = tmp_path / "many.dae"
    path.write_text(
        '<?xml version="1.0"?><COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" '
        'version="1.4.1"><asset><unit meter="1"/><up_axis>Z_UP</up_axis></asset>'
        '<library_geometries><geometry id="tet"><mesh><source id="p">'
        '<float_array id="pa" count="12">0 0 0 1 0 0 0 1 0 0 0 1</float_array>'
        '<technique_common><accessor source="#pa" count="4" stride="3">'
        '<param name="X" type="float"/><param name="Y" type="float"/>'
        '<param name="Z" type="float"/></accessor></technique_common></source>'
        '<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>'
        '<triangles count="4"><input semantic="VERTEX" source="#v" offset="0"/>'
        "<p>0 2 1 0 1 3 0 3 2 1 2 3</p></triangles></mesh></geometry></library_geometries>"
        f'<library_visual_scenes><visual_scene id="s">{nodes}</visual_scene>'
        '</library_visual_scenes><scene><instance_visual_scene url="#s"/></scene></COLLADA>'
    )
    with pytest.raises(ck.CukekinError, match="20 triangles, more than the 10"):
        ck.Scene().add_mesh(path)


@pytest.mark.parametrize(
    "suffix",
    [
        "ur_description/meshes/ur5/collision/forearm.stl",
        "ur_description/meshes/ur5/visual/forearm.dae",
        "panda_description/meshes/collision/link4.stl",
    ],
)
def test_the_triangles_are_coal_loaders(suffix: str) -> None:
    import coal  # type: ignore[import-untyped]

    from cukekin.collision._mesh_file import read_mesh

    path = robot_file(suffix)
    vertices, triangles = read_mesh(path, (0.5, 1.0, 2.0), "the mesh file {path}")
    reference = coal.MeshLoader().load(str(path), np.array([0.5, 1.0, 2.0]))
    expected = np.array(reference.vertices(), dtype=np.float64).reshape(-1, 3)
    np.testing.assert_array_equal(vertices, expected)
    rows = [reference.tri_indices(k) for k in range(reference.num_tris)]
    np.testing.assert_array_equal(triangles, [[t[0], t[1], t[2]] for t in rows])


def test_an_obj_with_materials_reads_as_coal_reads_it(tmp_path: Path) -> None:
    import coal

    (tmp_path / "m.mtl").write_text("newmtl red\nKd 1 0 0\n")
    obj = tmp_path / "tet.obj"
    obj.write_text("mtllib m.mtl\nusemtl red\n" + _TET_OBJ)
    scene = ck.Scene()
    scene.add_mesh(obj, name="tet")
    reference = coal.MeshLoader().load(str(obj))
    expected = np.array(reference.vertices(), dtype=np.float64).reshape(-1, 3)
    np.testing.assert_array_equal(scene["tet"].vertices, expected)  # type: ignore[union-attr]


# --- Scene files: where their meshes may be, and what the messages say ----------------


def _scene_file(folder: Path, mesh_path: str) -> Path:
    path = folder / "row.json"
    item = {"kind": "mesh", "name": "pot", "path": mesh_path}
    path.write_text(json.dumps({"format": "cukekin-scene", "version": 1, "obstacles": [item]}))
    return path


@pytest.mark.parametrize("where", ["parent", "absolute", "link"])
def test_a_scene_file_mesh_outside_its_folder_is_refused_unless_allowed(
    tmp_path: Path, where: str
) -> None:
    (tmp_path / "pot.obj").write_text(_TET_OBJ)
    folder = tmp_path / "scenes"
    folder.mkdir()
    name = {"parent": "../pot.obj", "absolute": str(tmp_path / "pot.obj"), "link": "in.obj"}[where]
    if where == "link":
        (folder / "in.obj").symlink_to(tmp_path / "pot.obj")
    path = _scene_file(folder, name)
    with pytest.raises(ck.InvalidArgumentError, match=r"^obstacles\[0\]\.path: .*allow_outside"):
        ck.Scene.load(path)
    assert ck.Scene.load(path, allow_outside=True)["pot"].kind == "mesh"


def test_a_scene_file_mesh_inside_its_folder_is_read(tmp_path: Path) -> None:
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "pot.obj").write_text(_TET_OBJ)
    assert ck.Scene.load(_scene_file(tmp_path, "meshes/pot.obj"))["pot"].kind == "mesh"


def test_a_missing_mesh_is_told_from_an_unreadable_one(tmp_path: Path) -> None:
    with pytest.raises(ck.CukekinError, match="does not exist") as info:
        ck.Scene().add_mesh(tmp_path / "gone.stl")
    assert "gone.stl" in str(info.value)
    (tmp_path / "file").write_text("x")
    with pytest.raises(ck.CukekinError, match="does not exist"):
        ck.Scene().add_mesh(tmp_path / "file" / "below.stl")  # a file as a folder
    if os.geteuid() != 0:  # root reads anything
        locked = tmp_path / "locked.obj"
        locked.write_text(_TET_OBJ)
        locked.chmod(0)
        with pytest.raises(ck.CukekinError, match="exists but cannot be read"):
            ck.Scene().add_mesh(locked)


@pytest.mark.parametrize("scale", [1e-300, 0.0, 1e-7, 2e3, 1e300, (1.0, 1e-300, 1.0)])
def test_a_scale_outside_a_sane_range_is_refused_naming_it(tmp_path: Path, scale: object) -> None:
    (tmp_path / "pot.obj").write_text(_TET_OBJ)
    with pytest.raises(ck.InvalidArgumentError, match=r"^scale: .*1e-06 .*1000"):
        ck.Scene().add_mesh(tmp_path / "pot.obj", scale=scale)  # type: ignore[arg-type]


def test_a_mesh_from_arrays_never_keeps_a_scale_it_did_not_apply() -> None:
    item = {
        "kind": "mesh",
        "name": "tri",
        "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
        "triangles": [[0, 1, 2]],
        "scale": [0.001, 0.001, 0.001],
    }
    text = json.dumps({"format": "cukekin-scene", "version": 1, "obstacles": [item]})
    with pytest.raises(
        ck.InvalidArgumentError, match=r"^scale: expected \(1, 1, 1\) for a mesh from arrays"
    ):
        ck.Scene.from_json(text)
    with pytest.raises(ck.InvalidArgumentError, match=r"^scale: "):
        ck.MeshObstacle("tri", np.eye(3), np.array([[0, 1, 2]]), scale=(2.0, 2.0, 2.0))


def test_the_viewer_reads_no_coordinate_beyond_a_scene_s() -> None:
    from cukekin.view._shapes import read_scene

    for obstacle in (
        {"center": [1e308, 0, 0], "radius": 0.1},
        {"center": [0, 0, 0], "size": [1e308, 1, 1]},
        {"points": [[0, 0, 1e7]], "radius": 0.01},
        {"p0": [0, 0, 0], "p1": [0, 0, 1e300], "radius": 0.01},
        {"vertices": [[0, 0, 0], [1e9, 0, 0], [0, 1, 0]], "triangles": [[0, 1, 2]]},
    ):
        with pytest.raises(ck.InvalidArgumentError, match=r"scene\[0\].*1e\+06 m"):
            read_scene([obstacle])
    with pytest.raises(ck.InvalidArgumentError, match="targets"):
        read_scene([], targets=[[0, 0, 1e308]])
    shapes, _ = read_scene([{"center": [1e6, 0, 0], "radius": 0.1}])
    assert shapes[0].kind == "sphere"


def test_a_file_name_that_is_not_utf8_is_read(tmp_path: Path) -> None:
    # Its str holds a surrogate: the core gets the bytes (a nanobind TypeError leaked).
    name = os.fsdecode(b"pot\xff.obj")
    (tmp_path / name).write_text(_TET_OBJ)
    scene = ck.Scene()
    scene.add_mesh(tmp_path / name, name="pot")
    assert scene["pot"].kind == "mesh"
    with pytest.raises(ck.CukekinError, match="could not be read"):
        (tmp_path / os.fsdecode(b"bad\xfe.stl")).write_text("solid x\nfacet\n")
        ck.Scene().add_mesh(tmp_path / os.fsdecode(b"bad\xfe.stl"))


def test_the_viewer_reads_an_arm_s_visual_meshes_through_the_same_checks(
    tmp_path: Path,
) -> None:
    # Pinocchio's loader opened a visual mesh's files itself: a FIFO hung the viewer.
    os.mkfifo(tmp_path / "fifo.mtl")
    (tmp_path / "bad.obj").write_text("mtllib fifo.mtl\n" + _TET_OBJ)
    (tmp_path / "good.obj").write_text(_TET_OBJ)
    for mesh, drawn in (("bad.obj", "skeleton"), ("good.obj", "mesh")):
        urdf = tmp_path / f"arm_{mesh}.urdf"
        urdf.write_text(
            f"""<robot name="r"><link name="base"/><link name="l1"><visual><geometry>
            <mesh filename="{mesh}" scale="2 2 2"/></geometry></visual></link>
            <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
            <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
            </robot>"""
        )
        result = _child(
            f"""
            import cukekin as ck
            from cukekin.view._arm_geometry import ArmGeometry
            geometry = ArmGeometry(ck.Arm.from_urdf({str(urdf)!r}, "l1"), [{str(tmp_path)!r}])
            part = geometry.parts[0]
            print("mesh" if geometry._visual is not None else "skeleton", part.vertices.max())
            """
        )
        assert result.returncode == 0, result.stderr
        assert result.stdout.split()[0] == drawn, result.stdout
        if drawn == "mesh":
            assert float(result.stdout.split()[1]) == pytest.approx(0.2)  # the scale applied


@pytest.mark.parametrize("case", ["gltf-fifo", "outside"])
def test_the_cli_refuses_a_hostile_scene_file_at_once(tmp_path: Path, case: str) -> None:
    # `cukekin plan --scene` on a glTF whose buffer is a FIFO blocked for ever.
    folder = tmp_path / "scene"
    folder.mkdir()
    if case == "gltf-fifo":
        os.mkfifo(folder / "fifo.bin")
        _gltf(folder / "leaf.gltf", "fifo.bin")
        path = _scene_file(folder, "leaf.gltf")
    else:
        (tmp_path / "pot.obj").write_text(_TET_OBJ)
        path = _scene_file(folder, "../pot.obj")
    move = ["--start", "0", "60", "-80", "20", "--goal", "-20", "60", "-80", "20"]
    try:
        result = subprocess.run(
            [sys.executable, "-m", "cukekin", "plan", "--scene", str(path), *move],
            capture_output=True,
            text=True,
            timeout=60,
        )
    except subprocess.TimeoutExpired:
        pytest.fail("cukekin plan --scene hung")
    assert result.returncode == 2, result.stdout + result.stderr
    assert "--scene" in result.stderr
    assert ("formats read" if case == "gltf-fifo" else "allow_outside") in result.stderr


_TRIANGLE_DAE_HEAD = (
    '<?xml version="1.0"?><COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" '
    'version="1.4.1"><asset><unit meter="1"/><up_axis>Z_UP</up_axis></asset>'
    '<library_geometries><geometry id="g"><mesh><source id="p">'
    '<float_array id="pa" count="9">0 0 0 1 0 0 0 1 0</float_array>'
    '<technique_common><accessor source="#pa" count="3" stride="3">'
    '<param name="X" type="float"/><param name="Y" type="float"/>'
    '<param name="Z" type="float"/></accessor></technique_common></source>'
    '<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>'
    '<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/>'
    "<p>0 1 2</p></triangles></mesh></geometry></library_geometries>"
)


def _dae(path: Path, library: str, scene: str) -> Path:
    path.write_text(
        f"{_TRIANGLE_DAE_HEAD}<library_nodes>{library}</library_nodes>"
        f'<library_visual_scenes><visual_scene id="s">{scene}</visual_scene>'
        '</library_visual_scenes><scene><instance_visual_scene url="#s"/></scene></COLLADA>'
    )
    return path


def _add_mesh_in_small_child(path: Path) -> str:
    """``_add_mesh_in_child`` within 2 GB of address space: a bomb fails, not the machine."""
    result = _child(
        f"""
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (2_000_000_000, 2_000_000_000))
        import cukekin as ck
        try:
            ck.Scene().add_mesh({str(path)!r})
        except ck.CukekinError as exc:
            print("refused:", exc)
        else:
            print("loaded")
        """
    )
    assert result.returncode == 0, f"the child died ({result.returncode}): {result.stderr[-2000:]}"
    return result.stdout.strip()


@pytest.mark.parametrize(
    ("library", "scene"),
    [
        ('<node id="a"><instance_node url="#a"/><instance_geometry url="#g"/></node>', "a"),
        (
            '<node id="a"><instance_node url="#b"/><instance_geometry url="#g"/></node>'
            '<node id="b"><instance_node url="#a"/></node>',
            "a",
        ),
    ],
    ids=["itself", "two"],
)
def test_collada_nodes_instancing_in_a_cycle_are_refused_not_a_crash(
    tmp_path: Path, library: str, scene: str
) -> None:
    # Before: assimp recursed for ever and the interpreter died of a segmentation fault.
    path = _dae(tmp_path / "m.dae", library, f'<node id="r"><instance_node url="#{scene}"/></node>')
    out = _add_mesh_in_small_child(path)
    assert out.startswith("refused:") and "cycle" in out and "m.dae" in out, out


def test_collada_nodes_nested_too_deeply_are_refused_not_a_crash(tmp_path: Path) -> None:
    depth = 100_000  # before: a segmentation fault in assimp's recursion
    nested = "<node>" * depth + '<instance_geometry url="#g"/>' + "</node>" * depth
    out = _add_mesh_in_small_child(_dae(tmp_path / "m.dae", "", nested))
    assert out.startswith("refused:") and "MAX_COLLADA_DEPTH" in out, out


def test_a_collada_instance_chain_deeper_than_the_cap_is_refused(tmp_path: Path) -> None:
    chain = "".join(f'<node id="n{k}"><instance_node url="#n{k + 1}"/></node>' for k in range(5000))
    library = chain + '<node id="n5000"><instance_geometry url="#g"/></node>'
    out = _add_mesh_in_small_child(
        _dae(tmp_path / "m.dae", library, '<node id="r"><instance_node url="#n0"/></node>')
    )
    assert out.startswith("refused:") and "MAX_COLLADA_DEPTH" in out, out


def test_a_collada_instance_bomb_is_refused_before_assimp_builds_it(tmp_path: Path) -> None:
    # 3.6 KB asking for 10**10 nodes: before, std::bad_alloc at the address-space limit.
    library = "".join(
        f'<node id="n{k}">' + f'<instance_node url="#n{k + 1}"/>' * 10 + "</node>" for k in range(9)
    )
    library += '<node id="n9"><instance_geometry url="#g"/></node>'
    out = _add_mesh_in_small_child(
        _dae(tmp_path / "m.dae", library, '<node id="r"><instance_node url="#n0"/></node>')
    )
    assert out.startswith("refused:") and "MAX_COLLADA_NODES" in out, out


def test_collada_instances_within_the_caps_are_read(tmp_path: Path) -> None:
    library = '<node id="leaf"><instance_geometry url="#g"/></node>' + "".join(
        f'<node id="n{k}">' + '<instance_node url="#leaf"/>' * 3 + "</node>" for k in range(2)
    )
    scene = '<node id="r"><instance_node url="#n0"/><instance_node url="#n1"/></node>'
    vertices, triangles = ck.collision._mesh_file.load_mesh_file(
        _dae(tmp_path / "m.dae", library, scene)
    )
    assert triangles.shape == (6, 3) and vertices.shape == (18, 3)


@pytest.mark.parametrize("statement", ["usemtl m{}", "o o{}", "g g{}", "newmtl m{}"])
def test_obj_statements_that_each_make_a_material_or_group_are_capped(
    tmp_path: Path, statement: str
) -> None:
    # Before: 200 000 unique usemtl lines (2.9 MB) ran past a minute and 1.3 GB, a
    # 2.9 MB material file of newmtl lines hit std::bad_alloc at 4 GB.
    lines = "".join(statement.format(k) + "\n" for k in range(1025))
    obj = tmp_path / "m.obj"
    if statement.startswith("newmtl"):
        (tmp_path / "lib.mtl").write_text(lines)
        obj.write_text("mtllib lib.mtl\n" + _TET_OBJ)
    else:
        obj.write_text(_TET_OBJ + lines)
    out = _add_mesh_in_small_child(obj)
    assert out.startswith("refused:") and "more than the 1024" in out, out


def test_obj_statements_within_the_cap_are_read(tmp_path: Path) -> None:
    (tmp_path / "m.mtl").write_text("".join(f"newmtl m{k}\n" for k in range(300)))
    body = "".join(f"g g{k}\nusemtl m{k}\nf 1 2 3\n" for k in range(300))
    obj = tmp_path / "m.obj"
    obj.write_text("mtllib m.mtl\n" + _TET_OBJ + body)
    ck.Scene().add_mesh(obj)


@pytest.mark.parametrize(
    ("body", "what"),
    [
        ("p" + " 1" * 2_000_000 + "\n", "indices in its f, l and p lines"),
        ("l" + " 1 2" * 1_000_000 + "\n", "indices in its f, l and p lines"),
        ("f" + " \\\n".join(f" {1 + k % 4}" for k in range(100_000)) + "\n", "MAX_FACE_VERTICES"),
        ("f" + " 1 2 3 4" * 3000 + "\n", "MAX_FACE_VERTICES"),
    ],
    ids=["points", "lines", "continued", "polygon"],
)
def test_obj_index_lists_are_capped_before_assimp_reads_them(
    tmp_path: Path, body: str, what: str
) -> None:
    # Before: one p line of 10**7 points took 740 MB; one face of 9 * 10**6 vertices ran
    # past a minute in assimp's triangulation.
    obj = tmp_path / "many.obj"
    obj.write_text(_TET_OBJ + body)
    out = _add_mesh_in_small_child(obj)
    assert out.startswith("refused:") and what in out, out


def test_an_ascii_stl_s_vertex_lines_are_capped_before_assimp_reads_them(tmp_path: Path) -> None:
    # Before: one facet of 3 * 10**6 vertex lines (39 MB) was parsed whole (210 MB).
    stl = tmp_path / "m.stl"
    stl.write_text(
        "solid x\nfacet normal 0 0 1\nouter loop\n"
        + "vertex 0 0 0\n" * 600_003
        + "endloop\nendfacet\nendsolid x\n"
    )
    out = _add_mesh_in_small_child(stl)
    assert out.startswith("refused:") and "more than 600000 vertices" in out, out
