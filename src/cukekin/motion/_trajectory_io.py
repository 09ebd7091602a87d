"""Trajectory files (.npz exact, .csv with joint names and units) and plots.

One CSV format, written by :func:`write_csv` (``Trajectory.save`` and the
command line's ``cukekin plan`` both call it): a header row of column names
(``t``, the joint names, ``<name>_velocity``, ``<name>_acceleration``, then
``x``, ``y``, ``z`` when the tool positions are known), a units line below it,
an optional ``# waypoint_times [s]:`` comment, then one row per sample.
Angles may be written in degrees (the units line then says ``deg``); the
reader converts them back to radians. The reader also takes the older header
with ``d<name>`` and ``dd<name>``.

This module knows the fields of a trajectory, not the class: it reads files
into the keyword arguments of ``Trajectory(...)``, so ``_trajectory.py``
imports it and not the other way round.

Reading an ``.npz`` is bounded: the zip's headers are read first, and a file
whose arrays would decompress beyond :data:`MAX_NPZ_BYTES` is refused before
anything is inflated.
"""

from __future__ import annotations

import csv
import io
import math
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any, Literal, Protocol

import numpy as np

from .._errors import CukekinError, InvalidArgumentError, MissingDependency, ShapeError
from .._typing import FloatArray
from .._validate import describe, read_bytes_capped

__all__ = [
    "MAX_CSV_BYTES",
    "MAX_NPZ_BYTES",
    "AngleUnit",
    "csv_table",
    "load",
    "plot",
    "save",
    "write_csv",
]

_FORMAT = "cukekin-trajectory-1"
MAX_NPZ_BYTES = 1 << 30
"""Largest total size [bytes] the arrays of a trajectory ``.npz`` may decompress to (1 GiB).

Both the zip's member sizes and the sizes each member's ``.npy`` header declares
are checked against it, before any array is read."""
MAX_CSV_BYTES = 256 * 1024 * 1024
"""Largest trajectory ``.csv`` file [bytes] that is read (256 MiB); a larger one is refused."""

AngleUnit = Literal["rad", "deg"]
"""The unit angles are written in: radians, or degrees (for people)."""

_FIELDS = ("t", "q", "dq", "ddq")
_OPTIONAL = ("positions", "waypoint_times")
_NAMES = ("joint_names", "units")
_CHUNK = 1000  # rows written at a time: a reader that stops early (`| head`) stops the writer


class _Samples(Protocol):
    """What the writers and the plot read of a trajectory (its read-only attributes)."""

    @property
    def t(self) -> FloatArray: ...
    @property
    def q(self) -> FloatArray: ...
    @property
    def dq(self) -> FloatArray: ...
    @property
    def ddq(self) -> FloatArray: ...
    @property
    def joint_names(self) -> tuple[str, ...]: ...
    @property
    def units(self) -> tuple[str, ...]: ...
    @property
    def positions(self) -> FloatArray | None: ...
    @property
    def waypoint_times(self) -> FloatArray | None: ...
    @property
    def n_joints(self) -> int: ...
    def unit(self, joint: int, derivative: int = 0) -> str: ...


def _path(path: Any) -> Path:
    if not isinstance(path, (str, Path)):
        raise InvalidArgumentError("path", "a file path (str or pathlib.Path)", describe(path))
    where = Path(path)
    if where.suffix.lower() not in (".npz", ".csv"):
        raise InvalidArgumentError("path", "a path ending in .npz or .csv", repr(str(where)))
    return where


def csv_table(
    trajectory: _Samples, angle: AngleUnit = "rad"
) -> tuple[list[str], list[str], FloatArray]:
    """The CSV's column names, units line and values of one move.

    Args:
        trajectory: One move (``q`` of shape ``(N, J)``).
        angle: ``"rad"`` or ``"deg"``: the unit of revolute joints' columns.

    Returns:
        ``(header, units, table)``, the table of shape ``(N, columns)``.

    Raises:
        ShapeError: a batch of moves.
        InvalidArgumentError: ``angle`` is neither ``"rad"`` nor ``"deg"``.
    """
    if trajectory.q.ndim != 2:
        raise ShapeError("trajectory", "one move, q of shape (N, J), for CSV", "a batch")
    if angle not in ("rad", "deg"):
        raise InvalidArgumentError("angle", "'rad' or 'deg'", describe(angle))
    names = trajectory.joint_names
    units = [angle if u == "rad" else u for u in trajectory.units]
    scale = np.array([math.degrees(1.0) if u == "deg" else 1.0 for u in units])
    header = ["t", *names, *(f"{n}_velocity" for n in names), *(f"{n}_acceleration" for n in names)]
    unit_line = ["s", *units, *(f"{u}/s" for u in units), *(f"{u}/s^2" for u in units)]
    columns = [trajectory.t[:, None]] + [
        np.asarray(v, dtype=np.float64) * scale
        for v in (trajectory.q, trajectory.dq, trajectory.ddq)
    ]
    if trajectory.positions is not None:
        header += ["x", "y", "z"]
        unit_line += ["m", "m", "m"]
        columns.append(trajectory.positions)
    table: FloatArray = np.hstack([np.asarray(c, dtype=np.float64) for c in columns])
    return header, unit_line, table


def write_csv(
    trajectory: _Samples,
    stream: IO[str],
    options: tuple[AngleUnit, Callable[[float], str], bool] = ("rad", repr, True),
) -> None:
    """Write one move as CSV (the format of this module's docstring) to a text stream.

    Args:
        trajectory: One move (``q`` of shape ``(N, J)``).
        stream: An open text stream.
        options: ``(angle, number, waypoints)``, as ``Trajectory.write_csv``
            takes them: the revolute joints' unit, how a value is written,
            whether to write the ``# waypoint_times`` line.

    Raises:
        ShapeError: a batch of moves.
        InvalidArgumentError: a bad ``angle``.
    """
    angle, number, waypoints = options
    header, unit_line, table = csv_table(trajectory, angle)
    stream.write(",".join(header) + "\n" + ",".join(unit_line) + "\n")
    if waypoints and trajectory.waypoint_times is not None:
        marks = " ".join(repr(float(v)) for v in trajectory.waypoint_times)
        stream.write(f"# waypoint_times [s]: {marks}\n")
    for start in range(0, table.shape[0], _CHUNK):
        block = table[start : start + _CHUNK].tolist()
        stream.write("".join(",".join(number(v) for v in row) + "\n" for row in block))


def save(trajectory: _Samples, path: Any) -> Path:
    """Write ``trajectory`` to ``path`` (see ``Trajectory.save``)."""
    where = _path(path)
    if where.suffix.lower() == ".npz":
        arrays: dict[str, Any] = {"format": np.array(_FORMAT)}
        arrays.update({name: getattr(trajectory, name) for name in _FIELDS})
        arrays.update({name: np.array(getattr(trajectory, name)) for name in _NAMES})
        for name in _OPTIONAL:
            if getattr(trajectory, name) is not None:
                arrays[name] = getattr(trajectory, name)
        with where.open("wb") as stream:
            np.savez(stream, **arrays)
        return where
    csv_table(trajectory)  # a batch is refused before the file is opened
    with where.open("w", newline="") as stream:
        write_csv(trajectory, stream)
    return where


def load(path: Any) -> dict[str, Any]:
    """The fields of the trajectory in ``path``: the keyword arguments of ``Trajectory``."""
    where = _path(path)
    try:
        if where.suffix.lower() == ".npz":
            return _load_npz(where)
        data = read_bytes_capped(  # a FIFO is refused, not waited on
            where,
            "path",
            "a readable trajectory CSV file",
            cap=MAX_CSV_BYTES,
            cap_name="MAX_CSV_BYTES",
        )
        return _load_csv(data.decode("utf-8"))
    except OSError as exc:
        raise CukekinError(f"path: cannot read {str(where)!r}: {exc}") from exc
    except UnicodeDecodeError as exc:
        raise InvalidArgumentError("path", "a text CSV file", f"{str(where)!r} ({exc})") from exc
    except ValueError as exc:  # a NUL in the path
        if isinstance(exc, CukekinError):
            raise
        raise InvalidArgumentError(
            "path", "a readable file path", f"{str(where)!r} ({exc})"
        ) from exc


def _npz_size(where: Path) -> None:
    """Refuse a file that is no zip, or whose members would inflate beyond the cap."""
    if where.exists() and not where.is_file():  # a device or a pipe: no zip to seek in
        raise InvalidArgumentError("path", f"a {_FORMAT} .npz file", f"{str(where)!r}, not a file")
    try:
        with zipfile.ZipFile(where) as archive:
            total = sum(info.file_size for info in archive.infolist())
            if total <= MAX_NPZ_BYTES:
                total = max(total, sum(_declared_size(archive, i) for i in archive.infolist()))
    except (zipfile.BadZipFile, zipfile.LargeZipFile, EOFError, ValueError) as exc:
        raise InvalidArgumentError("path", f"a {_FORMAT} .npz file", f"{exc} ({where})") from exc
    if total > MAX_NPZ_BYTES:
        raise InvalidArgumentError(
            "path",
            f"a trajectory of at most MAX_NPZ_BYTES = {MAX_NPZ_BYTES} bytes decompressed",
            f"{total} bytes in {str(where)!r}",
        )


def _declared_size(archive: zipfile.ZipFile, info: zipfile.ZipInfo) -> int:
    """The bytes [B] a member's ``.npy`` header says its array holds (0: not an ``.npy``)."""
    if not info.filename.endswith(".npy"):
        return 0
    with archive.open(info) as member:
        version = np.lib.format.read_magic(member)
        if version == (1, 0):
            shape, _, dtype = np.lib.format.read_array_header_1_0(member)
        elif version == (2, 0):
            shape, _, dtype = np.lib.format.read_array_header_2_0(member)
        else:
            raise ValueError(f"{info.filename}: .npy format version {version} is not read")
    return math.prod(int(n) for n in shape) * int(dtype.itemsize)


def _load_npz(where: Path) -> dict[str, Any]:
    _npz_size(where)
    wanted = f"a {_FORMAT} .npz file"
    try:
        with np.load(where, allow_pickle=False) as data:
            if "format" not in data or str(data["format"]) != _FORMAT:
                raise InvalidArgumentError("path", wanted, repr(str(where)))
            missing = [k for k in (*_FIELDS, *_NAMES) if k not in data]
            if missing:
                raise InvalidArgumentError("path", f"{wanted} with {missing}", repr(str(where)))
            fields: dict[str, Any] = {k: data[k] for k in (*_FIELDS, *_OPTIONAL) if k in data}
            for name in _NAMES:
                values = data[name]
                if values.dtype.kind != "U" or values.ndim != 1:
                    raise InvalidArgumentError("path", f"{wanted}: {name} as strings", repr(values))
                fields[name] = tuple(str(v) for v in values)
    except ValueError as exc:  # object arrays (pickles refused), a damaged member
        if isinstance(exc, CukekinError):
            raise
        raise InvalidArgumentError("path", wanted, f"{exc} ({where})") from exc
    except (zipfile.BadZipFile, EOFError) as exc:
        raise InvalidArgumentError("path", wanted, f"{exc} ({where})") from exc
    return fields


def _columns(header: list[str]) -> tuple[int, list[str] | None]:
    """The joint count and the header this many joints expect (either naming), else None."""
    has_xyz = header[-3:] == ["x", "y", "z"]
    joints = (len(header) - 1 - (3 if has_xyz else 0)) // 3
    names = header[1 : 1 + joints]
    tail = ["x", "y", "z"] if has_xyz else []
    for velocity, acceleration in (("{}_velocity", "{}_acceleration"), ("d{}", "dd{}")):
        expected = [
            "t",
            *names,
            *(velocity.format(n) for n in names),
            *(acceleration.format(n) for n in names),
            *tail,
        ]
        if header == expected:
            return joints, expected
    return joints, None


def _load_csv(text: str) -> dict[str, Any]:
    marks = None
    body = []
    for line in text.splitlines():
        if line.startswith("# waypoint_times [s]:"):
            try:
                marks = np.array([float(v) for v in line.split(":", 1)[1].split()])
            except ValueError as exc:
                raise InvalidArgumentError("path", "waypoint times [s]", line[:80]) from exc
        elif line.strip():
            body.append(line)
    rows = list(csv.reader(io.StringIO("\n".join(body))))
    if len(rows) < 2 or not rows[0] or rows[0][0] != "t":
        raise InvalidArgumentError("path", "a CSV with a header row starting 't'", "no such header")
    header, unit_line, values = rows[0], rows[1], rows[2:]
    joints, expected = _columns(header)
    if expected is None or len(unit_line) != len(header) or joints < 1:
        raise InvalidArgumentError(
            "path", "a header t, <joints>, <joint>_velocity, ... and a units line", f"{header}"
        )
    for k, row in enumerate(values):
        if len(row) != len(header):
            raise ShapeError(
                "path",
                f"{len(header)} values on each row, as the header has",
                f"{len(row)} on data row {k + 1}",
            )
    units = unit_line[1 : 1 + joints]
    scale = np.array([math.radians(1.0) if u == "deg" else 1.0 for u in units])
    try:
        table = np.array([[float(v) for v in row] for row in values], dtype=np.float64)
    except ValueError as exc:
        raise InvalidArgumentError("path", "numbers below the units line", str(exc)) from exc
    table = table.reshape(len(values), len(header))
    block = [table[:, 1 + k * joints : 1 + (k + 1) * joints] * scale for k in range(3)]
    return {
        "t": table[:, 0],
        "q": block[0],
        "dq": block[1],
        "ddq": block[2],
        "joint_names": tuple(header[1 : 1 + joints]),
        "units": tuple("rad" if u == "deg" else u for u in units),
        "positions": table[:, -3:] if header[-3:] == ["x", "y", "z"] else None,
        "waypoint_times": marks,
    }


def plot(trajectory: _Samples, axes: Any = None) -> Any:
    """Draw ``trajectory`` (see ``Trajectory.plot``)."""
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
