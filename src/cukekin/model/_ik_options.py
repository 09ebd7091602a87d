"""The numerical IK's options: one frozen value, the one place the option list is written.

:class:`IKOptions` validates its values once, in ``__post_init__``; its defaults are
the compiled core's (``_core.robot.IKOptions``, src/core/pinocchio/arm.hpp), read here
and nowhere else. :class:`cukekin.NumericIK` turns one into the bound C++ struct once
per solver; :func:`cukekin.solve_ik` and :meth:`cukekin.Arm.ik` take the same names as
keywords (:meth:`IKOptions.of`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

from .._core.robot import IKOptions as _CoreOptions
from .._errors import InvalidArgumentError, ShapeError
from .._typing import FloatArray
from .._validate import as_float, as_float_array, as_float_array_or_bool, as_int, describe, frozen

__all__ = [
    "IK_DEFAULTS",
    "MAX_IK_TOLERANCE",
    "MAX_SEED_BANK",
    "MAX_SEED_BANK_BYTES",
    "MAX_WEIGHT_RATIO",
    "IKOptions",
]

MAX_IK_TOLERANCE = 1e-3
"""The largest ``tolerance`` accepted [m, rad]: a looser one would report a miss as OK."""

MAX_WEIGHT_RATIO = 1e6
"""Weights: the largest is in [1e-6, 1e6], and every non-zero one is at least
1e-6 times the largest (a tinier weight hides the error it weighs)."""

MAX_EQUALITY_ROWS = 64
"""The most extra task rows ``A q = b`` a solve takes."""

_MAX_BUDGET = 2**20
"""Largest ``max_iterations`` and ``restarts`` accepted."""

MAX_SEED_BANK = 2**18
"""The most configurations a seed bank holds: ``(nq + 12) * 8`` bytes each and its grid
(40 MB for a 6-joint arm at this size, twice that while it is built, in about a second;
the default, :data:`IK_DEFAULTS` ``["seed_bank"]``, takes 0.66 MB)."""

MAX_SEED_BANK_BYTES = 2**26
"""The most memory one seed bank may take [bytes], 64 MiB: an entry takes
:func:`seed_bank_entry_bytes` of the arm's ``nq``, so a long chain (up to 128 joints)
gets fewer than :data:`MAX_SEED_BANK` entries (the solver checks, as it knows ``nq``;
an arm keeps up to 8 banks)."""


SEED_BANK_GRID_BYTES = 8
"""The bytes a seed bank's grid takes beyond its entries' share [bytes]: the grid has at
most ``4 * size + 1`` cells and one start index more, 4 bytes each
(src/core/pinocchio/seed_bank.hpp), so ``4 * size + 2`` indices."""


def seed_bank_entry_bytes(nq: int) -> int:
    """The bytes one seed-bank entry takes at most.

    Its ``nq`` joint values and the 12 numbers of its pose (float64), and at most 4
    grid cells of 4 bytes (src/core/pinocchio/seed_bank.hpp); a bank takes
    :data:`SEED_BANK_GRID_BYTES` more.

    Args:
        nq: The arm's configuration entries.

    Returns:
        ``(nq + 12) * 8 + 16`` [bytes].
    """
    return (nq + 12) * 8 + 16


def most_seed_bank(nq: int) -> int:
    """The largest seed bank of at most :data:`MAX_SEED_BANK_BYTES` on an arm of ``nq``.

    Args:
        nq: The arm's configuration entries.

    Returns:
        The most entries [count]: ``size * seed_bank_entry_bytes(nq) +
        SEED_BANK_GRID_BYTES`` stays within the cap (not bounded by
        :data:`MAX_SEED_BANK` here).
    """
    return (MAX_SEED_BANK_BYTES - SEED_BANK_GRID_BYTES) // seed_bank_entry_bytes(nq)


_CORE = _CoreOptions()  # the compiled core's defaults, read once

IK_DEFAULTS: Mapping[str, float | int] = MappingProxyType(
    {
        "tolerance": float(_CORE.tolerance),
        "damping": float(_CORE.damping),
        "max_iterations": int(_CORE.max_iterations),
        "restarts": int(_CORE.restarts),
        "seed_bank": int(_CORE.seed_bank),
    }
)
"""The numerical IK's defaults, read from the compiled core (``IKOptions``,
src/core/pinocchio/arm.hpp), the only place they are written: ``tolerance`` [m, rad],
``damping``, ``max_iterations`` (per start; a target's budget is this times 1 +
``restarts``), ``restarts`` (starts after the first) and ``seed_bank`` (the
configurations of the seed bank). An option passed as None takes its value from
here; :class:`IKOptions` holds them as its defaults."""


@dataclasses.dataclass(frozen=True, eq=False)
class IKOptions:
    """Options of the numerical IK (:class:`cukekin.NumericIK`), validated on creation.

    Every field may be given as None, which takes the default (:data:`IK_DEFAULTS`
    for the five numbers, the compiled core's). The arm-dependent checks (the
    equality rows' width, 3 weights only for position targets) are the solver's.

    Attributes:
        weights: Per-axis weights ``(x, y, z, rx, ry, rz)`` >= 0 of the error rows
            (booleans make a mask): position in base axes, rotation in tool axes;
            3 entries for position targets. The largest is in [1e-6, 1e6] and every
            non-zero one at least 1e-6 times the largest (:data:`MAX_WEIGHT_RATIO`).
            None: all ones. Kept as a read-only float64 array, shape ``(3,)`` or
            ``(6,)``.
        equality: Extra task rows ``(A, b)`` with ``A q = b``: ``A`` of shape
            ``(k, nv)``, ``b`` of shape ``(k,)``, ``k <= 64``, finite; None: none.
            Kept as two read-only float64 arrays.
        tolerance: Success when the weighted error norm is <= this [m, rad], in
            (0, :data:`MAX_IK_TOLERANCE`].
        damping: Floor of the Levenberg-Marquardt damping (> 0).
        max_iterations: Iterations per start, in [0, 2**20].
        restarts: Starts after the first, in [0, 2**20].
        seed: Seed of the random starts and of the seed bank, an integer in
            [0, 2**64).
        seed_bank: Configurations sampled inside the limits (within 1e3 [rad or m] of the neutral
            configuration; a coordinate whose limits lie farther on both sides, as a free-flyer's
            translation or a joint given +-1e10, within pi of it, where a start can converge; a
            function of ``seed``) whose tool poses the solver keeps, in [0, :data:`MAX_SEED_BANK`]
            and at most :data:`MAX_SEED_BANK_BYTES` of memory (the solver's check, by the arm's
            ``nq``); 0 turns the bank off. A target's first start (when no ``q_near`` is given) and
            its next restarts, up to 16 starts, begin at the bank's configurations whose poses are
            nearest the target (position first, then orientation, by the weights), the others at
            random ones. Built on the arm's first solve with these ``seed`` and size and kept with
            the arm (up to 8 banks an arm): ``(nq + 12) * 8`` bytes an entry and its grid, 0.66 MB
            for the default on the UR5 (docs/performance.md gives the time to build it); Ctrl-C
            stops the building, and nothing is kept then. A solve with ``q_near`` and ``restarts=0``
            (a tracking loop's) has no start to give the bank and never builds one.

    Raises:
        InvalidArgumentError: a bad value (the field named: a negative weight or
            seed, a tolerance <= 0 or over :data:`MAX_IK_TOLERANCE`, ...).
        ShapeError: ``weights`` or ``equality`` has a wrong shape.
        NonFiniteError: ``equality`` holds NaN or an infinity.
    """

    weights: Any = None
    equality: Any = None
    tolerance: Any = None
    damping: Any = None
    max_iterations: Any = None
    restarts: Any = None
    seed: Any = None
    seed_bank: Any = None

    def __post_init__(self) -> None:
        tolerance = as_float(_given(self.tolerance, "tolerance"), "tolerance", positive=True)
        if tolerance > MAX_IK_TOLERANCE:
            raise InvalidArgumentError(
                "tolerance", f"a tolerance in (0, {MAX_IK_TOLERANCE:g}] [m, rad]", f"{tolerance!r}"
            )
        fields = {
            "weights": _weights(self.weights),
            "equality": _equality(self.equality),
            "tolerance": tolerance,
            "damping": as_float(_given(self.damping, "damping"), "damping", positive=True),
            "max_iterations": as_int(
                _given(self.max_iterations, "max_iterations"),
                "max_iterations",
                minimum=0,
                maximum=_MAX_BUDGET,
            ),
            "restarts": as_int(
                _given(self.restarts, "restarts"), "restarts", minimum=0, maximum=_MAX_BUDGET
            ),
            "seed": as_int(
                0 if self.seed is None else self.seed, "seed", minimum=0, maximum=2**64 - 1
            ),
            "seed_bank": as_int(
                _given(self.seed_bank, "seed_bank"), "seed_bank", minimum=0, maximum=MAX_SEED_BANK
            ),
        }
        for name, value in fields.items():
            object.__setattr__(self, name, value)

    @classmethod
    def of(cls, options: Mapping[str, Any]) -> IKOptions:
        """The options named in ``options`` (keyword arguments of :func:`cukekin.solve_ik`).

        Args:
            options: Field names of :class:`IKOptions` and their values (None: the
                default).

        Returns:
            The validated options.

        Raises:
            InvalidArgumentError: a name that is no option (the message lists them),
                or a bad value.
        """
        names = _NAMES
        for name in options:
            if name not in names:
                raise InvalidArgumentError(
                    name, f"a numerical IK option: one of {', '.join(names)}", "an unknown name"
                )
        return cls(**options)

    def replace(self, **changes: Any) -> IKOptions:
        """A copy with some fields changed (validated again).

        Args:
            **changes: Field names and their new values.

        Returns:
            The new options.
        """
        given = {name: getattr(self, name) for name in _NAMES}
        given.update(changes)
        return IKOptions.of(given)

    def core(self, pose_weights: bool) -> Any:
        """The compiled core's options struct of these values (``_core.robot.IKOptions``).

        Args:
            pose_weights: Whether the targets are poses (then 3 weights are refused;
                for positions they are padded with zeros).

        Returns:
            A new ``_core.robot.IKOptions``.

        Raises:
            ShapeError: 3 weights for pose targets.
        """
        weights = self.weights
        if weights.shape == (3,):
            if pose_weights:
                raise ShapeError(
                    "weights", "6 entries (x, y, z, rx, ry, rz) for pose targets", "3 entries"
                )
            weights = np.concatenate([weights, np.zeros(3)])
        out = _CoreOptions()
        out.weights = weights.tolist()
        out.tolerance = self.tolerance
        out.damping = self.damping
        out.max_iterations = self.max_iterations
        out.restarts = self.restarts
        out.seed = self.seed
        out.seed_bank = self.seed_bank
        return out

    def __repr__(self) -> str:
        weights = self.weights.tolist()
        rows = 0 if self.equality is None else self.equality[1].shape[0]
        return (
            f"IKOptions(weights={weights}, equality={rows} rows, tolerance={self.tolerance!r}, "
            f"damping={self.damping!r}, max_iterations={self.max_iterations}, "
            f"restarts={self.restarts}, seed={self.seed}, seed_bank={self.seed_bank})"
        )


_NAMES = tuple(field.name for field in dataclasses.fields(IKOptions))


def _given(value: Any, name: str) -> Any:
    """``value``, or the compiled core's default for ``name`` when it is None."""
    return IK_DEFAULTS[name] if value is None else value


_ONES = frozen(np.ones(6))


def _weights(weights: Any) -> FloatArray:
    if weights is None:
        return _ONES
    array = (
        weights if isinstance(weights, np.ndarray) else as_float_array_or_bool(weights, "weights")
    )
    if array.dtype == np.bool_:
        array = array.astype(np.float64)
    values = np.array(as_float_array(array, "weights"))
    if values.shape not in ((3,), (6,)):
        raise ShapeError(
            "weights", "6 entries (x, y, z, rx, ry, rz), or 3 for positions", f"{values.shape}"
        )
    if (values < 0.0).any() or not (values > 0.0).any():
        raise InvalidArgumentError("weights", "entries >= 0, one of them > 0", f"{values.tolist()}")
    largest = float(values.max())
    nonzero = values[values > 0.0]
    if (
        not 1.0 / MAX_WEIGHT_RATIO <= largest <= MAX_WEIGHT_RATIO
        or (nonzero < largest / MAX_WEIGHT_RATIO).any()
    ):
        raise InvalidArgumentError(
            "weights",
            f"the largest entry in [{1.0 / MAX_WEIGHT_RATIO:g}, {MAX_WEIGHT_RATIO:g}] and every "
            f"other either 0 or at least {1.0 / MAX_WEIGHT_RATIO:g} times the largest",
            f"{values.tolist()}",
        )
    return frozen(values)


def _equality(equality: Any) -> tuple[FloatArray, FloatArray] | None:
    if equality is None:
        return None
    expected = f"(A, b) of shapes (k, nv) and (k,), k <= {MAX_EQUALITY_ROWS}"
    if not isinstance(equality, (tuple, list)) or len(equality) != 2:
        raise InvalidArgumentError("equality", expected, describe(equality))
    a = frozen(np.array(as_float_array(equality[0], "equality[0]")))
    b = frozen(np.array(as_float_array(equality[1], "equality[1]")))
    if a.ndim != 2 or b.shape != (a.shape[0],) or a.shape[0] > MAX_EQUALITY_ROWS:
        raise ShapeError("equality", expected, f"shapes {a.shape} and {b.shape}")
    return a, b
