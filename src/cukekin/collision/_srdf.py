"""An SRDF's ``<disable_collisions>``: link pairs a self-collision check leaves out.

MoveIt's setup assistant writes them for pairs that are adjacent, always in
contact by design, or never able to touch (``reason="Never"``); example-robot-data
ships such files for its arms (``ur5.srdf``, ``panda.srdf``).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path

from .._errors import InvalidArgumentError
from .._validate import describe, read_bytes_capped

__all__ = ["MAX_SRDF_BYTES", "disabled_pairs"]

MAX_SRDF_BYTES = 64 * 1024 * 1024
"""The largest SRDF file read [bytes]: a bigger (or sparse, or endless) file is
refused after reading this much, and a FIFO at once."""


def disabled_pairs(srdf: str | os.PathLike[str]) -> frozenset[frozenset[str]]:
    """The link pairs an SRDF disables, each a set of two link names.

    Args:
        srdf: An SRDF file's path, or SRDF text (starting with ``<``).

    Returns:
        The pairs ``frozenset({link1, link2})``.

    Raises:
        InvalidArgumentError: ``srdf`` is neither SRDF text nor a readable
            XML file (a FIFO, or a file larger than :data:`MAX_SRDF_BYTES`, is
            refused), or a ``disable_collisions`` element lacks a link.
    """
    if isinstance(srdf, str) and srdf.lstrip().startswith("<"):
        text = srdf
    elif isinstance(srdf, (str, os.PathLike)):
        path = Path(srdf)
        if not path.exists():
            raise InvalidArgumentError("srdf", "an SRDF file or text", f"no file {str(path)!r}")
        data = read_bytes_capped(
            path, "srdf", "an SRDF file or text", cap=MAX_SRDF_BYTES, cap_name="MAX_SRDF_BYTES"
        )
        text = data.decode("utf-8", errors="replace")
    else:
        raise InvalidArgumentError("srdf", "an SRDF file's path or text", describe(srdf))
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise InvalidArgumentError("srdf", "SRDF (XML) text", f"not XML ({exc})") from None
    pairs = set()
    for element in root.iter("disable_collisions"):
        a, b = element.get("link1"), element.get("link2")
        if not a or not b:
            raise InvalidArgumentError(
                "srdf",
                "disable_collisions elements with link1 and link2",
                ET.tostring(element, encoding="unicode").strip(),
            )
        pairs.add(frozenset((a, b)))
    return frozenset(pairs)
