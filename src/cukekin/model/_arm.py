"""A serial arm on any Pinocchio model (a D-H table, a URDF, a model): FK, Jacobian, IK.

It holds a ``pinocchio.Model`` and its copy in the compiled core
(``cukekin._core.robot``), which serves one configuration and batches ``(..., nq)``
over the cores.
"""

from __future__ import annotations

import functools
import os
import threading
import warnings
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np
import pinocchio as pin

from .._errors import (
    CukekinError,
    FrameNotFound,
    InvalidArgumentError,
    JointLimitError,
    ShapeError,
)
from .._typing import ArrayLike, BoolArray, FloatArray, RealLike
from .._validate import as_float_array, describe, frozen
from ._dh import DHTable
from ._dh_json import dh_table_from_dict, dh_table_to_dict, load_dh_table
from ._kinematics import Kinematics, choose_kinematics
from ._pinocchio import (
    check_model,
    core_model_from_pinocchio,
    frame_id,
    load_urdf_models,
    read_urdf,
)
from ._summary import summary
from ._unit_joints import UnitSpan, check_unit_spans, unit_spans, unit_tolerance
from ._urdf import TOOL_FRAME, to_urdf
from ._urdf_check import check_urdf
from ._velocity import joint_velocity as _joint_velocity
from ._yourdfpy import as_yourdfpy as _as_yourdfpy

__all__ = ["TOOL_Z_COLUMN", "Arm"]

TOOL_Z_COLUMN = 2  # Arm.approach_column: the tool's z axis (every arm's but the cucumber arm's)


def _deprecated(name: str, instead: str) -> None:
    warnings.warn(
        f"Arm.{name} is deprecated (the cucumber arm's notion, not every arm's): {instead}",
        DeprecationWarning,
        stacklevel=3,
    )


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

    _paper_gripper: ClassVar[bool] = False  # CucumberArm: True
    # The instance attributes the library sets (in its constructors, or cached on first
    # use); a subclass's own attributes are the others, and they pickle with it.
    _LIBRARY_STATE: ClassVar[frozenset[str]] = frozenset(
        {
            "_acceleration",
            "_core",
            "_dh",
            "_kinematics",
            "_local",
            "_lower",
            "_model",
            "_name",
            "_names",
            "_tool_frame",
            "_tool_id",
            "_units",
            "_upper",
            "_urdf",
            "_velocity",
            "ik_solver",
        }
    )

    def __init__(self, table: DHTable, name: str = "arm") -> None:
        if not isinstance(table, DHTable):
            raise InvalidArgumentError("table", "a DHTable", describe(table))
        urdf = to_urdf(table, name=name)
        self._name = name
        self._setup(*load_urdf_models(urdf), TOOL_FRAME, urdf, table)

    @classmethod
    def from_urdf(cls, urdf: str | os.PathLike[str], tool_frame: str | None = None) -> Arm:
        """The arm of a URDF (a path or the URDF text itself).

        The text is checked before Pinocchio parses it
        (``cukekin.model._urdf_check``): a chain deeper than
        :data:`MAX_URDF_DEPTH` joints, an axis of zero length and
        ``lower > upper`` are refused; other axes are normalised to unit
        length; ``<mimic>`` joints are honoured (they follow their primary and
        take no entry of ``q``); where Pinocchio refuses the mimic model (a
        mimic joint whose primary is not on its chain, as in Talos), the URDF is
        loaded without mimic and a :class:`UserWarning` names the mimic joints
        left as free coordinates. A joint's ``velocity="0"`` means no limit
        (infinite :attr:`velocity_limit`, as an unset velocity), not a joint
        that cannot move. Files are read up to
        :data:`cukekin.model._pinocchio.MAX_URDF_BYTES` (64 MiB); Pinocchio parses
        on a thread of its own with a 64 MiB stack, whatever the caller's.

        Args:
            urdf: A URDF file's path, or URDF text (starting with ``<``).
            tool_frame: Name of the frame the arm positions (a link or joint of
                the URDF, e.g. ``"tool0"``). None (the default): the last link
                of the longest chain (the first in the file among equally deep
                ones); :attr:`tool_frame` and ``repr(arm)`` say which.

        Returns:
            An :class:`Arm` whose batches run in the compiled core.

        Raises:
            InvalidArgumentError: ``urdf`` is neither text nor a readable file,
                or is refused by the check above (the message names the joint).
            CukekinError: the text is not XML, or Pinocchio could not parse it.
            FrameNotFound: ``tool_frame`` is not a frame (the message lists them).

        Example:
            >>> import cukekin
            >>> urdf = cukekin.to_urdf(cukekin.CucumberArm().dh)
            >>> cukekin.Arm.from_urdf(urdf)
            Arm(n=4, tool_frame='tool')
        """
        checked = check_urdf(read_urdf(urdf))
        text = checked.text
        frame = checked.tool_frame if tool_frame is None else tool_frame
        arm = cls.__new__(cls)
        Arm._setup(arm, *load_urdf_models(text), frame, text, None)
        return arm

    @classmethod
    def from_dh_json(cls, path: str | os.PathLike[str]) -> Arm:
        """The arm of a D-H table saved as JSON (:func:`cukekin.save_dh_table`).

        Args:
            path: The JSON file.

        Returns:
            ``Arm(load_dh_table(path))``.

        Raises:
            InvalidArgumentError: the file cannot be read or is not a D-H table
                (the message names the field).
        """
        return cls(load_dh_table(path))

    @classmethod
    def from_model(cls, model: Any, tool_frame: str) -> Arm:
        """The arm of any ``pinocchio.Model`` (copied: later edits do not reach it).

        Args:
            model: A ``pinocchio.Model``.
            tool_frame: Name of the frame the arm positions.

        Returns:
            An :class:`Arm` whose batches run in the compiled core.

        Raises:
            InvalidArgumentError: ``model`` is not a ``pinocchio.Model``, has
                mimic joints (Pinocchio cannot copy them), or its indices do not
                fit together (a frame's parent joint, a joint's ``idx_q`` or
                ``idx_v``, a parent or support entry out of range).
            FrameNotFound: ``tool_frame`` is not a frame (the message lists them).
        """
        if not isinstance(model, pin.Model):
            raise InvalidArgumentError("model", "a pinocchio.Model", describe(model))
        if not isinstance(tool_frame, str):
            raise InvalidArgumentError("tool_frame", "a frame name (str)", describe(tool_frame))
        core = core_model_from_pinocchio(model)  # first: it checks the indices
        check_model(model)
        arm = cls.__new__(cls)
        Arm._setup(arm, pin.Model(model), core, tool_frame, None, None)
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
        self._tool_id = frame_id(model, tool_frame)
        self._units = unit_spans(model)
        self._local = threading.local()
        bounded = np.array(core.bounded(), dtype=bool)
        inf = np.full(model.nq, np.inf)
        if table is not None:
            lower, upper = table.lower, table.upper
            names = table.names
            velocity, acceleration = table.velocity_limit, table.acceleration_limit
        else:
            lower = frozen(np.where(bounded, np.array(core.lower()), -inf))
            upper = frozen(np.where(bounded, np.array(core.upper()), inf))
            names = tuple(core.joint_names())
            given = np.array(core.velocity_limit(), dtype=np.float64)
            # URDF velocity="0" (or unset): no limit, as in URDF's convention.
            velocity = frozen(np.where(given == 0.0, np.inf, given))
            acceleration = frozen(np.full(model.nv, np.inf))
        self._lower: FloatArray = lower
        self._upper: FloatArray = upper
        self._names: tuple[str, ...] = names
        self._velocity: FloatArray = velocity
        self._acceleration: FloatArray = acceleration
        self._kinematics: Kinematics = self._choose_kinematics()

    def _choose_kinematics(self) -> Kinematics:
        """The FK and Jacobian kernels of this arm (subclasses give their own closed form).

        :func:`cukekin.model._kinematics.choose_kinematics` says which.
        """
        return choose_kinematics(self._dh, self._core, self._tool_id, bool(self._units), self._q)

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
    def paper_gripper(self) -> bool:
        """Whether :class:`cukekin.CollisionChecker` gives the arm the paper's gripper.

        The checker's hook: the paper's gripper and cutter when no end-effector is asked
        for (True for the cucumber arm and an arm locked from it); any other arm gets no
        end-effector geometry of its own.
        """
        return self._paper_gripper

    @property
    def unit_spans(self) -> tuple[UnitSpan, ...]:
        """The slices of ``q`` that must be unit vectors, ``(start, stop, joint)`` each.

        A continuous joint's ``(cos, sin)``, a spherical joint's or a free
        flyer's quaternion (:meth:`check_q` refuses a ``q`` whose slice is off
        the unit norm); empty for an arm of revolute and prismatic joints, the
        only kind whose ``q`` may be sampled and interpolated linearly.
        """
        return self._units

    @property
    def has_urdf(self) -> bool:
        """Whether the arm has URDF text (:attr:`urdf`): False for :meth:`from_model`'s."""
        return self._urdf is not None

    @property
    def core(self) -> Any:
        """The arm's compiled model (``cukekin._core.robot.Robot``), which its kernels share.

        Read-only and shared between threads; what :class:`cukekin.NumericIK` and the
        collision checker run on.
        """
        return self._core

    @property
    def approach_column(self) -> int:
        """Deprecated: the cucumber arm's notion; see :func:`cukekin.approach_column`.

        2 (the tool's z axis, the flange normal of the usual D-H and URDF
        conventions).
        """
        _deprecated("approach_column", "use cukekin.approach_column(arm)")
        return TOOL_Z_COLUMN

    @property
    def tool_frame_id(self) -> int:
        """Pinocchio frame index of the tool frame."""
        return self._tool_id

    def as_yourdfpy(self, q: Any = None) -> Any:
        """The arm as a ``yourdfpy.URDF``, for its scene graph and viewers.

        ``urdf.show()`` draws the links' cylinders (with trimesh's viewer);
        ``urdf.scene`` exports to any format trimesh writes.

        Args:
            q: Joint values [rad], shape ``(n,)``, to pose it at; zeros if None.

        Returns:
            A ``yourdfpy.URDF`` parsed from :attr:`urdf` (no meshes to load).

        Raises:
            InvalidArgumentError: ``q`` is not one configuration.
        """
        values = None
        if q is not None:
            values = self.check_q(q)
            if values.shape != (self.n,):
                raise InvalidArgumentError("q", f"shape ({self.n},)", f"shape {values.shape}")
        return _as_yourdfpy(self.urdf, values)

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
            InvalidArgumentError: not real numbers, or the ``(cos, sin)`` of a
                continuous joint or a quaternion (free flyer, spherical joint)
                whose norm is off 1 by more than 1e-9 (float32 ``q``: 1.9e-6, its
                rounding; see ``model._unit_joints.unit_tolerance``): refused, never
                normalised (the message names the joint).
            NonFiniteError: NaN or infinite entries.
        """
        return _unaliased(self._q(q, name), q)

    def _q(self, q: Any, name: str = "q") -> FloatArray:
        """:meth:`check_q` without the copy: possibly a view of ``q`` (not to be kept)."""
        values = as_float_array(q, name, last=self.n)
        if self._units:
            check_unit_spans(values, self._units, name, unit_tolerance(getattr(q, "dtype", None)))
        return values

    def fk(self, q: Any) -> FloatArray:
        """Base-to-tool transform.

        Args:
            q: Joint values [rad], shape ``(n,)`` or ``(..., n)``.

        Returns:
            ``transform_tool_to_base``: shape ``(4, 4)`` or ``(..., 4, 4)``;
            maps tool-frame coordinates to base-frame coordinates [m].
        """
        kin = self._kinematics
        out = kin.fk1(q)  # a plain (n,) float64: one kernel call
        return kin.fk(kin.rows(q)) if out is None else out

    def fk_se3(self, q: Any) -> Any:
        """The tool pose of one configuration as a ``pinocchio.SE3``.

        Args:
            q: Joint values, shape ``(n,)``.

        Returns:
            ``pinocchio.SE3(fk(q))``, the tool-to-base transform.

        Raises:
            ShapeError: ``q`` is not one configuration.
        """
        values = self.check_q(q)
        if values.shape != (self.n,):
            raise ShapeError("q", f"shape ({self.n},)", f"shape {values.shape}")
        return pin.SE3(self.fk(values))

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
        kin = self._kinematics
        out = kin.jacobian1(q)
        return kin.jacobian(kin.rows(q)) if out is None else out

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
        return _unaliased(values, q)

    def ik(
        self,
        target: Any,
        *,
        pitch: float | ArrayLike = 0.0,
        q_near: Any = None,
        strict: bool = False,
        **options: Any,
    ) -> Any:
        """Joint values that put the tool frame on ``target``: the arm's own solver.

        Forwards to :attr:`ik_solver`: here a :class:`cukekin.NumericIK`, the
        numerical IK of the tool frame, batched in the compiled core
        (Levenberg-Marquardt with a damping floor, steps projected onto the joint
        limits and seeded random restarts). The cucumber arm's is the paper's
        closed form (:meth:`cukekin.CucumberArm.ik`).

        Args:
            target: Tool positions [m], shape ``(..., 3)``, or tool poses
                (``transform_tool_to_base``), shape ``(..., 4, 4)``, a
                ``pinocchio.SE3`` or a list of them.
            pitch: 0.0, the only value an arm other than the cucumber arm takes
                (kept so that one call serves every arm).
            q_near: Seed configuration(s) [rad], ``(nq,)`` or ``(..., nq)``; the
                joints whose limits span a turn or more come back as the turn of
                the solution nearest it (:meth:`cukekin.NumericIK.solve`).
            strict: Raise for the first target not solved.
            **options: :class:`cukekin.IKOptions` fields (``weights``,
                ``equality``, ``tolerance``, ``damping``, ``max_iterations``,
                ``restarts``, ``seed``), each None for its default.

        Returns:
            A :class:`NumericIKSolution` with per-target status and residual;
            ``q`` is NaN where not ok.

        Raises:
            InvalidArgumentError: ``pitch`` is not 0.0, or a bad option.
            UnreachableTarget: with ``strict``, for an unsolved target.
        """
        if not (type(pitch) is float and pitch == 0.0) and not _is_zero(pitch):
            raise InvalidArgumentError(
                "pitch", "0.0 for an arm other than the cucumber arm", describe(pitch)
            )
        solver = self.ik_solver.replace(**options) if options else self.ik_solver
        return solver.solve(target, q_near=q_near, strict=strict)

    @functools.cached_property
    def ik_solver(self) -> Any:
        """The solver :meth:`ik` forwards to: a :class:`cukekin.NumericIK` of the defaults.

        (The cucumber arm's is its closed form, :class:`cukekin.ClosedFormIK`.)
        """
        # Imported here: NumericIK solves for an Arm (it imports this module), and the base
        # class names its default solver (tests/test_layering.py: a sanctioned deferred edge).
        from ._numeric_ik import NumericIK

        return NumericIK(self)

    @property
    def takes_pitch(self) -> bool:
        """Deprecated: whether :meth:`ik` holds a wrist pitch; False here.

        Ask ``isinstance(arm, cukekin.CucumberArm)`` (the paper's arm holds one).
        """
        _deprecated("takes_pitch", "ask isinstance(arm, cukekin.CucumberArm)")
        return False

    @property
    def ik_is_closed_form(self) -> bool:
        """Deprecated: whether :meth:`ik` is a closed form; read ``arm.ik_solver.closed_form``."""
        _deprecated("ik_is_closed_form", "read arm.ik_solver.closed_form")
        return bool(self.ik_solver.closed_form)

    @property
    def rate_basis(self) -> FloatArray:
        """Columns spanning the joint rates a controller may command, shape ``(nv, m)``.

        The identity here (every joint moves freely); the cucumber arm's keeps
        its wrist constraint theta2 + theta3 + theta4 (its 3 columns). A servo
        commands ``dq = rate_basis @ u``, ``u`` of ``m`` values.
        """
        return _identity(self.nv)

    def pitch_of(self, q: Any) -> float:
        """Deprecated: the wrist pitch [rad] :meth:`ik` holds; 0.0 here (the cucumber arm's).

        Args:
            q: Joint values, shape ``(n,)``.

        Returns:
            0.0.
        """
        _deprecated("pitch_of", "CucumberArm.pitch_of holds the paper's wrist pitch")
        self._q(q)
        return 0.0

    def __repr__(self) -> str:
        if self._dh is not None:
            return f"{type(self).__name__}(n={self.n}, convention={self._dh.convention!r})"
        return f"{type(self).__name__}(n={self.n}, tool_frame={self._tool_frame!r})"

    def __str__(self) -> str:
        return summary(
            self._summary_head(),
            self._model,
            self._names,
            self._lower,
            self._upper,
            self._velocity,
            self._acceleration,
        )

    def _summary_head(self) -> str:
        """The first line of :meth:`__str__` (subclasses add their geometry)."""
        source = "a D-H table" if self._dh is not None else "a URDF" if self._urdf else "a model"
        return f"{self!r}: {self.n} joints from {source}, tool frame {self._tool_frame!r}"

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle as what rebuilds the arm: its D-H table, URDF text or model text.

        A subclass's instance rebuilds as that subclass (its ``__init__`` is not
        called), with its own attributes (those the library does not set).
        """
        cls = type(self)
        if self._dh is not None:  # a fresh, validated table (read-only arrays again)
            name = getattr(self, "_name", "arm")
            rebuild: tuple[Any, ...] = (_from_dh_dict, (dh_table_to_dict(self._dh), name, cls))
        elif self._urdf is not None:
            rebuild = (_from_urdf, (self._urdf, self._tool_frame, cls))
        else:
            rebuild = (_from_model_text, (self._model.saveToString(), self._tool_frame, cls))
        return rebuild if cls is Arm else (*rebuild, subclass_state(self))

    def joint_velocity(
        self,
        q: ArrayLike,
        twist: ArrayLike,
        *,
        mask: ArrayLike | None = None,
        damping: float = 1e-4,
    ) -> FloatArray:
        """Joint rates that give the tool ``twist`` at ``q`` (damped least squares).

        ``dq = (J^T W J + lambda^2 I)^-1 J^T W twist`` (``cukekin.model._velocity``).

        Args:
            q: Joint angles [rad], shape ``(n,)`` or ``(..., n)``.
            twist: Tool twist ``[v; w]`` in base-frame axes, shape ``(6,)`` or
                ``(..., 6)``: v the tool point's velocity [m/s], w the angular
                velocity [rad/s]; broadcast against ``q``.
            mask: Which rows to follow: 6 booleans, or 6 weights >= 0 (units: a
                weight of 1 on [m/s] rows and on [rad/s] rows treats 1 m/s like
                1 rad/s); None for all six.
            damping: lambda [m/s per rad/s] >= 0; 0 inverts exactly and fails at
                a singularity.

        Returns:
            Joint rates [rad/s], shape ``(..., nv)``.

        Raises:
            ShapeError: ``q``, ``twist`` or ``mask`` of the wrong shape or not
                broadcastable.
            InvalidArgumentError: a negative damping, a bad mask, or (damping 0)
                a singular configuration.
            NonFiniteError: NaN or infinite input.
        """
        return _joint_velocity(self.jacobian, self.check_q(q), twist, mask=mask, damping=damping)

    def locked(self, joints: Mapping[str, RealLike]) -> Arm:
        """A new arm with ``joints`` held at the given values and removed from ``q``.

        The held joints become fixed in the model (as Pinocchio's
        ``buildReducedModel`` does; here on the URDF text, so the collision
        geometry, the viewer's visuals, frames and pickling follow), and a
        ``<mimic>`` joint whose primary is held is held too, at
        ``multiplier * value + offset``. FK, Jacobians, IK, limits, collision
        checks and planning all run on the remaining joints; the limits,
        velocity and acceleration limits of those are this arm's.
        :meth:`LockedArm.parent_q` maps its configurations back to this arm's.

        Args:
            joints: Joint name -> held value [rad, or m for a prismatic joint],
                e.g. ``{"panda_finger_joint1": 0.04}``; each a revolute,
                continuous or prismatic joint of :attr:`joint_names`, the
                value finite and inside the joint's limits.

        Returns:
            ``LockedArm(self, joints)``: a :class:`~cukekin.LockedArm` with ``n``
            reduced by the joints held (typed as :class:`Arm` here, as
            ``model._locked`` subclasses this module's class; call
            :class:`~cukekin.LockedArm` itself for its type).

        Raises:
            InvalidArgumentError: ``joints`` is not a mapping, is empty, names a
                joint that is not a moving joint of the arm (a mimic joint: lock
                its primary), a joint with more than one coordinate, a value that
                is not a number, or every joint.
            NonFiniteError: a value is NaN or infinite.
            JointLimitError: a value is outside its joint's limits (on an arm
                loaded without mimic, also a mimic joint's held value).

        Example:
            >>> import cukekin
            >>> arm = cukekin.CucumberArm().locked({"wrist": 0.0})
            >>> arm.n, arm.joint_names
            (3, ('waist', 'shoulder', 'elbow'))
        """
        # Imported here: LockedArm subclasses Arm (tests/test_layering.py: a sanctioned
        # deferred edge, the base class's factory of its subclass).
        from ._locked import LockedArm

        return LockedArm(self, joints)


@functools.lru_cache(maxsize=16)
def _identity(n: int) -> FloatArray:
    return frozen(np.eye(n))


def _from_dh_dict(table: dict[str, Any], name: str, cls: type[Arm] = Arm) -> Arm:
    """An arm of a pickled D-H arm (its table as :func:`dh_table_to_dict` writes it)."""
    arm = cls.__new__(cls)
    Arm.__init__(arm, dh_table_from_dict(table), name=name)
    return arm


def _from_urdf(urdf: str, tool_frame: str, cls: type[Arm] = Arm) -> Arm:
    """An arm of a pickled :meth:`Arm.from_urdf` arm, as ``cls``."""
    arm: Arm = Arm.from_urdf.__func__(cls, urdf, tool_frame)  # type: ignore[attr-defined]
    return arm


def _from_model_text(text: str, tool_frame: str, cls: type[Arm] = Arm) -> Arm:
    """An arm of a pickled :meth:`Arm.from_model` arm (its model's serialized text)."""
    model = pin.Model()
    model.loadFromString(text)
    arm: Arm = Arm.from_model.__func__(cls, model, tool_frame)  # type: ignore[attr-defined]
    return arm


def subclass_state(arm: Arm) -> Any:
    """What a subclass's instance pickles besides its library state: its own attributes.

    Those of its ``__dict__`` that the library class does not set, and the values of
    its ``__slots__`` (as ``(dict, slots)``, the state :mod:`pickle` restores both
    from), or what the subclass's own ``__getstate__`` returns (the way a subclass
    leaves out an attribute that cannot be pickled, such as a lock), the library's
    attributes taken out of a dict it returns.

    Args:
        arm: An instance of a subclass of a library arm.

    Returns:
        The state ``pickle`` hands to ``__setstate__`` (or sets itself) on loading.
    """
    library = type(arm)._LIBRARY_STATE
    getstate = type(arm).__getstate__
    if getstate is not object.__getstate__:
        state = getstate(arm)
        if isinstance(state, tuple) and len(state) == 2 and isinstance(state[0], dict):
            return ({k: v for k, v in state[0].items() if k not in library}, state[1])
        if isinstance(state, dict):
            return {k: v for k, v in state.items() if k not in library}
        return state
    # A copy first (one C call, under the GIL): another thread may set an attribute (a
    # cached solver, its own) while this one pickles, and a dict changing size while it is
    # iterated raises RuntimeError.
    own = {key: value for key, value in dict(vars(arm)).items() if key not in library}
    slots = {}
    for name in _slot_names(type(arm)):
        if name in library:  # a slot holding a library attribute: rebuilt, not pickled
            continue
        try:
            slots[name] = getattr(arm, name)
        except AttributeError:  # a slot never set
            continue
    return (own, slots) if slots else own


def _slot_names(cls: type) -> list[str]:
    """The ``__slots__`` of ``cls`` and its bases, private names mangled (as copyreg's)."""
    names: list[str] = []
    for klass in cls.__mro__:
        declared = klass.__dict__.get("__slots__", ())
        for name in (declared,) if isinstance(declared, str) else declared:
            if name in ("__dict__", "__weakref__"):
                continue
            if name.startswith("__") and not name.endswith("__"):
                name = f"_{klass.__name__.lstrip('_')}{name}"
            names.append(name)
    return names


def _unaliased(values: FloatArray, given: Any) -> FloatArray:
    """``values`` (converted from ``given``), copied if it may share ``given``'s memory.

    The result stays writable: :meth:`Arm.check_q` hands the caller its own array.
    """
    if values.base is None and values is not given:
        return values
    copy: FloatArray = np.array(values)
    return copy


def _is_zero(value: Any) -> bool:
    """Whether ``value`` is the number 0 (a Python or numpy int or float, not a bool)."""
    return (
        isinstance(value, (int, float, np.integer, np.floating))
        and not isinstance(value, (bool, np.bool_))
        and value == 0
    )
