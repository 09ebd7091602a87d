"""Trajectory files (.npz exact, .csv with joint names and units) and plots."""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any

import numpy as np

from .._errors import CukekinError, InvalidArgumentError, MissingDependency, ShapeError
from .._validate import describe
from ._trajectory import Trajectory

__all__ = ["load", "plot", "save"]

_FORMAT = "cukekin-trajectory-1"


def _path(path: Any) -> Path:
    if not isinstance(path, (str, Path)):
        raise InvalidArgumentError("path", "a file path (str or pathlib.Path)", describe(path))
    where = Path(path)
    if where.suffix.lower() not in (".npz", ".csv"):
        raise InvalidArgumentError("path", "a path ending in .npz or .csv", repr(str(where)))
    return where


def save(trajectory: Trajectory, path: Any) -> Path:
    """Write ``trajectory`` to ``path`` (see :meth:`Trajectory.save`)."""
    where = _path(path)
    if where.suffix.lower() == ".npz":
        arrays: dict[str, Any] = {
            "format": np.array(_FORMAT),
            "t": trajectory.t,
            "q": trajectory.q,
            "dq": trajectory.dq,
            "ddq": trajectory.ddq,
            "joint_names": np.array(trajectory.joint_names),
            "units": np.array(trajectory.units),
        }
        if trajectory.positions is not None:
            arrays["positions"] = trajectory.positions
        if trajectory.waypoint_times is not None:
            arrays["waypoint_times"] = trajectory.waypoint_times
        with where.open("wb") as stream:
            np.savez(stream, **arrays)
        return where
    if trajectory.q.ndim != 2:
        raise ShapeError("trajectory", "one move, q of shape (N, J), for CSV", "a batch")
    names, units = trajectory.joint_names, trajectory.units
    header = ["t", *names, *(f"d{n}" for n in names), *(f"dd{n}" for n in names)]
    unit_line = ["s", *units, *(f"{u}/s" for u in units), *(f"{u}/s^2" for u in units)]
    columns = [trajectory.t[:, None], trajectory.q, trajectory.dq, trajectory.ddq]
    if trajectory.positions is not None:
        header += ["x", "y", "z"]
        unit_line += ["m", "m", "m"]
        columns.append(trajectory.positions)
    table = np.hstack([np.asarray(c, dtype=np.float64) for c in columns])
    with where.open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(header)
        writer.writerow(unit_line)
        if trajectory.waypoint_times is not None:
            marks = " ".join(repr(float(v)) for v in trajectory.waypoint_times)
            stream.write(f"# waypoint_times [s]: {marks}\n")
        for row in table:
            writer.writerow([repr(float(v)) for v in row])
    return where


def load(path: Any) -> Trajectory:
    """Read a file written by :func:`save` (see :meth:`Trajectory.load`)."""
    where = _path(path)
    try:
        if where.suffix.lower() == ".npz":
            return _load_npz(where)
        return _load_csv(where.read_text())
    except OSError as exc:
        raise CukekinError(f"path: cannot read {str(where)!r}: {exc}") from exc


def _load_npz(where: Path) -> Trajectory:
    with np.load(where, allow_pickle=False) as data:
        if "format" not in data or str(data["format"]) != _FORMAT:
            raise InvalidArgumentError("path", f"a {_FORMAT} .npz file", repr(str(where)))
        extra = {k: data[k] for k in ("positions", "waypoint_times") if k in data}
        return Trajectory(
            data["t"],
            data["q"],
            data["dq"],
            data["ddq"],
            joint_names=tuple(str(n) for n in data["joint_names"]),
            units=tuple(str(u) for u in data["units"]),
            **extra,
        )


def _load_csv(text: str) -> Trajectory:
    lines = text.splitlines()
    marks = None
    body = []
    for line in lines:
        if line.startswith("# waypoint_times [s]:"):
            marks = np.array([float(v) for v in line.split(":", 1)[1].split()])
        elif line.strip():
            body.append(line)
    rows = list(csv.reader(io.StringIO("\n".join(body))))
    if len(rows) < 2 or not rows[0] or rows[0][0] != "t":
        raise InvalidArgumentError("path", "a CSV with a header row starting 't'", "no such header")
    header, unit_line, values = rows[0], rows[1], rows[2:]
    has_xyz = header[-3:] == ["x", "y", "z"]
    joints = (len(header) - 1 - (3 if has_xyz else 0)) // 3
    names = tuple(header[1 : 1 + joints])
    units = tuple(unit_line[1 : 1 + joints])
    expected = ["t", *names, *(f"d{n}" for n in names), *(f"dd{n}" for n in names)]
    if has_xyz:
        expected += ["x", "y", "z"]
    if header != expected or len(unit_line) != len(header):
        raise InvalidArgumentError(
            "path", f"a header {expected} and a units line", f"header {header}"
        )
    try:
        table = np.array([[float(v) for v in row] for row in values], dtype=np.float64)
    except ValueError as exc:
        raise InvalidArgumentError("path", "numbers below the units line", str(exc)) from exc
    table = table.reshape(len(values), len(header))
    q = table[:, 1 : 1 + joints]
    return Trajectory(
        table[:, 0],
        q,
        table[:, 1 + joints : 1 + 2 * joints],
        table[:, 1 + 2 * joints : 1 + 3 * joints],
        joint_names=names,
        units=units,
        positions=table[:, -3:] if has_xyz else None,
        waypoint_times=marks,
    )


def plot(trajectory: Trajectory, axes: Any = None) -> Any:
    """Draw ``trajectory`` (see :meth:`Trajectory.plot`)."""
    if trajectory.q.ndim != 2:
        raise ShapeError("trajectory", "one move, q of shape (N, J); plot q[b]", "a batch")
    try:
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise MissingDependency("matplotlib", "plot") from exc
    if axes is None:
        figure, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 7), layout="constrained")
    else:
        if len(axes) != 3:
            raise InvalidArgumentError("axes", "three matplotlib axes", describe(axes))
        figure = axes[0].figure
    rows = (("q", trajectory.q, 0), ("dq", trajectory.dq, 1), ("ddq", trajectory.ddq, 2))
    for ax, (label, values, order) in zip(axes, rows, strict=True):
        for j, name in enumerate(trajectory.joint_names):
            ax.plot(trajectory.t, values[:, j], label=f"{name} [{trajectory.unit(j, order)}]")
        units = sorted({trajectory.unit(j, order) for j in range(trajectory.n_joints)})
        ax.set_ylabel(f"{label} [{', '.join(units)}]")
        if trajectory.waypoint_times is not None:
            for when in trajectory.waypoint_times:
                ax.axvline(float(when), color="0.6", linestyle=":", linewidth=1.0)
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize="small")
    axes[-1].set_xlabel("t [s]")
    return figure
