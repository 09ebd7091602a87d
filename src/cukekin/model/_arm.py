"""A serial arm on any Pinocchio model (a D-H table, a URDF, a model): FK, Jacobian, IK.

It holds a ``pinocchio.Model`` and its copy in the compiled core
(``cukekin._pin_core``), which serves one configuration and batches ``(..., nq)``
over the cores.
"""

from __future__ import annotations

import functools
import os
import threading
from typing import Any

import numpy as np
import pinocchio as pin

from .._errors import CukekinError, FrameNotFound, InvalidArgumentError, JointLimitError
from .._kin_core import DHKernel
from .._typing import BoolArray, FloatArray
from .._validate import as_float_array, describe, readonly
from ._dh import DHTable
from ._ik_hook import ik_solver
from ._kinematics import batch_fk, batch_jacobian, batch_q, dh_kernel
from ._pinocchio import (
    core_fk,
    core_jacobian,
    core_model_from_pinocchio,
    core_model_from_urdf,
    load_urdf,
    read_urdf,
)
from ._pinocchio import fk_se3 as _fk_se3
from ._urdf import TOOL_FRAME, to_urdf
from ._velocity import joint_velocity as _joint_velocity
from ._yourdfpy import as_yourdfpy as _as_yourdfpy

__all__ = ["Arm"]


class Arm:
    """A serial arm: a Pinocchio model and its tool frame.

    ``Arm(table)`` builds the arm of a D-H table (written as URDF by
    :func:`cukekin.to_urdf`);
    :meth:`from_urdf` and :meth:`from_model` take any robot. Configurations are
    Pinocchio's: ``q`` has ``nq`` entries (a continuous joint takes two, its
    cosine and sine) and Jacobians ``nv`` columns. Instances are safe to share
    between threads. A D-H arm's :meth:`fk` and :meth:`jacobian` are the
    compiled D-H product; any other arm's are the compiled chain of its tool
    frame (Pinocchio's algorithms where a joint on it is not revolute,
    continuous or prismatic); one kernel for a single configuration and a batch.

    Args:
        table: The arm's D-H table.
        name: The robot's name in the URDF.

    Raises:
        InvalidArgumentError: ``table`` is not a DHTable.
    """

    def __init__(self, table: DHTable, name: str = "arm") -> None:
        if not isinstance(table, DHTable):
            raise InvalidArgumentError("table", "a DHTable", describe(table))
        urdf = to_urdf(table, name=name)
        self._setup(load_urdf(urdf), core_model_from_urdf(urdf), TOOL_FRAME, urdf, table)

    @classmethod
    def from_urdf(cls, urdf: str | os.PathLike[str], tool_frame: str) -> Arm:
        """The arm of a URDF (a path or the URDF text itself).

        Args:
            urdf: A URDF file's path, or URDF text (starting with ``<``).
            tool_frame: Name of the frame the arm positions (a link or joint of
                the URDF, e.g. ``"tool0"``).

        Returns:
            An :class:`Arm` whose batches run in the compiled core.

        Raises:
            InvalidArgumentError: ``urdf`` is neither text nor a readable file.
            CukekinError: Pinocchio could not parse it.
            FrameNotFound: ``tool_frame`` is not a frame (the message lists them).
        """
        text = read_urdf(urdf)
        arm = cls.__new__(cls)
        Arm._setup(arm, load_urdf(text), core_model_from_urdf(text), tool_frame, text, None)
        return arm

    @classmethod
    def from_model(cls, model: Any, tool_frame: str) -> Arm:
        """The arm of any ``pinocchio.Model`` (copied: later edits do not reach it).

        Args:
            model: A ``pinocchio.Model``.
            tool_frame: Name of the frame the arm positions.

        Returns:
            An :class:`Arm` whose batches run in the compiled core.

        Raises:
            InvalidArgumentError: ``model`` is not a ``pinocchio.Model``, or has
                mimic joints (Pinocchio cannot copy them).
            FrameNotFound: ``tool_frame`` is not a frame (the message lists them).
        """
        if not isinstance(model, pin.Model):
            raise InvalidArgumentError("model", "a pinocchio.Model", describe(model))
        arm = cls.__new__(cls)
        Arm._setup(arm, pin.Model(model), core_model_from_pinocchio(model), tool_frame, None, None)
        return arm

    def _setup(
        self, model: Any, core: Any, tool_frame: str, urdf: str | None, table: DHTable | None
    ) -> None:
        frames = [f.name for f in model.frames]
        if not isinstance(tool_frame, str):
            raise InvalidArgumentError("tool_frame", "a frame name (str)", describe(tool_frame))
        if tool_frame not in frames:
            raise FrameNotFound(tool_frame, frames, argument="tool_frame")
        if model.nq == 0:
            raise InvalidArgumentError("model", "a model with a moving joint", "only fixed joints")
        self._model = model
        self._core = core
        self._dh = table
        self._urdf = urdf
        self._tool_frame = tool_frame
        self._tool_id = int(model.getFrameId(tool_frame))
        self._local = threading.local()
        bounded = np.array(core.bounded(), dtype=bool)
        inf = np.full(model.nq, np.inf)
        if table is not None:
            lower, upper = table.lower, table.upper
            names = table.names
            velocity, acceleration = table.velocity_limit, table.acceleration_limit
        else:
            lower = readonly(np.where(bounded, np.array(core.lower()), -inf))
            upper = readonly(np.where(bounded, np.array(core.upper()), inf))
            names = tuple(core.joint_names())
            velocity = readonly(np.array(core.velocity_limit(), dtype=np.float64))
            acceleration = readonly(np.full(model.nv, np.inf))
        self._lower: FloatArray = lower
        self._upper: FloatArray = upper
        self._names: tuple[str, ...] = names
        self._velocity: FloatArray = velocity
        self._acceleration: FloatArray = acceleration

    @property
    def dh(self) -> DHTable:
        """The D-H table the arm was built from.

        Raises:
            CukekinError: the arm came from a URDF or a model, not a D-H table.
        """
        if self._dh is None:
            raise CukekinError("this arm was built from a URDF or a Pinocchio model: no D-H table")
        return self._dh

    @property
    def urdf(self) -> str:
        """The URDF text (generated for a D-H arm).

        Raises:
            CukekinError: the arm came from :meth:`from_model`.
        """
        if self._urdf is None:
            raise CukekinError("this arm was built from a Pinocchio model: no URDF text")
        return self._urdf

    @property
    def model(self) -> Any:
        """The ``pinocchio.Model`` (shared; do not modify it)."""
        return self._model

    @property
    def n(self) -> int:
        """Number of configuration values ``nq`` (the number of joints of a D-H arm)."""
        return int(self._model.nq)

    @property
    def nv(self) -> int:
        """Number of velocity values (Jacobian columns); ``n`` for revolute arms."""
        return int(self._model.nv)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the moving joints, base to tip."""
        return self._names

    @property
    def lower(self) -> FloatArray:
        """Lower position limits [rad or m], shape ``(n,)``; -inf where unbounded."""
        return self._lower

    @property
    def upper(self) -> FloatArray:
        """Upper position limits [rad or m], shape ``(n,)``; +inf where unbounded."""
        return self._upper

    @property
    def velocity_limit(self) -> FloatArray:
        """Joint velocity limits [rad/s or m/s], shape ``(nv,)``: planners stay under them."""
        return self._velocity

    @property
    def acceleration_limit(self) -> FloatArray:
        """Joint acceleration limits [rad/s^2], shape ``(nv,)``; inf where unknown (URDF)."""
        return self._acceleration

    @property
    def tool_frame(self) -> str:
        """Name of the tool frame."""
        return self._tool_frame

    @property
    def approach_column(self) -> int:
        """Column of the tool frame's rotation along which the tool approaches a target.

        2 (the tool's z axis, the flange normal of the usual D-H and URDF
        conventions); the cucumber arm overrides it with 0 (its wrist link).
        """
        return 2

    @property
    def tool_frame_id(self) -> int:
        """Pinocchio frame index of the tool frame."""
        return self._tool_id

    as_yourdfpy = _as_yourdfpy  # the URDF as a yourdfpy scene graph, model/_yourdfpy.py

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
        return _owned(self._q(q, name), q)

    def _q(self, q: Any, name: str = "q") -> FloatArray:
        """:meth:`check_q` without the copy: possibly a view of ``q`` (not to be kept)."""
        return as_float_array(q, name, last=self.n)

    def fk(self, q: Any) -> FloatArray:
        """Base-to-tool transform.

        Args:
            q: Joint values [rad], shape ``(n,)`` or ``(..., n)``.

        Returns:
            ``transform_tool_to_base``: shape ``(4, 4)`` or ``(..., 4, 4)``;
            maps tool-frame coordinates to base-frame coordinates [m].
        """
        if self._dh is not None:
            out: FloatArray | None = self._kin_dh.fk1(q)  # a plain (n,) float64: ~0.3 us
            return self._batch_fk(batch_q(q, self._dh.n)) if out is None else out
        single: FloatArray | None = self._core.fk1(self._tool_id, q)  # a plain (n,): ~0.5 us
        return self._batch_fk(self._q(q)) if single is None else single

    fk_se3 = _fk_se3  # one tool pose as a pinocchio.SE3, model/_pinocchio.py

    def jacobian(self, q: Any) -> FloatArray:
        """Tool-point Jacobian in base-frame axes.

        Args:
            q: Joint values [rad], shape ``(n,)`` or ``(..., n)``.

        Returns:
            ``jacobian_world_aligned``: shape ``(6, nv)`` or ``(..., 6, nv)``;
            rows 0-2 the linear velocity of the tool point [m/s per rad/s],
            rows 3-5 the angular velocity [rad/s per rad/s], in base-frame
            axes (Pinocchio's LOCAL_WORLD_ALIGNED).
        """
        if self._dh is not None:
            out: FloatArray | None = self._kin_dh.jacobian1(q)
            return self._batch_jacobian(batch_q(q, self._dh.n)) if out is None else out
        single: FloatArray | None = self._core.jacobian1(self._tool_id, q)
        return self._batch_jacobian(self._q(q)) if single is None else single

    @functools.cached_property
    def _kin_dh(self) -> DHKernel:
        """The compiled kernel of the D-H table (looked up once, then an attribute)."""
        return dh_kernel(self.dh)

    def _batch_fk(self, q: FloatArray) -> FloatArray:
        """FK of a validated batch (subclasses and the D-H kernels may specialise)."""
        if self._dh is not None:
            return batch_fk(self._dh, q)
        return core_fk(self._core, self._tool_id, q)

    def _batch_jacobian(self, q: FloatArray) -> FloatArray:
        """Jacobian of a validated batch (subclasses and the D-H kernels may specialise)."""
        if self._dh is not None:
            return batch_jacobian(self._dh, q)
        return core_jacobian(self._core, self._tool_id, q, self.nv)

    def within_limits(self, q: Any) -> BoolArray:
        """Whether each configuration lies inside the joint limits (inclusive).

        Args:
            q: Joint values [rad], shape ``(..., n)``.

        Returns:
            Booleans, shape ``(...)``.
        """
        q = self._q(q)
        inside: BoolArray = np.all((q >= self._lower) & (q <= self._upper), axis=-1)
        return inside

    def require_within_limits(self, q: Any, name: str = "q") -> FloatArray:
        """Return ``q`` if every configuration is inside the limits, else raise.

        Args:
            q: Joint values [rad], shape ``(n,)`` or ``(..., n)``.
            name: Argument name for messages.

        Returns:
            ``q`` as a float64 array of its own (never a view of ``q``).

        Raises:
            JointLimitError: for the first joint value outside its limits.
        """
        values = self._q(q, name)
        lower, upper = self._lower, self._upper
        outside = (values < lower) | (values > upper)
        if outside.any():
            index = tuple(np.argwhere(outside)[0])
            j = int(index[-1])
            joint = self._names[j] if len(self._names) == self.n else f"q[{j}]"
            raise JointLimitError(
                joint, float(values[index]), float(lower[j]), float(upper[j]), argument=name
            )
        return _owned(values, q)

    def ik(self, target: Any, *args: Any, **options: Any) -> Any:
        """Numerical IK of the tool frame, batched in the compiled core.

        Levenberg-Marquardt with a damping floor, steps projected onto the
        joint limits and seeded random restarts (:func:`cukekin.solve_ik`
        documents every option). Subclasses with a closed form (the cucumber
        arm) override it.

        Args:
            target: Tool positions [m], shape ``(..., 3)``; tool poses
                (``transform_tool_to_base``), shape ``(..., 4, 4)``; a
                ``pinocchio.SE3`` or a list of them.
            *args: None accepted (the options are keyword-only).
            **options: ``q_near``, ``weights``, ``tolerance``,
                ``max_iterations``, ``restarts``, ``seed``, ``strict``.

        Returns:
            An :class:`IKSolution` with per-target status and residual; ``q``
            is NaN where not ok.
        """
        if args:
            raise InvalidArgumentError("ik", "keyword options after the target", f"{args!r}")
        return ik_solver()(self, target, **options)

    def _ik_core(self) -> Any:  # the compiled model the numerical IK runs on
        return self._core

    def __repr__(self) -> str:
        if self._dh is not None:
            return f"{type(self).__name__}(n={self.n}, convention={self._dh.convention!r})"
        return f"{type(self).__name__}(n={self.n}, tool_frame={self._tool_frame!r})"

    joint_velocity = _joint_velocity  # velocity IK (damped least squares), model/_velocity.py


def _owned(values: FloatArray, given: Any) -> FloatArray:
    """``values`` (converted from ``given``), copied if it may share ``given``'s memory."""
    if values.base is None and values is not given:
        return values
    copy: FloatArray = np.array(values)
    return copy
