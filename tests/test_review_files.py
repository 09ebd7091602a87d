"""Regression tests for the review's items on collision geometry and files."""

from __future__ import annotations

import copy
import io
import json
import multiprocessing
import pickle
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck

NO_GRIPPER = ck.EndEffector(())


def _urdf(geometry: str) -> str:
    return f"""<robot name="r">
  <link name="base"/>
  <link name="arm">
    <collision><geometry>{geometry}</geometry></collision>
  </link>
  <link name="tool"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="t" type="fixed"><parent link="arm"/><child link="tool"/>
    <origin xyz="0 0 0.5"/></joint>
</robot>"""


BAD_GEOMETRY = [
    ('<mesh filename="x.stl" scale="1 1"/>', "scale"),
    ('<mesh filename="x.stl" scale="1,1,1"/>', "scale"),
    ('<mesh filename="x.stl" scale="nan 1 1"/>', "scale"),
    ('<mesh filename="x.stl" scale="0 0 0"/>', "scale"),
    ('<mesh filename="x.stl" scale="-1 1 1"/>', "scale"),
    ('<box size="0.1 0.1"/>', "size"),
    ('<box size="nan 0.1 0.1"/>', "size"),
    ('<box size="-0.1 0.1 0.1"/>', "size"),
    ('<box size="0 0.1 0.1"/>', "size"),
    ('<sphere radius="x"/>', "radius"),
    ("<sphere/>", "radius"),
    ('<sphere radius="-1"/>', "radius"),
    ('<cylinder radius="0.05"/>', "length"),
    ('<cylinder radius="0.05" length="0"/>', "length"),
    ("", "geometry"),
]


@pytest.mark.parametrize(("geometry", "attribute"), BAD_GEOMETRY)
def test_malformed_collision_geometry_is_refused(geometry: str, attribute: str) -> None:
    arm = ck.Arm.from_urdf(_urdf(geometry), "tool")
    with pytest.raises(ck.CukekinError) as info:
        ck.CollisionChecker(arm, ck.Scene(), end_effector=NO_GRIPPER)
    assert "arm" in str(info.value)  # the link
    assert attribute in str(info.value)


def test_well_formed_collision_geometry_is_kept() -> None:
    arm = ck.Arm.from_urdf(_urdf('<box size="0.1 0.1 0.4"/>'), "tool")
    scene = ck.Scene()
    scene.add_sphere((0.0, 0.0, 0.0), 0.05, name="on_the_link")
    checker = ck.CollisionChecker(arm, scene, end_effector=NO_GRIPPER)
    assert len(checker.shapes) == 1
    assert not bool(np.asarray(checker.free(np.zeros(arm.model.nq))).all())


def test_scene_load_is_bounded() -> None:
    with pytest.raises(ck.InvalidArgumentError, match="MAX_SCENE_BYTES"):
        ck.Scene.load("/dev/zero")


@pytest.mark.parametrize("path", [None, 0, 1.5])
def test_scene_paths_must_be_paths(path: object) -> None:
    with pytest.raises(ck.InvalidArgumentError, match="path"):
        ck.Scene.load(path)  # type: ignore[arg-type]
    with pytest.raises(ck.InvalidArgumentError, match="path"):
        ck.Scene().save(path)  # type: ignore[arg-type]


def test_scene_path_with_nul() -> None:
    with pytest.raises(ck.InvalidArgumentError, match="path"):
        ck.Scene.load("a\0b.json")


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("[" * 100000 + "]" * 100000, "text"),
        ('{"format": "cukekin-scene", "version": 1, "obstacles": [{"kind": ["x"]}]}', "kind"),
    ],
)
def test_scene_json_errors_name_the_field(text: str, field: str) -> None:
    with pytest.raises(ck.InvalidArgumentError, match=field):
        ck.Scene.from_json(text)


@pytest.mark.parametrize("command", ["plan", "view"])
def test_cli_reports_deep_scene(tmp_path: Path, command: str) -> None:
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100000 + "]" * 100000)
    args = (
        ["plan", "--cycle", "--scene", str(deep)]
        if command == "plan"
        else ["view", "--html", str(tmp_path / "x.html"), "--scene", str(deep)]
    )
    done = subprocess.run(
        [sys.executable, "-m", "cukekin", *args], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr


def _move(**extra: object) -> ck.Trajectory:
    t = np.linspace(0.0, 1.0, 5)
    q = np.zeros((5, 2))
    return ck.Trajectory(t, q, q, q, **extra)  # type: ignore[arg-type]


def _link(tmp_path: Path, name: str, target: str) -> Path:
    link = tmp_path / name
    link.symlink_to(target)
    return link


@pytest.mark.parametrize("name", ["zero.csv", "zero.npz"])
def test_trajectory_load_of_an_endless_file_is_refused(tmp_path: Path, name: str) -> None:
    with pytest.raises(ck.InvalidArgumentError, match="path"):
        ck.Trajectory.load(_link(tmp_path, name, "/dev/zero"))


def test_npz_header_declaring_a_huge_array_is_refused(tmp_path: Path) -> None:
    good = tmp_path / "good.npz"
    _move().save(good)
    bad = tmp_path / "bad.npz"
    with zipfile.ZipFile(good) as source, zipfile.ZipFile(bad, "w") as target:
        for info in source.infolist():
            data = source.read(info)
            if info.filename == "t.npy":
                header = {"descr": "<f8", "fortran_order": False, "shape": (2**40,)}
                stream = io.BytesIO()
                np.lib.format.write_array_header_1_0(stream, header)
                data = stream.getvalue() + b"\0" * 40
            target.writestr(info.filename, data)
    with pytest.raises(ck.InvalidArgumentError, match="MAX_NPZ_BYTES"):
        ck.Trajectory.load(bad)


def test_csv_rows_of_the_wrong_width_are_refused(tmp_path: Path) -> None:
    path = tmp_path / "move.csv"
    _move().save(path)
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[:2] + [line + ",0" for line in lines[2:]]) + "\n")
    with pytest.raises(ck.ShapeError, match="path: expected 7 values on each row"):
        ck.Trajectory.load(path)


def test_paths_with_nul_are_refused() -> None:
    with pytest.raises(ck.InvalidArgumentError, match="path"):
        ck.Trajectory.load("a\0b.csv")
    with pytest.raises(ck.InvalidArgumentError, match="path"):
        ck.Trajectory.load("a\0b.npz")
    with pytest.raises(ck.InvalidArgumentError, match="path"):
        ck.Calibration.load("a\0b.json")


def _calibration(tmp_path: Path, edit: object) -> Path:
    from .calibration_cases import fitted

    path = tmp_path / "c.json"
    fitted().save(path)
    text = path.read_text()
    path.write_text(edit(text))  # type: ignore[operator]
    return path


def test_calibration_with_a_huge_integer_is_refused(tmp_path: Path) -> None:
    path = _calibration(tmp_path, lambda text: text.replace('"rank": ', '"rank": ' + "9" * 5000))
    with pytest.raises(ck.InvalidArgumentError, match="path"):
        ck.Calibration.load(path)


@pytest.mark.parametrize("rank", ["1e20", "100000"])
def test_calibration_rank_must_be_a_small_integer(tmp_path: Path, rank: str) -> None:
    def edit(text: str) -> str:
        document = json.loads(text)
        document["rank"] = "RANK"
        return json.dumps(document).replace('"RANK"', rank)

    with pytest.raises(ck.InvalidArgumentError, match="rank"):
        ck.Calibration.load(_calibration(tmp_path, edit))


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_trajectory_positions_must_be_finite(bad: float) -> None:
    positions = np.zeros((5, 3))
    positions[2, 1] = bad
    with pytest.raises(ck.NonFiniteError, match="positions"):
        _move(positions=positions)


@pytest.mark.parametrize("marks", [[1.0, 0.0], [-0.5, 1.0], [0.0, 1.5]])
def test_trajectory_waypoint_times_ordered_and_within(marks: list[float]) -> None:
    with pytest.raises(ck.InvalidArgumentError, match="waypoint_times"):
        _move(waypoint_times=np.array(marks))
    assert _move(waypoint_times=np.array([0.0, 0.5, 1.0])).waypoint_times is not None


def test_trajectory_csv_with_nan_positions_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "move.csv"
    _move(positions=np.zeros((5, 3))).save(path)
    lines = path.read_text().splitlines()
    lines[3] = ",".join([*lines[3].split(",")[:-1], "nan"])
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ck.NonFiniteError, match="positions"):
        ck.Trajectory.load(path)


def test_collision_checker_pickles_and_deep_copies() -> None:
    row = ck.plant_row(plants=2, fruit_per_plant=1, seed=1)
    checker = ck.CollisionChecker(ck.CucumberArm(), row.scene, margin=0.01)
    q = [[-1.5, 1.5, -1.5, 1.5], [0.0, 0.3, -0.6, 0.3]]
    for again in (pickle.loads(pickle.dumps(checker)), copy.deepcopy(checker)):
        assert isinstance(again, ck.CollisionChecker)
        assert again.margin == checker.margin
        assert [s.name for s in again.shapes] == [s.name for s in checker.shapes]
        assert again.free(q).tolist() == checker.free(q).tolist()


def _read_only_arrays(value: object) -> list[bool]:
    return [not a.flags.writeable for a in vars(value).values() if isinstance(a, np.ndarray)]


def test_results_stay_read_only_after_pickle_and_deepcopy() -> None:
    from cukekin.collision._report import CollisionReport
    from cukekin.motion._checks import LimitCheck, PathCheck

    values = [
        LimitCheck(True, np.ones(2), np.ones(2), np.ones(2, dtype=bool)),
        PathCheck(np.zeros((3, 3)), np.ones(3, dtype=bool), np.zeros((3, 1), dtype=bool), True),
        CollisionReport(False, 0.0, 1, 0.5, True, ("a", "b"), np.zeros(4), 7),
    ]
    for value in values:
        assert all(_read_only_arrays(value))
        for again in (pickle.loads(pickle.dumps(value)), copy.deepcopy(value)):
            flags = _read_only_arrays(again)
            assert flags and all(flags), type(value).__name__


def _free(checker: ck.CollisionChecker, q: list[list[float]]) -> list[bool]:
    return list(checker.free(q).tolist())


def test_collision_checker_crosses_to_a_spawn_pool() -> None:
    checker = ck.CollisionChecker(ck.CucumberArm(), ck.plant_row(plants=2, seed=1).scene)
    q = [[-1.5, 1.5, -1.5, 1.5], [0.0, 0.3, -0.6, 0.3]]
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        assert pool.apply(_free, (checker, q)) == _free(checker, q)
