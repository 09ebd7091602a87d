"""A serial revolute arm: its D-H table, its URDF and its Pinocchio model."""

from __future__ import annotations

import functools
import threading
from typing import Any

import numpy as np
import pinocchio as pin

from .._errors import CukekinError, InvalidArgumentError, JointLimitError
from .._kin_core import DHKernel
from .._typing import BoolArray, FloatArray
from .._validate import as_float_array, describe
from ._dh import DHTable
from ._kinematics import batch_fk, batch_jacobian, batch_q, dh_kernel
from ._urdf import TOOL_FRAME, to_urdf

__all__ = ["Arm"]


class Arm:
    """A serial revolute arm built from a D-H table.

    The table is written as URDF (:func:`cukekin.to_urdf`) and loaded by
    Pinocchio. :meth:`fk` and :meth:`jacobian` are the compiled D-H product
    (one kernel for a single configuration and for batches), which the tests
    hold to Pinocchio's answers.
    Instances are safe to share between threads: each thread gets its own
    ``pinocchio.Data``.

    Args:
        table: The arm's D-H table.
        name: The robot's name in the URDF.

    Raises:
        InvalidArgumentError: ``table`` is not a DHTable.
    """

    def __init__(self, table: DHTable, name: str = "arm") -> None:
        if not isinstance(table, DHTable):
            raise InvalidArgumentError("table", "a DHTable", describe(table))
        self._dh = table
        self._urdf = to_urdf(table, name=name)
        try:
            self._model = pin.buildModelFromXML(self._urdf)
        except Exception as exc:  # Boost.Python / std exceptions
            raise CukekinError(f"Pinocchio could not load the generated URDF: {exc}") from exc
        self._tool_id = self._model.getFrameId(TOOL_FRAME)
        self._local = threading.local()

    @property
    def dh(self) -> DHTable:
        """The D-H table the arm was built from."""
        return self._dh

    @property
    def urdf(self) -> str:
        """The generated URDF text."""
        return self._urdf

    @property
    def model(self) -> Any:
        """The ``pinocchio.Model`` (shared; do not modify it)."""
        return self._model

    @property
    def n(self) -> int:
        """Number of joints."""
        return self._dh.n

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint names, base to tip."""
        return self._dh.names

    @property
    def lower(self) -> FloatArray:
        """Lower joint limits [rad], shape ``(n,)``."""
        return self._dh.lower

    @property
    def upper(self) -> FloatArray:
        """Upper joint limits [rad], shape ``(n,)``."""
        return self._dh.upper

    @property
    def velocity_limit(self) -> FloatArray:
        """Joint velocity limits [rad/s], shape ``(n,)``: planners stay under them."""
        return self._dh.velocity_limit

    @property
    def acceleration_limit(self) -> FloatArray:
        """Joint acceleration limits [rad/s^2], shape ``(n,)``: planners stay under them."""
        return self._dh.acceleration_limit

    @property
    def tool_frame_id(self) -> int:
        """Pinocchio frame index of the tool frame."""
        return int(self._tool_id)

    def as_yourdfpy(self, q: Any = None) -> Any:
        """The arm as a ``yourdfpy.URDF``, for its scene graph and viewers.

        ``urdf.show()`` draws the links' cylinders (with trimesh's viewer);
        ``urdf.scene`` exports to any format trimesh writes.

        Args:
            q: Joint values [rad], shape ``(n,)``, to pose it at; zeros if None.

        Returns:
            A ``yourdfpy.URDF`` parsed from :attr:`urdf` (no meshes to load).
        """
        import io

        import yourdfpy

        robot = yourdfpy.URDF.load(
            io.StringIO(self._urdf), load_meshes=False, build_collision_scene_graph=False
        )
        if q is not None:
            values = self.check_q(q)
            if values.shape != (self.n,):
                raise InvalidArgumentError("q", f"shape ({self.n},)", f"shape {values.shape}")
            robot.update_cfg(values)
        return robot

    def data(self) -> Any:
        """This thread's ``pinocchio.Data`` for :attr:`model`."""
        data = getattr(self._local, "data", None)
        if data is None:
            data = self._model.createData()
            self._local.data = data
        return data

    def check_q(self, q: Any, name: str = "q") -> FloatArray:
        """Validate joint values.

        Args:
            q: Joint values [rad], shape ``(n,)`` or ``(..., n)``.
            name: Argument name for messages.

        Returns:
            ``q`` as a float64 array.

        Raises:
            ShapeError: the last axis is not ``n`` long.
            InvalidArgumentError: not real numbers.
            NonFiniteError: NaN or infinite entries.
        """
        return as_float_array(q, name, last=self.n)

    def fk(self, q: Any) -> FloatArray:
        """Base-to-tool transform.

        Args:
            q: Joint values [rad], shape ``(n,)`` or ``(..., n)``.

        Returns:
            ``transform_tool_to_base``: shape ``(4, 4)`` or ``(..., 4, 4)``;
            maps tool-frame coordinates to base-frame coordinates [m].
        """
        out: FloatArray | None = self._kin_dh.fk1(q)  # a plain (n,) float64: ~0.3 us
        if out is None:
            out = self._batch_fk(batch_q(q, self._dh.n))
        return out

    def jacobian(self, q: Any) -> FloatArray:
        """Tool-point Jacobian in base-frame axes.

        Args:
            q: Joint values [rad], shape ``(n,)`` or ``(..., n)``.

        Returns:
            ``jacobian_world_aligned``: shape ``(6, n)`` or ``(..., 6, n)``;
            rows 0-2 the linear velocity of the tool point [m/s per rad/s],
            rows 3-5 the angular velocity [rad/s per rad/s], in base-frame
            axes (Pinocchio's LOCAL_WORLD_ALIGNED).
        """
        out: FloatArray | None = self._kin_dh.jacobian1(q)
        if out is None:
            out = self._batch_jacobian(batch_q(q, self._dh.n))
        return out

    @functools.cached_property
    def _kin_dh(self) -> DHKernel:
        """The compiled kernel of the table (looked up once, then an attribute)."""
        return dh_kernel(self._dh)

    def _batch_fk(self, q: FloatArray) -> FloatArray:
        """Compiled FK of a validated batch ``(..., n)`` (subclasses may specialise)."""
        return batch_fk(self._dh, q)

    def _batch_jacobian(self, q: FloatArray) -> FloatArray:
        """Compiled Jacobian of a validated batch ``(..., n)`` (subclasses may specialise)."""
        return batch_jacobian(self._dh, q)

    def within_limits(self, q: Any) -> BoolArray:
        """Whether each configuration lies inside the joint limits (inclusive).

        Args:
            q: Joint values [rad], shape ``(..., n)``.

        Returns:
            Booleans, shape ``(...)``.
        """
        q = self.check_q(q)
        inside: BoolArray = np.all((q >= self._dh.lower) & (q <= self._dh.upper), axis=-1)
        return inside

    def require_within_limits(self, q: Any, name: str = "q") -> FloatArray:
        """Return ``q`` if every configuration is inside the limits, else raise.

        Args:
            q: Joint values [rad], shape ``(n,)`` or ``(..., n)``.
            name: Argument name for messages.

        Raises:
            JointLimitError: for the first joint value outside its limits.
        """
        values = self.check_q(q, name)
        lower, upper = self._dh.lower, self._dh.upper
        outside = (values < lower) | (values > upper)
        if outside.any():
            index = tuple(np.argwhere(outside)[0])
            j = int(index[-1])
            raise JointLimitError(
                self._dh.names[j], float(values[index]), float(lower[j]), float(upper[j])
            )
        return values

    def __repr__(self) -> str:
        return f"{type(self).__name__}(n={self.n}, convention={self._dh.convention!r})"
