"""``cukekin plan`` among plants and ``cukekin view --trajectory`` (issue 35 item 7): a free
home, the fruit the gripper may touch, --law and --jmax, what the API plans."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck
from cukekin.app.cli import main
from cukekin.app.demo_cycle import ROW_HOME

Capture = pytest.CaptureFixture[str]


@pytest.fixture(scope="module")
def row_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("row") / "row.json"
    ck.plant_row().scene.save(path)
    return path


def _run(capsys: Capture, *args: str) -> tuple[int, ck.Trajectory | None, str]:
    code = main(["plan", "--si", "--json", *args])
    out, err = capsys.readouterr()
    if code != 0:
        return code, None, err + out
    data = np.array(json.loads(out)["rows"], dtype=np.float64)
    t, q, dq, ddq = data[:, 0], data[:, 1:5], data[:, 5:9], data[:, 9:13]
    return code, ck.Trajectory(t, q, dq, ddq), err


def test_plan_among_the_plants_starts_from_a_free_home(capsys: Capture, row_file: Path) -> None:
    # The demo's home reaches into plant_row: it was refused as "q_start is in collision".
    code, move, err = _run(capsys, "--scene", str(row_file), "--goal", "-1.2", "1.2", "-1.3", "1.1")
    assert code == 0, err
    assert move is not None
    np.testing.assert_allclose(move.q[0], ROW_HOME, atol=1e-12)
    checker = ck.CollisionChecker(ck.CucumberArm(), ck.Scene.load(row_file))
    assert checker.check(move).ok


def test_a_start_in_collision_is_refused_clearly(capsys: Capture, row_file: Path) -> None:
    start = ["--start", "0", "0.8", "-1.2", "0.4"]
    code, _, err = _run(
        capsys, "--scene", str(row_file), *start, "--goal", "0", "0.9", "-1.2", "0.3"
    )
    assert code == 1 and "--start collides" in err and "stem" in err


def test_the_fruit_the_gripper_may_touch(capsys: Capture, row_file: Path) -> None:
    row = ck.plant_row()
    center = row.fruit_centers[row.fruit_names.index("fruit1_0")]
    goal = ["--goal-xyz", *(repr(float(v)) for v in center)]
    code, _, err = _run(capsys, "--scene", str(row_file), *goal)
    assert code == 1 and "fruit1_0" in err  # the grasp touches it
    code, move, err = _run(capsys, "--scene", str(row_file), *goal, "--touch", "fruit1_0")
    assert code == 0, err
    assert move is not None
    arm = ck.CucumberArm()
    np.testing.assert_allclose(arm.fk(move.q[-1])[:3, 3], center, atol=1e-9)
    checker = ck.CollisionChecker(arm, row.scene).without("fruit1_0")
    assert checker.check(move).ok
    code, _, err = _run(capsys, "--scene", str(row_file), *goal, "--touch", "fruit9_9")
    assert code == 2 and "--touch" in err and "fruit1_0" in err
    code, _, err = _run(capsys, *goal, "--touch", "fruit1_0")
    assert code == 2 and "--touch" in err and "--scene" in err


def test_law_and_jmax(capsys: Capture) -> None:
    goal = ["--start", "0", "0.8", "-1.2", "0.4", "--goal", "0.5", "0.9", "-1.0", "0.1"]
    code, cycloid, _ = _run(capsys, *goal)
    code2, fastest, err = _run(capsys, *goal, "--law", "time-optimal")
    assert code == code2 == 0, err
    assert cycloid is not None and fastest is not None
    assert fastest.duration < cycloid.duration
    code, smooth, err = _run(capsys, *goal, "--law", "time-optimal", "--jmax", "5")
    assert code == 0, err
    assert smooth is not None
    assert ck.check_limits(smooth, ck.CucumberArm(), jmax=5.0, rtol=1e-6).ok
    # what the API plans
    api = ck.plan_cycle(
        ck.CucumberArm(),
        [
            ck.Waypoint("start", q=(0.0, 0.8, -1.2, 0.4)),
            ck.Waypoint("goal", q=(0.5, 0.9, -1.0, 0.1)),
        ],
        law="time-optimal",
        jmax=5.0,
    )
    np.testing.assert_allclose(smooth.q, api.q, atol=1e-9)
    code, _, err = _run(capsys, *goal, "--jmax", "5")
    assert code == 2 and "--jmax" in err and "time-optimal" in err


def test_the_cycle_among_the_plants_with_its_fruit(capsys: Capture, row_file: Path) -> None:
    code, move, err = _run(capsys, "--scene", str(row_file), "--cycle")
    assert code == 0, err  # it was refused: the demo's home reaches into the row
    assert move is not None
    np.testing.assert_allclose(move.q[[0, -1]], [ROW_HOME, ROW_HOME], atol=1e-12)
    checker = ck.CollisionChecker(ck.CucumberArm(), ck.Scene.load(row_file))
    assert checker.check(move).ok


def test_view_plays_a_trajectory_file(capsys: Capture, tmp_path: Path) -> None:
    move = ck.sampled_cycloidal(np.zeros(4), np.array([0.3, 0.5, -0.4, -0.1]), duration=1.0)
    csv = tmp_path / "move.csv"
    move.save(csv)
    page = tmp_path / "move.html"
    assert main(["view", "--trajectory", str(csv), "--html", str(page)]) == 0
    assert page.stat().st_size > 1000
    capsys.readouterr()
    fifo = tmp_path / "fifo.csv"
    import os

    os.mkfifo(fifo)
    assert main(["view", "--trajectory", str(fifo), "--html", str(page)]) == 2
    assert "--trajectory" in capsys.readouterr().err
    assert main(["view", "--trajectory", str(tmp_path / "none.csv"), "--html", str(page)]) == 2
    wrong = ck.sampled_cycloidal(np.zeros(2), np.ones(2), duration=1.0)
    wrong.save(tmp_path / "two.csv")
    assert main(["view", "--trajectory", str(tmp_path / "two.csv"), "--html", str(page)]) == 2
    assert "4 joints" in capsys.readouterr().err
