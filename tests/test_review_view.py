"""Review of the exported page's frame ticker (issue 34 item 12): what an attack found."""

from __future__ import annotations

import html
import math
import re
from pathlib import Path

import pytest

from cukekin import CukekinError
from cukekin.view._browser import MAX_BUDGET, Browser


@pytest.mark.parametrize(
    ("budget", "timeout", "name"),
    [
        (math.nan, 5.0, "budget"),  # reached Chromium as invalid JSON: 30 s, then "crashed"
        (math.inf, 5.0, "budget"),
        (-5.0, 5.0, "budget"),  # never ran out: waited the whole timeout
        (0.0, 5.0, "budget"),
        (1e300, 5.0, "budget"),
        (MAX_BUDGET * 2, 5.0, "budget"),
        ("10", 5.0, "budget"),  # Chromium's "Invalid parameters", naming no argument
        (True, 5.0, "budget"),
        (1000.0, math.nan, "timeout"),  # no deadline at all: waited forever on a busy page
        (1000.0, -1.0, "timeout"),
        (1000.0, 0.0, "timeout"),
        (1000.0, math.inf, "timeout"),
    ],
)
def test_advance_virtual_time_refuses_a_bad_budget_or_timeout(
    budget: object, timeout: object, name: str
) -> None:
    browser = object.__new__(Browser)  # refused before anything is sent: no Chromium needed
    with pytest.raises(CukekinError, match=name):
        browser.advance_virtual_time(budget, timeout=timeout)  # type: ignore[arg-type]


def _visers_client() -> str:
    """The JavaScript of viser's client, as its page decodes it (base-88, then zstd)."""
    viser = pytest.importorskip("viser")
    zstandard = pytest.importorskip("zstandard")  # one of viser's own dependencies
    page = (Path(viser.__file__).parent / "client" / "build" / "index.html").read_text()
    tag = re.search(r"<script data-p=[^>]*>", page)
    alphabet = re.search(r'const A=("(?:[^"\\]|\\.)*");', page)
    assert tag is not None and alphabet is not None, "viser's page is packed some other way"
    attributes = dict(re.findall(r'data-(\w+)="([^"]*)"', tag.group(0)))
    letters = alphabet.group(1)[1:-1].encode().decode("unicode_escape")
    digit = {letter: k for k, letter in enumerate(letters)}
    packed = html.unescape(attributes["p"])
    data = bytearray()
    for start in range(0, len(packed), 5):
        chunk = packed[start : start + 5]
        value = 0
        for letter in chunk:
            value = value * 88 + digit[letter]
        data += value.to_bytes(4 if len(chunk) == 5 else len(chunk) - 1, "big")
    styles, code = int(attributes["ss"]), int(attributes["cs"])
    text: bytes = zstandard.ZstdDecompressor().decompress(
        bytes(data), max_output_size=styles + code
    )
    return text[styles:].decode()


def test_visers_player_is_the_one_interval_the_ticker_takes() -> None:
    # The ticker takes over setInterval(handler, 1000 / 120) only: a viser that ran its player
    # at another rate would silently lose the virtual-time fix, and another 120 Hz interval
    # would silently be ticked by frames. Either fails here, with viser's upgrade.
    client = _visers_client()
    intervals = re.findall(r"1e3/120\)", client)
    assert len(intervals) == 1, f"{len(intervals)} intervals of 1e3/120 in viser's client"
    player = client.index("1e3/120)")
    assert ".current.currentTime+=(" in client[player - 300 : player], (
        "viser's 1e3/120 interval is no longer its embedded player's tick"
    )
