"""``cukekin plan``: limits from the arm in the active units, refused short durations."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck
from cukekin.app.cli import main
from cukekin.app.demo_cycle import HOME

Capture = pytest.CaptureFixture[str]
MOVE_DEG = ["--start", "0", "45", "-60", "15", "--goal", "30", "60", "-40", "-20"]


def plan(capsys: Capture, *args: str) -> tuple[int, list[str], np.ndarray, str]:
    code = main(["plan", *args])
    out, err = capsys.readouterr()
    lines = out.strip().splitlines()
    if code != 0:
        return code, lines, np.zeros((0, 13)), err
    data = np.array([[float(v) for v in line.split(",")] for line in lines[2:]])
    return code, lines, data, err


def _si(values: list[str]) -> list[str]:
    return [v if v.startswith("--") else repr(float(np.radians(float(v)))) for v in values]


def test_header_uses_joint_names_and_a_units_line(capsys: Capture) -> None:
    code, lines, data, _ = plan(capsys, *MOVE_DEG)
    joints = ck.CucumberArm().joint_names
    assert code == 0
    assert lines[0].split(",") == [
        "t",
        *joints,
        *(f"{j}_velocity" for j in joints),
        *(f"{j}_acceleration" for j in joints),
    ]
    assert lines[1] == "s," + ",".join(["deg"] * 4 + ["deg/s"] * 4 + ["deg/s^2"] * 4)
    assert not any(v == "-0" for line in lines for v in line.split(","))
    assert data[0].tolist()[:5] == [0.0, 0.0, 45.0, -60.0, 15.0]
    np.testing.assert_allclose(data[-1, 1:5], [30.0, 60.0, -40.0, -20.0])
    assert data[-1, 5:9].tolist() == [0.0, 0.0, 0.0, 0.0]


def test_degrees_and_si_plan_the_same_move(capsys: Capture) -> None:
    _, _, deg, _ = plan(capsys, *MOVE_DEG)
    code, lines, si, _ = plan(capsys, *_si(MOVE_DEG), "--si")
    assert code == 0 and lines[1].startswith("s,rad,")
    assert si[-1, 0] == deg[-1, 0]
    np.testing.assert_allclose(np.degrees(si[:, 1:]), deg[:, 1:], rtol=1e-5, atol=1e-3)
    _, _, cycle_deg, _ = plan(capsys, "--cycle")
    _, _, cycle_si, _ = plan(capsys, "--cycle", "--si")
    assert cycle_si[-1, 0] == cycle_deg[-1, 0]


def test_default_limits_are_the_arms_and_are_kept(capsys: Capture) -> None:
    arm = ck.CucumberArm()
    _, _, data, _ = plan(capsys, *MOVE_DEG)
    start, goal = np.radians([0, 45, -60, 15]), np.radians([30, 60, -40, -20])
    shortest = float(ck.min_duration(start, goal, arm.velocity_limit, arm.acceleration_limit))
    assert shortest <= data[-1, 0] < shortest + ck.CAN_PERIOD
    assert (np.abs(np.radians(data[:, 5:9])) <= arm.velocity_limit * (1 + 1e-5)).all()
    assert (np.abs(np.radians(data[:, 9:13])) <= arm.acceleration_limit * (1 + 1e-5)).all()
    _, _, fast, _ = plan(capsys, *MOVE_DEG, "--vmax", "60", "--amax", "120")
    assert fast[-1, 0] < data[-1, 0]
    assert np.abs(fast[:, 5:9]).max() <= 60.0 * (1 + 1e-5)


def test_a_duration_too_short_for_the_limits_is_refused(capsys: Capture) -> None:
    code, _, _, err = plan(capsys, *MOVE_DEG, "--duration", "0.5", "--vmax", "30")
    assert code == 2 and "shortest allowed is" in err and "vmax 30 deg/s" in err
    shortest = float(err.rsplit("shortest allowed is ", 1)[1].split()[0])
    code, _, data, _ = plan(capsys, *MOVE_DEG, "--duration", str(shortest), "--vmax", "30")
    assert code == 0 and np.abs(data[:, 5:9]).max() <= 30.0 * (1 + 1e-5)
    code, _, data, _ = plan(capsys, *MOVE_DEG, "--duration", "20")
    assert code == 0 and data[-1, 0] == pytest.approx(20.0)


def test_cycle_starts_at_start(capsys: Capture) -> None:
    _, _, home, _ = plan(capsys, "--cycle")
    code, _, data, _ = plan(capsys, "--cycle", "--start", "10", "30", "-40", "5")
    assert code == 0 and data[0, 1:5].tolist() == [10.0, 30.0, -40.0, 5.0]
    np.testing.assert_allclose(data[-1, 1:5], home[-1, 1:5])
    code, _, _, err = plan(capsys, "--cycle", "--start", "10", "-30", "-40", "5")
    assert code == 2 and "shoulder = -30 deg" in err


def test_json_is_strict_and_states_units(capsys: Capture) -> None:
    code = main(["plan", "--cycle", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["columns"][1] == "waist" and data["units"][1] == "deg"
    t = np.array(data["rows"])[:, 0]
    np.testing.assert_allclose(np.diff(t), 0.01, atol=1e-9)


def test_an_unreachable_cycle_waypoint_is_told_in_the_users_units(capsys: Capture) -> None:
    code, _, _, err = plan(capsys, "--cycle", "--l2", "100")
    assert code == 1 and re.search(r"target \(\d+, \d+, \d+\) mm", err) and "333 .. 533 mm" in err


def test_a_scene_file_plans_around_it(capsys: Capture, tmp_path: Path) -> None:
    row = ck.plant_row(seed=0)
    path = tmp_path / "row.json"
    row.scene.save(path)
    start = ["--start", "-85.9", "85.9", "-85.9", "85.9"]
    code, _, data, _ = plan(
        capsys, "--scene", str(path), *start, "--goal", "-20", "60", "-80", "20"
    )
    assert code == 0 and data.shape[0] > 2
    checker = ck.CollisionChecker(ck.CucumberArm(), row.scene)
    q = np.radians(data[:, 1:5])
    assert checker.free(q).all()
    code, _, _, err = plan(capsys, "--scene", str(tmp_path / "missing.json"), *MOVE_DEG)
    assert code == 2 and "--scene" in err


def test_a_scene_file_with_a_mesh(capsys: Capture, tmp_path: Path) -> None:
    corners = [[0, 0, 0], [100, 0, 0], [0, 100, 0], [0, 0, 100]]  # a tetrahedron [mm]
    lines = [f"v {x} {y} {z}" for x, y, z in corners] + ["f 1 3 2", "f 1 2 4", "f 1 4 3", "f 2 3 4"]
    mesh = tmp_path / "meshes" / "pot.obj"
    mesh.parent.mkdir()
    mesh.write_text("\n".join(lines) + "\n")
    scene = ck.Scene()
    pose = np.eye(4)
    pose[:3, 3] = (-0.8, -0.8, 0.0)  # behind the arm, out of the move's way
    scene.add_mesh(mesh, scale=1e-3, pose=pose, name="pot")
    path = tmp_path / "scene.json"
    scene.save(path)  # the mesh by its path relative to the JSON file's folder
    code, _, data, _ = plan(capsys, "--scene", str(path), *MOVE_DEG)
    assert code == 0 and data.shape[0] > 2
    mesh.unlink()
    code, _, _, err = plan(capsys, "--scene", str(path), *MOVE_DEG)
    assert code == 2 and "--scene" in err and str(mesh) in err and "'pot'" in err


def test_a_move_without_start_starts_where_the_cycle_does(capsys: Capture) -> None:
    _, _, cycle, _ = plan(capsys, "--cycle")
    code, _, data, err = plan(capsys, "--goal-xyz", "700", "200", "670")
    assert code == 0, err
    np.testing.assert_allclose(data[0, 1:5], cycle[0, 1:5])
    np.testing.assert_allclose(data[0, 1:5], np.degrees(HOME), atol=0.005)
    np.testing.assert_allclose(data[-1, 1:5], [15.95, 55.82, -33.48, -22.34], atol=0.005)
    code, _, data, _ = plan(capsys, "--goal", "30", "60", "-40", "-20")
    assert code == 0 and data[-1, 1:5].tolist() == [30.0, 60.0, -40.0, -20.0]
    np.testing.assert_allclose(data[0, 1:5], np.degrees(HOME), atol=0.005)
    code, _, _, err = plan(capsys, "--start", "0", "45", "-60", "15")
    assert code == 2 and "--goal, --goal-xyz" in err
