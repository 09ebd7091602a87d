"""Browser.send's encoding of DevTools commands (view/_browser.py), without a Chromium.

``json.dumps`` wrote ``NaN`` and ``Infinity``, which are not JSON: Chromium refused the
command or dropped the pipe. The command is now checked before anything is written.
"""

from __future__ import annotations

import io
import json
import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cukekin as ck
from cukekin.view._browser import Browser


def _unstarted() -> tuple[Browser, io.BytesIO]:
    """A Browser whose pipe to Chromium is a buffer (the command is refused before a read)."""
    browser = Browser()
    pipe = io.BytesIO()
    browser._out = pipe  # type: ignore[assignment]
    browser._next_id = 0
    browser._session = "page"
    return browser, pipe


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, np.float64("nan")])
@pytest.mark.parametrize(
    ("params", "where"),
    [
        (lambda v: {"x": v}, r"params\['x'\]"),
        (lambda v: {"clip": {"x": 0.0, "scale": v}}, r"params\['clip'\]\['scale'\]"),
        (lambda v: {"points": [1.0, (2.0, v)]}, r"params\['points'\]\[1\]\[1\]"),
    ],
)
def test_non_finite_numbers_are_refused_naming_the_parameter(
    bad: float, params: Any, where: str
) -> None:
    browser, pipe = _unstarted()
    with pytest.raises(ck.NonFiniteError, match=where):
        browser.send("Emulation.setDeviceMetricsOverride", session=True, **params(bad))
    assert pipe.getvalue() == b""  # nothing reached Chromium
    assert browser._next_id == 0


@pytest.mark.parametrize(
    ("params", "where"),
    [
        ({"x": np.float32(1.0)}, r"params\['x'\]"),  # json.dumps cannot write it
        ({"x": np.zeros(3)}, r"params\['x'\]"),
        ({"x": {1: 2}}, r"params\['x'\]"),
        ({"x": {1.5, 2.5}}, r"params\['x'\]"),
        ({"x": object()}, r"params\['x'\]"),
        ({"x": [10**5000]}, r"params\['x'\]\[0\]"),  # json.dumps raised a bare ValueError
        ({"x": 2**53}, r"params\['x'\]"),  # a double cannot hold it exactly
    ],
)
def test_values_that_are_not_json_are_refused(params: dict[str, Any], where: str) -> None:
    browser, pipe = _unstarted()
    with pytest.raises(ck.InvalidArgumentError, match=where):
        browser.send("Page.navigate", **params)
    assert pipe.getvalue() == b""


def test_a_cycle_and_odd_arguments_are_refused() -> None:
    browser, pipe = _unstarted()
    loop: list[Any] = []
    loop.append(loop)
    with pytest.raises(ck.InvalidArgumentError, match=r"params\['x'\]"):
        browser.send("Page.navigate", x=loop)
    for timeout in (math.nan, -1.0, 0.0, math.inf):
        with pytest.raises(ck.InvalidArgumentError, match="timeout"):
            browser.send("Page.navigate", timeout=timeout)
    with pytest.raises(ck.InvalidArgumentError, match="method"):
        browser.send(3)  # type: ignore[arg-type]
    assert pipe.getvalue() == b""


_JSON = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(2**53) + 1, 2**53 - 1)
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=8),
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=4), inner, max_size=4)
    ),
    max_leaves=20,
)


@settings(max_examples=60, deadline=None)
@given(params=st.dictionaries(st.from_regex(r"[a-z]{1,6}", fullmatch=True), _JSON, max_size=4))
def test_json_values_are_sent_as_strict_json(params: dict[str, Any]) -> None:
    # The command is written whole, one NUL-terminated message that strict JSON reads back;
    # then the answer is awaited (none comes here: the read fails on the missing pipe).
    browser, pipe = _unstarted()
    with pytest.raises(AttributeError):
        browser.send("Runtime.evaluate", session=True, **params)
    message, end = pipe.getvalue()[:-1], pipe.getvalue()[-1:]
    assert end == b"\0"

    def strict(word: str) -> None:
        raise AssertionError(f"not JSON: {word}")

    decoded = json.loads(message, parse_constant=strict)
    assert decoded == {"id": 1, "method": "Runtime.evaluate", "params": params, "sessionId": "page"}
