"""The sampled joint trajectory value: times, angles, velocities, accelerations."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import numpy as np

from .._errors import InvalidArgumentError, NonFiniteError, ShapeError
from .._typing import FloatArray
from .._validate import as_float_array, as_int, check_finite, describe, frozen_copy
from . import _trajectory_io
from ._trajectory_io import AngleUnit

__all__ = ["JOINT_UNITS", "Trajectory", "check_increasing"]

JOINT_UNITS = ("rad", "m")
"""Units a joint's position may have: revolute [rad] or prismatic [m]."""


_KEPT = (np.dtype("=f8"), np.dtype("=f4"))  # native float64, and the samplers' float32


def _owned(value: Any, name: str) -> FloatArray:
    """A read-only copy of ``value`` (memory order kept): never a view of the caller's buffer.

    Native float64 and float32 are kept; anything else (float16, big-endian,
    long double, integers, nested lists) becomes native float64, and what is
    not real numbers (ragged lists, strings, objects) is refused naming ``name``.
    """
    array = value if isinstance(value, np.ndarray) and value.dtype in _KEPT else None
    if array is None:
        array = as_float_array(value, name, finite=False)
    owned: FloatArray = frozen_copy(array)  # memory order kept
    return owned


def check_increasing(t: FloatArray) -> None:
    """Refuse sample times that do not strictly increase (after the finiteness check)."""
    steps = np.diff(t)
    if t.size > 1 and not (steps > 0.0).all():
        k = int(np.argmax(~(steps > 0.0)))
        raise InvalidArgumentError(
            "t",
            "strictly increasing sample times [s]",
            f"t[{k}] = {float(t[k])!r} then t[{k + 1}] = {float(t[k + 1])!r}",
        )


def _check_marks(marks: FloatArray, t: FloatArray) -> None:
    """Refuse waypoint times out of order or outside ``[t[0], t[-1]]`` (a rounding's slack)."""
    if marks.size > 1 and not (np.diff(marks) >= 0.0).all():
        raise InvalidArgumentError(
            "waypoint_times", "non-decreasing times [s]", repr(marks.tolist())
        )
    slack = 1e-9 * max(1.0, float(np.abs(t).max()))
    if marks.size and (marks.min() < t[0] - slack or marks.max() > t[-1] + slack):
        raise InvalidArgumentError(
            "waypoint_times",
            f"times [s] within the samples' [{float(t[0])!r}, {float(t[-1])!r}]",
            repr(marks.tolist()),
        )


def _summary(trajectory: Trajectory) -> str:
    """One line: samples, duration, joints and units, peak rates."""
    batch = trajectory.q.shape[:-2]
    moves = f"{math.prod(batch)} moves {batch}, " if batch else ""
    names = trajectory.joint_names
    shown = ", ".join(names) if len(names) <= 6 else f"{', '.join(names[:5])}, ... {names[-1]}"
    units = "/".join(sorted(set(trajectory.units)))
    text = (
        f"{moves}{trajectory.n_samples} samples over {trajectory.duration:.4g} s, "
        f"{trajectory.n_joints} joints ({shown}) [{units}]"
    )
    if trajectory.q.size:
        v = float(np.max(np.abs(trajectory.dq)))
        a = float(np.max(np.abs(trajectory.ddq)))
        text += f", peak |dq| {v:.4g} {units}/s, peak |ddq| {a:.4g} {units}/s^2"
    return text


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Sampled joint trajectory (one move, a batch of moves, or a cycle).

    Attributes:
        t: Sample times [s], shape ``(N,)``, strictly increasing.
        q: Joint positions [rad] (or [m] for a prismatic joint), shape
            ``(N, J)`` or ``(B, N, J)``.
        dq: Joint velocities [rad/s], same shape as ``q``.
        ddq: Joint accelerations [rad/s^2], same shape as ``q``.
        joint_names: One name per joint; ``joint1`` .. ``jointJ`` if not given.
        units: Each joint's position unit, ``"rad"`` or ``"m"``; all
            ``"rad"`` if not given (velocities and accelerations are per s
            and per s^2 of it).
        positions: Tool positions in the base frame [m], shape ``(..., N, 3)``,
            when the planner knows them (a straight-line move), else None.
        waypoint_times: Times [s] at which the motion passes its waypoints,
            shape ``(K,)``, or None.

    Every array is a read-only copy owned by the trajectory: changing the
    buffers it was made from leaves it as it was, and a copy or a pickle of
    the trajectory is as read-only. Arrays are stored as native float64
    (native float32 is kept as given); float16, big-endian and long double
    input is converted. ``print(trajectory)`` gives a one-line summary.

    Raises:
        ShapeError: the arrays' shapes do not agree.
        NonFiniteError: ``t``, ``q``, ``dq``, ``ddq`` or ``waypoint_times``
            holds NaN or an infinity.
        InvalidArgumentError: values that are not real numbers (ragged
            lists, strings), or times ``t`` that do not strictly increase.
    """

    t: FloatArray
    q: FloatArray
    dq: FloatArray
    ddq: FloatArray
    joint_names: tuple[str, ...] = ()
    units: tuple[str, ...] = ()
    positions: FloatArray | None = None
    waypoint_times: FloatArray | None = None

    def __post_init__(self) -> None:
        t = _owned(self.t, "t")
        if t.ndim != 1:
            raise ShapeError("t", "shape (N,)", f"shape {t.shape}")
        arrays = {name: _owned(getattr(self, name), name) for name in ("q", "dq", "ddq")}
        shape = arrays["q"].shape
        if len(shape) < 2 or shape[-2] != t.shape[0]:
            raise ShapeError("q", f"shape (..., {t.shape[0]}, J)", f"shape {shape}")
        for name in ("dq", "ddq"):
            if arrays[name].shape != shape:
                raise ShapeError(name, f"shape {shape} like q", f"shape {arrays[name].shape}")
        check_finite(t, "t")
        check_increasing(t)
        object.__setattr__(self, "t", t)
        for name, values in arrays.items():
            check_finite(values, name)
            object.__setattr__(self, name, values)
        joints = shape[-1]
        object.__setattr__(self, "joint_names", self._names(joints))
        object.__setattr__(self, "units", self._units(joints))
        if self.positions is not None:
            positions = _owned(self.positions, "positions")
            if positions.shape != (*shape[:-1], 3):
                raise ShapeError(
                    "positions", f"shape {(*shape[:-1], 3)} [m]", f"shape {positions.shape}"
                )
            check_finite(positions, "positions")
            object.__setattr__(self, "positions", positions)
        if self.waypoint_times is not None:
            marks = _owned(self.waypoint_times, "waypoint_times")
            if marks.ndim != 1:
                raise ShapeError("waypoint_times", "shape (K,)", f"shape {marks.shape}")
            if not np.isfinite(marks).all():
                raise NonFiniteError("waypoint_times", "finite times [s]", repr(marks.tolist()))
            _check_marks(marks, t)
            object.__setattr__(self, "waypoint_times", marks)

    @classmethod
    def _sampled(
        cls,
        t: FloatArray,
        q: FloatArray,
        dq: FloatArray,
        ddq: FloatArray,
        joint_names: tuple[str, ...] = (),
    ) -> Trajectory:
        """A trajectory of the arrays a sampler has just made (the cycloid kernel).

        ``t``, ``q``, ``dq`` and ``ddq`` must be read-only views of new read-only
        arrays (a view cannot be made writable again) that nothing else holds, all
        finite by construction (the sampler checked its inputs and their range): they
        are kept as they are, not copied or scanned again, which would cost more than
        sampling them (3 x 64 MB for 1e4 moves of 200 samples of 4 joints).
        """
        times = t
        base = times.base
        if times.flags.writeable or times.ndim != 1 or (base is not None and base.flags.writeable):
            raise ShapeError("t", "a sealed array of sample times, shape (N,)", describe(t))
        shape = q.shape
        for name, values in (("q", q), ("dq", dq), ("ddq", ddq)):
            base = values.base
            if (
                values.shape != shape
                or len(shape) < 2
                or shape[-2] != times.shape[0]
                or values.flags.writeable
                or not isinstance(base, np.ndarray)
                or base.flags.writeable
            ):
                expected = f"a sealed sampler output of shape {shape}"
                raise ShapeError(name, expected, describe(values))
        self = object.__new__(cls)
        fields: dict[str, object] = {"t": times, "q": q, "dq": dq, "ddq": ddq}
        fields["joint_names"] = joint_names or tuple(f"joint{j + 1}" for j in range(shape[-1]))
        fields["units"] = ("rad",) * shape[-1]
        fields["positions"] = fields["waypoint_times"] = None
        for name, value in fields.items():
            object.__setattr__(self, name, value)
        return self

    def _fields(self) -> dict[str, Any]:
        """The constructor's keyword arguments that rebuild this trajectory."""
        return {
            "t": self.t,
            "q": self.q,
            "dq": self.dq,
            "ddq": self.ddq,
            "joint_names": self.joint_names,
            "units": self.units,
            "positions": self.positions,
            "waypoint_times": self.waypoint_times,
        }

    def __reduce__(self) -> tuple[Any, ...]:
        # Through the constructor: copies and pickles are sealed as the original is
        # (numpy pickles an array without its read-only flag).
        return (_rebuild, (Trajectory, self._fields()))

    def _summary(self) -> str:
        return _summary(self)

    def __str__(self) -> str:
        return f"Trajectory: {_summary(self)}"

    def __repr__(self) -> str:
        return f"<Trajectory: {_summary(self)}>"

    def _names(self, joints: int) -> tuple[str, ...]:
        names = self.joint_names
        if isinstance(names, str) or not isinstance(names, (tuple, list)):
            raise InvalidArgumentError("joint_names", "a tuple of strings", describe(names))
        if not names:
            return tuple(f"joint{j + 1}" for j in range(joints))
        if len(names) != joints or not all(isinstance(n, str) and n for n in names):
            raise InvalidArgumentError(
                "joint_names", f"{joints} non-empty strings", describe(tuple(names))
            )
        if len(set(names)) != joints:
            raise InvalidArgumentError("joint_names", "distinct names", describe(tuple(names)))
        return tuple(names)

    def _units(self, joints: int) -> tuple[str, ...]:
        units = self.units
        if isinstance(units, str) or not isinstance(units, (tuple, list)):
            raise InvalidArgumentError("units", "a tuple of 'rad' or 'm'", describe(units))
        if not units:
            return ("rad",) * joints
        if len(units) != joints or not all(u in JOINT_UNITS for u in units):
            raise InvalidArgumentError(
                "units", f"{joints} units, each 'rad' or 'm'", describe(tuple(units))
            )
        return tuple(units)

    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return int(self.t.shape[0])

    @property
    def n_joints(self) -> int:
        """Number of joints J."""
        return int(self.q.shape[-1])

    @property
    def duration(self) -> float:
        """Time from the first sample to the last [s]."""
        return float(self.t[-1] - self.t[0]) if self.t.size else 0.0

    def unit(self, joint: int, derivative: int = 0) -> str:
        """Unit of a joint's position (0), velocity (1) or acceleration (2), e.g. ``rad/s``.

        Args:
            joint: Joint index, from 0 to ``n_joints - 1`` (negative counts from the end).
            derivative: 0, 1 or 2.

        Raises:
            InvalidArgumentError: ``joint`` is not an index of a joint, or
                ``derivative`` is not 0, 1 or 2.
        """
        joints = len(self.units)
        index = as_int(joint, "joint", minimum=-joints, maximum=joints - 1)
        order = as_int(derivative, "derivative", minimum=0, maximum=2)
        return self.units[index] + ("", "/s", "/s^2")[order]

    def peak_velocity(self) -> FloatArray:
        """Largest ``|dq|`` over the samples [rad/s], shape ``(..., J)``."""
        return np.asarray(np.abs(self.dq).max(axis=-2))

    def peak_acceleration(self) -> FloatArray:
        """Largest ``|ddq|`` over the samples [rad/s^2], shape ``(..., J)``."""
        return np.asarray(np.abs(self.ddq).max(axis=-2))

    def save(self, path: str | Path) -> Path:
        """Write the trajectory to ``path``: ``.npz`` (exact) or ``.csv`` (one move).

        The CSV has a header of column names (``t``, the joint names, then
        ``<name>_velocity``, ``<name>_acceleration``, and ``x``, ``y``, ``z``
        when the tool positions are known) and a units line below it; numbers
        are written as Python's ``repr``, so they read back to the same floats.
        ``cukekin plan`` writes the same format.

        Args:
            path: File path; its suffix picks the format.

        Returns:
            The path written.
        """
        return _trajectory_io.save(self, path)

    def write_csv(
        self,
        stream: IO[str],
        *,
        angle: AngleUnit = "rad",
        number: Callable[[float], str] = repr,
        waypoints: bool = True,
    ) -> None:
        """Write one move as CSV to an open text stream: the format of :meth:`save`.

        Args:
            stream: A text stream (``sys.stdout``, an open file).
            angle: ``"rad"`` or ``"deg"``, the unit of the revolute joints'
                columns (the units line says which; :meth:`load` converts back).
            number: How each value is written (``repr`` reads back exactly).
            waypoints: Whether to write the ``# waypoint_times`` comment line.

        Raises:
            ShapeError: a batch of moves.
            InvalidArgumentError: a bad ``angle``.
        """
        _trajectory_io.write_csv(self, stream, (angle, number, waypoints))

    def csv_columns(self, angle: AngleUnit = "rad") -> tuple[list[str], list[str], FloatArray]:
        """The CSV's column names, units line and values, as :meth:`write_csv` writes them.

        Args:
            angle: ``"rad"`` or ``"deg"``, the unit of the revolute joints' columns.

        Returns:
            ``(header, units, table)``, the table of shape ``(N, columns)``.

        Raises:
            ShapeError: a batch of moves.
            InvalidArgumentError: a bad ``angle``.
        """
        return _trajectory_io.csv_table(self, angle)

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        """Read a trajectory written by :meth:`save` (``.npz`` or ``.csv``).

        A CSV's ``deg`` columns are converted to radians. An ``.npz`` whose
        arrays would decompress beyond ``MAX_NPZ_BYTES`` (1 GiB) is refused
        from its zip headers, before anything is inflated.

        Args:
            path: File path; its suffix picks the format.

        Returns:
            The trajectory.

        Raises:
            InvalidArgumentError: not a trajectory file (no zip, a missing
                field, object arrays, bad numbers), or one beyond the size cap;
                the message starts with ``path``.
            CukekinError: the file cannot be read.
        """
        return Trajectory(**_trajectory_io.load(path))

    def plot(self, *, axes: Any = None) -> Any:
        """Plot q, dq and ddq per joint against time, with units; waypoints marked.

        Needs matplotlib (``pip install cukekin[plot]``).

        Args:
            axes: Three matplotlib axes to draw into, or None for a new figure.

        Returns:
            The matplotlib figure.

        Raises:
            MissingDependency: matplotlib is not installed.
            ShapeError: a batch of moves (plot one: ``q[b]``).
        """
        return _trajectory_io.plot(self, axes)

    def show(self, arm: Any, scene: Any = None, **options: Any) -> Any:
        """Play the trajectory in a 3-D viewer in the browser (:class:`cukekin.Viewer`).

        Serves the page (``http://127.0.0.1:8080`` unless ``port=``), plays in
        a loop and waits until Ctrl-C; with ``block=False`` it returns the
        running viewer instead. Needs viser (``pip install cukekin[view]``).

        Args:
            arm: The arm the trajectory drives.
            scene: Obstacles and targets, as :class:`cukekin.Viewer` takes them.
            **options: ``port``, ``loop`` (default True), ``block`` (default True).

        Returns:
            The :class:`cukekin.Viewer` (closed once it has blocked).

        Raises:
            MissingDependency: viser is not installed.
        """
        from ._view_hook import viewer

        return viewer()(self, arm, scene, **options)


def _rebuild(cls: Any, fields: dict[str, Any]) -> Any:
    """Unpickle (and deep-copy) a trajectory through its constructor."""
    return cls(**fields)
