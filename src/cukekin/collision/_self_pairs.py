"""Self-collision pairs to disable, found by sampling (what MoveIt's setup assistant does).

Without an SRDF a self-collision check tests every pair of non-adjacent links,
including pairs that can never meet (a cost on every check) and pairs that
always touch by design (a configuration never free). The setup assistant of
MoveIt finds these by sampling; :func:`self_collision_pairs` does the same:

1. ``Adjacent``: links whose bodies are the same or parent and child (a joint
   between them, fixed joints merged): the pairs :class:`CollisionChecker` never
   tests;
2. ``Default``: pairs in collision at the default configuration (the neutral
   one, clipped into the limits);
3. ``Always``: pairs in collision in at least ``always_fraction`` of the first
   ``min(samples, 1000)`` random configurations;
4. ``Never``: pairs in collision in none of the ``samples`` random
   configurations (uniform inside the limits; a joint without limits over
   [-pi, pi]; seeded).

The first ``min(samples, 1000)`` samples are checked pair by pair, by the
compiled checker's exact test of each self pair (coal on the two shapes, no
margin, nothing pruned): that decides "Always" and finds the
pairs that touch often. The compiled checker's batched
:meth:`CollisionChecker.free` then checks every sample against the pairs still
undecided only (every other pair left out through the SRDF text they make, read
back by the SRDF reader, ``collision/_srdf.py``), and only the few samples it
finds in collision are checked pair by pair.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import pinocchio as pin

from .._errors import InvalidArgumentError
from .._typing import BoolArray, FloatArray
from .._validate import as_float, as_int, describe, write_text_atomic
from ..model import Arm
from ._checker import CollisionChecker
from ._geometry import EndEffector
from ._meshes import package_directories
from ._scene import Scene

__all__ = ["DisableReason", "DisabledPair", "SelfCollisionPairs", "self_collision_pairs"]

DisableReason = Literal["Adjacent", "Default", "Always", "Never"]
_REASONS = ("Adjacent", "Default", "Always", "Never")
_ALWAYS_SAMPLES = 1000  # the first samples that decide "Always"
_MAX_SAMPLES = 1_000_000  # a bigger count is a mistake (hours of checks, gigabytes of q)


@dataclass(frozen=True)
class DisabledPair:
    """A pair of links a self-collision check leaves out, and why.

    Attributes:
        link1: One link's name.
        link2: The other's.
        reason: ``"Adjacent"``, ``"Default"``, ``"Always"`` or ``"Never"``
            (the SRDF's ``reason`` attribute, as MoveIt writes it).
    """

    link1: str
    link2: str
    reason: DisableReason

    def __post_init__(self) -> None:
        for name in ("link1", "link2"):
            _check_link(getattr(self, name), name)
        if self.link1 == self.link2:
            raise InvalidArgumentError("link2", "a link other than link1", repr(self.link2))
        if not isinstance(self.reason, str) or self.reason not in _REASONS:
            raise InvalidArgumentError("reason", f"one of {list(_REASONS)}", repr(self.reason))


def _check_link(name: object, argument: str) -> None:
    """A link name an SRDF can hold: a non-empty str of characters XML 1.0 allows.

    Control characters, lone surrogates (no UTF-8 for them) and U+FFFE, U+FFFF
    would make an SRDF that no XML parser, :func:`disabled_pairs` included, reads.
    """
    if (
        not isinstance(name, str)
        or not name
        or any(ord(c) < 0x20 or 0xD800 <= ord(c) <= 0xDFFF or c in "\ufffe\uffff" for c in name)
    ):
        raise InvalidArgumentError(
            argument,
            "a link name (a non-empty str without control characters, lone surrogates, "
            "U+FFFE or U+FFFF)",
            repr(name),
        )


@dataclass(frozen=True)
class SelfCollisionPairs:
    """The result of :func:`self_collision_pairs`: pairs to disable and pairs left to check.

    Attributes:
        robot: The robot's name (the URDF's ``<robot name>``).
        disabled: The pairs to leave out, by reason then by name.
        checked: The link pairs still checked (seen in collision in some sample
            but not always), each ``(link1, link2)``.
        samples: The random configurations drawn (0 for pairs from elsewhere).
        seed: Their seed.

    Each pair of two different links appears once (in either order), disabled or
    checked: a repeat, a link paired with itself or a pair both disabled and checked
    raises :class:`InvalidArgumentError` naming ``disabled`` or ``checked``.
    """

    robot: str
    disabled: tuple[DisabledPair, ...]
    checked: tuple[tuple[str, str], ...]
    samples: int
    seed: int

    def __post_init__(self) -> None:
        _check_link(self.robot, "robot")
        if not isinstance(self.disabled, tuple) or not all(
            isinstance(p, DisabledPair) for p in self.disabled
        ):
            raise InvalidArgumentError(
                "disabled", "a tuple of DisabledPair", describe(self.disabled)
            )
        if not isinstance(self.checked, tuple):
            raise InvalidArgumentError("checked", "a tuple of link pairs", describe(self.checked))
        # A pair is disabled or checked, once: a repeat or a pair both ways (an SRDF with
        # it twice, a count of checked pairs too high) is a mistake of whoever built it.
        seen: set[frozenset[str]] = set()
        for disabled in self.disabled:
            key = frozenset((disabled.link1, disabled.link2))
            if key in seen:
                raise InvalidArgumentError(
                    "disabled",
                    "each pair of links once (in either order)",
                    f"({disabled.link1!r}, {disabled.link2!r}) twice",
                )
            seen.add(key)
        disabled_keys = frozenset(seen)
        for pair in self.checked:
            if not isinstance(pair, tuple) or len(pair) != 2:
                raise InvalidArgumentError("checked", "pairs (link1, link2)", repr(pair))
            _check_link(pair[0], "checked")
            _check_link(pair[1], "checked")
            if pair[0] == pair[1]:
                raise InvalidArgumentError("checked", "pairs of two different links", repr(pair))
            key = frozenset(pair)
            if key in seen:
                where = "a disabled pair too" if key in disabled_keys else "twice"
                raise InvalidArgumentError(
                    "checked",
                    "each pair once (in either order), none of them disabled",
                    f"{pair!r}, {where}",
                )
            seen.add(key)
        object.__setattr__(self, "samples", as_int(self.samples, "samples", minimum=0))
        object.__setattr__(self, "seed", as_int(self.seed, "seed", minimum=0))

    def pairs(self) -> frozenset[frozenset[str]]:
        """The disabled pairs as :func:`disabled_pairs` reads them from an SRDF."""
        return frozenset(frozenset((p.link1, p.link2)) for p in self.disabled)

    def to_srdf(self) -> str:
        """The SRDF text: one ``<disable_collisions link1= link2= reason=/>`` per pair.

        Pass it as :class:`CollisionChecker`'s ``srdf`` (text is accepted), or
        :meth:`save` it.
        """
        root = ET.Element("robot", name=self.robot)
        root.append(
            ET.Comment(
                f" disabled self-collision pairs, found by cukekin.self_collision_pairs "
                f"(samples={self.samples}, seed={self.seed}) "
            )
        )
        for pair in self.disabled:
            ET.SubElement(
                root, "disable_collisions", link1=pair.link1, link2=pair.link2, reason=pair.reason
            )
        ET.indent(root)
        return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write :meth:`to_srdf` to ``path`` (whole or not at all; never into a FIFO).

        Args:
            path: The SRDF file to write.

        Returns:
            The path written.

        Raises:
            InvalidArgumentError: ``path`` is not a path, or names a folder, FIFO
                or device, or cannot be written.
        """
        write_text_atomic(path, self.to_srdf(), "path", "a writable SRDF file")
        return Path(os.fspath(path))


def _uniform(rng: np.random.Generator, low: FloatArray, high: FloatArray, count: int) -> FloatArray:
    """``rng.uniform(low, high, (count, len(low)))``, also where ``high - low`` overflows.

    numpy refuses a range past float's (a prismatic joint within +-1e308); the same
    draws then take ``(1 - u) * low + u * high``, which cannot overflow.
    """
    with np.errstate(over="ignore"):
        span = high - low
    u = rng.random((count, low.shape[0]))
    out: FloatArray = np.where(np.isfinite(span), low + span * u, (1.0 - u) * low + u * high)
    return out


def _sample(arm: Arm, count: int, rng: np.random.Generator) -> FloatArray:
    """``count`` configurations uniform inside the limits ([-pi, pi] where unbounded)."""
    model = arm.model
    low = np.where(np.isfinite(arm.lower), arm.lower, -np.pi)
    high = np.where(np.isfinite(arm.upper), arm.upper, np.pi)
    if model.nq == model.nv:
        return _uniform(rng, low, high, count)
    # (cos, sin) pairs or quaternions: draw in the tangent space, map by Pinocchio's integrate
    v_low, v_high = np.full(model.nv, -np.pi), np.full(model.nv, np.pi)
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if int(joint.nq) == int(joint.nv):
            q0, v0 = int(joint.idx_q), int(joint.idx_v)
            v_low[v0 : v0 + joint.nv] = low[q0 : q0 + joint.nq]
            v_high[v0 : v0 + joint.nv] = high[q0 : q0 + joint.nq]
    neutral = pin.neutral(model)
    tangent = _uniform(rng, v_low, v_high, count)
    return np.array([pin.integrate(model, neutral, v) for v in tangent])


class _PairTester:
    """The compiled checker's exact contact test of its self pairs, one link pair a column."""

    def __init__(self, checker: CollisionChecker, pairs: list[tuple[str, str]]) -> None:
        shapes = checker.shapes
        wanted = {frozenset(p): p for p in pairs}
        index: list[int] = []
        links: list[tuple[str, str]] = []
        for k, (a, b) in enumerate(checker._pairs):
            key = frozenset((shapes[a].link, shapes[b].link))
            if key in wanted:
                index.append(k)
                links.append(wanted[key])
        self._order = list(dict.fromkeys(links))
        self._index = np.array(index, dtype=np.int64)
        self._column = np.array([self._order.index(p) for p in links], dtype=np.int64)
        self._core = checker._core
        self._count = int(self._core.pair_count)

    @property
    def order(self) -> list[tuple[str, str]]:
        """The link pairs, in the columns of :meth:`hits`."""
        return self._order

    def hits(self, q: FloatArray) -> BoolArray:
        """Whether each link pair collides in each configuration, shape ``(B, pairs)``."""
        flags = np.empty((q.shape[0], self._count), dtype=np.uint8)
        self._core.self_hits(np.ascontiguousarray(q, dtype=np.float64), flags)
        rows, cols = np.nonzero(flags[:, self._index])
        out = np.zeros((q.shape[0], len(self._order)), dtype=bool)
        out[rows, self._column[cols]] = True
        return out


def _srdf_text(robot: str, disabled: Iterable[DisabledPair]) -> str:
    return SelfCollisionPairs(robot, tuple(disabled), (), 0, 0).to_srdf()


def self_collision_pairs(
    arm: Arm,
    *,
    samples: int = 10_000,
    seed: int = 0,
    always_fraction: float = 0.95,
    package_dirs: Iterable[str | os.PathLike[str]] | None = None,
) -> SelfCollisionPairs:
    """The self-collision pairs of ``arm`` to disable, found by sampling (no SRDF needed).

    As MoveIt's setup assistant: adjacent links, pairs in collision at the
    default configuration, pairs almost always in collision, and pairs never
    in collision over ``samples`` seeded random configurations (the module
    docstring gives each rule). The arm's own ``<collision>`` geometry is used
    (no end-effector: an SRDF names links). More samples make "Never" surer and
    cost time linearly (10,000 on the Panda: about a second).

    Args:
        arm: The arm (its URDF's collision shapes).
        samples: Random configurations drawn, 1 to 1,000,000 (MoveIt's default:
            10,000).
        seed: Their seed (the same seed, the same pairs).
        always_fraction: The share of the first ``min(samples, 1000)`` samples
            in which a pair must collide to be disabled as ``"Always"``, in
            (0, 1].
        package_dirs: Folders of the URDF's collision meshes (as
            :class:`CollisionChecker` takes them).

    Returns:
        A :class:`SelfCollisionPairs`; :meth:`SelfCollisionPairs.to_srdf` is its
        SRDF, which :class:`CollisionChecker` (``srdf=``) reads back.

    Raises:
        InvalidArgumentError: ``arm`` is not an Arm, has no URDF (an
            :meth:`Arm.from_model` arm: its shapes belong to no link) or has a
            link name an SRDF cannot hold (a control character); ``samples``,
            ``seed``, ``always_fraction`` or ``package_dirs`` out of range or of
            the wrong type.
        CukekinError: a collision mesh that cannot be read.

    Example:
        >>> import cukekin
        >>> found = cukekin.self_collision_pairs(cukekin.CucumberArm(), samples=200)
        >>> sorted({p.reason for p in found.disabled})
        ['Adjacent', 'Never']
    """
    if not isinstance(arm, Arm):
        raise InvalidArgumentError("arm", "an Arm", describe(arm))
    samples = as_int(samples, "samples", minimum=1, maximum=_MAX_SAMPLES)
    seed = as_int(seed, "seed", minimum=0)
    fraction = as_float(always_fraction, "always_fraction", unit="")
    if not 0.0 < fraction <= 1.0:
        raise InvalidArgumentError("always_fraction", "a share in (0, 1]", describe(fraction))
    if not arm.has_urdf:
        raise InvalidArgumentError(
            "arm",
            "an arm with a URDF (an SRDF names links; a bare model's capsules have none)",
            repr(arm),
        )
    dirs = package_directories(package_dirs)
    checker = CollisionChecker(arm, Scene(), end_effector=EndEffector(), package_dirs=dirs)
    robot = _robot_name(arm)
    links = list(dict.fromkeys(s.link for s in checker.shapes if s.link))
    for name in (robot, *links):
        _check_link(name, "arm")  # a name its SRDF could not hold: the URDF's, not ours
    tested = {
        frozenset((checker.shapes[a].link, checker.shapes[b].link)) for a, b in checker._pairs
    }
    disabled: list[DisabledPair] = []
    candidates: list[tuple[str, str]] = []
    for i, first in enumerate(links):
        for second in links[i + 1 :]:
            if frozenset((first, second)) in tested:
                candidates.append((first, second))
            else:
                disabled.append(DisabledPair(first, second, "Adjacent"))
    rng = np.random.default_rng(seed)
    default = np.clip(pin.neutral(arm.model), arm.lower, arm.upper)[None, :]
    drawn = _sample(arm, samples, rng)
    checked: list[tuple[str, str]] = []
    if candidates:
        tester = _PairTester(checker, candidates)
        at_default = tester.hits(default)[0]
        opening = tester.hits(drawn[: min(samples, _ALWAYS_SAMPLES)])
        share = opening.mean(axis=0)
        remaining = []
        for k, pair in enumerate(tester.order):
            if at_default[k]:
                disabled.append(DisabledPair(*pair, "Default"))
            elif share[k] >= fraction:
                disabled.append(DisabledPair(*pair, "Always"))
            elif share[k] > 0.0:
                checked.append(pair)  # seen touching: checked, whatever the other samples say
            else:
                remaining.append(pair)
        candidates = remaining
    if candidates:
        # The batched compiled check of the undecided pairs only (every other pair left out
        # through the SRDF text): only the samples it finds in collision, few, are then
        # checked pair by pair.
        others = [DisabledPair(*pair, "Never") for pair in checked]
        rest = CollisionChecker(
            arm,
            Scene(),
            end_effector=EndEffector(),
            package_dirs=dirs,
            srdf=_srdf_text(robot, [*disabled, *others]),
        )
        later = drawn[min(samples, _ALWAYS_SAMPLES) :]  # the first ones were checked above
        colliding = later[~rest.free(later)]
        tester = _PairTester(checker, candidates)
        seen: BoolArray = np.any(tester.hits(colliding), axis=0)
        for k, pair in enumerate(tester.order):
            if seen[k]:
                checked.append(pair)
            else:
                disabled.append(DisabledPair(*pair, "Never"))
    disabled.sort(key=lambda p: (_REASONS.index(p.reason), p.link1, p.link2))
    return SelfCollisionPairs(robot, tuple(disabled), tuple(sorted(checked)), samples, seed)


def _robot_name(arm: Arm) -> str:
    """The URDF's ``<robot name>``; ``"robot"`` where it is empty (Pinocchio takes that)."""
    return str(ET.fromstring(arm.urdf).get("name") or "robot")
