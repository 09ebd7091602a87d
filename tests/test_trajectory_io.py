"""Trajectory files and plots: exact round trips, joint names and units, waypoints marked."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import cukekin as ck

FINITE = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


def _assert_same(a: ck.Trajectory, b: ck.Trajectory) -> None:
    for name in ("t", "q", "dq", "ddq"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert a.joint_names == b.joint_names and a.units == b.units
    for name in ("positions", "waypoint_times"):
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None) == (y is None)
        if x is not None:
            np.testing.assert_array_equal(x, y)


@settings(max_examples=30)
@given(
    st.integers(1, 12),
    st.integers(1, 5),
    st.sampled_from(["npz", "csv"]),
    st.booleans(),
    st.data(),
)
def test_round_trips_are_exact(
    tmp_path_factory: pytest.TempPathFactory,
    samples: int,
    joints: int,
    suffix: str,
    extras: bool,
    data: st.DataObject,
) -> None:
    def draw(shape: tuple[int, ...]) -> np.ndarray:
        return data.draw(hnp.arrays(np.float64, shape, elements=FINITE))

    t = np.cumsum(np.abs(draw((samples,))) + 1.0)  # strictly increasing
    units = tuple(data.draw(st.sampled_from(["rad", "m"])) for _ in range(joints))
    move = ck.Trajectory(
        t,
        draw((samples, joints)),
        draw((samples, joints)),
        draw((samples, joints)),
        joint_names=tuple(f"j_{k}" for k in range(joints)),
        units=units,
        positions=draw((samples, 3)) if extras else None,
        waypoint_times=np.array([t[0], t[-1]]) if extras else None,
    )
    path = tmp_path_factory.mktemp("io") / f"move.{suffix}"
    assert move.save(path) == path
    _assert_same(ck.Trajectory.load(path), move)


def test_npz_keeps_a_batch(tmp_path: Path) -> None:
    batch = ck.cycloidal(np.zeros((3, 2)), np.ones((3, 2)), [1.0, 2.0, 3.0], np.linspace(0, 3, 7))
    _assert_same(ck.Trajectory.load(batch.save(tmp_path / "batch.npz")), batch)
    with pytest.raises(ck.ShapeError, match=r"^trajectory"):
        batch.save(tmp_path / "batch.csv")


def test_csv_has_joint_names_and_units(arm: ck.CucumberArm, tmp_path: Path) -> None:
    q_start = np.array(arm.ik([0.6, 0.2, 0.67]).q)
    move = ck.line_move(arm, q_start, [0.65, 0.2, 0.67])
    lines = move.save(tmp_path / "line.csv").read_text().splitlines()
    assert lines[0].split(",") == [
        "t",
        *arm.joint_names,
        *(f"{n}_velocity" for n in arm.joint_names),
        *(f"{n}_acceleration" for n in arm.joint_names),
        "x",
        "y",
        "z",
    ]
    assert lines[1].split(",") == ["s"] + ["rad"] * 4 + ["rad/s"] * 4 + ["rad/s^2"] * 4 + ["m"] * 3
    _assert_same(ck.Trajectory.load(tmp_path / "line.csv"), move)


def test_bad_files(tmp_path: Path) -> None:
    move = ck.sampled_cycloidal([0.0], [1.0], 0.1)
    with pytest.raises(ck.InvalidArgumentError, match=r"^path"):
        move.save(tmp_path / "move.txt")
    with pytest.raises(ck.InvalidArgumentError, match=r"^path"):
        move.save(3)  # type: ignore[arg-type]
    (tmp_path / "junk.csv").write_text("a,b\n1,2\n")
    with pytest.raises(ck.InvalidArgumentError, match=r"^path"):
        ck.Trajectory.load(tmp_path / "junk.csv")
    (tmp_path / "bad.csv").write_text("t,j,dj,ddj\ns,rad,rad/s,rad/s^2\n0,1,x,3\n")
    with pytest.raises(ck.InvalidArgumentError, match=r"^path"):
        ck.Trajectory.load(tmp_path / "bad.csv")
    np.savez(tmp_path / "other.npz", t=np.zeros(2))
    with pytest.raises(ck.InvalidArgumentError, match=r"^path"):
        ck.Trajectory.load(tmp_path / "other.npz")
    with pytest.raises(ck.CukekinError, match=r"^path"):
        ck.Trajectory.load(tmp_path / "missing.npz")


def test_plot_marks_waypoints_with_units(arm: ck.CucumberArm) -> None:
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    cycle = ck.plan_cycle(
        arm, [ck.Waypoint("a", q=(0.0, 0.8, -1.2, 0.4)), ck.Waypoint("b", q=(0.3, 0.7, -1.0, 0.3))]
    )
    figure = cycle.trajectory.plot()
    axes = figure.axes
    assert [ax.get_ylabel() for ax in axes] == ["q [rad]", "dq [rad/s]", "ddq [rad/s^2]"]
    labels = [line.get_label() for line in axes[0].get_lines()]
    assert labels[:4] == [f"{n} [rad]" for n in arm.joint_names]
    marks = [line for line in axes[1].get_lines() if line.get_xdata()[0] == line.get_xdata()[-1]]
    assert sorted(float(m.get_xdata()[0]) for m in marks) == pytest.approx([0.0, cycle.duration])
    import matplotlib.pyplot as plt

    plt.close(figure)
    with pytest.raises(ck.ShapeError, match=r"^trajectory"):
        ck.cycloidal(np.zeros((2, 1)), np.ones((2, 1)), 1.0, np.linspace(0, 1, 3)).plot()


def test_plot_without_matplotlib(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)
    with pytest.raises(ck.MissingDependency, match="matplotlib"):
        ck.sampled_cycloidal([0.0], [1.0], 0.1).plot()


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"joint_names": ("a",)}, "joint_names"),
        ({"joint_names": "ab"}, "joint_names"),
        ({"joint_names": ("a", "a")}, "joint_names"),
        ({"units": ("deg", "rad")}, "units"),
        ({"positions": np.zeros((3, 2))}, "positions"),
        ({"waypoint_times": [math.nan]}, "waypoint_times"),
        ({"waypoint_times": np.zeros((1, 1))}, "waypoint_times"),
        ({"t": np.zeros((3, 1))}, "t"),
        ({"dq": np.zeros((3, 3))}, "dq"),
    ],
)
def test_bad_values_name_the_field(kwargs: dict[str, object], argument: str) -> None:
    args: dict[str, object] = {
        "t": np.arange(3.0),
        "q": np.zeros((3, 2)),
        "dq": np.zeros((3, 2)),
        "ddq": np.zeros((3, 2)),
    }
    args.update(kwargs)
    with pytest.raises(ck.InvalidArgumentError) as info:
        ck.Trajectory(**args)  # type: ignore[arg-type]
    assert str(info.value).startswith(argument)


# One CSV format (issue 25.3) and bounded, clear loading of .npz files (issue 24 rel 11).


def test_the_command_lines_csv_loads(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    from cukekin.app.cli import main

    arm = ck.CucumberArm()
    assert main(["plan", "--cycle", "--si"]) == 0
    (tmp_path / "c.csv").write_text(capsys.readouterr().out)
    cycle = ck.Trajectory.load(tmp_path / "c.csv")
    assert cycle.joint_names == arm.joint_names and cycle.units == ("rad",) * 4
    assert ck.check_limits(cycle, arm, rtol=1e-5).ok
    assert main(["plan", "--cycle"]) == 0  # degrees: read back in radians
    (tmp_path / "d.csv").write_text(capsys.readouterr().out)
    degrees = ck.Trajectory.load(tmp_path / "d.csv")
    assert degrees.units == ("rad",) * 4
    np.testing.assert_array_equal(degrees.t, cycle.t)
    # Six significant digits (the command line's numbers) in degrees and in radians.
    np.testing.assert_allclose(degrees.q, cycle.q, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(degrees.dq, cycle.dq, rtol=1e-5, atol=1e-6)


def test_write_csv_in_degrees_reads_back(tmp_path: Path) -> None:
    import io

    move = ck.sampled_cycloidal(np.zeros(2), [1.0, -0.5], 0.2)
    stream = io.StringIO()
    move.write_csv(stream, angle="deg")
    lines = stream.getvalue().splitlines()
    assert lines[1] == "s,deg,deg,deg/s,deg/s,deg/s^2,deg/s^2"
    assert lines[2].startswith("# waypoint_times") is False  # a cycloid marks no waypoints
    (tmp_path / "m.csv").write_text(stream.getvalue())
    back = ck.Trajectory.load(tmp_path / "m.csv")
    np.testing.assert_allclose(back.q, move.q, rtol=1e-15, atol=1e-15)
    header, units, table = move.csv_columns("deg")
    assert header[:3] == ["t", "joint1", "joint2"] and units[1] == "deg"
    np.testing.assert_allclose(table[:, 1:3], np.degrees(move.q), rtol=1e-15)
    with pytest.raises(ck.InvalidArgumentError, match=r"^angle: "):
        move.write_csv(stream, angle="grad")  # type: ignore[arg-type]


def test_the_older_csv_header_still_loads(tmp_path: Path) -> None:
    (tmp_path / "old.csv").write_text("t,j,dj,ddj\ns,rad,rad/s,rad/s^2\n0,1,0,0\n0.5,2,0,0\n")
    old = ck.Trajectory.load(tmp_path / "old.csv")
    assert old.joint_names == ("j",) and old.q[:, 0].tolist() == [1.0, 2.0]


def test_npz_beyond_the_size_cap_is_refused_from_its_headers(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from cukekin.motion import _trajectory_io

    path = ck.sampled_cycloidal(np.zeros(4), np.ones(4), 1.0).save(tmp_path / "m.npz")
    monkeypatch.setattr(_trajectory_io, "MAX_NPZ_BYTES", 1000)
    loads: list[object] = []
    monkeypatch.setattr(np, "load", lambda *a, **k: loads.append(a))
    with pytest.raises(ck.InvalidArgumentError, match=r"^path: .*at most MAX_NPZ_BYTES = 1000"):
        ck.Trajectory.load(path)
    assert loads == []  # refused before numpy read anything


def test_a_zip_bomb_is_refused_quickly(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """64 MiB of zeros deflated to under a MB, against a cap of 16 MiB: refused, never inflated.

    (The real cap is 1 GiB; a bomb beyond it takes seconds to write, the same code path.)
    """
    import time
    import zipfile

    from cukekin.motion import _trajectory_io

    monkeypatch.setattr(_trajectory_io, "MAX_NPZ_BYTES", 16 << 20)
    path = tmp_path / "bomb.npz"
    with (
        zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as archive,
        archive.open("t.npy", "w", force_zip64=True) as member,
    ):
        block = bytes(1 << 20)
        for _ in range(64):
            member.write(block)
    assert path.stat().st_size < 1 << 20
    start = time.perf_counter()
    with pytest.raises(ck.InvalidArgumentError, match=r"^path: .*MAX_NPZ_BYTES"):
        ck.Trajectory.load(path)
    assert time.perf_counter() - start < 0.5


def _npz(path: Path, **arrays: object) -> Path:
    np.savez(path, **arrays)  # type: ignore[arg-type]
    return path


@pytest.mark.parametrize("damage", ["not_a_zip", "object_array", "missing_field", "names"])
def test_damaged_npz_files_are_our_error(tmp_path: Path, damage: str) -> None:
    good = {
        "format": np.array("cukekin-trajectory-1"),
        "t": np.arange(2.0),
        "q": np.zeros((2, 1)),
        "dq": np.zeros((2, 1)),
        "ddq": np.zeros((2, 1)),
        "joint_names": np.array(["j"]),
        "units": np.array(["rad"]),
    }
    path = tmp_path / "x.npz"
    if damage == "not_a_zip":
        path.write_bytes(b"PK\x03\x04 but no zip at all" * 10)
    elif damage == "object_array":
        _npz(path, **{**good, "q": np.array([[None], [1]], dtype=object)})
    elif damage == "missing_field":
        _npz(path, **{k: v for k, v in good.items() if k != "dq"})
    else:
        _npz(path, **{**good, "joint_names": np.zeros(1)})
    with pytest.raises(ck.InvalidArgumentError, match=r"^path: "):
        ck.Trajectory.load(path)
    assert ck.Trajectory.load(_npz(tmp_path / "good.npz", **good)).joint_names == ("j",)
