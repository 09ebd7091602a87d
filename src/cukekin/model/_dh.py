"""Denavit-Hartenberg description of a serial revolute arm."""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal, cast, get_args

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import FloatArray
from .._validate import as_float, as_int, as_transform, describe, frozen
from ._units import check_angle, check_length

__all__ = [
    "MAX_TRANSFORM_TRANSLATION",
    "Convention",
    "DHLink",
    "DHTable",
    "exact_cos_sin",
    "link_matrix",
]

MAX_TRANSFORM_TRANSLATION = 100.0
"""The largest translation [m] of a table's ``base`` and ``tool`` transforms (each
entry, in size): a larger one is a unit slip (a link is at most 10 m)."""

Convention = Literal["standard", "modified"]
"""``"standard"``: A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha) (the paper's);
``"modified"`` (Craig): A_i = Rx(alpha) Tx(a) Rz(theta) Tz(d)."""

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.-]*$")


def exact_cos_sin(angle: float) -> tuple[float, float]:
    """Cosine and sine of a constant angle, exact at multiples of pi/2.

    ``math.cos(math.pi / 2)`` is 6.1e-17, not 0: the float nearest pi/2 is not
    pi/2. A D-H table that says 90 deg means a right angle, so angles within
    4 ulp of a multiple of pi/2 get exact 0 and +-1.

    Args:
        angle: Angle [rad].

    Returns:
        ``(cos(angle), sin(angle))``.
    """
    quarter = angle / (math.pi / 2.0)
    k = round(quarter)
    if abs(angle - k * (math.pi / 2.0)) <= 4.0 * math.ulp(max(abs(angle), 1.0)):
        return ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[k % 4]
    return math.cos(angle), math.sin(angle)


def link_matrix(
    convention: Convention,
    theta: tuple[float, float],
    alpha: tuple[float, float],
    a: float,
    d: float,
) -> FloatArray:
    """The D-H link transform from its cosines and sines: the one copy of the rule.

    Args:
        convention: ``"standard"``: A = Rz(theta) Tz(d) Tx(a) Rx(alpha);
            ``"modified"``: A = Rx(alpha) Tx(a) Rz(theta) Tz(d).
        theta: ``(cos, sin)`` of the joint angle (joint value plus offset).
        alpha: ``(cos, sin)`` of the link twist.
        a: Link length [m].
        d: Link offset [m].

    Returns:
        The 4x4 link transform.
    """
    ct, st = theta
    ca, sa = alpha
    if convention == "standard":
        return np.array(
            [
                [ct, -st * ca, st * sa, a * ct],
                [st, ct * ca, -ct * sa, a * st],
                [0.0, sa, ca, d],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )
    return np.array(
        [
            [ct, -st, 0.0, a],
            [st * ca, ct * ca, -sa, -sa * d],
            [st * sa, ct * sa, ca, ca * d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


@dataclass(frozen=True, kw_only=True)
class DHLink:
    """One revolute link of a D-H table, in SI units.

    Every field is a keyword (``DHLink(a=0.0, alpha=pi / 2, d=0.089159)``):
    textbooks write D-H rows in different orders, so a positional row would
    silently mean another arm.

    Lengths over 10 m and a twist or offset beyond 2 pi are refused as unit slips
    (``DHLink(alpha=90)`` is degrees, ``a=200`` millimetres): the message gives
    the SI value.

    Attributes:
        a: Link length [m], at most 10 m in size.
        alpha: Link twist [rad], within [-2 pi, 2 pi].
        d: Link offset [m], at most 10 m in size.
        theta: Constant joint-angle offset [rad]; the joint angle is
            ``q + theta``.
        lower: Lower joint limit on ``q`` [rad].
        upper: Upper joint limit on ``q`` [rad]; must exceed ``lower``.
        name: Joint name, an XML-safe identifier; None (the default) lets the
            table name it ``joint<i>`` by its place (1-based).
        velocity: Velocity limit [rad/s] > 0, written to the URDF; planners
            and the CAN link keep every move under it.
        effort: Effort limit [N m], written to the URDF.
        acceleration: Acceleration limit [rad/s^2] > 0 (URDF has no field for
            it); planners keep every move under it.
    """

    a: float
    alpha: float
    d: float
    theta: float = 0.0
    lower: float = -math.pi
    upper: float = math.pi
    name: str | None = None
    velocity: float = 1.0
    effort: float = 10.0
    acceleration: float = 2.0

    def __post_init__(self) -> None:
        for attr in ("a", "alpha", "d", "theta", "lower", "upper"):
            object.__setattr__(self, attr, as_float(getattr(self, attr), attr))
        for attr in ("a", "d"):
            check_length(getattr(self, attr), attr)
        for attr in ("alpha", "theta"):  # not the limits: a multi-turn joint's pass 2 pi
            check_angle(getattr(self, attr), attr)
        for attr in ("velocity", "effort", "acceleration"):
            value = as_float(getattr(self, attr), attr, positive=True)
            object.__setattr__(self, attr, value)
        if not self.lower < self.upper:
            raise InvalidArgumentError(
                "lower",
                f"lower < upper (upper = {self.upper!r})",
                repr(self.lower),
            )
        if self.name is not None and (not isinstance(self.name, str) or not _NAME.match(self.name)):
            raise InvalidArgumentError(
                "name",
                "an identifier of letters, digits, '_', '.', '-'",
                describe(self.name),
            )


@dataclass(frozen=True, eq=False)
class DHTable:
    """A serial revolute arm as a table of D-H links.

    Attributes:
        links: The links, base to tip; at least one (stored as a tuple, an
            unnamed link named ``joint<i>`` by its place, 1-based).
        convention: ``"standard"`` or ``"modified"`` D-H.
        base: Fixed transform from the robot's base frame to the first D-H
            frame, shape ``(4, 4)``; identity when None.
        tool: Fixed transform from the last D-H frame to the tool frame, shape
            ``(4, 4)``; identity when None. Both are rigid and finite, each
            translation entry at most :data:`MAX_TRANSFORM_TRANSLATION` (100 m)
            in size.
    """

    links: Sequence[DHLink]
    convention: Convention = "standard"
    base: FloatArray | None = field(default=None)
    tool: FloatArray | None = field(default=None)

    def __post_init__(self) -> None:
        links = self.links
        if isinstance(links, DHLink) or not isinstance(links, Sequence):
            raise InvalidArgumentError("links", "a sequence of DHLink", describe(links))
        links = tuple(links)
        if not links:
            raise InvalidArgumentError("links", "at least one DHLink", "an empty sequence")
        for i, link in enumerate(links):
            if not isinstance(link, DHLink):
                raise InvalidArgumentError(f"links[{i}]", "a DHLink", describe(link))
        links = tuple(
            dataclasses.replace(link, name=f"joint{i + 1}") if link.name is None else link
            for i, link in enumerate(links)
        )
        names = [link.name for link in links]
        if len(set(names)) != len(names):
            raise InvalidArgumentError("links", "distinct joint names", repr(names))
        object.__setattr__(self, "links", links)
        if not isinstance(self.convention, str) or self.convention not in get_args(Convention):
            raise InvalidArgumentError(
                "convention", "one of 'standard', 'modified'", describe(self.convention)
            )
        eye = frozen(np.eye(4))
        for attr in ("base", "tool"):
            value = getattr(self, attr)
            matrix = eye if value is None else as_transform(value, attr)
            if not (np.abs(matrix[:3, 3]) <= MAX_TRANSFORM_TRANSLATION).all():
                raise InvalidArgumentError(
                    attr,
                    f"a translation of at most {MAX_TRANSFORM_TRANSLATION:g} m per axis",
                    repr(matrix[:3, 3].tolist()),
                )
            object.__setattr__(self, attr, matrix)

    @property
    def transform_dh0_to_base(self) -> FloatArray:
        """The ``base`` transform: first D-H frame to the robot's base, (4, 4)."""
        return cast(FloatArray, self.base)  # never None after __post_init__

    @property
    def transform_tool_to_dhn(self) -> FloatArray:
        """The ``tool`` transform: tool frame to the last D-H frame, (4, 4)."""
        return cast(FloatArray, self.tool)  # never None after __post_init__

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.links)

    @property
    def names(self) -> tuple[str, ...]:
        """Joint names, base to tip."""
        return tuple(str(link.name) for link in self.links)

    @property
    def lower(self) -> FloatArray:
        """Lower joint limits [rad], shape ``(n,)``."""
        return np.array([link.lower for link in self.links])

    @property
    def upper(self) -> FloatArray:
        """Upper joint limits [rad], shape ``(n,)``."""
        return np.array([link.upper for link in self.links])

    @property
    def velocity_limit(self) -> FloatArray:
        """Joint velocity limits [rad/s], shape ``(n,)``."""
        return np.array([link.velocity for link in self.links])

    @property
    def acceleration_limit(self) -> FloatArray:
        """Joint acceleration limits [rad/s^2], shape ``(n,)``."""
        return np.array([link.acceleration for link in self.links])

    def link_transform(self, i: int, q: float) -> FloatArray:
        """Transform from D-H frame ``i`` to frame ``i + 1`` at joint value q.

        Args:
            i: Link index, 0-based.
            q: Joint value [rad] (the offset ``theta`` is added).

        Returns:
            The 4x4 link transform A_{i+1}.

        Raises:
            InvalidArgumentError: ``i`` is not an index of a link, or ``q`` not
                a real number.
            NonFiniteError: ``q`` is NaN or infinite.
        """
        link = self.links[as_int(i, "i", minimum=0, maximum=len(self.links) - 1)]
        angle = as_float(q, "q") + link.theta
        theta = (math.cos(angle), math.sin(angle))
        return link_matrix(self.convention, theta, exact_cos_sin(link.alpha), link.a, link.d)
