"""A serial arm on any Pinocchio model (a D-H table, a URDF, a model): FK, Jacobian, IK.

It holds a ``pinocchio.Model`` and its copy in the compiled core
(``cukekin._core.robot``), which serves one configuration and batches ``(..., nq)``
over the cores.
"""

from __future__ import annotations

import functools
import os
import threading
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import pinocchio as pin

from .._core.kin import DHKernel
from .._errors import CukekinError, FrameNotFound, InvalidArgumentError, JointLimitError
from .._typing import ArrayLike, BoolArray, FloatArray, RealLike
from .._validate import as_float_array, describe, frozen
from ._dh import DHTable
from ._dh_json import dh_table_from_dict, dh_table_to_dict, load_dh_table
from ._ik_hook import ik_solver
from ._kinematics import batch_fk, batch_jacobian, batch_q, dh_kernel
from ._pinocchio import (
    core_fk,
    core_jacobian,
    core_model_from_pinocchio,
    load_urdf_models,
    read_urdf,
)
from ._pinocchio import fk_se3 as _fk_se3
from ._summary import summary
from ._unit_joints import check_unit_spans, unit_spans, unit_tolerance
from ._urdf import TOOL_FRAME, to_urdf
from ._urdf_check import check_urdf
from ._velocity import joint_velocity as _joint_velocity
from ._yourdfpy import as_yourdfpy as _as_yourdfpy

__all__ = ["Arm"]

_NO_OPTIONS: dict[str, Any] = {}  # read only: no numerical option given to Arm.ik
_LOCKER: list[Callable[[Any, Any], Any]] = []  # LockedArm, installed by model/_locked.py


def register_locker(locker: Callable[[Any, Any], Any]) -> None:
    """Install what :meth:`Arm.locked` calls (``model._locked`` subclasses Arm: no circle)."""
    _LOCKER[:] = [locker]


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

    _paper_gripper: bool = False
    """Whether a collision checker gives the arm the paper's gripper and cutter when no
    end-effector is asked for (the cucumber arm's); any other arm gets its own geometry."""

    _ik_point: Callable[[Any, Any], Any] | None = None
    """An arm's one-target fast path: ``(target, pitch)`` -> the solution of one target
    given plainly, or None (then :meth:`_solve_ik` runs); None: the arm has none."""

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
        _check_model(model)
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
        self._tool_id = _frame_id(model, tool_frame)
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
        if self._dh is not None:
            out: FloatArray | None = self._kin_dh.fk1(q)  # a plain (n,) float64: ~0.3 us
            return self._batch_fk(batch_q(q, self._dh.n)) if out is None else out
        if self._units:  # (cos, sin) pairs or quaternions: checked in _q
            return self._batch_fk(self._q(q))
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
        if self._units:
            return self._batch_jacobian(self._q(q))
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
        return _unaliased(values, q)

    def ik(
        self,
        target: Any,
        *,
        pitch: float | ArrayLike = 0.0,
        q_near: Any = None,
        weights: Any = None,
        equality: Any = None,
        tolerance: float | None = None,
        damping: float | None = None,
        max_iterations: int | None = None,
        restarts: int | None = None,
        seed: int = 0,
        strict: bool = False,
    ) -> Any:
        """Joint values that put the tool frame on ``target``: the arm's own IK.

        One front for every arm; the solver is the arm's (:meth:`_solve_ik`).
        Here, the numerical IK of the tool frame, batched in the compiled core:
        Levenberg-Marquardt with a damping floor, steps projected onto the
        joint limits and seeded random restarts (:func:`cukekin.solve_ik`
        documents every option). The cucumber arm solves the paper's closed
        form with theta2 + theta3 + theta4 = ``pitch`` (see
        :meth:`cukekin.CucumberArm.ik_all` and ``docs/ik.md``): it takes
        ``pitch``, ``q_near`` and ``strict`` and refuses the numerical options
        (its ``numeric_ik`` runs the numerical IK).

        Args:
            target: Tool positions [m], shape ``(..., 3)``; for the numerical
                IK also tool poses (``transform_tool_to_base``), shape
                ``(..., 4, 4)``, a ``pinocchio.SE3`` or a list of them.
            pitch: The wrist pitch [rad] of an arm whose IK holds one
                (:attr:`takes_pitch`), a float or one per target; 0.0 (the only
                value) for the others.
            q_near: Seed or current configuration(s) [rad], ``(nq,)`` or
                ``(..., nq)``: the numerical IK starts there, the closed form
                picks the branch nearest it.
            weights: Six weights of the error rows [v; w], or None.
            equality: Extra task rows ``(A, b)`` with ``A q = b``, or None.
            tolerance: On the weighted error norm [m, rad]; None: the default.
            damping: Floor of the damping; None: the default.
            max_iterations: Per start; None: the default.
            restarts: Random starts after the first; None: the default.
            seed: Of the random starts.
            strict: Raise for the first target not solved.

        Returns:
            An :class:`IKSolution` with per-target status and residual; ``q``
            is NaN where not ok.

        Raises:
            InvalidArgumentError: ``pitch`` is not 0.0 on an arm without one,
                a numerical option given to a closed form, or a bad option.
            UnreachableTarget: with ``strict``, for an unsolved target.
        """
        if (
            weights is None
            and equality is None
            and tolerance is None
            and damping is None
            and max_iterations is None
            and restarts is None
            and type(seed) is int
            and seed == 0
        ):  # the common call: no dictionary to build
            point = self._ik_point
            if point is not None and q_near is None and not strict:
                one = point(target, pitch)  # one plain target: one kernel call, no other layer
                if one is not None:
                    return one
            return self._solve_ik(target, pitch, q_near, strict, _NO_OPTIONS)
        given = {
            "weights": weights,
            "equality": equality,
            "tolerance": tolerance,
            "damping": damping,
            "max_iterations": max_iterations,
            "restarts": restarts,
            "seed": None if _is_zero(seed) else seed,
        }
        options = {key: value for key, value in given.items() if value is not None}
        return self._solve_ik(target, pitch, q_near, strict, options)

    def _solve_ik(
        self, target: Any, pitch: Any, q_near: Any, strict: bool, options: dict[str, Any]
    ) -> Any:
        """:meth:`ik` of this kind of arm; ``options``: the numerical ones given (not None)."""
        if not _is_zero(pitch):
            raise InvalidArgumentError(
                "pitch", "0.0 for an arm other than the cucumber arm", describe(pitch)
            )
        return ik_solver()(self, target, q_near=q_near, strict=strict, **options)

    @property
    def takes_pitch(self) -> bool:
        """Whether :meth:`ik` holds a wrist pitch (the cucumber arm): False here."""
        return False

    @property
    def ik_is_closed_form(self) -> bool:
        """Whether :meth:`ik` is a closed form: False here (numerical, seeded).

        A closed form is exact and solves each target on its own (no seed
        needed); the cucumber arm's is.
        """
        return False

    @property
    def rate_basis(self) -> FloatArray:
        """Columns spanning the joint rates a controller may command, shape ``(nv, m)``.

        The identity here (every joint moves freely); the cucumber arm's keeps
        its wrist constraint theta2 + theta3 + theta4 (its 3 columns). A servo
        commands ``dq = rate_basis @ u``, ``u`` of ``m`` values.
        """
        return _identity(self.nv)

    def pitch_of(self, q: Any) -> float:
        """The wrist pitch [rad] that :meth:`ik` holds at one configuration.

        Args:
            q: Joint values, shape ``(n,)``.

        Returns:
            0.0 for an arm whose IK takes no pitch (:attr:`takes_pitch`).
        """
        self._q(q)
        return 0.0

    def _robot(self) -> Any:  # the compiled Robot (_core.robot): kinematics, IK, collisions
        return self._core

    def __repr__(self) -> str:
        if self._dh is not None:
            return f"{type(self).__name__}(n={self.n}, convention={self._dh.convention!r})"
        return f"{type(self).__name__}(n={self.n}, tool_frame={self._tool_frame!r})"

    def __str__(self) -> str:
        return summary(self, self._summary_head())

    def _summary_head(self) -> str:
        """The first line of :meth:`__str__` (subclasses add their geometry)."""
        source = "a D-H table" if self._dh is not None else "a URDF" if self._urdf else "a model"
        return f"{self!r}: {self.n} joints from {source}, tool frame {self._tool_frame!r}"

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle as what rebuilds the arm: its D-H table, URDF text or model text."""
        if self._dh is not None:  # a fresh, validated table (read-only arrays again)
            return (_from_dh_dict, (dh_table_to_dict(self._dh), getattr(self, "_name", "arm")))
        if self._urdf is not None:
            return (Arm.from_urdf, (self._urdf, self._tool_frame))
        return (_from_model_text, (self._model.saveToString(), self._tool_frame))

    joint_velocity = _joint_velocity  # velocity IK (damped least squares), model/_velocity.py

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
        if not _LOCKER:
            raise CukekinError("locked joints are not loaded: import cukekin")
        out: Arm = _LOCKER[0](self, joints)
        return out


@functools.lru_cache(maxsize=16)
def _identity(n: int) -> FloatArray:
    return frozen(np.eye(n))


def _check_model(model: Any) -> None:
    """Refuse a model whose joint placements or limits are not a robot's (the joint named)."""
    lower = np.asarray(model.lowerPositionLimit, dtype=np.float64)
    upper = np.asarray(model.upperPositionLimit, dtype=np.float64)
    velocity = np.asarray(model.velocityLimit, dtype=np.float64)
    for j in range(1, model.njoints):
        name = model.names[j]
        placement = np.asarray(model.jointPlacements[j].homogeneous, dtype=np.float64)
        rotation = placement[:3, :3]
        if not np.isfinite(placement).all():
            raise InvalidArgumentError(
                "model", f"finite joint placements (joint {name!r})", repr(placement.tolist())
            )
        if (
            not np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-9)
            or np.linalg.det(rotation) <= 0.0
        ):
            raise InvalidArgumentError(
                "model",
                f"a rotation matrix in each joint placement (joint {name!r})",
                repr(rotation.tolist()),
            )
        joint = model.joints[j]
        q_span = slice(joint.idx_q, joint.idx_q + joint.nq)
        v_span = slice(joint.idx_v, joint.idx_v + joint.nv)
        low, high = lower[q_span], upper[q_span]
        if (low > high).any() or np.isnan(low).any() or np.isnan(high).any():
            raise InvalidArgumentError(
                "model",
                f"lowerPositionLimit <= upperPositionLimit (joint {name!r})",
                f"lower {low.tolist()}, upper {high.tolist()}",
            )
        speed = velocity[v_span]
        if (np.isnan(speed) | (speed < 0.0)).any():
            raise InvalidArgumentError(
                "model", f"velocityLimit >= 0 (joint {name!r})", repr(speed.tolist())
            )


def _frame_id(model: Any, name: str) -> int:
    """The index of frame ``name``; where a link and a joint share it, the link's (BODY) frame."""
    matches = [i for i, frame in enumerate(model.frames) if frame.name == name]
    if len(matches) == 1:
        return matches[0]
    bodies = [i for i in matches if model.frames[i].type == pin.FrameType.BODY]
    if len(bodies) == 1:
        return bodies[0]
    kinds = [str(model.frames[i].type) for i in matches]
    raise InvalidArgumentError(
        "tool_frame",
        "a frame name that names one frame (or one link among them)",
        f"{name!r}, {kinds}",
    )


def _from_dh_dict(table: dict[str, Any], name: str) -> Arm:
    """An arm of a pickled D-H arm (its table as :func:`dh_table_to_dict` writes it)."""
    return Arm(dh_table_from_dict(table), name=name)


def _from_model_text(text: str, tool_frame: str) -> Arm:
    """An arm of a pickled :meth:`Arm.from_model` arm (its model's serialized text)."""
    model = pin.Model()
    model.loadFromString(text)
    return Arm.from_model(model, tool_frame)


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
