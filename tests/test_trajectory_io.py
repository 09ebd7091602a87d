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

    t = np.sort(draw((samples,)))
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
        *(f"d{n}" for n in arm.joint_names),
        *(f"dd{n}" for n in arm.joint_names),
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
