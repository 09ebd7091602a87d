"""The sampled joint trajectory value: times, angles, velocities, accelerations."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._errors import InvalidArgumentError, NonFiniteError, ShapeError
from .._typing import FloatArray
from .._validate import as_float_array, as_int, check_finite, describe

__all__ = ["JOINT_UNITS", "Trajectory"]

JOINT_UNITS = ("rad", "m")
"""Units a joint's position may have: revolute [rad] or prismatic [m]."""


def _owned(value: Any, name: str) -> FloatArray:
    """A read-only copy of ``value`` (memory order kept): never a view of the caller's buffer."""
    array = np.asarray(value)
    if array.dtype.kind != "f":
        array = as_float_array(array, name, finite=False)
    owned = np.array(array, order="K", copy=True)
    owned.setflags(write=False)
    # A view of the sealed copy: numpy lets an owner be made writable again, a view of a
    # read-only owner never.
    view: FloatArray = owned.view()
    view.setflags(write=False)
    return view


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Sampled joint trajectory (one move, a batch of moves, or a cycle).

    Attributes:
        t: Sample times [s], shape ``(N,)``, increasing.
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
    buffers it was made from leaves it as it was.

    Raises:
        ShapeError: the arrays' shapes do not agree.
        NonFiniteError: ``t``, ``q``, ``dq``, ``ddq`` or ``waypoint_times``
            holds NaN or an infinity.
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
        shape = np.shape(self.q)
        if len(shape) < 2 or shape[-2] != t.shape[0]:
            raise ShapeError("q", f"shape (..., {t.shape[0]}, J)", f"shape {shape}")
        for name in ("dq", "ddq"):
            if np.shape(getattr(self, name)) != shape:
                raise ShapeError(
                    name, f"shape {shape} like q", f"shape {np.shape(getattr(self, name))}"
                )
        check_finite(t, "t")
        object.__setattr__(self, "t", t)
        for name in ("q", "dq", "ddq"):
            values = _owned(getattr(self, name), name)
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
            object.__setattr__(self, "positions", positions)
        if self.waypoint_times is not None:
            marks = _owned(self.waypoint_times, "waypoint_times")
            if marks.ndim != 1:
                raise ShapeError("waypoint_times", "shape (K,)", f"shape {marks.shape}")
            if not np.isfinite(marks).all():
                raise NonFiniteError("waypoint_times", "finite times [s]", repr(marks.tolist()))
            object.__setattr__(self, "waypoint_times", marks)

    @classmethod
    def _sampled(cls, t: FloatArray, q: FloatArray, dq: FloatArray, ddq: FloatArray) -> Trajectory:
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
        fields["joint_names"] = tuple(f"joint{j + 1}" for j in range(shape[-1]))
        fields["units"] = ("rad",) * shape[-1]
        fields["positions"] = fields["waypoint_times"] = None
        for name, value in fields.items():
            object.__setattr__(self, name, value)
        return self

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
        ``d<name>``, ``dd<name>``, and ``x``, ``y``, ``z`` when the tool
        positions are known) and a units line below it; numbers are written
        with 17 significant digits, so they read back to the same floats.

        Args:
            path: File path; its suffix picks the format.

        Returns:
            The path written.
        """
        from ._trajectory_io import save

        return save(self, path)

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        """Read a trajectory written by :meth:`save` (``.npz`` or ``.csv``).

        Args:
            path: File path; its suffix picks the format.

        Returns:
            The trajectory.
        """
        from ._trajectory_io import load

        return load(path)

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
        from ._trajectory_io import plot

        return plot(self, axes)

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
