"""A URDF's meaning checked before Pinocchio parses it, and its default tool frame.

Pinocchio's URDF parser recurses once per link, so a chain a few thousand links
deep (a 0.9 MB file) overflows the C stack and kills the process; its axis
normalisation underflows on ``"0 0 0"`` and ``"1e-300 0 0"`` (rotations that are
not rigid), and it turns ``lower > upper`` into an unbounded joint. The text is read
here first with the standard library's expat parser (no external entities; its
amplification limit refuses billion-laughs files) and refused or normalised:

- a chain deeper than :data:`MAX_URDF_DEPTH` joints is refused;
- an axis of zero length, or not three finite numbers, is refused; any other
  axis is normalised to unit length (the text Pinocchio reads is rewritten);
- a revolute or prismatic joint with ``lower > upper`` is refused.

``<mimic>`` joints are honoured: the compiled core and the ``pinocchio.Model``
are both built with Pinocchio's ``mimic=True``, so a mimic joint follows its
primary and takes no entry of ``q`` (as yourdfpy and ROS read it).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

from .._errors import CukekinError, InvalidArgumentError

__all__ = ["MAX_URDF_DEPTH", "CheckedURDF", "check_urdf"]

MAX_URDF_DEPTH = 1000
"""The deepest chain (joints from a root link to a leaf) a URDF may have. Pinocchio's
parser takes about 2 KB of stack per level and overflows an 8 MB stack near 3,800;
real arms are under 100 deep."""

_AXIS_TYPES = ("revolute", "continuous", "prismatic")
_LIMITED_TYPES = ("revolute", "prismatic")


@dataclass(frozen=True)
class CheckedURDF:
    """The text to hand to Pinocchio and what the check learnt of it.

    Attributes:
        text: The URDF text, with every joint axis of unit length.
        tool_frame: The default tool frame: the last link of the longest chain
            (the first such link in the file when several are as deep).
        depth: Joints on the longest chain.
    """

    text: str
    tool_frame: str
    depth: int


def _axis(joint: ET.Element, name: str) -> tuple[float, float, float] | None:
    """The joint's unit axis, or None where its text is already unit length."""
    element = joint.find("axis")
    if element is None:
        return None  # URDF's default (1, 0, 0)
    text = element.get("xyz", "1 0 0")
    try:
        x, y, z = (float(v) for v in text.split())
    except ValueError:
        raise InvalidArgumentError(
            "urdf", f"joint {name!r}: an axis of three numbers", repr(text)
        ) from None
    norm = math.hypot(x, y, z)
    if not (math.isfinite(norm) and norm > 0.0):
        raise InvalidArgumentError(
            "urdf", f"joint {name!r}: an axis of nonzero, finite length", f"axis {text!r}"
        )
    if abs(norm - 1.0) <= 4.0 * 2.0**-52:
        return None
    return x / norm, y / norm, z / norm


def _check_limits(joint: ET.Element, name: str) -> None:
    limit = joint.find("limit")
    if limit is None:
        return
    try:
        lower = float(limit.get("lower", "0"))
        upper = float(limit.get("upper", "0"))
    except ValueError:
        return  # Pinocchio's parser reports it
    if lower > upper:
        raise InvalidArgumentError(
            "urdf",
            f"joint {name!r}: lower <= upper (URDF limits; swap them)",
            f"lower {lower!r} > upper {upper!r}",
        )


def _deepest(links: list[str], edges: dict[str, list[str]]) -> tuple[str, int]:
    """The deepest link (first in file order among ties) and its depth, iteratively."""
    children = {child for kids in edges.values() for child in kids}
    depth: dict[str, int] = {}
    for root in (link for link in links if link not in children):
        stack = [(root, 0)]
        while stack:
            link, d = stack.pop()
            if link in depth:
                continue  # a link reached twice: Pinocchio's parser refuses the file
            depth[link] = d
            if d > MAX_URDF_DEPTH:
                raise InvalidArgumentError(
                    "urdf",
                    f"a chain at most {MAX_URDF_DEPTH} joints deep (Pinocchio's parser "
                    "recurses once per link and would overflow the stack)",
                    f"a chain over {MAX_URDF_DEPTH} joints deep",
                )
            stack.extend((child, d + 1) for child in edges.get(link, ()))
    best = max(depth.values(), default=0)
    tool = next((link for link in links if depth.get(link) == best), links[0] if links else "")
    return tool, best


def check_urdf(text: str) -> CheckedURDF:
    """Refuse what Pinocchio's parser would crash on or drop; normalise axes.

    Args:
        text: URDF text.

    Returns:
        The checked text, the default tool frame and the depth.

    Raises:
        CukekinError: the text is not well-formed XML with a ``<robot>`` root.
        InvalidArgumentError: a chain deeper than :data:`MAX_URDF_DEPTH`, an
            axis of zero length, or ``lower > upper`` (the message names the
            joint).
    """
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise CukekinError(f"the URDF is not well-formed XML: {exc}") from None
    if root.tag != "robot":
        raise CukekinError(f"the URDF's root element is <{root.tag}>, not <robot>")
    links = [str(link.get("name", "")) for link in root.findall("link")]
    edges: dict[str, list[str]] = {}
    rewritten = False
    for joint in root.findall("joint"):
        name = str(joint.get("name", ""))
        parent, child = joint.find("parent"), joint.find("child")
        if parent is not None and child is not None:
            edges.setdefault(str(parent.get("link", "")), []).append(str(child.get("link", "")))
        kind = joint.get("type", "")
        if kind in _LIMITED_TYPES:
            _check_limits(joint, name)
        if kind in _AXIS_TYPES:
            unit = _axis(joint, name)
            axis = joint.find("axis")
            if unit is not None and axis is not None:
                axis.set("xyz", " ".join(repr(v) for v in unit))
                rewritten = True
    tool, depth = _deepest(links, edges)
    if rewritten:
        text = ET.tostring(root, encoding="unicode")
    return CheckedURDF(text, tool, depth)
