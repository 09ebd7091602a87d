"""``cukekin view``: the demo scene, scene files, the exported page and bad options."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck
from cukekin.app._view import load_scene
from cukekin.app.cli import main
from cukekin.app.demo_cycle import FRUIT, demo_scene, demo_waypoints


def test_the_demo_cycle_stays_out_of_the_demo_plant(arm: ck.CucumberArm) -> None:
    scene = demo_scene()
    vmax, amax = arm.velocity_limit, arm.acceleration_limit
    cycle = ck.plan_cycle(arm, demo_waypoints(), vmax=vmax, amax=amax)
    check = ck.check_path(arm, cycle.trajectory, scene["obstacles"])
    assert check.ok, check.first_violation
    stem = scene["obstacles"][1]  # the middle stem holds the fruit, behind it
    assert not stem.contains(FRUIT)
    gap = np.linalg.norm(np.asarray(FRUIT)[:2] - (np.asarray(stem.lower) + stem.upper)[:2] / 2)
    assert gap == pytest.approx(0.07)


def test_view_html_writes_a_self_contained_page(exported_page: Path) -> None:
    text = exported_page.read_text()
    assert "__VISER_EMBED_DATA__" in text
    assert 'src="http' not in text and 'href="http' not in text


def test_a_scene_file_in_mm(tmp_path: Path) -> None:
    path = tmp_path / "scene.json"
    records = [
        {"p0": [700, 270, 0], "p1": [700, 270, 1200], "radius": 10, "name": "stem"},
        {"normal": [1, 0, 0], "offset": 900},
    ]
    path.write_text(json.dumps({"units": "mm", "obstacles": records, "targets": [[700, 200, 670]]}))
    scene = load_scene(str(path))
    assert isinstance(scene, dict)
    assert scene["obstacles"][0]["p1"] == [0.7, 0.27, 1.2]
    assert scene["obstacles"][0]["radius"] == pytest.approx(0.01)
    assert scene["obstacles"][0]["name"] == "stem"
    assert scene["obstacles"][1] == {"normal": [1, 0, 0], "offset": 0.9}
    assert scene["targets"] == [[0.7, 0.2, 0.67]]
    with ck.Viewer(ck.CucumberArm(), scene, port=0) as viewer:  # what `view --scene` draws
        assert viewer.port > 0


def test_a_saved_collision_scene_is_a_scene_file(tmp_path: Path) -> None:
    row = ck.plant_row()
    path = tmp_path / "row.json"
    row.scene.save(path)
    scene = load_scene(str(path))
    assert isinstance(scene, ck.Scene) and scene.names == row.scene.names
    with ck.Viewer(ck.CucumberArm(), row.scene, port=0) as viewer:  # a Scene object draws too
        assert viewer.port > 0
    assert main(["view", "--scene", str(path), "--html", str(tmp_path / "row.html")]) == 0


def test_a_scene_file_with_a_mesh_by_its_path(tmp_path: Path) -> None:
    corners = [[0, 0, 0], [100, 0, 0], [0, 100, 0], [0, 0, 100]]  # a tetrahedron [mm]
    lines = [f"v {x} {y} {z}" for x, y, z in corners] + ["f 1 3 2", "f 1 2 4", "f 1 4 3", "f 2 3 4"]
    (tmp_path / "pot.obj").write_text("\n".join(lines) + "\n")
    scene = ck.Scene()
    pose = np.eye(4)
    pose[:3, 3] = (0.6, 0.0, 0.2)
    scene.add_mesh(tmp_path / "pot.obj", scale=1e-3, pose=pose, name="pot")
    path = tmp_path / "scene.json"
    scene.save(path)
    loaded = load_scene(str(path))
    assert isinstance(loaded, ck.Scene) and loaded.names == ("pot",)
    assert main(["view", "--scene", str(path), "--html", str(tmp_path / "pot.html")]) == 0
    (tmp_path / "pot.obj").unlink()
    assert main(["view", "--scene", str(path), "--html", str(tmp_path / "pot.html")]) == 2


def test_a_mesh_record_in_mm_and_a_byte_order_mark(tmp_path: Path) -> None:
    pose = [[1, 0, 0, 600], [0, 1, 0, 0], [0, 0, 1, 200], [0, 0, 0, 1]]
    record = {"vertices": [[0, 0, 0], [100, 0, 0], [0, 100, 0]], "triangles": [[0, 1, 2]]}
    path = tmp_path / "scene.json"
    text = json.dumps({"units": "mm", "obstacles": [{**record, "pose": pose}]})
    path.write_text(text, encoding="utf-8-sig")  # as a Windows editor saves it
    scene = load_scene(str(path))
    assert isinstance(scene, dict)
    mesh = scene["obstacles"][0]
    assert mesh["vertices"][1] == [0.1, 0.0, 0.0] and mesh["triangles"] == [[0, 1, 2]]
    assert mesh["pose"][0] == [1, 0, 0, 0.6] and mesh["pose"][3] == [0, 0, 0, 1]
    assert main(["view", "--scene", str(path), "--html", str(tmp_path / "x.html")]) == 0


@pytest.mark.parametrize(
    ("content", "words"),
    [
        ("not json", "is not JSON"),
        ("[1, 2]", "expected a JSON object"),
        ('{"units": "in", "obstacles": []}', "units"),
        ('{"obstacles": [1]}', r"obstacles\[0\]"),
        ('{"obstacles": [{"radius": 1}]}', r"scene\[0\]"),
        ('{"units": "mm", "obstacles": [{"vertices": [], "triangles": [], "pose": [1]}]}', "pose"),
    ],
)
def test_bad_scene_files_exit_2_naming_the_problem(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: str, words: str
) -> None:
    path = tmp_path / "scene.json"
    path.write_text(content)
    assert main(["view", "--scene", str(path), "--html", str(tmp_path / "x.html")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("cukekin view: error:")
    assert __import__("re").search(words, err), err


def test_bad_port_and_missing_scene(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["view", "--port", "70000", "--no-open"]) == 2
    assert "--port" in capsys.readouterr().err
    assert main(["view", "--scene", "/no/such/scene.json", "--no-open"]) == 2
    assert "/no/such/scene.json" in capsys.readouterr().err


def test_unwritable_page_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["view", "--html", "/no/such/dir/page.html"]) == 1
    assert "cannot write /no/such/dir/page.html" in capsys.readouterr().err


def test_demo_view_serves_the_cycle_after_the_demo(monkeypatch: pytest.MonkeyPatch) -> None:
    import cukekin.app._view as view
    import cukekin.app.demo as demo

    calls: list[object] = []

    def run_demo(figure: object) -> int:
        calls.append(("demo", figure))
        return 0

    def serve_cycle(*args: object) -> int:
        calls.append(("view", *args))
        return 0

    monkeypatch.setattr(demo, "run_demo", run_demo)
    monkeypatch.setattr(view, "serve_cycle", serve_cycle)
    assert main(["demo", "--no-figure", "--view", "--port", "9001"]) == 0
    assert calls == [("demo", None), ("view", 9001, True, None, "127.0.0.1")]
    calls.clear()
    assert main(["demo", "--no-figure"]) == 0
    assert calls == [("demo", None)]


def test_view_help_tells_the_ssh_forward(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["view", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "ssh -L 8080:localhost:8080" in out
    for option in ("--port", "--no-open", "--scene", "--html", "--host"):
        assert option in out


@pytest.mark.parametrize(("option", "value"), [("--host", "999.1.1.1"), ("--port", "99999")])
def test_view_refuses_a_bad_address_at_once(option: str, value: str) -> None:
    # A subprocess with a timeout: `view --host 999.1.1.1` once hung on DNS.
    done = subprocess.run(
        [sys.executable, "-m", "cukekin", "view", "--no-open", option, value],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert done.returncode == 2 and option.lstrip("-") in done.stderr


def test_a_scene_that_is_a_fifo_is_refused_at_once(tmp_path: Path) -> None:
    # Before: `cukekin view --scene FIFO` waited in open() for a writer for ever.
    import os

    fifo = tmp_path / "scene.json"
    os.mkfifo(fifo)
    script = (
        "from cukekin.app._view import load_scene\n"
        "from cukekin.app._units import CliError\n"
        "try:\n"
        f"    load_scene({str(fifo)!r})\n"
        "except CliError as exc:\n"
        "    print('refused:', exc)\n"
    )
    try:
        result = subprocess.run(
            [sys.executable, "-c", script], capture_output=True, text=True, timeout=30
        )
    except subprocess.TimeoutExpired:
        pytest.fail("load_scene waited on the FIFO")
    assert result.stdout.startswith("refused: --scene:"), result.stdout + result.stderr
    assert "not a regular file" in result.stdout
